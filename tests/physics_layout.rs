//! More than three tethers (the paper's future work) and other layouts.

use tethered_aerostat::{Params, Simulator};

fn still(mut p: Params) -> Params {
    p.wind.speed_m_s = 0.0;
    p.turbulence.enabled = false;
    p
}

#[test]
fn four_and_six_tethers_hold_the_payload_still_at_its_target() {
    for (tethers, zenith, azimuth) in [(4, 0.0, 0.0), (4, 40.0, 30.0), (6, 60.0, 200.0)] {
        let mut p = still(Params::default());
        p.geometry.tethers = tethers;
        p.geometry.zenith_deg = zenith;
        p.geometry.azimuth_deg = azimuth;
        let mut sim = Simulator::new(p).unwrap();
        let target = sim.desired_payload();
        let o = sim.outputs();
        assert_eq!(o.winch_tension_n.len(), tethers);
        assert!((o.payload_m - target).norm() < 1e-9);
        assert!(o.winch_tension_n.iter().all(|&t| t > 1000.0), "{:?}", o.winch_tension_n);
        sim.advance_to(10.0).unwrap();
        let moved = (sim.outputs().payload_m - target).norm();
        assert!(moved < 1e-3, "{tethers} tethers at zenith {zenith}: moved {moved} m");
    }
}

#[test]
fn four_tethers_with_pid_hold_the_payload_in_wind() {
    let mut p = Params::default();
    p.geometry.tethers = 4;
    p.turbulence.enabled = false;
    let mut sim = Simulator::new(p.clone()).unwrap();
    let mut peak: f64 = 0.0;
    for k in 1..=2000 {
        sim.advance_to(k as f64 * 0.01).unwrap();
        peak = peak.max(sim.outputs().focal_plane_error_m);
    }
    p.controller.enabled = false;
    let mut free = Simulator::new(p).unwrap();
    free.advance_to(20.0).unwrap();
    let drift = free.outputs().focal_plane_error_m;
    // Uncontrolled, the wind pushes the payload by most of a metre; the PID keeps it to centimetres.
    assert!(drift > 0.3, "uncontrolled drift {drift} m");
    assert!(peak < 0.1, "controlled peak {peak} m");
}

/// With more than three tethers the lengths are chosen for the least tension:
/// the tensions at the payload are the balancing set of least Σ T², i.e. they
/// lie in the range of Aᵀ (A: the pulls' unit directions), which this test
/// checks with its own least-squares solve; at zenith 0 that makes them equal.
#[test]
fn more_than_three_tethers_take_the_least_tension_balance() {
    use nalgebra::{DMatrix, DVector};
    use tethered_aerostat::statics;
    for (tethers, zenith, azimuth) in [(4, 0.0, 0.0), (6, 0.0, 0.0), (4, 40.0, 30.0), (6, 60.0, 200.0), (5, 30.0, 10.0)] {
        let mut p = still(Params::default());
        (p.geometry.tethers, p.geometry.zenith_deg, p.geometry.azimuth_deg) = (tethers, zenith, azimuth);
        let eq = statics::equilibrium(&p).unwrap();
        let pulls: Vec<_> = eq.tethers.iter().map(|c| c.pull_on_top_n).collect();
        let t = DVector::from_iterator(tethers, pulls.iter().map(|f| f.norm()));
        let a = DMatrix::from_fn(3, tethers, |r, c| pulls[c][r] / t[c]);
        // λ minimising |t − Aᵀλ| (normal equations, solved here by SVD).
        let lambda = a.transpose().svd(true, true).solve(&t, 1e-12).unwrap();
        let off = (&t - a.transpose() * lambda).norm();
        println!("{tethers} tethers at zenith {zenith}: tensions {:?} N, off the least-tension set by {off:.2e} N", t.as_slice());
        assert!(off < 1e-6 * t.norm(), "{tethers} tethers at zenith {zenith}: {off} N off");
        if zenith == 0.0 {
            let spread = t.max() - t.min();
            assert!(spread < 1e-6 * t.max(), "zenith 0: tensions should be equal, spread {spread} N");
        }
    }
}
