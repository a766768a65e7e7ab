//! Assembly of the paper's antenna (the Large Adaptive Reflector): N tethers
//! from ground winches to the payload node, a leash from the payload up to the
//! aerostat node, both spheres lumped at their nodes, one winch per tether.
//!
//! Node numbering: the leash from the payload (0) up to the aerostat (the
//! number of leash elements), then each tether's internal nodes (winch side
//! first); the fixed winch nodes last. The leash and the tethers' insides are
//! then chains of consecutive nodes, which the right-hand side handles as
//! whole vectors (only the elements at a winch or the payload are apart).

use crate::forcing::{FeedForward, Gusts, Pointing};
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
    let model = model_for_mesh(params, &eq.tether_length_m, &vec![ne; nt]);
    let (n_free, aerostat) = (model.n_free(), nl);
    let mut pos = model.fixed_positions.clone();
    pos[PAYLOAD] = eq.payload;
    pos[PAYLOAD + 1..=aerostat].copy_from_slice(&eq.leash_positions[1..=nl]);
    for (j, c) in model.cables[..nt].iter().enumerate() {
        for (k, &i) in c.nodes.iter().enumerate().take(ne).skip(1) {
            pos[i] = eq.tethers[j].positions[k];
        }
    }
    let gusts = Gusts::new(&params.turbulence, params.wind.gradient_height_m, n_free);
    let mut y0 = model.state_at(&pos[..n_free]);
    y0[model.layout.mesh_run()].copy_from_slice(&eq.tether_length_m[..model.layout.mesh_run().len()]);
    check_initial_state(params, &model, &eq, &pos)?;
    let mut plant = Plant::with_forcing(model, gusts, params.wind.clone(), params.controller.clone());
    plant.pointing = Pointing::hold(geo.hemisphere_radius_m, geo.zenith_deg, geo.azimuth_deg);
    plant.feed_forward = FeedForward::hold(eq.tether_length_m.clone(), [geo.zenith_deg, geo.azimuth_deg]);
    Ok(Antenna { plant, y0, equilibrium: eq, leash: nt, aerostat })
}

/// Length of a remeshed tether's elements other than the one at its winch
/// [m]: its initial length over its initial elements.
pub fn remesh_element_m(params: &Params, base_length_m: f64) -> f64 {
    base_length_m / params.geometry.tether_elements as f64
}

/// Free nodes of the model of `params` with tether j of `tether_elements[j]`
/// elements: the payload, the leash's and the tethers' inner nodes, the aerostat.
pub fn free_nodes(params: &Params, tether_elements: &[usize]) -> usize {
    2 + tether_elements.iter().map(|ne| ne - 1).sum::<usize>() + (params.geometry.leash_elements - 1)
}

/// The model of `params` with tether j of `tether_elements[j]` elements
/// and initial (base) length `base_length_m[j]` [m]. Node numbering: the
/// leash from the payload (0) up to the aerostat, each tether's internal
/// nodes winch side first, the fixed winch nodes last.
pub fn model_for_mesh(params: &Params, base_length_m: &[f64], tether_elements: &[usize]) -> Model {
    let geo = &params.geometry;
    let (nt, nl) = (geo.tethers, geo.leash_elements);
    let rho = params.environment.air_density_kg_m3;
    let n_free = free_nodes(params, tether_elements);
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
    let winches: Vec<Vector3<f64>> = (0..nt).map(|j| Vector3::from(geo.winch_position(j))).collect();
    let tp = ElementProps::from_rope(&params.tether, rho);
    let mut builder = ModelBuilder::new(n_free, bodies, &winches, params.environment.clone()).measured_node(PAYLOAD).ground(&params.ground).winch_drive(&params.winch);
    let mut next = aerostat + 1;
    for (j, &ne) in tether_elements.iter().enumerate() {
        let mut nodes = vec![n_free + j];
        nodes.extend(next..next + ne - 1);
        next += ne - 1;
        nodes.push(PAYLOAD);
        let cable = if geo.tether_remesh {
            let element_m = remesh_element_m(params, base_length_m[j]);
            Cable::paid_at_first(nodes, tp, element_m, crate::params::REMESH_MIN_FRACTION * element_m)
        } else {
            Cable::uniform(nodes, tp, base_length_m[j])
        };
        builder = builder.winch(Winch { cable: j, position: winches[j], base_length_m: base_length_m[j] }).cable(cable);
    }
    debug_assert_eq!(next, n_free);
    builder.cable(Cable::uniform((PAYLOAD..=aerostat).collect(), ElementProps::from_rope(&params.leash, rho), geo.leash_length_m)).build()
}

/// Largest static strain a rope may hold at rest: synthetic and steel ropes
/// break between 2 and 10 % (a stretch beyond it means the rope is far too
/// soft for its load, not a state the model describes).
pub const MAX_STATIC_STRAIN: f64 = 0.1;

/// Largest ω·h of the stiffest element mode at which RK4 is stable (its
/// stability region meets the imaginary axis at 2√2 ≈ 2.83).
pub const RK4_STABLE_OMEGA_H: f64 = 2.8;

/// Refuses an equilibrium no real antenna has, naming the cause: a rope
/// stretched beyond [`MAX_STATIC_STRAIN`], a node off the domain (below the
/// ground, beyond 100 km, or not finite), or, with RK4, a step above the
/// stability limit of the stiffest element mode (a Gershgorin bound of the
/// axial stiffness over the lumped masses: conservative).
fn check_initial_state(params: &Params, model: &Model, eq: &Equilibrium, pos: &[Vector3<f64>]) -> Result<(), String> {
    let (tp, lp) = (&params.tether, &params.leash);
    let strain = |t: f64, rope: &crate::params::Rope| t / rope.axial_stiffness_n();
    // The largest, NaN if any is (f64::max would skip a NaN).
    let worst = |a: f64, b: f64| if a.is_nan() || b.is_nan() { f64::NAN } else { a.max(b) };
    let leash_strain = eq.leash_tension_n.iter().map(|&t| strain(t, lp)).fold(0.0, worst);
    // NaN fails too.
    if leash_strain.is_nan() || leash_strain > MAX_STATIC_STRAIN {
        let top = eq.leash_positions.last().map_or(f64::NAN, |p| p.z);
        return Err(format!(
            "leash too soft to hold the aerostat: static strain {leash_strain:.3e} (at most {MAX_STATIC_STRAIN}) would put the aerostat at z = {top:.3e} m; \
             raise leash.youngs_modulus or leash.diameter"
        ));
    }
    for (j, c) in eq.tethers.iter().enumerate() {
        let s = c.tension_n.iter().map(|&t| strain(t, tp)).fold(0.0, worst);
        if s.is_nan() || s > MAX_STATIC_STRAIN {
            return Err(format!("tether {} too soft to hold the payload: static strain {s:.3e} (at most {MAX_STATIC_STRAIN}); raise tether.youngs_modulus or tether.diameter", j + 1));
        }
    }
    for (i, p) in pos.iter().enumerate() {
        if !p.iter().all(|v| v.is_finite()) || p.norm() > 1e5 || p.z < -1e-6 {
            let what = if i == PAYLOAD { "the payload".to_string() } else if i == params.geometry.leash_elements { "the aerostat".into() } else { format!("node {i}") };
            return Err(format!("the equilibrium puts {what} at {p:?} m, off the domain (finite, within 100 km, not below the ground): check the tether, leash and sphere parameters"));
        }
    }
    if params.solver.method == crate::params::Method::Rk4 {
        // A remeshed tether's element at the winch gets as short as the band's lower end.
        let (omega_el, node) = if params.geometry.tether_remesh {
            let mut shortest = model.clone();
            for w in &model.winches {
                shortest.cables[w.cable].length_m -= (1.0 - crate::params::REMESH_BAND.0) * remesh_element_m(params, w.base_length_m);
            }
            stiffest_mode(&shortest)
        } else {
            stiffest_mode(model)
        };
        let h = params.solver.step_s;
        // The ground's spring adds to a node's elements' stiffness (per
        // mass, the same at every node); its dashpot and the friction's
        // viscous range are damping rates along the negative real axis,
        // where RK4 is stable up to 2.78 (checked at rest on the ground).
        let gr = &params.ground;
        let omega = (omega_el * omega_el + gr.stiffness_per_mass_n_m_kg).sqrt();
        let rate = if gr.stiffness_per_mass_n_m_kg > 0.0 {
            2.0 * gr.damping_ratio * gr.omega_rad_s() + gr.friction_coefficient * params.environment.gravity_m_s2 / gr.slip_speed_m_s
        } else {
            0.0
        };
        if params.winch.enabled && h / params.winch.recovery_time_s > RK4_STABLE_OMEGA_H {
            return Err(format!(
                "solver.step = {h} s is above RK4's stability limit for the winches' recovery: winch.recovery_time = {} s needs a step under {:.3e} s; \
                 lower solver.step or raise winch.recovery_time",
                params.winch.recovery_time_s,
                params.winch.recovery_time_s * RK4_STABLE_OMEGA_H
            ));
        }
        if rate * h > RK4_STABLE_OMEGA_H {
            return Err(format!(
                "solver.step = {h} s is above RK4's stability limit for the ground contact: its damping and friction rate ({rate:.0} 1/s) needs a step under {:.3e} s; \
                 lower ground.damping_ratio or ground.friction_coefficient, raise ground.slip_speed, or use solver.method = 1 (ROS2)",
                RK4_STABLE_OMEGA_H / rate
            ));
        }
        if omega * h > RK4_STABLE_OMEGA_H {
            return Err(format!(
                "solver.step = {h} s is above RK4's stability limit for this mesh: its stiffest element mode with the ground's ({omega:.0} rad/s, at node {node}) needs a step under {:.3e} s; \
                 lower solver.step, use fewer elements, lower ground.stiffness, or use solver.method = 1 (ROS2)",
                RK4_STABLE_OMEGA_H / omega
            ));
        }
    }
    Ok(())
}

/// Gershgorin bound of the stiffest axial mode [rad/s] and the free node
/// where it is reached: ω² ≤ 2 Σ EA/l over the node's elements, over its mass.
fn stiffest_mode(model: &Model) -> (f64, usize) {
    let (n, nf) = (model.n_nodes(), model.n_free());
    let mass: Vec<f64> = (0..n).map(|i| crate::model::rest_mass_kg(model.body_mass_kg[i] + model.body_added_mass_kg[i], i, &model.cables, &model.cable_mass_per_m, &model.cable_fixed_mass_kg)).collect();
    let mut stiffness = vec![0.0; n];
    for cable in &model.cables {
        for (e, props) in cable.props.iter().enumerate() {
            let k = props.ea_n / cable.element_length_m(e, cable.length_m);
            stiffness[cable.nodes[e]] += k;
            stiffness[cable.nodes[e + 1]] += k;
        }
    }
    (0..nf).map(|i| ((2.0 * stiffness[i] / mass[i]).sqrt(), i)).fold((0.0, 0), |a, b| if b.0 > a.0 { b } else { a })
}
