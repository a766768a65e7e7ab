//! The winches' length law: each winch-driven cable's unstretched length from
//! its payout input and, when on, the paper's PID on the payload-to-winch
//! distance with the stabilising sign (notes, "Winch control law"):
//! l_u = l_ff + payout + k_p (L_d − L) + k_d (L̇_d − L̇) + k_i ∫ (L_d − L) dt,
//! L_d = |p_d(t) − w| and L̇_d its rate for the moving desired point, l_ff the
//! feed-forward length (or the initial l_u0 with the feed-forward off).
//! A payload too far from winch j (L > L_d) shortens tether j.

use super::Forcing;
use crate::control;
use crate::model::Model;

/// A payout input `payout_m` set at `t_ref_s` with rate `rate_m_s`, at time `t` [m].
#[inline]
pub fn ramp(payout_m: f64, rate_m_s: f64, t_ref_s: f64, t: f64) -> f64 {
    payout_m + rate_m_s * (t - t_ref_s)
}

/// Moves the payout ramps' reference time from `*t_ref_s` to `t`, keeping
/// each ramp: the payouts become their values at `t`. (A new value or rate set
/// at `t` then starts there, and the other winches' ramps go on unbroken.)
pub fn fold_ramps(payout_m: &mut [f64], rate_m_s: &[f64], t_ref_s: &mut f64, t: f64) {
    if t != *t_ref_s {
        for (u, &r) in payout_m.iter_mut().zip(rate_m_s) {
            *u = ramp(*u, r, *t_ref_s, t);
        }
        *t_ref_s = t;
    }
}

/// Writes every winch-driven cable's length into `length_m` (one per cable)
/// for state `y` at time `t`, and, when given, the integrals' rates (the distance errors,
/// or zero with the controller off).
#[inline]
pub fn cable_lengths(model: &Model, forcing: &Forcing, t: f64, y: &[f64], length_m: &mut [f64], mut integral_rate: Option<&mut [f64]>) {
    let layout = &model.layout;
    let m = model.measured_node;
    let (p, v) = (layout.position(y, m), layout.velocity(y, m));
    let integrals = &y[layout.integral_run()];
    let gains = forcing.controller;
    let (p_d, v_d) = forcing.desired_at(t);
    for (j, (w, &integral)) in model.winches.iter().zip(integrals).enumerate() {
        let (l, ldot) = control::distance_and_rate(&w.position, &p, &v);
        let (l_d, ldot_d) = control::distance_and_rate(&w.position, &p_d, &v_d);
        let e = l_d - l;
        let base = if gains.feed_forward { forcing.feed_forward.length_at(j, t) } else { w.base_length_m };
        let mut length = base + forcing.payout_at(j, t);
        if gains.enabled {
            length += control::correction_m(gains, e, ldot_d - ldot, integral);
        }
        length_m[w.cable] = length.max(model.min_length_fraction * w.base_length_m);
        if let Some(r) = integral_rate.as_deref_mut() {
            r[j] = if gains.enabled { e } else { 0.0 };
        }
    }
}
