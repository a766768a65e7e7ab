//! The winch controller: the paper's independent PID loop per winch on the
//! payload-to-winch distance, with the stabilising sign (notes, "Winch control
//! law"): l_u = l_u0 + k_p (L_d − L) + k_d (L̇_d − L̇) + k_i ∫ (L_d − L) dt.
//! A payload too far from winch j (L > L_d) shortens tether j.

use crate::params::Controller;
use nalgebra::Vector3;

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
