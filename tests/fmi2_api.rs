//! The FMI 2.0 C API, driven through the exported `extern "C"` functions as an
//! importer would (issue 3, "The C API"): the state machine, null pointers and
//! bad value references, instantiation checks, bad values, divergence, reset,
//! FMU-state snapshot and serialisation, instance independence (interleaved
//! and threaded), panics, logging and the communication step.
//!
//! Runs are a few simulated seconds; trajectories are compared bit for bit on
//! the f64 bits of every output after every communication step.

mod fmi2_common;

use fmi2_common::*;
use std::ffi::{CString, c_int};
use std::ptr::{null, null_mut};
use tethered_aerostat::fmu::Status;
use tethered_aerostat::fmu::instance::{STATE_FORMAT, mask};
use tethered_aerostat::fmi2::types::*;
use tethered_aerostat::fmu::variables::{self, Variant};

const H: f64 = 0.01;

/// One call of the API on an instance, boxed so that cases can be listed in a table.
type ApiCall<'a> = Box<dyn Fn(&Fmu) -> Fmi2Status + 'a>;
/// A call on an instance already captured.
type BoundCall<'a> = Box<dyn Fn() -> Fmi2Status + 'a>;

fn with(base: &[(&'static str, Val)], extra: &[(&'static str, Val)]) -> Vec<(&'static str, Val)> {
    base.iter().chain(extra).copied().collect()
}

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

/// Parameters with which the second 0.5 s communication step diverges
/// (an RK4 step of 0.1 s is far beyond the stability limit of the tethers' axial modes).
const UNSTABLE: &[(&str, Val)] = &[("turbulence.enabled", Val::B(false)), ("wind.onset", Val::R(0.5)), ("solver.step", Val::R(0.1))];

/// Steps by `h` until a step is not fmi2OK (at most `max` steps); that status
/// and the communication point of the failing step.
fn step_until_failure(f: &Fmu, h: f64, max: usize) -> (Fmi2Status, f64) {
    let mut t = 0.0;
    for _ in 0..max {
        let s = f.step(t, h);
        if s != Fmi2Status::Ok {
            return (s, t);
        }
        t += h;
    }
    panic!("no divergence within {max} steps of {h} s: {:?}", f.lines().last());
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
    for (name, v) in [("leash.length", Val::R(50.0)), ("tether.elements", Val::I(5)), ("turbulence.enabled", Val::B(true)), ("payload.zenith", Val::R(10.0))] {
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
    for (k, (x, y)) in out.iter().zip(g.outputs()).enumerate() {
        assert!((x - y).abs() <= 1e-9 * x.abs().max(1.0), "output #{k} after the failed step is {x}, at the last successful time {y}");
    }
    g.free_state(before);
}

#[test]
fn a_diverging_simulation_is_reported_with_the_last_good_time() {
    // A destabilising derivative gain, set after initialisation (a tunable).
    let f = Fmu::new("kd");
    f.init_with(CALM_FAST);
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
    f.init_with(CALM_FAST);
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

/// Gusts on from 0.5 s: the gust state must be reset and restored too.
const GUSTY: &[(&str, Val)] = &[("wind.onset", Val::R(0.5)), ("turbulence.seed", Val::I(3)), ("wind.speed", Val::R(12.0))];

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
    let bytes = f.serialize(f.get_state());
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

    let st = {
        let d = Fmu::new("donor");
        d.init();
        d.get_state()
    };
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
}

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
    for ((x, y), name) in a.iter().zip(&b).zip(names) {
        assert!((x - y).abs() <= 1e-8 * x.abs().max(1.0), "{name}: fixed steps {x}, variable steps {y}");
    }
}

// ---------------------------------------------------------------------------
// Unsupported functions
// ---------------------------------------------------------------------------

#[test]
fn unsupported_functions_return_error_and_say_why() {
    // SAFETY (all closures): the pointers are never dereferenced by these functions.
    let cases: Vec<(&str, ApiCall<'_>, &[&str])> = vec![
        ("fmi2GetDirectionalDerivative", Box::new(|f| fmi2GetDirectionalDerivative(f.c, null(), 0, null(), 0, null(), null_mut())), &["not provided", "providesDirectionalDerivative"]),
        ("fmi2SetRealInputDerivatives", Box::new(|f| fmi2SetRealInputDerivatives(f.c, null(), 0, null(), null())), &["canInterpolateInputs"]),
        ("fmi2GetRealOutputDerivatives", Box::new(|f| fmi2GetRealOutputDerivatives(f.c, null(), 0, null(), null_mut())), &["maxOutputDerivativeOrder"]),
        ("fmi2CancelStep", Box::new(|f| fmi2CancelStep(f.c)), &["illegal call sequence"]),
        ("fmi2SetString", Box::new(|f| unsafe { fmi2SetString(f.c, [0].as_ptr(), 1, [c"x".as_ptr()].as_ptr()) }), &["not a String", "has none"]),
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
        let above = |x: f64| if v.name == "payload.zenith" { 90.0 } else { x + step(x) };
        for (bound, outside) in [(lo, lo.map(|x| x - step(x))), (hi, hi.map(above))] {
            let (Some(bound), Some(outside)) = (bound, outside) else { continue };
            let f = Fmu::new("range");
            assert_eq!(f.set(&[(v.name, as_val(bound))]), Fmi2Status::Ok, "{} at its declared bound {bound}", v.name);
            let g = Fmu::new("range");
            assert_eq!(g.set(&[(v.name, as_val(outside))]), Fmi2Status::Error, "{} = {outside} is outside its declared range", v.name);
            g.assert_logged(Fmi2Status::Error, &[v.name]);
            checked += 1;
        }
    }
    assert!(checked >= 20, "only {checked} bounds checked");
}
