//! The exported FMI 2.0 functions: a thin layer over the FMU core
//! ([`crate::fmu`]). Each body runs under `catch_unwind` (a panic becomes
//! fmi2Fatal with its message logged), checks its pointers and the
//! state-machine mask, then calls the instance. This is the only file that
//! dereferences raw pointers; every export that does is an `unsafe extern "C" fn`.
#![allow(non_snake_case)]

use super::types::*;
use crate::fmu::{Category, FmuState, Instance, Logger, Mask, State, Status, Variant, mask};
use std::ffi::{CStr, CString, c_char, c_int};
use std::panic::{AssertUnwindSafe, catch_unwind};

/// The FMI 2.0 status of a core status.
fn to_c(s: Status) -> Fmi2Status {
    match s {
        Status::Ok => Fmi2Status::Ok,
        Status::Warning => Fmi2Status::Warning,
        Status::Discard => Fmi2Status::Discard,
        Status::Error => Fmi2Status::Error,
        Status::Fatal => Fmi2Status::Fatal,
    }
}

/// The importer's logger callback, for the core's [`Logger`].
struct CallbackLogger {
    callbacks: Fmi2CallbackFunctions,
    name: CString,
}

/// A C string of `msg` the logger may take: its message is a printf format,
/// so never a raw '%'; no NUL inside.
fn sanitize(msg: &str) -> CString {
    let clean: String = msg.replace('%', " percent").chars().filter(|&c| c != '\0').collect();
    CString::new(clean).unwrap_or_default()
}

impl Logger for CallbackLogger {
    fn log(&self, status: Status, category: &str, msg: &str) {
        if let Some(logger) = self.callbacks.logger {
            let (cat, m) = (sanitize(category), sanitize(msg));
            // SAFETY: the importer's logger, called with valid NUL-terminated strings.
            unsafe { logger(self.callbacks.component_environment, self.name.as_ptr(), to_c(status), cat.as_ptr(), m.as_ptr()) };
        }
    }
}

/// `f` as the body of an export (gives its closure its argument's type).
fn instance_body<F: FnOnce(&mut Instance) -> Status>(f: F) -> F {
    f
}

/// [`guarded`] in an unsafe block: the caller is an `unsafe extern "C" fn`
/// whose contract makes `c` null or an instance of this library.
macro_rules! guard {
    ($c:expr, $name:expr, $mask:expr, $body:expr) => {{
        let body = instance_body($body);
        // SAFETY: the export's contract: `c` is null or from fmi2Instantiate.
        unsafe { guarded($c, $name, $mask, body) }
    }};
}

/// Text of a panic payload.
fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

/// Runs `body` on the instance behind `c` if `function` is allowed in its state:
/// the one wrapper of every exported function that takes an instance.
/// fmi2Error moves the instance to the Error state, fmi2Fatal (or a panic) to Fatal.
///
/// # Safety
/// `c` must be null or a component this library returned from fmi2Instantiate
/// and not yet freed, used by one thread at a time.
pub unsafe fn guarded(c: Fmi2Component, function: &str, allowed: Mask, body: impl FnOnce(&mut Instance) -> Status) -> Fmi2Status {
    if c.is_null() {
        return Fmi2Status::Error;
    }
    // SAFETY: the caller's contract.
    let inst = unsafe { &mut *(c as *mut Instance) };
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        if !inst.allowed(function, allowed) {
            return Status::Error;
        }
        body(inst)
    }));
    match outcome {
        Ok(status) => {
            match status {
                Status::Error if inst.state != State::Fatal => inst.state = State::Error,
                Status::Fatal => inst.state = State::Fatal,
                _ => {}
            }
            to_c(status)
        }
        Err(payload) => {
            let msg = format!("{function}: internal error (panic): {}", panic_message(payload.as_ref()));
            let _ = catch_unwind(AssertUnwindSafe(|| inst.log(Status::Fatal, Category::Error, &msg)));
            inst.state = State::Fatal;
            Fmi2Status::Fatal
        }
    }
}

/// Borrows a C array, or reports a null pointer.
unsafe fn slice<'a, T>(inst: &mut Instance, function: &str, what: &str, ptr: *const T, n: usize) -> Result<&'a [T], Status> {
    if n == 0 {
        return Ok(&[]);
    }
    if ptr.is_null() {
        return Err(inst.error(&format!("{function}: {what} is a null pointer")));
    }
    // SAFETY: the importer passes `n` valid elements.
    Ok(unsafe { std::slice::from_raw_parts(ptr, n) })
}

/// Mutable variant of [`slice`].
unsafe fn slice_mut<'a, T>(inst: &mut Instance, function: &str, what: &str, ptr: *mut T, n: usize) -> Result<&'a mut [T], Status> {
    if n == 0 {
        return Ok(&mut []);
    }
    if ptr.is_null() {
        return Err(inst.error(&format!("{function}: {what} is a null pointer")));
    }
    // SAFETY: the importer passes `n` writable elements.
    Ok(unsafe { std::slice::from_raw_parts_mut(ptr, n) })
}

/// Reads an optional C string.
unsafe fn c_str(p: Fmi2String) -> Option<String> {
    // SAFETY: a non-null fmi2String is NUL-terminated.
    (!p.is_null()).then(|| unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned())
}

macro_rules! try_status {
    ($e:expr) => {
        match $e {
            Ok(v) => v,
            Err(s) => return s,
        }
    };
}

/// `fmi2GetTypesPlatform`.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

/// `fmi2GetVersion`.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

/// `fmi2Instantiate`: checks the type, GUID and callbacks; NULL on any problem.
///
/// # Safety
/// Pointers must be null or valid as the FMI 2.0 standard requires.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: Fmi2String,
    fmu_type: c_int,
    guid: Fmi2String,
    resource_location: Fmi2String,
    functions: *const Fmi2CallbackFunctions,
    _visible: Fmi2Boolean,
    logging_on: Fmi2Boolean,
) -> Fmi2Component {
    let r = catch_unwind(AssertUnwindSafe(|| {
        if functions.is_null() {
            return std::ptr::null_mut();
        }
        // SAFETY: non-null, provided by the importer.
        let callbacks = unsafe { *functions };
        if callbacks.logger.is_none() {
            return std::ptr::null_mut();
        }
        // SAFETY: strings from the importer.
        let name = unsafe { c_str(instance_name) }.unwrap_or_default();
        let resources = unsafe { c_str(resource_location) }.unwrap_or_default();
        // SAFETY: string from the importer.
        let given = unsafe { c_str(guid) }.unwrap_or_default();
        let variant = Variant::from_guid(&given);
        let shown = if name.is_empty() { "TetheredAerostat" } else { &name };
        let logger = Box::new(CallbackLogger { callbacks, name: sanitize(shown) });
        let inst = Instance::new(variant.unwrap_or(Variant::PAPER), shown, &resources, logger, logging_on != 0);
        let fail = |msg: String| {
            inst.log(Status::Error, Category::Error, &msg);
            std::ptr::null_mut()
        };
        if name.is_empty() {
            return fail("fmi2Instantiate: missing instance name".into());
        }
        if fmu_type != Fmi2Type::CoSimulation as c_int {
            return fail(format!("fmi2Instantiate: only co-simulation is supported (fmuType {fmu_type})"));
        }
        if variant.is_none() {
            return fail(format!("fmi2Instantiate: wrong GUID {given}, expected {} (or the GUID of this FMU built for another number of tethers)", Variant::PAPER.guid()));
        }
        inst.log(Status::Ok, Category::Events, &format!("instantiated ({} tethers)", inst.variant().tethers()));
        Box::into_raw(Box::new(inst)) as Fmi2Component
    }));
    r.unwrap_or(std::ptr::null_mut())
}

/// `fmi2FreeInstance`.
///
/// # Safety
/// `c` must be null or an instance from fmi2Instantiate, not yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeInstance(c: Fmi2Component) {
    if c.is_null() {
        return;
    }
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: created by fmi2Instantiate, freed once.
        drop(unsafe { Box::from_raw(c as *mut Instance) });
    }));
}

/// `fmi2SetDebugLogging`.
///
/// # Safety
/// `categories` must hold `n` strings.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetDebugLogging(c: Fmi2Component, on: Fmi2Boolean, n: usize, categories: *const Fmi2String) -> Fmi2Status {
    guard!(c, "fmi2SetDebugLogging", mask::SET_DEBUG_LOGGING, |inst| {
        let cats = try_status!(unsafe { slice(inst, "fmi2SetDebugLogging", "categories", categories, n) });
        let mut names = Vec::with_capacity(n);
        for &p in cats {
            match unsafe { c_str(p) } {
                Some(s) => names.push(s),
                None => return inst.error("fmi2SetDebugLogging: a category is a null pointer"),
            }
        }
        inst.set_debug_logging(on != 0, &names)
    })
}

/// `fmi2SetupExperiment`.
///
/// # Safety
/// `c` must be null or an instance from fmi2Instantiate, not yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetupExperiment(c: Fmi2Component, _tol_defined: Fmi2Boolean, _tol: f64, start: f64, stop_defined: Fmi2Boolean, stop: f64) -> Fmi2Status {
    guard!(c, "fmi2SetupExperiment", mask::SETUP, |inst| inst.setup_experiment(start, (stop_defined != 0).then_some(stop)))
}

/// `fmi2EnterInitializationMode`.
///
/// # Safety
/// `c` must be null or an instance from fmi2Instantiate, not yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: Fmi2Component) -> Fmi2Status {
    guard!(c, "fmi2EnterInitializationMode", mask::SETUP, Instance::enter_initialization)
}

/// `fmi2ExitInitializationMode`.
///
/// # Safety
/// `c` must be null or an instance from fmi2Instantiate, not yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: Fmi2Component) -> Fmi2Status {
    guard!(c, "fmi2ExitInitializationMode", mask::EXIT_INIT, Instance::exit_initialization)
}

/// `fmi2Terminate`.
///
/// # Safety
/// `c` must be null or an instance from fmi2Instantiate, not yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Terminate(c: Fmi2Component) -> Fmi2Status {
    guard!(c, "fmi2Terminate", mask::TERMINATE, Instance::terminate)
}

/// `fmi2Reset`.
///
/// # Safety
/// `c` must be null or an instance from fmi2Instantiate, not yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Reset(c: Fmi2Component) -> Fmi2Status {
    guard!(c, "fmi2Reset", mask::RESET, Instance::reset)
}

macro_rules! getter {
    ($fname:ident, $name:literal, $t:ty, $method:ident, $conv_in:ty, $to_c:expr) => {
        #[doc = concat!("`", $name, "`.\n\n# Safety\n`vr` and `value` must hold `nvr` elements.")]
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $fname(c: Fmi2Component, vr: *const Fmi2ValueReference, nvr: usize, value: *mut $t) -> Fmi2Status {
            guard!(c, $name, mask::GET, |inst| {
                let vrs = try_status!(unsafe { slice(inst, $name, "vr", vr, nvr) });
                let out = try_status!(unsafe { slice_mut(inst, $name, "value", value, nvr) });
                let mut tmp: Vec<$conv_in> = vec![Default::default(); nvr];
                let s = inst.$method(vrs, &mut tmp);
                if s == Status::Ok {
                    for (o, v) in out.iter_mut().zip(tmp) {
                        *o = $to_c(v);
                    }
                }
                s
            })
        }
    };
}

macro_rules! setter {
    ($fname:ident, $name:literal, $t:ty, $method:ident, $from_c:expr) => {
        #[doc = concat!("`", $name, "`.\n\n# Safety\n`vr` and `value` must hold `nvr` elements.")]
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $fname(c: Fmi2Component, vr: *const Fmi2ValueReference, nvr: usize, value: *const $t) -> Fmi2Status {
            guard!(c, $name, mask::SET, |inst| {
                let vrs = try_status!(unsafe { slice(inst, $name, "vr", vr, nvr) });
                let vals = try_status!(unsafe { slice(inst, $name, "value", value, nvr) });
                let converted: Vec<_> = vals.iter().map($from_c).collect();
                inst.$method(vrs, &converted)
            })
        }
    };
}

getter!(fmi2GetReal, "fmi2GetReal", Fmi2Real, get_real, f64, |v: f64| v);
getter!(fmi2GetInteger, "fmi2GetInteger", Fmi2Integer, get_integer, i32, |v: i32| v);
getter!(fmi2GetBoolean, "fmi2GetBoolean", Fmi2Boolean, get_boolean, bool, |v: bool| if v { FMI2_TRUE } else { FMI2_FALSE });
setter!(fmi2SetReal, "fmi2SetReal", Fmi2Real, set_real, |v: &f64| *v);
setter!(fmi2SetInteger, "fmi2SetInteger", Fmi2Integer, set_integer, |v: &i32| *v);
setter!(fmi2SetBoolean, "fmi2SetBoolean", Fmi2Boolean, set_boolean, |v: &i32| *v != 0);

/// `fmi2GetString`: the strings stay valid until the instance's next
/// fmi2GetString (or its freeing).
///
/// # Safety
/// `vr` and `value` must hold `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetString(c: Fmi2Component, vr: *const Fmi2ValueReference, nvr: usize, value: *mut Fmi2String) -> Fmi2Status {
    guard!(c, "fmi2GetString", mask::GET, |inst| {
        let vrs = try_status!(unsafe { slice(inst, "fmi2GetString", "vr", vr, nvr) });
        let out = try_status!(unsafe { slice_mut(inst, "fmi2GetString", "value", value, nvr) });
        let s = inst.get_string(vrs);
        if s == Status::Ok {
            for (o, v) in out.iter_mut().zip(&inst.strings_out) {
                *o = v.as_ptr();
            }
        }
        s
    })
}

/// `fmi2SetString`.
///
/// # Safety
/// `vr` and `value` must hold `nvr` elements, each string null-terminated.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetString(c: Fmi2Component, vr: *const Fmi2ValueReference, nvr: usize, value: *const Fmi2String) -> Fmi2Status {
    guard!(c, "fmi2SetString", mask::SET, |inst| {
        let vrs = try_status!(unsafe { slice(inst, "fmi2SetString", "vr", vr, nvr) });
        let vals = try_status!(unsafe { slice(inst, "fmi2SetString", "value", value, nvr) });
        let mut strings = Vec::with_capacity(nvr);
        for &p in vals {
            match unsafe { c_str(p) } {
                Some(s) => strings.push(s),
                None => return inst.error("fmi2SetString: a value is a null pointer"),
            }
        }
        inst.set_string(vrs, &strings)
    })
}

/// `fmi2GetFMUstate`: saves a snapshot (reusing `*state` if it points to one).
///
/// # Safety
/// `state` must be null or point to a state pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetFMUstate(c: Fmi2Component, state: *mut Fmi2FmuState) -> Fmi2Status {
    guard!(c, "fmi2GetFMUstate", mask::RESET, |inst| {
        if state.is_null() {
            return inst.error("fmi2GetFMUstate: FMUstate is a null pointer");
        }
        let snap = inst.snapshot();
        // SAFETY: checked non-null; a non-null *state came from this library.
        unsafe {
            if (*state).is_null() {
                *state = Box::into_raw(Box::new(snap)) as Fmi2FmuState;
            } else {
                *((*state) as *mut FmuState) = snap;
            }
        }
        Status::Ok
    })
}

/// `fmi2SetFMUstate`.
///
/// # Safety
/// `c` must be null or an instance from fmi2Instantiate, not yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetFMUstate(c: Fmi2Component, state: Fmi2FmuState) -> Fmi2Status {
    guard!(c, "fmi2SetFMUstate", mask::RESET, |inst| {
        if state.is_null() {
            return inst.error("fmi2SetFMUstate: FMUstate is a null pointer");
        }
        // SAFETY: a non-null FMU state came from fmi2GetFMUstate or fmi2DeSerializeFMUstate.
        let s = unsafe { &*(state as *const FmuState) };
        match inst.restore(s) {
            Ok(()) => Status::Ok,
            Err(e) => inst.error(&format!("fmi2SetFMUstate: {e}")),
        }
    })
}

/// `fmi2FreeFMUstate`.
///
/// # Safety
/// `state` must be null or point to a state pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: Fmi2Component, state: *mut Fmi2FmuState) -> Fmi2Status {
    guard!(c, "fmi2FreeFMUstate", mask::RESET, |_| {
        // The standard ignores a null pointer here.
        if state.is_null() {
            return Status::Ok;
        }
        // SAFETY: checked non-null; *state is null or one of ours.
        unsafe {
            if !(*state).is_null() {
                drop(Box::from_raw((*state) as *mut FmuState));
                *state = std::ptr::null_mut();
            }
        }
        Status::Ok
    })
}

fn serialize(s: &FmuState) -> Vec<u8> {
    serde_json::to_vec(s).expect("FMU state serialises")
}

/// `fmi2SerializedFMUstateSize`.
///
/// # Safety
/// `size` must be null or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(c: Fmi2Component, state: Fmi2FmuState, size: *mut usize) -> Fmi2Status {
    guard!(c, "fmi2SerializedFMUstateSize", mask::RESET, |inst| {
        if state.is_null() || size.is_null() {
            return inst.error("fmi2SerializedFMUstateSize: null pointer argument");
        }
        // SAFETY: checked non-null; ours.
        unsafe { *size = serialize(&*(state as *const FmuState)).len() };
        Status::Ok
    })
}

/// `fmi2SerializeFMUstate`.
///
/// # Safety
/// `bytes` must hold `size` writable bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializeFMUstate(c: Fmi2Component, state: Fmi2FmuState, bytes: *mut Fmi2Byte, size: usize) -> Fmi2Status {
    guard!(c, "fmi2SerializeFMUstate", mask::RESET, |inst| {
        if state.is_null() {
            return inst.error("fmi2SerializeFMUstate: FMUstate is a null pointer");
        }
        // SAFETY: checked non-null; ours.
        let data = serialize(unsafe { &*(state as *const FmuState) });
        if size < data.len() {
            return inst.error(&format!("fmi2SerializeFMUstate: buffer of {size} bytes, {} needed", data.len()));
        }
        let out = try_status!(unsafe { slice_mut(inst, "fmi2SerializeFMUstate", "serializedState", bytes as *mut u8, data.len()) });
        out.copy_from_slice(&data);
        Status::Ok
    })
}

/// `fmi2DeSerializeFMUstate`: rejects a state of another model, GUID or format version.
///
/// # Safety
/// `bytes` must hold `size` bytes; `state` must be null or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(c: Fmi2Component, bytes: *const Fmi2Byte, size: usize, state: *mut Fmi2FmuState) -> Fmi2Status {
    guard!(c, "fmi2DeSerializeFMUstate", mask::RESET, |inst| {
        if state.is_null() {
            return inst.error("fmi2DeSerializeFMUstate: FMUstate is a null pointer");
        }
        let data = try_status!(unsafe { slice(inst, "fmi2DeSerializeFMUstate", "serializedState", bytes as *const u8, size) });
        let parsed: FmuState = match serde_json::from_slice(data) {
            Ok(s) => s,
            Err(e) => return inst.error(&format!("fmi2DeSerializeFMUstate: not a TetheredAerostat state ({e})")),
        };
        if let Err(e) = parsed.check_origin(inst.variant()) {
            return inst.error(&format!("fmi2DeSerializeFMUstate: {e}"));
        }
        // SAFETY: checked non-null; a non-null *state came from this library and is
        // overwritten in place (other copies of the pointer stay valid).
        unsafe {
            if (*state).is_null() {
                *state = Box::into_raw(Box::new(parsed)) as Fmi2FmuState;
            } else {
                *((*state) as *mut FmuState) = parsed;
            }
        }
        Status::Ok
    })
}

/// `fmi2GetDirectionalDerivative`: the outputs' partial derivatives with
/// respect to the payout inputs, times the seed, at the current state.
///
/// # Safety
/// `c` must be null or an instance from fmi2Instantiate; `u` and `du` must
/// hold `nu` elements, `k` and `dk` `nk`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: Fmi2Component,
    u: *const Fmi2ValueReference,
    nu: usize,
    k: *const Fmi2ValueReference,
    nk: usize,
    dk: *const f64,
    du: *mut f64,
) -> Fmi2Status {
    const F: &str = "fmi2GetDirectionalDerivative";
    guard!(c, F, mask::DERIVATIVES, |inst| {
        let unknowns = try_status!(unsafe { slice(inst, F, "vUnknown_ref", u, nu) });
        let knowns = try_status!(unsafe { slice(inst, F, "vKnown_ref", k, nk) });
        let seed = try_status!(unsafe { slice(inst, F, "dvKnown", dk, nk) });
        let out = try_status!(unsafe { slice_mut(inst, F, "dvUnknown", du, nu) });
        inst.directional_derivative(unknowns, knowns, seed, out)
    })
}

/// `fmi2SetRealInputDerivatives`: payout rates, so that each payout is a
/// ramp inside the steps (canInterpolateInputs="true"; first order only).
///
/// # Safety
/// `c` must be null or an instance from fmi2Instantiate, not yet freed;
/// `vr`, `order` and `value` must hold `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(c: Fmi2Component, vr: *const Fmi2ValueReference, nvr: usize, order: *const Fmi2Integer, value: *const f64) -> Fmi2Status {
    const F: &str = "fmi2SetRealInputDerivatives";
    guard!(c, F, mask::SET, |inst| {
        let vrs = try_status!(unsafe { slice(inst, F, "vr", vr, nvr) });
        let orders = try_status!(unsafe { slice(inst, F, "order", order, nvr) });
        let values = try_status!(unsafe { slice(inst, F, "value", value, nvr) });
        inst.set_input_derivatives(vrs, orders, values)
    })
}

/// `fmi2GetRealOutputDerivatives`: the payload position's first and second
/// time derivatives, the payload velocity's and the winch distances' first.
///
/// # Safety
/// `c` must be null or an instance from fmi2Instantiate, not yet freed;
/// `vr`, `order` and `value` must hold `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(c: Fmi2Component, vr: *const Fmi2ValueReference, nvr: usize, order: *const Fmi2Integer, value: *mut f64) -> Fmi2Status {
    const F: &str = "fmi2GetRealOutputDerivatives";
    guard!(c, F, mask::OUTPUT_DERIVATIVES, |inst| {
        let vrs = try_status!(unsafe { slice(inst, F, "vr", vr, nvr) });
        let orders = try_status!(unsafe { slice(inst, F, "order", order, nvr) });
        let out = try_status!(unsafe { slice_mut(inst, F, "value", value, nvr) });
        inst.output_derivatives(vrs, orders, out)
    })
}

/// `fmi2DoStep`: integrates from `t` to exactly `t + h`, sub-stepping internally.
///
/// # Safety
/// `c` must be null or an instance from fmi2Instantiate, not yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DoStep(c: Fmi2Component, t: f64, h: f64, _no_set_prior: Fmi2Boolean) -> Fmi2Status {
    guard!(c, "fmi2DoStep", mask::DO_STEP, |inst| inst.do_step(t, h))
}

/// `fmi2CancelStep`: steps are synchronous, so there is never one to cancel.
///
/// # Safety
/// `c` must be null or an instance from fmi2Instantiate, not yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2CancelStep(c: Fmi2Component) -> Fmi2Status {
    guard!(c, "fmi2CancelStep", mask::CANCEL_STEP, |inst| inst.error("fmi2CancelStep: steps are synchronous"))
}

/// `fmi2GetStatus`: only meaningful for asynchronous steps, which this FMU never
/// runs. Status queries it cannot answer return fmi2Discard (FMI 2.0.2, 4.2.3)
/// and leave the instance as it was.
///
/// # Safety
/// `c` must be null or an instance from fmi2Instantiate, not yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStatus(c: Fmi2Component, _kind: c_int, _value: *mut Fmi2Status) -> Fmi2Status {
    guard!(c, "fmi2GetStatus", mask::STATUS, |inst| inst.discard("fmi2GetStatus: steps are synchronous; no status to query"))
}

/// `fmi2GetRealStatus`: supports fmi2LastSuccessfulTime.
///
/// # Safety
/// `value` must be null or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealStatus(c: Fmi2Component, kind: c_int, value: *mut f64) -> Fmi2Status {
    guard!(c, "fmi2GetRealStatus", mask::STATUS, |inst| {
        if value.is_null() {
            return inst.error("fmi2GetRealStatus: value is a null pointer");
        }
        if kind != Fmi2StatusKind::LastSuccessfulTime as c_int {
            return inst.discard(&format!("fmi2GetRealStatus: status kind {kind} is not a Real status"));
        }
        // SAFETY: checked non-null.
        unsafe { *value = inst.last_successful_time() };
        Status::Ok
    })
}

/// `fmi2GetIntegerStatus`: there is no Integer status.
///
/// # Safety
/// `c` must be null or an instance from fmi2Instantiate, not yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetIntegerStatus(c: Fmi2Component, kind: c_int, _value: *mut Fmi2Integer) -> Fmi2Status {
    guard!(c, "fmi2GetIntegerStatus", mask::STATUS, |inst| inst.discard(&format!("fmi2GetIntegerStatus: status kind {kind} is not supported")))
}

/// `fmi2GetBooleanStatus`: supports fmi2Terminated (always false: the model never asks to stop).
///
/// # Safety
/// `value` must be null or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBooleanStatus(c: Fmi2Component, kind: c_int, value: *mut Fmi2Boolean) -> Fmi2Status {
    guard!(c, "fmi2GetBooleanStatus", mask::STATUS, |inst| {
        if value.is_null() {
            return inst.error("fmi2GetBooleanStatus: value is a null pointer");
        }
        if kind != Fmi2StatusKind::Terminated as c_int {
            return inst.discard(&format!("fmi2GetBooleanStatus: status kind {kind} is not a Boolean status"));
        }
        // SAFETY: checked non-null.
        unsafe { *value = FMI2_FALSE };
        Status::Ok
    })
}

/// `fmi2GetStringStatus`: steps are synchronous, there is no pending status.
///
/// # Safety
/// `c` must be null or an instance from fmi2Instantiate, not yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStringStatus(c: Fmi2Component, kind: c_int, _value: *mut Fmi2String) -> Fmi2Status {
    guard!(c, "fmi2GetStringStatus", mask::STATUS, |inst| inst.discard(&format!("fmi2GetStringStatus: status kind {kind} is not supported")))
}
