//! The C types of the FMI 2.0 API (`fmi2TypesPlatform.h`, `fmi2FunctionTypes.h`),
//! declared for Rust.

use std::ffi::{c_char, c_int, c_uint, c_void};

/// `fmi2Component`: the instance handle.
pub type Fmi2Component = *mut c_void;
/// `fmi2ComponentEnvironment`: the importer's pointer passed back to callbacks.
pub type Fmi2ComponentEnvironment = *mut c_void;
/// `fmi2FMUstate`: an opaque saved state.
pub type Fmi2FmuState = *mut c_void;
/// `fmi2ValueReference`.
pub type Fmi2ValueReference = c_uint;
/// `fmi2Real`.
pub type Fmi2Real = f64;
/// `fmi2Integer`.
pub type Fmi2Integer = c_int;
/// `fmi2Boolean` (0 false, anything else true).
pub type Fmi2Boolean = c_int;
/// `fmi2String`.
pub type Fmi2String = *const c_char;
/// `fmi2Byte`.
pub type Fmi2Byte = c_char;

/// `fmi2True`.
pub const FMI2_TRUE: Fmi2Boolean = 1;
/// `fmi2False`.
pub const FMI2_FALSE: Fmi2Boolean = 0;

/// `fmi2Status`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Fmi2Status {
    /// All well.
    Ok = 0,
    /// Something is not quite right, but the computation can continue.
    Warning = 1,
    /// The step could not be completed; the master may retry.
    Discard = 2,
    /// The call failed; the instance must be reset or freed.
    Error = 3,
    /// The instance is corrupted; only freeing it is possible.
    Fatal = 4,
    /// An asynchronous step is in progress.
    Pending = 5,
}

/// `fmi2Type`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fmi2Type {
    /// Model exchange.
    ModelExchange = 0,
    /// Co-simulation.
    CoSimulation = 1,
}

/// `fmi2StatusKind`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fmi2StatusKind {
    /// Status of an asynchronous `fmi2DoStep`.
    DoStepStatus = 0,
    /// Pending-status string.
    PendingStatus = 1,
    /// Time of the last successful step.
    LastSuccessfulTime = 2,
    /// Whether the slave wants to terminate.
    Terminated = 3,
}

/// `fmi2CallbackLogger` (C-variadic).
pub type Fmi2CallbackLogger =
    Option<unsafe extern "C" fn(Fmi2ComponentEnvironment, Fmi2String, Fmi2Status, Fmi2String, Fmi2String, ...)>;
/// `fmi2CallbackAllocateMemory`.
pub type Fmi2CallbackAllocateMemory = Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>;
/// `fmi2CallbackFreeMemory`.
pub type Fmi2CallbackFreeMemory = Option<unsafe extern "C" fn(*mut c_void)>;
/// `fmi2StepFinished`.
pub type Fmi2StepFinished = Option<unsafe extern "C" fn(Fmi2ComponentEnvironment, Fmi2Status)>;

/// `fmi2CallbackFunctions`.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct Fmi2CallbackFunctions {
    /// Logger.
    pub logger: Fmi2CallbackLogger,
    /// Allocator (unused: the FMU manages its own memory).
    pub allocate_memory: Fmi2CallbackAllocateMemory,
    /// Deallocator (unused).
    pub free_memory: Fmi2CallbackFreeMemory,
    /// Asynchronous step callback (unused).
    pub step_finished: Fmi2StepFinished,
    /// The importer's environment pointer.
    pub component_environment: Fmi2ComponentEnvironment,
}
