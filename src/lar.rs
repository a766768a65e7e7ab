//! Assembly of the paper's antenna (the Large Adaptive Reflector): N tethers
//! from ground winches to the payload node, a leash from the payload up to the
//! aerostat node, both spheres lumped at their nodes, one winch per tether.
//!
//! Node numbering: the leash from the payload (0) up to the aerostat (the
//! number of leash elements), then each tether's internal nodes (winch side
//! first); the fixed winch nodes last. The leash and the tethers' insides are
//! then chains of consecutive nodes, which the right-hand side handles as
//! whole vectors (only the elements at a winch or the payload are apart).

use crate::forcing::Gusts;
use crate::model::{Model, ModelBuilder, NodeBody, Winch};
use crate::params::Params;
use crate::physics::cable::{Cable, ElementProps};
use crate::plant::Plant;
use crate::statics::{self, Equilibrium};
use nalgebra::Vector3;

/// Global index of the payload node.
pub const PAYLOAD: usize = 0;

/// The antenna's model with its forcing, its equilibrium state and its equilibrium.
#[derive(Debug, Clone)]
pub struct Antenna {
    /// The model with the parameters' controller, wind and gusts (the wind not yet on).
    pub plant: Plant,
    /// The state at rest with the payload at p_d.
    pub y0: Vec<f64>,
    /// The static solution it came from.
    pub equilibrium: Equilibrium,
    /// Index of the leash cable in the model's cables (the tethers are 0..N).
    pub leash: usize,
    /// Global index of the aerostat node.
    pub aerostat: usize,
}

/// Builds the antenna of `params` at its still-air equilibrium.
pub fn build(params: &Params) -> Result<Antenna, String> {
    params.validate().map_err(|e| e.to_string())?;
    let eq = statics::equilibrium(params).map_err(|e| e.to_string())?;
    let geo = &params.geometry;
    let (nt, ne, nl) = (geo.tethers, geo.tether_elements, geo.leash_elements);
    let rho = params.environment.air_density_kg_m3;
    let n_free = 2 + nt * (ne - 1) + (nl - 1);
    let n_nodes = n_free + nt;
    let mut bodies = vec![NodeBody::default(); n_nodes];
    let sphere_body = |s: &crate::params::Sphere| NodeBody {
        mass_kg: s.mass_kg,
        added_mass_kg: s.added_mass_kg(rho),
        buoyancy_n: s.buoyancy_n,
        sphere_diameter_m: s.diameter_m,
    };
    let aerostat = nl;
    bodies[PAYLOAD] = sphere_body(&params.payload);
    bodies[aerostat] = sphere_body(&params.aerostat);

    let mut pos = vec![Vector3::zeros(); n_nodes];
    pos[PAYLOAD] = eq.payload;
    pos[PAYLOAD + 1..=aerostat].copy_from_slice(&eq.leash_positions[1..=nl]);
    let tp = ElementProps::from_rope(&params.tether, rho);
    let mut cables = Vec::with_capacity(nt + 1);
    let mut next = aerostat + 1;
    for j in 0..nt {
        let winch_node = n_free + j;
        let mut nodes = vec![winch_node];
        for k in 1..ne {
            nodes.push(next);
            pos[next] = eq.tethers[j].positions[k];
            next += 1;
        }
        nodes.push(PAYLOAD);
        pos[winch_node] = eq.tethers[j].positions[0];
        cables.push(Cable::uniform(nodes, tp, eq.tether_length_m[j]));
    }
    debug_assert_eq!(next, n_free);
    let leash = cables.len();
    cables.push(Cable::uniform((PAYLOAD..=aerostat).collect(), ElementProps::from_rope(&params.leash, rho), geo.leash_length_m));

    let mut builder = ModelBuilder::new(n_free, bodies, &pos[n_free..], params.environment.clone()).measured_node(PAYLOAD);
    for (j, c) in cables.into_iter().enumerate() {
        if j < nt {
            let w = pos[n_free + j];
            builder = builder.winch(Winch { cable: j, position: w, desired_distance_m: (eq.payload - w).norm(), base_length_m: eq.tether_length_m[j] });
        }
        builder = builder.cable(c);
    }
    let model: Model = builder.build();
    let gusts = Gusts::new(&params.turbulence, params.wind.gradient_height_m, n_free);
    let y0 = model.layout.state_at(&pos[..n_free]);
    let plant = Plant::with_forcing(model, gusts, params.wind.clone(), params.controller.clone());
    Ok(Antenna { plant, y0, equilibrium: eq, leash, aerostat })
}
