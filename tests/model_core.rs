//! The model core's parts keep their promises: the workspace is scratch (a
//! simulator whose workspace is dropped and rebuilt between every two
//! advances steps bit for bit like one that keeps it), and a rollback
//! re-steps bit for bit with nobody clearing anything.

use tethered_aerostat::params::{Method, Params};
use tethered_aerostat::Simulator;

fn bits(sim: &mut Simulator) -> Vec<u64> {
    let o = sim.outputs();
    let mut v = vec![o.payload_m.x, o.payload_m.y, o.payload_m.z, o.aerostat_m.z, o.leash_tension_n];
    v.extend(&o.winch_tension_n);
    v.extend(&o.tether_length_m);
    v.into_iter().map(f64::to_bits).collect()
}

fn run(method: Method, rebuild: bool) -> Vec<Vec<u64>> {
    let mut p = Params::scenario_a();
    (p.solver.method, p.wind.onset_s) = (method, 0.5);
    let mut sim = Simulator::new(p).unwrap();
    (1..=300)
        .map(|k| {
            if rebuild {
                sim.rebuild_workspace();
            }
            sim.advance_to(k as f64 * 0.01).unwrap();
            bits(&mut sim)
        })
        .collect()
}

#[test]
fn a_rebuilt_workspace_changes_no_result() {
    for method in Method::ALL {
        let (kept, rebuilt) = (run(method, false), run(method, true));
        let first = kept.iter().zip(&rebuilt).position(|(a, b)| a != b);
        assert_eq!(first, None, "{method:?}: the runs part at step {first:?}");
    }
}

#[test]
fn a_rollback_restep_is_bit_identical_without_clearing_anything() {
    for method in Method::ALL {
        let mut p = Params::scenario_a();
        (p.solver.method, p.wind.onset_s) = (method, 0.5);
        let mut sim = Simulator::new(p).unwrap();
        sim.advance_to(1.0).unwrap();
        let saved = sim.state().clone();
        let first: Vec<_> = (1..=50).map(|k| { sim.advance_to(1.0 + k as f64 * 0.01).unwrap(); bits(&mut sim) }).collect();
        sim.restore(&saved).unwrap();
        let again: Vec<_> = (1..=50).map(|k| { sim.advance_to(1.0 + k as f64 * 0.01).unwrap(); bits(&mut sim) }).collect();
        assert!(first == again, "{method:?}: the re-step differs");
    }
}

/// Every element tension of every cable, as bits.
fn all_tensions(sim: &Simulator) -> Vec<u64> {
    (0..=sim.tethers()).flat_map(|c| sim.element_tensions_n(c).to_vec()).map(f64::to_bits).collect()
}

#[test]
fn tension_refresh_matches_the_whole_evaluation_bit_for_bit() {
    use tethered_aerostat::sim::{Outputs, Refresh};
    // Gusts from 0.2 s, a winch reeling (its element lengths move inside
    // the steps), the PID on: two simulators stepped alike, one refreshed
    // with the tensions alone, the other with a whole evaluation.
    let mut p = Params::scenario_a();
    p.wind.onset_s = 0.2;
    let (mut lean, mut full) = (Simulator::new(p.clone()).unwrap(), Simulator::new(p).unwrap());
    for s in [&mut lean, &mut full] {
        s.set_payout_rate(1, 0.3).unwrap();
    }
    let (mut a, mut b) = (Outputs::empty(), Outputs::empty());
    for k in 1..=60 {
        let t = k as f64 * 0.01;
        lean.advance_to(t).unwrap();
        full.advance_to(t).unwrap();
        lean.outputs_into(Refresh::Tensions, &mut a);
        full.outputs_into(Refresh::Full, &mut b);
        assert!(a.has_forces && !a.has_acceleration && a.payload_acceleration_m_s2.x.is_nan());
        assert!(b.has_acceleration && b.payload_acceleration_m_s2.norm().is_finite());
        assert_eq!(all_tensions(&lean), all_tensions(&full), "element tensions at t = {t}");
        assert!(a.leash_tension_n > 0.0 && a.winch_tension_n.iter().all(|&x| x > 0.0));
        b.payload_acceleration_m_s2 = a.payload_acceleration_m_s2;
        b.has_acceleration = false;
        let bits = |o: &Outputs| {
            let mut v = vec![o.payload_m.x, o.payload_m.z, o.payload_velocity_m_s.y, o.focal_plane_error_m, o.out_of_plane_error_m, o.aerostat_m.z, o.leash_tension_n];
            for w in [&o.winch_tension_n, &o.tether_length_m, &o.winch_distance_m, &o.winch_distance_rate_m_s] {
                v.extend(w);
            }
            v.into_iter().map(f64::to_bits).collect::<Vec<_>>()
        };
        assert_eq!(bits(&a), bits(&b), "outputs at t = {t}");
    }
}
