//! The assembled mechanical system: nodes (free or fixed, some carrying a
//! sphere), cables between them, winches that set cable lengths, the wind.
//! It implements the right-hand side of the paper's eq. 12 for every free node,
//! plus one integral state per winch controller. All buffers are made at set-up;
//! `rhs` allocates nothing.
//!
//! State layout: `y = [x | y | z | v_x | v_y | v_z | ∫(L_d − L) dt (per winch)]`, each
//! of the first six a run over the free nodes (structure of arrays, as the
//! evaluation's own arrays are: copies, not shuffles).
//! Free nodes come first in the global node numbering, fixed nodes after.

use crate::control::{self, Winch};
use crate::fastmath::{self, Arith, Fused, Plain, Simd, at_level, in_chunks, map_chunks};
use crate::blocktree::{BlockTree, M3};
use crate::integrate::{OdeSystem, ShiftedSolve};
use crate::params::{Controller, Environment, Turbulence, Wind};
use crate::physics::{
    cable::{Cable, ElementBatch},
    sphere,
};
use crate::wind::{
    mean,
    schedule::{GustPieces, Scratch},
    turbulence::GustField,
};
use nalgebra::Vector3;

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

/// A method `$name` that runs `$with::<Plain>`, or `$with::<Fused>` compiled
/// for AVX2+FMA or for AVX-512F (`fastmath::at_level`): the best level
/// `self.simd` allows and the CPU runs. `$with` is inlined into each build,
/// so its loops take the features.
macro_rules! simd_builds {
    ($(#[$doc:meta])* $vis:vis fn $name:ident(&mut self, $($arg:ident: $ty:ty),*) => $with:ident) => {
        $(#[$doc])*
        $vis fn $name(&mut self, $($arg: $ty),*) {
            match self.simd.usable() {
                Simd::Baseline => self.$with::<Plain>($($arg),*),
                level => at_level(level, #[inline(always)] || self.$with::<Fused>($($arg),*)),
            }
        }
    };
}

/// Lumped properties of a node beyond the cable mass it receives.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct NodeBody {
    /// Structural point mass [kg] (feels gravity).
    pub mass_kg: f64,
    /// Added (air) mass [kg]: inertia only.
    pub added_mass_kg: f64,
    /// Upward buoyancy [N].
    pub buoyancy_n: f64,
    /// Sphere diameter for drag [m]; 0 for no sphere.
    pub sphere_diameter_m: f64,
}

/// The system and its scratch buffers.
#[derive(Debug, Clone)]
pub struct System {
    /// Number of free nodes (the first `n_free` global nodes).
    pub n_free: usize,
    /// Cables. Their node lists and properties are read once, at
    /// construction; their lengths at every evaluation.
    pub cables: Vec<Cable>,
    /// Winches (each drives one cable's length).
    pub winches: Vec<Winch>,
    /// Node whose distance to the winches the controller measures (the payload).
    pub measured_node: usize,
    /// Winch PID gains and switch (tunable).
    pub controller: Controller,
    /// Gravity and air.
    pub env: Environment,
    /// Mean wind (tunable).
    pub wind: Wind,
    /// Whether the wind has switched on (set between steps by the simulator,
    /// so a step never straddles the onset).
    pub wind_active: bool,
    /// Gust field, when turbulence is on (boxed: a renewal lends it out and
    /// back, and it is 5 kB).
    pub gusts: Option<Box<GustField>>,
    /// The gusts in time: cubic pieces per node (see `wind::schedule`).
    pub gust_pieces: GustPieces,
    /// Finest interval of the gust pieces [s].
    pub gust_interval_s: f64,
    /// Evaluate the gust sums at every evaluation instead (the continuous
    /// field: slow, for studies of the pieces' accuracy).
    pub gust_exact: bool,
    /// The gradient wind's run ∫ U_g dt since the onset [m] at time
    /// `wind_run_t_s`, set by the simulator before each integrator call
    /// (which may take many steps: the run at other times is linear in t).
    pub wind_run_m: f64,
    /// Time at which `wind_run_m` holds [s].
    pub wind_run_t_s: f64,
    /// Lower bound of a cable's unstretched length as a fraction of its initial length.
    pub min_length_fraction: f64,
    /// Highest instruction-set level the hot loops may use (the best the CPU
    /// has, by default; lowered to what it has at each call). The levels
    /// agree to rounding: `Avx2Fma` and `Avx512` bit for bit, `Baseline`
    /// (no FMA) to a few ulp.
    pub simd: Simd,
    // Scratch, per global node, as structure of arrays (x, y, z): positions
    // (fixed nodes' set once), velocities, air velocity relative to the node, forces.
    pos: [Vec<f64>; 3],
    vel: [Vec<f64>; 3],
    rel_air: [Vec<f64>; 3],
    force: [Vec<f64>; 3],
    mass: Vec<f64>,
    // The lumped bodies per node (structural mass, buoyancy, added mass), and
    // (node, diameter) of every sphere: the `bodies` given to `new`, in the
    // layouts the loops read.
    body_mass_kg: Vec<f64>,
    body_buoyancy_n: Vec<f64>,
    body_added_mass_kg: Vec<f64>,
    spheres: Vec<(usize, f64)>,
    sphere_force: Vec<[f64; 3]>,
    wind_u: Vec<f64>,
    // Mean-wind cache per node: height, its reciprocal and (z₀/h_g)^α at the last exact value.
    u_cache_key: Option<(u64, u64)>,
    u_z0: Vec<f64>,
    u_inv_z0: Vec<f64>,
    u_r0: Vec<f64>,
    direction_cache: (Option<u64>, [f64; 2]),
    // Gust over U per node at the evaluation's time (zero at the fixed
    // ones), from the free nodes' positions along the wind ξ; mean speeds,
    // references and starting samples of the free nodes at a renewal of
    // the pieces.
    gust_now: [Vec<f64>; 3],
    gust_xi: Vec<f64>,
    gust_u: Vec<f64>,
    gust_scratch: Scratch,
    gust_ref: Vec<f64>,
    // End nodes (A, B) of every element of every cable, in order, and scratch per element.
    el_nodes: Vec<(usize, usize)>,
    // (first element, count, first A node) of each run of elements along a
    // chain of consecutive nodes (A = B of the previous, B = A + 1), in order.
    el_runs: Vec<(usize, usize, usize)>,
    elements: ElementBatch,
    // Per element its share of its cable's length; per cable its first
    // element, and (one row of n per cable) the mass per metre of its length
    // it lumps at every node [kg/m]: dense rows, whose sums vectorise (a
    // sparse list of the lumps is fewer operations but a chain of
    // read-modify-writes through memory, slower).
    el_share: Vec<f64>,
    cable_first_element: Vec<usize>,
    cable_mass_per_m: Vec<f64>,
    // Linearly implicit solves: the block pattern (None if the cables close a
    // loop), each element's axial stiffness block, each free node's mass.
    tree: Option<BlockTree>,
    jac_k: Vec<M3>,
    jac_mass: Vec<f64>,
    jac_g: f64,
    jac_sx: Vec<f64>,
    jac_bv: Vec<f64>,
}

impl System {
    /// A system of `bodies` (free ones first, then `fixed` positions for the
    /// rest), `cables` and `winches`. Wind starts calm, controller off.
    pub fn new(n_free: usize, bodies: Vec<NodeBody>, fixed: &[Vector3<f64>], cables: Vec<Cable>, env: Environment) -> Self {
        let n = bodies.len();
        assert_eq!(n, n_free + fixed.len(), "every fixed node needs a position");
        let zeros3 = || [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
        let mut pos = zeros3();
        for (i, f) in fixed.iter().enumerate() {
            for k in 0..3 {
                pos[k][n_free + i] = f[k];
            }
        }
        let n_elements = cables.iter().map(Cable::elements).sum();
        let el_nodes: Vec<(usize, usize)> = cables.iter().flat_map(|c| c.nodes.windows(2).map(|w| (w[0], w[1]))).collect();
        let tree = BlockTree::new(n_free, el_nodes.iter().copied().filter(|&(a, b)| a < n_free && b < n_free));
        // The element properties do not change: set once. Half of each
        // element's mass goes to either end, in proportion to the length.
        let mut elements = ElementBatch::new(n_elements);
        let (mut el_share, mut cable_first_element, mut cable_mass_per_m) = (Vec::new(), Vec::new(), Vec::new());
        for c in &cables {
            cable_first_element.push(el_share.len());
            let mut per_m = vec![0.0; n];
            for ((p, &share), w) in c.props.iter().zip(&c.share).zip(c.nodes.windows(2)) {
                let e = el_share.len();
                (elements.ea[e], elements.cv[e], elements.df[e]) = (p.ea_n, p.damping_n_s_m, p.drag_factor_kg_m2);
                el_share.push(share);
                let half = 0.5 * p.mass_per_length_kg_m * share;
                per_m[w[0]] += half;
                per_m[w[1]] += half;
            }
            cable_mass_per_m.extend(per_m);
        }
        cable_first_element.push(el_share.len());
        let spheres: Vec<(usize, f64)> = bodies[..n_free].iter().enumerate().filter(|(_, b)| b.sphere_diameter_m > 0.0).map(|(i, b)| (i, b.sphere_diameter_m)).collect();
        Self {
            n_free,
            cables,
            winches: Vec::new(),
            measured_node: 0,
            controller: Controller { enabled: false, ..Controller::default() },
            env,
            wind: Wind { speed_m_s: 0.0, ..Wind::default() },
            wind_active: false,
            gusts: None,
            gust_pieces: GustPieces::default(),
            gust_interval_s: Turbulence::default().sample_interval_s,
            gust_exact: false,
            wind_run_m: 0.0,
            wind_run_t_s: 0.0,
            min_length_fraction: 0.05,
            simd: Simd::detect(),
            pos,
            vel: zeros3(),
            rel_air: zeros3(),
            force: zeros3(),
            mass: vec![0.0; n],
            body_mass_kg: bodies.iter().map(|b| b.mass_kg).collect(),
            body_buoyancy_n: bodies.iter().map(|b| b.buoyancy_n).collect(),
            body_added_mass_kg: bodies.iter().map(|b| b.added_mass_kg).collect(),
            sphere_force: vec![[0.0; 3]; spheres.len()],
            spheres,
            wind_u: vec![0.0; n],
            u_cache_key: None,
            u_z0: vec![0.0; n],
            u_inv_z0: vec![0.0; n],
            u_r0: vec![0.0; n],
            direction_cache: (None, [1.0, 0.0]),
            gust_now: zeros3(),
            gust_xi: vec![0.0; n_free],
            gust_u: vec![0.0; n_free],
            gust_scratch: Scratch::new(n_free),
            gust_ref: vec![0.0; 2 * n_free],
            jac_k: vec![[0.0; 9]; el_nodes.len()],
            el_runs: chain_runs(&el_nodes),
            el_nodes,
            elements,
            el_share,
            cable_first_element,
            cable_mass_per_m,
            tree,
            jac_mass: vec![0.0; n_free],
            jac_g: 0.0,
            jac_sx: vec![0.0; 3 * n_free],
            jac_bv: vec![0.0; 3 * n_free],
        }
    }

    /// Total number of nodes, free and fixed.
    pub fn n_nodes(&self) -> usize {
        self.mass.len()
    }

    /// Position of fixed node `i` (i ≥ n_free) [m].
    pub fn fixed_position(&self, i: usize) -> Vector3<f64> {
        Vector3::new(self.pos[0][i], self.pos[1][i], self.pos[2][i])
    }

    /// Positions of all nodes in state `y` (fixed ones included) [m].
    pub fn node_positions(&self, y: &[f64]) -> Vec<Vector3<f64>> {
        (0..self.n_nodes()).map(|i| if i < self.n_free { node(y, self.n_free, i) } else { self.fixed_position(i) }).collect()
    }

    /// Sets each winch-driven cable's length from the payout, the controller
    /// and state `y` (for outputs: an evaluation does it itself).
    pub fn set_winch_lengths(&mut self, y: &[f64]) {
        self.apply_winches(y, None);
    }

    /// Sets each winch-driven cable's length from the payout, the controller and
    /// the state; returns nothing but writes the integral rates when asked.
    fn apply_winches(&mut self, y: &[f64], mut integral_rate: Option<&mut [f64]>) {
        let n_i = 6 * self.n_free;
        let m = self.measured_node;
        let (p, v) = (node(y, self.n_free, m), node_velocity(y, self.n_free, m));
        for (j, w) in self.winches.iter().enumerate() {
            let (l, ldot) = control::distance_and_rate(&w.position, &p, &v);
            let e = w.desired_distance_m - l;
            let mut length = w.base_length_m + w.payout_m;
            if self.controller.enabled {
                length += control::correction_m(&self.controller, e, -ldot, y[n_i + j]);
            }
            self.cables[w.cable].length_m = length.max(self.min_length_fraction * w.base_length_m);
            if let Some(r) = integral_rate.as_deref_mut() {
                r[j] = if self.controller.enabled { e } else { 0.0 };
            }
        }
    }

    simd_builds! {
        /// Renews the gust pieces that end at time `t` (all, when there are
        /// none, starting at `t`), with the nodes of state `y`, taken
        /// `lead_s` ≥ 0 before `t` and moved on by their velocities to `t`,
        /// as their references; the finest piece
        /// before `t` is kept for the evaluations up to `t` (see
        /// [`GustPieces`]). `eps` [s] is its tolerance on times. The
        /// integrators call it through [`OdeSystem::prepare_step`].
        pub fn renew_gusts(&mut self, t: f64, y: &[f64], lead_s: f64, eps: f64) => renew_gusts_with
    }

    #[inline(always)]
    fn renew_gusts_with<A: Arith>(&mut self, t: f64, y: &[f64], lead_s: f64, eps: f64) {
        let Some(field) = self.gusts.take() else { return };
        let (mut pieces, mut scratch) = (std::mem::take(&mut self.gust_pieces), std::mem::take(&mut self.gust_scratch));
        let nf = self.n_free;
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
            let [dx, dy] = self.wind_direction();
            let np = 3 * nf;
            for i in 0..nf {
                let at = |k: usize| y[k * nf + i] + lead_s * y[np + k * nf + i];
                (self.gust_ref[i], self.gust_ref[nf + i]) = (at(0) * dx + at(1) * dy, at(2));
            }
            let ug = self.gradient_speed();
            mean::speeds_with::<A>(&self.wind, ug, &self.gust_ref[nf..2 * nf], &mut self.gust_u[..nf]);
            let run = self.wind_run_at(t);
            let finest = self.finest_gust_interval_s(&field, y, run, ug, [dx, dy]);
            for (g, group) in field.groups().iter().enumerate().skip(first) {
                let (end, continues) = pieces.open(g, t, finest * group.multiple as f64, eps, &self.gust_ref, &mut scratch);
                if !continues {
                    self.sample_gusts_with::<A>(&field, g, run, &mut scratch.start);
                }
                self.sample_gusts_with::<A>(&field, g, run + ug * (end - t), &mut pieces.groups[g].end);
                pieces.join(g, &mut scratch);
            }
        }
        (self.gust_pieces, self.gust_scratch, self.gusts) = (pieces, scratch, Some(field));
    }

    /// The finest pieces' interval [s] for state `y` when the gradient wind
    /// `ug` along `dir` has run `run_m` (`gust_u` holding the mean speeds at
    /// the nodes):
    /// `gust_interval_s`, shortened to whole milliseconds so that over one
    /// piece the shortest wave turns by at most `GUST_TURN_RAD` in the
    /// gradient wind, and moves by at most `GUST_SHIFT_RAD` past a node. (A
    /// renewal ahead of the piece's start predicts the references there, so
    /// the lead adds only second-order displacement.) The
    /// second bound matters in long runs: the travel U(h)/U_g·run shears the
    /// frozen field, so that a node moving up or down sweeps through it at
    /// (dr/dh)·run·ḣ, which grows with the run (after an hour at 10 m/s, 100
    /// m of travel per metre of height at a 43 m node), and the pieces carry
    /// a node's displacement to first order only. (Coarser groups have longer
    /// pieces but proportionally longer waves: the same bound holds for them.)
    fn finest_gust_interval_s(&self, field: &GustField, y: &[f64], run_m: f64, ug: f64, [dx, dy]: [f64; 2]) -> f64 {
        if ug <= 0.0 {
            return self.gust_interval_s;
        }
        let omega = field.max_wave_number();
        let (nf, np) = (self.n_free, 3 * self.n_free);
        let mut sweep: f64 = 0.0;
        for i in 0..nf {
            let (h, u) = (y[2 * nf + i], self.gust_u[i]);
            if u > 0.0 {
                let v = [y[np + i], y[np + nf + i], y[np + 2 * nf + i]];
                sweep = sweep.max((v[0] * dx + v[1] * dy - self.travel_shear(h, u / ug) * run_m * v[2]).abs());
            }
        }
        let limit = (GUST_TURN_RAD / (omega * ug)).min(GUST_SHIFT_RAD / (omega * sweep));
        self.gust_interval_s.min((limit * 1e3).floor().max(1.0) * 1e-3)
    }

    /// Samples band group `g` of `field` at every free node's reference
    /// (`gust_ref`, mean speed `gust_u`) when the gradient wind has run `run_m`.
    #[inline(always)]
    fn sample_gusts_with<A: Arith>(&self, field: &GustField, g: usize, run_m: f64, out: &mut [f64]) {
        let ug = self.gradient_speed();
        let chunks = field.groups()[g].chunks.clone();
        let nf = self.n_free;
        for (i, ((&xi, &h), &u)) in self.gust_ref[..nf].iter().zip(&self.gust_ref[nf..]).zip(&self.gust_u).enumerate() {
            let quantities = if u > 0.0 {
                let r = u / ug;
                // Frozen-field travel U(h)/U_g times the gradient wind's run; at a
                // fixed point s moves at −U(h), and ∂s/∂h = −(dr/dh)·run.
                let dr_dh = self.travel_shear(h, r);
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

    /// The gradient wind's run ∫ U_g dt since the onset at time `t` [m].
    fn wind_run_at(&self, t: f64) -> f64 {
        self.wind_run_m + self.gradient_speed() * (t - self.wind_run_t_s)
    }

    /// d(U/U_g)/dh of the power law at height `h` where U/U_g = `r` [1/m]:
    /// how fast the frozen field's travel shears with height (zero above the
    /// gradient height; near the ground as at 1 m).
    fn travel_shear(&self, h: f64, r: f64) -> f64 {
        if h < self.wind.gradient_height_m { self.wind.exponent * r / h.max(1.0) } else { 0.0 }
    }

    /// The gust over U at every node at time `t` into `gust_now`: from the
    /// pieces, or from the sums themselves when `gust_exact`. Needs the mean
    /// speeds of this evaluation in `wind_u`.
    #[inline(always)]
    fn gusts_now<A: Arith>(&mut self, t: f64) {
        let nf = self.n_free;
        let (ug, [dx, dy]) = (self.gradient_speed(), self.wind_direction());
        match &self.gusts {
            Some(field) if self.wind_active && self.gust_exact => {
                let run = self.wind_run_at(t);
                for i in 0..nf {
                    let (u, x) = (self.wind_u[i], self.pos[0][i] * dx + self.pos[1][i] * dy);
                    let g = if u > 0.0 { field.sums_with::<A>(x, self.pos[2][i], u / ug * run) } else { [0.0; 3] };
                    for (now, g) in self.gust_now.iter_mut().zip(g) {
                        now[i] = g;
                    }
                }
            }
            Some(_) if self.wind_active => {
                let (px, py, pz) = (&self.pos[0][..nf], &self.pos[1][..nf], &self.pos[2][..nf]);
                for (xi, (x, y)) in self.gust_xi.iter_mut().zip(px.iter().zip(py)) {
                    *xi = x * dx + y * dy;
                }
                self.gust_pieces.eval(self.simd.usable(), t, [&self.gust_xi, pz], self.gust_now.each_mut().map(|g| &mut g[..nf]));
            }
            _ => self.gust_now.iter_mut().for_each(|g| g[..nf].fill(0.0)),
        }
    }

    /// [`mean::direction`], recomputed only when the direction changes (it is
    /// a sine and a cosine per evaluation otherwise).
    fn wind_direction(&mut self) -> [f64; 2] {
        let key = self.wind.direction_deg.to_bits();
        if self.direction_cache.0 != Some(key) {
            self.direction_cache = (Some(key), mean::direction(&self.wind));
        }
        self.direction_cache.1
    }

    /// Gradient wind speed in effect [m/s]: zero until the wind is active.
    pub fn gradient_speed(&self) -> f64 {
        if self.wind_active { self.wind.speed_m_s } else { 0.0 }
    }

    /// The mass of every node (bodies plus half of each adjacent element, for
    /// the current cable lengths; added mass not yet included) [kg], and each
    /// element's unstretched length into the batch. The lumping per metre of
    /// cable is made once, in `new`; here it is scaled by the lengths.
    #[inline(always)]
    fn element_props_and_masses(&mut self) {
        let n = self.n_nodes();
        let mass = &mut self.mass[..n];
        mass.copy_from_slice(&self.body_mass_kg);
        for ((c, e), per_m) in self.cables.iter().zip(self.cable_first_element.windows(2)).zip(self.cable_mass_per_m.chunks_exact(n)) {
            let l = c.length_m;
            scale_into(&mut self.elements.lu[e[0]..e[1]], &self.el_share[e[0]..e[1]], l);
            add_scaled(mass, per_m, l);
        }
    }

    /// Mean wind speed at every node into `wind_u`: exactly (polynomial
    /// power) where a node moved more than 1e-3 of its height since the last
    /// exact value, else from that value by the binomial series of
    /// (1 + δz/z₀)^α to fourth order (truncation below a rounding for
    /// exponents up to ~1). The simulator resets the cache at every advance,
    /// so a rollback re-steps bit for bit.
    #[inline(always)]
    fn mean_speeds<A: Arith>(&mut self, ug: f64) {
        // |δz/z₀| up to which the series is used: its first omitted term,
        // C(α, 5)·1e-15 ≈ 2.5e-17 for α = 0.19, is below a rounding.
        const NEAR: f64 = 1e-3;
        let n = self.n_nodes();
        let (hg, alpha) = (self.wind.gradient_height_m, self.wind.exponent);
        let key = (hg.to_bits(), alpha.to_bits());
        if self.u_cache_key != Some(key) {
            self.u_cache_key = Some(key);
            self.u_z0.fill(0.0);
        }
        let c1 = alpha;
        let c2 = c1 * (alpha - 1.0) / 2.0;
        let c3 = c2 * (alpha - 2.0) / 3.0;
        let c4 = c3 * (alpha - 3.0) / 4.0;
        let (z, z0, inv_z0, r0, u) = (&self.pos[2][..n], &mut self.u_z0[..n], &mut self.u_inv_z0[..n], &mut self.u_r0[..n], &mut self.wind_u[..n]);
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

    /// Forgets the cached mean-wind values (see `mean_speeds`), so that the
    /// next evaluations depend on the state alone.
    pub fn reset_caches(&mut self) {
        self.u_cache_key = None;
    }

    simd_builds! {
        /// Evaluates every force for state `y` at time `t`, writing dy/dt. The
        /// wind onset is a step boundary (the simulator sees to it); the gusts
        /// follow their cubic pieces in `t`, renewed before each step that
        /// would pass the finest one's end (`prepare_step`).
        /// The whole right-hand side is built for each level: every loop in it
        /// (gathers, element and node maps) gets that level's vectors (the
        /// AVX-512 build has the AVX2 build's arithmetic, 8 lanes wide).
        fn evaluate(&mut self, t: f64, y: &[f64], dy: &mut [f64]) => evaluate_with
    }

    #[inline(always)]
    fn evaluate_with<A: Arith>(&mut self, t: f64, y: &[f64], dy: &mut [f64]) {
        let (nf, n) = (self.n_free, self.n_nodes());
        let (np, n_i) = (3 * nf, 6 * nf);
        {
            let [px, py, pz] = &mut self.pos;
            let [vx, vy, vz] = &mut self.vel;
            let (px, py, pz, vx, vy, vz) = (&mut px[..nf], &mut py[..nf], &mut pz[..nf], &mut vx[..nf], &mut vy[..nf], &mut vz[..nf]);
            for (k, (p, v)) in [px, py, pz].into_iter().zip([vx, vy, vz]).enumerate() {
                p.copy_from_slice(&y[k * nf..][..nf]);
                v.copy_from_slice(&y[np + k * nf..][..nf]);
            }
        }
        self.apply_winches(y, Some(&mut dy[n_i..]));
        self.element_props_and_masses();

        let g = self.env.gravity_m_s2;
        let [dx, dyw] = self.wind_direction();
        let ug = self.gradient_speed();
        self.mean_speeds::<A>(ug);
        self.gusts_now::<A>(t);
        {
            let [wx, wy, wz] = &mut self.rel_air;
            let [vx, vy, vz] = &self.vel;
            let [gu, gv, gw] = &self.gust_now;
            relative_air([dx, dyw], &self.wind_u[..n], [&gu[..n], &gv[..n], &gw[..n]], [&vx[..n], &vy[..n], &vz[..n]], [&mut wx[..n], &mut wy[..n], &mut wz[..n]]);
            let [fx, fy, fz] = &mut self.force;
            start_forces(g, &self.body_buoyancy_n[..n], &self.body_added_mass_kg[..n], &mut self.mass[..n], &mut fx[..n], &mut fy[..n], &mut fz[..n]);
        }
        self.cable_forces::<A>();
        for (&(i, _), f) in self.spheres.iter().zip(&self.sphere_force) {
            for (force, f) in self.force.iter_mut().zip(f) {
                force[i] += f;
            }
        }
        // dy: the velocities, and the accelerations written straight into it.
        let (dp, dv) = dy[..2 * np].split_at_mut(np);
        dp.copy_from_slice(&y[np..2 * np]);
        let (ax, rest) = dv.split_at_mut(nf);
        let (ay, az) = rest.split_at_mut(nf);
        let [fx, fy, fz] = &self.force;
        accelerations(&self.mass[..nf], &fx[..nf], &fy[..nf], &fz[..nf], ax, ay, az);
    }

    /// Gathers every cable element's end-node data, computes all element
    /// forces in one batch, and scatters them back (in the cables' order, so
    /// the sums are those of the element-by-element loop). Chain runs are
    /// handled as contiguous slices, one pass per component.
    #[inline(always)]
    fn cable_forces<A: Arith>(&mut self) {
        let el = &mut self.elements;
        // Along a chain run element j joins nodes a₀ + j and a₀ + j + 1: the
        // differences are of neighbouring entries of contiguous slices.
        for k in 0..3 {
            gather_runs(&self.el_runs, &self.el_nodes, [&self.pos[k], &self.vel[k], &self.rel_air[k]], [&mut el.dx[k], &mut el.dv[k], &mut el.rel[k]]);
        }
        el.forces_with::<A>();
        // The spheres' drag while the elements' long chains of square roots
        // and divisions finish; it is added after the elements, as the sums
        // have always been made.
        let (rho, mu) = (self.env.air_density_kg_m3, self.env.air_viscosity_pa_s);
        for (&(i, d), f) in self.spheres.iter().zip(&mut self.sphere_force) {
            let rel = Vector3::new(self.rel_air[0][i], self.rel_air[1][i], self.rel_air[2][i]);
            *f = sphere::drag_force(&rel, d, rho, mu).into();
        }
        // In element order; along a run an inner node gets its left element's
        // B-end force, then its right element's A-end force, as element by element.
        for k in 0..3 {
            scatter_runs(&self.el_runs, &self.el_nodes, &el.fa[k], &el.fb[k], &mut self.force[k]);
        }
    }

    /// Refreshes the cable tensions and lengths for state `y` (for outputs;
    /// the evaluations of a step leave the tensions in the batch only).
    pub fn observe(&mut self, t: f64, y: &[f64], scratch: &mut [f64]) {
        self.evaluate(t, y, scratch);
        let mut e = 0;
        for c in &mut self.cables {
            let n = c.tension_n.len();
            c.tension_n.copy_from_slice(&self.elements.t[e..e + n]);
            e += n;
        }
    }

    /// Net force on each free node at rest in still air for state `y` [N]: the
    /// static residual, zero at an equilibrium.
    pub fn static_residual(&mut self, y: &[f64]) -> Vec<Vector3<f64>> {
        let mut dy = vec![0.0; self.dim()];
        let mut y0 = y.to_vec();
        y0[3 * self.n_free..6 * self.n_free].fill(0.0); // the velocities
        let saved = self.wind_active;
        self.wind_active = false;
        self.evaluate(0.0, &y0, &mut dy);
        self.wind_active = saved;
        (0..self.n_free).map(|i| node_velocity(&dy, self.n_free, i) * self.mass[i]).collect()
    }

    /// Total mechanical energy [J]: kinetic (with added mass) + elastic +
    /// gravitational − buoyancy work, for state `y` with the cable lengths it implies.
    pub fn mechanical_energy_j(&mut self, y: &[f64]) -> f64 {
        self.apply_winches(y, None);
        self.element_props_and_masses();
        let g = self.env.gravity_m_s2;
        let pos = self.node_positions(y);
        let mut e = 0.0;
        for (i, p) in pos.iter().enumerate() {
            e += (self.mass[i] * g - self.body_buoyancy_n[i]) * p.z;
            if i < self.n_free {
                let v = node_velocity(y, self.n_free, i);
                let v2 = v.x.powi(2) + v.y.powi(2) + v.z.powi(2);
                e += 0.5 * (self.mass[i] + self.body_added_mass_kg[i]) * v2;
            }
        }
        e + self.cables.iter().map(|c| c.elastic_energy_j(&pos)).sum::<f64>()
    }
}

impl OdeSystem for System {
    fn dim(&self) -> usize {
        6 * self.n_free + self.winches.len()
    }
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) {
        self.evaluate(t, y, dy);
    }
    /// Renews the gust pieces when the step would pass the end of the
    /// finest one (from the nodes at the step's start, moved on by their
    /// velocities to that end), or starts them; a step may then go up to the new end, or a hair
    /// (`eps`) past it, where the cubic goes on smoothly: an importer's
    /// accumulated time, a hair off the pieces' grid, must not leave a
    /// sliver step.
    fn prepare_step(&mut self, t: f64, t_want: f64, y: &[f64]) -> f64 {
        if self.gusts.is_none() || !self.wind_active {
            return f64::INFINITY;
        }
        let eps = 1e-12 * t.abs().max(1.0);
        let p = &self.gust_pieces;
        if !p.is_active() {
            self.renew_gusts(t, y, 0.0, eps);
        } else if t_want > p.next_event_s() + eps && t >= p.previous_end_s() - eps {
            let t0 = p.next_event_s();
            self.renew_gusts(t0, y, (t0 - t).max(0.0), eps);
        }
        self.gust_pieces.next_event_s() + eps
    }
}

/// Position of free node `i` in state `y` of a system of `n_free` free nodes.
#[inline]
pub fn node(y: &[f64], n_free: usize, i: usize) -> Vector3<f64> {
    Vector3::new(y[i], y[n_free + i], y[2 * n_free + i])
}

/// Velocity of free node `i` in state `y` of a system of `n_free` free nodes.
#[inline]
pub fn node_velocity(y: &[f64], n_free: usize, i: usize) -> Vector3<f64> {
    node(&y[3 * n_free..], n_free, i)
}

/// The stiff part of the system is the axial elasticity and damping of the
/// elements: J holds exactly those (taut elements only), ∂(EA ε + C_v l̇)/∂(x, v),
/// with the element's geometric stiffness T/l across its axis. With
/// y = (x, v, ∫e), W = I − gJ reduces to the SPD block system
/// (M + g C + g² S) k_v = M b_v − g S b_x, k_x = b_x + g k_v, on the cables'
/// tree of nodes: O(n). Drag, weight, spheres and the controller stay out of J.
impl ShiftedSolve for System {
    fn factor_shifted(&mut self, y: &[f64], g: f64) -> bool {
        let nf = self.n_free;
        self.apply_winches(y, None);
        self.element_props_and_masses();
        let Some(tree) = self.tree.as_mut() else { return false };
        tree.clear();
        for i in 0..nf {
            let m = self.mass[i] + self.body_added_mass_kg[i];
            self.jac_mass[i] = m;
            tree.add_diag(i, &[m, 0.0, 0.0, 0.0, m, 0.0, 0.0, 0.0, m]);
        }
        let at = |i: usize| -> Vector3<f64> { if i < nf { node(y, nf, i) } else { Vector3::new(self.pos[0][i], self.pos[1][i], self.pos[2][i]) } };
        let mut e = 0;
        for c in &self.cables {
            for (j, props) in c.props.iter().enumerate() {
                let (a, b) = self.el_nodes[e];
                let d = at(b) - at(a);
                let (l, lu) = (d.norm(), c.element_length_m(j));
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
                self.jac_k[e] = k;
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
        self.jac_g = g;
        tree.factor()
    }

    fn solve_shifted(&mut self, b: &mut [f64]) {
        let nf = self.n_free;
        let np = 3 * nf;
        let g = self.jac_g;
        // S b_x, element by element (fixed nodes have no displacement), node
        // by node as the tree's blocks are.
        let sx = &mut self.jac_sx;
        sx.fill(0.0);
        for (e, &(a, bn)) in self.el_nodes.iter().enumerate() {
            let k = &self.jac_k[e];
            let xa = if a < nf { [b[a], b[nf + a], b[2 * nf + a]] } else { [0.0; 3] };
            let xb = if bn < nf { [b[bn], b[nf + bn], b[2 * nf + bn]] } else { [0.0; 3] };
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
        let bv = &mut self.jac_bv;
        for i in 0..nf {
            for r in 0..3 {
                bv[3 * i + r] = self.jac_mass[i] * b[np + r * nf + i] - g * sx[3 * i + r];
            }
        }
        self.tree.as_ref().expect("factored").solve(bv);
        for i in 0..nf {
            for r in 0..3 {
                b[np + r * nf + i] = bv[3 * i + r];
                b[r * nf + i] += g * bv[3 * i + r];
            }
        }
        // The controller integrals are outside J: their rows of W are the identity.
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

/// Splits the element list into runs along chains of consecutive nodes:
/// within a run element j joins nodes a₀ + j and a₀ + j + 1.
fn chain_runs(el_nodes: &[(usize, usize)]) -> Vec<(usize, usize, usize)> {
    let mut runs: Vec<(usize, usize, usize)> = Vec::new();
    for (e, &(a, b)) in el_nodes.iter().enumerate() {
        let extend = match runs.last() {
            Some(&(e0, len, a0)) => b == a + 1 && el_nodes[e0].1 == a0 + 1 && e == e0 + len && a == a0 + len,
            None => false,
        };
        match runs.last_mut() {
            Some(run) if extend => run.1 += 1,
            _ => runs.push((e, 1, a)),
        }
    }
    runs
}
