//! The FMI 2.0 C API, driven through the exported `extern "C"` functions as an
//! importer would: logging and the communication step.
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
// Logging
// ---------------------------------------------------------------------------

const CATEGORY_NAMES: [&str; 4] = ["logStatusError", "logStatusWarning", "logEvents", "logAll"];

#[test]
fn debug_logging_categories_are_honoured() {
    // loggingOn: events and every call are logged, under the declared categories.
    let f = Fmu::new("verbose");
    f.init();
    f.step(0.0, H);
    let lines = f.lines();
    assert!(lines.iter().any(|l| l.category == "logEvents" && l.message.contains("instantiated")));
    assert!(lines.iter().any(|l| l.category == "logAll" && l.message.contains("fmi2DoStep")));
    assert!(lines.iter().all(|l| CATEGORY_NAMES.contains(&l.category.as_str())), "{lines:?}");

    // Unknown category: a warning naming it; the run goes on.
    let cat = CString::new("logEverything").unwrap();
    // SAFETY: one valid category string.
    assert_eq!(unsafe { fmi2SetDebugLogging(f.c, FMI2_TRUE, 1, [cat.as_ptr()].as_ptr()) }, Fmi2Status::Warning);
    f.assert_logged(Fmi2Status::Warning, &["fmi2SetDebugLogging", "logEverything"]);
    assert_eq!(f.step(H, H), Fmi2Status::Ok);

    // loggingOn = false: errors still reach the importer, events and calls do not.
    let q = Fmu::with_logging("quiet", false);
    q.init();
    assert_eq!(q.step(0.0, H), Fmi2Status::Ok);
    assert!(q.lines().is_empty(), "{:?}", q.lines());
    assert_eq!(q.step(5.0, H), Fmi2Status::Error);
    q.assert_logged(Fmi2Status::Error, &["fmi2DoStep"]);
    assert!(q.lines().iter().all(|l| l.category == "logStatusError"), "{:?}", q.lines());

    // One category switched on by name.
    q.clear_log();
    let ev = CString::new("logEvents").unwrap();
    // SAFETY: one valid category string.
    assert_eq!(unsafe { fmi2SetDebugLogging(q.c, FMI2_TRUE, 1, [ev.as_ptr()].as_ptr()) }, Fmi2Status::Ok);
    assert_eq!(fmi2Reset(q.c), Fmi2Status::Ok);
    let lines = q.lines();
    assert!(lines.iter().any(|l| l.category == "logEvents" && l.message.contains("reset")), "{lines:?}");
    assert!(lines.iter().all(|l| l.category == "logEvents"), "logAll is still off: {lines:?}");

    // Everything off: an illegal call returns fmi2Error and logs nothing at all.
    // SAFETY: zero categories.
    assert_eq!(unsafe { fmi2SetDebugLogging(q.c, FMI2_FALSE, 0, null()) }, Fmi2Status::Ok);
    q.clear_log();
    assert_eq!(q.step(0.0, H), Fmi2Status::Error);
    assert_eq!(fmi2ExitInitializationMode(q.c), Fmi2Status::Error);
    assert!(q.lines().is_empty(), "logging is off for every category: {:?}", q.lines());

    // And back on for errors only.
    let err = CString::new("logStatusError").unwrap();
    // SAFETY: one valid category string.
    assert_eq!(unsafe { fmi2SetDebugLogging(q.c, FMI2_TRUE, 1, [err.as_ptr()].as_ptr()) }, Fmi2Status::Ok);
    assert_eq!(q.step(0.0, H), Fmi2Status::Error);
    q.assert_illegal("fmi2DoStep");
}

#[test]
fn log_messages_never_contain_a_raw_percent() {
    // A category name the importer chose, echoed in the error message.
    let f = Fmu::new("percent");
    let cat = CString::new("log%s%n%%d").unwrap();
    // SAFETY: one valid category string.
    assert_eq!(unsafe { fmi2SetDebugLogging(f.c, FMI2_TRUE, 1, [cat.as_ptr()].as_ptr()) }, Fmi2Status::Warning);
    f.assert_logged(Fmi2Status::Warning, &["fmi2SetDebugLogging", "log"]);

    // A GUID the importer passed, echoed by fmi2Instantiate.
    let rec = Box::new(Recorder::default());
    let cb = callbacks(&*rec);
    let g = CString::new("{%s%s%s%n}").unwrap();
    // SAFETY: valid strings and callbacks.
    let c = unsafe { fmi2Instantiate(c"pct".as_ptr(), 1, g.as_ptr(), null(), &cb, FMI2_FALSE, FMI2_TRUE) };
    assert!(c.is_null());
    assert_lines(&rec.lines(), Fmi2Status::Error, &["wrong GUID"]);

    // An instance name with '%' still logs '%'-free messages.
    let p = Fmu::new("100%-instance");
    p.init();
    assert_eq!(p.set1("leash.length", Val::R(-100.0)), Fmi2Status::Error);
    p.assert_logged(Fmi2Status::Error, &["leash.length"]);
}

// ---------------------------------------------------------------------------
// The communication step
// ---------------------------------------------------------------------------

#[test]
fn variable_communication_steps_end_exactly_at_t_plus_h() {
    let f = Fmu::new("variable");
    f.init_with(CALM_FAST);
    let steps = [0.0137, 0.05, 0.0003, 0.1234, 0.001, 0.0071, 1e-13, 0.2, 0.0999, 0.00101];
    let mut t = 0.0;
    for (k, &h) in steps.iter().cycle().take(40).enumerate() {
        assert_eq!(f.step(t, h), Fmi2Status::Ok, "step {k}: t = {t}, h = {h}: {:?}", f.lines());
        t += h;
        let (s, last) = f.last_successful_time();
        assert_eq!(s, Fmi2Status::Ok);
        assert_eq!(last.to_bits(), t.to_bits(), "step {k} ended at {last}, not at t + h = {t}");
    }
    assert!(f.outputs().iter().all(|x| x.is_finite()));

    // A master that computes its points as k * h rather than by accumulation is
    // off by an ulp or so; that is accepted.
    let g = Fmu::new("grid");
    g.init_with(CALM_FAST);
    let mut acc = 0.0;
    for _ in 0..10 {
        acc += 0.1;
    }
    assert_ne!(acc, 1.0);
    for k in 0..10 {
        assert_eq!(g.step(k as f64 * 0.1, 0.1), Fmi2Status::Ok, "k = {k}: {:?}", g.lines());
    }
    assert_eq!(g.step(acc, 0.1), Fmi2Status::Ok, "an accumulated point an ulp away from the FMU's time");
}

#[test]
fn a_mismatched_communication_point_or_a_bad_step_is_rejected() {
    for (what, t, h) in [
        ("ahead", 0.5 + 0.005, H),
        ("behind", 0.5 - 0.001, H),
        ("repeated", 0.49, H),
        ("zero h", 0.5, 0.0),
        ("negative h", 0.5, -0.01),
        ("NaN h", 0.5, f64::NAN),
        ("infinite h", 0.5, f64::INFINITY),
        ("NaN t", f64::NAN, H),
    ] {
        let f = Fmu::new("mismatch");
        f.init_with(CALM_FAST);
        let mut t0 = 0.0;
        f.run(&mut t0, H, 50);
        let before = f.output_bits();
        assert_eq!(f.step(t, h), Fmi2Status::Error, "{what}");
        f.assert_logged(Fmi2Status::Error, &["fmi2DoStep"]);
        assert_eq!(f.output_bits(), before, "{what}: a rejected step moved the state");
    }

    // A bad experiment interval.
    for (start, stop) in [(1.0, Some(0.5)), (f64::NAN, None), (0.0, Some(f64::NAN)), (0.0, Some(f64::NEG_INFINITY))] {
        let f = Fmu::new("interval");
        let s = fmi2SetupExperiment(f.c, FMI2_FALSE, 0.0, start, stop.is_some() as Fmi2Boolean, stop.unwrap_or(0.0));
        assert_eq!(s, Fmi2Status::Error, "[{start}, {stop:?}]");
        f.assert_logged(Fmi2Status::Error, &["fmi2SetupExperiment", "time interval"]);
    }

    // An infinite stop time is an open-ended run, not an error.
    let f = Fmu::new("open-ended");
    assert_eq!(fmi2SetupExperiment(f.c, FMI2_FALSE, 0.0, 0.0, FMI2_TRUE, f64::INFINITY), Fmi2Status::Ok);

    // Past the stop time of fmi2SetupExperiment.
    let f = Fmu::new("stop");
    assert_eq!(f.set(CALM_FAST), Fmi2Status::Ok);
    f.init_at(0.0, Some(0.5));
    let mut t = 0.0;
    f.run(&mut t, 0.1, 5);
    assert_eq!(f.step(t, 0.1), Fmi2Status::Error);
    f.assert_logged(Fmi2Status::Error, &["fmi2DoStep", "stop time"]);

    // A start time other than 0 is the FMU's time after initialisation.
    let f = Fmu::new("start");
    assert_eq!(f.set(CALM_FAST), Fmi2Status::Ok);
    f.init_at(3.0, None);
    assert_eq!(f.last_successful_time(), (Fmi2Status::Ok, 3.0));
    assert_eq!(f.step(3.0, 0.25), Fmi2Status::Ok, "{:?}", f.lines());
    assert_eq!(f.last_successful_time(), (Fmi2Status::Ok, 3.25));
    assert_eq!(f.step(0.0, 0.25), Fmi2Status::Error);
}

#[test]
fn variable_and_fixed_communication_steps_agree_closely() {
    // Same physics, different sub-step splits (the variable grid adds short
    // RK4 steps before each communication point). RK4's local error at 1 ms
    // on motions of a few Hz is ~(2 pi f dt)^5 ~ 1e-10 relative, so the two
    // runs agree to ~1e-10 relative (observed: 1e-10 m on positions, 4e-11
    // relative on tensions). The bound 1e-8 relative leaves a 100x margin and
    // still catches a communication point missed by a fraction of a solver
    // step (a tension moves ~1e-6 relative per millisecond here).
    let fixed = Fmu::new("fixed");
    fixed.init_with(CALM_FAST);
    let mut t = 0.0;
    fixed.run(&mut t, 0.02, 100); // to 2 s
    let var = Fmu::new("var");
    var.init_with(CALM_FAST);
    let mut t = 0.0;
    for &h in [0.0137, 0.05, 0.0311, 0.1234, 0.0071].iter().cycle() {
        let h = if t + h >= 2.0 { 2.0 - t } else { h };
        assert_eq!(var.step(t, h), Fmi2Status::Ok);
        t += h;
        if t >= 2.0 {
            break;
        }
    }
    let (a, b) = (fixed.outputs(), var.outputs());
    let names: Vec<&str> = output_vrs().iter().map(|&r| Variant::PAPER.table()[r as usize].name).collect();
    for ((x, y), name) in a.iter().zip(&b).zip(names).filter(|(_, n)| !is_step_history(n)) {
        assert!((x - y).abs() <= 1e-8 * x.abs().max(1.0), "{name}: fixed steps {x}, variable steps {y}");
    }
}
