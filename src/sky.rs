//! Sky tracks: a source's hour angle to the receiver's desired zenith and
//! azimuth, with the standard formulas of spherical astronomy. In the local
//! east-north-up frame a source at declination δ and hour angle H seen from
//! latitude φ lies along
//!   E = −cos δ sin H,  N = sin δ cos φ − cos δ cos H sin φ,  U = sin δ sin φ + cos δ cos H cos φ;
//! its zenith angle is acos U and its azimuth from north (toward east)
//! atan2(E, N). The receiver is put at the point of the focal hemisphere in
//! the source's direction (the pointing's zenith and azimuth are the source's).
//!
//! The model's azimuth is measured counter-clockwise from +X (winch 1) seen
//! from above; winch 1 stands at compass bearing β, so a bearing A is the
//! model azimuth β − A.

/// Earth's rotation rate relative to the stars [deg/s] (360° per sidereal day of 86 164.0905 s).
pub const SIDEREAL_RATE_DEG_S: f64 = 360.0 / 86_164.090_5;

/// The DRAO site of the LAR studies [deg north].
pub const DRAO_LATITUDE_DEG: f64 = 49.32;

/// A source seen from a site, and how the antenna stands there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Site {
    /// Site latitude φ [deg north].
    pub latitude_deg: f64,
    /// Compass bearing of winch 1 from north, toward east [deg].
    pub winch1_bearing_deg: f64,
}

impl Default for Site {
    fn default() -> Self {
        Self { latitude_deg: DRAO_LATITUDE_DEG, winch1_bearing_deg: 0.0 }
    }
}

/// (zenith angle, azimuth from north toward east) of a source at declination
/// `dec_deg` and hour angle `hour_angle_deg`, seen from latitude `lat_deg` [deg].
pub fn horizontal(lat_deg: f64, dec_deg: f64, hour_angle_deg: f64) -> (f64, f64) {
    let (phi, dec, h) = (lat_deg.to_radians(), dec_deg.to_radians(), hour_angle_deg.to_radians());
    let e = -dec.cos() * h.sin();
    let n = dec.sin() * phi.cos() - dec.cos() * h.cos() * phi.sin();
    let u = dec.sin() * phi.sin() + dec.cos() * h.cos() * phi.cos();
    (u.clamp(-1.0, 1.0).acos().to_degrees(), e.atan2(n).to_degrees())
}

/// Wraps an angle into (−180, 180] [deg].
pub fn wrap_deg(a: f64) -> f64 {
    let w = (a + 180.0).rem_euclid(360.0) - 180.0;
    if w == -180.0 { 180.0 } else { w }
}

impl Site {
    /// The model's desired (zenith, azimuth) [deg] for a source at
    /// declination `dec_deg` and hour angle `hour_angle_deg`.
    pub fn pointing(&self, dec_deg: f64, hour_angle_deg: f64) -> [f64; 2] {
        let (za, bearing) = horizontal(self.latitude_deg, dec_deg, hour_angle_deg);
        [za, wrap_deg(self.winch1_bearing_deg - bearing)]
    }

    /// The pointing and its rate [deg, deg/s] at hour angle `hour_angle_deg`
    /// as the sky turns (H grows at the sidereal rate); the rate by central
    /// differences over 1 s, the azimuth's unwrapped.
    pub fn pointing_and_rate(&self, dec_deg: f64, hour_angle_deg: f64) -> ([f64; 2], [f64; 2]) {
        let dh = SIDEREAL_RATE_DEG_S;
        let (a, b) = (self.pointing(dec_deg, hour_angle_deg - dh), self.pointing(dec_deg, hour_angle_deg + dh));
        let rate = [(b[0] - a[0]) / 2.0, wrap_deg(b[1] - a[1]) / 2.0];
        (self.pointing(dec_deg, hour_angle_deg), rate)
    }

    /// The hour angle [deg] at which a source at `dec_deg` reaches zenith
    /// angle `zenith_deg` (its transit is at 0; `None` if it never rises that
    /// high, `Some(180)` if it never sets that low).
    pub fn hour_angle_at_zenith(&self, dec_deg: f64, zenith_deg: f64) -> Option<f64> {
        let (phi, dec) = (self.latitude_deg.to_radians(), dec_deg.to_radians());
        let c = (zenith_deg.to_radians().cos() - phi.sin() * dec.sin()) / (phi.cos() * dec.cos());
        if c > 1.0 {
            None
        } else if c < -1.0 {
            Some(180.0)
        } else {
            Some(c.acos().to_degrees())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn transit_and_pole_are_where_spherical_astronomy_puts_them() {
        // At transit a source is due south (for δ < φ) at zenith φ − δ.
        let (za, az) = horizontal(49.32, 30.0, 0.0);
        assert!((za - 19.32).abs() < 1e-9 && (az.abs() - 180.0).abs() < 1e-9, "{za} {az}");
        // North of the zenith it transits due north.
        let (za, az) = horizontal(49.32, 70.0, 0.0);
        assert!((za - 20.68).abs() < 1e-9 && az.abs() < 1e-9, "{za} {az}");
        // The pole stays at zenith 90 − φ, due north.
        let (za, az) = horizontal(49.32, 90.0, 77.0);
        assert!((za - 40.68).abs() < 1e-9 && az.abs() < 1e-6, "{za} {az}");
        // East before transit (H < 0): a bearing between 0 and 180.
        let (_, az) = horizontal(49.32, 30.0, -20.0);
        assert!(az > 0.0 && az < 180.0, "{az}");
        let s = Site::default();
        let h = s.hour_angle_at_zenith(30.0, 60.0).unwrap();
        assert!((horizontal(49.32, 30.0, h).0 - 60.0).abs() < 1e-9);
        // Winch 1 due north: a source due north lies along +X, due west along +Y.
        let site = Site { latitude_deg: 49.32, winch1_bearing_deg: 0.0 };
        assert!(site.pointing(70.0, 0.0)[1].abs() < 1e-9);
        assert!((wrap_deg(0.0 - 270.0) - 90.0).abs() < 1e-12);
    }
}

/// A path of the desired point in time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Track {
    /// A source followed across the sky: hour angle `start_hour_angle_deg` at
    /// t = 0, growing at the sidereal rate, reached along a half cosine over
    /// `lead_in_s` (zero: at once; the receiver then starts moving abruptly).
    Source {
        /// Where the antenna stands.
        site: Site,
        /// The source's declination [deg].
        dec_deg: f64,
        /// Its hour angle at t = 0 [deg].
        start_hour_angle_deg: f64,
        /// Time over which the rate rises from zero to the sidereal [s].
        lead_in_s: f64,
    },
    /// A slew at a fixed azimuth, zenith from `from_zenith_deg` to
    /// `to_zenith_deg` over `duration_s` along a half cosine (the rate rises
    /// from zero and falls back to it; peak rate π/2 times the mean).
    Slew {
        /// Model azimuth [deg].
        azimuth_deg: f64,
        /// Zenith at t = 0 [deg].
        from_zenith_deg: f64,
        /// Zenith from `duration_s` on [deg].
        to_zenith_deg: f64,
        /// Length of the slew [s].
        duration_s: f64,
    },
}

impl Track {
    /// The desired (zenith, azimuth) and their rates at time `t` [deg, deg/s].
    pub fn pointing_and_rate(&self, t: f64) -> ([f64; 2], [f64; 2]) {
        match *self {
            Track::Source { site, dec_deg, start_hour_angle_deg, lead_in_s } => {
                // Sidereal time run since t = 0: ∫ s(t) dt with s rising as (1 − cos(π t / T)) / 2.
                let (run, share) = if t >= lead_in_s {
                    (t - 0.5 * lead_in_s, 1.0)
                } else {
                    let x = std::f64::consts::PI * t / lead_in_s;
                    (0.5 * t - 0.5 * lead_in_s / std::f64::consts::PI * x.sin(), 0.5 * (1.0 - x.cos()))
                };
                let (angles, [zr, ar]) = site.pointing_and_rate(dec_deg, start_hour_angle_deg + SIDEREAL_RATE_DEG_S * run);
                (angles, [zr * share, ar * share])
            }
            Track::Slew { azimuth_deg, from_zenith_deg, to_zenith_deg, duration_s } => {
                let tau = (t / duration_s).clamp(0.0, 1.0);
                let span = to_zenith_deg - from_zenith_deg;
                let za = from_zenith_deg + span * 0.5 * (1.0 - (std::f64::consts::PI * tau).cos());
                let rate = if (0.0..duration_s).contains(&t) { span * std::f64::consts::PI / (2.0 * duration_s) * (std::f64::consts::PI * tau).sin() } else { 0.0 };
                ([za, azimuth_deg], [rate, 0.0])
            }
        }
    }

    /// Params with the initial pointing set to the track's at t = 0.
    pub fn initial_params(&self, mut p: crate::Params) -> crate::Params {
        let ([za, az], _) = self.pointing_and_rate(0.0);
        (p.geometry.zenith_deg, p.geometry.azimuth_deg) = (za, az);
        p
    }
}

/// Runs `sim` along `track` to `t_end` [s] in communication steps of
/// `comm_s`: at each one the pointing inputs are set to the track's angles
/// and rates there (ramps inside the step, as an FMU importer with input
/// derivatives does), then `each` sees the simulator.
pub fn follow(sim: &mut crate::Simulator, track: &Track, comm_s: f64, t_end: f64, mut each: impl FnMut(&mut crate::Simulator)) -> Result<(), String> {
    let mut k = 0u64;
    loop {
        let t = sim.time();
        let (angles, rates) = track.pointing_and_rate(t);
        sim.set_pointing(angles, rates)?;
        each(sim);
        if t >= t_end - 1e-9 {
            return Ok(());
        }
        k += 1;
        sim.advance_to((k as f64 * comm_s).min(t_end)).map_err(|e| e.to_string())?;
    }
}
