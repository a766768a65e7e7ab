//! Loads that act at nodes, one type per kind: sphere drag today (see
//! [`super::spheres`]); ground contact and other bodies are new kinds beside
//! it. Each kind computes its forces from the nodes' state in
//! structure-of-arrays form and, where the linearly implicit scheme needs it,
//! its stiff part. A new kind is a type implementing [`NodeLoad`] and a
//! variant of [`LoadKind`], added by [`super::ModelBuilder::load`].

use super::ground::Ground;
use super::spheres::Spheres;
use crate::blocktree::M3;
use crate::params::Environment;

/// The nodes' state a load sees during an evaluation, per component (x, y, z)
/// over every node, fixed ones included.
pub struct NodeView<'a> {
    /// Positions [m].
    pub pos: [&'a [f64]; 3],
    /// Velocities [m/s].
    pub vel: [&'a [f64]; 3],
    /// Air velocity relative to each node [m/s].
    pub rel_air: [&'a [f64]; 3],
}

/// A load acting on some nodes.
pub trait NodeLoad {
    /// The nodes it acts on, in the order of its forces.
    fn nodes(&self) -> &[usize];
    /// Its force on each of its nodes [N].
    fn evaluate(&self, view: &NodeView, env: &Environment, out: &mut [[f64; 3]]);
    /// Whether every force it would give now is a zero (+0 or −0), so that
    /// the evaluation may skip it and leave its nodes' forces as they are;
    /// false (the default) when it cannot tell cheaply.
    fn is_idle(&self, _view: &NodeView) -> bool {
        false
    }
    /// Whether it has a stiff part for the linearly implicit scheme (a
    /// property of the kind: the solves skip the loads that have none).
    fn has_stiffness(&self) -> bool {
        false
    }
    /// Its stiff part per node for the linearly implicit scheme, written into
    /// `k` = −∂F/∂x and `c` = −∂F/∂v (row-major 3 × 3, zeroed before the
    /// call); false (the default) when it has none worth the solve (it then
    /// stays explicit).
    fn stiffness(&self, _view: &NodeView, _k: &mut [M3], _c: &mut [M3]) -> bool {
        false
    }
}

/// Every kind of node load the model holds (static dispatch: a new kind is a
/// new variant and a new type implementing [`NodeLoad`]).
#[derive(Debug, Clone)]
pub enum LoadKind {
    /// Sphere drag.
    Spheres(Spheres),
    /// Ground contact.
    Ground(Ground),
}

impl LoadKind {
    /// The load as its trait.
    pub fn load(&self) -> &dyn NodeLoad {
        match self {
            LoadKind::Spheres(s) => s,
            LoadKind::Ground(g) => g,
        }
    }

    /// The nodes it acts on (statically dispatched: the hot loop's call).
    #[inline(always)]
    pub fn nodes(&self) -> &[usize] {
        match self {
            LoadKind::Spheres(s) => s.nodes(),
            LoadKind::Ground(g) => g.nodes(),
        }
    }

    /// [`NodeLoad::is_idle`], statically dispatched.
    #[inline(always)]
    pub fn is_idle(&self, view: &NodeView) -> bool {
        match self {
            LoadKind::Spheres(s) => s.is_idle(view),
            LoadKind::Ground(g) => g.is_idle(view),
        }
    }

    /// [`NodeLoad::evaluate`], statically dispatched and inlined into the
    /// right-hand side's SIMD build.
    #[inline(always)]
    pub fn evaluate(&self, view: &NodeView, env: &Environment, out: &mut [[f64; 3]]) {
        match self {
            LoadKind::Spheres(s) => s.evaluate(view, env, out),
            LoadKind::Ground(g) => g.evaluate(view, env, out),
        }
    }
}
