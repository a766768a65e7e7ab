//! The right-hand side f(model, forcing, state, workspace): the paper's eq. 12
//! for every free node, plus one integral state per winch controller. A
//! [`Rhs`] is a view made per call of the integrator: the immutable model, the
//! forcing of that call, the gusts and their pieces, and the scratch. It
//! allocates nothing. One SIMD dispatch for the whole evaluation: every loop
//! in it (gathers, element and node maps) is built for each level.

use crate::fastmath::{self, Arith, Fused, Plain, Simd, at_level, in_chunks, map_chunks};
use crate::forcing::{Forcing, Gusts, winch};
use crate::integrate::{OdeSystem, ShiftedSolve};
use crate::model::{Model, NodeView};
use crate::params::Wind;
use crate::wind::{mean, schedule::GustPieces};
use crate::workspace::Workspace;
use nalgebra::Vector3;

/// One call's view of everything the right-hand side reads and writes.
pub struct Rhs<'a> {
    /// The model.
    pub model: &'a Model,
    /// This call's forcing.
    pub forcing: Forcing<'a>,
    /// The gusts' owner.
    pub gusts: &'a mut Gusts,
    /// The gusts' pieces (persistent state).
    pub pieces: &'a mut GustPieces,
    /// Scratch and caches.
    pub ws: &'a mut Workspace,
    /// Highest instruction-set level the hot loops may use (lowered to what
    /// the CPU has at each call). The levels agree to rounding: `Avx2Fma` and
    /// `Avx512` bit for bit, `Baseline` (no FMA) to a few ulp.
    pub simd: Simd,
}

impl Rhs<'_> {
    /// Evaluates every force for state `y` at time `t`, writing dy/dt. The
    /// wind onset is a step boundary (the simulator sees to it); the gusts
    /// follow their cubic pieces in `t`, renewed before each step that would
    /// pass the finest one's end (`prepare_step`).
    pub fn evaluate(&mut self, t: f64, y: &[f64], dy: &mut [f64]) {
        match self.simd.usable() {
            Simd::Baseline => self.evaluate_with::<Plain>(t, y, dy),
            level => at_level(level, #[inline(always)] || self.evaluate_with::<Fused>(t, y, dy)),
        }
    }

    /// Sets each winch-driven cable's length for state `y` at time `t` (for
    /// outputs: an evaluation does it itself).
    pub fn set_cable_lengths(&mut self, t: f64, y: &[f64]) {
        winch::cable_lengths(self.model, &self.forcing, t, y, &mut self.ws.cable_length_m, &mut self.ws.cable_offset_ratio, None);
    }

    /// The wind direction's unit vector, recomputed only when the direction
    /// changes (a sine and a cosine per evaluation otherwise).
    #[inline(always)]
    fn evaluate_with<A: Arith>(&mut self, t: f64, y: &[f64], dy: &mut [f64]) {
        let Rhs { model, forcing, gusts, pieces, ws, simd } = self;
        evaluate_in::<A>(model, forcing, gusts, pieces, ws, *simd, t, y, dy);
    }

    /// Refreshes the cable tensions and lengths for state `y` (for outputs):
    /// they are then in the workspace ([`Workspace::element_tensions_n`]).
    pub fn observe(&mut self, t: f64, y: &[f64], scratch: &mut [f64]) {
        self.evaluate(t, y, scratch);
    }

    /// The element tensions and cable lengths for state `y` at time `t`,
    /// without the rest of an evaluation (gusts, drag, accelerations): the
    /// same bits as [`observe`](Self::observe) leaves in the workspace.
    pub fn observe_tensions(&mut self, t: f64, y: &[f64]) {
        let Rhs { model, forcing, ws, simd, .. } = self;
        at_level(*simd, #[inline(always)] || tensions_in(model, forcing, ws, t, y));
    }

    /// Net force on each free node at rest in still air for state `y` [N]: the
    /// static residual, zero at an equilibrium.
    pub fn static_residual(&mut self, y: &[f64]) -> Vec<Vector3<f64>> {
        let layout = self.model.layout;
        let mut dy = vec![0.0; layout.dim()];
        let mut y0 = y.to_vec();
        y0[layout.velocities()].fill(0.0);
        let saved = self.forcing.clock.active;
        self.forcing.clock.active = false;
        self.evaluate(0.0, &y0, &mut dy);
        self.forcing.clock.active = saved;
        (0..layout.free_nodes()).map(|i| layout.velocity(&dy, i) * self.ws.mass[i]).collect()
    }

    /// Total mechanical energy [J]: kinetic (with added mass) + elastic +
    /// gravitational − buoyancy work, for state `y` with the cable lengths it
    /// implies (with the payouts at their reference time).
    pub fn mechanical_energy_j(&mut self, y: &[f64]) -> f64 {
        self.set_cable_lengths(self.forcing.payout_t_s, y);
        element_props_and_masses(self.model, self.ws);
        let (model, ws) = (self.model, &*self.ws);
        let g = model.env.gravity_m_s2;
        let pos = model.node_positions(y);
        let mut e = 0.0;
        for (i, p) in pos.iter().enumerate() {
            e += (ws.mass[i] * g - model.body_buoyancy_n[i]) * p.z;
            if i < model.n_free() {
                let v = model.layout.velocity(y, i);
                let v2 = v.x.powi(2) + v.y.powi(2) + v.z.powi(2);
                e += 0.5 * (ws.mass[i] + model.body_added_mass_kg[i]) * v2;
            }
        }
        e + model.cables.iter().zip(&ws.cable_length_m).zip(&ws.cable_offset_ratio).map(|((c, &l), &r)| c.elastic_energy_j(&pos, l, r)).sum::<f64>()
    }
}

// The evaluation, with the model, the forcing, the gusts and the workspace
// as parameters of their own (the compiler then knows they do not overlap).

/// The wind direction's unit vector, recomputed only when the direction
/// changes (a sine and a cosine per evaluation otherwise).
#[inline(always)]
fn wind_direction(ws: &mut Workspace, wind: &Wind) -> [f64; 2] {
    let key = wind.direction_deg.to_bits();
    if ws.direction_cache.0 != Some(key) {
        ws.direction_cache = (Some(key), mean::direction(wind));
    }
    ws.direction_cache.1
}

/// The mass of every node (bodies plus half of each adjacent element, for
/// the current cable lengths; added mass not yet included) [kg], and each
/// element's unstretched length into the batch. The lumping per metre of
/// cable is made once, by the model's builder; here it is scaled by the lengths.
#[inline(always)]
fn element_props_and_masses(m: &Model, ws: &mut Workspace) {
    let n = m.n_nodes();
    let mass = &mut ws.mass[..n];
    mass.copy_from_slice(&m.body_mass_kg);
    for (&l, per_m) in ws.cable_length_m.iter().zip(m.cable_mass_per_m.chunks_exact(n)) {
        add_scaled(mass, per_m, l);
    }
    if !m.cable_fixed_mass_kg.is_empty() {
        for (&r, fixed) in ws.cable_offset_ratio.iter().zip(m.cable_fixed_mass_kg.chunks_exact(n)) {
            add_scaled(mass, fixed, r);
        }
    }
    unstretched_lengths(m, &ws.cable_length_m, &ws.cable_offset_ratio, &mut ws.elements.lu);
}

/// Every element's unstretched length [m] for the cables' lengths
/// `length_m`: its share of its cable's, plus its offset scaled by its
/// cable's `ratio` (at least its floor) when the model has offsets.
#[inline(always)]
fn unstretched_lengths(m: &Model, length_m: &[f64], ratio: &[f64], lu: &mut [f64]) {
    for (&l, e) in length_m.iter().zip(m.cable_first_element.windows(2)) {
        scale_into(&mut lu[e[0]..e[1]], &m.el_share[e[0]..e[1]], l);
    }
    if !m.el_offset_m.is_empty() {
        for (&r, e) in ratio.iter().zip(m.cable_first_element.windows(2)) {
            for ((lu, &o), &min) in lu[e[0]..e[1]].iter_mut().zip(&m.el_offset_m[e[0]..e[1]]).zip(&m.el_min_m[e[0]..e[1]]) {
                *lu = (*lu + o * r).max(min);
            }
        }
    }
}

/// Mean wind speed at every node into `wind_u`: exactly (polynomial
/// power) where a node moved more than 1e-3 of its height since the last
/// exact value, else from that value by the binomial series of
/// (1 + δz/z₀)^α to fourth order (truncation below a rounding for
/// exponents up to ~1). The series starts afresh at every advance
/// ([`Workspace::begin`]), so a rollback re-steps bit for bit.
#[inline(always)]
fn mean_speeds<A: Arith>(model: &Model, ws: &mut Workspace, wind: &Wind, ug: f64) {
    // |δz/z₀| up to which the series is used: its first omitted term,
    // C(α, 5)·1e-15 ≈ 2.5e-17 for α = 0.19, is below a rounding.
    const NEAR: f64 = 1e-3;
    let n = model.n_nodes();
    let (hg, alpha) = (wind.gradient_height_m, wind.exponent);
    let key = (hg.to_bits(), alpha.to_bits());
    if ws.u_cache_key != Some(key) {
        ws.u_cache_key = Some(key);
        ws.u_z0.fill(0.0);
    }
    let c1 = alpha;
    let c2 = c1 * (alpha - 1.0) / 2.0;
    let c3 = c2 * (alpha - 2.0) / 3.0;
    let c4 = c3 * (alpha - 3.0) / 4.0;
    let (z, z0, inv_z0, r0, u) = (&ws.pos[2][..n], &mut ws.u_z0[..n], &mut ws.u_inv_z0[..n], &mut ws.u_r0[..n], &mut ws.wind_u[..n]);
    let mut stale = false;
    for i in 0..n {
        let r = (z[i] - z0[i]) * inv_z0[i];
        let near = r.abs() <= NEAR && z0[i] > 0.0;
        let below = 0.0 < z[i] && z[i] < hg;
        stale |= below && !near;
        let ratio = r0[i] * A::fma(r, A::fma(r, A::fma(r, A::fma(r, c4, c3), c2), c1), 1.0);
        u[i] = if z[i] <= 0.0 || ug == 0.0 { 0.0 } else if z[i] >= hg { ug } else { ug * ratio };
    }
    if stale {
        for i in 0..n {
            let r = (z[i] - z0[i]) * inv_z0[i];
            if 0.0 < z[i] && z[i] < hg && !(r.abs() <= NEAR && z0[i] > 0.0) {
                (z0[i], inv_z0[i], r0[i]) = (z[i], 1.0 / z[i], fastmath::pow::<A>(z[i] / hg, alpha));
                u[i] = if ug == 0.0 { 0.0 } else { ug * r0[i] };
            }
        }
    }
}

#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn evaluate_in<A: Arith>(model: &Model, forcing: &Forcing, gusts: &mut Gusts, pieces: &GustPieces, ws: &mut Workspace, simd: Simd, t: f64, y: &[f64], dy: &mut [f64]) {
    let (nf, n) = (model.n_free(), model.n_nodes());
    let layout = model.layout;
    {
        let [px, py, pz] = &mut ws.pos;
        let [vx, vy, vz] = &mut ws.vel;
        let (px, py, pz, vx, vy, vz) = (&mut px[..nf], &mut py[..nf], &mut pz[..nf], &mut vx[..nf], &mut vy[..nf], &mut vz[..nf]);
        for (k, (p, v)) in [px, py, pz].into_iter().zip([vx, vy, vz]).enumerate() {
            p.copy_from_slice(&y[layout.position_run(k)]);
            v.copy_from_slice(&y[layout.velocity_run(k)]);
        }
    }
    // The desired point's motion and each winch's reach, made once for the
    // lengths and the drive rates.
    let desired = winch::DesiredMotion::at(forcing, t);
    {
        let reach = &mut ws.winch_reach;
        winch::lengths_with(model, forcing, t, y, [&desired.p, &desired.v], &mut ws.cable_length_m, &mut ws.cable_offset_ratio, Some(&mut dy[layout.integral_run()]), |j, now, to| reach[j] = (now, to));
    }
    element_props_and_masses(model, ws);

    let g = model.env.gravity_m_s2;
    let [dx, dyw] = wind_direction(ws, forcing.wind);
    let ug = forcing.gradient_speed();
    mean_speeds::<A>(model, ws, forcing.wind, ug);
    {
        let [gu, gv, gw] = &mut ws.gust_now;
        let [px, py, pz] = &ws.pos;
        gusts.now_with::<A>(pieces, forcing, simd, t, nf, [px, py, pz], &ws.wind_u, [dx, dyw], [gu, gv, gw]);
        let [wx, wy, wz] = &mut ws.rel_air;
        let [vx, vy, vz] = &ws.vel;
        let [gu, gv, gw] = &ws.gust_now;
        relative_air([dx, dyw], &ws.wind_u[..n], [&gu[..n], &gv[..n], &gw[..n]], [&vx[..n], &vy[..n], &vz[..n]], [&mut wx[..n], &mut wy[..n], &mut wz[..n]]);
        let [fx, fy, fz] = &mut ws.force;
        start_forces(g, &model.body_buoyancy_n[..n], &model.body_added_mass_kg[..n], &mut ws.mass[..n], &mut fx[..n], &mut fy[..n], &mut fz[..n]);
    }
    cable_forces::<A>(model, ws);
    track_extremes(model, ws);
    for ((load, f), _) in model.loads.iter().zip(&ws.load_force).zip(&ws.load_active).filter(|(_, a)| **a) {
        for (&i, f) in load.nodes().iter().zip(f) {
            for (force, f) in ws.force.iter_mut().zip(f) {
                force[i] += f;
            }
        }
    }
    // dy: the velocities, and the accelerations written straight into it.
    let np = 3 * nf;
    let (dp, dv) = dy[..2 * np].split_at_mut(np);
    dp.copy_from_slice(&y[layout.velocities()]);
    let (ax, rest) = dv.split_at_mut(nf);
    let (ay, az) = rest.split_at_mut(nf);
    let [fx, fy, fz] = &ws.force;
    accelerations(&ws.mass[..nf], &fx[..nf], &fy[..nf], &fz[..nf], ax, ay, az);
    // The winches' line speeds (the limited drums', or the law's rate).
    let m = model.measured_node;
    let accel = [ax[m], ay[m], az[m]];
    let (first, t_el) = (&model.cable_first_element, &ws.elements.t);
    if model.drive.is_some() {
        let (head, drive) = dy.split_at_mut(layout.drive_run().start);
        let reach = &ws.winch_reach;
        winch::drive_rates_with(model, forcing, &desired, |j| reach[j], t, y, &ws.cable_length_m, |j| t_el[first[model.winches[j].cable]], accel, &mut ws.winch_speed_m_s, &mut drive[..layout.drives()], &mut head[layout.integral_run()]);
    } else {
        winch::law_rates(model, forcing, t, y, &ws.cable_length_m, accel, &mut ws.winch_speed_m_s);
    }
    // Remeshed tethers: the mesh lengths follow the lengths.
    for ((r, &l_m), w) in dy[layout.mesh_run()].iter_mut().zip(&y[layout.mesh_run()]).zip(&model.winches) {
        *r = (ws.cable_length_m[w.cable] - l_m) / model.mesh_follow_s;
    }
    let ex = &mut ws.extremes;
    for (j, (w, &u)) in model.winches.iter().zip(&ws.winch_speed_m_s).enumerate() {
        let power = (t_el[first[w.cable]] * u).abs();
        ex.winch_peak_speed_m_s[j] = if u.abs() > ex.winch_peak_speed_m_s[j] || u.is_nan() { u.abs() } else { ex.winch_peak_speed_m_s[j] };
        ex.winch_peak_power_w[j] = if power > ex.winch_peak_power_w[j] || power.is_nan() { power } else { ex.winch_peak_power_w[j] };
    }
}

/// Folds this evaluation's element tensions and node heights into the
/// workspace's extremes (a pass over the elements and the cables' nodes).
/// NaN propagates into the extremes (f64::min would skip it).
#[inline(always)]
fn track_extremes(model: &Model, ws: &mut Workspace) {
    let n = model.n_nodes();
    let (t, z, off, ex) = (&ws.elements.t[..], &ws.pos[2][..n], &ws.ground_offset_m[..n], &mut ws.extremes);
    let worst_min = |a: f64, b: f64| if b < a || b.is_nan() { b } else { a };
    let worst_max = |a: f64, b: f64| if b > a || b.is_nan() { b } else { a };
    for (c, (cable, e)) in model.cables.iter().zip(model.cable_first_element.windows(2)).enumerate() {
        let t = &t[e[0]..e[1]];
        let (lo, hi) = match min_max(t) {
            Some(m) => m,
            None => t.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| (worst_min(lo, v), worst_max(hi, v))),
        };
        ex.cable_min_tension_n[c] = worst_min(ex.cable_min_tension_n[c], lo);
        ex.cable_max_tension_n[c] = worst_max(ex.cable_max_tension_n[c], hi);
        let clearance = |i: usize| z[i] - off[i];
        let low = match min_of(f64::INFINITY, cable.nodes.iter().map(|&i| clearance(i))) {
            Some(m) => m,
            None => cable.nodes.iter().fold(f64::INFINITY, |m, &i| worst_min(m, clearance(i))),
        };
        ex.cable_min_clearance_m[c] = worst_min(ex.cable_min_clearance_m[c], low);
    }
    let nf = model.n_free();
    let (z, off) = (&z[..nf], &off[..nf]);
    ex.min_clearance_m = match min_of(ex.min_clearance_m, z.iter().zip(off).map(|(&z, &o)| z - o)) {
        Some(m) => m,
        None => z.iter().zip(off).fold(ex.min_clearance_m, |m, (&z, &o)| worst_min(m, z - o)),
    };
}

// The extremes' folds without a NaN test per value: `if b < a { b } else
// { a }` (one minsd) is the NaN-propagating fold exactly while no value is
// NaN, and a running sum of the values, NaN whenever one is (or from
// +inf - inf), says when it was not: the caller then folds again exactly.

/// Lowest and highest of `v`, None if a value may be NaN.
#[inline(always)]
fn min_max(v: &[f64]) -> Option<(f64, f64)> {
    let (mut lo, mut hi, mut probe) = (f64::INFINITY, f64::NEG_INFINITY, 0.0);
    for &b in v {
        lo = if b < lo { b } else { lo };
        hi = if b > hi { b } else { hi };
        probe += b;
    }
    (!probe.is_nan()).then_some((lo, hi))
}

/// The fold from `start` of `if b < a { b } else { a }` over `v`, None if
/// a value may be NaN.
#[inline(always)]
fn min_of(start: f64, v: impl Iterator<Item = f64>) -> Option<f64> {
    let (mut lo, mut probe) = (start, 0.0);
    for b in v {
        lo = if b < lo { b } else { lo };
        probe += b;
    }
    (!probe.is_nan()).then_some(lo)
}

/// [`Rhs::observe_tensions`] with its parts as parameters of their own.
#[inline(always)]
fn tensions_in(model: &Model, forcing: &Forcing, ws: &mut Workspace, t: f64, y: &[f64]) {
    let nf = model.n_free();
    let layout = model.layout;
    for k in 0..3 {
        ws.pos[k][..nf].copy_from_slice(&y[layout.position_run(k)]);
        ws.vel[k][..nf].copy_from_slice(&y[layout.velocity_run(k)]);
    }
    winch::cable_lengths(model, forcing, t, y, &mut ws.cable_length_m, &mut ws.cable_offset_ratio, None);
    // The unstretched lengths as `element_props_and_masses` makes them (the masses are not needed).
    unstretched_lengths(model, &ws.cable_length_m, &ws.cable_offset_ratio, &mut ws.elements.lu);
    let el = &mut ws.elements;
    for k in 0..3 {
        gather_runs(&model.el_runs, &model.el_nodes, [&ws.pos[k], &ws.vel[k], &ws.rel_air[k]], [&mut el.dx[k], &mut el.dv[k], &mut el.rel[k]]);
    }
    el.tensions();
}

/// Gathers every cable element's end-node data, computes all element
/// forces in one batch, and scatters them back (in the cables' order, so
/// the sums are those of the element-by-element loop). Chain runs are
/// handled as contiguous slices, one pass per component.
#[inline(always)]
fn cable_forces<A: Arith>(model: &Model, ws: &mut Workspace) {
    let el = &mut ws.elements;
    // Along a chain run element j joins nodes a₀ + j and a₀ + j + 1: the
    // differences are of neighbouring entries of contiguous slices.
    for k in 0..3 {
        gather_runs(&model.el_runs, &model.el_nodes, [&ws.pos[k], &ws.vel[k], &ws.rel_air[k]], [&mut el.dx[k], &mut el.dv[k], &mut el.rel[k]]);
    }
    el.forces_with::<A>();
    // The node loads (the spheres' drag) while the elements' long chains
    // of square roots and divisions finish; they are added after the
    // elements, as the sums have always been made.
    let view = NodeView { pos: ws.pos.each_ref().map(|v| &v[..]), vel: ws.vel.each_ref().map(|v| &v[..]), rel_air: ws.rel_air.each_ref().map(|v| &v[..]) };
    for ((load, out), active) in model.loads.iter().zip(&mut ws.load_force).zip(&mut ws.load_active) {
        *active = !load.is_idle(&view);
        if *active {
            load.evaluate(&view, &model.env, out);
        }
    }
    // In element order; along a run an inner node gets its left element's
    // B-end force, then its right element's A-end force, as element by element.
    for k in 0..3 {
        scatter_runs(&model.el_runs, &model.el_nodes, &el.fa[k], &el.fb[k], &mut ws.force[k]);
    }
}


impl OdeSystem for Rhs<'_> {
    fn dim(&self) -> usize {
        self.model.dim()
    }
    /// The winch offsets (and the mesh lengths after them) stay out of the
    /// error norm: they are zero within the limits (slow), and the positions
    /// they move are in it.
    fn error_len(&self) -> usize {
        self.model.layout.drive_run().start
    }
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) {
        self.evaluate(t, y, dy);
    }
    fn prepare_step(&mut self, t: f64, t_want: f64, y: &[f64]) -> f64 {
        self.gusts.prepare_step(self.pieces, &self.model.layout, &self.forcing, self.simd, t, t_want, y)
    }
}

/// The stiff part of the system is the axial elasticity and damping of the
/// elements: J holds exactly those (taut elements only), ∂(EA ε + C_v l̇)/∂(x, v),
/// with the element's geometric stiffness T/l across its axis, plus the stiff
/// part of any node load that has one. With y = (x, v, ∫e), W = I − gJ
/// reduces to the SPD block system (M + g C + g² S) k_v = M b_v − g S b_x,
/// k_x = b_x + g k_v, on the cables' tree of nodes: O(n). Drag, weight,
/// spheres and the controller stay out of J.
impl ShiftedSolve for Rhs<'_> {
    fn factor_shifted(&mut self, t: f64, y: &[f64], g: f64) -> bool {
        let model = self.model;
        let nf = model.n_free();
        self.set_cable_lengths(t, y);
        element_props_and_masses(self.model, self.ws);
        let ws = &mut *self.ws;
        let Some(tree) = ws.tree.as_mut() else { return false };
        tree.clear();
        for i in 0..nf {
            let m = ws.mass[i] + model.body_added_mass_kg[i];
            ws.jac_mass[i] = m;
            tree.add_diag(i, &[m, 0.0, 0.0, 0.0, m, 0.0, 0.0, 0.0, m]);
        }
        // Node loads with a stiff part of their own (none of the spheres).
        if model.stiff_loads {
            for k in 0..3 {
                ws.pos[k][..nf].copy_from_slice(&y[model.layout.position_run(k)]);
                ws.vel[k][..nf].copy_from_slice(&y[model.layout.velocity_run(k)]);
            }
            let view = NodeView { pos: ws.pos.each_ref().map(|v| &v[..]), vel: ws.vel.each_ref().map(|v| &v[..]), rel_air: ws.rel_air.each_ref().map(|v| &v[..]) };
            for (((load, kb), cb), stiff) in model.loads.iter().zip(&mut ws.load_k).zip(&mut ws.load_c).zip(&mut ws.load_stiff) {
                let load = load.load();
                kb.fill([0.0; 9]);
                cb.fill([0.0; 9]);
                *stiff = load.has_stiffness() && load.stiffness(&view, kb, cb);
                if *stiff {
                    for ((&i, k), c) in load.nodes().iter().zip(&*kb).zip(&*cb) {
                        if i < nf {
                            tree.add_diag(i, &std::array::from_fn(|r| g * c[r] + g * g * k[r]));
                        }
                    }
                }
            }
        }
        let at = |i: usize| model.node_position(y, i);
        let mut e = 0;
        for ((c, &length), &ratio) in model.cables.iter().zip(&ws.cable_length_m).zip(&ws.cable_offset_ratio) {
            for (j, props) in c.props.iter().enumerate() {
                let (a, b) = model.el_nodes[e];
                let d = at(b) - at(a);
                let (l, lu) = (d.norm(), c.element_length_scaled_m(j, length, ratio));
                let mut k = [0.0; 9];
                let mut w = [0.0; 9];
                if l > lu {
                    let ax = d / l;
                    let (ka, kt, ca) = (props.ea_n / lu, props.ea_n * (l - lu) / (lu * l), props.damping_n_s_m);
                    for r in 0..3 {
                        for s in 0..3 {
                            let aa = ax[r] * ax[s];
                            let id = if r == s { 1.0 } else { 0.0 };
                            k[3 * r + s] = ka * aa + kt * (id - aa);
                            w[3 * r + s] = g * ca * aa + g * g * k[3 * r + s];
                        }
                    }
                }
                ws.jac_k[e] = k;
                if a < nf {
                    tree.add_diag(a, &w);
                }
                if b < nf {
                    tree.add_diag(b, &w);
                }
                if a < nf && b < nf {
                    tree.add_edge(a, b, &w.map(|v| -v));
                }
                e += 1;
            }
        }
        ws.jac_g = g;
        tree.factor()
    }

    fn solve_shifted(&mut self, b: &mut [f64]) {
        solve_shifted(self.model, self.ws, b);
    }
}

/// [`ShiftedSolve::solve_shifted`] with the model, the workspace and `b` as
/// parameters of their own: the compiler then knows that they do not overlap.
fn solve_shifted(model: &Model, ws: &mut Workspace, b: &mut [f64]) {
    let nf = model.n_free();
    let np = 3 * nf;
    let g = ws.jac_g;
    // S b_x, element by element (fixed nodes have no displacement), node
    // by node as the tree's blocks are.
    // (Slices of known length, so that a node under nf indexes them unchecked.)
    ws.jac_sx.fill(0.0);
    let sx = &mut ws.jac_sx[..np];
    let (bx, by, bz) = (&b[..nf], &b[nf..2 * nf], &b[2 * nf..np]);
    for (&(a, bn), k) in model.el_nodes.iter().zip(&ws.jac_k) {
        let xa = if a < nf { [bx[a], by[a], bz[a]] } else { [0.0; 3] };
        let xb = if bn < nf { [bx[bn], by[bn], bz[bn]] } else { [0.0; 3] };
        let d = [xa[0] - xb[0], xa[1] - xb[1], xa[2] - xb[2]];
        for r in 0..3 {
            let f = k[3 * r] * d[0] + k[3 * r + 1] * d[1] + k[3 * r + 2] * d[2];
            if a < nf {
                sx[3 * a + r] += f;
            }
            if bn < nf {
                sx[3 * bn + r] -= f;
            }
        }
    }
    if model.stiff_loads {
        // A load without stiffness in W (the ground while nothing touches
        // it) has k = 0: its products would add only zeros to sx, which is
        // never −0 (sums from +0), so it is passed over.
        for ((load, kb), _) in model.loads.iter().zip(&ws.load_k).zip(&ws.load_stiff).filter(|(_, stiff)| **stiff) {
            for (&i, k) in load.nodes().iter().zip(kb) {
                if i < nf {
                    let x = [b[i], b[nf + i], b[2 * nf + i]];
                    for r in 0..3 {
                        sx[3 * i + r] += k[3 * r] * x[0] + k[3 * r + 1] * x[1] + k[3 * r + 2] * x[2];
                    }
                }
            }
        }
    }
    let bv = &mut ws.jac_bv[..np];
    let mass = &ws.jac_mass[..nf];
    {
        let v = &b[np..2 * np];
        for i in 0..nf {
            for r in 0..3 {
                bv[3 * i + r] = mass[i] * v[r * nf + i] - g * sx[3 * i + r];
            }
        }
    }
    ws.tree.as_ref().expect("factored").solve(bv);
    let (x, v) = b[..2 * np].split_at_mut(np);
    for i in 0..nf {
        for r in 0..3 {
            v[r * nf + i] = bv[3 * i + r];
            x[r * nf + i] += g * bv[3 * i + r];
        }
    }
    // The controller integrals are outside J: their rows of W are the
    // identity. The offsets' recovery −1/τ_r is in it: their rows are 1 + g/τ_r.
    if let Some(d) = &model.drive {
        let shift = 1.0 / (1.0 + g / d.recovery_time_s);
        for b in &mut b[model.layout.drive_run()] {
            *b *= shift;
        }
    }
    // The mesh lengths' −1/τ likewise.
    let shift = 1.0 / (1.0 + g / model.mesh_follow_s);
    for b in &mut b[model.layout.mesh_run()] {
        *b *= shift;
    }
}

// The node loops of the right-hand side, each its own function with every
// slice a parameter: the compiler then knows that the slices do not overlap
// (inside one body it cannot tell the buffers of different fields apart,
// and leaves the loop scalar rather than check them all at run time).

/// `out = a·c`.
#[inline(always)]
fn scale_into(out: &mut [f64], a: &[f64], c: f64) {
    for (o, a) in out.iter_mut().zip(a) {
        *o = a * c;
    }
}

/// `out += a·c`.
#[inline(always)]
fn add_scaled(out: &mut [f64], a: &[f64], c: f64) {
    for (o, a) in out.iter_mut().zip(a) {
        *o += a * c;
    }
}

/// Air velocity relative to every node `w`: the mean speed `u` along the
/// wind direction `[dx, dy]` with the gusts over U `gust` (along-wind
/// (1 + u'), cross-wind v', vertical w'), less the node's velocity `v`.
#[inline(always)]
fn relative_air(dir: [f64; 2], u: &[f64], gust: [&[f64]; 3], v: [&[f64]; 3], [wx, wy, wz]: [&mut [f64]; 3]) {
    map_chunks!(u.len(), |i, W| relative_air_chunk::<W>(dir, i, u, gust, v, wx, wy, wz));
}

/// Nodes `i..i + W` of [`relative_air`] (the outputs as parameters of their
/// own: the compiler knows only those do not overlap).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn relative_air_chunk<const W: usize>([dx, dy]: [f64; 2], i: usize, u: &[f64], gust: [&[f64]; 3], v: [&[f64]; 3], wx: &mut [f64], wy: &mut [f64], wz: &mut [f64]) {
    let r = i..i + W;
    let u = &u[r.clone()];
    let [gu, gv, gw] = gust;
    let (gu, gv, gw) = (&gu[r.clone()], &gv[r.clone()], &gw[r.clone()]);
    let [vx, vy, vz] = v;
    let (vx, vy, vz) = (&vx[r.clone()], &vy[r.clone()], &vz[r.clone()]);
    let (wx, wy, wz) = (&mut wx[r.clone()], &mut wy[r.clone()], &mut wz[r]);
    for i in 0..W {
        // No branch: u is 0 below ground and in calm air, and the gusts are finite.
        wx[i] = (dx * (1.0 + gu[i]) + -dy * gv[i]) * u[i] - vx[i];
        wy[i] = (dy * (1.0 + gu[i]) + dx * gv[i]) * u[i] - vy[i];
        wz[i] = gw[i] * u[i] - vz[i];
    }
}

/// Every node's force before the cables and spheres: its buoyancy less its
/// weight (the mass times `g`, before the inertia-only added mass is put in).
#[inline(always)]
fn start_forces(g: f64, buoyancy: &[f64], added: &[f64], mass: &mut [f64], fx: &mut [f64], fy: &mut [f64], fz: &mut [f64]) {
    let n = mass.len();
    let (buoyancy, added) = (&buoyancy[..n], &added[..n]);
    let (fx, fy, fz) = (&mut fx[..n], &mut fy[..n], &mut fz[..n]);
    for i in 0..n {
        fx[i] = 0.0;
        fy[i] = 0.0;
        fz[i] = buoyancy[i] - mass[i] * g;
        mass[i] += added[i];
    }
}

/// Forces over masses into `ax`, `ay`, `az` (one division per node).
#[inline(always)]
fn accelerations(mass: &[f64], fx: &[f64], fy: &[f64], fz: &[f64], ax: &mut [f64], ay: &mut [f64], az: &mut [f64]) {
    let n = mass.len();
    let (fx, fy, fz, ax, ay, az) = (&fx[..n], &fy[..n], &fz[..n], &mut ax[..n], &mut ay[..n], &mut az[..n]);
    for i in 0..n {
        let inv_m = 1.0 / mass[i];
        ax[i] = fx[i] * inv_m;
        ay[i] = fy[i] * inv_m;
        az[i] = fz[i] * inv_m;
    }
}

/// One component of every element's end-node data (see `cable_forces`):
/// differences of positions `node[0]` and velocities `node[1]`, and the mean
/// of the relative air `node[2]`, into `out`: the chain runs, then the lone
/// elements.
#[inline(always)]
fn gather_runs(runs: &[(usize, usize, usize)], el_nodes: &[(usize, usize)], node: [&[f64]; 3], out: [&mut [f64]; 3]) {
    let ([p, v, w], [dx, dv, rel]) = (node, out);
    for &(e0, len, a0) in runs.iter().filter(|r| r.1 > 1) {
        let (p, v, w) = (&p[a0..=a0 + len], &v[a0..=a0 + len], &w[a0..=a0 + len]);
        let (dx, dv, rel) = (&mut dx[e0..e0 + len], &mut dv[e0..e0 + len], &mut rel[e0..e0 + len]);
        map_chunks!(len, |j, W| gather_chunk::<W>(&mut dx[j..], &mut dv[j..], &mut rel[j..], &p[j..], &v[j..], &w[j..]));
    }
    for &(e0, _, _) in runs.iter().filter(|r| r.1 == 1) {
        let (a, b) = el_nodes[e0];
        dx[e0] = p[b] - p[a];
        dv[e0] = v[b] - v[a];
        rel[e0] = 0.5 * (w[a] + w[b]);
    }
}

/// One component of the elements' end forces `fa`, `fb` added to the nodes'
/// `f`, run by run in element order (see `cable_forces`).
#[inline(always)]
fn scatter_runs(runs: &[(usize, usize, usize)], el_nodes: &[(usize, usize)], fa: &[f64], fb: &[f64], f: &mut [f64]) {
    for &(e0, len, a0) in runs {
        if len == 1 {
            let (a, b) = el_nodes[e0];
            f[a] += fa[e0];
            f[b] += fb[e0];
            continue;
        }
        let f = &mut f[a0..=a0 + len];
        let (fa, fb) = (&fa[e0..e0 + len], &fb[e0..e0 + len]);
        f[0] += fa[0];
        in_chunks!(len - 1, |j, W| scatter_chunk::<W>(&mut f[j + 1..], &fb[j..], &fa[j + 1..]));
        f[len] += fb[len - 1];
    }
}

/// `W` elements of a chain run from its nodes (see `cable_forces`).
#[inline(always)]
fn gather_chunk<const W: usize>(dx: &mut [f64], dv: &mut [f64], rel: &mut [f64], p: &[f64], v: &[f64], w: &[f64]) {
    let (dx, dv, rel, p, v, w) = (&mut dx[..W], &mut dv[..W], &mut rel[..W], &p[..=W], &v[..=W], &w[..=W]);
    for j in 0..W {
        dx[j] = p[j + 1] - p[j];
        dv[j] = v[j + 1] - v[j];
        rel[j] = 0.5 * (w[j] + w[j + 1]);
    }
}

/// `W` inner nodes of a chain run: each gets its left element's B-end
/// force, then its right element's A-end force (see `cable_forces`).
#[inline(always)]
fn scatter_chunk<const W: usize>(f: &mut [f64], fb_left: &[f64], fa_right: &[f64]) {
    let (f, fb, fa) = (&mut f[..W], &fb_left[..W], &fa_right[..W]);
    for j in 0..W {
        f[j] = (f[j] + fb[j]) + fa[j];
    }
}
