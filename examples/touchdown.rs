//! A storm run through touchdown and lift-off: scenario A at a high wind
//! (default 25 m/s), with each scheme, reporting per second of simulated
//! time how many steps the adaptive schemes took (accepted and rejected),
//! how many nodes lay on the ground and the lowest node.
//!
//!   cargo run --release --example touchdown -- [--wind 25] [--t-end 60] [--no-control] [--no-ground] [--tolerance 1e-4] [--calm-at 30] [--hash]
//!
//! `--hash` also prints, per scheme, a fingerprint of every bit of the state
//! and of every output (the step's extremes included) at each 0.1 s sample:
//! a speed change must leave it as it was.

use std::hash::{DefaultHasher, Hash, Hasher};
use tethered_aerostat::params::Method;
use tethered_aerostat::{Params, Simulator};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let arg = |name: &str| args.iter().position(|a| a == name).and_then(|i| args.get(i + 1)).cloned();
    let wind: f64 = arg("--wind").map_or(25.0, |s| s.parse().expect("--wind m/s"));
    let t_end: f64 = arg("--t-end").map_or(60.0, |s| s.parse().expect("--t-end s"));
    // The wind falls back to 10 m/s at this whole second (the tethers lift off).
    let calm_at: Option<f64> = arg("--calm-at").map(|s| s.parse().expect("--calm-at s"));
    let hash = args.iter().any(|a| a == "--hash");
    for method in [Method::Rk4, Method::Rk43, Method::Ros2, Method::Bs32] {
        let mut hasher = DefaultHasher::new();
        let mut p = Params::scenario_a();
        p.wind.speed_m_s = wind;
        p.solver.method = method;
        p.controller.enabled = !args.iter().any(|a| a == "--no-control");
        if args.iter().any(|a| a == "--no-ground") {
            p.ground = tethered_aerostat::params::Ground::none();
        }
        if let Some(v) = arg("--friction") {
            p.ground.friction_coefficient = v.parse().expect("--friction X");
        }
        if let Some(v) = arg("--damping") {
            p.ground.damping_ratio = v.parse().expect("--damping X");
        }
        if let Some(v) = arg("--stiffness") {
            p.ground.stiffness_per_mass_n_m_kg = v.parse().expect("--stiffness X");
        }
        if let Some(tol) = arg("--tolerance") {
            p.solver.tolerance = tol.parse().expect("--tolerance X");
        }
        let mut sim = Simulator::new(p).expect("builds");
        println!("== {} at {wind} m/s", method.label());
        println!("  t [s]  steps  rejected  nodes on ground  lowest z [m]  min tension [N]");
        let (mut prev, mut lowest_all, mut first_touch, mut last_touch) = (sim.solver_stats(), f64::INFINITY, None, None);
        let wall = std::time::Instant::now();
        let mut failed = false;
        for k in 1..=(t_end as usize) {
            if failed {
                break;
            }
            if calm_at.is_some_and(|t| (k - 1) as f64 == t) {
                let mut w = sim.state().wind.clone();
                w.speed_m_s = 10.0;
                sim.set_wind(w).expect("a valid wind");
                println!("  -- wind back to 10 m/s --");
            }
            let mut on_ground = 0;
            let mut lowest = f64::INFINITY;
            // Sample the ground contact every 0.1 s within the second.
            for s in 1..=10 {
                let t = (k - 1) as f64 + 0.1 * s as f64;
                if let Err(e) = sim.advance_to(t) {
                    println!("  stopped: {e}");
                    failed = true;
                    break;
                }
                if hash {
                    // Debug of an f64 is its shortest round trip: every bit.
                    let o = sim.outputs();
                    format!("{:?} {o:?}", sim.state().y).hash(&mut hasher);
                }
                let z: Vec<f64> = sim.node_positions().iter().take(sim.model().n_free()).map(|q| q.z).collect();
                let touching = z.iter().filter(|&&z| z < 0.0).count();
                if touching > 0 {
                    first_touch.get_or_insert(t);
                    last_touch = Some(t);
                }
                on_ground = on_ground.max(touching);
                lowest = z.iter().copied().fold(lowest, f64::min);
            }
            lowest_all = lowest_all.min(lowest);
            let st = sim.solver_stats();
            let o = sim.outputs();
            let tmin = o.winch_tension_n.iter().copied().fold(f64::INFINITY, f64::min);
            println!("  {k:5}  {:5}  {:8}  {on_ground:15}  {lowest:12.4}  {tmin:15.1}", st.steps - prev.steps, st.rejected - prev.rejected);
            prev = st;
        }
        println!("  touchdown from {first_touch:?} s to {last_touch:?} s; lowest node {lowest_all:.4} m; {:.1} s wall; total {:?}", wall.elapsed().as_secs_f64(), sim.solver_stats());
        if hash {
            println!("  hash of every state and output bit at each sample: {:016x}", hasher.finish());
        }
    }
}
