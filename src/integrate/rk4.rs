//! Classical fourth-order Runge–Kutta with a fixed step (the paper's scheme,
//! Numerical Recipes' `rk4`). Its stage buffers are allocated once.

use super::{Integrator, OdeSystem, stage};
use crate::fastmath::{Simd, at_level};

/// Classical RK4 with preallocated stages.
#[derive(Debug, Clone)]
pub struct Rk4 {
    k1: Vec<f64>,
    k2: Vec<f64>,
    k3: Vec<f64>,
    k4: Vec<f64>,
    tmp: Vec<f64>,
}

impl Rk4 {
    /// Buffers for a state of length `dim`.
    pub fn new(dim: usize) -> Self {
        Self { k1: vec![0.0; dim], k2: vec![0.0; dim], k3: vec![0.0; dim], k4: vec![0.0; dim], tmp: vec![0.0; dim] }
    }
}

impl Rk4 {
    /// [`Integrator::step`] with the stage sums built for `simd` (lowered to
    /// what the CPU runs): the same results at every level (Rust contracts
    /// no multiply and add into an FMA), in wider vectors.
    pub fn step_at<S: OdeSystem>(&mut self, simd: Simd, sys: &mut S, t: f64, h: f64, y: &mut [f64]) {
        at_level(simd, #[inline(always)] || self.step_inline(sys, t, h, y))
    }

    #[inline(always)]
    fn step_inline<S: OdeSystem>(&mut self, sys: &mut S, t: f64, h: f64, y: &mut [f64]) {
        let n = y.len();
        debug_assert_eq!(n, self.k1.len());
        sys.rhs(t, y, &mut self.k1);
        stage(&mut self.tmp, y, 0.5 * h, &self.k1);
        sys.rhs(t + 0.5 * h, &self.tmp, &mut self.k2);
        stage(&mut self.tmp, y, 0.5 * h, &self.k2);
        sys.rhs(t + 0.5 * h, &self.tmp, &mut self.k3);
        stage(&mut self.tmp, y, h, &self.k3);
        sys.rhs(t + h, &self.tmp, &mut self.k4);
        for ((((yi, a), b), c), d) in y.iter_mut().zip(&self.k1).zip(&self.k2).zip(&self.k3).zip(&self.k4) {
            *yi += h / 6.0 * (a + 2.0 * (b + c) + d);
        }
    }
}

impl Integrator for Rk4 {
    fn step<S: OdeSystem>(&mut self, sys: &mut S, t: f64, h: f64, y: &mut [f64]) {
        self.step_inline(sys, t, h, y)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::integrate::test_systems::Oscillator;

    #[test]
    fn fourth_order_convergence_on_an_oscillator() {
        let err = |n: usize| {
            let mut y = [1.0, 0.0];
            let mut rk = Rk4::new(2);
            let h = 2.0 * std::f64::consts::PI / n as f64;
            for k in 0..n {
                rk.step(&mut Oscillator, k as f64 * h, h, &mut y);
            }
            ((y[0] - 1.0).powi(2) + y[1].powi(2)).sqrt()
        };
        let (e1, e2) = (err(50), err(100));
        let order = (e1 / e2).log2();
        assert!((order - 4.0).abs() < 0.2, "observed order {order}");
    }
}
