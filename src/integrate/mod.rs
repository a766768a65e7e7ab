//! Time integration of first-order systems dy/dt = f(t, y). Knows no physics.

pub mod rk4;

pub use rk4::Rk4;

/// A first-order ODE system whose right-hand side writes into a caller buffer
/// (`call_inplace` style: nothing is allocated per evaluation).
pub trait OdeSystem {
    /// Length of the state vector.
    fn dim(&self) -> usize;
    /// Writes f(t, y) into `dy`.
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]);
}

/// A one-step scheme advancing `y` from `t` to `t + h` in place.
pub trait Integrator {
    /// Advances `y` by one step of size `h`.
    fn step<S: OdeSystem>(&mut self, system: &mut S, t: f64, h: f64, y: &mut [f64]);
}
