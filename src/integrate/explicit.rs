//! The adaptive explicit Runge–Kutta pairs, whose last stage f(yₙ₊₁) is both
//! the estimate's last stage and the next step's first (FSAL):
//!
//! - **RK4(3)**: classical RK4 with an embedded third-order estimate. With
//!   weights b̂ = (1/6, 1/3, 1/3, 0, 1/6) the third-order solution differs
//!   from RK4's by h (k₄ − k₅)/6, the error estimate. Four evaluations a step.
//! - **BS3(2)**: Bogacki and Shampine's third-order pair (1989), with a
//!   second-order estimate. Three evaluations a step; its stability limit on
//!   an undamped mode is |hω| ≤ √3 against RK4's 2.83.
//!
//! They are explicit: their step stays below the stability limit of the
//! stiffest element mode (the PI controller finds that limit by itself and
//! stays just under it), so on fine meshes their cost grows faster than
//! linearly; on the default mesh the leash's mode (127.6 1/s) allows ~22 ms
//! to RK4(3) and ~13.6 ms to BS3(2). Steps never cross the end of an
//! interval (the caller puts jumps of the forcing there), nor the limit the
//! system sets before each step (`OdeSystem::prepare_step`). They know no physics.

use super::control::{StepControl, StepLaw, rms_norm};
use super::{OdeSystem, allowed_step, stage};
use crate::fastmath::{Simd, at_level};

/// Which embedded pair.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pair {
    /// RK4 with a third-order estimate (five stages, FSAL).
    Rk43,
    /// Bogacki–Shampine 3(2) (four stages, FSAL).
    Bs32,
}

impl Pair {
    /// The power of h the local error estimate goes with (the PI law's k).
    pub fn estimate_order(self) -> f64 {
        match self {
            Pair::Rk43 => 4.0,
            Pair::Bs32 => 3.0,
        }
    }
}

/// An adaptive explicit pair with its buffers and its step controller.
#[derive(Debug, Clone)]
pub struct Explicit {
    /// Which pair.
    pub pair: Pair,
    /// The step controller (PI law, k the estimate's order).
    pub control: StepControl,
    k: [Vec<f64>; 5],
    tmp: Vec<f64>,
    /// The next call's first stage is already in `k[0]` ([`start_with`](Self::start_with)).
    reuse_k1: bool,
    /// `k[0]` is f at the end of the last call, which succeeded.
    rate_at_end: bool,
    /// The last call's last evaluation was that f, made at this time.
    evaluated_end_s: Option<f64>,
}

impl Explicit {
    /// `pair`'s buffers for a state of length `dim`, to `atol`, from
    /// `first_step`, at most `max_step`, diverged under `min_step`.
    pub fn new(pair: Pair, dim: usize, atol: f64, first_step: f64, max_step: f64, min_step: f64) -> Self {
        Self { pair, control: StepControl::new(StepLaw::Pi { k: pair.estimate_order() }, atol, first_step, max_step, min_step), k: std::array::from_fn(|_| vec![0.0; dim]), tmp: vec![0.0; dim], reuse_k1: false, rate_at_end: false, evaluated_end_s: None }
    }

    /// Integrates `y` from `t0` to exactly `t1`; on failure (the step fell
    /// below its floor, rejected down to it or accepted below it at full
    /// length) `y` is the last accepted state and its time is returned.
    /// The first stage is evaluated afresh (the system may have changed
    /// since the last call) unless the caller handed it over
    /// ([`start_with`](Self::start_with)); within the call each step's last
    /// stage is the next one's first.
    pub fn integrate<S: OdeSystem>(&mut self, sys: &mut S, t0: f64, t1: f64, y: &mut [f64]) -> Result<(), f64> {
        self.integrate_inline(sys, t0, t1, y)
    }

    /// [`integrate`](Self::integrate) with the stage sums and the error norm
    /// built for `simd` (lowered to what the CPU runs): the same results at
    /// every level, in wider vectors.
    pub fn integrate_at<S: OdeSystem>(&mut self, simd: Simd, sys: &mut S, t0: f64, t1: f64, y: &mut [f64]) -> Result<(), f64> {
        at_level(simd, #[inline(always)] || self.integrate_inline(sys, t0, t1, y))
    }

    /// Gives the next call its first stage, f(t0, y), when the caller kept
    /// it (from [`rate`](Self::rate) after the last call, the system
    /// unchanged since); `None`: evaluated afresh, as by default.
    pub fn start_with(&mut self, k1: Option<&[f64]>) {
        self.reuse_k1 = match k1 {
            Some(k) if k.len() == self.k[0].len() => {
                self.k[0].copy_from_slice(k);
                true
            }
            _ => false,
        };
    }

    /// f at the end of the last call, if it succeeded (the next step's first stage).
    pub fn rate(&self) -> Option<&[f64]> {
        self.rate_at_end.then_some(&self.k[0][..])
    }

    /// The time of the rate ([`rate`](Self::rate)) if the last call made it
    /// as its last evaluation (a step's last stage, or the first stage of a
    /// call without steps): the system's scratch then holds that
    /// evaluation, at the end state. `None` when the rate was handed over
    /// and no step taken, or the call failed.
    pub fn evaluated_end_s(&self) -> Option<f64> {
        self.evaluated_end_s.filter(|_| self.rate_at_end)
    }

    #[inline(always)]
    fn integrate_inline<S: OdeSystem>(&mut self, sys: &mut S, t0: f64, t1: f64, y: &mut [f64]) -> Result<(), f64> {
        let n = sys.error_len().min(y.len());
        let mut t = t0;
        let c = &mut self.control;
        let floor = c.floor(t0, t1);
        c.begin();
        self.rate_at_end = false;
        self.evaluated_end_s = None;
        sys.prepare_step(t, t, y);
        if !std::mem::take(&mut self.reuse_k1) {
            sys.rhs(t, y, &mut self.k[0]);
            c.stats.evaluations += 1;
            self.evaluated_end_s = Some(t);
        }
        while StepControl::before_end(t, t1) {
            let (h_try, h) = c.next_try(t1 - t);
            let h = allowed_step(sys, t, h, y);
            let [k1, k2, k3, k4, k5] = &mut self.k;
            self.evaluated_end_s = None;
            let (err, last) = match self.pair {
                Pair::Rk43 => {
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
                    c.stats.evaluations += 4;
                    let scale = h / 6.0 / c.atol;
                    let err = rms_norm(&k4[..n], &k5[..n], |a, b| {
                        let e = scale * (a - b);
                        e * e
                    });
                    (err, k5)
                }
                Pair::Bs32 => {
                    stage(&mut self.tmp, y, 0.5 * h, k1);
                    sys.rhs(t + 0.5 * h, &self.tmp, k2);
                    stage(&mut self.tmp, y, 0.75 * h, k2);
                    sys.rhs(t + 0.75 * h, &self.tmp, k3);
                    // The solution, and in k5 the first three stages' part of
                    // b − b̂ = (−5/72, 1/12, 1/9, −1/8).
                    for ((((t, d), y), k1), (k2, k3)) in self.tmp.iter_mut().zip(k5.iter_mut()).zip(&*y).zip(&*k1).zip(k2.iter().zip(&*k3)) {
                        *t = y + h * (2.0 / 9.0 * k1 + 1.0 / 3.0 * k2 + 4.0 / 9.0 * k3);
                        *d = -5.0 / 72.0 * k1 + 1.0 / 12.0 * k2 + 1.0 / 9.0 * k3;
                    }
                    sys.rhs(t + h, &self.tmp, k4);
                    c.stats.evaluations += 3;
                    let scale = h / c.atol;
                    let err = rms_norm(&k5[..n], &k4[..n], |d, k4| {
                        let e = scale * (d - 0.125 * k4);
                        e * e
                    });
                    (err, k4)
                }
            };
            if err <= 1.0 && err.is_finite() {
                y.copy_from_slice(&self.tmp);
                std::mem::swap(k1, last);
                t += h;
                self.evaluated_end_s = Some(t); // the last stage was f(t + h, tmp)
                if c.accept(h, h_try, err, floor).is_err() {
                    return Err(t);
                }
            } else if c.reject(h, err, floor).is_err() {
                return Err(t);
            }
        }
        self.rate_at_end = true;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::integrate::test_systems::Oscillator;

    /// `pair` to `atol` over y'' = −y from (1, 0) to 20: the distance from
    /// (cos 20, −sin 20) and the work.
    fn solve(pair: Pair, atol: f64) -> (f64, crate::integrate::StepStats) {
        let mut y = [1.0, 0.0];
        let mut r = Explicit::new(pair, 2, atol, 1e-3, 10.0, 0.0);
        r.integrate(&mut Oscillator, 0.0, 20.0, &mut y).unwrap();
        (((y[0] - 20f64.cos()).powi(2) + (y[1] + 20f64.sin()).powi(2)).sqrt(), r.control.stats)
    }

    #[test]
    fn meets_the_tolerance_and_finds_the_stability_limit() {
        let (e6, s6) = solve(Pair::Rk43, 1e-6);
        let (e9, s9) = solve(Pair::Rk43, 1e-9);
        assert!(e6 < 1e-3 && e9 < 1e-6, "{e6:e} {e9:e}");
        assert!(s9.steps > s6.steps);
        // A loose tolerance: the step is capped by stability (|hω| < 2.8), not accuracy.
        let (_, loose) = solve(Pair::Rk43, 10.0);
        assert!(loose.steps >= (20.0f64 / 2.83) as u64, "{loose:?}");
    }

    /// Fixed steps of `h` (a tolerance so loose that the step only grows,
    /// capped at `h`) over y'' = −y from (1, 0) to 10: the distance from
    /// (cos 10, −sin 10).
    fn fixed_step_error(pair: Pair, h: f64) -> f64 {
        let mut y = [1.0, 0.0];
        let mut r = Explicit::new(pair, 2, 1e6, h, h, 0.0);
        r.integrate(&mut Oscillator, 0.0, 10.0, &mut y).unwrap();
        assert_eq!(r.control.stats.steps, (10.0 / h).round() as u64);
        ((y[0] - 10f64.cos()).powi(2) + (y[1] + 10f64.sin()).powi(2)).sqrt()
    }

    /// The error norm of one step of `h` from (1, 0) at tolerance `atol`.
    fn one_step_estimate(pair: Pair, h: f64, atol: f64) -> f64 {
        let mut y = [1.0, 0.0];
        let mut r = Explicit::new(pair, 2, atol, h, h, 0.0);
        r.integrate(&mut Oscillator, 0.0, h, &mut y).unwrap();
        assert_eq!((r.control.stats.steps, r.control.stats.rejected), (1, 0));
        r.control.err_prev
    }

    #[test]
    fn the_pairs_have_their_orders() {
        // Global error: halving h divides it by 2^p (RK4: 16, BS3: 8); a
        // wrong coefficient would drop the order.
        for (pair, p, atol) in [(Pair::Rk43, 4, 1e-7), (Pair::Bs32, 3, 1e-6)] {
            let ratio = fixed_step_error(pair, 0.1) / fixed_step_error(pair, 0.05);
            let want = 2f64.powi(p);
            assert!((ratio / want - 1.0).abs() < 0.1, "{pair:?}: ratio {ratio}, want {want}");
            // The estimate of the local error goes with h^k, k = estimate_order.
            let ratio = one_step_estimate(pair, 0.04, atol) / one_step_estimate(pair, 0.02, atol);
            let want = 2f64.powf(pair.estimate_order());
            assert!((ratio / want - 1.0).abs() < 0.1, "{pair:?}: estimate ratio {ratio}, want {want}");
        }
    }

    #[test]
    fn bs32_finds_its_stability_limit() {
        let (e6, s6) = solve(Pair::Bs32, 1e-6);
        assert!(e6 < 1e-3, "{e6:e}");
        // Loose: the step is held by stability (|hω| ≤ √3), not accuracy.
        let (_, loose) = solve(Pair::Bs32, 10.0);
        assert!(loose.steps as f64 >= 20.0 / 3f64.sqrt() && loose.steps < s6.steps, "{loose:?}");
    }
}
