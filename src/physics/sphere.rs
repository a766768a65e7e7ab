//! Spheres lumped at a node (payload and aerostat): drag with a Reynolds-dependent
//! C_d (paper eq. 11), buoyancy, gravity, added mass.

use nalgebra::Vector3;

/// Sphere drag coefficient C_d(Re): 0.4 in the subcritical regime, 0.15 past the
/// drag crisis, joined smoothly and monotonically by a logistic fit in log Re
/// centred at Re_c = 2.83e5 (the geometric mean of the 2e5..4e5 crisis range):
/// C_d = 0.15 + 0.25 / (1 + (Re/Re_c)^12).
pub fn drag_coefficient(reynolds: f64) -> f64 {
    const RE_CRISIS: f64 = 2.83e5;
    let r = (reynolds.abs() / RE_CRISIS).powi(12);
    0.15 + 0.25 / (1.0 + r)
}

/// Drag force on a sphere [N], along the air's velocity relative to the sphere:
/// D = ½ ρ C_d(Re) (π d²/4) |v| v, Re = ρ |v| d / μ.
#[inline]
pub fn drag_force(relative_air_velocity: &Vector3<f64>, diameter_m: f64, air_density: f64, air_viscosity: f64) -> Vector3<f64> {
    let speed = relative_air_velocity.norm();
    if speed == 0.0 || air_density == 0.0 {
        return Vector3::zeros();
    }
    let re = air_density * speed * diameter_m / air_viscosity;
    let area = std::f64::consts::PI * diameter_m * diameter_m / 4.0;
    relative_air_velocity * (0.5 * air_density * drag_coefficient(re) * area * speed)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plateaus_and_crisis() {
        assert!((drag_coefficient(1e3) - 0.4).abs() < 1e-6);
        assert!((drag_coefficient(1e4) - 0.4).abs() < 1e-6);
        assert!((drag_coefficient(1e7) - 0.15).abs() < 1e-6);
        // "0.4 below about 2e5, 0.15 above about 4e5".
        assert!(drag_coefficient(2e5) > 0.39);
        assert!(drag_coefficient(4e5) < 0.16);
        let mut last = drag_coefficient(1e4);
        let mut re = 1e4;
        while re < 1e7 {
            re *= 1.01;
            let cd = drag_coefficient(re);
            assert!(cd <= last, "C_d rises at Re = {re}");
            assert!((0.15..=0.4).contains(&cd));
            last = cd;
        }
    }

    #[test]
    fn drag_points_along_relative_flow_and_scales_with_square_speed() {
        let v = Vector3::new(3.0, -4.0, 0.0); // 5 m/s
        let d = drag_force(&v, 19.7, 1.225, 1.8e-5); // Re ≈ 6.7e6: C_d = 0.15
        let expect = 0.5 * 1.225 * 0.15 * std::f64::consts::PI * 19.7f64.powi(2) / 4.0 * 25.0;
        assert!((d.norm() - expect).abs() < 1e-3 * expect);
        assert!((d.normalize() - v.normalize()).norm() < 1e-12);
        assert_eq!(drag_force(&Vector3::zeros(), 6.0, 1.225, 1.8e-5), Vector3::zeros());
    }
}
