//! Simulator of the triple-tethered aerostat that holds the receiver of the
//! Large Adaptive Reflector radio telescope (Nahon et al.), delivered as an
//! FMI 2.0 co-simulation FMU.
//!
//! Layers, with dependencies pointing down only:
//! - [`params`]: plain parameter structs with units, defaults and validation;
//! - [`physics`] (cables, spheres, loading functions), [`wind`] (mean profile,
//!   turbulence), [`control`] (winch PID): forces and laws, nothing else;
//! - [`system`]: the assembled right-hand side; [`statics`]: the equilibrium;
//!   [`lar`]: the paper's layout;
//! - [`fastmath`]: polynomial atan, exp, ln, pow, cos for the vectorised hot loops;
//! - [`integrate`]: schemes that know no physics; [`blocktree`]: the O(n)
//!   block solver the linearly implicit one uses;
//! - [`sim`]: the simulator (clock, sub-steps, outputs).
#![warn(missing_docs)]

pub mod blocktree;
pub mod control;
pub mod fastmath;
pub mod fmi2;
pub mod integrate;
pub mod lar;
pub mod params;
pub mod physics;
pub mod recording;
pub mod sim;
pub mod statics;
pub mod system;
pub mod wind;

pub use params::Params;
pub use sim::{Outputs, SimError, SimState, Simulator};
