//! Classical RK4 with an embedded third-order estimate and step-size control:
//! the fifth stage k₅ = f(yₙ₊₁) is both the estimate's last stage and the next
//! step's first (FSAL), so an accepted step costs four evaluations. With
//! weights b̂ = (1/6, 1/3, 1/3, 0, 1/6) the third-order solution differs from
//! RK4's by h (k₄ − k₅)/6, which is the error estimate.
//!
//! It is explicit: its step stays below the stability limit of the stiffest
//! element mode (the PI controller finds that limit by itself and stays just
//! under it), so on fine meshes its cost grows faster than linearly; on the
//! default mesh the leash's mode holds it at ~20 ms, at errors far below the
//! tolerance. Steps never cross the end of an interval (the caller puts jumps
//! of the forcing there), nor the limit the system sets before each step
//! (`OdeSystem::prepare_step`). It knows no physics.

use super::{OdeSystem, allowed_step, landing_step, next_step, stage};
use crate::fastmath::{Simd, at_level};

/// Work counters, cumulative.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Rk43Stats {
    /// Accepted steps.
    pub steps: u64,
    /// Rejected steps.
    pub rejected: u64,
    /// Right-hand-side evaluations.
    pub evaluations: u64,
}

/// The adaptive RK4(3) with its buffers, the step it will try next and its counters.
#[derive(Debug, Clone)]
pub struct Rk43 {
    /// Absolute error tolerance per step on every state component.
    pub atol: f64,
    /// Largest step [s].
    pub max_step: f64,
    /// Smallest step [s] the caller accepts: a step rejected down to it, or
    /// accepted under it at full length, means the run has diverged (0: only
    /// the relative floor, 1e-10 of the interval).
    pub min_step: f64,
    /// Step the next interval starts with [s].
    pub h: f64,
    /// Error norm of the last accepted step: the memory of the PI step
    /// control, which keeps the step steady at the stability limit instead
    /// of overshooting it and being rejected again and again.
    pub err_prev: f64,
    /// Work done so far.
    pub stats: Rk43Stats,
    k: [Vec<f64>; 5],
    tmp: Vec<f64>,
}

impl Rk43 {
    /// Buffers for a state of length `dim`.
    pub fn new(dim: usize, atol: f64, first_step: f64, max_step: f64) -> Self {
        Self { atol, max_step, min_step: 0.0, h: first_step.min(max_step), err_prev: 1.0, stats: Rk43Stats::default(), k: std::array::from_fn(|_| vec![0.0; dim]), tmp: vec![0.0; dim] }
    }

    /// Integrates `y` from `t0` to exactly `t1`; on failure (the step fell
    /// below its floor, rejected down to it or accepted below it at full
    /// length) `y` is the last accepted state and its time is returned.
    /// The first stage is evaluated afresh, since the system may have changed
    /// since the last call; within the call each step's last stage is the
    /// next one's first.
    pub fn integrate<S: OdeSystem>(&mut self, sys: &mut S, t0: f64, t1: f64, y: &mut [f64]) -> Result<(), f64> {
        self.integrate_inline(sys, t0, t1, y)
    }

    /// [`integrate`](Self::integrate) with the stage sums and the error norm
    /// built for `simd` (lowered to what the CPU runs): the same results at
    /// every level, in wider vectors.
    pub fn integrate_at<S: OdeSystem>(&mut self, simd: Simd, sys: &mut S, t0: f64, t1: f64, y: &mut [f64]) -> Result<(), f64> {
        at_level(simd, #[inline(always)] || self.integrate_inline(sys, t0, t1, y))
    }

    #[inline(always)]
    fn integrate_inline<S: OdeSystem>(&mut self, sys: &mut S, t0: f64, t1: f64, y: &mut [f64]) -> Result<(), f64> {
        let n = y.len();
        let mut t = t0;
        let floor = (1e-10 * (t1 - t0).abs().max(1e-3)).max(self.min_step);
        sys.prepare_step(t, t, y);
        sys.rhs(t, y, &mut self.k[0]);
        self.stats.evaluations += 1;
        let mut rejected_last = false;
        while t1 - t > 1e-12 * t1.abs().max(1.0) {
            let left = t1 - t;
            let h_try = self.h.min(self.max_step);
            let h = allowed_step(sys, t, landing_step(left, h_try), y);
            let [k1, k2, k3, k4, k5] = &mut self.k;
            stage(&mut self.tmp, y, 0.5 * h, k1);
            sys.rhs(t + 0.5 * h, &self.tmp, k2);
            stage(&mut self.tmp, y, 0.5 * h, k2);
            sys.rhs(t + 0.5 * h, &self.tmp, k3);
            stage(&mut self.tmp, y, h, k3);
            sys.rhs(t + h, &self.tmp, k4);
            for ((((t, y), k1), (k2, k3)), k4) in self.tmp.iter_mut().zip(&*y).zip(&*k1).zip(k2.iter().zip(&*k3)).zip(&*k4) {
                *t = y + h / 6.0 * (k1 + 2.0 * (k2 + k3) + k4);
            }
            sys.rhs(t + h, &self.tmp, k5);
            self.stats.evaluations += 4;
            // Four partial sums of squares, so that the norm vectorises too.
            let scale = h / 6.0 / self.atol;
            let mut acc = [0.0; 4];
            let (a4, b4) = (k4.as_chunks::<4>(), k5.as_chunks::<4>());
            for (a, b) in a4.0.iter().zip(b4.0) {
                for j in 0..4 {
                    let e = scale * (a[j] - b[j]);
                    acc[j] += e * e;
                }
            }
            for (a, b) in a4.1.iter().zip(b4.1) {
                let e = scale * (a - b);
                acc[0] += e * e;
            }
            let sum = (acc[0] + acc[1]) + (acc[2] + acc[3]);
            let err = (sum / n as f64).sqrt();
            if err <= 1.0 && err.is_finite() {
                y.copy_from_slice(&self.tmp);
                std::mem::swap(k1, k5);
                t += h;
                self.stats.steps += 1;
                // PI control (Gustafsson) for a third-order estimate, k = 4:
                // h·err^(−0.7/k)·err_prev^(0.4/k); no growth right after a rejection.
                let err = err.max(1e-4);
                let fac = 0.9 * err.powf(-0.7 / 4.0) * self.err_prev.powf(0.4 / 4.0);
                let fac = fac.min(if rejected_last { 1.0 } else { 2.0 });
                self.err_prev = err;
                rejected_last = false;
                self.h = next_step(h, h_try, fac, self.max_step, floor);
                // A full-length step (not one shortened to land) under the
                // floor: the solution runs away faster than any physics here.
                if h >= h_try && h < floor {
                    return Err(t);
                }
            } else {
                self.stats.rejected += 1;
                rejected_last = true;
                // Fourth-order step, third-order estimate: h ∝ err^(−1/4).
                self.h = h * if err.is_finite() { (0.9 * err.powf(-0.25)).clamp(0.2, 0.8) } else { 0.25 };
                if self.h < floor {
                    return Err(t);
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::integrate::test_systems::Oscillator;

    #[test]
    fn meets_the_tolerance_and_finds_the_stability_limit() {
        let solve = |atol: f64| {
            let mut y = [1.0, 0.0];
            let mut r = Rk43::new(2, atol, 1e-3, 10.0);
            r.integrate(&mut Oscillator, 0.0, 20.0, &mut y).unwrap();
            (((y[0] - 20f64.cos()).powi(2) + (y[1] + 20f64.sin()).powi(2)).sqrt(), r.stats)
        };
        let (e6, s6) = solve(1e-6);
        let (e9, s9) = solve(1e-9);
        assert!(e6 < 1e-3 && e9 < 1e-6, "{e6:e} {e9:e}");
        assert!(s9.steps > s6.steps);
        // A loose tolerance: the step is capped by stability (|hω| < 2.8), not accuracy.
        let (_, loose) = solve(10.0);
        assert!(loose.steps >= (20.0f64 / 2.83) as u64, "{loose:?}");
    }
}
