//! What the antenna is: nodes, cables, bodies, loads and winch positions,
//! immutable once built. It knows nothing of the wind, the controller, the
//! clock or FMI; the forcing is passed to the right-hand side per call
//! ([`crate::rhs`]), and its scratch lives in a [`crate::workspace::Workspace`].
//!
//! Free nodes come first in the global node numbering, fixed nodes after.

pub mod ground;
pub mod layout;
pub mod loads;
pub mod spheres;

pub use layout::StateLayout;
pub use loads::{LoadKind, NodeLoad, NodeView};
pub use ground::Ground;
pub use spheres::Spheres;

use crate::params::Environment;
use crate::physics::cable::Cable;
use nalgebra::Vector3;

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

/// One winch: the tether it drives and where it stands (what it aims for,
/// the desired point, is forcing: [`crate::forcing::Pointing`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Winch {
    /// Index of the driven cable in the model.
    pub cable: usize,
    /// Ground position of the winch drum [m].
    pub position: Vector3<f64>,
    /// Unstretched tether length of the initial equilibrium l_u0 [m].
    pub base_length_m: f64,
}

/// The assembled, immutable model.
#[derive(Debug, Clone)]
pub struct Model {
    /// Where each node's position and velocity live in the state.
    pub layout: StateLayout,
    /// Positions of every node; only the fixed ones' (index ≥ free nodes) are read [m].
    pub fixed_positions: Vec<Vector3<f64>>,
    /// Cables: topology, element properties, length shares and the length
    /// each starts with (the leash keeps it; winches set the tethers').
    pub cables: Vec<Cable>,
    /// Winches (each drives one cable's length).
    pub winches: Vec<Winch>,
    /// Node whose distance to the winches the controller measures (the payload).
    pub measured_node: usize,
    /// Gravity and air.
    pub env: Environment,
    /// Lower bound of a cable's unstretched length as a fraction of its base length.
    pub min_length_fraction: f64,
    /// Per node: structural mass [kg], buoyancy [N], added mass [kg].
    pub body_mass_kg: Vec<f64>,
    /// See `body_mass_kg`.
    pub body_buoyancy_n: Vec<f64>,
    /// See `body_mass_kg`.
    pub body_added_mass_kg: Vec<f64>,
    /// Node loads, evaluated in this order after the cable elements.
    pub loads: Vec<LoadKind>,
    /// Whether any load has a stiff part (ROS2's solves take it in).
    pub stiff_loads: bool,
    /// The winch limits, when on: each winch's offset from the law is then
    /// a state ([`StateLayout::drive_run`]).
    pub drive: Option<crate::params::WinchDrive>,
    /// End nodes (A, B) of every element of every cable, in order.
    pub el_nodes: Vec<(usize, usize)>,
    /// (first element, count, first A node) of each run of elements along a
    /// chain of consecutive nodes (A = B of the previous, B = A + 1), in order.
    pub el_runs: Vec<(usize, usize, usize)>,
    /// Per element its share of its cable's length.
    pub el_share: Vec<f64>,
    /// Per element the length it holds beyond its share and its shortest
    /// length [m] (see [`Cable`]); both empty when no cable has offsets.
    pub el_offset_m: Vec<f64>,
    /// See `el_offset_m`.
    pub el_min_m: Vec<f64>,
    /// Time constant with which a remeshed tether's mesh length follows its
    /// length [s] ([`crate::forcing::winch::REMESH_FOLLOW_S`]).
    pub mesh_follow_s: f64,
    /// One row of n nodes per cable: the rope mass its offsets lump at
    /// every node [kg], to be scaled by the cable's offset ratio (empty when
    /// no cable has offsets); with `cable_mass_per_m`, half of each adjacent
    /// element's rope.
    pub cable_fixed_mass_kg: Vec<f64>,
    /// Per cable its first element (one more entry: the total).
    pub cable_first_element: Vec<usize>,
    /// Matrix gains of the winch law over zenith (`controller.type`
    /// scheduled PID or LQR; set after the build, from the linear model):
    /// none, the paper's independent PID with the forcing's gains.
    pub winch_gains: Option<crate::control::GainSchedule>,
    /// One row of n nodes per cable: the mass per metre of its length it
    /// lumps at every node [kg/m] (dense rows, whose sums vectorise).
    pub cable_mass_per_m: Vec<f64>,
}

impl Model {
    /// Number of free nodes.
    #[inline]
    pub fn n_free(&self) -> usize {
        self.layout.free_nodes()
    }

    /// Total number of nodes, free and fixed.
    #[inline]
    pub fn n_nodes(&self) -> usize {
        self.body_mass_kg.len()
    }

    /// Length of the state vector.
    #[inline]
    pub fn dim(&self) -> usize {
        self.layout.dim()
    }

    /// Positions of all nodes in state `y` (fixed ones included) [m].
    pub fn node_positions(&self, y: &[f64]) -> Vec<Vector3<f64>> {
        (0..self.n_nodes()).map(|i| self.node_position(y, i)).collect()
    }

    /// A state at rest with free node `i` at `positions[i]`, zero integrals
    /// and zero winch offsets.
    pub fn state_at(&self, positions: &[Vector3<f64>]) -> Vec<f64> {
        self.layout.state_at(positions)
    }

    /// Position of node `i` (free or fixed) in state `y` [m].
    #[inline]
    pub fn node_position(&self, y: &[f64], i: usize) -> Vector3<f64> {
        if i < self.n_free() { self.layout.position(y, i) } else { self.fixed_positions[i] }
    }

    /// The spheres among the loads.
    pub fn spheres(&self) -> impl Iterator<Item = &Spheres> {
        self.loads.iter().filter_map(|l| match l {
            LoadKind::Spheres(s) => Some(s),
            _ => None,
        })
    }

    /// The ground contact among the loads, if any.
    pub fn ground(&self) -> Option<&Ground> {
        self.loads.iter().find_map(|l| match l {
            LoadKind::Ground(g) => Some(g),
            _ => None,
        })
    }
}

/// Builds a [`Model`]: nodes, cables, winches and loads, then `build`.
#[derive(Debug, Clone)]
pub struct ModelBuilder {
    n_free: usize,
    bodies: Vec<NodeBody>,
    fixed: Vec<Vector3<f64>>,
    cables: Vec<Cable>,
    winches: Vec<Winch>,
    measured_node: usize,
    env: Environment,
    extra_loads: Vec<LoadKind>,
    min_length_fraction: f64,
    ground: Option<crate::params::Ground>,
    drive: Option<crate::params::WinchDrive>,
}

impl ModelBuilder {
    /// A model of `bodies` (the first `n_free` free, the rest at the `fixed`
    /// positions, in order) in environment `env`.
    pub fn new(n_free: usize, bodies: Vec<NodeBody>, fixed: &[Vector3<f64>], env: Environment) -> Self {
        assert_eq!(bodies.len(), n_free + fixed.len(), "every fixed node needs a position");
        Self { n_free, bodies, fixed: fixed.to_vec(), cables: Vec::new(), winches: Vec::new(), measured_node: 0, env, extra_loads: Vec::new(), min_length_fraction: 0.05, ground: None, drive: None }
    }

    /// Adds a cable; returns its index.
    pub fn cable(mut self, cable: Cable) -> Self {
        self.cables.push(cable);
        self
    }

    /// Adds a winch driving cable `cable` from `position`, from base length `base_length_m`.
    pub fn winch(mut self, w: Winch) -> Self {
        self.winches.push(w);
        self
    }

    /// The node whose distances to the winches the controller measures.
    pub fn measured_node(mut self, i: usize) -> Self {
        self.measured_node = i;
        self
    }

    /// Adds a node load after the spheres the bodies imply.
    pub fn load(mut self, l: LoadKind) -> Self {
        self.extra_loads.push(l);
        self
    }

    /// Ground contact for every free node (spheres at their radius), with
    /// each node's stiffness and damping from its mass at the cables'
    /// initial lengths; none when its stiffness is 0.
    pub fn ground(mut self, g: &crate::params::Ground) -> Self {
        self.ground = (g.stiffness_per_mass_n_m_kg > 0.0).then(|| g.clone());
        self
    }

    /// Winch limits (when `d.enabled`), each winch's offset from the law a
    /// state; without, the law unlimited.
    pub fn winch_drive(mut self, d: &crate::params::WinchDrive) -> Self {
        self.drive = d.enabled.then(|| d.clone());
        self
    }

    /// The model. The element properties do not change: set once. Half of
    /// each element's mass goes to either end, in proportion to the length.
    pub fn build(self) -> Model {
        let Self { n_free, bodies, fixed, cables, winches, measured_node, env, extra_loads, min_length_fraction, ground, drive } = self;
        let n = bodies.len();
        let mut fixed_positions = vec![Vector3::zeros(); n];
        fixed_positions[n_free..].copy_from_slice(&fixed);
        let el_nodes: Vec<(usize, usize)> = cables.iter().flat_map(|c| c.nodes.windows(2).map(|w| (w[0], w[1]))).collect();
        let (mut el_share, mut cable_first_element, mut cable_mass_per_m) = (Vec::new(), Vec::new(), Vec::new());
        let offsets = cables.iter().any(|c| !c.offset_m.is_empty());
        let (mut el_offset_m, mut el_min_m, mut cable_fixed_mass_kg) = (Vec::new(), Vec::new(), if offsets { vec![0.0; n * cables.len()] } else { Vec::new() });
        for (ci, c) in cables.iter().enumerate() {
            cable_first_element.push(el_share.len());
            let mut per_m = vec![0.0; n];
            for (e, ((p, &share), w)) in c.props.iter().zip(&c.share).zip(c.nodes.windows(2)).enumerate() {
                el_share.push(share);
                let half = 0.5 * p.mass_per_length_kg_m * share;
                per_m[w[0]] += half;
                per_m[w[1]] += half;
                if offsets {
                    let offset = c.offset_m.get(e).copied().unwrap_or(0.0);
                    el_offset_m.push(offset);
                    el_min_m.push(if c.offset_m.is_empty() { 0.0 } else { c.min_element_m });
                    let half = 0.5 * p.mass_per_length_kg_m * offset;
                    cable_fixed_mass_kg[ci * n + w[0]] += half;
                    cable_fixed_mass_kg[ci * n + w[1]] += half;
                }
            }
            cable_mass_per_m.extend(per_m);
        }
        cable_first_element.push(el_share.len());
        let (sphere_nodes, sphere_d): (Vec<usize>, Vec<f64>) =
            bodies[..n_free].iter().enumerate().filter(|(_, b)| b.sphere_diameter_m > 0.0).map(|(i, b)| (i, b.sphere_diameter_m)).unzip();
        let mut loads = vec![LoadKind::Spheres(Spheres::new(sphere_nodes, sphere_d))];
        loads.extend(extra_loads);
        if let Some(g) = ground {
            let mass: Vec<f64> = (0..n_free).map(|i| rest_mass_kg(bodies[i].mass_kg + bodies[i].added_mass_kg, i, &cables, &cable_mass_per_m, &cable_fixed_mass_kg)).collect();
            let offset = bodies[..n_free].iter().map(|b| 0.5 * b.sphere_diameter_m).collect();
            loads.push(LoadKind::Ground(Ground::new((0..n_free).collect(), offset, &mass, g.stiffness_per_mass_n_m_kg.sqrt(), g.damping_ratio, g.friction_coefficient, g.slip_speed_m_s)));
        }
        let stiff_loads = loads.iter().any(|l| l.load().has_stiffness());
        Model {
            stiff_loads,
            layout: StateLayout::with_drives(n_free, winches.len(), if drive.is_some() { winches.len() } else { 0 }).with_meshes(if offsets { winches.len() } else { 0 }),
            drive,
            fixed_positions,
            winches,
            measured_node,
            env,
            min_length_fraction,
            body_mass_kg: bodies.iter().map(|b| b.mass_kg).collect(),
            body_buoyancy_n: bodies.iter().map(|b| b.buoyancy_n).collect(),
            body_added_mass_kg: bodies.iter().map(|b| b.added_mass_kg).collect(),
            loads,
            el_runs: chain_runs(&el_nodes),
            el_nodes,
            el_share,
            el_offset_m,
            el_min_m,
            cable_fixed_mass_kg,
            mesh_follow_s: crate::forcing::winch::REMESH_FOLLOW_S,
            cable_first_element,
            cable_mass_per_m,
            winch_gains: None,
            cables,
        }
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

/// Node `i`'s inertia [kg] with its body's `body_kg` (mass and added mass)
/// and its share of the rope of `cables` at their built lengths (`per_m`:
/// n nodes per cable, as `Model::cable_mass_per_m`; `fixed`: the offsets'
/// rope, as `Model::cable_fixed_mass_kg`, maybe empty).
pub(crate) fn rest_mass_kg(body_kg: f64, i: usize, cables: &[Cable], per_m: &[f64], fixed: &[f64]) -> f64 {
    let n = per_m.len() / cables.len().max(1);
    let fixed: f64 = (0..cables.len()).map(|c| fixed.get(c * n + i).copied().unwrap_or(0.0)).sum();
    body_kg + cables.iter().enumerate().map(|(c, cable)| per_m[c * n + i] * cable.length_m).sum::<f64>() + fixed
}
