//! ROS2, the two-stage linearly implicit (Rosenbrock-W) scheme of Verwer,
//! Spee, Blom & Hundsdorfer (SIAM J. Sci. Comput. 20, 1999), with step-size
//! control:
//!
//!   W = I − γ h J,  γ = 1 + 1/√2,
//!   W k₁ = f(yₙ),   W k₂ = f(yₙ + h k₁) − 2 k₁,
//!   yₙ₊₁ = yₙ + 3/2 h k₁ + 1/2 h k₂,   error estimate h (k₁ + k₂)/2.
//!
//! It is second order for any matrix J (a W-method), so J may be a cheap
//! approximation of the Jacobian and its factorisation may be kept over
//! several steps; with the true stiff part it is L-stable, so the step is set
//! by accuracy, not by the stiffest mode. Two evaluations and two solves per
//! step. Steps never cross the end of an interval (the caller puts jumps of
//! the forcing there), nor the limit the system sets before each step
//! (`OdeSystem::prepare_step`). It knows no physics.

use super::control::{StepControl, StepLaw, rms_norm};
use super::{ShiftedSolve, allowed_step, stage};

/// Why an interval could not be integrated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Ros2Error {
    /// The system could not factor W (e.g. its Jacobian has no usable structure).
    Factor,
    /// The step fell below its floor (divergence): rejected down to it, or
    /// accepted below it at full length.
    StepTooSmall,
}

const GAMMA: f64 = 1.0 + std::f64::consts::FRAC_1_SQRT_2;
/// Keep a factorisation for at most this many steps.
const MAX_AGE: u32 = 20;

/// ROS2 with its buffers and its step controller.
#[derive(Debug, Clone)]
pub struct Ros2 {
    /// The step controller (integral law).
    pub control: StepControl,
    k1: Vec<f64>,
    k2: Vec<f64>,
    tmp: Vec<f64>,
    // h of the current factorisation (None: none valid) and its age in steps.
    factored_h: Option<f64>,
    age: u32,
    /// Where the current factorisation was made: time and state.
    factored_t: f64,
    factored_y: Vec<f64>,
    /// A factorisation to make before the next step, at a point handed over
    /// by [`resume`](Self::resume).
    pending: bool,
}

/// Where a factorisation of W was made, as a state keeps it: enough to make
/// the same one again (a W-method may step with any W; keeping it across
/// communication points must not make a rollback step differently).
#[derive(Debug, Clone, Copy)]
pub struct FactorPoint<'a> {
    /// Time [s].
    pub t: f64,
    /// The step it was made for (W = I − γ·h·J) [s].
    pub h: f64,
    /// Steps taken with it.
    pub age: u32,
    /// The state.
    pub y: &'a [f64],
}

impl Ros2 {
    /// Buffers for a state of length `dim`, to `atol` per step, from
    /// `first_step`, at most `max_step`, diverged under `min_step`.
    pub fn new(dim: usize, atol: f64, first_step: f64, max_step: f64, min_step: f64) -> Self {
        Self {
            control: StepControl::new(StepLaw::Integral, atol, first_step, max_step, min_step),
            k1: vec![0.0; dim],
            k2: vec![0.0; dim],
            tmp: vec![0.0; dim],
            factored_h: None,
            age: 0,
            factored_t: 0.0,
            factored_y: vec![0.0; dim],
            pending: false,
        }
    }

    /// The current factorisation's point, if one is valid.
    pub fn factor_point(&self) -> Option<FactorPoint<'_>> {
        self.factored_h.map(|h| FactorPoint { t: self.factored_t, h, age: self.age, y: &self.factored_y })
    }

    /// Starts an advance with the factorisation `point` describes: kept if
    /// it is the current one (bit for bit), else made again before the first
    /// step; `None`: a fresh one at the first step.
    pub fn resume(&mut self, point: Option<FactorPoint>) {
        self.pending = false;
        match point {
            Some(p) if p.y.len() == self.factored_y.len() && p.h > 0.0 => {
                let same = self.factored_h.is_some_and(|h| h.to_bits() == p.h.to_bits())
                    && self.factored_t.to_bits() == p.t.to_bits()
                    && self.factored_y.iter().zip(p.y).all(|(a, b)| a.to_bits() == b.to_bits());
                if !same {
                    self.factored_y.copy_from_slice(p.y);
                    (self.factored_t, self.factored_h, self.pending) = (p.t, Some(p.h), true);
                }
                self.age = p.age;
            }
            _ => self.invalidate(),
        }
    }

    /// Forgets the factorisation (call when the system changed under it).
    pub fn invalidate(&mut self) {
        self.factored_h = None;
        self.pending = false;
    }

    /// Integrates `y` from `t0` to exactly `t1`, with as many steps as the
    /// tolerance asks. On error `y` is left at the last accepted state, and the
    /// time reached is returned with it.
    pub fn integrate<S: ShiftedSolve>(&mut self, sys: &mut S, t0: f64, t1: f64, y: &mut [f64]) -> Result<(), (Ros2Error, f64)> {
        let n = sys.error_len().min(y.len());
        let mut t = t0;
        let c = &mut self.control;
        let floor = c.floor(t0, t1);
        c.begin();
        if std::mem::take(&mut self.pending)
            && let Some(h) = self.factored_h
        {
            c.stats.factorizations += 1;
            if !sys.factor_shifted(self.factored_t, &self.factored_y, GAMMA * h) {
                self.factored_h = None;
                return Err((Ros2Error::Factor, t));
            }
        }
        while StepControl::before_end(t, t1) {
            let (h_try, h) = c.next_try(t1 - t);
            let h = allowed_step(sys, t, h, y);
            // A factorisation of another h is a valid W (J scaled); keep it
            // unless the ratio drifts far or it is old.
            let refactor = match self.factored_h {
                None => true,
                Some(hf) => self.age >= MAX_AGE || !(0.5..=2.0).contains(&(h / hf)),
            };
            if refactor {
                c.stats.factorizations += 1;
                if !sys.factor_shifted(t, y, GAMMA * h) {
                    self.factored_h = None;
                    return Err((Ros2Error::Factor, t));
                }
                self.factored_h = Some(h);
                self.factored_t = t;
                self.factored_y.copy_from_slice(y);
                self.age = 0;
            }
            // The W in use is I − γ·h_f·J for the factored h_f: that is this
            // step's W with J scaled by h_f/h, which a W-method allows.
            sys.rhs(t, y, &mut self.k1);
            sys.solve_shifted(&mut self.k1);
            stage(&mut self.tmp, y, h, &self.k1);
            sys.rhs(t + h, &self.tmp, &mut self.k2);
            for (k2, k1) in self.k2.iter_mut().zip(&self.k1) {
                *k2 -= 2.0 * k1;
            }
            sys.solve_shifted(&mut self.k2);
            c.stats.evaluations += 2;
            for (((t, y), k1), k2) in self.tmp.iter_mut().zip(&*y).zip(&self.k1).zip(&self.k2) {
                *t = y + h * (1.5 * k1 + 0.5 * k2);
            }
            let atol = c.atol;
            let err = rms_norm(&self.k1[..n], &self.k2[..n], |a, b| {
                let e = 0.5 * h * (a + b) / atol;
                e * e
            });
            if err <= 1.0 && err.is_finite() {
                y.copy_from_slice(&self.tmp);
                t += h;
                self.age += 1;
                if c.accept(h, h_try, err, floor).is_err() {
                    return Err((Ros2Error::StepTooSmall, t));
                }
            } else {
                // A rejection may mean J is stale.
                self.factored_h = None;
                if c.reject(h, err, floor).is_err() {
                    return Err((Ros2Error::StepTooSmall, t));
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::OdeSystem;

    /// A stiff nonlinear pair: a slow decay fed by a fast one,
    /// y₀' = −y₀ + y₁², y₁' = −1000 y₁ + sin y₀; J is the linear part only.
    struct Stiff {
        g: f64,
    }
    impl OdeSystem for Stiff {
        fn dim(&self) -> usize {
            2
        }
        fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) {
            dy[0] = -y[0] + y[1] * y[1];
            dy[1] = -1000.0 * y[1] + y[0].sin();
        }
    }
    impl ShiftedSolve for Stiff {
        fn factor_shifted(&mut self, _t: f64, _y: &[f64], g: f64) -> bool {
            self.g = g;
            true
        }
        fn solve_shifted(&mut self, b: &mut [f64]) {
            // W = I − g J, J = diag(−1, −1000): an approximate Jacobian.
            b[0] /= 1.0 + self.g;
            b[1] /= 1.0 + 1000.0 * self.g;
        }
    }

    #[test]
    fn second_order_and_stable_on_a_stiff_problem() {
        // Reference: the same problem with a tight tolerance.
        let solve = |atol: f64| {
            let mut y = [1.0, 1.0];
            let mut r = Ros2::new(2, atol, 1e-4, 0.5, 0.0);
            r.integrate(&mut Stiff { g: 0.0 }, 0.0, 5.0, &mut y).unwrap();
            (y, r.control.stats)
        };
        let (exact, _) = solve(1e-12);
        let (loose, stats) = solve(1e-4);
        assert!((loose[0] - exact[0]).abs() < 1e-3, "{loose:?} vs {exact:?}");
        // The fast mode (1000/s) does not limit the step: an explicit RK4 would need > 5/2.8e-3 ≈ 1800.
        assert!(stats.steps < 600, "{stats:?}");
        // Tightening the tolerance 100× cuts the error roughly 100× (order 2, err ∝ tol).
        let (tight, _) = solve(1e-6);
        let (e5, e7) = ((loose[0] - exact[0]).abs(), (tight[0] - exact[0]).abs());
        assert!(e7 < e5 / 10.0, "{e5:e} -> {e7:e}");
    }
}
