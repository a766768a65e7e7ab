//! Simulator of the triple-tethered aerostat that holds the receiver of the
//! Large Adaptive Reflector radio telescope (Nahon et al.), delivered as an
//! FMI 2.0 co-simulation FMU.
//!
//! Layers, with dependencies pointing down only (docs/architecture.md):
//! - [`params`]: plain parameter structs with units, defaults and validation;
//! - [`physics`] (cable elements, sphere drag law, loading functions),
//!   [`wind`] (mean profile, turbulence, gust pieces), [`control`] (the PID
//!   law): forces and laws, nothing else;
//! - [`model`]: what the antenna is, immutable once built (nodes, cables,
//!   bodies and loads as kinds, winches, the state layout); [`lar`]: the
//!   paper's layout built at its equilibrium ([`statics`]);
//! - [`forcing`]: what acts on it per call (wind and its clock, gusts, winch
//!   law); [`workspace`]: droppable scratch; [`rhs`]: f(model, forcing,
//!   state, workspace); [`plant`]: the three owned together;
//! - [`fastmath`]: polynomial atan, exp, ln, pow, cos for the vectorised hot loops;
//! - [`integrate`]: schemes and one stepper that know no physics;
//!   [`blocktree`]: the O(n) block solver the linearly implicit one uses;
//! - [`sim`]: the simulator (clock, sub-steps, outputs);
//! - [`fmu`]: the version-neutral FMU core; [`fmi2`]: its thin C exports;
//! - [`linear`]: linearisation about an operating point and modal analysis.
#![warn(missing_docs)]

pub mod blocktree;
pub mod control;
pub mod fastmath;
pub mod fmi2;
pub mod fmu;
pub mod forcing;
pub mod integrate;
pub mod lar;
pub mod linear;
pub mod model;
pub mod params;
pub mod physics;
pub mod plant;
pub mod recording;
pub mod rhs;
pub mod sim;
pub mod sky;
pub mod statics;
pub mod wind;
pub mod workspace;

pub use params::Params;
pub use sim::{Outputs, SimError, SimState, Simulator};
