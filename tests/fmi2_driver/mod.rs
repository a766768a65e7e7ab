//! A byte-driven FMI 2.0 C-API driver, shared by the libFuzzer targets in
//! `fuzz/` and the stable property test `tests/fmi2_fuzz_props.rs`.
//!
//! It reaches the FMU only through its exported C symbols (declared here with
//! `extern "C"`, resolved against the linked `tethered_aerostat` rlib), and
//! takes value references, types, causalities and the GUID from the checked-in
//! `modelDescription/modelDescription.xml`, so it survives any move of the
//! crate's Rust paths. [`run`] decodes the input bytes into a sequence of FMI
//! calls with arguments (random order, NULL arrays, NaN/inf/huge values, wrong
//! value references, FMU states and serialised bytes from another instance,
//! garbage serialised bytes; never a dangling non-NULL pointer) and checks
//! after every call:
//!
//! * the status is a valid `fmi2Status` and not fmi2Fatal (fmi2Fatal only
//!   comes from a caught panic) nor fmi2Pending (steps are synchronous);
//! * no Real read with fmi2OK is NaN or infinite, every Boolean read is 0 or 1,
//!   every slot of a successful Get is written;
//! * a Get after a successful Set returns the value set (until a Reset or an
//!   FMU-state restore changes the parameters wholesale);
//! * fmi2Instantiate returns an instance exactly when its arguments are valid;
//! * every log message is a non-NULL string without a raw '%' and with a valid status.
//!
//! A panic escaping an `extern "C"` function aborts the process, which both
//! harnesses report as a failure. To bound the CPU time one input can buy, a
//! positive finite communication step is capped at 50 ms and the structural
//! cost parameters (element counts, RK4 step, adaptive tolerance, gust sample
//! interval, controller.type: the paper's PID) are kept in a cheap range when
//! the value would be accepted.
#![allow(dead_code, non_snake_case)]

use std::collections::HashMap;
use std::ffi::{CStr, CString, c_char, c_int, c_uint, c_void};
use std::fmt::Write as _;
use std::sync::Mutex;

// ---------------------------------------------------------------------------
// The C API, as an importer declares it
// ---------------------------------------------------------------------------

type Component = *mut c_void;
type State = *mut c_void;
type Vr = c_uint;
/// `fmi2CallbackLogger` (variadic in C).
type Logger = unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char, ...);

#[repr(C)]
struct Callbacks {
    logger: Option<Logger>,
    allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    step_finished: Option<unsafe extern "C" fn(*mut c_void, c_int)>,
    component_environment: *mut c_void,
}

// Statuses are received as c_int (ABI-identical to the C enum), so an
// out-of-range value is detected rather than undefined behaviour.
unsafe extern "C" {
    fn fmi2GetTypesPlatform() -> *const c_char;
    fn fmi2GetVersion() -> *const c_char;
    fn fmi2Instantiate(name: *const c_char, kind: c_int, guid: *const c_char, res: *const c_char, cb: *const Callbacks, visible: c_int, logging: c_int) -> Component;
    fn fmi2FreeInstance(c: Component);
    fn fmi2SetDebugLogging(c: Component, on: c_int, n: usize, cats: *const *const c_char) -> c_int;
    fn fmi2SetupExperiment(c: Component, tol_defined: c_int, tol: f64, start: f64, stop_defined: c_int, stop: f64) -> c_int;
    fn fmi2EnterInitializationMode(c: Component) -> c_int;
    fn fmi2ExitInitializationMode(c: Component) -> c_int;
    fn fmi2Terminate(c: Component) -> c_int;
    fn fmi2Reset(c: Component) -> c_int;
    fn fmi2GetReal(c: Component, vr: *const Vr, n: usize, v: *mut f64) -> c_int;
    fn fmi2GetInteger(c: Component, vr: *const Vr, n: usize, v: *mut c_int) -> c_int;
    fn fmi2GetBoolean(c: Component, vr: *const Vr, n: usize, v: *mut c_int) -> c_int;
    fn fmi2GetString(c: Component, vr: *const Vr, n: usize, v: *mut *const c_char) -> c_int;
    fn fmi2SetReal(c: Component, vr: *const Vr, n: usize, v: *const f64) -> c_int;
    fn fmi2SetInteger(c: Component, vr: *const Vr, n: usize, v: *const c_int) -> c_int;
    fn fmi2SetBoolean(c: Component, vr: *const Vr, n: usize, v: *const c_int) -> c_int;
    fn fmi2SetString(c: Component, vr: *const Vr, n: usize, v: *const *const c_char) -> c_int;
    fn fmi2GetFMUstate(c: Component, s: *mut State) -> c_int;
    fn fmi2SetFMUstate(c: Component, s: State) -> c_int;
    fn fmi2FreeFMUstate(c: Component, s: *mut State) -> c_int;
    fn fmi2SerializedFMUstateSize(c: Component, s: State, size: *mut usize) -> c_int;
    fn fmi2SerializeFMUstate(c: Component, s: State, bytes: *mut c_char, size: usize) -> c_int;
    fn fmi2DeSerializeFMUstate(c: Component, bytes: *const c_char, size: usize, s: *mut State) -> c_int;
    fn fmi2GetDirectionalDerivative(c: Component, u: *const Vr, nu: usize, k: *const Vr, nk: usize, dk: *const f64, du: *mut f64) -> c_int;
    fn fmi2SetRealInputDerivatives(c: Component, vr: *const Vr, n: usize, order: *const c_int, v: *const f64) -> c_int;
    fn fmi2GetRealOutputDerivatives(c: Component, vr: *const Vr, n: usize, order: *const c_int, v: *mut f64) -> c_int;
    fn fmi2DoStep(c: Component, t: f64, h: f64, no_prior: c_int) -> c_int;
    fn fmi2CancelStep(c: Component) -> c_int;
    fn fmi2GetStatus(c: Component, kind: c_int, v: *mut c_int) -> c_int;
    fn fmi2GetRealStatus(c: Component, kind: c_int, v: *mut f64) -> c_int;
    fn fmi2GetIntegerStatus(c: Component, kind: c_int, v: *mut c_int) -> c_int;
    fn fmi2GetBooleanStatus(c: Component, kind: c_int, v: *mut c_int) -> c_int;
    fn fmi2GetStringStatus(c: Component, kind: c_int, v: *mut *const c_char) -> c_int;
}

const OK: c_int = 0;
const WARNING: c_int = 1;
const DISCARD: c_int = 2;
const ERROR: c_int = 3;
const FATAL: c_int = 4;
const PENDING: c_int = 5;
const LAST_SUCCESSFUL_TIME: c_int = 2;

// ---------------------------------------------------------------------------
// The variables, from modelDescription.xml
// ---------------------------------------------------------------------------

/// The checked-in model description (a test keeps it equal to the generated one).
pub const MODEL_DESCRIPTION: &str = include_str!("../../modelDescription/modelDescription.xml");

/// Base type of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ty {
    /// fmi2Real.
    Real,
    /// fmi2Integer.
    Integer,
    /// fmi2Boolean.
    Boolean,
}

/// One `ScalarVariable`.
#[derive(Debug, Clone)]
pub struct Var {
    /// Name.
    pub name: String,
    /// Value reference.
    pub vr: Vr,
    /// Type.
    pub ty: Ty,
    /// `causality` attribute.
    pub causality: String,
    /// `variability` attribute.
    pub variability: String,
    /// `start`, if any (booleans as 0/1).
    pub start: Option<f64>,
    /// `min`, if any.
    pub min: Option<f64>,
    /// `max`, if any.
    pub max: Option<f64>,
}

/// The model's GUID and variables.
#[derive(Debug, Clone)]
pub struct Model {
    /// `guid` attribute.
    pub guid: String,
    /// Every variable, in document order.
    pub vars: Vec<Var>,
}

fn attr(e: &quick_xml::events::BytesStart, key: &str) -> Option<String> {
    e.attributes().flatten().find(|a| a.key.as_ref() == key.as_bytes()).map(|a| a.unescape_value().expect("attribute text").into_owned())
}

fn num(s: Option<String>) -> Option<f64> {
    s.map(|s| match s.as_str() {
        "true" => 1.0,
        "false" => 0.0,
        _ => s.parse().unwrap_or_else(|_| panic!("not a number in the model description: {s}")),
    })
}

/// Parses [`MODEL_DESCRIPTION`].
pub fn model() -> Model {
    use quick_xml::events::Event;
    let mut r = quick_xml::Reader::from_str(MODEL_DESCRIPTION);
    let mut guid = None;
    let mut vars = Vec::new();
    let mut open: Option<Var> = None;
    loop {
        match r.read_event().expect("well-formed modelDescription.xml") {
            Event::Eof => break,
            Event::Start(e) | Event::Empty(e) => match e.name().as_ref() {
                b"fmiModelDescription" => guid = attr(&e, "guid"),
                b"ScalarVariable" => {
                    open = Some(Var {
                        name: attr(&e, "name").expect("name"),
                        vr: attr(&e, "valueReference").expect("valueReference").parse().expect("valueReference is a number"),
                        ty: Ty::Real,
                        causality: attr(&e, "causality").unwrap_or_else(|| "local".into()),
                        variability: attr(&e, "variability").unwrap_or_else(|| "continuous".into()),
                        start: None,
                        min: None,
                        max: None,
                    })
                }
                t @ (b"Real" | b"Integer" | b"Boolean") => {
                    let mut v = open.take().expect("a type element inside a ScalarVariable");
                    v.ty = match t {
                        b"Real" => Ty::Real,
                        b"Integer" => Ty::Integer,
                        _ => Ty::Boolean,
                    };
                    v.start = num(attr(&e, "start"));
                    v.min = num(attr(&e, "min"));
                    v.max = num(attr(&e, "max"));
                    vars.push(v);
                }
                _ => {}
            },
            _ => {}
        }
    }
    Model { guid: guid.expect("a guid attribute"), vars }
}

// ---------------------------------------------------------------------------
// The logger
// ---------------------------------------------------------------------------

/// What one instance's logger saw.
#[derive(Default)]
struct Recorder {
    lines: Mutex<usize>,
    problems: Mutex<Vec<String>>,
}

unsafe extern "C" fn record(env: *mut c_void, instance: *const c_char, status: c_int, category: *const c_char, message: *const c_char) {
    if env.is_null() {
        return;
    }
    // SAFETY: every instance made here gets a live Recorder as environment.
    let rec = unsafe { &*(env as *const Recorder) };
    *rec.lines.lock().unwrap_or_else(|e| e.into_inner()) += 1;
    let mut bad = Vec::new();
    if !(0..=PENDING).contains(&status) {
        bad.push(format!("log line with invalid status {status}"));
    }
    for (what, p) in [("instanceName", instance), ("category", category), ("message", message)] {
        if p.is_null() {
            bad.push(format!("log line with a NULL {what}"));
        }
    }
    if !message.is_null() {
        // SAFETY: the FMU passes NUL-terminated strings.
        let m = unsafe { CStr::from_ptr(message) }.to_string_lossy();
        if m.contains('%') {
            bad.push(format!("raw '%' in a log message (a printf format): {m}"));
        }
    }
    if !bad.is_empty() {
        rec.problems.lock().unwrap_or_else(|e| e.into_inner()).extend(bad);
    }
}

/// The recording logger as the variadic callback type. Sound on x86-64 and
/// AArch64: the five named arguments are passed as in a non-variadic call and
/// the callee never reads a variadic one (same argument as tests/fmi2_common).
fn logger() -> Logger {
    let f: unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char) = record;
    // SAFETY: see above.
    unsafe { std::mem::transmute::<unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char), Logger>(f) }
}

#[cfg(not(any(target_arch = "x86_64", target_arch = "aarch64")))]
compile_error!("the recording logger's non-variadic-for-variadic cast is only argued sound on x86-64 and AArch64");

// ---------------------------------------------------------------------------
// Input decoding
// ---------------------------------------------------------------------------

/// Reads the fuzzer's bytes; zeros once they run out.
struct Input<'a> {
    data: &'a [u8],
    pos: usize,
}

impl Input<'_> {
    fn done(&self) -> bool {
        self.pos >= self.data.len()
    }
    fn u8(&mut self) -> u8 {
        let b = self.data.get(self.pos).copied().unwrap_or(0);
        self.pos += 1;
        b
    }
    fn u32(&mut self) -> u32 {
        u32::from_le_bytes([self.u8(), self.u8(), self.u8(), self.u8()])
    }
    fn u64(&mut self) -> u64 {
        (self.u32() as u64) | ((self.u32() as u64) << 32)
    }
    fn bool(&mut self) -> bool {
        self.u8() & 1 == 1
    }
    /// One of `n` choices.
    fn pick(&mut self, n: usize) -> usize {
        self.u8() as usize % n
    }
    /// Up to `max` raw bytes.
    fn bytes(&mut self, max: usize) -> Vec<u8> {
        let n = self.pick(max + 1);
        (0..n).map(|_| self.u8()).collect()
    }
    /// An interesting f64, or `typical` values of the variable.
    fn real(&mut self, typical: &[f64]) -> f64 {
        const SPECIAL: [f64; 16] = [
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            0.0,
            -0.0,
            1e-300,
            -1e-300,
            5e-324,
            1e300,
            -1e300,
            f64::MAX,
            f64::MIN,
            f64::MIN_POSITIVE,
            1.0,
            -1.0,
            f64::EPSILON,
        ];
        match self.pick(8) {
            0 | 1 => SPECIAL[self.pick(SPECIAL.len())],
            2 => f64::from_bits(self.u64()),
            3 => (self.u8() as i8) as f64 * 0.25,
            _ if !typical.is_empty() => {
                let x = typical[self.pick(typical.len())];
                match self.pick(8) {
                    0 => x * 2.0,
                    1 => x * 0.5,
                    2 => -x,
                    3 => next_up(x),
                    4 => next_down(x),
                    _ => x,
                }
            }
            _ => 0.5,
        }
    }
    fn int(&mut self, typical: &[i32]) -> i32 {
        match self.pick(6) {
            0 => [i32::MIN, i32::MAX, -1, 0, 1, 2, 3][self.pick(7)],
            1 => self.u32() as i32,
            _ if !typical.is_empty() => {
                let x = typical[self.pick(typical.len())];
                x.wrapping_add(self.pick(5) as i32 - 2)
            }
            _ => 1,
        }
    }
}

fn next_up(x: f64) -> f64 {
    if x.is_nan() || x == f64::INFINITY {
        x
    } else if x == 0.0 {
        5e-324
    } else if x > 0.0 {
        f64::from_bits(x.to_bits() + 1)
    } else {
        f64::from_bits(x.to_bits() - 1)
    }
}

fn next_down(x: f64) -> f64 {
    -next_up(-x)
}

// ---------------------------------------------------------------------------
// The run
// ---------------------------------------------------------------------------

/// What a Get should return after a successful Set.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Expect {
    Real(f64),
    Int(i32),
    Bool(bool),
}

/// One instance slot.
struct Slot {
    c: Component,
    rec: Box<Recorder>,
    /// Values set with fmi2OK since the last wholesale change.
    expect: HashMap<Vr, Expect>,
    /// The driver's idea of the instance's time, for fmi2DoStep.
    time: f64,
    start: f64,
}

/// The driver's state: two instance slots, a pool of FMU states, and the last
/// serialised bytes; everything is freed when it drops.
struct Driver {
    model: Model,
    slots: [Option<Slot>; 2],
    states: Vec<State>,
    serialized: Vec<u8>,
    trace: String,
    /// Calls made so far.
    pub calls: usize,
}

const MAX_CALLS: usize = 96;
const STATE_POOL: usize = 3;
const MAX_STEP_S: f64 = 0.05;

impl Driver {
    fn new() -> Self {
        Driver { model: model(), slots: [None, None], states: vec![std::ptr::null_mut(); STATE_POOL], serialized: Vec::new(), trace: String::new(), calls: 0 }
    }

    fn log(&mut self, s: impl AsRef<str>) {
        let _ = writeln!(self.trace, "{:3}: {}", self.calls, s.as_ref());
    }

    fn fail(&self, why: impl AsRef<str>) -> String {
        format!("invariant broken: {}\ncall sequence:\n{}", why.as_ref(), self.trace)
    }

    /// Checks a returned status (and any logger complaint of the slot).
    fn check(&mut self, slot: Option<usize>, what: &str, status: c_int) -> Result<c_int, String> {
        self.calls += 1;
        self.log(format!("  -> {}", status_name(status)));
        if let Some(i) = slot
            && let Some(s) = &self.slots[i]
        {
            let problems = std::mem::take(&mut *s.rec.problems.lock().unwrap_or_else(|e| e.into_inner()));
            if !problems.is_empty() {
                return Err(self.fail(format!("{what}: {problems:?}")));
            }
        }
        match status {
            OK | WARNING | DISCARD | ERROR => Ok(status),
            FATAL => Err(self.fail(format!("{what} returned fmi2Fatal (only a caught panic does)"))),
            PENDING => Err(self.fail(format!("{what} returned fmi2Pending (steps are synchronous)"))),
            s => Err(self.fail(format!("{what} returned the invalid status {s}"))),
        }
    }

    /// The component argument: slot 0, slot 1 (NULL where empty), or NULL.
    fn component(&mut self, inp: &mut Input) -> (Option<usize>, Component) {
        match inp.pick(16) {
            0 => (None, std::ptr::null_mut()),
            k => {
                let i = k % 2;
                (Some(i), self.slots[i].as_ref().map_or(std::ptr::null_mut(), |s| s.c))
            }
        }
    }

    /// A value-reference list: valid ones of `ty` mostly, sometimes of another
    /// type, or unknown ones; up to 4.
    fn vrs(&mut self, inp: &mut Input, ty: Option<Ty>) -> Vec<Vr> {
        let n = match inp.pick(8) {
            0 => 0,
            1 => 2 + inp.pick(3),
            _ => 1,
        };
        (0..n)
            .map(|_| match inp.pick(10) {
                0 => [self.model.vars.len() as Vr, Vr::MAX, 1 << 31, 1000][inp.pick(4)],
                1 => self.model.vars[inp.pick(self.model.vars.len())].vr,
                _ => {
                    let of: Vec<&Var> = self.model.vars.iter().filter(|v| ty.is_none_or(|t| v.ty == t)).collect();
                    of[inp.pick(of.len())].vr
                }
            })
            .collect()
    }

    fn var(&self, vr: Vr) -> Option<&Var> {
        self.model.vars.iter().find(|v| v.vr == vr)
    }

    /// A Real value for `vr`, kept cheap for the cost parameters.
    fn real_for(&self, inp: &mut Input, vr: Vr) -> f64 {
        let v = self.var(vr);
        let typical: Vec<f64> = v.map(|v| [v.start, v.min, v.max].into_iter().flatten().collect()).unwrap_or_default();
        let x = inp.real(&typical);
        match v.map(|v| v.name.as_str()) {
            Some("solver.step") if (1e-6..2e-4).contains(&x) => 2e-4,
            Some("solver.tolerance") if (1e-12..1e-7).contains(&x) => 1e-7,
            Some("turbulence.sample_interval") if (1e-4..5e-3).contains(&x) => 5e-3,
            _ => x,
        }
    }

    fn int_for(&self, inp: &mut Input, vr: Vr) -> i32 {
        let v = self.var(vr);
        let typical: Vec<i32> = v.map(|v| [v.start, v.min, v.max].into_iter().flatten().map(|x| x as i32).collect()).unwrap_or_default();
        let x = inp.int(&typical);
        match v.map(|v| v.name.as_str()) {
            Some("tether.elements" | "leash.elements") if (17..=10000).contains(&x) => 16,
            // The scheduled PID and the LQR design 13 operating points when
            // the model is built (~0.5 s): the paper's PID instead.
            Some("controller.type") if (1..=2).contains(&x) => 0,
            _ => x,
        }
    }

    /// Checks every OK Get value against what was set.
    fn check_expect(&self, slot: Option<usize>, vrs: &[Vr], got: &[Expect]) -> Result<(), String> {
        let Some(s) = slot.and_then(|i| self.slots[i].as_ref()) else { return Ok(()) };
        for (vr, g) in vrs.iter().zip(got) {
            if let Some(e) = s.expect.get(vr) {
                let same = match (e, g) {
                    (Expect::Real(a), Expect::Real(b)) => a.to_bits() == b.to_bits() || a == b,
                    _ => e == g,
                };
                if !same {
                    let name = self.var(*vr).map_or("?", |v| v.name.as_str());
                    return Err(self.fail(format!("Get of {name} (vr {vr}) after a successful Set returned {g:?}, {e:?} was set")));
                }
            }
        }
        Ok(())
    }

    fn record_set(&mut self, slot: Option<usize>, vrs: &[Vr], vals: &[Expect]) {
        if let Some(s) = slot.and_then(|i| self.slots[i].as_mut()) {
            for (vr, v) in vrs.iter().zip(vals) {
                s.expect.insert(*vr, *v);
            }
        }
    }

    /// Makes one call decoded from `inp`.
    fn step(&mut self, inp: &mut Input) -> Result<(), String> {
        match inp.pick(34) {
            0 => self.instantiate(inp),
            33 => {
                // A macro of valid calls, so that sequences leave the Error state:
                // fmi2Reset, Enter and ExitInitializationMode.
                let i = inp.pick(2);
                let Some(c) = self.slots[i].as_ref().map(|s| s.c) else { return Ok(()) };
                for (what, f) in [
                    ("fmi2Reset", fmi2Reset as unsafe extern "C" fn(Component) -> c_int),
                    ("fmi2EnterInitializationMode", fmi2EnterInitializationMode),
                    ("fmi2ExitInitializationMode", fmi2ExitInitializationMode),
                ] {
                    self.log(format!("{what}(Some({i}))"));
                    let s = unsafe { f(c) };
                    if self.check(Some(i), what, s)? != OK {
                        return Ok(());
                    }
                    if what == "fmi2Reset"
                        && let Some(sl) = self.slots[i].as_mut()
                    {
                        sl.expect.clear();
                        (sl.time, sl.start) = (0.0, 0.0);
                    }
                }
                Ok(())
            }
            1 => {
                let i = inp.pick(2);
                if let Some(s) = self.slots[i].take() {
                    self.log(format!("fmi2FreeInstance(slot {i})"));
                    unsafe { fmi2FreeInstance(s.c) };
                    drop(s);
                } else {
                    self.log("fmi2FreeInstance(NULL)");
                    unsafe { fmi2FreeInstance(std::ptr::null_mut()) };
                }
                self.calls += 1;
                Ok(())
            }
            2 => {
                let (i, c) = self.component(inp);
                let on = inp.u8() as c_int % 3;
                let names: Vec<CString> = (0..inp.pick(4))
                    .map(|_| CString::new(["logStatusError", "logStatusWarning", "logEvents", "logAll", "nonsense", "", "50%"][inp.pick(7)]).unwrap())
                    .collect();
                let mut ptrs: Vec<*const c_char> = names.iter().map(|s| s.as_ptr()).collect();
                if !ptrs.is_empty() && inp.pick(6) == 0 {
                    let k = inp.pick(ptrs.len());
                    ptrs[k] = std::ptr::null();
                }
                let null_array = !ptrs.is_empty() && inp.pick(8) == 0;
                self.log(format!("fmi2SetDebugLogging({i:?}, {on}, {:?}{})", names, if null_array { ", NULL array" } else { "" }));
                let p = if null_array { std::ptr::null() } else { ptrs.as_ptr() };
                let s = unsafe { fmi2SetDebugLogging(c, on, ptrs.len(), p) };
                self.check(i, "fmi2SetDebugLogging", s).map(drop)
            }
            3 => {
                let (i, c) = self.component(inp);
                let tol_defined = inp.u8() as c_int % 3;
                let tol = inp.real(&[1e-4]);
                let start = if inp.pick(3) == 0 { inp.real(&[0.0, 10.0]) } else { 0.0 };
                let stop_defined = inp.u8() as c_int % 3;
                let stop = inp.real(&[60.0, start, start + 0.1]);
                self.log(format!("fmi2SetupExperiment({i:?}, {tol_defined}, {tol:e}, {start:e}, {stop_defined}, {stop:e})"));
                let s = unsafe { fmi2SetupExperiment(c, tol_defined, tol, start, stop_defined, stop) };
                let s = self.check(i, "fmi2SetupExperiment", s)?;
                if s == OK
                    && let Some(sl) = i.and_then(|i| self.slots[i].as_mut())
                {
                    sl.start = start;
                    sl.time = start;
                }
                Ok(())
            }
            4 => self.no_arg(inp, "fmi2EnterInitializationMode", fmi2EnterInitializationMode),
            5 => {
                let (i, s) = self.no_arg_status(inp, "fmi2ExitInitializationMode", fmi2ExitInitializationMode)?;
                if s == OK
                    && let Some(sl) = i.and_then(|i| self.slots[i].as_mut())
                {
                    sl.time = sl.start;
                }
                Ok(())
            }
            6 => self.no_arg(inp, "fmi2Terminate", fmi2Terminate),
            7 => {
                let (i, s) = self.no_arg_status(inp, "fmi2Reset", fmi2Reset)?;
                if s == OK
                    && let Some(sl) = i.and_then(|i| self.slots[i].as_mut())
                {
                    sl.expect.clear();
                    sl.time = 0.0;
                    sl.start = 0.0;
                }
                Ok(())
            }
            8 => self.get_real(inp),
            9 => self.get_int(inp, false),
            10 => self.get_int(inp, true),
            11 => {
                let (i, c) = self.component(inp);
                let vrs = self.vrs(inp, None);
                let mut out = vec![std::ptr::null::<c_char>(); vrs.len()];
                let (vp, op) = self.arrays(inp, &vrs, out.as_mut_ptr());
                self.log(format!("fmi2GetString({i:?}, {vrs:?})"));
                let s = unsafe { fmi2GetString(c, vp, vrs.len(), op) };
                self.check(i, "fmi2GetString", s).map(drop)
            }
            12 => self.set_real(inp),
            13 => self.set_int(inp, false),
            14 => self.set_int(inp, true),
            15 => {
                let (i, c) = self.component(inp);
                let vrs = self.vrs(inp, None);
                let text = CString::new("text").unwrap();
                let vals = vec![text.as_ptr(); vrs.len()];
                let vp = if !vrs.is_empty() && inp.pick(6) == 0 { std::ptr::null() } else { vrs.as_ptr() };
                self.log(format!("fmi2SetString({i:?}, {vrs:?})"));
                let s = unsafe { fmi2SetString(c, vp, vrs.len(), vals.as_ptr()) };
                self.check(i, "fmi2SetString", s).map(drop)
            }
            16 => {
                let (i, c) = self.component(inp);
                let k = inp.pick(STATE_POOL + 1);
                self.log(format!("fmi2GetFMUstate({i:?}, pool {k})"));
                let s = if k == STATE_POOL { unsafe { fmi2GetFMUstate(c, std::ptr::null_mut()) } } else { unsafe { fmi2GetFMUstate(c, &mut self.states[k]) } };
                let s = self.check(i, "fmi2GetFMUstate", s)?;
                if s == OK && k < STATE_POOL && self.states[k].is_null() {
                    return Err(self.fail("fmi2GetFMUstate returned OK and a NULL state"));
                }
                Ok(())
            }
            17 => {
                let (i, c) = self.component(inp);
                let k = inp.pick(STATE_POOL);
                self.log(format!("fmi2SetFMUstate({i:?}, pool {k}{})", if self.states[k].is_null() { " = NULL" } else { "" }));
                let s = unsafe { fmi2SetFMUstate(c, self.states[k]) };
                let s = self.check(i, "fmi2SetFMUstate", s)?;
                if s == OK {
                    self.after_restore(i)?;
                }
                Ok(())
            }
            18 => {
                let (i, c) = self.component(inp);
                let k = inp.pick(STATE_POOL + 1);
                self.log(format!("fmi2FreeFMUstate({i:?}, pool {k})"));
                let s = if k == STATE_POOL { unsafe { fmi2FreeFMUstate(c, std::ptr::null_mut()) } } else { unsafe { fmi2FreeFMUstate(c, &mut self.states[k]) } };
                let s = self.check(i, "fmi2FreeFMUstate", s)?;
                if s == OK && k < STATE_POOL && !self.states[k].is_null() {
                    return Err(self.fail("fmi2FreeFMUstate returned OK and left the pointer non-NULL"));
                }
                Ok(())
            }
            19 => {
                let (i, c) = self.component(inp);
                let k = inp.pick(STATE_POOL);
                let null_size = inp.pick(8) == 0;
                let mut size = 0usize;
                self.log(format!("fmi2SerializedFMUstateSize({i:?}, pool {k}, {})", if null_size { "NULL" } else { "&size" }));
                let p = if null_size { std::ptr::null_mut() } else { &mut size as *mut usize };
                let s = unsafe { fmi2SerializedFMUstateSize(c, self.states[k], p) };
                let s = self.check(i, "fmi2SerializedFMUstateSize", s)?;
                if s == OK && size == 0 {
                    return Err(self.fail("fmi2SerializedFMUstateSize returned OK and size 0"));
                }
                Ok(())
            }
            20 => self.serialize(inp),
            21 => {
                let (i, c) = self.component(inp);
                let mut bytes = match inp.pick(4) {
                    0 => inp.bytes(64),
                    _ => self.serialized.clone(),
                };
                let how = inp.pick(6);
                match how {
                    0 if !bytes.is_empty() => {
                        let k = inp.pick(bytes.len());
                        bytes[k] ^= inp.u8() | 1;
                    }
                    1 => {
                        let n = inp.pick(bytes.len() + 1);
                        bytes.truncate(n);
                    }
                    _ => {}
                }
                let k = inp.pick(STATE_POOL + 1);
                let null_bytes = inp.pick(10) == 0;
                self.log(format!("fmi2DeSerializeFMUstate({i:?}, {} bytes{}, pool {k})", bytes.len(), if null_bytes { " as NULL" } else { "" }));
                let bp = if null_bytes { std::ptr::null() } else { bytes.as_ptr() as *const c_char };
                let s = if k == STATE_POOL {
                    unsafe { fmi2DeSerializeFMUstate(c, bp, bytes.len(), std::ptr::null_mut()) }
                } else {
                    unsafe { fmi2DeSerializeFMUstate(c, bp, bytes.len(), &mut self.states[k]) }
                };
                let s = self.check(i, "fmi2DeSerializeFMUstate", s)?;
                if s == OK && k < STATE_POOL && self.states[k].is_null() {
                    return Err(self.fail("fmi2DeSerializeFMUstate returned OK and a NULL state"));
                }
                Ok(())
            }
            22 => {
                let (i, c) = self.component(inp);
                let u = self.vrs(inp, Some(Ty::Real));
                let k = self.vrs(inp, Some(Ty::Real));
                let dk = vec![1.0; k.len()];
                let mut du = vec![0.0; u.len()];
                self.log(format!("fmi2GetDirectionalDerivative({i:?}, {u:?}, {k:?})"));
                let s = unsafe { fmi2GetDirectionalDerivative(c, u.as_ptr(), u.len(), k.as_ptr(), k.len(), dk.as_ptr(), du.as_mut_ptr()) };
                self.check(i, "fmi2GetDirectionalDerivative", s).map(drop)
            }
            23 => {
                let (i, c) = self.component(inp);
                let vrs = self.vrs(inp, Some(Ty::Real));
                let order = vec![1 as c_int; vrs.len()];
                let vals = vec![inp.real(&[]); vrs.len()];
                self.log(format!("fmi2SetRealInputDerivatives({i:?}, {vrs:?})"));
                let s = unsafe { fmi2SetRealInputDerivatives(c, vrs.as_ptr(), vrs.len(), order.as_ptr(), vals.as_ptr()) };
                self.check(i, "fmi2SetRealInputDerivatives", s).map(drop)
            }
            24 => {
                let (i, c) = self.component(inp);
                let vrs = self.vrs(inp, Some(Ty::Real));
                let order = vec![1 as c_int; vrs.len()];
                let mut vals = vec![0.0; vrs.len()];
                self.log(format!("fmi2GetRealOutputDerivatives({i:?}, {vrs:?})"));
                let s = unsafe { fmi2GetRealOutputDerivatives(c, vrs.as_ptr(), vrs.len(), order.as_ptr(), vals.as_mut_ptr()) };
                self.check(i, "fmi2GetRealOutputDerivatives", s).map(drop)
            }
            25 | 26 => self.do_step(inp),
            27 => self.no_arg(inp, "fmi2CancelStep", fmi2CancelStep),
            28 => {
                let (i, c) = self.component(inp);
                let kind = inp.int(&[0, 1, 2, 3]);
                let mut v: c_int = -1;
                let null = inp.pick(6) == 0;
                self.log(format!("fmi2GetStatus({i:?}, {kind})"));
                let s = unsafe { fmi2GetStatus(c, kind, if null { std::ptr::null_mut() } else { &mut v }) };
                let s = self.check(i, "fmi2GetStatus", s)?;
                if s == OK && !null && !(0..=PENDING).contains(&v) {
                    return Err(self.fail(format!("fmi2GetStatus returned OK and the invalid status {v}")));
                }
                Ok(())
            }
            29 => {
                let (i, c) = self.component(inp);
                let kind = inp.int(&[LAST_SUCCESSFUL_TIME]);
                let mut v = f64::NAN;
                let null = inp.pick(6) == 0;
                self.log(format!("fmi2GetRealStatus({i:?}, {kind})"));
                let s = unsafe { fmi2GetRealStatus(c, kind, if null { std::ptr::null_mut() } else { &mut v }) };
                let s = self.check(i, "fmi2GetRealStatus", s)?;
                if s == OK && !null && !v.is_finite() {
                    return Err(self.fail(format!("fmi2GetRealStatus returned OK and {v}")));
                }
                Ok(())
            }
            30 => {
                let (i, c) = self.component(inp);
                let kind = inp.int(&[0, 1, 2, 3]);
                let mut v: c_int = -1;
                self.log(format!("fmi2GetIntegerStatus({i:?}, {kind})"));
                let s = unsafe { fmi2GetIntegerStatus(c, kind, &mut v) };
                self.check(i, "fmi2GetIntegerStatus", s).map(drop)
            }
            31 => {
                let (i, c) = self.component(inp);
                let kind = inp.int(&[3]);
                let mut v: c_int = -1;
                let null = inp.pick(6) == 0;
                self.log(format!("fmi2GetBooleanStatus({i:?}, {kind})"));
                let s = unsafe { fmi2GetBooleanStatus(c, kind, if null { std::ptr::null_mut() } else { &mut v }) };
                let s = self.check(i, "fmi2GetBooleanStatus", s)?;
                if s == OK && !null && v != 0 && v != 1 {
                    return Err(self.fail(format!("fmi2GetBooleanStatus returned OK and {v}")));
                }
                Ok(())
            }
            _ => {
                let (i, c) = self.component(inp);
                let kind = inp.int(&[0, 1]);
                let mut v: *const c_char = std::ptr::null();
                self.log(format!("fmi2GetStringStatus({i:?}, {kind}) + fmi2GetTypesPlatform + fmi2GetVersion"));
                let s = unsafe { fmi2GetStringStatus(c, kind, &mut v) };
                self.check(i, "fmi2GetStringStatus", s)?;
                // SAFETY: static NUL-terminated strings.
                let platform = unsafe { CStr::from_ptr(fmi2GetTypesPlatform()) };
                let version = unsafe { CStr::from_ptr(fmi2GetVersion()) };
                if platform != c"default" || version != c"2.0" {
                    return Err(self.fail(format!("fmi2GetTypesPlatform {platform:?}, fmi2GetVersion {version:?}")));
                }
                Ok(())
            }
        }
    }

    /// `vr` and value array pointers: NULL sometimes (with a non-zero count).
    fn arrays<T>(&self, inp: &mut Input, vrs: &[Vr], out: *mut T) -> (*const Vr, *mut T) {
        if vrs.is_empty() {
            return (vrs.as_ptr(), out);
        }
        match inp.pick(12) {
            0 => (std::ptr::null(), out),
            1 => (vrs.as_ptr(), std::ptr::null_mut()),
            _ => (vrs.as_ptr(), out),
        }
    }

    fn instantiate(&mut self, inp: &mut Input) -> Result<(), String> {
        let i = inp.pick(2);
        if let Some(s) = self.slots[i].take() {
            unsafe { fmi2FreeInstance(s.c) };
        }
        let rec = Box::new(Recorder::default());
        let name = [Some("a"), Some("b"), Some(""), None, Some("x%sy")][inp.pick(5)];
        let kind = [1, 1, 1, 0, 2, -1][inp.pick(6)];
        let guid = match inp.pick(5) {
            0..=2 => Some(self.model.guid.clone()),
            3 => Some("{nope}".to_string()),
            _ => None,
        };
        let cb_kind = [0, 0, 0, 1, 2][inp.pick(5)];
        let logging = inp.u8() as c_int % 3;
        let cb = Callbacks {
            logger: if cb_kind == 2 { None } else { Some(logger()) },
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: &*rec as *const Recorder as *mut c_void,
        };
        let name_c = name.map(|n| CString::new(n).unwrap());
        let guid_c = guid.as_ref().map(|g| CString::new(g.as_str()).unwrap());
        let res = CString::new("file:///nonexistent/resources").unwrap();
        self.log(format!("fmi2Instantiate(slot {i}, name {name:?}, type {kind}, guid {guid:?}, callbacks {}, loggingOn {logging})", ["ok", "NULL", "logger NULL"][cb_kind]));
        let c = unsafe {
            fmi2Instantiate(
                name_c.as_ref().map_or(std::ptr::null(), |s| s.as_ptr()),
                kind,
                guid_c.as_ref().map_or(std::ptr::null(), |s| s.as_ptr()),
                res.as_ptr(),
                if cb_kind == 1 { std::ptr::null() } else { &cb },
                0,
                logging,
            )
        };
        self.calls += 1;
        let valid = name.is_some_and(|n| !n.is_empty()) && kind == 1 && guid.as_deref() == Some(self.model.guid.as_str()) && cb_kind == 0;
        self.log(format!("  -> {}", if c.is_null() { "NULL" } else { "instance" }));
        let problems = std::mem::take(&mut *rec.problems.lock().unwrap_or_else(|e| e.into_inner()));
        if !c.is_null() {
            self.slots[i] = Some(Slot { c, rec, expect: HashMap::new(), time: 0.0, start: 0.0 });
        }
        if !problems.is_empty() {
            return Err(self.fail(format!("fmi2Instantiate: {problems:?}")));
        }
        if valid == c.is_null() {
            return Err(self.fail(format!("fmi2Instantiate returned {} for {} arguments", if c.is_null() { "NULL" } else { "an instance" }, if valid { "valid" } else { "invalid" })));
        }
        Ok(())
    }

    fn no_arg_status(&mut self, inp: &mut Input, what: &str, f: unsafe extern "C" fn(Component) -> c_int) -> Result<(Option<usize>, c_int), String> {
        let (i, c) = self.component(inp);
        self.log(format!("{what}({i:?})"));
        let s = unsafe { f(c) };
        Ok((i, self.check(i, what, s)?))
    }

    fn no_arg(&mut self, inp: &mut Input, what: &str, f: unsafe extern "C" fn(Component) -> c_int) -> Result<(), String> {
        self.no_arg_status(inp, what, f).map(drop)
    }

    /// After a restore the parameters changed wholesale: forget the expected
    /// values and ask the FMU for its time.
    fn after_restore(&mut self, i: Option<usize>) -> Result<(), String> {
        let Some(idx) = i else { return Ok(()) };
        let Some(sl) = self.slots[idx].as_mut() else { return Ok(()) };
        sl.expect.clear();
        let c = sl.c;
        let mut t = f64::NAN;
        self.log(format!("fmi2GetRealStatus({i:?}, fmi2LastSuccessfulTime)"));
        let s = unsafe { fmi2GetRealStatus(c, LAST_SUCCESSFUL_TIME, &mut t) };
        // Not allowed before initialisation (Instantiated): then Error, which is fine.
        let s = self.check(i, "fmi2GetRealStatus", s)?;
        if s == OK {
            if !t.is_finite() {
                return Err(self.fail(format!("fmi2GetRealStatus returned OK and {t}")));
            }
            if let Some(sl) = self.slots[idx].as_mut() {
                sl.time = t;
            }
        }
        Ok(())
    }

    fn get_real(&mut self, inp: &mut Input) -> Result<(), String> {
        let (i, c) = self.component(inp);
        let vrs = self.vrs(inp, Some(Ty::Real));
        let mut out = vec![f64::NAN; vrs.len()];
        let (vp, op) = self.arrays(inp, &vrs, out.as_mut_ptr());
        self.log(format!("fmi2GetReal({i:?}, {vrs:?})"));
        let s = unsafe { fmi2GetReal(c, vp, vrs.len(), op) };
        let s = self.check(i, "fmi2GetReal", s)?;
        if s == OK {
            self.log(format!("     = {out:?}"));
            if let Some(k) = out.iter().position(|x| !x.is_finite()) {
                let name = self.var(vrs[k]).map_or("?", |v| v.name.as_str());
                return Err(self.fail(format!("fmi2GetReal returned OK and {} for {name} (vr {})", out[k], vrs[k])));
            }
            let got: Vec<Expect> = out.iter().map(|&x| Expect::Real(x)).collect();
            self.check_expect(i, &vrs, &got)?;
        }
        Ok(())
    }

    fn get_int(&mut self, inp: &mut Input, boolean: bool) -> Result<(), String> {
        let (i, c) = self.component(inp);
        let vrs = self.vrs(inp, Some(if boolean { Ty::Boolean } else { Ty::Integer }));
        const UNWRITTEN: c_int = -123_456_789;
        let mut out = vec![UNWRITTEN; vrs.len()];
        let (vp, op) = self.arrays(inp, &vrs, out.as_mut_ptr());
        let what = if boolean { "fmi2GetBoolean" } else { "fmi2GetInteger" };
        self.log(format!("{what}({i:?}, {vrs:?})"));
        let s = unsafe { if boolean { fmi2GetBoolean(c, vp, vrs.len(), op) } else { fmi2GetInteger(c, vp, vrs.len(), op) } };
        let s = self.check(i, what, s)?;
        if s == OK {
            self.log(format!("     = {out:?}"));
            if out.contains(&UNWRITTEN) {
                return Err(self.fail(format!("{what} returned OK and left a value unwritten: {out:?}")));
            }
            if boolean && out.iter().any(|&b| b != 0 && b != 1) {
                return Err(self.fail(format!("fmi2GetBoolean returned OK and a value other than fmi2True/fmi2False: {out:?}")));
            }
            let got: Vec<Expect> = out.iter().map(|&x| if boolean { Expect::Bool(x != 0) } else { Expect::Int(x) }).collect();
            self.check_expect(i, &vrs, &got)?;
        }
        Ok(())
    }

    fn set_real(&mut self, inp: &mut Input) -> Result<(), String> {
        let (i, c) = self.component(inp);
        let vrs = self.vrs(inp, Some(Ty::Real));
        let vals: Vec<f64> = vrs.iter().map(|&vr| self.real_for(inp, vr)).collect();
        let vp = if !vrs.is_empty() && inp.pick(12) == 0 { std::ptr::null() } else { vrs.as_ptr() };
        let null_vals = !vrs.is_empty() && inp.pick(12) == 0;
        self.log(format!("fmi2SetReal({i:?}, {vrs:?}, {vals:?}{})", if vp.is_null() { ", vr NULL" } else if null_vals { ", value NULL" } else { "" }));
        let s = unsafe { fmi2SetReal(c, vp, vrs.len(), if null_vals { std::ptr::null() } else { vals.as_ptr() }) };
        if self.check(i, "fmi2SetReal", s)? == OK {
            let e: Vec<Expect> = vals.iter().map(|&x| Expect::Real(x)).collect();
            self.record_set(i, &vrs, &e);
        }
        Ok(())
    }

    fn set_int(&mut self, inp: &mut Input, boolean: bool) -> Result<(), String> {
        let (i, c) = self.component(inp);
        let vrs = self.vrs(inp, Some(if boolean { Ty::Boolean } else { Ty::Integer }));
        let vals: Vec<c_int> = vrs.iter().map(|&vr| if boolean { [0, 1, 1, 2, -1][inp.pick(5)] } else { self.int_for(inp, vr) }).collect();
        let vp = if !vrs.is_empty() && inp.pick(12) == 0 { std::ptr::null() } else { vrs.as_ptr() };
        let null_vals = !vrs.is_empty() && inp.pick(12) == 0;
        let what = if boolean { "fmi2SetBoolean" } else { "fmi2SetInteger" };
        self.log(format!("{what}({i:?}, {vrs:?}, {vals:?}{})", if vp.is_null() { ", vr NULL" } else if null_vals { ", value NULL" } else { "" }));
        let pv = if null_vals { std::ptr::null() } else { vals.as_ptr() };
        let s = unsafe { if boolean { fmi2SetBoolean(c, vp, vrs.len(), pv) } else { fmi2SetInteger(c, vp, vrs.len(), pv) } };
        if self.check(i, what, s)? == OK {
            let e: Vec<Expect> = vals.iter().map(|&x| if boolean { Expect::Bool(x != 0) } else { Expect::Int(x) }).collect();
            self.record_set(i, &vrs, &e);
        }
        Ok(())
    }

    fn serialize(&mut self, inp: &mut Input) -> Result<(), String> {
        let (i, c) = self.component(inp);
        let k = inp.pick(STATE_POOL);
        let mut size = 0usize;
        let st = self.states[k];
        self.log(format!("fmi2SerializedFMUstateSize({i:?}, pool {k})"));
        let s = unsafe { fmi2SerializedFMUstateSize(c, st, &mut size) };
        let s = self.check(i, "fmi2SerializedFMUstateSize", s)?;
        let size = if s == OK { size } else { inp.pick(64) };
        let (buf_len, pass) = match inp.pick(8) {
            0 => (size.saturating_sub(1), size.saturating_sub(1)),
            1 => (size + 7, size + 7),
            _ => (size, size),
        };
        let null_buf = inp.pick(10) == 0;
        let mut buf = vec![0u8; buf_len];
        self.log(format!("fmi2SerializeFMUstate({i:?}, pool {k}, {pass} bytes{})", if null_buf { " as NULL" } else { "" }));
        let s = unsafe { fmi2SerializeFMUstate(c, st, if null_buf { std::ptr::null_mut() } else { buf.as_mut_ptr() as *mut c_char }, pass) };
        if self.check(i, "fmi2SerializeFMUstate", s)? == OK && !null_buf {
            buf.truncate(size);
            self.serialized = buf;
        }
        Ok(())
    }

    fn do_step(&mut self, inp: &mut Input) -> Result<(), String> {
        let (i, c) = self.component(inp);
        let now = i.and_then(|i| self.slots[i].as_ref()).map_or(0.0, |s| s.time);
        let t = match inp.pick(12) {
            0 => now + 1.0,
            1 => f64::NAN,
            2 => now - 1e-3,
            _ => now,
        };
        let mut h = match inp.pick(4) {
            0 => inp.real(&[1e-3, 0.01]),
            _ => [1e-3, 0.01, 0.02, 0.05, 3e-3][inp.pick(5)],
        };
        if h.is_finite() && h > MAX_STEP_S {
            h = MAX_STEP_S;
        }
        self.log(format!("fmi2DoStep({i:?}, {t:e}, {h:e})"));
        let s = unsafe { fmi2DoStep(c, t, h, inp.u8() as c_int % 2) };
        let s = self.check(i, "fmi2DoStep", s)?;
        if s == OK
            && let Some(sl) = i.and_then(|i| self.slots[i].as_mut())
        {
            sl.time = t + h;
        }
        if s == DISCARD {
            self.after_discard(i)?;
        }
        Ok(())
    }

    fn after_discard(&mut self, i: Option<usize>) -> Result<(), String> {
        let Some(idx) = i else { return Ok(()) };
        let Some(c) = self.slots[idx].as_ref().map(|s| s.c) else { return Ok(()) };
        let mut t = f64::NAN;
        self.log(format!("fmi2GetRealStatus({i:?}, fmi2LastSuccessfulTime)"));
        let s = unsafe { fmi2GetRealStatus(c, LAST_SUCCESSFUL_TIME, &mut t) };
        if self.check(i, "fmi2GetRealStatus", s)? != OK || !t.is_finite() {
            return Err(self.fail(format!("after fmi2Discard, fmi2GetRealStatus(fmi2LastSuccessfulTime) gave {} and {t}", status_name(s))));
        }
        Ok(())
    }

    /// Frees every FMU state (through a live instance, or a fresh one made
    /// for that) and every instance.
    fn cleanup(&mut self) -> Result<(), String> {
        let mut bad = None;
        if self.states.iter().any(|s| !s.is_null()) {
            let rec = Box::new(Recorder::default());
            let cb = Callbacks {
                logger: Some(logger()),
                allocate_memory: None,
                free_memory: None,
                step_finished: None,
                component_environment: &*rec as *const Recorder as *mut c_void,
            };
            let guid = CString::new(self.model.guid.as_str()).unwrap();
            let c = unsafe { fmi2Instantiate(c"cleanup".as_ptr(), 1, guid.as_ptr(), c"".as_ptr(), &cb, 0, 0) };
            for k in 0..self.states.len() {
                if !self.states[k].is_null() {
                    let s = unsafe { fmi2FreeFMUstate(c, &mut self.states[k]) };
                    if s != OK || !self.states[k].is_null() {
                        bad = Some(format!("fmi2FreeFMUstate on a fresh instance gave {}", status_name(s)));
                    }
                }
            }
            unsafe { fmi2FreeInstance(c) };
        }
        for s in self.slots.iter_mut() {
            if let Some(s) = s.take() {
                unsafe { fmi2FreeInstance(s.c) };
            }
        }
        match bad {
            Some(b) => Err(self.fail(b)),
            None => Ok(()),
        }
    }
}

impl Drop for Driver {
    fn drop(&mut self) {
        let _ = self.cleanup();
    }
}

fn status_name(s: c_int) -> String {
    match s {
        OK => "fmi2OK".into(),
        WARNING => "fmi2Warning".into(),
        DISCARD => "fmi2Discard".into(),
        ERROR => "fmi2Error".into(),
        FATAL => "fmi2Fatal".into(),
        PENDING => "fmi2Pending".into(),
        s => format!("invalid status {s}"),
    }
}

/// Outcome of one run.
#[derive(Debug)]
pub struct Report {
    /// FMI calls made.
    pub calls: usize,
    /// The decoded call sequence with statuses.
    pub trace: String,
}

/// Decodes `data` into at most 96 FMI calls, makes them, checks the invariants
/// after each, frees everything; `Err` names the broken invariant and the call
/// sequence that broke it.
/// The prelude of valid calls chosen by the first bytes; the driver and the
/// position after them.
fn run_prelude(data: &[u8]) -> Result<(Driver, usize), String> {
    let mut d = Driver::new();
    let mut inp = Input { data, pos: 0 };
    // Most inputs start from a prelude of valid calls, so that the
    // interesting states are reached: 0 none, 1 an instance, 2 an initialised
    // instance, 3 two initialised instances.
    let prelude = inp.pick(4);
    for i in 0..[0, 1, 1, 2][prelude] {
        let rec = Box::new(Recorder::default());
        let cb = Callbacks { logger: Some(logger()), allocate_memory: None, free_memory: None, step_finished: None, component_environment: &*rec as *const Recorder as *mut c_void };
        let guid = CString::new(d.model.guid.as_str()).unwrap();
        let logging = inp.u8() as c_int % 2;
        let c = unsafe { fmi2Instantiate(c"fuzz".as_ptr(), 1, guid.as_ptr(), c"".as_ptr(), &cb, 0, logging) };
        d.calls += 1;
        d.log(format!("fmi2Instantiate(slot {i}, valid arguments, loggingOn {logging})"));
        if c.is_null() {
            return Err(d.fail("fmi2Instantiate returned NULL for valid arguments"));
        }
        d.slots[i] = Some(Slot { c, rec, expect: HashMap::new(), time: 0.0, start: 0.0 });
        if prelude >= 2 {
            for (what, f) in [("fmi2EnterInitializationMode", fmi2EnterInitializationMode as unsafe extern "C" fn(Component) -> c_int), ("fmi2ExitInitializationMode", fmi2ExitInitializationMode)] {
                d.log(format!("{what}(Some({i}))"));
                let s = unsafe { f(c) };
                if d.check(Some(i), what, s)? != OK {
                    return Err(d.fail(format!("{what} failed on defaults")));
                }
            }
        }
    }
    Ok((d, inp.pos))
}

pub fn run(data: &[u8]) -> Result<Report, String> {
    let (mut d, pos) = run_prelude(data)?;
    let mut inp = Input { data, pos };
    while !inp.done() && d.calls < MAX_CALLS {
        d.step(&mut inp)?;
    }
    d.cleanup()?;
    Ok(Report { calls: d.calls, trace: std::mem::take(&mut d.trace) })
}

/// Like [`run`], with each call decoded from its own frame (`op` byte, then its
/// argument bytes, zeros past their end), after prelude `prelude` (0 to 3): a
/// property test can then weight the operations without the frames
/// desynchronising.
pub fn run_frames(prelude: u8, frames: &[(u8, Vec<u8>)]) -> Result<Report, String> {
    let (mut d, _) = run_prelude(&[prelude, 0, 0])?;
    for (op, args) in frames {
        let mut frame = vec![*op];
        frame.extend_from_slice(args);
        let mut inp = Input { data: &frame, pos: 0 };
        d.step(&mut inp)?;
    }
    d.cleanup()?;
    Ok(Report { calls: d.calls, trace: std::mem::take(&mut d.trace) })
}

/// Makes an initialised instance in slot `i`.
fn initialised(d: &mut Driver, i: usize, name: &CStr) -> Result<Component, String> {
    let rec = Box::new(Recorder::default());
    let cb = Callbacks { logger: Some(logger()), allocate_memory: None, free_memory: None, step_finished: None, component_environment: &*rec as *const Recorder as *mut c_void };
    let guid = CString::new(d.model.guid.as_str()).unwrap();
    let c = unsafe { fmi2Instantiate(name.as_ptr(), 1, guid.as_ptr(), c"".as_ptr(), &cb, 0, 0) };
    d.calls += 1;
    d.log(format!("fmi2Instantiate(slot {i}, valid arguments)"));
    if c.is_null() {
        return Err(d.fail("fmi2Instantiate returned NULL for valid arguments"));
    }
    d.slots[i] = Some(Slot { c, rec, expect: HashMap::new(), time: 0.0, start: 0.0 });
    for (what, f) in [("fmi2EnterInitializationMode", fmi2EnterInitializationMode as unsafe extern "C" fn(Component) -> c_int), ("fmi2ExitInitializationMode", fmi2ExitInitializationMode)] {
        d.log(format!("{what}(Some({i}))"));
        let s = unsafe { f(c) };
        if d.check(Some(i), what, s)? != OK {
            return Err(d.fail(format!("{what} failed on defaults")));
        }
    }
    Ok(c)
}

/// The state bytes of an instance stepped for `seconds` by 10 ms (a valid
/// serialised state; the seed of the state fuzz target).
pub fn valid_state_bytes(seconds: f64) -> Vec<u8> {
    let mut d = Driver::new();
    let c = initialised(&mut d, 0, c"seed").unwrap_or_else(|e| panic!("{e}"));
    let mut t = 0.0;
    while t < seconds {
        assert_eq!(unsafe { fmi2DoStep(c, t, 0.01, 0) }, OK);
        t += 0.01;
    }
    assert_eq!(unsafe { fmi2GetFMUstate(c, &mut d.states[0]) }, OK);
    let mut size = 0;
    assert_eq!(unsafe { fmi2SerializedFMUstateSize(c, d.states[0], &mut size) }, OK);
    let mut buf = vec![0u8; size];
    assert_eq!(unsafe { fmi2SerializeFMUstate(c, d.states[0], buf.as_mut_ptr() as *mut c_char, size) }, OK);
    buf
}

/// Hands `data` to fmi2DeSerializeFMUstate as it is (on an initialised
/// instance); if accepted, restores it on a second instance, steps it (when its
/// parameters make that cheap), reads every Real and serialises it again, which
/// must round-trip; the driver's invariants hold throughout.
pub fn run_state_bytes(data: &[u8]) -> Result<Report, String> {
    let mut d = Driver::new();
    let a = initialised(&mut d, 0, c"a")?;
    let b = initialised(&mut d, 1, c"b")?;
    d.log(format!("fmi2DeSerializeFMUstate(Some(0), {} fuzzed bytes, pool 0)", data.len()));
    let s = unsafe { fmi2DeSerializeFMUstate(a, data.as_ptr() as *const c_char, data.len(), &mut d.states[0]) };
    if d.check(Some(0), "fmi2DeSerializeFMUstate", s)? != OK {
        d.cleanup()?;
        return Ok(Report { calls: d.calls, trace: std::mem::take(&mut d.trace) });
    }
    d.log("fmi2SetFMUstate(Some(1), pool 0)");
    let s = unsafe { fmi2SetFMUstate(b, d.states[0]) };
    if d.check(Some(1), "fmi2SetFMUstate", s)? == OK {
        d.after_restore(Some(1))?;
        // Every Real, then the cost parameters decide whether to step.
        let reals: Vec<(Vr, String)> = d.model.vars.iter().filter(|v| v.ty == Ty::Real).map(|v| (v.vr, v.name.clone())).collect();
        let vrs: Vec<Vr> = reals.iter().map(|r| r.0).collect();
        let mut out = vec![f64::NAN; vrs.len()];
        d.log("fmi2GetReal(Some(1), every Real)");
        let s = unsafe { fmi2GetReal(b, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        let s = d.check(Some(1), "fmi2GetReal", s)?;
        if s == OK {
            if let Some(k) = out.iter().position(|x| !x.is_finite()) {
                return Err(d.fail(format!("fmi2GetReal returned OK and {} for {}", out[k], reals[k].1)));
            }
            let get = |name: &str| reals.iter().position(|r| r.1 == name).map(|k| out[k]);
            let ints: Vec<Vr> = d.model.vars.iter().filter(|v| v.ty == Ty::Integer && (v.name.ends_with(".elements") || v.name == "solver.method")).map(|v| v.vr).collect();
            let mut iv = vec![0; ints.len()];
            let si = unsafe { fmi2GetInteger(b, ints.as_ptr(), ints.len(), iv.as_mut_ptr()) };
            let cheap = d.check(Some(1), "fmi2GetInteger", si)? == OK
                && iv[..iv.len() - 1].iter().all(|&n| n <= 16)
                && get("solver.step").is_some_and(|x| x >= 2e-4)
                && get("solver.tolerance").is_some_and(|x| x >= 1e-7)
                && get("turbulence.sample_interval").is_some_and(|x| x >= 5e-3);
            let mut t = f64::NAN;
            let st = unsafe { fmi2GetRealStatus(b, LAST_SUCCESSFUL_TIME, &mut t) };
            if cheap && d.check(Some(1), "fmi2GetRealStatus", st)? == OK {
                d.log(format!("fmi2DoStep(Some(1), {t:e}, 1e-2)"));
                let s = unsafe { fmi2DoStep(b, t, 0.01, 0) };
                if d.check(Some(1), "fmi2DoStep", s)? == DISCARD {
                    d.after_discard(Some(1))?;
                }
                let mut out = vec![f64::NAN; vrs.len()];
                let s = unsafe { fmi2GetReal(b, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
                if d.check(Some(1), "fmi2GetReal", s)? == OK
                    && let Some(k) = out.iter().position(|x| !x.is_finite())
                {
                    return Err(d.fail(format!("fmi2GetReal after a step returned OK and {} for {}", out[k], reals[k].1)));
                }
            }
        }
    }
    // The accepted state serialises again, and those bytes are accepted too.
    let mut size = 0;
    let s = unsafe { fmi2SerializedFMUstateSize(a, d.states[0], &mut size) };
    if d.check(Some(0), "fmi2SerializedFMUstateSize", s)? != OK {
        return Err(d.fail("an accepted state has no serialised size"));
    }
    let mut buf = vec![0u8; size];
    let s = unsafe { fmi2SerializeFMUstate(a, d.states[0], buf.as_mut_ptr() as *mut c_char, size) };
    if d.check(Some(0), "fmi2SerializeFMUstate", s)? != OK {
        return Err(d.fail("an accepted state does not serialise"));
    }
    let s = unsafe { fmi2DeSerializeFMUstate(a, buf.as_ptr() as *const c_char, size, &mut d.states[1]) };
    if d.check(Some(0), "fmi2DeSerializeFMUstate", s)? != OK {
        return Err(d.fail("the re-serialised bytes of an accepted state are rejected"));
    }
    d.cleanup()?;
    Ok(Report { calls: d.calls, trace: std::mem::take(&mut d.trace) })
}

// ---------------------------------------------------------------------------
// A minimal owning instance over the C symbols (soak tests)
// ---------------------------------------------------------------------------

/// The parsed model description, once per process.
pub fn shared_model() -> &'static Model {
    static M: std::sync::OnceLock<Model> = std::sync::OnceLock::new();
    M.get_or_init(model)
}

/// Value reference of `name` (panics if the model description has none).
pub fn vr_of(name: &str) -> Vr {
    shared_model().vars.iter().find(|v| v.name == name).unwrap_or_else(|| panic!("no variable {name} in modelDescription.xml")).vr
}

/// Value references of every output, in document order.
pub fn output_vrs() -> Vec<Vr> {
    shared_model().vars.iter().filter(|v| v.causality == "output").map(|v| v.vr).collect()
}

/// An instance with a logger that counts lines; freed on drop. Every call
/// asserts fmi2OK unless it returns the status.
pub struct Fmu {
    c: Component,
    rec: Box<Recorder>,
}

impl Fmu {
    /// fmi2Instantiate with valid arguments and logging off.
    pub fn new(name: &str) -> Self {
        let rec = Box::new(Recorder::default());
        let cb = Callbacks { logger: Some(logger()), allocate_memory: None, free_memory: None, step_finished: None, component_environment: &*rec as *const Recorder as *mut c_void };
        let guid = CString::new(shared_model().guid.as_str()).unwrap();
        let n = CString::new(name).unwrap();
        let c = unsafe { fmi2Instantiate(n.as_ptr(), 1, guid.as_ptr(), c"".as_ptr(), &cb, 0, 0) };
        assert!(!c.is_null(), "fmi2Instantiate returned NULL");
        Fmu { c, rec }
    }

    /// Log lines so far.
    pub fn log_lines(&self) -> usize {
        *self.rec.lines.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// fmi2SetReal of one variable by name.
    pub fn set_real(&self, name: &str, x: f64) {
        let vr = [vr_of(name)];
        assert_eq!(unsafe { fmi2SetReal(self.c, vr.as_ptr(), 1, &x) }, OK, "fmi2SetReal({name}, {x})");
    }

    /// fmi2SetInteger of one variable by name.
    pub fn set_integer(&self, name: &str, x: i32) {
        let vr = [vr_of(name)];
        assert_eq!(unsafe { fmi2SetInteger(self.c, vr.as_ptr(), 1, &x) }, OK, "fmi2SetInteger({name}, {x})");
    }

    /// fmi2SetBoolean of one variable by name.
    pub fn set_boolean(&self, name: &str, x: bool) {
        let vr = [vr_of(name)];
        let b = x as c_int;
        assert_eq!(unsafe { fmi2SetBoolean(self.c, vr.as_ptr(), 1, &b) }, OK, "fmi2SetBoolean({name}, {x})");
    }

    /// fmi2SetupExperiment(0, no stop), Enter and ExitInitializationMode.
    pub fn init(&self) {
        assert_eq!(unsafe { fmi2SetupExperiment(self.c, 0, 0.0, 0.0, 0, 0.0) }, OK);
        assert_eq!(unsafe { fmi2EnterInitializationMode(self.c) }, OK);
        assert_eq!(unsafe { fmi2ExitInitializationMode(self.c) }, OK);
    }

    /// fmi2DoStep(t, h); the raw status.
    pub fn step(&self, t: f64, h: f64) -> c_int {
        unsafe { fmi2DoStep(self.c, t, h, 0) }
    }

    /// fmi2GetReal of `vrs`.
    pub fn reals(&self, vrs: &[Vr]) -> Vec<f64> {
        let mut out = vec![f64::NAN; vrs.len()];
        assert_eq!(unsafe { fmi2GetReal(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) }, OK);
        out
    }

    /// Size of the serialised FMU state now (get, size, free).
    pub fn state_size(&self) -> usize {
        let mut st: State = std::ptr::null_mut();
        let mut size = 0;
        unsafe {
            assert_eq!(fmi2GetFMUstate(self.c, &mut st), OK);
            assert_eq!(fmi2SerializedFMUstateSize(self.c, st, &mut size), OK);
            assert_eq!(fmi2FreeFMUstate(self.c, &mut st), OK);
        }
        size
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { fmi2FreeInstance(self.c) };
    }
}
