//! Test harness for the FMI 2.0 C API, driven through the rlib's exported
//! `extern "C"` functions exactly as a C importer would call them: a recording
//! logger per instance (through the `componentEnvironment` pointer), an owning
//! wrapper that frees the instance on drop, name-based value references, and
//! trajectory helpers that compare outputs bit for bit.
#![allow(dead_code)]

use std::ffi::{CStr, CString, c_int, c_void};
use std::sync::Mutex;
pub use api::*;
use tethered_aerostat::fmi2::types::*;
use tethered_aerostat::fmu::variables::{Causality, Variant};

// ---------------------------------------------------------------------------
// The recording logger
// ---------------------------------------------------------------------------

/// One line the FMU sent to the importer's logger.
#[derive(Debug, Clone, PartialEq)]
pub struct LogLine {
    /// `instanceName` argument.
    pub instance: String,
    /// `status` argument (raw: an importer must not trust it to be a valid enum).
    pub status: c_int,
    /// `category` argument.
    pub category: String,
    /// `message` argument (a printf format in FMI 2.0).
    pub message: String,
}

/// What the logger records, one per instance; its address is the instance's
/// `componentEnvironment`.
#[derive(Debug, Default)]
pub struct Recorder {
    lines: Mutex<Vec<LogLine>>,
}

impl Recorder {
    /// A copy of every line so far.
    pub fn lines(&self) -> Vec<LogLine> {
        self.lines.lock().unwrap_or_else(|e| e.into_inner()).clone()
    }
    /// Forgets every line so far.
    pub fn clear(&self) {
        self.lines.lock().unwrap_or_else(|e| e.into_inner()).clear();
    }
}

fn text(p: Fmi2String) -> String {
    if p.is_null() {
        "<null>".into()
    } else {
        // SAFETY: the FMU passes NUL-terminated strings.
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    }
}

/// The logger body. It is declared *without* the trailing `...` because
/// C-variadic function definitions are unstable in Rust (`c_variadic`), and it
/// is handed to the FMU as the variadic `fmi2CallbackLogger` by [`logger`].
///
/// Why that is sound on the targets this crate ships for (x86-64 System V:
/// `binaries/linux64`, and AArch64 AAPCS64, including Apple's variant):
/// * the named arguments of a variadic call are passed exactly as in a
///   non-variadic call of the same prototype: here five INTEGER-class values
///   (four pointers and an `int`-sized enum) in rdi, rsi, rdx, rcx, r8 on
///   x86-64 and x0..x4 on AArch64;
/// * the extra things a variadic caller does are invisible to a callee that
///   never calls `va_start`: on x86-64 it sets %al to the number of vector
///   registers used (the non-variadic callee ignores %al), on AArch64/Apple the
///   variadic arguments go on the stack, which the caller owns and cleans up
///   (no callee-pops convention on either ABI);
/// * this callee never reads any variadic argument (the FMU passes none: its
///   messages are pre-formatted and free of '%', which these tests check).
///
/// It takes the status as a raw `c_int`, which is ABI-identical to the
/// `#[repr(C)]` `Fmi2Status` of the prototype, so an out-of-range status would
/// be recorded rather than be undefined behaviour. It must not unwind (a panic
/// in an `extern "C"` function aborts), hence no `unwrap` on the lock.
unsafe extern "C" fn record(env: Fmi2ComponentEnvironment, instance: Fmi2String, status: c_int, category: Fmi2String, message: Fmi2String) {
    if env.is_null() {
        return;
    }
    // SAFETY: every instance in these tests gets a live `Recorder` as its environment.
    let rec = unsafe { &*(env as *const Recorder) };
    let line = LogLine { instance: text(instance), status, category: text(category), message: text(message) };
    rec.lines.lock().unwrap_or_else(|e| e.into_inner()).push(line);
}

#[cfg(not(any(target_arch = "x86_64", target_arch = "aarch64")))]
compile_error!("the recording logger's non-variadic-for-variadic cast is only argued sound on x86-64 and AArch64");

/// The recording logger as the FMU's variadic callback type (see [`record`]).
pub fn logger() -> Fmi2CallbackLogger {
    let f: unsafe extern "C" fn(Fmi2ComponentEnvironment, Fmi2String, c_int, Fmi2String, Fmi2String) = record;
    // SAFETY: same five named parameters, ABI-compatible as argued on `record`.
    Some(unsafe {
        std::mem::transmute::<
            unsafe extern "C" fn(Fmi2ComponentEnvironment, Fmi2String, c_int, Fmi2String, Fmi2String),
            unsafe extern "C" fn(Fmi2ComponentEnvironment, Fmi2String, Fmi2Status, Fmi2String, Fmi2String, ...),
        >(f)
    })
}

/// Asserts that one of `lines` has `status` and contains every one of
/// `needles`, and that none contains a raw '%'.
pub fn assert_lines(lines: &[LogLine], status: Fmi2Status, needles: &[&str]) {
    for l in lines {
        assert!(!l.message.contains('%'), "raw '%' in a log message: {l:?}");
    }
    assert!(
        lines.iter().any(|l| l.status == status as c_int && needles.iter().all(|n| l.message.contains(n))),
        "no {status:?} log line containing {needles:?}; log: {lines:#?}"
    );
}

/// Callback functions with the recording logger and `env` as environment.
pub fn callbacks(env: *const Recorder) -> Fmi2CallbackFunctions {
    Fmi2CallbackFunctions {
        logger: logger(),
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: env as *mut c_void,
    }
}

// ---------------------------------------------------------------------------
// Value references
// ---------------------------------------------------------------------------

/// Value reference of the variable called `name` (the index in the table).
pub fn vr(name: &str) -> Fmi2ValueReference {
    Variant::PAPER.table().iter().position(|v| v.name == name).unwrap_or_else(|| panic!("no variable {name}")) as Fmi2ValueReference
}

/// Value references of every output, in table order.
pub fn output_vrs() -> Vec<Fmi2ValueReference> {
    Variant::PAPER.table()
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .map(|(i, _)| i as Fmi2ValueReference)
        .collect()
}

/// Whether output `name` is an extreme over the last communication step
/// (lowest or highest tension, lowest point): of the step's history, not of
/// the state alone, so it differs between step splits.
pub fn is_step_history(name: &str) -> bool {
    name.ends_with(".min_tension") || name.ends_with(".max_tension") || name.ends_with(".peak_speed") || name.ends_with(".peak_power") || name == "ground.lowest_point"
}

/// The GUID the FMU expects.
pub fn guid() -> CString {
    CString::new(Variant::PAPER.guid()).unwrap()
}

/// A value to set before or during a run.
#[derive(Debug, Clone, Copy)]
pub enum Val {
    /// fmi2Real.
    R(f64),
    /// fmi2Integer.
    I(i32),
    /// fmi2Boolean.
    B(bool),
}

/// Parameters that make a short run cheap and deterministic but still dynamic:
/// no gusts, wind from t = 0.5 s.
pub const CALM_FAST: &[(&str, Val)] = &[("turbulence.enabled", Val::B(false)), ("wind.onset", Val::R(0.5))];

// ---------------------------------------------------------------------------
// One instance
// ---------------------------------------------------------------------------

/// An instance with its own recording logger; freed on drop.
pub struct Fmu {
    /// The component handle.
    pub c: Fmi2Component,
    /// Its logger's record (boxed: its address is the environment pointer).
    pub rec: Box<Recorder>,
}

impl Fmu {
    /// Instantiates a co-simulation instance with logging on; panics on NULL.
    pub fn new(name: &str) -> Self {
        Self::with_logging(name, true)
    }

    /// Instantiates with the given `loggingOn`; panics on NULL.
    pub fn with_logging(name: &str, logging_on: bool) -> Self {
        let rec = Box::new(Recorder::default());
        let cb = callbacks(&*rec);
        let name_c = CString::new(name).unwrap();
        let res = CString::new("file:///nonexistent/resources").unwrap();
        let g = guid();
        // SAFETY: valid strings and callbacks for the duration of the call.
        let c = unsafe { fmi2Instantiate(name_c.as_ptr(), Fmi2Type::CoSimulation as c_int, g.as_ptr(), res.as_ptr(), &cb, FMI2_FALSE, logging_on as Fmi2Boolean) };
        assert!(!c.is_null(), "fmi2Instantiate returned NULL: {:?}", rec.lines());
        Self { c, rec }
    }

    /// Every log line so far.
    pub fn lines(&self) -> Vec<LogLine> {
        self.rec.lines()
    }

    /// Forgets the log so far.
    pub fn clear_log(&self) {
        self.rec.clear();
    }

    /// Asserts that a line with `status` contains every one of `needles`, and
    /// that no line contains a raw '%'.
    pub fn assert_logged(&self, status: Fmi2Status, needles: &[&str]) {
        assert_lines(&self.lines(), status, needles);
    }

    /// Asserts an illegal-call-sequence error for `function` was logged.
    pub fn assert_illegal(&self, function: &str) {
        self.assert_logged(Fmi2Status::Error, &[&format!("{function}: illegal call sequence")]);
    }

    /// Sets `values` by name, one call per value; returns the first non-OK status.
    pub fn set(&self, values: &[(&str, Val)]) -> Fmi2Status {
        for &(name, v) in values {
            let s = self.set1(name, v);
            if s != Fmi2Status::Ok {
                return s;
            }
        }
        Fmi2Status::Ok
    }

    /// Sets one value by name.
    pub fn set1(&self, name: &str, v: Val) -> Fmi2Status {
        let r = [vr(name)];
        // SAFETY: one value reference, one value.
        unsafe {
            match v {
                Val::R(x) => fmi2SetReal(self.c, r.as_ptr(), 1, &x),
                Val::I(x) => fmi2SetInteger(self.c, r.as_ptr(), 1, &x),
                Val::B(x) => {
                    let b = x as Fmi2Boolean;
                    fmi2SetBoolean(self.c, r.as_ptr(), 1, &b)
                }
            }
        }
    }

    /// Reads one Real by name; panics unless fmi2OK.
    pub fn real(&self, name: &str) -> f64 {
        let r = [vr(name)];
        let mut x = f64::NAN;
        // SAFETY: one value reference, one slot.
        let s = unsafe { fmi2GetReal(self.c, r.as_ptr(), 1, &mut x) };
        assert_eq!(s, Fmi2Status::Ok, "fmi2GetReal({name}): {:?}", self.lines());
        x
    }

    /// Reads one Integer by name; panics unless fmi2OK.
    pub fn integer(&self, name: &str) -> i32 {
        let r = [vr(name)];
        let mut x = -1;
        // SAFETY: one value reference, one slot.
        let s = unsafe { fmi2GetInteger(self.c, r.as_ptr(), 1, &mut x) };
        assert_eq!(s, Fmi2Status::Ok, "fmi2GetInteger({name}): {:?}", self.lines());
        x
    }

    /// Reads every output, in table order; panics unless fmi2OK.
    pub fn outputs(&self) -> Vec<f64> {
        let vrs = output_vrs();
        let mut out = vec![f64::NAN; vrs.len()];
        // SAFETY: matching lengths.
        let s = unsafe { fmi2GetReal(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        assert_eq!(s, Fmi2Status::Ok, "fmi2GetReal(outputs): {:?}", self.lines());
        out
    }

    /// The f64 bits of every output.
    pub fn output_bits(&self) -> Vec<u64> {
        self.outputs().iter().map(|x| x.to_bits()).collect()
    }

    /// fmi2SetupExperiment(start, no stop), Enter and ExitInitializationMode; all must be OK.
    pub fn init(&self) {
        self.init_at(0.0, None);
    }

    /// Initialisation at `start` with an optional stop time.
    pub fn init_at(&self, start: f64, stop: Option<f64>) {
        let s = fmi2SetupExperiment(self.c, FMI2_FALSE, 0.0, start, stop.is_some() as Fmi2Boolean, stop.unwrap_or(0.0));
        assert_eq!(s, Fmi2Status::Ok, "fmi2SetupExperiment: {:?}", self.lines());
        assert_eq!(fmi2EnterInitializationMode(self.c), Fmi2Status::Ok, "enter: {:?}", self.lines());
        assert_eq!(fmi2ExitInitializationMode(self.c), Fmi2Status::Ok, "exit: {:?}", self.lines());
    }

    /// Sets `params` (all must be OK), then initialises at t = 0.
    pub fn init_with(&self, params: &[(&str, Val)]) {
        assert_eq!(self.set(params), Fmi2Status::Ok, "setting {params:?}: {:?}", self.lines());
        self.init();
    }

    /// fmi2DoStep(t, h, noSetFMUStatePriorToCurrentPoint = false).
    pub fn step(&self, t: f64, h: f64) -> Fmi2Status {
        fmi2DoStep(self.c, t, h, FMI2_FALSE)
    }

    /// Steps `n` times by `h` from `*t` (advancing it), returning the output
    /// bits after every step; panics unless every step is OK.
    pub fn run(&self, t: &mut f64, h: f64, n: usize) -> Vec<Vec<u64>> {
        (0..n)
            .map(|k| {
                let s = self.step(*t, h);
                assert_eq!(s, Fmi2Status::Ok, "step {k} at t = {t}: {:?}", self.lines());
                *t += h;
                self.output_bits()
            })
            .collect()
    }

    /// fmi2GetRealStatus(fmi2LastSuccessfulTime).
    pub fn last_successful_time(&self) -> (Fmi2Status, f64) {
        let mut x = f64::NAN;
        // SAFETY: one writable f64.
        let s = unsafe { fmi2GetRealStatus(self.c, Fmi2StatusKind::LastSuccessfulTime as c_int, &mut x) };
        (s, x)
    }

    /// fmi2GetFMUstate into a fresh pointer; panics unless OK.
    pub fn get_state(&self) -> Fmi2FmuState {
        let mut st: Fmi2FmuState = std::ptr::null_mut();
        // SAFETY: a writable state pointer.
        let s = unsafe { fmi2GetFMUstate(self.c, &mut st) };
        assert_eq!(s, Fmi2Status::Ok, "fmi2GetFMUstate: {:?}", self.lines());
        assert!(!st.is_null());
        st
    }

    /// fmi2FreeFMUstate; panics unless OK.
    pub fn free_state(&self, mut st: Fmi2FmuState) {
        // SAFETY: a state from this library.
        let s = unsafe { fmi2FreeFMUstate(self.c, &mut st) };
        assert_eq!(s, Fmi2Status::Ok, "fmi2FreeFMUstate: {:?}", self.lines());
        assert!(st.is_null(), "fmi2FreeFMUstate must null the pointer");
    }

    /// Serialises `st` through fmi2SerializedFMUstateSize + fmi2SerializeFMUstate.
    pub fn serialize(&self, st: Fmi2FmuState) -> Vec<u8> {
        let mut size = 0usize;
        // SAFETY: a state from this library and a writable size.
        let s = unsafe { fmi2SerializedFMUstateSize(self.c, st, &mut size) };
        assert_eq!(s, Fmi2Status::Ok, "fmi2SerializedFMUstateSize: {:?}", self.lines());
        assert!(size > 0);
        let mut buf = vec![0u8; size];
        // SAFETY: `size` writable bytes.
        let s = unsafe { fmi2SerializeFMUstate(self.c, st, buf.as_mut_ptr() as *mut Fmi2Byte, size) };
        assert_eq!(s, Fmi2Status::Ok, "fmi2SerializeFMUstate: {:?}", self.lines());
        buf
    }

    /// fmi2DeSerializeFMUstate into a fresh pointer; returns the status and the state.
    pub fn deserialize(&self, bytes: &[u8]) -> (Fmi2Status, Fmi2FmuState) {
        let mut st: Fmi2FmuState = std::ptr::null_mut();
        // SAFETY: `bytes.len()` readable bytes, a writable state pointer.
        let s = unsafe { fmi2DeSerializeFMUstate(self.c, bytes.as_ptr() as *const Fmi2Byte, bytes.len(), &mut st) };
        (s, st)
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        if !self.c.is_null() {
            fmi2FreeInstance(self.c);
            self.c = std::ptr::null_mut();
        }
        // `rec` is dropped after the instance that points at it.
    }
}

/// A reference run on a fresh instance: set `params`, initialise at 0, then
/// step `n` times by `h`; the output bits after every step.
pub fn reference_run(name: &str, params: &[(&str, Val)], h: f64, n: usize) -> Vec<Vec<u64>> {
    let fmu = Fmu::new(name);
    fmu.init_with(params);
    let mut t = 0.0;
    fmu.run(&mut t, h, n)
}

/// Index of the first step at which two trajectories differ, if any.
pub fn first_difference(a: &[Vec<u64>], b: &[Vec<u64>]) -> Option<usize> {
    assert_eq!(a.len(), b.len(), "trajectories of different lengths");
    a.iter().zip(b).position(|(x, y)| x != y)
}

/// Asserts two trajectories are identical bit for bit, naming the first step that is not.
pub fn assert_same(a: &[Vec<u64>], b: &[Vec<u64>], what: &str) {
    if let Some(k) = first_difference(a, b) {
        let fa: Vec<f64> = a[k].iter().map(|&x| f64::from_bits(x)).collect();
        let fb: Vec<f64> = b[k].iter().map(|&x| f64::from_bits(x)).collect();
        panic!("{what}: trajectories differ first at step {k}:\n{fa:?}\n{fb:?}");
    }
}

// ---------------------------------------------------------------------------
// Shared by the C API test files
// ---------------------------------------------------------------------------

pub const H: f64 = 0.01;

/// One call of the API on an instance, boxed so that cases can be listed in a table.
pub type ApiCall<'a> = Box<dyn Fn(&Fmu) -> Fmi2Status + 'a>;
/// A call on an instance already captured.
pub type BoundCall<'a> = Box<dyn Fn() -> Fmi2Status + 'a>;

pub fn with(base: &[(&'static str, Val)], extra: &[(&'static str, Val)]) -> Vec<(&'static str, Val)> {
    base.iter().chain(extra).copied().collect()
}

/// Parameters with which the run diverges within a second or two: a negative
/// derivative gain (the sweep's diverging gain set) drives the winches
/// against the payload's motion. (An RK4 step beyond the stability limit is
/// refused at initialisation now, so it no longer serves.)
pub const UNSTABLE: &[(&str, Val)] = &[("turbulence.enabled", Val::B(false)), ("wind.onset", Val::R(0.5)), ("controller.kd", Val::R(-50.0)), ("winch.limits", Val::B(false))];

/// Steps by `h` until a step is not fmi2OK (at most `max` steps); that status
/// and the communication point of the failing step.
pub fn step_until_failure(f: &Fmu, h: f64, max: usize) -> (Fmi2Status, f64) {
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

/// Gusts on from 0.5 s: the gust state must be reset and restored too.
pub const GUSTY: &[(&str, Val)] = &[("wind.onset", Val::R(0.5)), ("turbulence.seed", Val::I(3)), ("wind.speed", Val::R(12.0))];

// ---------------------------------------------------------------------------
// The C API as the tests call it
// ---------------------------------------------------------------------------

/// The exports, with safe shims for those whose only pointer is the instance:
/// the harness passes them null or a live instance only, which is their whole
/// contract.
pub mod api {
    #![allow(non_snake_case, unused_imports, clippy::missing_safety_doc)]
    use std::ffi::c_int;
    use tethered_aerostat::fmi2::export as x;
    use tethered_aerostat::fmi2::types::*;
    pub use tethered_aerostat::fmi2::export::{fmi2GetReal, fmi2GetInteger, fmi2GetBoolean, fmi2SetReal, fmi2SetInteger, fmi2SetBoolean, fmi2DeSerializeFMUstate, fmi2FreeFMUstate, fmi2GetBooleanStatus, fmi2GetFMUstate, fmi2GetRealStatus, fmi2GetString, fmi2Instantiate, fmi2SerializeFMUstate, fmi2SerializedFMUstateSize, fmi2SetDebugLogging, fmi2SetString, fmi2GetTypesPlatform, fmi2GetVersion, guarded};

    /// `fmi2FreeInstance` (safe: the harness's instances are live or null).
    pub fn fmi2FreeInstance(c: Fmi2Component)  {
        // SAFETY: see the module.
        unsafe { x::fmi2FreeInstance(c) }
    }

    /// `fmi2SetupExperiment` (safe: the harness's instances are live or null).
    pub fn fmi2SetupExperiment(c: Fmi2Component, tol_defined: Fmi2Boolean, tol: f64, start: f64, stop_defined: Fmi2Boolean, stop: f64) -> Fmi2Status {
        // SAFETY: see the module.
        unsafe { x::fmi2SetupExperiment(c, tol_defined, tol, start, stop_defined, stop) }
    }

    /// `fmi2EnterInitializationMode` (safe: the harness's instances are live or null).
    pub fn fmi2EnterInitializationMode(c: Fmi2Component) -> Fmi2Status {
        // SAFETY: see the module.
        unsafe { x::fmi2EnterInitializationMode(c) }
    }

    /// `fmi2ExitInitializationMode` (safe: the harness's instances are live or null).
    pub fn fmi2ExitInitializationMode(c: Fmi2Component) -> Fmi2Status {
        // SAFETY: see the module.
        unsafe { x::fmi2ExitInitializationMode(c) }
    }

    /// `fmi2Terminate` (safe: the harness's instances are live or null).
    pub fn fmi2Terminate(c: Fmi2Component) -> Fmi2Status {
        // SAFETY: see the module.
        unsafe { x::fmi2Terminate(c) }
    }

    /// `fmi2Reset` (safe: the harness's instances are live or null).
    pub fn fmi2Reset(c: Fmi2Component) -> Fmi2Status {
        // SAFETY: see the module.
        unsafe { x::fmi2Reset(c) }
    }

    /// `fmi2SetFMUstate` (safe: the harness's instances are live or null).
    pub fn fmi2SetFMUstate(c: Fmi2Component, state: Fmi2FmuState) -> Fmi2Status {
        // SAFETY: see the module.
        unsafe { x::fmi2SetFMUstate(c, state) }
    }

    /// `fmi2GetDirectionalDerivative` (safe: the harness's instances are live or null).
    pub fn fmi2GetDirectionalDerivative(c: Fmi2Component, u: *const Fmi2ValueReference, nu: usize, k: *const Fmi2ValueReference, nk: usize, dk: *const f64, du: *mut f64,) -> Fmi2Status {
        // SAFETY: see the module.
        unsafe { x::fmi2GetDirectionalDerivative(c, u, nu, k, nk, dk, du) }
    }

    /// `fmi2SetRealInputDerivatives` (safe: the harness's instances are live or null).
    pub fn fmi2SetRealInputDerivatives(c: Fmi2Component, vr: *const Fmi2ValueReference, nvr: usize, order: *const Fmi2Integer, value: *const f64) -> Fmi2Status {
        // SAFETY: see the module.
        unsafe { x::fmi2SetRealInputDerivatives(c, vr, nvr, order, value) }
    }

    /// `fmi2GetRealOutputDerivatives` (safe: the harness's instances are live or null).
    pub fn fmi2GetRealOutputDerivatives(c: Fmi2Component, vr: *const Fmi2ValueReference, nvr: usize, order: *const Fmi2Integer, value: *mut f64) -> Fmi2Status {
        // SAFETY: see the module.
        unsafe { x::fmi2GetRealOutputDerivatives(c, vr, nvr, order, value) }
    }

    /// `fmi2DoStep` (safe: the harness's instances are live or null).
    pub fn fmi2DoStep(c: Fmi2Component, t: f64, h: f64, no_set_prior: Fmi2Boolean) -> Fmi2Status {
        // SAFETY: see the module.
        unsafe { x::fmi2DoStep(c, t, h, no_set_prior) }
    }

    /// `fmi2CancelStep` (safe: the harness's instances are live or null).
    pub fn fmi2CancelStep(c: Fmi2Component) -> Fmi2Status {
        // SAFETY: see the module.
        unsafe { x::fmi2CancelStep(c) }
    }

    /// `fmi2GetStatus` (safe: the harness's instances are live or null).
    pub fn fmi2GetStatus(c: Fmi2Component, kind: c_int, value: *mut Fmi2Status) -> Fmi2Status {
        // SAFETY: see the module.
        unsafe { x::fmi2GetStatus(c, kind, value) }
    }

    /// `fmi2GetIntegerStatus` (safe: the harness's instances are live or null).
    pub fn fmi2GetIntegerStatus(c: Fmi2Component, kind: c_int, value: *mut Fmi2Integer) -> Fmi2Status {
        // SAFETY: see the module.
        unsafe { x::fmi2GetIntegerStatus(c, kind, value) }
    }

    /// `fmi2GetStringStatus` (safe: the harness's instances are live or null).
    pub fn fmi2GetStringStatus(c: Fmi2Component, kind: c_int, value: *mut Fmi2String) -> Fmi2Status {
        // SAFETY: see the module.
        unsafe { x::fmi2GetStringStatus(c, kind, value) }
    }

}
