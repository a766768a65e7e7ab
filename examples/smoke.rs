use tethered_aerostat::{Params, Simulator};
fn peak(p: Params) -> f64 {
    let mut s = Simulator::new(p).unwrap();
    let mut peak: f64 = 0.0;
    for k in 1..=6000 { s.advance_to(k as f64 * 0.01).unwrap(); peak = peak.max(s.outputs().focal_plane_error_m); }
    peak
}
fn main() {
    for leash in [50.0, 70.0, 80.0, 100.0] {
        let mut row = vec![];
        for seed in [0u64, 1, 2, 3, 4] {
            let mut p = Params::default();
            p.geometry.leash_length_m = leash;
            if seed == 0 { p.turbulence.enabled = false } else { p.turbulence.seed = seed }
            row.push(peak(p));
        }
        let mut p = Params::default(); p.geometry.leash_length_m = leash; p.controller.enabled = false;
        println!("leash {leash}: ctrl (nogust, s1..s4) {:?}  unctrl {:.3}", row.iter().map(|x| format!("{x:.4}")).collect::<Vec<_>>(), peak(p));
    }
}
