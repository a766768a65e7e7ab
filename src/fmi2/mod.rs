//! The FMI 2.0 co-simulation exports: its C types and a thin layer of
//! `extern "C"` functions over the version-neutral core in [`crate::fmu`].
//! The physics below never knows about any of it.

pub mod export;
pub mod types;

/// The paper's FMU's model identifier: the `.so`'s name inside the FMU and
/// the XML's `modelIdentifier` (other numbers of tethers: [`crate::fmu::Variant::model_identifier`]).
pub const MODEL_IDENTIFIER: &str = "TetheredAerostat";
