//! Spheres lumped at nodes (the payload and the aerostat): their drag.

use super::loads::{NodeLoad, NodeView};
use crate::params::Environment;
use crate::physics::sphere;
use nalgebra::Vector3;

/// Spheres lumped at nodes: drag with the Reynolds-dependent C_d. Their mass,
/// added mass and buoyancy are node bodies ([`super::NodeBody`]).
#[derive(Debug, Clone, Default)]
pub struct Spheres {
    nodes: Vec<usize>,
    diameter_m: Vec<f64>,
}

impl Spheres {
    /// A sphere of `diameter_m` at each of `nodes`.
    pub fn new(nodes: Vec<usize>, diameter_m: Vec<f64>) -> Self {
        assert_eq!(nodes.len(), diameter_m.len());
        Self { nodes, diameter_m }
    }
    /// Number of spheres.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }
    /// True when there are none.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }
}

impl NodeLoad for Spheres {
    #[inline(always)]
    fn nodes(&self) -> &[usize] {
        &self.nodes
    }
    #[inline(always)]
    fn evaluate(&self, view: &NodeView, env: &Environment, out: &mut [[f64; 3]]) {
        let (rho, mu) = (env.air_density_kg_m3, env.air_viscosity_pa_s);
        let [wx, wy, wz] = view.rel_air;
        for ((&i, &d), f) in self.nodes.iter().zip(&self.diameter_m).zip(out) {
            *f = sphere::drag_force(&Vector3::new(wx[i], wy[i], wz[i]), d, rho, mu).into();
        }
    }
}

