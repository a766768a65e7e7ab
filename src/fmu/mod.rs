//! The version-neutral FMU core: the variable table (with rows per winch for
//! any number of tethers), the co-simulation instance and its state machine,
//! the FMU state and the modelDescription generator. It holds no raw
//! pointers and knows no FMI version's C types: each version's exports (today
//! [`crate::fmi2`]) are a thin layer over it.

pub mod instance;
pub mod model_description;
pub mod variables;

pub use instance::{FmuState, Instance, Mask, State, mask};
pub use variables::Variant;

/// The status of a call, as every FMI version has it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// All well.
    Ok,
    /// Done, with a warning logged.
    Warning,
    /// The request cannot be met; the instance is unaffected (or a step
    /// diverged and stopped at its last good state).
    Discard,
    /// The call failed; the instance is in the Error state.
    Error,
    /// The instance is unusable.
    Fatal,
}

/// Log categories, in the order of the modelDescription.
pub const CATEGORIES: [(&str, &str); 4] = [
    ("logStatusError", "Calls that fail: fmi2Discard (a diverged step), fmi2Error, fmi2Fatal; on by default"),
    ("logStatusWarning", "Calls that return fmi2Warning, and physical events of a step: a tether going slack, touching the ground, or exceeding its breaking load"),
    ("logEvents", "Life-cycle events: instantiation, initialisation, reset, state changes"),
    ("logAll", "Every call"),
];

/// Category indices.
#[derive(Debug, Clone, Copy)]
pub enum Category {
    /// logStatusError.
    Error = 0,
    /// logStatusWarning.
    Warning = 1,
    /// logEvents.
    Events = 2,
    /// logAll.
    All = 3,
}

/// Where an instance's messages go (the importer's callback, in an FMI
/// version's exports).
pub trait Logger {
    /// Logs `msg` under `category` with `status`.
    fn log(&self, status: Status, category: &str, msg: &str);
}

/// A logger that drops everything (tests, benchmarks).
pub struct Silent;

impl Logger for Silent {
    fn log(&self, _: Status, _: &str, _: &str) {}
}
