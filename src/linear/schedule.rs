//! Gain schedules over zenith for the runtime controllers
//! (`controller.type`): the scheduled PID and the LQR. Both are designed
//! from the model's own linearisation at the operating point a controller
//! with integral action holds (payload at p_d in the steady design wind,
//! [`super::lar_open_loop_at_hold`]), at nodes every [`STEP_DEG`] of
//! zenith, and interpolated linearly between them at the current desired
//! zenith ([`GainSchedule::now`]).
//!
//! - **Scheduled PID**: independent loops with the paper's k_p and k_i
//!   (scenario A's, 5 and 5 1/s) and the derivative gain k_d chosen at each
//!   node as the smallest that gives the payload's reduced closed loop
//!   ([`super::lqr::payload_model`]: the heave and the in-plane motion) a
//!   least damping ratio of `controller.heave_damping_ratio`. The paper's
//!   k_d = 2 s leaves that loop's heave unstable at 60° (its lead and lag
//!   cancel near the heave's frequency, docs/linear.md); more k_d restores
//!   the lead.
//! - **LQR**: [`super::lqr::design`] with [`LQR_WEIGHTS`], matrix gains on
//!   every winch's e, ė, ∫e.
//!
//! The gains are computed when the simulator is built, at every node from
//! 0 to 60° (~40 ms each), on the default mesh.

use super::{LinearError, lar_open_loop_at_hold, lqr, modes};
use crate::control::{GainSchedule, MatrixGains};
use crate::params::{ControllerType, Params};
use nalgebra::DMatrix;

/// Spacing of the schedule's nodes in zenith [deg].
pub const STEP_DEG: f64 = 5.0;

/// The paper's proportional gain, kept by the scheduled PID [-].
pub const SCHEDULED_KP: f64 = 5.0;
/// The paper's integral gain, kept by the scheduled PID [1/s].
pub const SCHEDULED_KI: f64 = 5.0;
/// The runtime LQR's weights (Bryson): 5 mm of position error, 2 cm/s of
/// speed, 1 cm·s of integral, 10 cm of length correction per winch. Twice
/// as stiff on position and half as shy of correction as the study's
/// default ([`lqr::Weights::default`]): without winch limits the onset of
/// the wind then asks ~110 kW, but with them the 50 kW limit and the
/// anti-windup hold it at little cost in error (docs/linear.md).
pub const LQR_WEIGHTS: lqr::Weights = lqr::Weights { position_m: 0.005, velocity_m_s: 0.02, integral_m_s: 0.01, correction_m: 0.1 };
/// Largest derivative gain the scheduled PID's design searches [s].
const MAX_KD_S: f64 = 40.0;

/// Designs `kind`'s gain schedule for `params` at each of `zenith_deg`
/// (increasing, at least one).
pub fn design(params: &Params, kind: ControllerType, zenith_deg: &[f64]) -> Result<GainSchedule, LinearError> {
    if zenith_deg.is_empty() || zenith_deg.iter().any(|z| z.is_nan()) || zenith_deg.windows(2).any(|w| w[0] >= w[1]) {
        return Err(LinearError("gain schedule: the nodes must be increasing".into()));
    }
    let gains = zenith_deg.iter().map(|&z| design_at(params, kind, z)).collect::<Result<_, _>>()?;
    Ok(GainSchedule { zenith_deg: zenith_deg.to_vec(), gains })
}

/// The runtime schedule's nodes: every [`STEP_DEG`] from 0 to 60° (the
/// issue's range and the sky tracks'), and on to the initial zenith
/// `zenith_deg` itself when it lies beyond; outside them the end node's
/// gains hold.
pub fn runtime_nodes(zenith_deg: f64) -> Vec<f64> {
    let mut nodes: Vec<f64> = (0..=12).map(|k| k as f64 * STEP_DEG).collect();
    while nodes[nodes.len() - 1] + STEP_DEG < zenith_deg {
        nodes.push(nodes[nodes.len() - 1] + STEP_DEG);
    }
    if zenith_deg > nodes[nodes.len() - 1] {
        nodes.push(zenith_deg);
    }
    nodes
}

#[cfg(test)]
mod tests {
    #[test]
    fn runtime_nodes_reach_the_initial_zenith() {
        let grid: Vec<f64> = (0..=12).map(|k| 5.0 * k as f64).collect();
        assert_eq!(super::runtime_nodes(37.5), grid);
        assert_eq!(super::runtime_nodes(60.0), grid);
        let mut beyond = grid.clone();
        beyond.extend([65.0, 67.5]);
        assert_eq!(super::runtime_nodes(67.5), beyond);
        assert_eq!(*super::runtime_nodes(89.99).last().unwrap(), 89.99);
    }
}

/// The parameters of the design point at `zenith_deg`: `params` with that
/// zenith, no gusts, the steady design wind on, the paper's PID type, on
/// the default mesh (10 elements per tether, 2 in the leash) whatever the
/// simulated one: the gains are the payload's, which a finer mesh hardly
/// moves, the controller stays the same through a mesh study, and the
/// design's cost (a dense trim and linearisation) stays ~40 ms instead of
/// growing as the cube of the elements.
pub fn design_params(params: &Params, zenith_deg: f64) -> Params {
    let mut p = params.clone();
    let mesh = crate::params::Geometry::default();
    (p.geometry.tether_elements, p.geometry.leash_elements) = (mesh.tether_elements, mesh.leash_elements);
    p.geometry.zenith_deg = zenith_deg;
    p.turbulence.enabled = false;
    p.wind.speed_m_s = params.control.design_wind_m_s;
    p.control.kind = ControllerType::Pid;
    p
}

/// `kind`'s gains for `params` at `zenith_deg` (the paper's PID: its own
/// gains on the diagonal).
pub fn design_at(params: &Params, kind: ControllerType, zenith_deg: f64) -> Result<MatrixGains, LinearError> {
    let n = params.geometry.tethers;
    if kind == ControllerType::Pid {
        let c = &params.controller;
        return Ok(MatrixGains::diagonal(n, c.kp, c.ki, c.kd));
    }
    let p = design_params(params, zenith_deg);
    let at = |e: LinearError| LinearError(format!("{} design at zenith {zenith_deg}°: {}", kind.label(), e.0));
    let (mut plant, y, open) = lar_open_loop_at_hold(&p).map_err(at)?;
    let mass = modes::node_masses(&mut plant, &y);
    match kind {
        ControllerType::Lqr => {
            let (g, _) = lqr::design(&open, &plant.model, &mass, &LQR_WEIGHTS).map_err(at)?;
            Ok(from_winch_gains(&g))
        }
        _ => {
            let [mr, cr, kr, br] = lqr::payload_model(&open, &plant.model, &mass).map_err(at)?;
            let d = lqr::distance_jacobian(&plant.model, &open.y0);
            let kd = scheduled_kd(&mr, &cr, &kr, &br, &d, params.control.heave_damping_ratio).map_err(at)?;
            Ok(MatrixGains::diagonal(n, SCHEDULED_KP, SCHEDULED_KI, kd))
        }
    }
}

/// Matrix gains from [`lqr::WinchGains`].
pub fn from_winch_gains(g: &lqr::WinchGains) -> MatrixGains {
    let flat = |m: &DMatrix<f64>| (0..m.nrows()).flat_map(|r| (0..m.ncols()).map(move |c| (r, c))).map(|(r, c)| m[(r, c)]).collect();
    MatrixGains { n: g.kp.nrows(), kp: flat(&g.kp), ki: flat(&g.ki), kd: flat(&g.kd) }
}

/// The closed loop of the payload's reduced model M ẍ + C ẋ + K x = B u
/// under independent loops (kp, ki, kd) on the distance errors
/// e = −D x: states (x, ẋ, ∫x), 9 × 9.
pub fn reduced_closed_loop(m: &DMatrix<f64>, c: &DMatrix<f64>, k: &DMatrix<f64>, b: &DMatrix<f64>, d: &DMatrix<f64>, gains: [f64; 3]) -> Result<DMatrix<f64>, LinearError> {
    let [kp, ki, kd] = gains;
    let minv = m.clone().try_inverse().ok_or_else(|| LinearError("singular reduced mass".into()))?;
    let bd = b * d;
    let mut a = DMatrix::zeros(9, 9);
    a.view_mut((0, 3), (3, 3)).copy_from(&DMatrix::identity(3, 3));
    a.view_mut((3, 0), (3, 3)).copy_from(&(-&minv * (k + &bd * kp)));
    a.view_mut((3, 3), (3, 3)).copy_from(&(-&minv * (c + &bd * kd)));
    a.view_mut((3, 6), (3, 3)).copy_from(&(-&minv * (&bd * ki)));
    a.view_mut((6, 0), (3, 3)).copy_from(&DMatrix::identity(3, 3));
    Ok(a)
}

/// Least damping ratio −Re λ / |λ| over the eigenvalues of `a` (a growing
/// real pole counts −1).
pub fn least_damping_ratio(a: &DMatrix<f64>) -> Result<f64, LinearError> {
    let ev = modes::eigenvalues(a)?;
    Ok(ev.iter().filter(|l| l.norm() > 1e-12).map(|l| -l.re / l.norm()).fold(f64::INFINITY, f64::min))
}

/// The smallest k_d [s] that gives the reduced closed loop (the paper's k_p
/// and k_i) a least damping ratio of `zeta`: a scan in steps of 0.25 s, then
/// bisection to 1e-4 s.
fn scheduled_kd(m: &DMatrix<f64>, c: &DMatrix<f64>, k: &DMatrix<f64>, b: &DMatrix<f64>, d: &DMatrix<f64>, zeta: f64) -> Result<f64, LinearError> {
    let z = |kd: f64| reduced_closed_loop(m, c, k, b, d, [SCHEDULED_KP, SCHEDULED_KI, kd]).and_then(|a| least_damping_ratio(&a));
    let mut lo = 0.0;
    if z(lo)? >= zeta {
        return Ok(lo);
    }
    let mut hi = lo;
    while z(hi)? < zeta {
        lo = hi;
        hi += 0.25;
        if hi > MAX_KD_S {
            return Err(LinearError(format!("no derivative gain up to {MAX_KD_S} s gives the reduced closed loop a damping ratio of {zeta} (lower controller.heave_damping)")));
        }
    }
    while hi - lo > 1e-4 {
        let mid = 0.5 * (lo + hi);
        if z(mid)? >= zeta { hi = mid } else { lo = mid }
    }
    Ok(hi)
}

/// The runtime gain schedule of `params`' `controller.type`: none for the
/// paper's PID (its tunable gains act), else designed at
/// [`runtime_nodes`] (13 designs, ~0.5 s); the law looks it up at the
/// current desired zenith.
pub fn winch_gains(params: &Params) -> Result<Option<GainSchedule>, String> {
    let kind = params.control.kind;
    if kind == ControllerType::Pid {
        return Ok(None);
    }
    let schedule = design(params, kind, &runtime_nodes(params.geometry.zenith_deg)).map_err(|e| format!("controller.type ({}): {}", kind.label(), e.0))?;
    if !schedule.is_valid() {
        return Err(format!("controller.type ({}): the design gave non-finite gains", kind.label()));
    }
    Ok(Some(schedule))
}
