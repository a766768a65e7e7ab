//! The FMI 2.0 C API, driven through the exported `extern "C"` functions as an
//! importer would: null pointers, bad value references, bad values and declared ranges, unsupported functions.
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
// Null pointers, null components, bad value references
// ---------------------------------------------------------------------------

#[test]
fn null_pointers_are_errors_with_a_log_line() {
    let x = [vr("payload.x")];
    let n = [vr("tether.elements")];
    let b = [vr("turbulence.enabled")];
    // SAFETY (all closures): every pointer is valid except the one under test, which is null.
    let cases: Vec<(&str, ApiCall<'_>, &str)> = vec![
        ("GetReal vr", Box::new(|f| unsafe { fmi2GetReal(f.c, null(), 1, &mut 0.0) }), "fmi2GetReal: vr is a null pointer"),
        ("GetReal value", Box::new(|f| unsafe { fmi2GetReal(f.c, x.as_ptr(), 1, null_mut()) }), "fmi2GetReal: value is a null pointer"),
        ("GetInteger vr", Box::new(|f| unsafe { fmi2GetInteger(f.c, null(), 1, &mut 0) }), "fmi2GetInteger: vr is a null pointer"),
        ("GetInteger value", Box::new(|f| unsafe { fmi2GetInteger(f.c, n.as_ptr(), 1, null_mut()) }), "fmi2GetInteger: value is a null pointer"),
        ("GetBoolean vr", Box::new(|f| unsafe { fmi2GetBoolean(f.c, null(), 1, &mut 0) }), "fmi2GetBoolean: vr is a null pointer"),
        ("GetBoolean value", Box::new(|f| unsafe { fmi2GetBoolean(f.c, b.as_ptr(), 1, null_mut()) }), "fmi2GetBoolean: value is a null pointer"),
        ("GetString vr", Box::new(|f| unsafe { fmi2GetString(f.c, null(), 1, null_mut()) }), "fmi2GetString: vr is a null pointer"),
        ("SetReal vr", Box::new(|f| unsafe { fmi2SetReal(f.c, null(), 1, &1.0) }), "fmi2SetReal: vr is a null pointer"),
        ("SetReal value", Box::new(|f| unsafe { fmi2SetReal(f.c, x.as_ptr(), 1, null()) }), "fmi2SetReal: value is a null pointer"),
        ("SetInteger vr", Box::new(|f| unsafe { fmi2SetInteger(f.c, null(), 1, &1) }), "fmi2SetInteger: vr is a null pointer"),
        ("SetInteger value", Box::new(|f| unsafe { fmi2SetInteger(f.c, n.as_ptr(), 1, null()) }), "fmi2SetInteger: value is a null pointer"),
        ("SetBoolean vr", Box::new(|f| unsafe { fmi2SetBoolean(f.c, null(), 1, &1) }), "fmi2SetBoolean: vr is a null pointer"),
        ("SetBoolean value", Box::new(|f| unsafe { fmi2SetBoolean(f.c, b.as_ptr(), 1, null()) }), "fmi2SetBoolean: value is a null pointer"),
        ("SetString vr", Box::new(|f| unsafe { fmi2SetString(f.c, null(), 1, null()) }), "fmi2SetString: vr is a null pointer"),
        ("SetDebugLogging categories", Box::new(|f| unsafe { fmi2SetDebugLogging(f.c, FMI2_TRUE, 1, null()) }), "fmi2SetDebugLogging: categories is a null pointer"),
        ("SetDebugLogging category", Box::new(|f| unsafe { fmi2SetDebugLogging(f.c, FMI2_TRUE, 1, [null()].as_ptr()) }), "fmi2SetDebugLogging: a category is a null pointer"),
        ("GetFMUstate", Box::new(|f| unsafe { fmi2GetFMUstate(f.c, null_mut()) }), "fmi2GetFMUstate: FMUstate is a null pointer"),
        ("SetFMUstate", Box::new(|f| fmi2SetFMUstate(f.c, null_mut())), "fmi2SetFMUstate: FMUstate is a null pointer"),
        ("SerializedFMUstateSize state", Box::new(|f| unsafe { fmi2SerializedFMUstateSize(f.c, null_mut(), &mut 0) }), "fmi2SerializedFMUstateSize: null pointer"),
        (
            "SerializedFMUstateSize size",
            Box::new(|f| {
                let st = f.get_state();
                let s = unsafe { fmi2SerializedFMUstateSize(f.c, st, null_mut()) };
                f.free_state(st);
                s
            }),
            "fmi2SerializedFMUstateSize: null pointer",
        ),
        ("SerializeFMUstate state", Box::new(|f| unsafe { fmi2SerializeFMUstate(f.c, null_mut(), [0; 8].as_mut_ptr(), 8) }), "fmi2SerializeFMUstate: FMUstate is a null pointer"),
        (
            "SerializeFMUstate bytes",
            Box::new(|f| {
                let st = f.get_state();
                let s = unsafe { fmi2SerializeFMUstate(f.c, st, null_mut(), 1 << 30) };
                f.free_state(st);
                s
            }),
            "fmi2SerializeFMUstate: serializedState is a null pointer",
        ),
        ("DeSerializeFMUstate bytes", Box::new(|f| unsafe { fmi2DeSerializeFMUstate(f.c, null(), 100, &mut null_mut()) }), "fmi2DeSerializeFMUstate: serializedState is a null pointer"),
        ("DeSerializeFMUstate state", Box::new(|f| unsafe { fmi2DeSerializeFMUstate(f.c, c"{}".as_ptr(), 2, null_mut()) }), "fmi2DeSerializeFMUstate: FMUstate is a null pointer"),
        ("GetRealStatus value", Box::new(|f| unsafe { fmi2GetRealStatus(f.c, Fmi2StatusKind::LastSuccessfulTime as c_int, null_mut()) }), "fmi2GetRealStatus: value is a null pointer"),
        ("GetBooleanStatus value", Box::new(|f| unsafe { fmi2GetBooleanStatus(f.c, Fmi2StatusKind::Terminated as c_int, null_mut()) }), "fmi2GetBooleanStatus: value is a null pointer"),
    ];
    for (what, call, needle) in &cases {
        let f = Fmu::new(what);
        f.init();
        f.clear_log();
        assert_eq!(call(&f), Fmi2Status::Error, "{what}");
        f.assert_logged(Fmi2Status::Error, &[needle]);
        // The instance survived: it is in the Error state, readable, and resettable.
        assert!(f.outputs().iter().all(|x| x.is_finite()), "{what}");
        assert_eq!(fmi2Reset(f.c), Fmi2Status::Ok, "{what}");
    }

    // fmi2FreeFMUstate ignores a null pointer, as the standard says.
    let f = Fmu::new("free null");
    f.init();
    // SAFETY: a null pointer, which the function must ignore.
    assert_eq!(unsafe { fmi2FreeFMUstate(f.c, null_mut()) }, Fmi2Status::Ok);
    assert_eq!(f.step(0.0, H), Fmi2Status::Ok);

    // Null arrays are fine when there is nothing to read or write.
    let f = Fmu::new("empty-arrays");
    f.init();
    // SAFETY: zero-length arrays are never dereferenced.
    unsafe {
        assert_eq!(fmi2GetReal(f.c, null(), 0, null_mut()), Fmi2Status::Ok);
        assert_eq!(fmi2SetReal(f.c, null(), 0, null()), Fmi2Status::Ok);
        assert_eq!(fmi2GetInteger(f.c, null(), 0, null_mut()), Fmi2Status::Ok);
        assert_eq!(fmi2SetBoolean(f.c, null(), 0, null()), Fmi2Status::Ok);
        assert_eq!(fmi2SetDebugLogging(f.c, FMI2_TRUE, 0, null()), Fmi2Status::Ok);
        let mut st: Fmi2FmuState = null_mut();
        assert_eq!(fmi2FreeFMUstate(f.c, &mut st), Fmi2Status::Ok, "freeing a null FMU state is a no-op");
    }
}

#[test]
fn a_null_component_is_an_error_for_every_function() {
    let c: Fmi2Component = null_mut();
    let r = [0];
    let mut x = 0.0;
    let mut i = 0;
    let mut st: Fmi2FmuState = null_mut();
    let mut size = 0usize;
    let mut s = Fmi2Status::Ok;
    // SAFETY: every pointer but the component is valid.
    let statuses = unsafe {
        [
            fmi2SetDebugLogging(c, FMI2_TRUE, 0, null()),
            fmi2SetupExperiment(c, FMI2_FALSE, 0.0, 0.0, FMI2_FALSE, 0.0),
            fmi2EnterInitializationMode(c),
            fmi2ExitInitializationMode(c),
            fmi2Terminate(c),
            fmi2Reset(c),
            fmi2GetReal(c, r.as_ptr(), 1, &mut x),
            fmi2GetInteger(c, r.as_ptr(), 1, &mut i),
            fmi2GetBoolean(c, r.as_ptr(), 1, &mut i),
            fmi2GetString(c, r.as_ptr(), 0, null_mut()),
            fmi2SetReal(c, r.as_ptr(), 1, &x),
            fmi2SetInteger(c, r.as_ptr(), 1, &i),
            fmi2SetBoolean(c, r.as_ptr(), 1, &i),
            fmi2SetString(c, r.as_ptr(), 0, null()),
            fmi2GetFMUstate(c, &mut st),
            fmi2SetFMUstate(c, st),
            fmi2FreeFMUstate(c, &mut st),
            fmi2SerializedFMUstateSize(c, st, &mut size),
            fmi2SerializeFMUstate(c, st, null_mut(), 0),
            fmi2DeSerializeFMUstate(c, null(), 0, &mut st),
            fmi2GetDirectionalDerivative(c, null(), 0, null(), 0, null(), null_mut()),
            fmi2SetRealInputDerivatives(c, null(), 0, null(), null()),
            fmi2GetRealOutputDerivatives(c, null(), 0, null(), null_mut()),
            fmi2DoStep(c, 0.0, H, FMI2_FALSE),
            fmi2CancelStep(c),
            fmi2GetStatus(c, 0, &mut s),
            fmi2GetRealStatus(c, 2, &mut x),
            fmi2GetIntegerStatus(c, 0, &mut i),
            fmi2GetBooleanStatus(c, 3, &mut i),
            fmi2GetStringStatus(c, 1, &mut null()),
        ]
    };
    for (k, s) in statuses.iter().enumerate() {
        assert_eq!(*s, Fmi2Status::Error, "function #{k} with a null component");
    }
    assert!(st.is_null());
    fmi2FreeInstance(null_mut()); // a no-op, not a crash
}

#[test]
fn value_references_out_of_range_or_of_the_wrong_kind_are_errors() {
    let n = Variant::PAPER.table().len() as Fmi2ValueReference;
    for bad in [n, 9999, u32::MAX] {
        let r = [bad];
        let needle = format!("unknown value reference {bad}");
        // SAFETY (all closures): one value reference, one value.
        let calls: [(&str, ApiCall<'_>); 6] = [
            ("fmi2GetReal", Box::new(|f| unsafe { fmi2GetReal(f.c, r.as_ptr(), 1, &mut 0.0) })),
            ("fmi2GetInteger", Box::new(|f| unsafe { fmi2GetInteger(f.c, r.as_ptr(), 1, &mut 0) })),
            ("fmi2GetBoolean", Box::new(|f| unsafe { fmi2GetBoolean(f.c, r.as_ptr(), 1, &mut 0) })),
            ("fmi2SetReal", Box::new(|f| unsafe { fmi2SetReal(f.c, r.as_ptr(), 1, &1.0) })),
            ("fmi2SetInteger", Box::new(|f| unsafe { fmi2SetInteger(f.c, r.as_ptr(), 1, &1) })),
            ("fmi2SetBoolean", Box::new(|f| unsafe { fmi2SetBoolean(f.c, r.as_ptr(), 1, &1) })),
        ];
        for (name, call) in &calls {
            let f = Fmu::new("bad-vr");
            f.init();
            assert_eq!(call(&f), Fmi2Status::Error, "{name}({bad})");
            f.assert_logged(Fmi2Status::Error, &[name, &needle]);
        }
    }

    // A bad reference in a batch: fmi2Error, and the caller's buffer is not half-written.
    let f = Fmu::new("bad-batch");
    f.init();
    let r = [vr("payload.x"), 9999];
    let mut out = [-7.0, -7.0];
    // SAFETY: two references, two slots.
    assert_eq!(unsafe { fmi2GetReal(f.c, r.as_ptr(), 2, out.as_mut_ptr()) }, Fmi2Status::Error);
    assert_eq!(out, [-7.0, -7.0]);

    // The right reference with the wrong type, and outputs that cannot be set.
    let kinds: [(&str, ApiCall<'_>, &str); 7] = [
        ("GetReal on an Integer", Box::new(|f| unsafe { fmi2GetReal(f.c, [vr("tether.elements")].as_ptr(), 1, &mut 0.0) }), "tether.elements is not a Real"),
        ("GetInteger on a Real", Box::new(|f| unsafe { fmi2GetInteger(f.c, [vr("payload.x")].as_ptr(), 1, &mut 0) }), "payload.x is not an Integer"),
        ("GetBoolean on a Real", Box::new(|f| unsafe { fmi2GetBoolean(f.c, [vr("wind.speed")].as_ptr(), 1, &mut 0) }), "wind.speed is not a Boolean"),
        ("SetReal on a Boolean", Box::new(|f| unsafe { fmi2SetReal(f.c, [vr("controller.enabled")].as_ptr(), 1, &1.0) }), "controller.enabled is not a Real"),
        ("SetInteger on a Boolean", Box::new(|f| unsafe { fmi2SetInteger(f.c, [vr("controller.enabled")].as_ptr(), 1, &1) }), "controller.enabled is not an Integer"),
        ("SetReal on an output", Box::new(|f| unsafe { fmi2SetReal(f.c, [vr("payload.x")].as_ptr(), 1, &1.0) }), "payload.x is an output"),
        ("GetString", Box::new(|f| unsafe { fmi2GetString(f.c, [vr("payload.x")].as_ptr(), 1, &mut null()) }), "not a String"),
    ];
    for (what, call, needle) in &kinds {
        let f = Fmu::new("wrong-kind");
        f.init();
        assert_eq!(call(&f), Fmi2Status::Error, "{what}");
        f.assert_logged(Fmi2Status::Error, &[needle]);
    }
}

// ---------------------------------------------------------------------------
// Bad values
// ---------------------------------------------------------------------------

#[test]
fn a_nan_or_infinite_input_is_rejected_and_leaves_the_state_untouched() {
    let reference = reference_run("reference", CALM_FAST, H, 150);
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let f = Fmu::new("bad-input");
        f.init_with(CALM_FAST);
        let mut t = 0.0;
        let mut traj = f.run(&mut t, H, 100);
        let saved = f.get_state();
        let before = f.output_bits();
        f.clear_log();
        // In a batch with a valid value: nothing of the batch is applied.
        let r = [vr("winch2.payout"), vr("winch1.payout")];
        // SAFETY: two references, two values.
        assert_eq!(unsafe { fmi2SetReal(f.c, r.as_ptr(), 2, [0.5, bad].as_ptr()) }, Fmi2Status::Error, "payout {bad}");
        f.assert_logged(Fmi2Status::Error, &["fmi2SetReal", "winch1.payout", "finite"]);
        assert_eq!(f.real("winch1.payout"), 0.0);
        assert_eq!(f.real("winch2.payout"), 0.0, "the valid value of a rejected batch must not be applied");
        assert_eq!(f.output_bits(), before, "a rejected input changed the outputs");
        // fmi2Error: stepping is refused until the master rolls back.
        assert_eq!(f.step(t, H), Fmi2Status::Error);
        assert_eq!(fmi2SetFMUstate(f.c, saved), Fmi2Status::Ok);
        traj.extend(f.run(&mut t, H, 50));
        assert_same(&traj, &reference, &format!("run with a rejected payout {bad}, rolled back"));
        f.free_state(saved);
    }
}

#[test]
fn a_nan_or_infinite_parameter_is_rejected_and_leaves_the_state_untouched() {
    let params = with(CALM_FAST, &[("wind.speed", Val::R(7.0))]);
    let reference = reference_run("reference", &params, H, 100);
    let f = Fmu::new("bad-param");
    assert_eq!(f.set(&params), Fmi2Status::Ok);
    let saved = f.get_state(); // in the Instantiated state
    for (name, bad) in [
        ("leash.length", f64::NAN),
        ("wind.speed", f64::INFINITY),
        ("tether.youngs_modulus", f64::NEG_INFINITY),
        ("controller.kp", f64::NAN),
        ("payload.zenith", f64::NAN),
    ] {
        f.clear_log();
        assert_eq!(f.set1(name, Val::R(bad)), Fmi2Status::Error, "{name} = {bad}");
        f.assert_logged(Fmi2Status::Error, &["fmi2SetReal", name, "finite"]);
        // In the Error state the values can be read: none changed.
        assert_eq!(f.real("wind.speed"), 7.0);
        assert_eq!(f.real("leash.length"), 100.0);
        assert!(f.real(name).is_finite());
        assert_eq!(fmi2SetFMUstate(f.c, saved), Fmi2Status::Ok, "{:?}", f.lines());
    }
    f.init();
    let mut t = 0.0;
    assert_same(&f.run(&mut t, H, 100), &reference, "run after rejected parameters");

    // And after initialisation, on a tunable: rejected, state untouched.
    let saved2 = f.get_state();
    let before = f.output_bits();
    assert_eq!(f.set1("controller.kp", Val::R(f64::NAN)), Fmi2Status::Error);
    f.assert_logged(Fmi2Status::Error, &["controller.kp", "finite"]);
    assert_eq!(f.real("controller.kp"), 5.0);
    assert_eq!(f.output_bits(), before);
    assert_eq!(fmi2SetFMUstate(f.c, saved2), Fmi2Status::Ok);
    f.free_state(saved);
    f.free_state(saved2);
}

#[test]
fn parameters_outside_their_range_are_rejected_and_named() {
    let cases: &[(&str, Val)] = &[
        ("leash.length", Val::R(-1.0)),
        ("leash.length", Val::R(0.0)),
        ("tether.elements", Val::I(0)),
        ("tether.elements", Val::I(-3)),
        ("leash.elements", Val::I(0)),
        ("payload.zenith", Val::R(95.0)),
        ("payload.zenith", Val::R(90.0)),
        ("payload.zenith", Val::R(-1.0)),
        ("solver.step", Val::R(0.0)),
        ("solver.step", Val::R(1.0)),
        ("wind.speed", Val::R(-1.0)),
        ("turbulence.seed", Val::I(-1)),
        ("payload.mass", Val::R(-500.0)),
        ("aerostat.buoyancy", Val::R(1000.0)),
        ("controller.type", Val::I(3)),
        ("controller.type", Val::I(-1)),
        ("controller.design_wind", Val::R(-1.0)),
        ("controller.heave_damping", Val::R(0.0)),
    ];
    for &(name, bad) in cases {
        let f = Fmu::new("range");
        f.clear_log();
        assert_eq!(f.set1(name, bad), Fmi2Status::Error, "{name} = {bad:?}");
        // The log line names the FMI variable the importer set, not only an internal field.
        f.assert_logged(Fmi2Status::Error, &[name]);
        let default = Variant::PAPER.table()[vr(name) as usize].start_text().unwrap();
        let now = match bad {
            Val::R(_) => variables::fmt_real(f.real(name)),
            Val::I(_) => f.integer(name).to_string(),
            Val::B(_) => unreachable!(),
        };
        assert_eq!(now, default, "{name} changed although rejected");
    }

    // A batch with one bad value changes nothing.
    let f = Fmu::new("range-batch");
    let r = [vr("wind.speed"), vr("leash.length")];
    // SAFETY: two references, two values.
    assert_eq!(unsafe { fmi2SetReal(f.c, r.as_ptr(), 2, [7.0, -1.0].as_ptr()) }, Fmi2Status::Error);
    assert_eq!(f.real("wind.speed"), 10.0);
    assert_eq!(f.real("leash.length"), 100.0);

    // A payout that would shorten a tether below its minimum.
    let f = Fmu::new("short-tether");
    f.init();
    assert_eq!(f.set1("winch1.payout", Val::R(-1.0e4)), Fmi2Status::Error);
    f.assert_logged(Fmi2Status::Error, &["winch1.payout", "shorten"]);
    assert_eq!(f.real("winch1.payout"), 0.0);
}

#[test]
fn a_fixed_parameter_set_after_initialization_is_rejected() {
    let reference = reference_run("reference", CALM_FAST, H, 100);
    for (name, v) in [("leash.length", Val::R(50.0)), ("tether.elements", Val::I(5)), ("turbulence.enabled", Val::B(true)), ("payload.zenith", Val::R(10.0)), ("controller.type", Val::I(2))] {
        let f = Fmu::new("fixed-late");
        f.init_with(CALM_FAST);
        let mut t = 0.0;
        let mut traj = f.run(&mut t, H, 50);
        let saved = f.get_state();
        let before = f.output_bits();
        assert_eq!(f.set1(name, v), Fmi2Status::Error, "{name}");
        f.assert_logged(Fmi2Status::Error, &[name, "fixed parameter"]);
        assert_eq!(f.output_bits(), before);
        assert_eq!(fmi2SetFMUstate(f.c, saved), Fmi2Status::Ok);
        traj.extend(f.run(&mut t, H, 50));
        assert_same(&traj, &reference, &format!("run with a rejected late {name}"));
        f.free_state(saved);
    }
}

#[test]
fn tunable_parameters_set_after_initialization_take_effect() {
    let calm: &[(&str, Val)] = &[("turbulence.enabled", Val::B(false))]; // wind from the default onset, 5 s
    let default = reference_run("default", calm, 0.05, 140); // 7 s

    // wind.speed changed at 2 s, before the wind's onset, is the same run as
    // wind.speed set before initialisation, and not the default run.
    let f = Fmu::new("wind-late");
    f.init_with(calm);
    let mut t = 0.0;
    let mut late = f.run(&mut t, 0.05, 40);
    assert_eq!(f.set1("wind.speed", Val::R(20.0)), Fmi2Status::Ok, "{:?}", f.lines());
    assert_eq!(f.real("wind.speed"), 20.0);
    late.extend(f.run(&mut t, 0.05, 100));
    let early = reference_run("wind-early", &with(calm, &[("wind.speed", Val::R(20.0))]), 0.05, 140);
    assert_same(&late, &early, "wind.speed set at 2 s vs before initialisation");
    // Step 100 is the first to end after the onset at 5 s.
    assert_eq!(first_difference(&late, &default), Some(100), "a stronger wind must change the outputs from the onset at 5 s on, and only then");

    // controller.kp changed at 5.5 s: the same run until then, a different one after.
    let f = Fmu::new("kp-late");
    f.init_with(calm);
    let mut t = 0.0;
    let mut traj = f.run(&mut t, 0.05, 110);
    assert_eq!(f.set1("controller.kp", Val::R(0.5)), Fmi2Status::Ok);
    assert_eq!(f.set1("controller.enabled", Val::B(true)), Fmi2Status::Ok);
    traj.extend(f.run(&mut t, 0.05, 30));
    assert_eq!(first_difference(&traj, &default), Some(110), "controller.kp set at 5.5 s must act from the next step on");

    // controller.enabled off at 5.5 s changes the run too.
    let f = Fmu::new("ctrl-off");
    f.init_with(calm);
    let mut t = 0.0;
    let mut traj = f.run(&mut t, 0.05, 110);
    assert_eq!(f.set1("controller.enabled", Val::B(false)), Fmi2Status::Ok);
    traj.extend(f.run(&mut t, 0.05, 30));
    assert_eq!(first_difference(&traj, &default), Some(110));
}

// ---------------------------------------------------------------------------
// Unsupported functions
// ---------------------------------------------------------------------------

#[test]
fn unsupported_functions_return_error_and_say_why() {
    // SAFETY (all closures): the pointers are never dereferenced by these functions.
    let cases: Vec<(&str, ApiCall<'_>, &[&str])> = vec![
        ("fmi2CancelStep", Box::new(|f| fmi2CancelStep(f.c)), &["illegal call sequence"]),
        ("fmi2SetString", Box::new(|f| unsafe { fmi2SetString(f.c, [0].as_ptr(), 1, [c"x".as_ptr()].as_ptr()) }), &["winch1.payout", "not a String"]),
    ];
    for (name, call, why) in &cases {
        let f = Fmu::new("unsupported");
        f.init();
        f.clear_log();
        assert_eq!(call(&f), Fmi2Status::Error, "{name}");
        let mut needles = vec![*name];
        needles.extend(why.iter());
        f.assert_logged(Fmi2Status::Error, &needles);
    }

    // Status queries the FMU cannot answer return fmi2Discard (FMI 2.0.2, 4.2.3)
    // with a warning, and leave the instance stepping.
    let queries: Vec<(&str, ApiCall<'_>, &[&str])> = vec![
        ("fmi2GetStatus", Box::new(|f| fmi2GetStatus(f.c, Fmi2StatusKind::DoStepStatus as c_int, &mut Fmi2Status::Ok)), &["synchronous"]),
        ("fmi2GetIntegerStatus", Box::new(|f| fmi2GetIntegerStatus(f.c, 0, &mut 0)), &["not supported"]),
        ("fmi2GetStringStatus", Box::new(|f| fmi2GetStringStatus(f.c, Fmi2StatusKind::PendingStatus as c_int, &mut null())), &["not supported"]),
        ("fmi2GetRealStatus", Box::new(|f| unsafe { fmi2GetRealStatus(f.c, Fmi2StatusKind::DoStepStatus as c_int, &mut 0.0) }), &["not a Real status"]),
        ("fmi2GetBooleanStatus", Box::new(|f| unsafe { fmi2GetBooleanStatus(f.c, Fmi2StatusKind::LastSuccessfulTime as c_int, &mut 0) }), &["not a Boolean status"]),
    ];
    for (name, call, why) in &queries {
        let f = Fmu::new("query");
        f.init();
        assert_eq!(f.step(0.0, H), Fmi2Status::Ok);
        f.clear_log();
        assert_eq!(call(&f), Fmi2Status::Discard, "{name}");
        let mut needles = vec![*name];
        needles.extend(why.iter());
        f.assert_logged(Fmi2Status::Discard, &needles);
        assert_eq!(f.step(H, H), Fmi2Status::Ok, "{name}: the instance must still step");
    }
}

#[test]
fn declared_min_and_max_are_what_the_fmu_enforces() {
    use tethered_aerostat::fmu::variables::VarType;
    let mut checked = 0;
    for v in Variant::PAPER.table() {
        let (lo, hi) = v.range;
        let as_val = |x: f64| if v.var_type() == VarType::Integer { Val::I(x as i32) } else { Val::R(x) };
        let step = |x: f64| if v.var_type() == VarType::Integer { 1.0 } else { (x.abs() * 1e-6).max(1e-15) };
        // The zenith's true bound is 90 exclusive; the XML declares 89.99 so every
        // declared value is accepted, and 90 itself is the first one refused.
        let above = |x: f64| if v.name == "payload.zenith" || v.name == "pointing.zenith" { 90.0 } else { x + step(x) };
        for (bound, outside) in [(lo, lo.map(|x| x - step(x))), (hi, hi.map(above))] {
            let (Some(bound), Some(outside)) = (bound, outside) else { continue };
            let f = Fmu::new("range");
            // A bound is accepted, unless a rule between parameters refuses it
            // with its own reason (a payload of 1e5 kg outweighs the default
            // aerostat's lift).
            if f.set(&[(v.name, as_val(bound))]) != Fmi2Status::Ok {
                f.assert_logged(Fmi2Status::Error, &[v.name, "lift must exceed the weight"]);
            }
            let g = Fmu::new("range");
            assert_eq!(g.set(&[(v.name, as_val(outside))]), Fmi2Status::Error, "{} = {outside} is outside its declared range", v.name);
            g.assert_logged(Fmi2Status::Error, &[v.name]);
            checked += 1;
        }
    }
    assert!(checked >= 20, "only {checked} bounds checked");
}
