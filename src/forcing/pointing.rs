//! Where the receiver should be: the pointing inputs (desired zenith and
//! azimuth, each a ramp in time like the payouts) and the feed-forward tether
//! lengths that hold the payload there in still air.
//!
//! p_d = R [cos az sin za, sin az sin za, cos za]; its rate follows the
//! angles' rates. The feed-forward lengths are solved by the simulator at the
//! ends of each advance (inverse statics, [`crate::statics`]) and run
//! linearly between them, so they never jump when a pointing input does.

use crate::params::limits;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Fastest pointing rate an input may ask for [deg/s]: ten times a
/// 60° slew in ten seconds, far beyond any winch, but finite.
pub const MAX_RATE_DEG_S: f64 = 60.0;

/// The pointing inputs as ramps: angle + rate (t − t_s).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Pointing {
    /// Desired zenith angle at `t_s` [deg].
    pub zenith_deg: f64,
    /// Desired azimuth at `t_s` [deg].
    pub azimuth_deg: f64,
    /// Rate of the zenith angle [deg/s] (zero: held).
    pub zenith_rate_deg_s: f64,
    /// Rate of the azimuth [deg/s] (zero: held).
    pub azimuth_rate_deg_s: f64,
    /// Time at which the angles hold [s].
    pub t_s: f64,
    /// Hemisphere radius R [m].
    pub radius_m: f64,
}

/// Desired point R [cos az sin za, sin az sin za, cos za] at zenith `za_deg`, azimuth `az_deg` [m].
#[inline]
pub fn desired_point(radius_m: f64, za_deg: f64, az_deg: f64) -> Vector3<f64> {
    let (za, az) = (za_deg.to_radians(), az_deg.to_radians());
    Vector3::new(radius_m * az.cos() * za.sin(), radius_m * az.sin() * za.sin(), radius_m * za.cos())
}

impl Pointing {
    /// A held pointing at `zenith_deg`, `azimuth_deg` on a hemisphere of radius `radius_m`.
    pub fn hold(radius_m: f64, zenith_deg: f64, azimuth_deg: f64) -> Self {
        Self { zenith_deg, azimuth_deg, zenith_rate_deg_s: 0.0, azimuth_rate_deg_s: 0.0, t_s: 0.0, radius_m }
    }

    /// Whether both angles are held (no rate).
    #[inline]
    pub fn is_held(&self) -> bool {
        self.zenith_rate_deg_s == 0.0 && self.azimuth_rate_deg_s == 0.0
    }

    /// (zenith, azimuth) at time `t` [deg].
    #[inline]
    pub fn angles_at(&self, t: f64) -> [f64; 2] {
        if self.is_held() {
            return [self.zenith_deg, self.azimuth_deg];
        }
        let dt = t - self.t_s;
        [self.zenith_deg + self.zenith_rate_deg_s * dt, self.azimuth_deg + self.azimuth_rate_deg_s * dt]
    }

    /// Desired point p_d(t) and its rate ṗ_d(t) [m, m/s] (two sine-cosine
    /// pairs per call while moving: it runs at every evaluation then).
    #[inline]
    pub fn desired_at(&self, t: f64) -> (Vector3<f64>, Vector3<f64>) {
        let [za, az] = self.angles_at(t);
        if self.is_held() {
            return (desired_point(self.radius_m, za, az), Vector3::zeros());
        }
        let ((sz, cz), (sa, ca)) = (za.to_radians().sin_cos(), az.to_radians().sin_cos());
        let r = self.radius_m;
        let p = Vector3::new(r * ca * sz, r * sa * sz, r * cz);
        let (dz, da) = (self.zenith_rate_deg_s.to_radians(), self.azimuth_rate_deg_s.to_radians());
        let v = Vector3::new(r * (ca * cz * dz - sa * sz * da), r * (sa * cz * dz + ca * sz * da), -r * sz * dz);
        (p, v)
    }

    /// Desired point's acceleration p̈_d(t) [m/s²] (the angles' rates held:
    /// the ramps' centripetal and Coriolis terms).
    #[inline]
    pub fn desired_acceleration_at(&self, t: f64) -> Vector3<f64> {
        if self.is_held() {
            return Vector3::zeros();
        }
        let [za, az] = self.angles_at(t);
        let ((sz, cz), (sa, ca)) = (za.to_radians().sin_cos(), az.to_radians().sin_cos());
        let (dz, da) = (self.zenith_rate_deg_s.to_radians(), self.azimuth_rate_deg_s.to_radians());
        let (r, sq) = (self.radius_m, dz * dz + da * da);
        Vector3::new(r * (-ca * sz * sq - 2.0 * sa * cz * dz * da), r * (-sa * sz * sq + 2.0 * ca * cz * dz * da), -r * cz * dz * dz)
    }

    /// Moves the reference time to `t`, keeping both ramps.
    pub fn fold(&mut self, t: f64) {
        if t != self.t_s {
            [self.zenith_deg, self.azimuth_deg] = self.angles_at(t);
            self.t_s = t;
        }
    }
}

/// Checks a desired zenith angle [deg] for an antenna whose winches stand on
/// a circle of `winch_radius_m` about a hemisphere of `radius_m`: finite, in
/// [0, 90), and with the payload inside the winch circle.
pub fn check_zenith(zenith_deg: f64, radius_m: f64, winch_radius_m: f64) -> Result<(), String> {
    if !(zenith_deg.is_finite() && (0.0..90.0).contains(&zenith_deg)) {
        return Err(format!("pointing.zenith must be finite and in [0, 90) deg, got {zenith_deg}"));
    }
    if winch_radius_m <= radius_m * zenith_deg.to_radians().sin() {
        return Err(format!("pointing.zenith = {zenith_deg} deg would put the payload outside the winch circle"));
    }
    Ok(())
}

/// Checks a desired azimuth [deg]: finite, within ±360.
pub fn check_azimuth(azimuth_deg: f64) -> Result<(), String> {
    let (lo, hi) = limits::ANGLE_DEG;
    if !(azimuth_deg.is_finite() && (lo..=hi).contains(&azimuth_deg)) {
        return Err(format!("pointing.azimuth must be finite and within [{lo}, {hi}] deg, got {azimuth_deg}"));
    }
    Ok(())
}

/// Checks a pointing rate [deg/s] of input `name`.
pub fn check_rate(name: &str, rate_deg_s: f64) -> Result<(), String> {
    if !(rate_deg_s.is_finite() && rate_deg_s.abs() <= MAX_RATE_DEG_S) {
        return Err(format!("{name}'s rate must be finite and within ±{MAX_RATE_DEG_S} deg/s, got {rate_deg_s}"));
    }
    Ok(())
}

/// The feed-forward tether lengths: linear in time from `from_m` at
/// `from_t_s` to `to_m` at `to_t_s` (the inverse statics at the pointing of
/// each end), one per winch [m].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FeedForward {
    /// Lengths at `from_t_s` [m].
    pub from_m: Vec<f64>,
    /// Lengths at `to_t_s` [m].
    pub to_m: Vec<f64>,
    /// Start of the interval [s].
    pub from_t_s: f64,
    /// End of the interval [s].
    pub to_t_s: f64,
    /// (zenith, azimuth) at which `to_m` was solved [deg] (a cache key).
    pub solved_at_deg: [f64; 2],
}

impl FeedForward {
    /// Lengths `length_m` held from time 0, solved at `angles_deg`.
    pub fn hold(length_m: Vec<f64>, angles_deg: [f64; 2]) -> Self {
        Self { from_m: length_m.clone(), to_m: length_m, from_t_s: 0.0, to_t_s: 0.0, solved_at_deg: angles_deg }
    }

    /// Winch `j`'s feed-forward length at time `t` [m] (the end values
    /// outside the interval).
    #[inline]
    pub fn length_at(&self, j: usize, t: f64) -> f64 {
        let (a, b) = (self.from_m[j], self.to_m[j]);
        let span = self.to_t_s - self.from_t_s;
        if a == b || span <= 0.0 || t >= self.to_t_s {
            b
        } else if t <= self.from_t_s {
            a
        } else {
            a + (b - a) * ((t - self.from_t_s) / span)
        }
    }

    /// Its rate for winch `j` at time `t` [m/s]: the slope inside the
    /// interval, zero outside it.
    #[inline]
    pub fn rate_at(&self, j: usize, t: f64) -> f64 {
        let span = self.to_t_s - self.from_t_s;
        if span > 0.0 && t >= self.from_t_s && t < self.to_t_s { (self.to_m[j] - self.from_m[j]) / span } else { 0.0 }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rate_of_the_desired_point_is_its_time_derivative() {
        let p = Pointing { zenith_deg: 30.0, azimuth_deg: 40.0, zenith_rate_deg_s: 0.3, azimuth_rate_deg_s: -0.7, t_s: 2.0, radius_m: 500.0 };
        let (h, t) = (1e-4, 3.0);
        let (_, v) = p.desired_at(t);
        let fd = (p.desired_at(t + h).0 - p.desired_at(t - h).0) / (2.0 * h);
        assert!((v - fd).norm() < 1e-6, "{v} vs {fd}");
        let a = p.desired_acceleration_at(t);
        let fd = (p.desired_at(t + h).1 - p.desired_at(t - h).1) / (2.0 * h);
        assert!((a - fd).norm() < 1e-6 && a.norm() > 1e-3, "{a} vs {fd}");
        assert!((p.desired_at(t).0.norm() - 500.0).abs() < 1e-9);
        let mut q = p;
        q.fold(5.0);
        assert!((q.desired_at(7.0).0 - p.desired_at(7.0).0).norm() < 1e-9);
    }
}
