//! The assembled mechanical system: nodes (free or fixed, some carrying a
//! sphere), cables between them, winches that set cable lengths, the wind.
//! It implements the right-hand side of the paper's eq. 12 for every free node,
//! plus one integral state per winch controller. All buffers are made at set-up;
//! `rhs` allocates nothing.
//!
//! State layout: `y = [positions (3·n_free) | velocities (3·n_free) | ∫(L_d − L) dt (per winch)]`.
//! Free nodes come first in the global node numbering, fixed nodes after.

use crate::control::{self, Winch};
use crate::integrate::OdeSystem;
use crate::params::{Controller, Environment, Wind};
use crate::physics::{cable::Cable, sphere};
use crate::wind::{mean, turbulence::GustField};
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

/// The system and its scratch buffers.
#[derive(Debug, Clone)]
pub struct System {
    /// Number of free nodes (the first `n_free` global nodes).
    pub n_free: usize,
    /// Lumped bodies per global node.
    pub bodies: Vec<NodeBody>,
    /// Cables.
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
    /// Gust field, when turbulence is on.
    pub gusts: Option<GustField>,
    /// Held gust velocity over local mean speed, (u, v, w) per node.
    pub gust_hold: Vec<[f64; 3]>,
    /// Lower bound of a cable's unstretched length as a fraction of its initial length.
    pub min_length_fraction: f64,
    // Scratch, per global node.
    pos: Vec<Vector3<f64>>,
    vel: Vec<Vector3<f64>>,
    air: Vec<Vector3<f64>>,
    force: Vec<Vector3<f64>>,
    mass: Vec<f64>,
}

impl System {
    /// A system of `bodies` (free ones first, then `fixed` positions for the
    /// rest), `cables` and `winches`. Wind starts calm, controller off.
    pub fn new(n_free: usize, bodies: Vec<NodeBody>, fixed: &[Vector3<f64>], cables: Vec<Cable>, env: Environment) -> Self {
        let n = bodies.len();
        assert_eq!(n, n_free + fixed.len(), "every fixed node needs a position");
        let mut pos = vec![Vector3::zeros(); n];
        pos[n_free..].copy_from_slice(fixed);
        Self {
            n_free,
            bodies,
            cables,
            winches: Vec::new(),
            measured_node: 0,
            controller: Controller { enabled: false, ..Controller::default() },
            env,
            wind: Wind { speed_m_s: 0.0, ..Wind::default() },
            wind_active: false,
            gusts: None,
            gust_hold: vec![[0.0; 3]; n],
            min_length_fraction: 0.05,
            pos,
            vel: vec![Vector3::zeros(); n],
            air: vec![Vector3::zeros(); n],
            force: vec![Vector3::zeros(); n],
            mass: vec![0.0; n],
        }
    }

    /// Total number of nodes, free and fixed.
    pub fn n_nodes(&self) -> usize {
        self.bodies.len()
    }

    /// Position of fixed node `i` (i ≥ n_free) [m].
    pub fn fixed_position(&self, i: usize) -> Vector3<f64> {
        self.pos[i]
    }

    /// Positions of all nodes in state `y` (fixed ones included) [m].
    pub fn node_positions(&self, y: &[f64]) -> Vec<Vector3<f64>> {
        (0..self.n_nodes()).map(|i| if i < self.n_free { node(y, i) } else { self.pos[i] }).collect()
    }

    /// Sets each winch-driven cable's length from the payout, the controller and
    /// the state; returns nothing but writes the integral rates when asked.
    fn apply_winches(&mut self, y: &[f64], mut integral_rate: Option<&mut [f64]>) {
        let (np, n_i) = (3 * self.n_free, 6 * self.n_free);
        let m = self.measured_node;
        let (p, v) = (node(y, m), Vector3::new(y[np + 3 * m], y[np + 3 * m + 1], y[np + 3 * m + 2]));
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

    /// Current unstretched length of the cable driven by winch `j`, for state `y` [m].
    pub fn winch_length_m(&mut self, y: &[f64], j: usize) -> f64 {
        self.apply_winches(y, None);
        self.cables[self.winches[j].cable].length_m
    }

    /// Re-samples the held gusts at every node for state `y` at time `t`.
    pub fn sample_gusts(&mut self, t: f64, y: &[f64]) {
        let Some(g) = &self.gusts else { return };
        let [dx, dy] = mean::direction(&self.wind);
        let ug = self.gradient_speed();
        for i in 0..self.n_free {
            let r = node(y, i);
            let u = mean::speed_at(&self.wind, ug, r.z);
            self.gust_hold[i] = if u > 0.0 {
                let x = r.x * dx + r.y * dy;
                g.gust_over_u(x, r.z, u * (t - self.wind.onset_s))
            } else {
                [0.0; 3]
            };
        }
    }

    /// Gradient wind speed in effect [m/s]: zero until the wind is active.
    pub fn gradient_speed(&self) -> f64 {
        if self.wind_active { self.wind.speed_m_s } else { 0.0 }
    }

    /// Inertial mass of every node for the current cable lengths [kg].
    fn update_masses(&mut self) {
        for (m, b) in self.mass.iter_mut().zip(&self.bodies) {
            *m = b.mass_kg;
        }
        for c in &self.cables {
            c.add_node_masses(&mut self.mass);
        }
    }

    /// Evaluates every force for state `y`, writing dy/dt. The system is
    /// autonomous between steps: time-dependent forcing (wind onset, gusts) is
    /// held and updated by the simulator at step boundaries.
    fn evaluate(&mut self, y: &[f64], dy: &mut [f64]) {
        let nf = self.n_free;
        let (np, n_i) = (3 * nf, 6 * nf);
        for i in 0..nf {
            self.pos[i] = node(y, i);
            self.vel[i] = Vector3::new(y[np + 3 * i], y[np + 3 * i + 1], y[np + 3 * i + 2]);
        }
        self.apply_winches(y, Some(&mut dy[n_i..]));
        self.update_masses();

        let g = self.env.gravity_m_s2;
        let [dx, dyw] = mean::direction(&self.wind);
        let along = Vector3::new(dx, dyw, 0.0);
        let across = Vector3::new(-dyw, dx, 0.0);
        let ug = self.gradient_speed();
        for i in 0..self.n_nodes() {
            // The weight is the mass minus the inertia-only added mass.
            let weight = self.mass[i] * g;
            self.force[i] = Vector3::new(0.0, 0.0, self.bodies[i].buoyancy_n - weight);
            self.mass[i] += self.bodies[i].added_mass_kg;
            let u = mean::speed_at(&self.wind, ug, self.pos[i].z);
            let gh = self.gust_hold[i];
            self.air[i] = if u > 0.0 { (along * (1.0 + gh[0]) + across * gh[1] + Vector3::z() * gh[2]) * u } else { Vector3::zeros() };
        }
        for c in &mut self.cables {
            c.add_forces(&self.pos, &self.vel, &self.air, &mut self.force);
        }
        let (rho, mu) = (self.env.air_density_kg_m3, self.env.air_viscosity_pa_s);
        for i in 0..nf {
            let d = self.bodies[i].sphere_diameter_m;
            if d > 0.0 {
                self.force[i] += sphere::drag_force(&(self.air[i] - self.vel[i]), d, rho, mu);
            }
        }
        for i in 0..nf {
            let a = self.force[i] / self.mass[i];
            for k in 0..3 {
                dy[3 * i + k] = y[np + 3 * i + k];
                dy[np + 3 * i + k] = a[k];
            }
        }
    }

    /// Refreshes the cable tensions and lengths for state `y` (for outputs).
    pub fn observe(&mut self, y: &[f64], scratch: &mut [f64]) {
        self.evaluate(y, scratch);
    }

    /// Net force on each free node at rest in still air for state `y` [N]: the
    /// static residual, zero at an equilibrium.
    pub fn static_residual(&mut self, y: &[f64]) -> Vec<Vector3<f64>> {
        let mut dy = vec![0.0; self.dim()];
        let mut y0 = y.to_vec();
        y0[3 * self.n_free..6 * self.n_free].fill(0.0);
        let saved = self.wind_active;
        self.wind_active = false;
        self.evaluate(&y0, &mut dy);
        self.wind_active = saved;
        let np = 3 * self.n_free;
        (0..self.n_free).map(|i| Vector3::new(dy[np + 3 * i], dy[np + 3 * i + 1], dy[np + 3 * i + 2]) * self.mass[i]).collect()
    }

    /// Total mechanical energy [J]: kinetic (with added mass) + elastic +
    /// gravitational − buoyancy work, for state `y` with the cable lengths it implies.
    pub fn mechanical_energy_j(&mut self, y: &[f64]) -> f64 {
        self.apply_winches(y, None);
        self.update_masses();
        let np = 3 * self.n_free;
        let g = self.env.gravity_m_s2;
        let pos = self.node_positions(y);
        let mut e = 0.0;
        for i in 0..self.n_nodes() {
            let z = pos[i].z;
            e += (self.mass[i] * g - self.bodies[i].buoyancy_n) * z;
            if i < self.n_free {
                let v2 = y[np + 3 * i].powi(2) + y[np + 3 * i + 1].powi(2) + y[np + 3 * i + 2].powi(2);
                e += 0.5 * (self.mass[i] + self.bodies[i].added_mass_kg) * v2;
            }
        }
        e + self.cables.iter().map(|c| c.elastic_energy_j(&pos)).sum::<f64>()
    }
}

impl OdeSystem for System {
    fn dim(&self) -> usize {
        6 * self.n_free + self.winches.len()
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) {
        self.evaluate(y, dy);
    }
}

/// Position of free node `i` in state `y`.
#[inline]
pub fn node(y: &[f64], i: usize) -> Vector3<f64> {
    Vector3::new(y[3 * i], y[3 * i + 1], y[3 * i + 2])
}
