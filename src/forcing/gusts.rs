//! The gusts' one owner: the frozen von Kármán field, the sampling-interval
//! policy, the renewal protocol of the cubic pieces and its scratch. The
//! pieces themselves are persistent state ([`GustPieces`], carried by the
//! simulator's state and its FMU state); everything else here is made from
//! the parameters. One entry point renews ([`Gusts::prepare_step`]), one
//! evaluates ([`Gusts::now_with`]).

use super::Forcing;
use crate::fastmath::{Arith, Fused, Plain, Simd, at_level};
use crate::model::StateLayout;
use crate::params::Turbulence;
use crate::wind::{
    mean,
    schedule::{GustPieces, Scratch},
    turbulence::GustField,
};

/// Largest phase [rad] the shortest gust wave turns through over one of the
/// finest gust pieces: the cubic's error is then below (1.5)⁴/384 ≈ 1.3 % of
/// that wave's amplitude.
pub const GUST_TURN_RAD: f64 = 1.5;

/// Largest phase [rad] by which the shortest gust wave may move past a node
/// over one of the finest pieces (the node's displacement from the piece's
/// reference is carried to first order: the neglected term is below
/// 0.4²/2 = 8 % of that wave's amplitude). It binds in long runs, and for a
/// few seconds after the onset while the tethers swing fastest.
pub const GUST_SHIFT_RAD: f64 = 0.4;

/// The gust field with its renewal policy and scratch.
#[derive(Debug, Clone)]
pub struct Gusts {
    // Boxed: 5 kB, and a model without turbulence carries none.
    field: Option<Box<GustField>>,
    // Finest interval of the pieces [s] before the wind's bounds shorten it.
    interval_s: f64,
    // Evaluate the sums at every evaluation instead (the continuous field).
    exact: bool,
    // Free nodes' position along the wind at an evaluation; at a renewal,
    // their references (ξ, h), mean speeds and starting samples.
    xi: Vec<f64>,
    reference: Vec<f64>,
    u: Vec<f64>,
    scratch: Scratch,
}

impl Gusts {
    /// The gusts of `turbulence` (none when it is off) over `n_free` nodes,
    /// for a mean profile of gradient height `gradient_height_m`.
    pub fn new(turbulence: &Turbulence, gradient_height_m: f64, n_free: usize) -> Self {
        Self {
            field: turbulence.enabled.then(|| Box::new(GustField::new(turbulence.seed, gradient_height_m))),
            interval_s: turbulence.sample_interval_s,
            exact: false,
            xi: vec![0.0; n_free],
            reference: vec![0.0; 2 * n_free],
            u: vec![0.0; n_free],
            scratch: Scratch::new(n_free),
        }
    }

    /// Sizes its buffers for `n_free` nodes (a remeshed model; the pieces,
    /// which are state, must start afresh).
    pub fn resize(&mut self, n_free: usize) {
        self.xi = vec![0.0; n_free];
        self.reference = vec![0.0; 2 * n_free];
        self.u = vec![0.0; n_free];
        self.scratch = Scratch::new(n_free);
    }

    /// No gusts over `n_free` nodes.
    pub fn calm(n_free: usize) -> Self {
        Self::new(&Turbulence { enabled: false, ..Turbulence::default() }, 1.0, n_free)
    }

    /// The field, when turbulence is on.
    pub fn field(&self) -> Option<&GustField> {
        self.field.as_deref()
    }

    /// Number of band groups the pieces must have (0 without turbulence).
    pub fn groups(&self) -> usize {
        self.field.as_ref().map_or(0, |f| f.groups().len())
    }

    /// Evaluates the sums at every evaluation instead of following the
    /// pieces: the continuous field, several times slower; for studies of
    /// the pieces' accuracy, not a model option.
    pub fn set_exact(&mut self, exact: bool) {
        self.exact = exact;
    }

    /// Gets the pieces ready for a step from `t` with state `y` that would
    /// end at `t_want`, and returns how far the step may reach: renews them
    /// when the step would pass the end of the finest one (from the nodes at
    /// the step's start, moved on by their velocities to that end), or starts
    /// them. A step may then go up to the new end, or a hair (`eps`) past it,
    /// where the cubic goes on smoothly: an importer's accumulated time, a
    /// hair off the pieces' grid, must not leave a sliver step.
    #[allow(clippy::too_many_arguments)]
    pub fn prepare_step(&mut self, pieces: &mut GustPieces, layout: &StateLayout, forcing: &Forcing, simd: Simd, t: f64, t_want: f64, y: &[f64]) -> f64 {
        if self.field.is_none() || !forcing.clock.active {
            return f64::INFINITY;
        }
        let eps = 1e-12 * t.abs().max(1.0);
        if !pieces.is_active() {
            self.renew(pieces, layout, forcing, simd, t, y, 0.0, eps);
        } else if t_want > pieces.next_event_s() + eps && t >= pieces.previous_end_s() - eps {
            let t0 = pieces.next_event_s();
            self.renew(pieces, layout, forcing, simd, t0, y, (t0 - t).max(0.0), eps);
        }
        pieces.next_event_s() + eps
    }

    /// Renews the pieces that end at time `t` (all, when there are none,
    /// starting at `t`), with the nodes of state `y`, taken `lead_s` ≥ 0
    /// before `t` and moved on by their velocities to `t`, as their
    /// references; the finest piece before `t` is kept for the evaluations up
    /// to `t` (see [`GustPieces`]). `eps` [s] is its tolerance on times.
    #[allow(clippy::too_many_arguments)]
    fn renew(&mut self, pieces: &mut GustPieces, layout: &StateLayout, forcing: &Forcing, simd: Simd, t: f64, y: &[f64], lead_s: f64, eps: f64) {
        match simd.usable() {
            Simd::Baseline => self.renew_with::<Plain>(pieces, layout, forcing, t, y, lead_s, eps),
            level => at_level(level, #[inline(always)] || self.renew_with::<Fused>(pieces, layout, forcing, t, y, lead_s, eps)),
        }
    }

    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn renew_with<A: Arith>(&mut self, pieces: &mut GustPieces, layout: &StateLayout, forcing: &Forcing, t: f64, y: &[f64], lead_s: f64, eps: f64) {
        let Some(field) = self.field.take() else { return };
        let nf = layout.free_nodes();
        let fresh = !pieces.is_active();
        let first = pieces.first_due(t, eps, field.groups().len(), nf);
        if first < field.groups().len() {
            if !fresh {
                pieces.keep_previous();
            }
            // The new pieces' references: where the nodes will be when the
            // pieces start, predicted from where they are now and their
            // velocities (exact at the pieces' start when `lead_s` is 0, off
            // by the acceleration's lead²/2 otherwise), so that the pieces
            // hardly depend on where the steps happen to start.
            let [dx, dy] = mean::direction(forcing.wind);
            for i in 0..nf {
                let at = |k: usize| y[layout.position_index(i, k)] + lead_s * y[layout.velocity_index(i, k)];
                (self.reference[i], self.reference[nf + i]) = (at(0) * dx + at(1) * dy, at(2));
            }
            let ug = forcing.gradient_speed();
            mean::speeds_with::<A>(forcing.wind, ug, &self.reference[nf..2 * nf], &mut self.u[..nf]);
            let run = forcing.wind_run_at(t);
            let finest = self.finest_interval_s(&field, layout, forcing, y, run, ug, [dx, dy]);
            let mut scratch = std::mem::take(&mut self.scratch);
            for (g, group) in field.groups().iter().enumerate().skip(first) {
                let (end, continues) = pieces.open(g, t, finest * group.multiple as f64, eps, &self.reference, &mut scratch);
                if !continues {
                    self.sample_with::<A>(&field, forcing, nf, g, run, &mut scratch.start);
                }
                self.sample_with::<A>(&field, forcing, nf, g, run + ug * (end - t), &mut pieces.groups[g].end);
                pieces.join(g, &mut scratch);
            }
            self.scratch = scratch;
        }
        self.field = Some(field);
    }

    /// The finest pieces' interval [s] for state `y` when the gradient wind
    /// `ug` along `dir` has run `run_m` (`u` holding the mean speeds at the
    /// nodes): `interval_s`, shortened to whole milliseconds so that over one
    /// piece the shortest wave turns by at most `GUST_TURN_RAD` in the
    /// gradient wind, and moves by at most `GUST_SHIFT_RAD` past a node. (A
    /// renewal ahead of the piece's start predicts the references there, so
    /// the lead adds only second-order displacement.) The second bound
    /// matters in long runs: the travel U(h)/U_g·run shears the frozen field,
    /// so that a node moving up or down sweeps through it at
    /// (dr/dh)·run·ḣ, which grows with the run (after an hour at 10 m/s, 100
    /// m of travel per metre of height at a 43 m node), and the pieces carry
    /// a node's displacement to first order only. (Coarser groups have longer
    /// pieces but proportionally longer waves: the same bound holds for them.)
    #[allow(clippy::too_many_arguments)]
    fn finest_interval_s(&self, field: &GustField, layout: &StateLayout, forcing: &Forcing, y: &[f64], run_m: f64, ug: f64, [dx, dy]: [f64; 2]) -> f64 {
        if ug <= 0.0 {
            return self.interval_s;
        }
        let omega = field.max_wave_number();
        let mut sweep: f64 = 0.0;
        for i in 0..layout.free_nodes() {
            let (h, u) = (y[layout.position_index(i, 2)], self.u[i]);
            if u > 0.0 {
                let v = layout.velocity(y, i);
                sweep = sweep.max((v[0] * dx + v[1] * dy - forcing.travel_shear(h, u / ug) * run_m * v[2]).abs());
            }
        }
        let limit = (GUST_TURN_RAD / (omega * ug)).min(GUST_SHIFT_RAD / (omega * sweep));
        self.interval_s.min((limit * 1e3).floor().max(1.0) * 1e-3)
    }

    /// Samples band group `g` of `field` at every free node's reference
    /// (`reference`, mean speed `u`) when the gradient wind has run `run_m`.
    #[inline(always)]
    fn sample_with<A: Arith>(&self, field: &GustField, forcing: &Forcing, nf: usize, g: usize, run_m: f64, out: &mut [f64]) {
        let ug = forcing.gradient_speed();
        let chunks = field.groups()[g].chunks.clone();
        for (i, ((&xi, &h), &u)) in self.reference[..nf].iter().zip(&self.reference[nf..]).zip(&self.u).enumerate() {
            let quantities = if u > 0.0 {
                let r = u / ug;
                // Frozen-field travel U(h)/U_g times the gradient wind's run; at a
                // fixed point s moves at −U(h), and ∂s/∂h = −(dr/dh)·run.
                let dr_dh = forcing.travel_shear(h, r);
                let [val, d_s, d_a] = field.sample_with::<A>(chunks.clone(), xi - r * run_m, h);
                [val, d_s.map(|v| -u * v), d_s, std::array::from_fn(|c| d_a[c] - dr_dh * run_m * d_s[c])]
            } else {
                [[0.0; 3]; 4]
            };
            for (kind, q) in quantities.iter().enumerate() {
                for (c, v) in q.iter().enumerate() {
                    out[(3 * kind + c) * nf + i] = *v;
                }
            }
        }
    }

    /// The gust over U at every free node at time `t` into `out`: from the
    /// pieces, or from the sums themselves when exact. `pos` are the nodes'
    /// positions, `u` their mean speeds at this evaluation, `dir` the wind's
    /// direction.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub fn now_with<A: Arith>(&mut self, pieces: &GustPieces, forcing: &Forcing, simd: Simd, t: f64, nf: usize, pos: [&[f64]; 3], u: &[f64], [dx, dy]: [f64; 2], out: [&mut [f64]; 3]) {
        let ug = forcing.gradient_speed();
        match &self.field {
            Some(field) if forcing.clock.active && self.exact => {
                let run = forcing.wind_run_at(t);
                let [ox, oy, oz] = out;
                for i in 0..nf {
                    let (ui, x) = (u[i], pos[0][i] * dx + pos[1][i] * dy);
                    let g = if ui > 0.0 { field.sums_with::<A>(x, pos[2][i], ui / ug * run) } else { [0.0; 3] };
                    (ox[i], oy[i], oz[i]) = (g[0], g[1], g[2]);
                }
            }
            Some(_) if forcing.clock.active => {
                let (px, py, pz) = (&pos[0][..nf], &pos[1][..nf], &pos[2][..nf]);
                for (xi, (x, y)) in self.xi.iter_mut().zip(px.iter().zip(py)) {
                    *xi = x * dx + y * dy;
                }
                pieces.eval(simd.usable(), t, [&self.xi, pz], out.map(|g| &mut g[..nf]));
            }
            _ => out.into_iter().for_each(|g| g[..nf].fill(0.0)),
        }
    }
}
