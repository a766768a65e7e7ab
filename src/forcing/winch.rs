//! The winches' length law: each winch-driven cable's unstretched length from
//! its payout input and, when on, the paper's PID on the payload-to-winch
//! distance with the stabilising sign (notes, "Winch control law"):
//! l_u = l_u0 + payout + k_p (L_d − L) + k_d (L̇_d − L̇) + k_i ∫ (L_d − L) dt.
//! A payload too far from winch j (L > L_d) shortens tether j.

use super::Forcing;
use crate::control;
use crate::model::Model;

/// Writes every winch-driven cable's length into `length_m` (one per cable)
/// for state `y`, and, when given, the integrals' rates (the distance errors,
/// or zero with the controller off).
#[inline]
pub fn cable_lengths(model: &Model, forcing: &Forcing, y: &[f64], length_m: &mut [f64], mut integral_rate: Option<&mut [f64]>) {
    let layout = &model.layout;
    let m = model.measured_node;
    let (p, v) = (layout.position(y, m), layout.velocity(y, m));
    let integrals = &y[layout.integral_run()];
    let gains = forcing.controller;
    for (j, ((w, &payout), &integral)) in model.winches.iter().zip(forcing.payout_m).zip(integrals).enumerate() {
        let (l, ldot) = control::distance_and_rate(&w.position, &p, &v);
        let e = w.desired_distance_m - l;
        let mut length = w.base_length_m + payout;
        if gains.enabled {
            length += control::correction_m(gains, e, -ldot, integral);
        }
        length_m[w.cable] = length.max(model.min_length_fraction * w.base_length_m);
        if let Some(r) = integral_rate.as_deref_mut() {
            r[j] = if gains.enabled { e } else { 0.0 };
        }
    }
}
