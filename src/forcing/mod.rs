//! What acts on the model, passed to the right-hand side per call: the wind
//! and its clock, the winch payouts and the controller, and the gusts' one
//! owner ([`gusts::Gusts`]). Nothing here is set into the model beforehand.

pub mod gusts;
pub mod pointing;
pub mod winch;

use crate::params::{Controller, Wind};
use nalgebra::Vector3;

pub use gusts::Gusts;
pub use pointing::{FeedForward, Pointing};

/// The wind's clock over one step: whether it blows, and how far the
/// gradient wind has run ∫ U_g dt [m] by time `run_t_s` (the run at other
/// times within the step is linear in t).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WindClock {
    /// Whether the wind has switched on (a step never straddles the onset).
    pub active: bool,
    /// The gradient wind's run since the onset [m] at `run_t_s`.
    pub run_m: f64,
    /// Time at which `run_m` holds [s].
    pub run_t_s: f64,
}

/// The forcing of one call of the right-hand side.
#[derive(Debug, Clone, Copy)]
pub struct Forcing<'a> {
    /// Mean wind (tunable).
    pub wind: &'a Wind,
    /// Winch PID gains and switch (tunable).
    pub controller: &'a Controller,
    /// Winch payout inputs [m], one per winch, at time `payout_t_s`.
    pub payout_m: &'a [f64],
    /// Their rates [m/s] (fmi2SetRealInputDerivatives): each payout is the
    /// ramp `payout_m + payout_rate_m_s (t − payout_t_s)` (zero: a hold).
    pub payout_rate_m_s: &'a [f64],
    /// Time at which `payout_m` holds [s].
    pub payout_t_s: f64,
    /// The wind's clock.
    pub clock: WindClock,
    /// The pointing inputs (the desired point p_d(t)).
    pub pointing: &'a Pointing,
    /// p_d at `pointing.t_s` [m] (made once per step: while the pointing is
    /// held no trigonometry runs per evaluation).
    pub desired_m: Vector3<f64>,
    /// Feed-forward tether lengths (used when `controller.feed_forward`).
    pub feed_forward: &'a FeedForward,
    /// The law's jumps at input changes, ramped out (with the winch limits).
    pub catch_up: &'a winch::CatchUp,
}

impl Forcing<'_> {
    /// The desired point p_d(t) and its rate [m, m/s].
    #[inline]
    pub fn desired_at(&self, t: f64) -> (Vector3<f64>, Vector3<f64>) {
        if self.pointing.is_held() { (self.desired_m, Vector3::zeros()) } else { self.pointing.desired_at(t) }
    }

    /// Winch `j`'s payout at time `t` [m].
    #[inline]
    pub fn payout_at(&self, j: usize, t: f64) -> f64 {
        winch::ramp(self.payout_m[j], self.payout_rate_m_s[j], self.payout_t_s, t)
    }

    /// Gradient wind speed in effect [m/s]: zero until the wind is active.
    #[inline]
    pub fn gradient_speed(&self) -> f64 {
        if self.clock.active { self.wind.speed_m_s } else { 0.0 }
    }

    /// The gradient wind's run ∫ U_g dt since the onset at time `t` [m].
    #[inline]
    pub fn wind_run_at(&self, t: f64) -> f64 {
        self.clock.run_m + self.gradient_speed() * (t - self.clock.run_t_s)
    }

    /// d(U/U_g)/dh of the power law at height `h` where U/U_g = `r` [1/m]:
    /// how fast the frozen field's travel shears with height (zero above the
    /// gradient height; near the ground as at 1 m).
    #[inline]
    pub fn travel_shear(&self, h: f64, r: f64) -> f64 {
        if h < self.wind.gradient_height_m { self.wind.exponent * r / h.max(1.0) } else { 0.0 }
    }
}
