//! The one stepper a simulator holds: the fixed-step RK4 or one of the
//! adaptive schemes, behind one call that advances towards a stop time.

use super::ros2::FactorPoint;
use super::{Explicit, Pair, Rk4, Ros2, ShiftedSolve, StepStats, allowed_step};
use crate::fastmath::Simd;

/// Which scheme, with its settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Scheme {
    /// Classical RK4 at a fixed step [s].
    Rk4 {
        /// The step [s].
        step_s: f64,
    },
    /// ROS2, adaptive linearly implicit.
    Ros2 {
        /// Absolute tolerance per step.
        tolerance: f64,
    },
    /// RK4(3), adaptive explicit.
    Rk43 {
        /// Absolute tolerance per step.
        tolerance: f64,
    },
    /// BS3(2), adaptive explicit.
    Bs32 {
        /// Absolute tolerance per step.
        tolerance: f64,
    },
}

/// The stepper: one scheme and its buffers.
#[derive(Debug, Clone)]
pub enum Stepper {
    /// RK4 at a fixed step.
    Rk4(Rk4, f64),
    /// ROS2.
    Ros2(Ros2),
    /// RK4(3) or BS3(2).
    Explicit(Explicit),
}

/// How far an advance of the stepper went from its start time `t` [s]: the
/// time stepped, as the caller adds it to `t` and to the wind's run (RK4's
/// own step h, not (t + h) − t, which rounds differently).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Reached {
    /// As far as the scheme went in one call (RK4: one step; the adaptive
    /// schemes: to the stop time).
    Stepped(f64),
    /// The scheme failed (its step fell under its floor, or W could not be
    /// factored); the state is its last accepted one, this far on.
    Failed(f64),
}

impl Stepper {
    /// A stepper of `scheme` for a state of length `dim`; the adaptive
    /// schemes step at most `max_step` and call a run diverged under `min_step`.
    pub fn new(scheme: Scheme, dim: usize, max_step: f64, min_step: f64) -> Self {
        match scheme {
            Scheme::Rk4 { step_s } => Stepper::Rk4(Rk4::new(dim), step_s),
            Scheme::Ros2 { tolerance } => Stepper::Ros2(Ros2::new(dim, tolerance, max_step, max_step, min_step)),
            Scheme::Rk43 { tolerance } => Stepper::Explicit(Explicit::new(Pair::Rk43, dim, tolerance, max_step, max_step, min_step)),
            Scheme::Bs32 { tolerance } => Stepper::Explicit(Explicit::new(Pair::Bs32, dim, tolerance, max_step, max_step, min_step)),
        }
    }

    /// Starts an advance from the step and error the caller kept (0: none
    /// chosen, start from `max_step`), so that a rollback re-steps bit for
    /// bit. ROS2 keeps the factorisation `jacobian` describes (made again if it
    /// is not the current one; `None`: a fresh one).
    pub fn begin(&mut self, step_s: f64, error: f64, jacobian: Option<FactorPoint>) {
        match self {
            Stepper::Rk4(..) => {}
            Stepper::Ros2(r) => {
                r.resume(jacobian);
                r.control.h = if step_s > 0.0 { step_s } else { r.control.max_step };
            }
            Stepper::Explicit(r) => {
                r.control.h = if step_s > 0.0 { step_s } else { r.control.max_step };
                r.control.err_prev = error;
            }
        }
    }

    /// Forgets ROS2's factorisation (the workspace that held it was dropped).
    pub fn forget_factorisation(&mut self) {
        if let Stepper::Ros2(r) = self {
            r.invalidate();
        }
    }

    /// Where ROS2's current factorisation was made, if it has one.
    pub fn factor_point(&self) -> Option<FactorPoint<'_>> {
        match self {
            Stepper::Ros2(r) => r.factor_point(),
            _ => None,
        }
    }

    /// Hands the next advance its first stage f(t, y) if the scheme has one
    /// to reuse (the explicit pairs) and the caller kept it; `None` evaluates it afresh.
    pub fn start_with(&mut self, rate: Option<&[f64]>) {
        if let Stepper::Explicit(r) = self {
            r.start_with(rate);
        }
    }

    /// f at the end of the last advance, if the scheme keeps one (the explicit pairs) and it succeeded.
    pub fn rate(&self) -> Option<&[f64]> {
        match self {
            Stepper::Explicit(r) => r.rate(),
            _ => None,
        }
    }

    /// The explicit pairs: the time of the rate at the end of the last advance, if that
    /// advance made it as its last evaluation (see [`Explicit::evaluated_end_s`]).
    pub fn evaluated_end_s(&self) -> Option<f64> {
        match self {
            Stepper::Explicit(r) => r.evaluated_end_s(),
            _ => None,
        }
    }

    /// The step and error to keep after an advance (see [`begin`](Self::begin)).
    pub fn memory(&self) -> (f64, f64) {
        match self {
            Stepper::Rk4(..) => (0.0, 1.0),
            Stepper::Ros2(r) => (r.control.h, 1.0),
            Stepper::Explicit(r) => (r.control.h, r.control.err_prev),
        }
    }

    /// Advances `y` from `t` towards `stop` (RK4: one step of its size, or the
    /// rest when shorter; the adaptive schemes: to `stop`), never past the
    /// limit the system sets before each step.
    #[inline(always)]
    pub fn advance<S: ShiftedSolve>(&mut self, simd: Simd, sys: &mut S, t: f64, stop: f64, y: &mut [f64]) -> Reached {
        match self {
            Stepper::Rk4(rk, dt) => {
                let h = if stop - t < *dt * (1.0 + 1e-9) { stop - t } else { *dt };
                let h = allowed_step(sys, t, h, y);
                rk.step_at(simd, sys, t, h, y);
                Reached::Stepped(h)
            }
            Stepper::Ros2(r) => match r.integrate(sys, t, stop, y) {
                Ok(()) => Reached::Stepped(stop - t),
                Err((_, reached)) => Reached::Failed(reached - t),
            },
            Stepper::Explicit(r) => match r.integrate_at(simd, sys, t, stop, y) {
                Ok(()) => Reached::Stepped(stop - t),
                Err(reached) => Reached::Failed(reached - t),
            },
        }
    }

    /// Work counters (zero under RK4; the explicit pairs have no factorisations).
    pub fn stats(&self) -> StepStats {
        match self {
            Stepper::Rk4(..) => StepStats::default(),
            Stepper::Ros2(r) => r.control.stats,
            Stepper::Explicit(r) => r.control.stats,
        }
    }
}

