//! Cable loading functions f_p(η), f_q(η) (Driscoll & Nahon's synthesis, paper eq. 9).
//!
//! η is the angle between the element and the relative flow, folded into [0, π/2].
//! The `_with` forms take the rounding of [`Arith`] (fused in the FMA builds
//! of the right-hand side: half the latency); with [`Plain`] they are the
//! plain forms bit for bit.

use crate::fastmath::{Arith, Plain};

/// Normal loading function from cos η and sin η (both ≥ 0):
/// f_p = 0.5 − 0.1 cos η + 0.1 sin η − 0.4 cos 2η − 0.011 sin 2η.
#[inline]
pub fn normal_from_cos_sin(c: f64, s: f64) -> f64 {
    normal_from_cos_sin_with::<Plain>(c, s)
}

/// [`normal_from_cos_sin`] in the rounding of `A`.
#[inline(always)]
pub fn normal_from_cos_sin_with<A: Arith>(c: f64, s: f64) -> f64 {
    let cos2 = A::fma(c, c, -(s * s));
    let sin2 = 2.0 * s * c;
    A::fma(-0.011, sin2, A::fma(-0.4, cos2, A::fma(0.1, s, A::fma(-0.1, c, 0.5))))
}

/// Normal loading function f_p(η), η in radians.
pub fn normal(eta: f64) -> f64 {
    normal_from_cos_sin(eta.cos(), eta.sin())
}

/// Tangential loading function
/// f_q = 0.01 (2.008 − 0.3858 η + 1.9159 η² − 4.16147 η³ + 3.5064 η⁴ − 1.187299 η⁵),
/// clamped at 0: the fit dips to −6.8e-5 past η ≈ 89.94°, where a tangential
/// drag against the tangential flow would be unphysical.
#[inline]
pub fn tangential(eta: f64) -> f64 {
    tangential_with::<Plain>(eta)
}

/// [`tangential`] in the rounding of `A` (Horner's scheme).
#[inline(always)]
pub fn tangential_with<A: Arith>(eta: f64) -> f64 {
    let p = A::fma(A::fma(A::fma(A::fma(A::fma(-1.187299, eta, 3.5064), eta, -4.16147), eta, 1.9159), eta, -0.3858), eta, 2.008);
    (0.01 * p).max(0.0)
}

/// Folds an angle between a line and a flow into [0, π/2] (a line has no sense).
pub fn fold(eta: f64) -> f64 {
    let e = eta.rem_euclid(std::f64::consts::PI);
    if e > std::f64::consts::FRAC_PI_2 { std::f64::consts::PI - e } else { e }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};

    #[test]
    fn hand_values() {
        // f_p(0) = 0.5 − 0.1 − 0.4 = 0: no normal drag along the flow.
        assert!(normal(0.0).abs() < 1e-15);
        // f_p(π/4) = 0.5 − 0.1·√½ + 0.1·√½ − 0 − 0.011 = 0.489.
        assert!((normal(FRAC_PI_4) - 0.489).abs() < 1e-12);
        // f_p(π/2) = 0.5 + 0.1 + 0.4 = 1: full normal drag across the flow.
        assert!((normal(FRAC_PI_2) - 1.0).abs() < 1e-12);
        assert!((tangential(0.0) - 0.02008).abs() < 1e-15);
        // Term by term: 0.01·(2.008 − 0.303007 + 1.181823 − 2.016120 + 1.334200
        // − 0.354821) = 0.0185008 at π/4, and 0.01·(2.008 − 0.606013 + 4.727294
        // − 16.128961 + 21.347202 − 11.354277) = −6.755e-5 at π/2, clamped to 0.
        assert!((tangential(FRAC_PI_4) - 0.0185008).abs() < 1e-7, "{}", tangential(FRAC_PI_4));
        assert_eq!(tangential(FRAC_PI_2), 0.0);
        assert!(tangential(1.5) > 0.0);
    }

    #[test]
    fn fold_maps_into_quarter_turn() {
        assert!((fold(3.0 * FRAC_PI_4) - FRAC_PI_4).abs() < 1e-12);
        assert!((fold(-FRAC_PI_4) - FRAC_PI_4).abs() < 1e-12);
        assert!((fold(FRAC_PI_2) - FRAC_PI_2).abs() < 1e-12);
    }
}
