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
