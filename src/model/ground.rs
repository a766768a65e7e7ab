//! Ground contact at z = 0 for every free node: a penalty spring–damper
//! normal force and regularised Coulomb friction along the ground.
//!
//! The model (the same idea as MoorDyn's seabed, per node):
//! - Penetration δ = r − z, where r is the node's contact offset (a sphere's
//!   radius; 0 on a cable node). While δ > 0 the normal force is
//!   F_n = max(0, k δ − r(δ) c v_z): a linear spring and dashpot that may
//!   push but never pull (the ground does not hold a rope that lifts off).
//!   The dashpot comes in over the first millimetre, r(δ) = min(δ / 1 mm, 1):
//!   a plain Kelvin–Voigt contact jumps by c·|v_z| at touchdown, and an
//!   error-controlled step cannot pass that jump (ROS2 fell under its step
//!   floor at the first touchdown of a 25 m/s storm); with the ramp the
//!   force is continuous in the state. A node at rest (0.11 mm deep with
//!   the defaults) then has a ninth of the nominal damping ratio.
//! - k and c are set per node from its mass m (structural, added and lumped
//!   cable mass at the initial lengths): k = ω² m, c = 2 ζ ω m. A rope's
//!   contact stiffness per length (MoorDyn's k_b·d) and its mass per length
//!   both scale with the node's share of the rope, so a constant k/m is a
//!   constant soil stiffness per contact length; and it fixes the contact's
//!   natural frequency ω, which is what RK4's stability bound sees (the
//!   simulator checks ω·h, see `lar::check_initial_state`). A node lying
//!   still on the ground sinks by g/ω².
//! - Friction F_t = −μ F_n v_t / √(|v_t|² + v_s²), v_t the velocity along the
//!   ground: Coulomb's μ F_n against the sliding direction once sliding is
//!   well above the slip speed v_s, smoothly linear (a viscous μ F_n / v_s)
//!   below it. Exact sticking would need a switched state; the regularised
//!   law keeps the right-hand side smooth in v, so the adaptive schemes do
//!   not chatter and RK4 sees a bounded damping rate μ g / v_s per node at
//!   rest (checked as the contact damping). Its cost: under a steady
//!   tangential pull F below μ F_n a rope creeps at v_s·F/(μ F_n)/√(1 − …),
//!   slowly for the default v_s.
use super::loads::{NodeLoad, NodeView};
use crate::blocktree::M3;
use crate::params::Environment;

/// Penetration over which the dashpot comes in [m].
pub const DAMPING_DEPTH_M: f64 = 1e-3;

/// Ground contact for a set of nodes (see the module docs).
#[derive(Debug, Clone, Default)]
pub struct Ground {
    nodes: Vec<usize>,
    offset_m: Vec<f64>,
    stiffness_n_m: Vec<f64>,
    damping_n_s_m: Vec<f64>,
    friction: f64,
    slip_speed_m_s: f64,
    // The first node when the nodes are a contiguous run (the model's: every
    // free node), for the contact-free test over contiguous slices.
    run_start: Option<usize>,
}

impl Ground {
    /// Contact of `nodes`, each touching at z = `offset_m` (a sphere's radius,
    /// 0 for a cable node), with mass `mass_kg` (inertia: it sets the node's
    /// k = ω² m and c = 2ζωm), at natural frequency `omega_rad_s`, damping
    /// ratio `damping_ratio`, friction coefficient `friction` and slip speed
    /// `slip_speed_m_s` (> 0).
    pub fn new(nodes: Vec<usize>, offset_m: Vec<f64>, mass_kg: &[f64], omega_rad_s: f64, damping_ratio: f64, friction: f64, slip_speed_m_s: f64) -> Self {
        assert!(nodes.len() == offset_m.len() && nodes.len() == mass_kg.len());
        let run_start = nodes.first().copied().filter(|&a| nodes.iter().enumerate().all(|(j, &i)| i == a + j));
        Self {
            run_start,
            stiffness_n_m: mass_kg.iter().map(|m| omega_rad_s * omega_rad_s * m).collect(),
            damping_n_s_m: mass_kg.iter().map(|m| 2.0 * damping_ratio * omega_rad_s * m).collect(),
            nodes,
            offset_m,
            friction,
            slip_speed_m_s,
        }
    }

    /// Contact offset of each node [m] (in the order of [`NodeLoad::nodes`]).
    pub fn offsets_m(&self) -> &[f64] {
        &self.offset_m
    }

    /// Whether no node is pressed into the ground (every depth ≤ 0; a NaN
    /// height counts as pressed) and, with `finite_v`, every node's velocity
    /// along the ground is finite. Off the ground [`Self::contact`] gives
    /// (0, 0), so the forces are then the signed zeros −0·v_t and 0.
    #[inline(always)]
    fn clear(&self, pz: &[f64], vx: &[f64], vy: &[f64], finite_v: bool) -> bool {
        let off = &self.offset_m[..];
        let mut clear = true;
        if let Some(a) = self.run_start {
            let n = off.len();
            let (z, u, v) = (&pz[a..a + n], &vx[a..a + n], &vy[a..a + n]);
            for j in 0..n {
                // `&`, not `&&`: no branch per node, so the loop vectorises.
                clear &= off[j] - z[j] <= 0.0;
                if finite_v {
                    clear &= u[j].is_finite() & v[j].is_finite();
                }
            }
        } else {
            for (&o, &i) in off.iter().zip(&self.nodes) {
                clear &= o - pz[i] <= 0.0;
                if finite_v {
                    clear &= vx[i].is_finite() & vy[i].is_finite();
                }
            }
        }
        clear
    }

    /// Normal force and the friction's factor μ F_n / √(|v_t|² + v_s²) at
    /// the `j`th node, (0, 0) off the ground.
    #[inline(always)]
    fn contact(&self, j: usize, z: f64, vx: f64, vy: f64, vz: f64) -> (f64, f64) {
        let depth = self.offset_m[j] - z;
        if depth <= 0.0 {
            return (0.0, 0.0);
        }
        // The dashpot comes in over the first DAMPING_DEPTH_M of penetration,
        // so that the force is continuous at touchdown.
        let ramp = (depth * (1.0 / DAMPING_DEPTH_M)).min(1.0);
        let fn_ = (self.stiffness_n_m[j] * depth - ramp * self.damping_n_s_m[j] * vz).max(0.0);
        let s = (vx * vx + vy * vy + self.slip_speed_m_s * self.slip_speed_m_s).sqrt();
        (fn_, self.friction * fn_ / s)
    }
}

impl NodeLoad for Ground {
    #[inline(always)]
    fn nodes(&self) -> &[usize] {
        &self.nodes
    }

    #[inline(always)]
    fn evaluate(&self, view: &NodeView, _env: &Environment, out: &mut [[f64; 3]]) {
        let ([_, _, pz], [vx, vy, vz]) = (view.pos, view.vel);
        for (j, (&i, f)) in self.nodes.iter().zip(out).enumerate() {
            let (fn_, mu_s) = self.contact(j, pz[i], vx[i], vy[i], vz[i]);
            *f = [-mu_s * vx[i], -mu_s * vy[i], fn_];
        }
    }

    /// Idle while no node touches the ground: its forces would all be
    /// signed zeros (finite velocities), which added to a node's force change
    /// no bit (a sum that starts at +0 is never −0).
    #[inline(always)]
    fn is_idle(&self, view: &NodeView) -> bool {
        let ([_, _, pz], [vx, vy, _]) = (view.pos, view.vel);
        self.clear(pz, vx, vy, true)
    }

    fn has_stiffness(&self) -> bool {
        true
    }

    /// The normal spring and dashpot (k, r c on z while pressed; the ramp's
    /// own stiffening while the node moves in), and the
    /// friction's damping across the ground, μ F_n (I/s − v vᵀ/s³) (its
    /// dependence on z through F_n, not symmetric, is left out: the W-method
    /// needs only an approximation of J).
    fn stiffness(&self, view: &NodeView, k: &mut [M3], c: &mut [M3]) -> bool {
        let ([_, _, pz], [vx, vy, vz]) = (view.pos, view.vel);
        // Off the ground nothing is written (k and c come zeroed).
        if self.clear(pz, vx, vy, false) {
            return false;
        }
        let mut any = false;
        for (j, &i) in self.nodes.iter().enumerate() {
            let (fn_, mu_s) = self.contact(j, pz[i], vx[i], vy[i], vz[i]);
            if fn_ > 0.0 {
                any = true;
                let depth = self.offset_m[j] - pz[i];
                let ramping = depth < DAMPING_DEPTH_M;
                let ramp = if ramping { depth / DAMPING_DEPTH_M } else { 1.0 };
                // The ramp stiffens the contact while the node moves in.
                let extra = if ramping { (-vz[i]).max(0.0) * self.damping_n_s_m[j] / DAMPING_DEPTH_M } else { 0.0 };
                k[j][8] = self.stiffness_n_m[j] + extra;
                c[j][8] = ramp * self.damping_n_s_m[j];
                let (u, v) = (vx[i], vy[i]);
                let s2 = u * u + v * v + self.slip_speed_m_s * self.slip_speed_m_s;
                c[j][0] = mu_s * (1.0 - u * u / s2);
                c[j][1] = -mu_s * u * v / s2;
                c[j][3] = c[j][1];
                c[j][4] = mu_s * (1.0 - v * v / s2);
            }
        }
        any
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn forces(g: &Ground, pos: [&[f64]; 3], vel: [&[f64]; 3]) -> Vec<[f64; 3]> {
        let zeros = vec![0.0; pos[0].len()];
        let view = NodeView { pos, vel, rel_air: [&zeros, &zeros, &zeros] };
        let mut out = vec![[f64::NAN; 3]; g.nodes().len()];
        g.evaluate(&view, &Environment::default(), &mut out);
        out
    }

    fn idle(g: &Ground, pos: [&[f64]; 3], vel: [&[f64]; 3]) -> bool {
        let zeros = vec![0.0; pos[0].len()];
        g.is_idle(&NodeView { pos, vel, rel_air: [&zeros, &zeros, &zeros] })
    }

    /// The evaluation skips an idle ground: idle must mean that every force
    /// the law gives is a zero, and a node pressed in (or a velocity that is
    /// not finite, whose friction would be NaN) must not count as idle. Both
    /// the contiguous nodes' test and the gathered one.
    #[test]
    fn the_ground_is_idle_exactly_when_its_forces_are_all_zeros() {
        let n = 7;
        let mass = vec![2.0; 5];
        let offset = vec![0.0, 0.0, 0.3, 0.0, 0.0];
        for nodes in [vec![1, 2, 3, 4, 5], vec![6, 0, 3, 5, 1]] {
            let g = Ground::new(nodes.clone(), offset.clone(), &mass, 300.0, 0.5, 0.4, 0.01);
            let x = vec![1.0; n];
            let mut z: Vec<f64> = vec![0.5, 2.0, 10.0, 0.31, 1e-9, 0.0, 4.0];
            let (mut vx, vy, vz): (Vec<f64>, Vec<f64>, Vec<f64>) = ((0..n).map(|i| i as f64 - 3.0).collect(), vec![-0.7; n], vec![-2.0; n]);
            // Every node at or above its contact height: idle, zeros.
            for (&i, &o) in nodes.iter().zip(&offset) {
                z[i] = z[i].max(o);
            }
            assert!(idle(&g, [&x, &x, &z], [&vx, &vy, &vz]));
            assert!(forces(&g, [&x, &x, &z], [&vx, &vy, &vz]).iter().flatten().all(|&f| f == 0.0));
            // One node pressed 1 µm in (the sphere, below its radius): not idle, a push.
            let k = nodes[2];
            let z_touch = { let mut z = z.clone(); z[k] = 0.3 - 1e-6; z };
            assert!(!idle(&g, [&x, &x, &z_touch], [&vx, &vy, &vz]));
            assert!(forces(&g, [&x, &x, &z_touch], [&vx, &vy, &vz])[2][2] > 0.0);
            // A height that is not finite, or a velocity along the ground: not idle.
            let z_nan = { let mut z = z.clone(); z[nodes[4]] = f64::NAN; z };
            assert!(!idle(&g, [&x, &x, &z_nan], [&vx, &vy, &vz]));
            vx[nodes[3]] = f64::INFINITY;
            assert!(!idle(&g, [&x, &x, &z], [&vx, &vy, &vz]));
            assert!(forces(&g, [&x, &x, &z], [&vx, &vy, &vz])[3][0].is_nan());
        }
    }
}
