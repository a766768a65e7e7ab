//! The FMI 2.0 C API, driven through the exported `extern "C"` functions as an
//! importer would: divergence, forces on demand, reset.
//!
//! Runs are a few simulated seconds; trajectories are compared bit for bit on
//! the f64 bits of every output after every communication step.
#![allow(unused_imports)]

mod fmi2_common;

use fmi2_common::*;
use std::ffi::{CString, c_int};
use std::ptr::{null, null_mut};
use tethered_aerostat::fmi2::types::*;
use tethered_aerostat::fmu::Status;
use tethered_aerostat::fmu::instance::{STATE_FORMAT, mask};
use tethered_aerostat::fmu::variables::{self, Variant};

// ---------------------------------------------------------------------------
// Divergence
// ---------------------------------------------------------------------------

/// Steps until a step fails, then checks the failure: fmi2Discard or fmi2Error
/// with a log line, fmi2LastSuccessfulTime inside the failed step, finite
/// outputs, and those outputs are the state at the last successful time: rolling
/// back to the start of the failed step and stepping exactly to that time
/// reproduces them.
fn check_divergence(f: &Fmu, h: f64, max: usize) {
    let mut before = f.get_state();
    let mut t = 0.0;
    let status = loop {
        assert!(t < max as f64 * h, "no divergence within {max} steps of {h} s: {:?}", f.lines().last());
        // SAFETY: `before` is a state from this library, overwritten in place.
        assert_eq!(unsafe { fmi2GetFMUstate(f.c, &mut before) }, Fmi2Status::Ok);
        let s = f.step(t, h);
        if s != Fmi2Status::Ok {
            break s;
        }
        t += h;
    };
    assert!(matches!(status, Fmi2Status::Discard | Fmi2Status::Error), "a diverging step returned {status:?}");
    f.assert_logged(status, &["fmi2DoStep", "diverged"]);
    let (st, last) = f.last_successful_time();
    assert_eq!(st, Fmi2Status::Ok, "{:?}", f.lines());
    assert!(last >= t && last < t + h, "fmi2LastSuccessfulTime {last} outside the failed step [{t}, {})", t + h);
    let out = f.outputs();
    assert!(out.iter().all(|x| x.is_finite()), "outputs after divergence must be finite: {out:?}");

    let g = Fmu::new("replay");
    assert_eq!(fmi2SetFMUstate(g.c, before), Fmi2Status::Ok);
    if last > t {
        assert_eq!(g.step(t, last - t), Fmi2Status::Ok, "the state up to the last successful time is good: {:?}", g.lines());
    }
    // (The extremes over a step are of that step's history: the failed one's
    // and the replay's differ.)
    let names: Vec<&str> = output_vrs().iter().map(|&r| Variant::PAPER.table()[r as usize].name).collect();
    for (k, ((x, y), name)) in out.iter().zip(g.outputs()).zip(names).enumerate().filter(|(_, (_, n))| !is_step_history(n)) {
        assert!((x - y).abs() <= 1e-9 * x.abs().max(1.0), "output #{k} ({name}) after the failed step is {x}, at the last successful time {y}");
    }
    g.free_state(before);
}

#[test]
fn a_diverging_simulation_is_reported_with_the_last_good_time() {
    // A destabilising derivative gain, set after initialisation (a tunable).
    // Unlimited winches: their rate limits would hold the run-away back.
    let unlimited = with(CALM_FAST, &[("winch.limits", Val::B(false))]);
    let f = Fmu::new("kd");
    f.init_with(&unlimited);
    assert_eq!(f.set1("controller.kd", Val::R(-1.0e3)), Fmi2Status::Ok);
    check_divergence(&f, H, 500);
    // No further steps until the master rolls back or resets.
    let (_, last) = f.last_successful_time();
    assert_eq!(f.step(last, H), Fmi2Status::Error);
    f.assert_illegal("fmi2DoStep");
    assert_eq!(fmi2Reset(f.c), Fmi2Status::Ok);

    // An absurd solver step.
    let f = Fmu::new("step");
    f.init_with(UNSTABLE);
    check_divergence(&f, 0.5, 10);
    assert_eq!(fmi2Terminate(f.c), Fmi2Status::Ok, "fmi2Terminate is allowed after a failed step");

    // Rolling back from a failed step to a saved state and lowering the gain recovers the run.
    let f = Fmu::new("rollback");
    f.init_with(&unlimited);
    let saved = f.get_state();
    assert_eq!(f.set1("controller.kd", Val::R(-1.0e3)), Fmi2Status::Ok);
    let (s, _) = step_until_failure(&f, H, 500);
    assert_ne!(s, Fmi2Status::Ok);
    assert_eq!(fmi2SetFMUstate(f.c, saved), Fmi2Status::Ok);
    assert_eq!(f.real("controller.kd"), 2.0, "the FMU state carries the tunables");
    let mut t = 0.0;
    assert_same(&f.run(&mut t, H, 100), &reference_run("reference", CALM_FAST, H, 100), "run after rolling back a divergence");
    f.free_state(saved);
}

// ---------------------------------------------------------------------------
// fmi2Reset
// ---------------------------------------------------------------------------


/// The tensions take an evaluation of the forces, made only when one of
/// them is read (a reader of positions alone does not pay for it). What the
/// laziness must not change: whichever is read first, and whether anything
/// is read at all, every value and the trajectory are the same, and no
/// force output is a leftover NaN. (That the evaluation is skipped is
/// measured, not tested: benches/README.md.)
#[test]
fn forces_computed_on_demand_equal_forces_read_first() {
    // The tensions, and the tether lengths (of the controller, computed
    // without the forces: read right after a position, they must be the same).
    const FOLLOWERS: [&str; 7] = ["winch1.tension", "winch2.tension", "winch3.tension", "winch1.length", "winch2.length", "winch3.length", "leash.tension"];
    let (positions_first, forces_first, silent) = (Fmu::new("positions first"), Fmu::new("forces first"), Fmu::new("reads nothing"));
    for f in [&positions_first, &forces_first, &silent] {
        f.init_with(GUSTY);
    }
    let mut t = 0.0;
    for k in 0..120 {
        for f in [&positions_first, &forces_first, &silent] {
            assert_eq!(f.step(t, H), Fmi2Status::Ok);
        }
        t += H;
        if k % 7 == 6 {
            continue; // now and then nothing is read
        }
        let z = positions_first.real("payload.z");
        let length_alone = positions_first.real("winch1.length");
        let a: Vec<f64> = FOLLOWERS.iter().map(|n| positions_first.real(n)).collect();
        let b: Vec<f64> = FOLLOWERS.iter().map(|n| forces_first.real(n)).collect();
        assert_eq!(length_alone.to_bits(), b[3].to_bits(), "winch1.length without the forces, at step {k}");
        assert_eq!(forces_first.real("payload.z").to_bits(), z.to_bits(), "payload.z at step {k}");
        assert!(a.iter().all(|v| v.is_finite() && *v > 0.0), "step {k}: {a:?}");
        assert_eq!(a.iter().map(|v| v.to_bits()).collect::<Vec<_>>(), b.iter().map(|v| v.to_bits()).collect::<Vec<_>>(), "forces at step {k}");
    }
    assert_eq!(silent.output_bits(), positions_first.output_bits(), "reading changed the trajectory");
}

#[test]
fn a_run_after_reset_is_bit_identical_to_the_first() {
    let f = Fmu::new("reset");
    f.init_with(GUSTY);
    let mut t = 0.0;
    let first = f.run(&mut t, H, 200);
    assert_eq!(fmi2Terminate(f.c), Fmi2Status::Ok);
    assert_eq!(fmi2Reset(f.c), Fmi2Status::Ok);
    f.init_with(GUSTY);
    let mut t = 0.0;
    assert_same(&f.run(&mut t, H, 200), &first, "run after fmi2Reset");

    // Reset restores the defaults: a run without setting anything is the default run.
    assert_eq!(fmi2Reset(f.c), Fmi2Status::Ok);
    f.init();
    assert_eq!(f.real("wind.speed"), 10.0);
    assert_eq!(f.integer("turbulence.seed"), 1);
    let mut t = 0.0;
    assert_same(&f.run(&mut t, H, 100), &reference_run("fresh", &[], H, 100), "default run after fmi2Reset");

    // Reset from the middle of a run, from a failed step and from the Error state.
    assert_eq!(fmi2Reset(f.c), Fmi2Status::Ok);
    f.init_with(UNSTABLE);
    assert_ne!(step_until_failure(&f, 0.5, 10).0, Fmi2Status::Ok);
    assert_eq!(fmi2Reset(f.c), Fmi2Status::Ok);
    assert_eq!(fmi2ExitInitializationMode(f.c), Fmi2Status::Error); // -> Error state
    assert_eq!(fmi2Reset(f.c), Fmi2Status::Ok);
    f.init_with(GUSTY);
    let mut t = 0.0;
    assert_same(&f.run(&mut t, H, 200), &first, "run after resets from failed and error states");
}
