//! The winch controller: the paper's independent PID loop per winch on the
//! payload-to-winch distance, with the stabilising sign (notes, "Winch control
//! law"): l_u = l_u0 + k_p (L_d − L) + k_d (L̇_d − L̇) + k_i ∫ (L_d − L) dt.
//! A payload too far from winch j (L > L_d) shortens tether j.

use crate::forcing::Pointing;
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

    /// Whether every gain is finite and the shape is N × N.
    pub fn is_valid(&self) -> bool {
        [&self.kp, &self.ki, &self.kd].iter().all(|m| m.len() == self.n * self.n && m.iter().all(|v| v.is_finite()))
    }
}

/// Matrix gains at zenith nodes, linear between them and held at the end
/// nodes outside them: the runtime law looks them up at the current desired
/// zenith ([`GainSchedule::now`], the one lookup).
#[derive(Debug, Clone, PartialEq)]
pub struct GainSchedule {
    /// The nodes' zenith angles [deg], increasing.
    pub zenith_deg: Vec<f64>,
    /// The gains at each node (all of one size).
    pub gains: Vec<MatrixGains>,
}

impl GainSchedule {
    /// The same gains at every zenith.
    pub fn constant(g: MatrixGains) -> Self {
        Self { zenith_deg: vec![0.0], gains: vec![g] }
    }

    /// Number of winches.
    pub fn winches(&self) -> usize {
        self.gains[0].n
    }

    /// Whether it is well formed: nodes increasing and finite, gains valid
    /// and of one size.
    pub fn is_valid(&self) -> bool {
        !self.gains.is_empty()
            && self.gains.len() == self.zenith_deg.len()
            && self.zenith_deg.iter().all(|z| z.is_finite())
            && self.zenith_deg.windows(2).all(|w| w[0] < w[1])
            && self.gains.iter().all(|g| g.is_valid() && g.n == self.gains[0].n)
    }

    /// Whether any integral gain acts.
    pub fn has_integral(&self) -> bool {
        self.gains.iter().any(|g| g.ki.iter().any(|&k| k != 0.0))
    }

    /// The gains at zenith `zenith_deg` moving at `zenith_rate_deg_s`.
    #[inline]
    pub fn at_zenith(&self, zenith_deg: f64, zenith_rate_deg_s: f64) -> GainsNow<'_> {
        let z = &self.zenith_deg;
        if z.len() == 1 || zenith_deg <= z[0] || zenith_deg.is_nan() {
            return GainsNow { a: &self.gains[0], b: &self.gains[0], s: 0.0, s_rate: 0.0 };
        }
        let last = z.len() - 1;
        if zenith_deg >= z[last] {
            return GainsNow { a: &self.gains[last], b: &self.gains[last], s: 0.0, s_rate: 0.0 };
        }
        let i = z.partition_point(|&n| n <= zenith_deg);
        let width = z[i] - z[i - 1];
        GainsNow { a: &self.gains[i - 1], b: &self.gains[i], s: (zenith_deg - z[i - 1]) / width, s_rate: zenith_rate_deg_s / width }
    }

    /// The gains at the desired zenith of `pointing` at time `t`.
    #[inline]
    pub fn now(&self, pointing: &Pointing, t: f64) -> GainsNow<'_> {
        self.at_zenith(pointing.angles_at(t)[0], if pointing.is_held() { 0.0 } else { pointing.zenith_rate_deg_s })
    }

    /// The gains at `zenith_deg`, written out.
    pub fn at(&self, zenith_deg: f64) -> MatrixGains {
        let g = self.at_zenith(zenith_deg, 0.0);
        let n = g.a.n;
        let all = |f: &dyn Fn(usize, usize) -> f64| (0..n * n).map(|i| f(i / n, i % n)).collect();
        MatrixGains { n, kp: all(&|j, k| g.kp(j, k)), ki: all(&|j, k| g.ki(j, k)), kd: all(&|j, k| g.kd(j, k)) }
    }
}

/// The schedule's gains at one zenith: between nodes `a` and `b` at
/// fraction `s`, which moves at `s_rate` [1/s].
#[derive(Debug, Clone, Copy)]
pub struct GainsNow<'a> {
    a: &'a MatrixGains,
    b: &'a MatrixGains,
    s: f64,
    s_rate: f64,
}

impl GainsNow<'_> {
    /// kp[j, k].
    #[inline]
    pub fn kp(&self, j: usize, k: usize) -> f64 {
        let i = j * self.a.n + k;
        self.a.kp[i] + self.s * (self.b.kp[i] - self.a.kp[i])
    }
    /// ki[j, k] [1/s].
    #[inline]
    pub fn ki(&self, j: usize, k: usize) -> f64 {
        let i = j * self.a.n + k;
        self.a.ki[i] + self.s * (self.b.ki[i] - self.a.ki[i])
    }
    /// kd[j, k] [s].
    #[inline]
    pub fn kd(&self, j: usize, k: usize) -> f64 {
        let i = j * self.a.n + k;
        self.a.kd[i] + self.s * (self.b.kd[i] - self.a.kd[i])
    }

    /// Winch `j`'s correction [m] for the payload at `now` = (p, v), the
    /// desired point at `target` = (p_d, v_d) and the integrals.
    #[inline]
    pub fn correction_m(&self, j: usize, winches: &[Winch], now: [&Vector3<f64>; 2], target: [&Vector3<f64>; 2], integral_m_s: &[f64]) -> f64 {
        let mut c = 0.0;
        for (k, w) in winches.iter().enumerate() {
            let (l, ldot) = distance_and_rate(&w.position, now[0], now[1]);
            let (l_d, ldot_d) = distance_and_rate(&w.position, target[0], target[1]);
            c += self.kp(j, k) * (l_d - l) + self.kd(j, k) * (ldot_d - ldot) + self.ki(j, k) * integral_m_s[k];
        }
        c
    }

    /// The time derivative of winch `j`'s correction [m/s] with `now` =
    /// (p, v, a) and `target` = (p_d, v_d, a_d), leaving out the integrals
    /// `k` for which `stopped(k)` (held at zero by the anti-windup); while
    /// the zenith moves, the gains' own change too.
    #[inline]
    pub fn correction_rate_m_s(&self, j: usize, winches: &[Winch], now: [&Vector3<f64>; 3], target: [&Vector3<f64>; 3], integral_m_s: &[f64], stopped: impl Fn(usize) -> bool) -> f64 {
        let mut r = 0.0;
        for (k, w) in winches.iter().enumerate() {
            let (e, edot, eddot) = error_and_rates(&w.position, now, target);
            r += self.kp(j, k) * edot + self.kd(j, k) * eddot;
            if !stopped(k) {
                r += self.ki(j, k) * e;
            }
            if self.s_rate != 0.0 {
                let i = j * self.a.n + k;
                let d = |a: &[f64], b: &[f64]| b[i] - a[i];
                r += self.s_rate * (d(&self.a.kp, &self.b.kp) * e + d(&self.a.kd, &self.b.kd) * edot + d(&self.a.ki, &self.b.ki) * integral_m_s[k]);
            }
        }
        r
    }
}

/// The distance error e = L_d − L to the winch at `w` and its first two
/// time derivatives ė = L̇_d − L̇, ë = L̈_d − L̈, for the payload at `now` =
/// (p, v, a) and the desired point at `target` = (p_d, v_d, a_d).
#[inline]
pub fn error_and_rates(w: &Vector3<f64>, now: [&Vector3<f64>; 3], target: [&Vector3<f64>; 3]) -> (f64, f64, f64) {
    let (l, ldot, lddot) = distance_rates(w, now[0], now[1], now[2]);
    let (l_d, ldot_d, lddot_d) = distance_rates(w, target[0], target[1], target[2]);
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
    fn the_schedule_follows_a_moving_zenith() {
        let (a, b) = (MatrixGains::diagonal(3, 1.0, 2.0, 3.0), MatrixGains::diagonal(3, 3.0, 6.0, 9.0));
        let s = GainSchedule { zenith_deg: vec![10.0, 20.0], gains: vec![a.clone(), b.clone()] };
        assert!(s.is_valid());
        // A slew from 10° at 0.5 deg/s, referenced at t = 2 s: 15° at t = 12 s.
        let p = Pointing { zenith_deg: 10.0, azimuth_deg: 0.0, zenith_rate_deg_s: 0.5, azimuth_rate_deg_s: 0.0, t_s: 2.0, radius_m: 500.0 };
        let g = s.now(&p, 12.0);
        assert_eq!((g.kp(0, 0), g.ki(1, 1), g.kd(2, 2), g.kp(0, 1)), (2.0, 4.0, 6.0, 0.0));
        assert_eq!(g.s_rate, 0.05);
        assert_eq!(s.at(15.0), MatrixGains::diagonal(3, 2.0, 4.0, 6.0));
        // Held at the end nodes outside the table, and not moving there.
        assert_eq!((s.at(0.0), s.at(25.0)), (a, b));
        assert_eq!(s.now(&p, 100.0).s_rate, 0.0);
        assert!(!GainSchedule { zenith_deg: vec![20.0, 10.0], gains: vec![MatrixGains::diagonal(3, 1.0, 1.0, 1.0); 2] }.is_valid());
    }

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
