//! The winch controller: the paper's independent PID loop per winch on the
//! payload-to-winch distance, with the stabilising sign (notes, "Winch control
//! law"): l_u = l_u0 + k_p (L_d − L) + k_d (L̇_d − L̇) + k_i ∫ (L_d − L) dt.
//! A payload too far from winch j (L > L_d) shortens tether j.

use crate::model::Winch;
use crate::params::Controller;
use nalgebra::Vector3;

/// Matrix gains of a multivariable law on the winches' distance errors
/// (`controller.type` scheduled PID and LQR): winch j's length correction is
/// Σ_k kp[j,k] e_k + kd[j,k] ė_k + ki[j,k] ∫e_k dt, e_k = L_d,k − L_k (the
/// paper's independent PID is the diagonal case). Row-major N × N.
#[derive(Debug, Clone, PartialEq)]
pub struct MatrixGains {
    /// Number of winches N.
    pub n: usize,
    /// Proportional gains [-].
    pub kp: Vec<f64>,
    /// Integral gains [1/s].
    pub ki: Vec<f64>,
    /// Derivative gains [s].
    pub kd: Vec<f64>,
}

impl MatrixGains {
    /// Diagonal gains: independent loops with `kp`, `ki`, `kd` on `n` winches.
    pub fn diagonal(n: usize, kp: f64, ki: f64, kd: f64) -> Self {
        let d = |g: f64| (0..n * n).map(|i| if i % (n + 1) == 0 { g } else { 0.0 }).collect();
        Self { n, kp: d(kp), ki: d(ki), kd: d(kd) }
    }

    /// Whether any integral gain acts.
    pub fn has_integral(&self) -> bool {
        self.ki.iter().any(|&k| k != 0.0)
    }

    /// Whether every gain is finite and the shape is N × N.
    pub fn is_valid(&self) -> bool {
        [&self.kp, &self.ki, &self.kd].iter().all(|m| m.len() == self.n * self.n && m.iter().all(|v| v.is_finite()))
    }

    /// Winch `j`'s correction [m] for a payload at `p` moving at `v`, the
    /// desired point at `p_d` moving at `v_d`, and the integrals `integral_m_s`.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    pub fn correction_m(&self, j: usize, winches: &[Winch], p: &Vector3<f64>, v: &Vector3<f64>, p_d: &Vector3<f64>, v_d: &Vector3<f64>, integral_m_s: &[f64]) -> f64 {
        let row = j * self.n;
        let mut c = 0.0;
        for (k, w) in winches.iter().enumerate() {
            let (l, ldot) = distance_and_rate(&w.position, p, v);
            let (l_d, ldot_d) = distance_and_rate(&w.position, p_d, v_d);
            c += self.kp[row + k] * (l_d - l) + self.kd[row + k] * (ldot_d - ldot) + self.ki[row + k] * integral_m_s[k];
        }
        c
    }

    /// The time derivative of winch `j`'s correction [m/s] with the
    /// payload's acceleration `a`, leaving out the integrals `k` for which
    /// `stopped(k)` (their rates held at zero by the anti-windup).
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub fn correction_rate_m_s(&self, j: usize, winches: &[Winch], p: &Vector3<f64>, v: &Vector3<f64>, a: &Vector3<f64>, target: &DesiredMotion, stopped: impl Fn(usize) -> bool) -> f64 {
        let row = j * self.n;
        let mut r = 0.0;
        for (k, w) in winches.iter().enumerate() {
            let (e, edot, eddot) = error_and_rates(w, p, v, a, target);
            r += self.kp[row + k] * edot + self.kd[row + k] * eddot;
            if !stopped(k) {
                r += self.ki[row + k] * e;
            }
        }
        r
    }
}

/// The desired point's position, velocity and acceleration at one time.
#[derive(Debug, Clone, Copy)]
pub struct DesiredMotion {
    /// Position [m].
    pub p: Vector3<f64>,
    /// Velocity [m/s].
    pub v: Vector3<f64>,
    /// Acceleration [m/s²].
    pub a: Vector3<f64>,
}

/// The distance error e = L_d − L to winch `w` and its first two time
/// derivatives ė = L̇_d − L̇, ë = L̈_d − L̈ for a payload at `p`, `v`, `a`
/// and the desired point's motion `target`.
#[inline]
pub fn error_and_rates(w: &Winch, p: &Vector3<f64>, v: &Vector3<f64>, a: &Vector3<f64>, target: &DesiredMotion) -> (f64, f64, f64) {
    let (l, ldot, lddot) = distance_rates(&w.position, p, v, a);
    let (l_d, ldot_d, lddot_d) = distance_rates(&w.position, &target.p, &target.v, &target.a);
    (l_d - l, ldot_d - ldot, lddot_d - lddot)
}

/// Distance L = |p − w| and its first two time derivatives for a point at
/// `p` moving at `v` with acceleration `a`.
#[inline]
pub fn distance_rates(w: &Vector3<f64>, p: &Vector3<f64>, v: &Vector3<f64>, a: &Vector3<f64>) -> (f64, f64, f64) {
    let d = p - w;
    let l = d.norm();
    let ldot = d.dot(v) / l;
    (l, ldot, (d.dot(a) + v.norm_squared() - ldot * ldot) / l)
}

/// Distance L = |p − w| [m] and its rate L̇ [m/s] of a payload at `p` moving at `v`.
#[inline]
pub fn distance_and_rate(winch: &Vector3<f64>, p: &Vector3<f64>, v: &Vector3<f64>) -> (f64, f64) {
    let d = p - winch;
    let l = d.norm();
    (l, if l > 0.0 { d.dot(v) / l } else { 0.0 })
}

/// PID correction to the unstretched length [m] for distance error
/// e = L_d − L, its rate ė = L̇_d − L̇, and ∫e dt.
#[inline]
pub fn correction_m(gains: &Controller, error_m: f64, error_rate_m_s: f64, integral_m_s: f64) -> f64 {
    gains.kp * error_m + gains.kd * error_rate_m_s + gains.ki * integral_m_s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn payload_too_far_shortens_the_tether() {
        let g = Controller::default();
        let w = Vector3::new(1200.0, 0.0, 0.0);
        let p = Vector3::new(-1.0, 0.0, 500.0); // 1 m farther from winch 1 than p_d = (0, 0, 500)
        let ld = 1300.0;
        let (l, ldot) = distance_and_rate(&w, &p, &Vector3::zeros());
        let c = correction_m(&g, ld - l, -ldot, 0.0);
        assert!(c < 0.0, "a payload too far must pull the tether in, got {c}");
        // Moving away from the winch also shortens it (derivative action).
        let (_, ldot) = distance_and_rate(&w, &Vector3::new(0.0, 0.0, 500.0), &Vector3::new(-1.0, 0.0, 0.0));
        assert!(ldot > 0.0 && correction_m(&g, 0.0, -ldot, 0.0) < 0.0);
    }
}
