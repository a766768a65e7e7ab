//! The FMI 2.0 C API, driven through the exported `extern "C"` functions as an
//! importer would: FMU-state snapshot, restore and serialisation.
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
// FMU state: snapshot, restore, serialise
// ---------------------------------------------------------------------------

#[test]
fn restoring_an_fmu_state_reproduces_the_trajectory_bit_for_bit() {
    let f = Fmu::new("rollback");
    f.init(); // scenario A: gusts and wind from 5 s
    let mut t = 0.0;
    f.run(&mut t, H, 600);
    let t6 = t;
    let mut st = f.get_state();
    let a = f.run(&mut t, H, 200);
    assert_eq!(fmi2SetFMUstate(f.c, st), Fmi2Status::Ok);
    assert_eq!(f.last_successful_time(), (Fmi2Status::Ok, t6));
    let mut t = t6;
    let b = f.run(&mut t, H, 200);
    assert_same(&a, &b, "re-stepping 6 s to 8 s after fmi2SetFMUstate");
    // The state can be set again, and fmi2GetFMUstate can overwrite it in place.
    assert_eq!(fmi2SetFMUstate(f.c, st), Fmi2Status::Ok);
    let mut t = t6;
    let c = f.run(&mut t, H, 100);
    assert_same(&a[..100], &c, "a second restore of the same state");
    let old = st;
    let t7 = t;
    // SAFETY: `st` is a state from this library.
    assert_eq!(unsafe { fmi2GetFMUstate(f.c, &mut st) }, Fmi2Status::Ok);
    assert_eq!(st, old, "fmi2GetFMUstate with a non-null state reuses it");
    f.run(&mut t, H, 50);
    assert_eq!(fmi2SetFMUstate(f.c, st), Fmi2Status::Ok);
    let mut t = t7;
    let d = f.run(&mut t, H, 100);
    assert_same(&a[100..], &d, "restore of a state taken at 7 s");
    f.free_state(st);
}

#[test]
fn a_serialised_fmu_state_reproduces_the_trajectory_in_the_same_and_another_instance() {
    let f = Fmu::new("origin");
    f.init();
    let mut t = 0.0;
    f.run(&mut t, H, 600);
    let t6 = t;
    let st = f.get_state();
    let bytes = f.serialize(st);
    let a = f.run(&mut t, H, 200);

    // Too small a buffer is refused.
    let mut small = vec![0u8; bytes.len() - 1];
    // SAFETY: `small.len()` writable bytes.
    assert_eq!(unsafe { fmi2SerializeFMUstate(f.c, st, small.as_mut_ptr().cast(), small.len()) }, Fmi2Status::Error);
    f.assert_logged(Fmi2Status::Error, &["fmi2SerializeFMUstate", "bytes"]);
    assert_eq!(fmi2SetFMUstate(f.c, st), Fmi2Status::Ok, "fmi2SetFMUstate recovers from the Error state");
    f.free_state(st);

    // Same instance.
    let (s, st2) = f.deserialize(&bytes);
    assert_eq!(s, Fmi2Status::Ok, "{:?}", f.lines());
    assert_eq!(f.serialize(st2), bytes, "serialisation is deterministic and round-trips");
    assert_eq!(fmi2SetFMUstate(f.c, st2), Fmi2Status::Ok);
    let mut t = t6;
    assert_same(&a, &f.run(&mut t, H, 200), "same instance, after deserialisation");
    f.free_state(st2);

    // A second instance, freshly instantiated with other (even structural) parameters.
    let g = Fmu::new("copy");
    assert_eq!(g.set(&[("tether.elements", Val::I(4)), ("wind.speed", Val::R(3.0))]), Fmi2Status::Ok);
    let (s, st3) = g.deserialize(&bytes);
    assert_eq!(s, Fmi2Status::Ok, "{:?}", g.lines());
    assert_eq!(fmi2SetFMUstate(g.c, st3), Fmi2Status::Ok, "{:?}", g.lines());
    assert_eq!(g.integer("tether.elements"), 10);
    let mut t = t6;
    assert_same(&a, &g.run(&mut t, H, 200), "second instance, after deserialisation");
    g.free_state(st3);

    // A third, initialised one with another structure: the state replaces it entirely.
    let k = Fmu::new("copy-initialised");
    k.init_with(&[("tether.elements", Val::I(3))]);
    let (s, st4) = k.deserialize(&bytes);
    assert_eq!(s, Fmi2Status::Ok);
    assert_eq!(fmi2SetFMUstate(k.c, st4), Fmi2Status::Ok, "{:?}", k.lines());
    let mut t = t6;
    assert_same(&a, &k.run(&mut t, H, 200), "initialised instance of another structure, after deserialisation");
    k.free_state(st4);
}

#[test]
fn deserialising_into_an_existing_state_overwrites_it_in_place() {
    // Other copies of the importer's FMUstate pointer must stay valid.
    let f = Fmu::new("in-place");
    f.init();
    let mut t = 0.0;
    f.run(&mut t, H, 300);
    let saved = f.get_state();
    let bytes = f.serialize(saved);
    f.free_state(saved);
    f.run(&mut t, H, 100);
    let mut st = f.get_state();
    let alias = st;
    // SAFETY: `bytes` is a serialised state; `st` points to one of ours.
    assert_eq!(unsafe { fmi2DeSerializeFMUstate(f.c, bytes.as_ptr().cast(), bytes.len(), &mut st) }, Fmi2Status::Ok);
    assert_eq!(st, alias, "the state was reallocated");
    assert_eq!(f.serialize(alias), bytes, "the alias sees the deserialised state");
    f.free_state(st);
}

#[test]
fn a_state_saved_in_initialization_mode_restores_into_initialization_mode() {
    let f = Fmu::new("phase");
    assert_eq!(fmi2SetupExperiment(f.c, FMI2_FALSE, 0.0, 0.0, FMI2_FALSE, 0.0), Fmi2Status::Ok);
    assert_eq!(fmi2EnterInitializationMode(f.c), Fmi2Status::Ok);
    let st = f.get_state();
    assert_eq!(fmi2ExitInitializationMode(f.c), Fmi2Status::Ok);
    assert_eq!(f.step(0.0, H), Fmi2Status::Ok);
    assert_eq!(fmi2SetFMUstate(f.c, st), Fmi2Status::Ok);
    // Back in initialisation mode: exiting it is legal again, stepping is not yet.
    assert_eq!(f.step(0.0, H), Fmi2Status::Error);
    assert_eq!(fmi2SetFMUstate(f.c, st), Fmi2Status::Ok);
    assert_eq!(fmi2ExitInitializationMode(f.c), Fmi2Status::Ok);
    assert_eq!(f.step(0.0, H), Fmi2Status::Ok);
    f.free_state(st);
}

#[test]
fn a_corrupted_or_foreign_fmu_state_is_rejected() {
    let f = Fmu::new("victim");
    f.init_with(CALM_FAST);
    let mut t = 0.0;
    f.run(&mut t, H, 50);
    let st = f.get_state();
    let bytes = f.serialize(st);
    let before = f.output_bits();
    let json: serde_json::Value = serde_json::from_slice(&bytes).expect("the serialised state is JSON");
    let edit = |e: fn(&mut serde_json::Value)| {
        let mut j = json.clone();
        e(&mut j);
        serde_json::to_vec(&j).unwrap()
    };

    // Rejected by fmi2DeSerializeFMUstate.
    let header: Vec<(&str, Vec<u8>, &str)> = vec![
        ("empty", Vec::new(), "not a TetheredAerostat state"),
        ("truncated", bytes[..bytes.len() / 2].to_vec(), "not a TetheredAerostat state"),
        ("garbage", vec![0xff, 0x00, 0x13, 0x37, b'{', 0x80], "not a TetheredAerostat state"),
        ("other JSON", br#"{"model": "Other", "answer": 42}"#.to_vec(), "not a TetheredAerostat state"),
        ("another GUID", edit(|j| j["guid"] = "{00000000-0000-0000-0000-000000000000}".into()), "another model or version"),
        // The previous format (3) held the nodes interleaved and in another order.
        ("the previous format", edit(|j| j["format"] = (STATE_FORMAT - 1).into()), "another model or version"),
        ("another model", edit(|j| j["model"] = "BouncingBall".into()), "another model or version"),
    ];
    for (what, data, needle) in &header {
        f.clear_log();
        let mut out: Fmi2FmuState = null_mut();
        let p = if data.is_empty() { c"".as_ptr() } else { data.as_ptr().cast() };
        // SAFETY: `data.len()` readable bytes; a writable state pointer.
        let s = unsafe { fmi2DeSerializeFMUstate(f.c, p, data.len(), &mut out) };
        assert_eq!(s, Fmi2Status::Error, "{what}");
        assert!(out.is_null(), "{what}: no state must be returned");
        f.assert_logged(Fmi2Status::Error, &["fmi2DeSerializeFMUstate", needle]);
        assert_eq!(f.output_bits(), before, "{what}");
    }

    // Well-formed, right header, but not a state of this model's size or with bad values:
    // rejected by fmi2SetFMUstate, which leaves the instance as it was.
    let body: Vec<(&str, Vec<u8>)> = vec![
        ("short y", edit(|j| {
            j["sim"]["y"].as_array_mut().unwrap().pop();
        })),
        ("other mesh", edit(|j| j["params"]["geometry"]["tether_elements"] = 5.into())),
        ("invalid parameter", edit(|j| j["params"]["geometry"]["leash_length_m"] = (-1.0).into())),
        ("invalid tunable", edit(|j| j["sim"]["wind"]["speed_m_s"] = (-3.0).into())),
        ("too few payouts", edit(|j| {
            j["sim"]["payout_m"].as_array_mut().unwrap().pop();
        })),
    ];
    for (what, data) in &body {
        f.clear_log();
        let (s, bad) = f.deserialize(data);
        assert_eq!(s, Fmi2Status::Ok, "{what}: {:?}", f.lines());
        assert_eq!(fmi2SetFMUstate(f.c, bad), Fmi2Status::Error, "{what}");
        f.assert_logged(Fmi2Status::Error, &["fmi2SetFMUstate"]);
        assert_eq!(f.output_bits(), before, "{what}");
        f.free_state(bad);
    }

    // The genuine state still restores, and the run goes on as if nothing happened.
    assert_eq!(fmi2SetFMUstate(f.c, st), Fmi2Status::Ok);
    let mut traj = reference_run("reference", CALM_FAST, H, 50);
    let mut t2 = t;
    traj.extend(f.run(&mut t2, H, 50));
    assert_same(&traj, &reference_run("reference", CALM_FAST, H, 100), "run after rejected states");
    f.free_state(st);
}
