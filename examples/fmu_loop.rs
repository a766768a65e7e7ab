//! The importer's loop through the exported FMI functions, for counting its
//! work with callgrind (free of the shared machine's noise): scenario A (the
//! FMU's defaults), fmi2DoStep every 10 ms and, with `--get all`, one
//! fmi2GetReal of every output after each step (what fmpy's recorder reads).
//!
//!   valgrind --tool=callgrind target/release/examples/fmu_loop --seconds 5 --get all
//!
//! `--seconds 0` counts the instantiation and initialisation alone (the
//! initial equilibrium solve); `--method N` sets `solver.method`.

use std::ffi::{CString, c_int, c_void};
use tethered_aerostat::fmi2::export::*;
use tethered_aerostat::fmi2::types::*;
use tethered_aerostat::fmu::variables::{Causality, Variant};

unsafe extern "C" fn quiet(_env: Fmi2ComponentEnvironment, _name: Fmi2String, _status: c_int, _cat: Fmi2String, _msg: Fmi2String) {}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let arg = |name: &str| args.iter().position(|a| a == name).and_then(|i| args.get(i + 1)).cloned();
    let seconds: f64 = arg("--seconds").map_or(5.0, |s| s.parse().expect("--seconds S"));
    let get_all = match arg("--get").as_deref() {
        None | Some("none") => false,
        Some("all") => true,
        Some(s) => panic!("--get {s}: none or all"),
    };
    let method: Option<c_int> = arg("--method").map(|s| s.parse().expect("--method N"));
    let outputs: Vec<Fmi2ValueReference> =
        Variant::PAPER.table().iter().enumerate().filter(|(_, v)| v.causality == Causality::Output).map(|(i, _)| i as Fmi2ValueReference).collect();
    let mut values = vec![0.0; outputs.len()];
    let f: unsafe extern "C" fn(Fmi2ComponentEnvironment, Fmi2String, c_int, Fmi2String, Fmi2String) = quiet;
    let cb = Fmi2CallbackFunctions {
        // SAFETY: ABI-compatible for the calls the FMU makes (named arguments only).
        logger: Some(unsafe {
            std::mem::transmute::<
                unsafe extern "C" fn(Fmi2ComponentEnvironment, Fmi2String, c_int, Fmi2String, Fmi2String),
                unsafe extern "C" fn(Fmi2ComponentEnvironment, Fmi2String, Fmi2Status, Fmi2String, Fmi2String, ...),
            >(f)
        }),
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: std::ptr::null_mut::<c_void>(),
    };
    let (name, guid, res) = (CString::new("loop").unwrap(), CString::new(Variant::PAPER.guid()).unwrap(), CString::new("").unwrap());
    // SAFETY (here and below): valid strings and callbacks; a live instance.
    let inst = unsafe { fmi2Instantiate(name.as_ptr(), Fmi2Type::CoSimulation as c_int, guid.as_ptr(), res.as_ptr(), &cb, 0, 0) };
    assert!(!inst.is_null());
    unsafe {
        assert_eq!(fmi2SetupExperiment(inst, 0, 0.0, 0.0, 0, 0.0), Fmi2Status::Ok);
        assert_eq!(fmi2EnterInitializationMode(inst), Fmi2Status::Ok);
        if let Some(m) = method {
            let vr = Variant::PAPER.table().iter().position(|v| v.name == "solver.method").expect("solver.method") as Fmi2ValueReference;
            assert_eq!(fmi2SetInteger(inst, &vr, 1, &m), Fmi2Status::Ok);
        }
        assert_eq!(fmi2ExitInitializationMode(inst), Fmi2Status::Ok);
    }
    let n = (seconds / 0.01).round() as usize;
    let mut t = 0.0;
    for k in 0..n {
        unsafe {
            assert_eq!(fmi2DoStep(inst, t, 0.01, 1), Fmi2Status::Ok);
            t = (k + 1) as f64 * 0.01;
            if get_all {
                assert_eq!(fmi2GetReal(inst, outputs.as_ptr(), outputs.len(), values.as_mut_ptr()), Fmi2Status::Ok);
            }
        }
    }
    println!("t = {t} s, {} outputs, payload.z = {}", outputs.len(), values.get(2).copied().unwrap_or(f64::NAN));
    unsafe {
        fmi2Terminate(inst);
        fmi2FreeInstance(inst);
    }
}
