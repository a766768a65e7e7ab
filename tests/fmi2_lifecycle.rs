//! The FMI 2.0 C API, driven through the exported `extern "C"` functions as an
//! importer would: instantiation and the state machine of every function.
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
// fmi2Instantiate
// ---------------------------------------------------------------------------

#[test]
fn instantiate_rejects_wrong_guid_model_exchange_and_missing_callbacks() {
    let rec = Box::new(Recorder::default());
    let cb = callbacks(&*rec);
    let name = CString::new("bad").unwrap();
    let res = CString::new("file:///tmp/resources").unwrap();
    let good = guid();
    let wrong = CString::new("{00000000-0000-0000-0000-000000000000}").unwrap();
    let cs = Fmi2Type::CoSimulation as c_int;
    // SAFETY: valid or null pointers throughout, as the standard allows an importer to pass.
    unsafe {
        let c = fmi2Instantiate(name.as_ptr(), cs, wrong.as_ptr(), res.as_ptr(), &cb, FMI2_FALSE, FMI2_FALSE);
        assert!(c.is_null(), "a wrong GUID must give NULL");
        assert_lines(&rec.lines(), Fmi2Status::Error, &["fmi2Instantiate", "wrong GUID", "{00000000-0000-0000-0000-000000000000}"]);
        rec.clear();

        let c = fmi2Instantiate(name.as_ptr(), cs, null(), res.as_ptr(), &cb, FMI2_FALSE, FMI2_FALSE);
        assert!(c.is_null(), "a null GUID must give NULL");
        assert_lines(&rec.lines(), Fmi2Status::Error, &["wrong GUID"]);
        rec.clear();

        let c = fmi2Instantiate(name.as_ptr(), Fmi2Type::ModelExchange as c_int, good.as_ptr(), res.as_ptr(), &cb, FMI2_FALSE, FMI2_FALSE);
        assert!(c.is_null(), "a model-exchange request must give NULL");
        assert_lines(&rec.lines(), Fmi2Status::Error, &["fmi2Instantiate", "co-simulation", "fmuType 0"]);
        rec.clear();

        let c = fmi2Instantiate(name.as_ptr(), 7, good.as_ptr(), res.as_ptr(), &cb, FMI2_FALSE, FMI2_FALSE);
        assert!(c.is_null(), "an unknown fmuType must give NULL");
        assert_lines(&rec.lines(), Fmi2Status::Error, &["fmuType 7"]);
        rec.clear();

        for empty in [null(), c"".as_ptr()] {
            let c = fmi2Instantiate(empty, cs, good.as_ptr(), res.as_ptr(), &cb, FMI2_FALSE, FMI2_FALSE);
            assert!(c.is_null(), "a missing instance name must give NULL");
            assert_lines(&rec.lines(), Fmi2Status::Error, &["instance name"]);
            rec.clear();
        }

        // No callbacks at all, or no logger: NULL, and nothing to log to.
        let c = fmi2Instantiate(name.as_ptr(), cs, good.as_ptr(), res.as_ptr(), null(), FMI2_FALSE, FMI2_TRUE);
        assert!(c.is_null(), "a null callback struct must give NULL");
        let mut no_logger = cb;
        no_logger.logger = None;
        let c = fmi2Instantiate(name.as_ptr(), cs, good.as_ptr(), res.as_ptr(), &no_logger, FMI2_FALSE, FMI2_TRUE);
        assert!(c.is_null(), "a null logger must give NULL");
        assert!(rec.lines().is_empty());

        // The same arguments with the right GUID work; a null resource location is tolerated.
        let c = fmi2Instantiate(name.as_ptr(), cs, good.as_ptr(), null(), &cb, FMI2_FALSE, FMI2_TRUE);
        assert!(!c.is_null(), "{:?}", rec.lines());
        assert_lines(&rec.lines(), Fmi2Status::Ok, &["instantiated"]);
        assert!(rec.lines().iter().all(|l| l.instance == "bad"));
        fmi2FreeInstance(c);
    }
}

#[test]
fn instantiate_copies_the_instance_name_and_resource_location() {
    let rec = Box::new(Recorder::default());
    let cb = callbacks(&*rec);
    let mut name = b"copied-name\0".to_vec();
    let mut res = b"file:///some/where/resources\0".to_vec();
    let g = guid();
    // SAFETY: NUL-terminated buffers alive for the call.
    let c = unsafe { fmi2Instantiate(name.as_ptr().cast(), 1, g.as_ptr(), res.as_ptr().cast(), &cb, FMI2_FALSE, FMI2_TRUE) };
    assert!(!c.is_null());
    // The importer reuses its buffers: the FMU must have copied them.
    name[..11].fill(b'X');
    res[..28].fill(b'Y');
    rec.clear();
    assert_eq!(fmi2Reset(c), Fmi2Status::Ok);
    assert!(!rec.lines().is_empty());
    assert!(rec.lines().iter().all(|l| l.instance == "copied-name"), "{:?}", rec.lines());
    let mut seen = None;
    // SAFETY: a live instance.
    let s = unsafe {
        guarded(c, "fmi2TestInspect", mask::RESET, |inst| {
            seen = Some((inst.name.clone(), inst.resource_location.clone()));
            Status::Ok
        })
    };
    assert_eq!(s, Fmi2Status::Ok);
    assert_eq!(seen, Some(("copied-name".to_string(), "file:///some/where/resources".to_string())));
    fmi2FreeInstance(c);
}

#[test]
fn version_and_platform() {
    // SAFETY: static NUL-terminated strings.
    unsafe {
        assert_eq!(std::ffi::CStr::from_ptr(fmi2GetVersion()).to_str().unwrap(), "2.0");
        assert_eq!(std::ffi::CStr::from_ptr(fmi2GetTypesPlatform()).to_str().unwrap(), "default");
    }
}

// ---------------------------------------------------------------------------
// The state machine
// ---------------------------------------------------------------------------

#[test]
fn a_legal_sequence_returns_ok_throughout() {
    let f = Fmu::new("legal");
    let c = f.c;
    // SAFETY: valid arguments throughout.
    unsafe {
        assert_eq!(fmi2SetDebugLogging(c, FMI2_TRUE, 0, null()), Fmi2Status::Ok);
        assert_eq!(f.set(CALM_FAST), Fmi2Status::Ok);
        assert_eq!(fmi2SetupExperiment(c, FMI2_TRUE, 1e-6, 0.0, FMI2_TRUE, 2.0), Fmi2Status::Ok);
        assert_eq!(fmi2EnterInitializationMode(c), Fmi2Status::Ok);
        assert_eq!(f.set1("leash.length", Val::R(100.0)), Fmi2Status::Ok, "fixed parameters may be set in initialization mode");
        let z = f.real("payload.z");
        assert!((z - 500.0).abs() < 1.0, "the equilibrium holds the payload at the hemisphere radius, got z = {z}");
        assert_eq!(fmi2ExitInitializationMode(c), Fmi2Status::Ok);
        let mut t = 0.0;
        f.run(&mut t, 0.1, 10);
        assert_eq!(f.set1("wind.speed", Val::R(12.0)), Fmi2Status::Ok);
        assert_eq!(f.set1("winch1.payout", Val::R(0.1)), Fmi2Status::Ok);
        f.run(&mut t, 0.1, 5);
        let mut term = FMI2_TRUE;
        assert_eq!(fmi2GetBooleanStatus(c, Fmi2StatusKind::Terminated as c_int, &mut term), Fmi2Status::Ok);
        assert_eq!(term, FMI2_FALSE);
        assert_eq!(f.last_successful_time(), (Fmi2Status::Ok, t));
        assert_eq!(fmi2Terminate(c), Fmi2Status::Ok);
        assert!(f.outputs().iter().all(|x| x.is_finite()), "outputs are readable after fmi2Terminate");
        assert_eq!(fmi2Reset(c), Fmi2Status::Ok);
        f.init();
        let mut t = 0.0;
        f.run(&mut t, 0.05, 4);
        assert_eq!(fmi2Terminate(c), Fmi2Status::Ok);
    }
    let errors: Vec<_> = f.lines().into_iter().filter(|l| l.status >= Fmi2Status::Warning as c_int).collect();
    assert!(errors.is_empty(), "a legal sequence logged problems: {errors:#?}");
}

#[test]
fn illegal_calls_named_by_the_issue_are_rejected() {
    // fmi2DoStep before initialisation.
    let f = Fmu::new("early-step");
    assert_eq!(f.step(0.0, H), Fmi2Status::Error);
    f.assert_illegal("fmi2DoStep");
    // The instance is now in the Error state: initialisation stays refused, fmi2Reset recovers it.
    assert_eq!(fmi2EnterInitializationMode(f.c), Fmi2Status::Error);
    assert_eq!(fmi2Reset(f.c), Fmi2Status::Ok);
    f.init();
    assert_eq!(f.step(0.0, H), Fmi2Status::Ok);

    // fmi2ExitInitializationMode twice.
    let f = Fmu::new("exit-twice");
    f.init();
    assert_eq!(fmi2ExitInitializationMode(f.c), Fmi2Status::Error);
    f.assert_illegal("fmi2ExitInitializationMode");
    assert_eq!(f.step(0.0, H), Fmi2Status::Error, "after an fmi2Error only reset, free, get and FMU-state calls remain");

    // fmi2SetupExperiment and fmi2EnterInitializationMode after initialisation.
    let f = Fmu::new("setup-late");
    f.init();
    assert_eq!(fmi2SetupExperiment(f.c, FMI2_FALSE, 0.0, 0.0, FMI2_FALSE, 0.0), Fmi2Status::Error);
    f.assert_illegal("fmi2SetupExperiment");
    let f = Fmu::new("enter-late");
    f.init();
    assert_eq!(fmi2EnterInitializationMode(f.c), Fmi2Status::Error);
    f.assert_illegal("fmi2EnterInitializationMode");

    // fmi2Terminate before initialisation; fmi2DoStep after fmi2Terminate.
    let f = Fmu::new("terminate-early");
    assert_eq!(fmi2Terminate(f.c), Fmi2Status::Error);
    f.assert_illegal("fmi2Terminate");
    let f = Fmu::new("step-after-terminate");
    f.init();
    assert_eq!(fmi2Terminate(f.c), Fmi2Status::Ok);
    assert_eq!(f.step(0.0, H), Fmi2Status::Error);
    f.assert_illegal("fmi2DoStep");

    // fmi2GetReal before initialisation mode.
    let f = Fmu::new("get-early");
    let r = [vr("payload.x")];
    let mut x = 0.0;
    // SAFETY: one value reference, one slot.
    assert_eq!(unsafe { fmi2GetReal(f.c, r.as_ptr(), 1, &mut x) }, Fmi2Status::Error);
    f.assert_illegal("fmi2GetReal");
}

/// The states an instance can be brought into through the API.
#[derive(Debug, Clone, Copy, PartialEq)]
enum St {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
}

const STATES: [St; 6] = [St::Instantiated, St::InitializationMode, St::StepComplete, St::StepFailed, St::Terminated, St::Error];

fn bit(s: St) -> u8 {
    1 << STATES.iter().position(|&x| x == s).unwrap()
}


fn fmu_in(state: St) -> Fmu {
    let f = Fmu::new(&format!("in-{state:?}"));
    match state {
        St::Instantiated => {}
        St::InitializationMode => {
            assert_eq!(fmi2SetupExperiment(f.c, FMI2_FALSE, 0.0, 0.0, FMI2_FALSE, 0.0), Fmi2Status::Ok);
            assert_eq!(fmi2EnterInitializationMode(f.c), Fmi2Status::Ok);
        }
        St::StepComplete => f.init(),
        St::StepFailed => {
            f.init_with(UNSTABLE);
            assert_eq!(step_until_failure(&f, 0.5, 10).0, Fmi2Status::Discard);
        }
        St::Terminated => {
            f.init();
            assert_eq!(fmi2Terminate(f.c), Fmi2Status::Ok);
        }
        St::Error => {
            f.init();
            let r = [9999];
            let mut x = 0.0;
            // SAFETY: one value reference, one slot.
            assert_eq!(unsafe { fmi2GetReal(f.c, r.as_ptr(), 1, &mut x) }, Fmi2Status::Error);
        }
    }
    f.clear_log();
    f
}

type Call = fn(&Fmu, &Fmu) -> Fmi2Status;

/// Every function that takes an instance, called with valid arguments (`d` is
/// a donor instance for FMU states), and the states in which the FMI 2.0
/// standard (section 4.2.4, co-simulation state machine) allows it.
fn calls() -> Vec<(&'static str, Call, u8)> {
    use St::*;
    let any_but_fatal = bit(Instantiated) | bit(InitializationMode) | bit(StepComplete) | bit(StepFailed) | bit(Terminated) | bit(Error);
    let get = bit(InitializationMode) | bit(StepComplete) | bit(StepFailed) | bit(Terminated) | bit(Error);
    let set = bit(Instantiated) | bit(InitializationMode) | bit(StepComplete);
    let status = bit(StepComplete) | bit(StepFailed) | bit(Terminated);
    fn c(name: &'static str, call: Call, allowed: u8) -> (&'static str, Call, u8) {
        (name, call, allowed)
    }
    // SAFETY (all closures): valid pointers and lengths.
    vec![
        c("fmi2SetDebugLogging", |f, _| unsafe { fmi2SetDebugLogging(f.c, FMI2_TRUE, 0, null()) }, any_but_fatal),
        c("fmi2SetupExperiment", |f, _| fmi2SetupExperiment(f.c, FMI2_FALSE, 0.0, 0.0, FMI2_FALSE, 0.0), bit(Instantiated)),
        c("fmi2EnterInitializationMode", |f, _| fmi2EnterInitializationMode(f.c), bit(Instantiated)),
        c("fmi2ExitInitializationMode", |f, _| fmi2ExitInitializationMode(f.c), bit(InitializationMode)),
        c("fmi2Terminate", |f, _| fmi2Terminate(f.c), bit(StepComplete) | bit(StepFailed)),
        c("fmi2Reset", |f, _| fmi2Reset(f.c), any_but_fatal),
        c("fmi2GetReal", |f, _| unsafe { fmi2GetReal(f.c, [vr("payload.x")].as_ptr(), 1, &mut 0.0) }, get),
        c("fmi2GetInteger", |f, _| unsafe { fmi2GetInteger(f.c, [vr("tether.elements")].as_ptr(), 1, &mut 0) }, get),
        c("fmi2GetBoolean", |f, _| unsafe { fmi2GetBoolean(f.c, [vr("turbulence.enabled")].as_ptr(), 1, &mut 0) }, get),
        c("fmi2GetString", |f, _| unsafe { fmi2GetString(f.c, null(), 0, null_mut()) }, get),
        c("fmi2SetReal", |f, _| unsafe { fmi2SetReal(f.c, [vr("wind.speed")].as_ptr(), 1, &10.0) }, set),
        c("fmi2SetInteger", |f, _| unsafe { fmi2SetInteger(f.c, [vr("turbulence.seed")].as_ptr(), 1, &1) }, set),
        c("fmi2SetBoolean", |f, _| unsafe { fmi2SetBoolean(f.c, [vr("controller.enabled")].as_ptr(), 1, &FMI2_TRUE) }, set),
        c("fmi2SetString", |f, _| unsafe { fmi2SetString(f.c, null(), 0, null()) }, set),
        c("fmi2GetFMUstate", |f, d| {
            let mut st = null_mut();
            let s = unsafe { fmi2GetFMUstate(f.c, &mut st) };
            if !st.is_null() {
                d.free_state(st);
            }
            s
        }, any_but_fatal),
        c("fmi2SetFMUstate", |f, d| {
            let st = d.get_state();
            let s = fmi2SetFMUstate(f.c, st);
            d.free_state(st);
            s
        }, any_but_fatal),
        c("fmi2FreeFMUstate", |f, d| {
            let mut st = d.get_state();
            let s = unsafe { fmi2FreeFMUstate(f.c, &mut st) };
            if !st.is_null() {
                d.free_state(st);
            }
            s
        }, any_but_fatal),
        c("fmi2SerializedFMUstateSize", |f, d| {
            let st = d.get_state();
            let s = unsafe { fmi2SerializedFMUstateSize(f.c, st, &mut 0) };
            d.free_state(st);
            s
        }, any_but_fatal),
        c("fmi2SerializeFMUstate", |f, d| {
            let st = d.get_state();
            let n = d.serialize(st).len();
            let mut buf = vec![0u8; n];
            let s = unsafe { fmi2SerializeFMUstate(f.c, st, buf.as_mut_ptr().cast(), n) };
            d.free_state(st);
            s
        }, any_but_fatal),
        c("fmi2DeSerializeFMUstate", |f, d| {
            let st = d.get_state();
            let bytes = d.serialize(st);
            d.free_state(st);
            let (s, st) = f.deserialize(&bytes);
            if !st.is_null() {
                d.free_state(st);
            }
            s
        }, any_but_fatal),
        c("fmi2GetDirectionalDerivative", |f, _| fmi2GetDirectionalDerivative(f.c, null(), 0, null(), 0, null(), null_mut()), get),
        c("fmi2SetRealInputDerivatives", |f, _| fmi2SetRealInputDerivatives(f.c, null(), 0, null(), null()), set),
        c("fmi2GetRealOutputDerivatives", |f, _| fmi2GetRealOutputDerivatives(f.c, null(), 0, null(), null_mut()), get & !bit(InitializationMode)),
        c("fmi2DoStep", |f, _| f.step(0.0, H), bit(StepComplete)),
        // Only in stepInProgress, which this FMU (synchronous steps) never enters.
        c("fmi2CancelStep", |f, _| fmi2CancelStep(f.c), 0),
        c("fmi2GetStatus", |f, _| fmi2GetStatus(f.c, Fmi2StatusKind::DoStepStatus as c_int, &mut Fmi2Status::Ok), status),
        c("fmi2GetRealStatus", |f, _| unsafe { fmi2GetRealStatus(f.c, Fmi2StatusKind::LastSuccessfulTime as c_int, &mut 0.0) }, status),
        c("fmi2GetIntegerStatus", |f, _| fmi2GetIntegerStatus(f.c, Fmi2StatusKind::DoStepStatus as c_int, &mut 0), status),
        c("fmi2GetBooleanStatus", |f, _| unsafe { fmi2GetBooleanStatus(f.c, Fmi2StatusKind::Terminated as c_int, &mut 0) }, status),
        c("fmi2GetStringStatus", |f, _| fmi2GetStringStatus(f.c, Fmi2StatusKind::PendingStatus as c_int, &mut null()), status),
    ]
}

#[test]
fn every_function_obeys_the_state_machine_mask() {
    let donor = Fmu::new("donor");
    donor.init();
    let mut wrong = Vec::new();
    for (name, call, allowed) in calls() {
        for state in STATES {
            let f = fmu_in(state);
            let s = call(&f, &donor);
            let lines = f.lines();
            let illegal = lines.iter().any(|l| l.status == Fmi2Status::Error as c_int && l.message.starts_with(&format!("{name}: illegal call sequence")));
            if allowed & bit(state) != 0 {
                if illegal {
                    wrong.push(format!("{name} in {state:?}: refused as illegal, but the standard allows it"));
                }
            } else if s != Fmi2Status::Error || !illegal {
                wrong.push(format!("{name} in {state:?}: returned {s:?} (illegal-sequence line logged: {illegal}), expected fmi2Error with an illegal-call-sequence line"));
            }
        }
    }
    assert!(wrong.is_empty(), "state-machine violations:\n{}", wrong.join("\n"));
    assert!(donor.lines().iter().all(|l| l.status == Fmi2Status::Ok as c_int), "{:?}", donor.lines());
}
