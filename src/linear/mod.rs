//! Linearisation of the plant about an operating point, and its modes.
//!
//! The plant is ẏ = f(y, u) with y the model's state (positions, velocities,
//! and the controller integrals when the controller is on) and u the winch
//! payouts; the outputs are z = g(y, u): the payload position and the
//! tension at the winch end of every tether. About an equilibrium (y₀, u₀)
//! with f(y₀, u₀) = 0,
//!
//! δẏ = A δy + B δu,  δz = C δy + D δu.
//!
//! Every matrix comes from the real right-hand side ([`crate::rhs`]) by
//! central finite differences, one column per state or input component, with
//! the steps of [`FdSteps`] (documented and tested there). With the
//! controller off (or k_i = 0) the integrals do not act: they are left out
//! of the state, so A is 6n × 6n for n free nodes; with it on they are in, and A
//! is the closed loop's (the PID acts through the right-hand side itself).
//!
//! Operating points ([`trim`]): the still-air equilibrium of
//! [`crate::lar::build`] is polished by Newton; in steady wind (no gusts) the
//! equilibrium is found by Newton's method on the static residual, with the
//! wind raised in steps from still air (continuation). Newton, not settling
//! by simulation, because an operating point is wanted whether or not it is
//! stable: the linearisation then shows the instability. With the
//! controller on, its integrals are unknowns too and the trim holds the
//! payload at distance L_d from every winch (the integrators' equilibrium);
//! with it off, the payouts stay at their values and the wind pushes the
//! payload off its target.
//!
//! [`modes`] decomposes A into its modes; [`lqr`] solves the Riccati
//! equation for a linear-quadratic regulator.

pub mod lqr;
pub mod modes;
pub mod schedule;

use crate::forcing::{Gusts, WindClock};
use crate::lar;
use crate::model::Model;
use crate::params::Params;
use crate::plant::Plant;
use nalgebra::{DMatrix, DVector};
use serde::Serialize;

/// Why a linearisation could not be made.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearError(pub String);

impl std::fmt::Display for LinearError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "linearisation: {}", self.0)
    }
}

impl std::error::Error for LinearError {}

/// Finite-difference steps, one per kind of state component and for the
/// inputs. Central differences have a truncation error O(h²) and a rounding
/// error O(ε |F| / h), where |F| is the size of the forces that cancel at a
/// node (the tension, ~2e4 N here, over the node's mass): h ≈ ε^{1/3} × the
/// length over which the forces change appreciably balances the two. For
/// positions and payouts that length is the shortest element's unstretched
/// length (the tension changes by EA·h/l_e); for velocities it is a speed
/// over which drag changes appreciably, 1 m/s; for the integrals 1 m·s. In
/// still air drag is quadratic in the velocity with a kink at zero relative
/// speed: the central difference of |v| v over ±h is h, not 0, so the
/// velocity step is kept small (1e-6 m/s: a damping error of ρ C_d A · 1e-6,
/// below 1e-4 N·s/m for the aerostat) rather than at the balance point.
/// `tests/linear_validation.rs` checks that halving and doubling the steps
/// changes A by less than 1e-6 of its norm.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FdSteps {
    /// Step of every position component [m].
    pub position_m: f64,
    /// Step of every velocity component [m/s].
    pub velocity_m_s: f64,
    /// Step of every controller integral [m·s].
    pub integral_m_s: f64,
    /// Step of every payout [m].
    pub payout_m: f64,
}

impl FdSteps {
    /// The steps for `model`: ε^{1/3} ≈ 6e-6 of its shortest element's
    /// unstretched length for positions and payouts, 1e-6 m/s for velocities,
    /// 6e-6 m·s for the integrals (see the type's documentation).
    pub fn for_model(model: &Model) -> Self {
        let shortest = model
            .cables
            .iter()
            .flat_map(|c| (0..c.elements()).map(move |e| c.element_length_m(e, c.length_m)))
            .fold(f64::INFINITY, f64::min);
        let shortest = if shortest.is_finite() && shortest > 0.0 { shortest } else { 1.0 };
        let cbrt_eps = f64::EPSILON.cbrt();
        Self { position_m: cbrt_eps * shortest, velocity_m_s: 1e-6, integral_m_s: cbrt_eps, payout_m: cbrt_eps * shortest }
    }

    /// Every step times `k` (for the step-sensitivity test).
    pub fn scaled(self, k: f64) -> Self {
        Self { position_m: k * self.position_m, velocity_m_s: k * self.velocity_m_s, integral_m_s: k * self.integral_m_s, payout_m: k * self.payout_m }
    }
}

/// A linear state-space model δẏ = A δy + B δu, δz = C δy + D δu about an
/// operating point, with the names and units of its components.
#[derive(Debug, Clone, Serialize)]
pub struct StateSpace {
    /// State matrix (n × n).
    #[serde(serialize_with = "rows")]
    pub a: DMatrix<f64>,
    /// Input matrix (n × m): per metre of payout.
    #[serde(serialize_with = "rows")]
    pub b: DMatrix<f64>,
    /// Output matrix (p × n).
    #[serde(serialize_with = "rows")]
    pub c: DMatrix<f64>,
    /// Feed-through (p × m): the tensions respond to a payout at once.
    #[serde(serialize_with = "rows")]
    pub d: DMatrix<f64>,
    /// Index in the model's state vector of every state component.
    pub state_index: Vec<usize>,
    /// Name of every state component, e.g. `x[3]` (position x of free node 3,
    /// m), `vz[0]` (m/s), `int[1]` (controller integral of winch 2, m·s).
    pub state_names: Vec<String>,
    /// Name of every input (`payout[j]`, m).
    pub input_names: Vec<String>,
    /// Name of every output (`payload.x` … m, `tension[j]` N).
    pub output_names: Vec<String>,
    /// The operating point: the full model state y₀.
    pub y0: Vec<f64>,
    /// Payouts u₀ [m].
    pub u0: Vec<f64>,
    /// Outputs z₀ at the operating point.
    pub z0: Vec<f64>,
    /// Largest |ẏ| component at the operating point (velocity rows in
    /// m/s², integral rows in m): how well it is an equilibrium.
    pub residual: f64,
    /// Disturbance input (n × 1): δẏ per m/s of a change of the steady
    /// gradient wind speed U_g (its direction and profile held).
    #[serde(serialize_with = "rows")]
    pub e_wind: DMatrix<f64>,
    /// Its feed-through to the outputs (p × 1).
    #[serde(serialize_with = "rows")]
    pub f_wind: DMatrix<f64>,
    /// The steps the matrices were made with.
    pub steps: FdSteps,
}

fn rows<S: serde::Serializer>(m: &DMatrix<f64>, s: S) -> Result<S::Ok, S::Error> {
    use serde::ser::SerializeSeq;
    let mut seq = s.serialize_seq(Some(m.nrows()))?;
    for r in 0..m.nrows() {
        let row: Vec<f64> = m.row(r).iter().copied().collect();
        seq.serialize_element(&row)?;
    }
    seq.end()
}

/// The indices of the state components the linearisation keeps: every
/// position and velocity, the integrals when they act ([`integrals_act`]),
/// and the mesh lengths of remeshed tethers.
pub fn kept_states(plant: &Plant) -> Vec<usize> {
    let layout = plant.model.layout;
    let mut idx: Vec<usize> = (0..6 * layout.free_nodes()).collect();
    if integrals_act(plant) {
        idx.extend(layout.integral_run());
    }
    // Remeshed tethers' mesh lengths (none otherwise): their lag is in the loop.
    idx.extend(layout.mesh_run());
    idx
}

/// Whether the controller integrals are states of the linear model: the
/// controller is on and its integral gain is not zero (with k_i = 0 they
/// neither act nor settle).
pub fn integrals_act(plant: &Plant) -> bool {
    plant.controller.enabled && plant.model.winch_gains.as_ref().map_or(plant.controller.ki != 0.0, |g| g.has_integral())
}

/// Name of state component `i` of the model's state vector.
pub fn state_name(model: &Model, i: usize) -> String {
    let nf = model.n_free();
    let comp = ["x", "y", "z", "vx", "vy", "vz"];
    if i < 6 * nf { format!("{}[{}]", comp[i / nf], i % nf) } else { format!("int[{}]", i - 6 * nf) }
}

/// ẏ = f(y) for the plant's current forcing, and the outputs, at the
/// payouts' reference time (where they equal `payout_m`).
fn eval(plant: &mut Plant, y: &[f64], dy: &mut [f64], z: &mut [f64]) {
    let t = plant.payout_t_s;
    plant.rhs().evaluate(t, y, dy);
    let m = &plant.model;
    let p = m.layout.position(y, m.measured_node);
    z[..3].copy_from_slice(p.as_slice());
    let t = plant.ws.element_tensions_n();
    for (j, w) in m.winches.iter().enumerate() {
        z[3 + j] = t[m.cable_first_element[w.cable]];
    }
}

/// The step of state component `i`.
fn state_step(model: &Model, steps: &FdSteps, i: usize) -> f64 {
    let nf = model.n_free();
    if i < 3 * nf {
        steps.position_m
    } else if i < 6 * nf {
        steps.velocity_m_s
    } else {
        steps.integral_m_s
    }
}

/// Linearises `plant` (its current wind, controller, payouts and clock;
/// gusts should be calm; payout rates zero) about state `y` by central
/// differences with `steps`: 2 (n + m) evaluations of the right-hand side.
pub fn linearise(plant: &mut Plant, y: &[f64], steps: &FdSteps) -> Result<StateSpace, LinearError> {
    let dim = plant.model.dim();
    if y.len() != dim {
        return Err(LinearError(format!("state of length {} for a model of {dim}", y.len())));
    }
    if y.iter().any(|v| !v.is_finite()) {
        return Err(LinearError("the operating point is not finite".into()));
    }
    for (what, h) in [("position", steps.position_m), ("velocity", steps.velocity_m_s), ("integral", steps.integral_m_s), ("payout", steps.payout_m)] {
        if !(h.is_finite() && h > 0.0) {
            return Err(LinearError(format!("the {what} step must be positive and finite, got {h}")));
        }
    }
    if plant.payout_rate_m_s.iter().any(|&r| r != 0.0) {
        return Err(LinearError("an operating point holds its payouts: set the payout rates to zero".into()));
    }
    plant.ws.begin();
    let idx = kept_states(plant);
    let (n, m, p) = (idx.len(), plant.model.winches.len(), 3 + plant.model.winches.len());
    let (mut dy_p, mut dy_m, mut z_p, mut z_m) = (vec![0.0; dim], vec![0.0; dim], vec![0.0; p], vec![0.0; p]);
    let mut dy0 = vec![0.0; dim];
    let mut z0 = vec![0.0; p];
    eval(plant, y, &mut dy0, &mut z0);
    let residual = idx.iter().map(|&i| dy0[i].abs()).fold(0.0, f64::max);
    let (mut a, mut b, mut c, mut d) = (DMatrix::zeros(n, n), DMatrix::zeros(n, m), DMatrix::zeros(p, n), DMatrix::zeros(p, m));
    let mut yp = y.to_vec();
    for (col, &i) in idx.iter().enumerate() {
        let h = state_step(&plant.model, steps, i);
        yp[i] = y[i] + h;
        eval(plant, &yp, &mut dy_p, &mut z_p);
        yp[i] = y[i] - h;
        eval(plant, &yp, &mut dy_m, &mut z_m);
        yp[i] = y[i];
        for (row, &k) in idx.iter().enumerate() {
            a[(row, col)] = (dy_p[k] - dy_m[k]) / (2.0 * h);
        }
        for r in 0..p {
            c[(r, col)] = (z_p[r] - z_m[r]) / (2.0 * h);
        }
    }
    let u0 = plant.payout_m.clone();
    for j in 0..m {
        let h = steps.payout_m;
        plant.payout_m[j] = u0[j] + h;
        eval(plant, y, &mut dy_p, &mut z_p);
        plant.payout_m[j] = u0[j] - h;
        eval(plant, y, &mut dy_m, &mut z_m);
        plant.payout_m[j] = u0[j];
        for (row, &k) in idx.iter().enumerate() {
            b[(row, j)] = (dy_p[k] - dy_m[k]) / (2.0 * h);
        }
        for r in 0..p {
            d[(r, j)] = (z_p[r] - z_m[r]) / (2.0 * h);
        }
    }
    // The wind: a central difference of 1e-3 m/s (drag is quadratic in it,
    // so the difference is exact but for rounding; at U_g = 0 it gives the
    // true zero).
    let (mut e_wind, mut f_wind) = (DMatrix::zeros(n, 1), DMatrix::zeros(p, 1));
    {
        let (u, h) = (plant.wind.speed_m_s, WIND_STEP_M_S);
        plant.wind.speed_m_s = u + h;
        eval(plant, y, &mut dy_p, &mut z_p);
        plant.wind.speed_m_s = u - h;
        eval(plant, y, &mut dy_m, &mut z_m);
        plant.wind.speed_m_s = u;
        for (row, &k) in idx.iter().enumerate() {
            e_wind[(row, 0)] = (dy_p[k] - dy_m[k]) / (2.0 * h);
        }
        for r in 0..p {
            f_wind[(r, 0)] = (z_p[r] - z_m[r]) / (2.0 * h);
        }
    }
    if a.iter().chain(b.iter()).chain(c.iter()).chain(d.iter()).chain(e_wind.iter()).any(|v| !v.is_finite()) {
        return Err(LinearError("the right-hand side gave a non-finite derivative at the operating point".into()));
    }
    let model = &plant.model;
    let mut output_names: Vec<String> = ["payload.x", "payload.y", "payload.z"].iter().map(|s| s.to_string()).collect();
    output_names.extend((0..m).map(|j| format!("tension[{j}]")));
    Ok(StateSpace {
        a,
        b,
        c,
        d,
        state_names: idx.iter().map(|&i| state_name(model, i)).collect(),
        state_index: idx,
        input_names: (0..m).map(|j| format!("payout[{j}]")).collect(),
        output_names,
        y0: y.to_vec(),
        u0,
        z0,
        residual,
        e_wind,
        f_wind,
        steps: *steps,
    })
}

/// Step of the steady wind speed for [`StateSpace::e_wind`] [m/s].
pub const WIND_STEP_M_S: f64 = 1e-3;

/// Options of [`trim`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrimOptions {
    /// Largest acceleration [m/s²] and distance error [m] accepted.
    pub tolerance: f64,
    /// Newton iterations per continuation stage.
    pub max_iterations: usize,
    /// Largest wind-speed increase per continuation stage [m/s].
    pub wind_stage_m_s: f64,
}

impl Default for TrimOptions {
    fn default() -> Self {
        Self { tolerance: 1e-9, max_iterations: 30, wind_stage_m_s: 2.5 }
    }
}

/// The unknowns of the trim (positions, and the integrals with the
/// controller on) and the residual rows (accelerations, distance errors).
fn trim_indices(plant: &Plant) -> (Vec<usize>, Vec<usize>) {
    let layout = plant.model.layout;
    let (mut unknowns, mut rows): (Vec<usize>, Vec<usize>) = (layout.positions().collect(), layout.velocities().collect());
    if integrals_act(plant) {
        unknowns.extend(layout.integral_run());
        rows.extend(layout.integral_run());
    }
    (unknowns, rows)
}

/// Newton's method on the static residual at the plant's current forcing,
/// from `y` (velocities set to zero). Returns the largest residual left.
fn newton(plant: &mut Plant, y: &mut [f64], steps: &FdSteps, opts: &TrimOptions) -> Result<f64, LinearError> {
    let dim = plant.model.dim();
    y[plant.model.layout.velocities()].fill(0.0);
    let (unknowns, rows) = trim_indices(plant);
    let k = unknowns.len();
    let mut dy = vec![0.0; dim];
    let mut dz = vec![0.0; 3 + plant.model.winches.len()];
    let mut resid = |plant: &mut Plant, y: &[f64], dy: &mut [f64]| -> DVector<f64> {
        eval(plant, y, dy, &mut dz);
        DVector::from_iterator(k, rows.iter().map(|&r| dy[r]))
    };
    let norm = |r: &DVector<f64>| r.amax();
    let mut r = resid(plant, y, &mut dy);
    let (mut dp, mut dm) = (vec![0.0; dim], vec![0.0; dim]);
    for _ in 0..opts.max_iterations {
        if !norm(&r).is_finite() {
            return Err(LinearError("the static residual is not finite".into()));
        }
        if norm(&r) <= opts.tolerance {
            return Ok(norm(&r));
        }
        let mut j = DMatrix::zeros(k, k);
        let mut yp = y.to_vec();
        for (col, &i) in unknowns.iter().enumerate() {
            let h = state_step(&plant.model, steps, i);
            yp[i] = y[i] + h;
            let rp = resid(plant, &yp, &mut dp);
            yp[i] = y[i] - h;
            let rm = resid(plant, &yp, &mut dm);
            yp[i] = y[i];
            j.set_column(col, &((rp - rm) / (2.0 * h)));
        }
        let Some(step) = j.lu().solve(&(-&r)) else {
            return Err(LinearError("the static Jacobian is singular (a mechanism, or a slack cable)".into()));
        };
        // Halve the step until the residual falls.
        let mut s = 1.0;
        let before = norm(&r);
        loop {
            for (c, &i) in unknowns.iter().enumerate() {
                yp[i] = y[i] + s * step[c];
            }
            let rt = resid(plant, &yp, &mut dp);
            if norm(&rt) < before || s < 1e-3 {
                y.copy_from_slice(&yp);
                r = rt;
                break;
            }
            s *= 0.5;
        }
    }
    let left = norm(&r);
    if left <= 1e3 * opts.tolerance { Ok(left) } else { Err(LinearError(format!("Newton did not converge: residual {left:.3e} after {} iterations", opts.max_iterations))) }
}

/// Trims `plant` to an equilibrium under its current forcing starting from
/// the still-air state `y` (in place): the wind is raised from 0 to the
/// plant's speed in stages of at most `opts.wind_stage_m_s`, Newton at each.
/// The plant's clock is set active, its gusts calm and its payout rates
/// zero. Returns the residual.
pub fn trim(plant: &mut Plant, y: &mut [f64], opts: &TrimOptions) -> Result<f64, LinearError> {
    plant.gusts = Gusts::calm(plant.model.n_free());
    plant.payout_rate_m_s.fill(0.0);
    plant.clock = WindClock { active: true, run_m: 0.0, run_t_s: 0.0 };
    let steps = FdSteps::for_model(&plant.model);
    let target = plant.wind.speed_m_s;
    let stages = (target / opts.wind_stage_m_s).ceil().max(1.0) as usize;
    let mut left = 0.0;
    for s in 1..=stages {
        plant.wind.speed_m_s = target * s as f64 / stages as f64;
        left = newton(plant, y, &steps, opts).map_err(|e| LinearError(format!("{} (trim at wind {:.2} m/s)", e.0, plant.wind.speed_m_s)))?;
    }
    plant.wind.speed_m_s = target;
    Ok(left)
}

/// The LAR of `params` at its operating point: the antenna built at its
/// still-air equilibrium, turbulence off, the mean wind of `params` on
/// (steady), trimmed ([`trim`]). Returns the plant and the state.
pub fn lar_operating_point(params: &Params) -> Result<(Plant, Vec<f64>, lar::Antenna), LinearError> {
    let antenna = lar::build(params).map_err(LinearError)?;
    let mut plant = antenna.plant.clone();
    let mut y = antenna.y0.clone();
    trim(&mut plant, &mut y, &TrimOptions::default())?;
    Ok((plant, y, antenna))
}

/// The LAR's node groups for [`modes::modes`] and each free node's group:
/// the payload told in its focal frame (`theta`, `phi` in the focal plane
/// along the zenith and azimuth directions, `normal` out of it), the
/// aerostat and the leash in x, y, z, and each tether in its own frame
/// (`axial` along its chord from winch to payload, `sag` across it in its
/// vertical plane, `lateral` horizontal across it).
pub fn lar_groups(params: &Params, model: &Model) -> (Vec<modes::Group>, Vec<usize>) {
    use nalgebra::Vector3;
    let g = &params.geometry;
    let (nt, ne, nl) = (g.tethers, g.tether_elements, g.leash_elements);
    let (za, az) = (g.zenith_deg.to_radians(), g.azimuth_deg.to_radians());
    let n = Vector3::new(az.cos() * za.sin(), az.sin() * za.sin(), za.cos());
    let e_theta = Vector3::new(az.cos() * za.cos(), az.sin() * za.cos(), -za.sin());
    let e_phi = Vector3::new(-az.sin(), az.cos(), 0.0);
    let arr = |v: Vector3<f64>| [v.x, v.y, v.z];
    let names = |a: &str, b: &str, c: &str| [a.to_string(), b.to_string(), c.to_string()];
    let mut groups = vec![
        modes::Group { name: "payload".into(), axes: [arr(e_theta), arr(e_phi), arr(n)], axis_names: names("theta", "phi", "normal") },
        modes::Group::global("aerostat"),
        modes::Group::global("leash"),
    ];
    let p_d = Vector3::from(g.desired_payload_position());
    for (j, w) in model.winches.iter().enumerate() {
        let axial = (p_d - w.position).normalize();
        let lateral = Vector3::z().cross(&axial).normalize();
        let sag = axial.cross(&lateral);
        groups.push(modes::Group { name: format!("tether {}", j + 1), axes: [arr(axial), arr(sag), arr(lateral)], axis_names: names("axial", "sag", "lateral") });
    }
    let mut of = vec![0; 2 + nt * (ne - 1) + (nl - 1)];
    of[1..nl].fill(2);
    of[nl] = 1;
    let mut next = nl + 1;
    for j in 0..nt {
        for _ in 1..ne {
            of[next] = 3 + j;
            next += 1;
        }
    }
    (groups, of)
}

/// The open-loop model of the LAR of `params` at the operating point a
/// controller with integral action holds: the payload at p_d in the steady
/// wind, the tethers at the lengths that hold it there, given as payouts,
/// and the controller off. A controller designed on it ([`lqr::design`])
/// closes the loop about this point ([`lqr::closed_loop`]). Returns the
/// plant (controller off, those payouts), the state and the model.
pub fn lar_open_loop_at_hold(params: &Params) -> Result<(Plant, Vec<f64>, StateSpace), LinearError> {
    let mut p = params.clone();
    // Any gains with integral action hold the payload at p_d; the trim needs
    // only that.
    p.controller = crate::params::Controller { enabled: true, feed_forward: true, kp: 0.0, ki: 1.0, kd: 0.0 };
    let (mut plant, y, _) = lar_operating_point(&p)?;
    let layout = plant.model.layout;
    for (j, &integral) in y[layout.integral_run()].iter().enumerate() {
        plant.payout_m[j] += p.controller.ki * integral;
    }
    plant.controller.enabled = false;
    let steps = FdSteps::for_model(&plant.model);
    let ss = linearise(&mut plant, &y, &steps)?;
    if ss.residual > 1e-6 {
        return Err(LinearError(format!("the held point is not an open-loop equilibrium (residual {:.2e})", ss.residual)));
    }
    Ok((plant, y, ss))
}

/// The response of δẋ = A δx + E w to a unit step of w from rest, sampled
/// every `dt_s` for `steps` samples (exact discretisation: the exponential
/// of [[A, E], [0, 0]] dt, by nalgebra's Padé scaling and squaring).
pub fn step_response(a: &DMatrix<f64>, e: &DMatrix<f64>, dt_s: f64, steps: usize) -> Vec<DVector<f64>> {
    let n = a.nrows();
    let mut aug = DMatrix::zeros(n + 1, n + 1);
    aug.view_mut((0, 0), (n, n)).copy_from(&(a * dt_s));
    aug.view_mut((0, n), (n, 1)).copy_from(&(e.column(0) * dt_s));
    let phi = aug.exp();
    let (f, g) = (phi.view((0, 0), (n, n)).into_owned(), phi.view((0, n), (n, 1)).column(0).into_owned());
    let mut x = DVector::zeros(n);
    (0..steps)
        .map(|_| {
            x = &f * &x + &g;
            x.clone()
        })
        .collect()
}
