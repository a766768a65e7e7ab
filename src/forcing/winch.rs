//! The winches' length law: each winch-driven cable's unstretched length from
//! its payout input and, when on, the paper's PID on the payload-to-winch
//! distance with the stabilising sign (notes, "Winch control law"):
//! l_u = l_ff + payout + k_p (L_d − L) + k_d (L̇_d − L̇) + k_i ∫ (L_d − L) dt,
//! L_d = |p_d(t) − w| and L̇_d its rate for the moving desired point, l_ff the
//! feed-forward length (or the initial l_u0 with the feed-forward off).
//! A payload too far from winch j (L > L_d) shortens tether j.
//!
//! With the winch limits on ([`crate::params::WinchDrive`]) each winch has
//! an offset δ (a state): l = l_law + δ. The law's rate, l̇_law = payout rate
//! plus the feed-forward's plus k_p ė + k_d ë + k_i e (ë from the payload's
//! acceleration of the same evaluation and the desired point's) is what the drum must run at; the drum's speed is
//! u = l̇_law − δ/τ_r (making up the offset in τ_r), overridden by a reel-in
//! at −v_max (T_min − T)/T_min while the winch-end tension T is under T_min,
//! and clipped to min(v_max, P_max/T); δ̇ = u − l̇_law. Within the limits δ
//! stays exactly 0 and l is the paper's law bit for bit (a rate limit needs
//! memory of where the drum is: δ is that memory, and nothing else). While
//! a limit holds the drum back from where the law moves it, the integral
//! in the direction it pushes stops (conditional integration: no wind-up).

use super::Forcing;
use crate::control;
use crate::model::Model;
use nalgebra::Vector3;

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

/// The jumps of the winch law's lengths that an input's change would make
/// with the winch limits on (a drum cannot jump), ramped out over the next
/// advance: the law is then its value less ψ_j(t) = Δ_j (t_to − t) / (t_to − t_from),
/// so the drums see a change stepped at a communication point as a ramp
/// across the following step, within their speed and power.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CatchUp {
    /// Per winch the jump Δ still to come [m] (empty or zeros: none).
    pub jump_m: Vec<f64>,
    /// The ramp's start [s] (with `to_t_s` not after it: not yet ramping, ψ = Δ).
    pub from_t_s: f64,
    /// The ramp's end [s].
    pub to_t_s: f64,
}

impl CatchUp {
    /// ψ_j(t) [m].
    #[inline(always)]
    pub fn at(&self, j: usize, t: f64) -> f64 {
        let d = self.jump_m.get(j).copied().unwrap_or(0.0);
        if d == 0.0 || self.to_t_s <= self.from_t_s {
            return d;
        }
        d * ((self.to_t_s - t) / (self.to_t_s - self.from_t_s)).clamp(0.0, 1.0)
    }

    /// −dψ_j/dt [m/s]: what the ramp adds to the law's rate.
    #[inline(always)]
    pub fn rate(&self, j: usize, t: f64) -> f64 {
        let d = self.jump_m.get(j).copied().unwrap_or(0.0);
        // At the ramp's end too: the last stage of the last step is evaluated there.
        if d == 0.0 || self.to_t_s <= self.from_t_s || t > self.to_t_s || t < self.from_t_s { 0.0 } else { d / (self.to_t_s - self.from_t_s) }
    }

    /// Whether a jump is still to come.
    pub fn is_pending(&self) -> bool {
        self.jump_m.iter().any(|&d| d != 0.0)
    }
}

/// Time constant [s] with which a remeshed tether's mesh length follows its
/// length: long against the controller's loop (the 4 s heave) and the
/// tethers' axial modes (above 1.7 Hz), short against a track's payouts.
pub const REMESH_FOLLOW_S: f64 = 5.0;

/// Writes every winch-driven cable's length into `length_m` (one per cable)
/// for state `y` at time `t`, and, when given, the integrals' rates (the distance errors,
/// or zero with the controller off). With offsets in the model (remeshed
/// tethers), `mesh_ratio` gets each one's length over its mesh length L_m,
/// a state that follows the length with a lag of [`REMESH_FOLLOW_S`]: the
/// element at the winch takes up the slow changes (the long payouts of a
/// track), while the fast ones (the controller's corrections) are spread in
/// fixed proportions, as the paper's law acts (at the winch alone a
/// payload-rate feedback drives the tethers' axial modes unstable: the
/// README's "Long payouts").
#[inline(always)]
pub fn cable_lengths(model: &Model, forcing: &Forcing, t: f64, y: &[f64], length_m: &mut [f64], mesh_ratio: &mut [f64], integral_rate: Option<&mut [f64]>) {
    let (p_d, v_d) = forcing.desired_at(t);
    lengths_with(model, forcing, t, y, [&p_d, &v_d], length_m, mesh_ratio, integral_rate, |_, _, _| {});
}

/// A winch's reach to a point: the difference d = p − w, the distance
/// L = |d| and d·v / L (L̇, unguarded at L = 0), as both the length law and
/// its rate take them.
#[derive(Debug, Clone, Copy, Default)]
pub struct Reach {
    d: Vector3<f64>,
    l: f64,
    rate: f64,
}

impl Reach {
    #[inline(always)]
    fn of(w: &Vector3<f64>, p: &Vector3<f64>, v: &Vector3<f64>) -> Self {
        let d = p - w;
        let l = d.norm();
        Self { d, l, rate: d.dot(v) / l }
    }

    /// (L, L̇) as [`control::distance_and_rate`] gives them.
    #[inline(always)]
    fn distance_and_rate(&self) -> (f64, f64) {
        (self.l, if self.l > 0.0 { self.rate } else { 0.0 })
    }

    /// (L, L̇, L̈) as [`control::distance_rates`] gives them, for the point's
    /// velocity `v` and acceleration `a`.
    #[inline(always)]
    fn rates(&self, v: &Vector3<f64>, a: &Vector3<f64>) -> (f64, f64, f64) {
        let ldot = self.rate;
        (self.l, ldot, (self.d.dot(a) + v.norm_squared() - ldot * ldot) / self.l)
    }
}

/// [`cable_lengths`] for the desired point's position and velocity
/// `target`, handing each winch's reach to the payload and to the desired
/// point to `keep` (for [`drive_rates_with`], which then need not make them
/// again).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(crate) fn lengths_with(
    model: &Model,
    forcing: &Forcing,
    t: f64,
    y: &[f64],
    [p_d, v_d]: [&Vector3<f64>; 2],
    length_m: &mut [f64],
    mesh_ratio: &mut [f64],
    mut integral_rate: Option<&mut [f64]>,
    mut keep: impl FnMut(usize, Reach, Reach),
) {
    let offsets = !model.el_offset_m.is_empty();
    let meshes = &y[model.layout.mesh_run()];
    let layout = &model.layout;
    let m = model.measured_node;
    let (p, v) = (layout.position(y, m), layout.velocity(y, m));
    let integrals = &y[layout.integral_run()];
    let gains = forcing.controller;
    let drives = &y[layout.drive_run()];
    for (j, (w, &integral)) in model.winches.iter().zip(integrals).enumerate() {
        let (now, target) = (Reach::of(&w.position, &p, &v), Reach::of(&w.position, p_d, v_d));
        let (l, ldot) = now.distance_and_rate();
        let (l_d, ldot_d) = target.distance_and_rate();
        let e = l_d - l;
        let min = model.min_length_fraction * w.base_length_m;
        let base = if gains.feed_forward { forcing.feed_forward.length_at(j, t) } else { w.base_length_m };
        let mut length = base + forcing.payout_at(j, t);
        if gains.enabled {
            length += match &model.winch_gains {
                None => control::correction_m(gains, e, ldot_d - ldot, integral),
                Some(g) => g.now(forcing.pointing, t).correction_m(j, &model.winches, [&p, &v], [p_d, v_d], integrals),
            };
        }
        if model.drive.is_some() {
            length += drives[j] - forcing.catch_up.at(j, t);
        }
        length_m[w.cable] = length.max(min);
        if offsets {
            mesh_ratio[w.cable] = length_m[w.cable] / meshes[j].max(min);
        }
        if let Some(r) = integral_rate.as_deref_mut() {
            r[j] = if gains.enabled { e } else { 0.0 };
        }
        keep(j, now, target);
    }
}

/// The winches' offset rates δ̇ into `offset_rate` and their drums' line
/// speeds u [m/s] into `speed` (one per winch) for state `y`,
/// with `length_m` the cables' lengths, `winch_tension_n` the tension at each
/// winch's end and `accel` the measured node's acceleration now; an
/// integral's rate in `integral_rate` is zeroed while its drum is held back
/// in the direction the integral pushes. Nothing without the limits.
/// `desired` is the desired point's motion at `t`, `reach(j)` winch j's reach
/// to the payload and to the desired point (as [`lengths_with`] made them for
/// the same state).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(crate) fn drive_rates_with(
    model: &Model,
    forcing: &Forcing,
    desired: &DesiredMotion,
    reach: impl Fn(usize) -> (Reach, Reach),
    t: f64,
    y: &[f64],
    length_m: &[f64],
    winch_tension_n: impl Fn(usize) -> f64,
    accel: [f64; 3],
    speed: &mut [f64],
    offset_rate: &mut [f64],
    integral_rate: &mut [f64],
) {
    let Some(d) = &model.drive else { return };
    if let (true, Some(g)) = (forcing.controller.enabled, &model.winch_gains) {
        return matrix_drive_rates(model, forcing, g, d, t, y, length_m, winch_tension_n, accel, speed, offset_rate, integral_rate);
    }
    let layout = &model.layout;
    let v = layout.velocity(y, model.measured_node);
    let a = nalgebra::Vector3::from(accel);
    let offsets = &y[layout.drive_run()];
    let gains = forcing.controller;
    let inv_tau = 1.0 / d.recovery_time_s;
    for (j, w) in model.winches.iter().enumerate() {
        let at_min = length_m[w.cable] <= model.min_length_fraction * w.base_length_m;
        let (now, target) = reach(j);
        let (mut law_rate, e) = law_rate_and_error(forcing, desired, j, t, [&now, &target], &v, &a);
        let tension = winch_tension_n(j);
        let drum = |target: f64| drum_speed(d, target, tension, at_min);
        let target = law_rate - offsets[j] * inv_tau;
        let mut u = drum(target);
        // Held back from where the law moves the drum, in the direction the
        // integral pushes: the integral stops, and the law's rate loses its
        // k_i e (the offset follows the law as it then moves).
        if u != target && gains.enabled && (gains.ki * e) * (target - u) > 0.0 {
            integral_rate[j] = 0.0;
            law_rate -= gains.ki * e;
            u = drum(law_rate - offsets[j] * inv_tau);
        }
        speed[j] = u;
        offset_rate[j] = u - law_rate;
    }
}

/// Without the limits: each winch's line speed, the time derivative of the
/// law (payout rate + feed-forward rate + k_p ė + k_d ë + k_i e, zero while held at its
/// minimum length), into `speed`, for state `y` with the measured node's
/// acceleration `accel` and the cables' lengths `length_m`.
#[inline]
pub fn law_rates(model: &Model, forcing: &Forcing, t: f64, y: &[f64], length_m: &[f64], accel: [f64; 3], speed: &mut [f64]) {
    let layout = &model.layout;
    let m = model.measured_node;
    let (p, v, a) = (layout.position(y, m), layout.velocity(y, m), nalgebra::Vector3::from(accel));
    let desired = DesiredMotion::at(forcing, t);
    let matrix = model.winch_gains.as_ref().filter(|_| forcing.controller.enabled).map(|g| g.now(forcing.pointing, t));
    let integrals = &y[layout.integral_run()];
    for (j, w) in model.winches.iter().enumerate() {
        let (u, _) = match &matrix {
            None => law_rate_and_error(forcing, &desired, j, t, [&Reach::of(&w.position, &p, &v), &Reach::of(&w.position, &desired.p, &desired.v)], &v, &a),
            Some(g) => (open_rate(forcing, j, t) + g.correction_rate_m_s(j, &model.winches, [&p, &v, &a], [&desired.p, &desired.v, &desired.a], integrals, |_| false), 0.0),
        };
        speed[j] = if length_m[w.cable] <= model.min_length_fraction * w.base_length_m { 0.0 } else { u };
    }
}

/// The desired point's position, velocity and acceleration at one time.
pub(crate) struct DesiredMotion {
    pub(crate) p: Vector3<f64>,
    pub(crate) v: Vector3<f64>,
    a: Vector3<f64>,
}

impl DesiredMotion {
    #[inline(always)]
    pub(crate) fn at(forcing: &Forcing, t: f64) -> Self {
        let (p, v) = forcing.desired_at(t);
        Self { p, v, a: forcing.pointing.desired_acceleration_at(t) }
    }
}

/// The law's rate for winch `j` and its distance error e = L_d − L:
/// payout rate + feed-forward rate (when on) + k_p ė + k_d ë + k_i e, with
/// ė = L̇_d − L̇ and ë = L̈_d − L̈ from the winch's reach to the payload
/// (moving at `v` with acceleration `a`) and to the desired point
/// (`reach`), and the desired point's motion (zero while the pointing is held).
#[inline(always)]
fn law_rate_and_error(forcing: &Forcing, target: &DesiredMotion, j: usize, t: f64, [now, to]: [&Reach; 2], v: &Vector3<f64>, a: &Vector3<f64>) -> (f64, f64) {
    let gains = forcing.controller;
    let (l, ldot, lddot) = now.rates(v, a);
    let (l_d, ldot_d, lddot_d) = to.rates(&target.v, &target.a);
    let e = l_d - l;
    let mut rate = forcing.payout_rate_m_s[j] + forcing.catch_up.rate(j, t);
    if gains.feed_forward {
        rate += forcing.feed_forward.rate_at(j, t);
    }
    if gains.enabled {
        rate += gains.kp * (ldot_d - ldot) + gains.kd * (lddot_d - lddot) + gains.ki * e;
    }
    (rate, e)
}

/// The payout's and the feed-forward's share of winch `j`'s law rate.
#[inline(always)]
fn open_rate(forcing: &Forcing, j: usize, t: f64) -> f64 {
    let mut rate = forcing.payout_rate_m_s[j] + forcing.catch_up.rate(j, t);
    if forcing.controller.feed_forward {
        rate += forcing.feed_forward.rate_at(j, t);
    }
    rate
}

/// A drum's line speed [m/s] for the law's `target` rate at winch tension
/// `tension_n`: reeling in below the minimum tension, within the speed and
/// power limits, and never reeling in while held at the minimum length.
#[inline(always)]
fn drum_speed(d: &crate::params::WinchDrive, target: f64, tension_n: f64, at_min_length: bool) -> f64 {
    let (v_max, p_max, t_min) = (d.max_speed_m_s, 1e3 * d.max_power_kw, d.min_tension_n);
    let tension = tension_n.max(0.0);
    let limit = if tension * v_max > p_max { p_max / tension } else { v_max };
    let mut u = target;
    if tension < t_min {
        u = u.min(-v_max * (t_min - tension) / t_min);
    }
    u = u.clamp(-limit, limit);
    if at_min_length && u < 0.0 { 0.0 } else { u }
}

/// [`drive_rates_with`] for the matrix gains of `schedule` (scheduled PID, LQR)
/// at the current zenith. Integral k feeds every winch's law, so the
/// anti-windup is decided over all winches at once: first every drum with
/// every integral running; then each integral stops that some held-back
/// winch's law pushes, through its own gain, in the direction the drum is
/// held back from; and every winch's law rate loses the stopped integrals'
/// terms before its drum is taken again. With diagonal gains this is
/// [`drive_rates_with`]' rule.
#[allow(clippy::too_many_arguments)]
#[inline]
fn matrix_drive_rates(
    model: &Model,
    forcing: &Forcing,
    schedule: &control::GainSchedule,
    d: &crate::params::WinchDrive,
    t: f64,
    y: &[f64],
    length_m: &[f64],
    winch_tension_n: impl Fn(usize) -> f64,
    accel: [f64; 3],
    speed: &mut [f64],
    offset_rate: &mut [f64],
    integral_rate: &mut [f64],
) {
    let layout = &model.layout;
    let m = model.measured_node;
    let (p, v, a) = (layout.position(y, m), layout.velocity(y, m), Vector3::from(accel));
    let desired = DesiredMotion::at(forcing, t);
    let g = schedule.now(forcing.pointing, t);
    let (now, target) = ([&p, &v, &a], [&desired.p, &desired.v, &desired.a]);
    let (offsets, integrals) = (&y[layout.drive_run()], &y[layout.integral_run()]);
    let winches = &model.winches;
    let inv_tau = 1.0 / d.recovery_time_s;
    let drum = |j: usize, target: f64| {
        let w = &winches[j];
        drum_speed(d, target, winch_tension_n(j), length_m[w.cable] <= model.min_length_fraction * w.base_length_m)
    };
    // Pass 1: the law's rates (kept in offset_rate for now) and the drums.
    for j in 0..winches.len() {
        let law = open_rate(forcing, j, t) + g.correction_rate_m_s(j, winches, now, target, integrals, |_| false);
        offset_rate[j] = law;
        speed[j] = drum(j, law - offsets[j] * inv_tau);
    }
    // Which integrals stop (their rate, the error e_k, set to zero).
    let mut any = false;
    for k in 0..winches.len() {
        let e_k = control::error_and_rates(&winches[k].position, now, target).0;
        let pushed = (0..winches.len()).any(|j| {
            let held = (offset_rate[j] - offsets[j] * inv_tau) - speed[j];
            held != 0.0 && g.ki(j, k) * e_k * held > 0.0
        });
        if pushed {
            integral_rate[k] = 0.0;
            any = true;
        }
    }
    for j in 0..winches.len() {
        let mut law = offset_rate[j];
        if any {
            law = open_rate(forcing, j, t) + g.correction_rate_m_s(j, winches, now, target, integrals, |k| integral_rate[k] == 0.0);
            speed[j] = drum(j, law - offsets[j] * inv_tau);
        }
        offset_rate[j] = speed[j] - law;
    }
}
