//! The FMI 2.0 co-simulation layer: C types, the variable table, the instance
//! state machine, the exported functions and the modelDescription generator.
//! The physics below never knows about any of it.

pub mod export;
pub mod instance;
pub mod model_description;
pub mod types;
pub mod variables;

/// The model identifier: the `.so`'s name inside the FMU and the XML's `modelIdentifier`.
pub const MODEL_IDENTIFIER: &str = "TetheredAerostat";
