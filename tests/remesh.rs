//! Long payouts with a changing mesh (issue 15, part 3, `tether.remesh`):
//! the rope's mass and the elements' lengths along the 0 → 60° slew
//! against the unstretched lengths and the band, worked out here; the
//! payload across an element added or removed against the same run with
//! the mesh held; the FMU state of a changed mesh; bad meshes in a state.

mod common;
mod fmi2_common;

use fmi2_common::*;
use tethered_aerostat::fmi2::types::*;
use tethered_aerostat::params::{Controller, Method, Params};
use tethered_aerostat::sky::{self, Track};
use tethered_aerostat::Simulator;
use tethered_aerostat::linear::{self, FdSteps, modes};

const SLEW: Track = Track::Slew { azimuth_deg: 0.0, from_zenith_deg: 0.0, to_zenith_deg: 60.0, duration_s: 600.0 };

fn remeshed(wind_m_s: f64, gusts: bool) -> Params {
    let mut p = Params::default();
    p.geometry.tether_remesh = true;
    p.wind.speed_m_s = wind_m_s;
    p.wind.onset_s = 0.0;
    p.turbulence.enabled = gusts;
    p.controller = Controller::scenario_b();
    p.controller.feed_forward = true;
    p.solver.method = Method::Rk43;
    SLEW.initial_params(p)
}

/// The element count a tether of `length_m` ends with when its length
/// went monotonically from `n0` elements of `element_m`, by the band's
/// rule (add above 1.6 of an element at the winch, remove below 0.4).
fn count_after(n0: usize, element_m: f64, length_m: f64) -> usize {
    let mut n = n0;
    while length_m - (n - 1) as f64 * element_m > 1.6 * element_m {
        n += 1;
    }
    while length_m - (n - 1) as f64 * element_m < 0.4 * element_m {
        n -= 1;
    }
    n
}

#[test]
fn a_remeshed_slew_keeps_the_rope_mass_and_the_rope_leaves_at_the_winch() {
    let p = remeshed(0.0, false);
    let (mu_t, mu_l, leash) = (p.tether.mass_per_length_kg_m(), p.leash.mass_per_length_kg_m(), p.geometry.leash_length_m);
    let mut sim = Simulator::new(p).unwrap();
    let base: Vec<f64> = sim.outputs().tether_length_m.clone();
    let element_m: Vec<f64> = base.iter().map(|l| l / 10.0).collect();
    let (mut changes, mut last, mut worst_error) = (0, sim.tether_elements(), 0.0f64);
    sky::follow(&mut sim, &SLEW, 1.0, 610.0, |sim| {
        let o = sim.outputs();
        let counts = sim.tether_elements();
        changes += counts.iter().zip(&last).map(|(a, b)| a.abs_diff(*b)).sum::<usize>();
        last = counts.clone();
        // Mass: μ times the unstretched lengths (the drums hold the rest).
        common::assert_rope_mass_of_the_unstretched_lengths(sim, mu_t, mu_l, leash);
        let m = sim.model();
        for (j, &l) in o.tether_length_m.iter().enumerate() {
            let c = m.winches[j].cable;
            let lu = sim.element_unstretched_lengths_m(c);
            assert_eq!(lu.len(), counts[j]);
            // Every element but the winch's is the same rope all along: its
            // unstretched length stays an element's (up to the controller's
            // correction, spread over the tether: metres in 1300 m).
            for (e, &x) in lu.iter().enumerate().skip(1) {
                assert_eq!(x, lu[lu.len() - 1], "t = {}: tether {} element {e}", sim.time(), j + 1);
                assert!((x / element_m[j] - 1.0).abs() < 2e-2, "t = {}: tether {} element {e}: {x} m of {} m", sim.time(), j + 1, element_m[j]);
            }
            let first = lu[0];
            assert!((lu.iter().sum::<f64>() - l).abs() < 1e-9 * l, "the winch's element holds the rest");
            // Within the band (on the mesh length, checked every 0.1 s: the
            // 2 m/s winches move 0.2 m past it at most; the lag scales it by 2 % at most).
            let (lo, hi) = ((0.4 * element_m[j] - 0.25) * 0.98, (1.6 * element_m[j] + 0.25) * 1.02);
            assert!(first > lo && first < hi, "t = {}: tether {} winch element {first:.2} m of {:.2} m", sim.time(), j + 1, element_m[j]);
        }
        if sim.time() > 30.0 {
            worst_error = worst_error.max(o.focal_plane_error_m.hypot(o.out_of_plane_error_m));
        }
    })
    .unwrap();
    let end = sim.outputs().tether_length_m.clone();
    // ≈ 1300 → 800 / 1480 / 1480 m.
    assert!(end[0] < base[0] - 450.0 && end[1] > base[1] + 150.0, "{base:?} → {end:?}");
    let expect: Vec<usize> = (0..3).map(|j| count_after(10, element_m[j], end[j])).collect();
    assert_eq!(sim.tether_elements(), expect, "lengths {end:?}");
    assert_eq!(expect, vec![6, 11, 11]);
    assert_eq!(changes, 4 + 1 + 1, "one change at a time");
    // The feed-forward and PID hold the payload along the slew as on the fixed mesh (tests/tracking.rs: 5 cm).
    assert!(worst_error < 0.05, "peak error {worst_error:.4} m along the slew");
}

/// The slew from `t0` for 2 s in 50 ms steps (the pointing set with its
/// rate at each), `each` at every step's start and the end.
fn along_from(sim: &mut Simulator, t0: f64, mut each: impl FnMut(&mut Simulator)) {
    for k in 0..=40 {
        let (angles, rates) = SLEW.pointing_and_rate(sim.time());
        sim.set_pointing(angles, rates).unwrap();
        each(sim);
        if k < 40 {
            sim.advance_to(t0 + (k + 1) as f64 * 0.05).unwrap();
        }
    }
}

#[test]
fn an_element_added_or_removed_at_the_winch_does_not_move_the_payload() {
    // In 10 m/s of gusty wind along the slew: the same run with and without
    // the first changes of the mesh (elements removed and added), 2 s on.
    let mut sim = Simulator::new(remeshed(10.0, true)).unwrap();
    let mut before = sim.clone();
    let (mut merged, mut split) = (None, None);
    sky::follow(&mut sim, &SLEW, 0.5, 400.0, |sim| {
        if merged.is_some() && split.is_some() {
            return;
        }
        let (now, then) = (sim.tether_elements(), before.tether_elements());
        if now != then {
            let kind = if now[0] < then[0] {
                Some(&mut merged)
            } else if now[1] > then[1] {
                Some(&mut split)
            } else {
                None
            };
            if let Some(kind @ None) = kind {
                *kind = Some(before.clone());
            }
        }
        before = sim.clone();
    })
    .unwrap();
    for (what, start) in [("removed at winch 1", merged), ("added at winch 2", split)] {
        let mut a = start.unwrap_or_else(|| panic!("no element {what} along the slew"));
        // The gust field itself at every evaluation: a change of the mesh
        // starts the gusts' cubic pieces afresh, which moves the payload by
        // up to 2 mm over 2 s in this wind (the pieces' own error, not the mesh's).
        a.set_exact_gusts(true);
        let mut b = a.clone();
        b.hold_mesh(true);
        let (t0, mesh0, p0) = (a.time(), a.tether_elements(), a.outputs().payload_m);
        // The jump: up to 0.55 s after t0, at least 0.05 s past the change
        // (within the 0.5 s after t0); the drift: over 2 s, where two meshes
        // of the same tether (10 and 9, or 10 and 11 elements) respond to the
        // gusts apart.
        let (mut jump, mut drift) = (0.0f64, 0.0f64);
        let mut b_at = Vec::new();
        along_from(&mut b, t0, |b| b_at.push(b.outputs().payload_m));
        let mut k = 0;
        along_from(&mut a, t0, |a| {
            let d = (a.outputs().payload_m - b_at[k]).norm();
            if a.time() <= t0 + 0.55 {
                jump = jump.max(d);
            }
            drift = drift.max(d);
            k += 1;
        });
        let moved = (a.outputs().payload_m - p0).norm();
        assert_ne!(a.tether_elements(), mesh0, "{what}: the mesh changed in the run");
        assert_eq!(b.tether_elements(), mesh0, "{what}: held");
        assert!(jump < 1e-3, "{what}: the payload jumps {jump:.2e} m off the run with the mesh held");
        assert!(drift < 5e-3, "{what}: the payload drifts {drift:.2e} m off the run with the mesh held");
        // Not vacuous: the payload moved along the slew meanwhile.
        assert!(moved > 10.0 * drift && moved > 0.1, "{what}: moved {moved:.3} m");
        eprintln!("{what}: jump {jump:.2e} m, drift {drift:.2e} m over 2 s, payload moved {moved:.3} m");
    }
}

#[test]
fn an_fmu_state_carries_a_changed_mesh() {
    let params = [("tether.remesh", Val::B(true)), ("solver.method", Val::I(2)), ("controller.feed_forward", Val::B(true)), ("wind.onset", Val::R(0.0))];
    let f = Fmu::new("remesh-state");
    f.init_with(&params);
    let start = f.get_state();
    let r = [vr("pointing.zenith")];
    // Zenith at 0.25 deg/s: winch 1 reels in past an element's 0.6 within 60 s.
    assert_eq!(fmi2SetRealInputDerivatives(f.c, r.as_ptr(), 1, [1].as_ptr(), [0.25].as_ptr()), Fmi2Status::Ok);
    let mut t = 0.0;
    let run1 = f.run(&mut t, 0.1, 800);
    let st = f.get_state();
    let bytes = f.serialize(st);
    f.free_state(st);
    let json: serde_json::Value = serde_json::from_slice(&bytes).expect("JSON");
    let mesh: Vec<u64> = json["sim"]["tether_elements"].as_array().unwrap().iter().map(|v| v.as_u64().unwrap()).collect();
    assert!(mesh[0] < 10 && mesh[1] >= 10, "the mesh changed: {mesh:?}");
    let outputs: Vec<u64> = (1..=3).map(|j| f.real(&format!("winch{j}.elements")) as u64).collect();
    assert_eq!(outputs, mesh, "winchN.elements");
    let t_mid = t;
    let after = f.run(&mut t, 0.1, 20);
    // Into a fresh instance of the initial mesh: the run goes on bit for bit.
    let g = Fmu::new("remesh-state-2");
    g.init_with(&params);
    let (s, st2) = g.deserialize(&bytes);
    assert_eq!(s, Fmi2Status::Ok, "{:?}", g.lines());
    assert_eq!(fmi2SetFMUstate(g.c, st2), Fmi2Status::Ok, "{:?}", g.lines());
    let mut t2 = t_mid;
    assert_same(&g.run(&mut t2, 0.1, 20), &after, "a changed mesh restored from its serialisation");
    // Back to the initial mesh in the same instance: the run repeats.
    assert_eq!(fmi2SetFMUstate(f.c, start), Fmi2Status::Ok, "{:?}", f.lines());
    assert_eq!(fmi2SetRealInputDerivatives(f.c, r.as_ptr(), 1, [1].as_ptr(), [0.25].as_ptr()), Fmi2Status::Ok);
    let mut t3 = 0.0;
    assert_same(&f.run(&mut t3, 0.1, 800), &run1, "a rollback across the mesh's changes");
    // Meshes no instance of these parameters has: refused, nothing changes.
    let edit = |e: &dyn Fn(&mut serde_json::Value)| {
        let mut j = json.clone();
        e(&mut j);
        serde_json::to_vec(&j).unwrap()
    };
    let before = g.output_bits();
    let bad = [
        ("no elements", edit(&|j| j["sim"]["tether_elements"][0] = 0.into())),
        ("over the limit", edit(&|j| j["sim"]["tether_elements"][0] = 201.into())),
        ("a tether too few", edit(&|j| {
            j["sim"]["tether_elements"].as_array_mut().unwrap().pop();
        })),
        ("y of another mesh", edit(&|j| j["sim"]["tether_elements"][1] = (mesh[1] + 1).into())),
    ];
    for (what, data) in &bad {
        g.clear_log();
        let (s, st) = g.deserialize(data);
        assert_eq!(s, Fmi2Status::Ok, "{what}");
        assert_eq!(fmi2SetFMUstate(g.c, st), Fmi2Status::Error, "{what}");
        g.assert_logged(Fmi2Status::Error, &["fmi2SetFMUstate"]);
        assert_eq!(g.output_bits(), before, "{what}");
        g.free_state(st);
    }
    // A state whose parameters say "fixed mesh" but whose mesh has changed is
    // refused (the state carries its parameters: the instance's own mesh
    // setting plays no part, so a fixed-mesh instance takes the unedited one).
    let h = Fmu::new("fixed-mesh");
    h.init_with(&[("solver.method", Val::I(2))]);
    let fixed = edit(&|j| j["params"]["geometry"]["tether_remesh"] = false.into());
    let (s, st) = h.deserialize(&fixed);
    assert_eq!(s, Fmi2Status::Ok);
    assert_eq!(fmi2SetFMUstate(h.c, st), Fmi2Status::Error, "{:?}", h.lines());
    h.free_state(st);
    let (s, st) = h.deserialize(&bytes);
    assert_eq!(s, Fmi2Status::Ok);
    assert_eq!(fmi2SetFMUstate(h.c, st), Fmi2Status::Ok, "{:?}", h.lines());
    h.free_state(st);
    f.free_state(start);
    g.free_state(st2);
}

/// Largest real part of the closed loop's eigenvalues [1/s] at zenith 0 in
/// still air with the scenario-A PID, the mesh lengths' lag `follow_s` (none:
/// the paper's fixed proportions).
fn largest_growth_rate(follow_s: Option<f64>) -> f64 {
    let mut p = Params::scenario_a();
    p.wind.speed_m_s = 0.0;
    p.turbulence.enabled = false;
    p.geometry.tether_remesh = follow_s.is_some();
    let (mut plant, y, _) = linear::lar_operating_point(&p).unwrap();
    if let Some(s) = follow_s {
        plant.model.mesh_follow_s = s;
    }
    let steps = FdSteps::for_model(&plant.model);
    let ss = linear::linearise(&mut plant, &y, &steps).unwrap();
    modes::eigenvalues(&ss.a).unwrap().iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max)
}

#[test]
fn the_pid_at_the_drum_alone_drives_the_axial_modes_unstable_and_the_lagged_mesh_length_does_not() {
    let paper = largest_growth_rate(None);
    // A 10 ms lag: the winch's element takes nearly every correction.
    let at_drum = largest_growth_rate(Some(0.01));
    let lagged = largest_growth_rate(Some(tethered_aerostat::forcing::winch::REMESH_FOLLOW_S));
    eprintln!("largest growth rate: paper {paper:.4e}, at the drum {at_drum:.4e}, lagged {lagged:.4e} 1/s");
    // The paper's slow still-air mode (docs/linear.md): 0.019 1/s.
    assert!(paper > 0.0 && paper < 0.03, "{paper}");
    assert!(at_drum > 1.0, "the drum-side PID should destabilise the axial modes: {at_drum}");
    assert!((lagged - paper).abs() < 0.1 * paper, "lagged {lagged} against the paper's {paper}");
}
