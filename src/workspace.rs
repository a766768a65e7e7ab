//! Scratch buffers and caches of the right-hand side. A workspace is made
//! from a model, can be dropped and rebuilt between any two advances of the
//! simulator, and is never serialised. Its one result-bearing cache, the mean
//! wind's series about each node's last exact height, lives for one advance:
//! [`Workspace::begin`] starts it afresh, so a rollback re-steps bit for bit.

use crate::blocktree::{BlockTree, M3};
use crate::forcing::winch::Reach;
use crate::model::Model;
use crate::physics::cable::ElementBatch;

/// Scratch and caches for one model.
#[derive(Debug, Clone)]
pub struct Workspace {
    // Per global node, as structure of arrays (x, y, z): positions (fixed
    // nodes' set once), velocities, air velocity relative to the node, forces.
    pub(crate) pos: [Vec<f64>; 3],
    pub(crate) vel: [Vec<f64>; 3],
    pub(crate) rel_air: [Vec<f64>; 3],
    pub(crate) force: [Vec<f64>; 3],
    pub(crate) mass: Vec<f64>,
    pub(crate) wind_u: Vec<f64>,
    // Forces of each node load, in the model's load order.
    pub(crate) load_force: Vec<Vec<[f64; 3]>>,
    // Whether each node load had forces at the last evaluation (an idle
    // one's `load_force` is stale and not added).
    pub(crate) load_active: Vec<bool>,
    // Stiff parts −∂F/∂x, −∂F/∂v of each node load, per node (zero for a
    // load without one, so the solve may add them all).
    pub(crate) load_k: Vec<Vec<M3>>,
    pub(crate) load_c: Vec<Vec<M3>>,
    /// Per load, whether its stiffness is in the factored W (else its k is zero).
    pub(crate) load_stiff: Vec<bool>,
    // Current unstretched length of every cable [m], and the ratio its offsets scale by.
    pub(crate) cable_length_m: Vec<f64>,
    pub(crate) cable_offset_ratio: Vec<f64>,
    // Mean-wind series per node: height, its reciprocal and (z₀/h_g)^α at the
    // last exact value, for (h_g, α) of `u_cache_key`.
    pub(crate) u_cache_key: Option<(u64, u64)>,
    pub(crate) u_z0: Vec<f64>,
    pub(crate) u_inv_z0: Vec<f64>,
    pub(crate) u_r0: Vec<f64>,
    // The wind direction's unit vector for the direction's bits.
    pub(crate) direction_cache: (Option<u64>, [f64; 2]),
    // Gust over U per node at the evaluation's time (zero at the fixed ones).
    pub(crate) gust_now: [Vec<f64>; 3],
    pub(crate) elements: ElementBatch,
    // Linearly implicit solves: the block pattern (None if the cables close a
    // loop), each element's axial stiffness block, each free node's mass.
    pub(crate) tree: Option<BlockTree>,
    pub(crate) jac_k: Vec<M3>,
    pub(crate) jac_mass: Vec<f64>,
    pub(crate) jac_g: f64,
    pub(crate) jac_sx: Vec<f64>,
    pub(crate) jac_bv: Vec<f64>,
    // Per node the height of its lowest point above its own (a sphere's
    // radius; 0 elsewhere), and the extremes since the last reset.
    pub(crate) ground_offset_m: Vec<f64>,
    pub(crate) extremes: Extremes,
    // Each winch's line speed at the last evaluation.
    pub(crate) winch_speed_m_s: Vec<f64>,
    // Each winch's reach to the payload and to the desired point, made by
    // the evaluation's lengths for its drive rates.
    pub(crate) winch_reach: Vec<(Reach, Reach)>,
}

/// Extremes over every evaluation since [`Workspace::reset_extremes`] (an
/// advance resets them: they are over its steps' stages, the rejected
/// trial stages of the adaptive schemes included, so a bound on the
/// accepted states' extremes).
#[derive(Debug, PartialEq)]
pub struct Extremes {
    /// Per cable, its lowest element tension [N].
    pub cable_min_tension_n: Vec<f64>,
    /// Per cable, its highest element tension [N].
    pub cable_max_tension_n: Vec<f64>,
    /// Per cable, the lowest height of its nodes' lowest points [m].
    pub cable_min_clearance_m: Vec<f64>,
    /// The lowest height of any free node's lowest point [m].
    pub min_clearance_m: f64,
    /// Per winch, its largest line speed |l̇| [m/s].
    pub winch_peak_speed_m_s: Vec<f64>,
    /// Per winch, its largest power |T l̇| at the drum [W].
    pub winch_peak_power_w: Vec<f64>,
}

impl Clone for Extremes {
    fn clone(&self) -> Self {
        let Self { cable_min_tension_n, cable_max_tension_n, cable_min_clearance_m, min_clearance_m, winch_peak_speed_m_s, winch_peak_power_w } = self;
        Self {
            cable_min_tension_n: cable_min_tension_n.clone(),
            cable_max_tension_n: cable_max_tension_n.clone(),
            cable_min_clearance_m: cable_min_clearance_m.clone(),
            min_clearance_m: *min_clearance_m,
            winch_peak_speed_m_s: winch_peak_speed_m_s.clone(),
            winch_peak_power_w: winch_peak_power_w.clone(),
        }
    }
    /// In place: the simulator copies the extremes after every advance, and
    /// the derived `clone_from` would allocate five vectors each time (the
    /// destructuring makes a new field a compile error here).
    fn clone_from(&mut self, src: &Self) {
        let Self { cable_min_tension_n, cable_max_tension_n, cable_min_clearance_m, min_clearance_m, winch_peak_speed_m_s, winch_peak_power_w } = src;
        self.cable_min_tension_n.clone_from(cable_min_tension_n);
        self.cable_max_tension_n.clone_from(cable_max_tension_n);
        self.cable_min_clearance_m.clone_from(cable_min_clearance_m);
        self.min_clearance_m = *min_clearance_m;
        self.winch_peak_speed_m_s.clone_from(winch_peak_speed_m_s);
        self.winch_peak_power_w.clone_from(winch_peak_power_w);
    }
}

impl Extremes {
    fn new(cables: usize, winches: usize) -> Self {
        Self {
            cable_min_tension_n: vec![f64::INFINITY; cables],
            cable_max_tension_n: vec![f64::NEG_INFINITY; cables],
            cable_min_clearance_m: vec![f64::INFINITY; cables],
            min_clearance_m: f64::INFINITY,
            winch_peak_speed_m_s: vec![0.0; winches],
            winch_peak_power_w: vec![0.0; winches],
        }
    }
    fn reset(&mut self) {
        self.cable_min_tension_n.fill(f64::INFINITY);
        self.cable_max_tension_n.fill(f64::NEG_INFINITY);
        self.cable_min_clearance_m.fill(f64::INFINITY);
        self.min_clearance_m = f64::INFINITY;
        self.winch_peak_speed_m_s.fill(0.0);
        self.winch_peak_power_w.fill(0.0);
    }
}

impl Workspace {
    /// The buffers for `model`.
    pub fn new(model: &Model) -> Self {
        let (n, nf) = (model.n_nodes(), model.n_free());
        let zeros3 = || [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
        let mut pos = zeros3();
        for (i, p) in model.fixed_positions.iter().enumerate().skip(nf) {
            for k in 0..3 {
                pos[k][i] = p[k];
            }
        }
        let mut elements = ElementBatch::new(model.el_nodes.len());
        let mut e = 0;
        for c in &model.cables {
            for p in &c.props {
                (elements.ea[e], elements.cv[e], elements.df[e]) = (p.ea_n, p.damping_n_s_m, p.drag_factor_kg_m2);
                e += 1;
            }
        }
        Self {
            pos,
            vel: zeros3(),
            rel_air: zeros3(),
            force: zeros3(),
            mass: vec![0.0; n],
            wind_u: vec![0.0; n],
            load_force: model.loads.iter().map(|l| vec![[0.0; 3]; l.load().nodes().len()]).collect(),
            load_active: vec![true; model.loads.len()],
            load_k: model.loads.iter().map(|l| vec![[0.0; 9]; l.load().nodes().len()]).collect(),
            load_c: model.loads.iter().map(|l| vec![[0.0; 9]; l.load().nodes().len()]).collect(),
            load_stiff: vec![false; model.loads.len()],
            cable_length_m: model.cables.iter().map(|c| c.length_m).collect(),
            cable_offset_ratio: vec![1.0; model.cables.len()],
            u_cache_key: None,
            u_z0: vec![0.0; n],
            u_inv_z0: vec![0.0; n],
            u_r0: vec![0.0; n],
            direction_cache: (None, [1.0, 0.0]),
            gust_now: zeros3(),
            elements,
            tree: BlockTree::new(nf, model.el_nodes.iter().copied().filter(|&(a, b)| a < nf && b < nf)),
            jac_k: vec![[0.0; 9]; model.el_nodes.len()],
            jac_mass: vec![0.0; nf],
            jac_g: 0.0,
            jac_sx: vec![0.0; 3 * nf],
            jac_bv: vec![0.0; 3 * nf],
            ground_offset_m: {
                let mut off = vec![0.0; n];
                if let Some(g) = model.ground() {
                    use crate::model::NodeLoad;
                    for (&i, &o) in g.nodes().iter().zip(g.offsets_m()) {
                        off[i] = o;
                    }
                }
                off
            },
            extremes: Extremes::new(model.cables.len(), model.winches.len()),
            winch_speed_m_s: vec![0.0; model.winches.len()],
            winch_reach: vec![Default::default(); model.winches.len()],
        }
    }

    /// Forgets the extremes (see [`Extremes`]).
    pub fn reset_extremes(&mut self) {
        self.extremes.reset();
    }

    /// The extremes since the last reset.
    pub fn extremes(&self) -> &Extremes {
        &self.extremes
    }

    /// Starts an advance: forgets the mean-wind series, so that what follows
    /// depends on the state alone.
    pub fn begin(&mut self) {
        self.u_cache_key = None;
    }

    /// Tension of every element at the last evaluation, cable by cable in
    /// the model's order [N].
    pub fn element_tensions_n(&self) -> &[f64] {
        &self.elements.t
    }

    /// The element batch of the last evaluation (differences, lengths, tensions).
    pub fn elements(&self) -> &crate::physics::cable::ElementBatch {
        &self.elements
    }

    /// Every node's inertia at the last evaluation (bodies plus half of
    /// each adjacent element's rope, for the cable lengths then, plus the
    /// added mass) [kg].
    pub fn node_masses_kg(&self) -> &[f64] {
        &self.mass
    }

    /// Current unstretched length of every cable at the last evaluation [m].
    pub fn cable_lengths_m(&self) -> &[f64] {
        &self.cable_length_m
    }
}
