//! Time integration of first-order systems dy/dt = f(t, y). Knows no physics.

pub mod control;
pub mod explicit;
pub mod rk4;
pub mod ros2;
pub mod stepper;

pub use control::{StepControl, StepLaw, StepStats};
pub use rk4::Rk4;
pub use explicit::{Explicit, Pair};
pub use ros2::Ros2;
pub use stepper::{Scheme, Stepper};

/// `out = y + c·k`, element by element (zipped, so it vectorises).
#[inline(always)]
pub(crate) fn stage(out: &mut [f64], y: &[f64], c: f64, k: &[f64]) {
    for ((o, yi), ki) in out.iter_mut().zip(y).zip(k) {
        *o = yi + c * ki;
    }
}

/// A first-order ODE system whose right-hand side writes into a caller buffer
/// (`call_inplace` style: nothing is allocated per evaluation).
pub trait OdeSystem {
    /// Length of the state vector.
    fn dim(&self) -> usize;
    /// Writes f(t, y) into `dy`.
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]);
    /// Called before every step (attempt) from `t` with state `y` that would
    /// end at `t_want`: the system may get its forcing ready for the step
    /// here, and returns how far a step may reach (the caller shortens
    /// steps that would pass it). No limit by default.
    fn prepare_step(&mut self, _t: f64, _t_want: f64, _y: &[f64]) -> f64 {
        f64::INFINITY
    }
    /// How many leading components of the state the adaptive schemes'
    /// error norm takes in (all by default): states after them are
    /// integrated but do not steer the step.
    fn error_len(&self) -> usize {
        self.dim()
    }
}

/// The step from `t` towards `t + h` that `sys` allows (see
/// [`OdeSystem::prepare_step`]).
#[inline]
pub(crate) fn allowed_step<S: OdeSystem>(sys: &mut S, t: f64, h: f64, y: &[f64]) -> f64 {
    let limit = sys.prepare_step(t, t + h, y);
    if t + h > limit { limit - t } else { h }
}

/// A one-step scheme advancing `y` from `t` to `t + h` in place.
pub trait Integrator {
    /// Advances `y` by one step of size `h`.
    fn step<S: OdeSystem>(&mut self, system: &mut S, t: f64, h: f64, y: &mut [f64]);
}

/// A system that solves linear systems with its own approximation J of the
/// Jacobian ∂f/∂y (any approximation: the linearly implicit schemes here are
/// W-methods, whose order does not depend on it; a good one buys stability).
pub trait ShiftedSolve: OdeSystem {
    /// Factors W = I − g·J at time `t` and state `y`; false when it cannot (then the
    /// caller must not call [`solve_shifted`](Self::solve_shifted)).
    fn factor_shifted(&mut self, t: f64, y: &[f64], g: f64) -> bool;
    /// Overwrites `b` with W⁻¹ b for the last factorisation.
    fn solve_shifted(&mut self, b: &mut [f64]);
}

/// Small systems with known solutions for the schemes' unit tests.
#[cfg(test)]
pub(crate) mod test_systems {
    use super::OdeSystem;

    /// Harmonic oscillator y'' = −y.
    pub struct Oscillator;
    impl OdeSystem for Oscillator {
        fn dim(&self) -> usize {
            2
        }
        fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) {
            dy[0] = y[1];
            dy[1] = -y[0];
        }
    }
}
