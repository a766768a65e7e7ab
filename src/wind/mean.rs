//! Mean wind: U = U_g (h/h_g)^α below the gradient height, U_g above it.

use crate::fastmath::{self, Arith};
use crate::params::Wind;

/// Mean wind speed at height `h` [m] for a gradient speed `speed_m_s` (paper eq. 13).
/// Zero at and below the ground.
#[inline]
pub fn speed_at(wind: &Wind, speed_m_s: f64, h: f64) -> f64 {
    if h <= 0.0 || speed_m_s == 0.0 {
        0.0
    } else if h >= wind.gradient_height_m {
        speed_m_s
    } else {
        speed_m_s * (h / wind.gradient_height_m).powf(wind.exponent)
    }
}

/// [`speed_at`] for every height in `h`, into `out`, with a polynomial power
/// (a few ulp) so the loop vectorises; the rounding of `A`, inlined into its caller.
#[inline(always)]
pub fn speeds_with<A: Arith>(wind: &Wind, speed_m_s: f64, h: &[f64], out: &mut [f64]) {
    let (hg, alpha) = (wind.gradient_height_m, wind.exponent);
    let out = &mut out[..h.len()];
    for (o, &hi) in out.iter_mut().zip(h) {
        let below = speed_m_s * fastmath::pow::<A>(hi / hg, alpha);
        *o = if hi <= 0.0 || speed_m_s == 0.0 { 0.0 } else if hi >= hg { speed_m_s } else { below };
    }
}

/// Unit vector (x, y) along which the wind blows (toward azimuth `direction_deg`).
pub fn direction(wind: &Wind) -> [f64; 2] {
    let d = wind.direction_deg.to_radians();
    [d.cos(), d.sin()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn power_law_profile() {
        let w = Wind::default();
        assert_eq!(speed_at(&w, 10.0, 500.0), 10.0);
        assert_eq!(speed_at(&w, 10.0, 700.0), 10.0);
        assert!((speed_at(&w, 10.0, 250.0) - 10.0 * 0.5f64.powf(0.19)).abs() < 1e-12);
        assert_eq!(speed_at(&w, 10.0, 0.0), 0.0);
        assert_eq!(speed_at(&w, 10.0, -1.0), 0.0);
    }
}
