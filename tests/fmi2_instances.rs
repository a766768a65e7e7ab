//! The FMI 2.0 C API, driven through the exported `extern "C"` functions as an
//! importer would: independent instances (interleaved and threaded) and panics.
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
// Independent instances
// ---------------------------------------------------------------------------

fn params_a() -> Vec<(&'static str, Val)> {
    GUSTY.to_vec()
}

fn params_b() -> Vec<(&'static str, Val)> {
    vec![
        ("wind.onset", Val::R(0.3)),
        ("wind.speed", Val::R(16.0)),
        ("wind.direction", Val::R(40.0)),
        ("turbulence.seed", Val::I(11)),
        ("controller.kp", Val::R(2.0)),
        ("tether.elements", Val::I(6)),
        ("payload.zenith", Val::R(20.0)),
    ]
}

#[test]
fn two_instances_stepped_alternately_match_each_alone() {
    let (pa, pb) = (params_a(), params_b());
    let alone_a = reference_run("a", &pa, H, 150);
    let alone_b = reference_run("b", &pb, H, 150);
    assert_ne!(alone_a.last(), alone_b.last(), "the two parameter sets must give different runs");
    let fa = Fmu::new("a");
    let fb = Fmu::new("b");
    assert_eq!(fa.set(&pa), Fmi2Status::Ok);
    fb.init_with(&pb); // b is initialised while a is still being configured
    fa.init();
    let (mut ta, mut tb) = (0.0, 0.0);
    let (mut ra, mut rb) = (Vec::new(), Vec::new());
    for _ in 0..150 {
        ra.extend(fa.run(&mut ta, H, 1));
        rb.extend(fb.run(&mut tb, H, 1));
    }
    assert_same(&ra, &alone_a, "instance a interleaved with b");
    assert_same(&rb, &alone_b, "instance b interleaved with a");
    assert!(fa.lines().iter().all(|l| l.instance == "a") && fb.lines().iter().all(|l| l.instance == "b"), "each instance logs to its own environment");
}

#[test]
fn two_instances_in_two_threads_match_each_alone() {
    let (pa, pb) = (params_a(), params_b());
    let alone_a = reference_run("a", &pa, H, 150);
    let alone_b = reference_run("b", &pb, H, 150);
    // Each run takes tens of milliseconds, thread start-up microseconds: the two overlap.
    let run = |name: &str, p: &[(&str, Val)]| {
        let f = Fmu::new(name);
        f.init_with(p);
        let mut t = 0.0;
        f.run(&mut t, H, 150)
    };
    let (ra, rb) = std::thread::scope(|s| {
        let ha = s.spawn(|| run("a", &pa));
        let hb = s.spawn(|| run("b", &pb));
        (ha.join().unwrap(), hb.join().unwrap())
    });
    assert_same(&ra, &alone_a, "instance a in a thread");
    assert_same(&rb, &alone_b, "instance b in a thread");
}

// ---------------------------------------------------------------------------
// Panics
// ---------------------------------------------------------------------------

#[test]
fn a_panic_becomes_fmi2fatal_and_only_free_instance_remains() {
    let f = Fmu::new("panicky");
    f.init();
    f.clear_log();
    // SAFETY: a live instance.
    let s = unsafe { guarded(f.c, "fmi2Test", mask::RESET, |_| panic!("boom {}", 42)) };
    assert_eq!(s, Fmi2Status::Fatal);
    f.assert_logged(Fmi2Status::Fatal, &["fmi2Test", "panic", "boom 42"]);
    assert!(f.lines().iter().all(|l| l.category == "logStatusError" || l.status != Fmi2Status::Fatal as c_int));

    let donor = Fmu::new("donor");
    donor.init();
    let st = donor.get_state();
    // SAFETY (all closures): valid arguments; only the instance's state is wrong.
    let after: Vec<(&str, BoundCall<'_>)> = vec![
        ("fmi2DoStep", Box::new(|| f.step(0.0, H))),
        ("fmi2Reset", Box::new(|| fmi2Reset(f.c))),
        ("fmi2Terminate", Box::new(|| fmi2Terminate(f.c))),
        ("fmi2GetReal", Box::new(|| unsafe { fmi2GetReal(f.c, [vr("payload.x")].as_ptr(), 1, &mut 0.0) })),
        ("fmi2SetReal", Box::new(|| unsafe { fmi2SetReal(f.c, [vr("wind.speed")].as_ptr(), 1, &1.0) })),
        ("fmi2SetDebugLogging", Box::new(|| unsafe { fmi2SetDebugLogging(f.c, FMI2_TRUE, 0, null()) })),
        ("fmi2GetFMUstate", Box::new(|| unsafe { fmi2GetFMUstate(f.c, &mut null_mut()) })),
        ("fmi2SetFMUstate", Box::new(|| fmi2SetFMUstate(f.c, st))),
        ("fmi2GetRealStatus", Box::new(|| unsafe { fmi2GetRealStatus(f.c, 2, &mut 0.0) })),
    ];
    for (name, call) in &after {
        assert_eq!(call(), Fmi2Status::Error, "{name} after fmi2Fatal");
        f.assert_illegal(name);
    }
    // A second panic does not crash either.
    // SAFETY: a live instance.
    assert_eq!(unsafe { guarded(f.c, "fmi2Test", u32::MAX, |_| panic!("again")) }, Fmi2Status::Fatal);
    drop(after);
    drop(f); // fmi2FreeInstance
    donor.free_state(st);
}
