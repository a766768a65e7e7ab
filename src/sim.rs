//! The simulator: the antenna's system, an integrator and the clock. It
//! sub-steps to any requested time, lends the system the gust pieces the
//! state carries (the system renews them before the steps that need it),
//! guards against divergence, and computes the outputs. No FFI here.

use crate::integrate::{Rk4, Rk43, Ros2};
use crate::lar::{self, PAYLOAD};
use crate::params::{Controller, Method, Params, Wind};
use crate::system::{System, node, node_velocity};
use crate::wind::schedule::GustPieces;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Largest step of the adaptive schemes (ROS2, RK4(3)) [s]: their error control decides below it.
const ADAPTIVE_MAX_STEP_S: f64 = 0.05;
/// Below this the adaptive schemes call the run diverged: a thousandth of
/// the paper's RK4 step, thousands of times shorter than the period of the
/// stiffest mode even at 160 elements per tether (~1100 rad/s). Without it a
/// run away under a destabilising gain took millions of ever shorter steps
/// (a minute of CPU for half a simulated second) before failing.
const ADAPTIVE_MIN_STEP_S: f64 = 1e-6;

/// Why an advance stopped early.
#[derive(Debug, Clone, PartialEq)]
pub enum SimError {
    /// The requested time is not finite or lies in the past.
    BadTime(String),
    /// The state became non-finite or absurd, or an adaptive scheme's step
    /// fell under its floor; the simulator is left at the last good state,
    /// at time `last_good_s`.
    Diverged {
        /// Time of the last good state [s].
        last_good_s: f64,
    },
}

impl std::fmt::Display for SimError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SimError::BadTime(s) => write!(f, "{s}"),
            SimError::Diverged { last_good_s } => {
                write!(f, "the simulation diverged after t = {last_good_s} s (state not finite or absurd, or the adaptive step under its floor); check the gains and the solver step")
            }
        }
    }
}

impl std::error::Error for SimError {}

/// Everything that changes during a run: enough to roll back and re-step bit
/// for bit, and small enough to copy at every communication step.
#[derive(Debug, PartialEq, Serialize, Deserialize)]
pub struct SimState {
    /// Simulation time [s].
    pub t: f64,
    /// ODE state (positions, velocities, controller integrals).
    pub y: Vec<f64>,
    /// The gusts' cubic pieces (none before the onset, or after the wind
    /// changed: the next advance starts them afresh).
    pub gusts: GustPieces,
    /// Distance the gradient wind has run since the onset, ∫ U_g dt [m]: the
    /// frozen field's travel (integrated, so a tunable change of the wind speed
    /// or onset mid-run does not shift the whole gust field).
    pub wind_run_m: f64,
    /// Step the adaptive scheme tries next [s] (0: not yet chosen) and the
    /// error of its last step, kept so that an advance goes on where the
    /// last one ended instead of searching for the step again.
    pub adaptive_step_s: f64,
    /// See `adaptive_step_s`.
    pub adaptive_error: f64,
    /// Winch payout inputs [m].
    pub payout_m: Vec<f64>,
    /// Tunable wind.
    pub wind: Wind,
    /// Tunable controller.
    pub controller: Controller,
}

impl Clone for SimState {
    fn clone(&self) -> Self {
        let Self { t, y, gusts, wind_run_m, adaptive_step_s, adaptive_error, payout_m, wind, controller } = self;
        Self { t: *t, y: y.clone(), gusts: gusts.clone(), wind_run_m: *wind_run_m, adaptive_step_s: *adaptive_step_s, adaptive_error: *adaptive_error, payout_m: payout_m.clone(), wind: wind.clone(), controller: controller.clone() }
    }
    /// Field by field, reusing the buffers: rollbacks (`restore`, `reset`)
    /// copy a state at every step in some importers. (The destructuring
    /// makes a new field a compile error here, not a field left behind.)
    fn clone_from(&mut self, s: &Self) {
        let Self { t, y, gusts, wind_run_m, adaptive_step_s, adaptive_error, payout_m, wind, controller } = s;
        (self.t, self.wind_run_m, self.adaptive_step_s, self.adaptive_error) = (*t, *wind_run_m, *adaptive_step_s, *adaptive_error);
        self.y.clone_from(y);
        self.gusts.clone_from(gusts);
        self.payout_m.clone_from(payout_m);
        self.wind.clone_from(wind);
        self.controller.clone_from(controller);
    }
}

/// The quantities a user reads after a step.
#[derive(Debug, Clone, PartialEq)]
pub struct Outputs {
    /// Payload position [m].
    pub payload_m: Vector3<f64>,
    /// Payload velocity [m/s].
    pub payload_velocity_m_s: Vector3<f64>,
    /// In-plane (focal-plane) error magnitude |e − (e·n) n| [m].
    pub focal_plane_error_m: f64,
    /// Out-of-plane error e·n along the hemisphere normal [m].
    pub out_of_plane_error_m: f64,
    /// Tension at the winch end of every tether [N].
    pub winch_tension_n: Vec<f64>,
    /// Current unstretched length of every tether [m].
    pub tether_length_m: Vec<f64>,
    /// Payload-to-winch distance of every tether [m].
    pub winch_distance_m: Vec<f64>,
    /// Aerostat position [m].
    pub aerostat_m: Vector3<f64>,
    /// Tension of the leash's bottom element, at the payload [N].
    pub leash_tension_n: f64,
    /// Whether the tensions were computed (they take a right-hand-side
    /// evaluation; see [`Simulator::outputs_with`]). Without them they are NaN.
    pub has_forces: bool,
}

/// Focal-plane decomposition of the payload error: (in-plane magnitude,
/// out-of-plane component) for position `p`, target `p_d` and unit normal `n`.
pub fn focal_plane_error(p: &Vector3<f64>, p_d: &Vector3<f64>, n: &Vector3<f64>) -> (f64, f64) {
    let e = p - p_d;
    let out = e.dot(n);
    ((e - n * out).norm(), out)
}

/// A running simulation of the antenna.
#[derive(Debug, Clone)]
pub struct Simulator {
    params: Params,
    system: System,
    leash: usize,
    aerostat: usize,
    integrator: Rk4,
    ros2: Ros2,
    rk43: Rk43,
    state: SimState,
    initial: SimState,
    y_good: Vec<f64>,
    scratch: Vec<f64>,
    p_d: Vector3<f64>,
    normal: Vector3<f64>,
}

impl Simulator {
    /// Builds the antenna of `params` at rest at its equilibrium, t = 0.
    pub fn new(params: Params) -> Result<Self, String> {
        let antenna = lar::build(&params)?;
        let dim = antenna.y0.len();
        let p_d = Vector3::from(params.geometry.desired_payload_position());
        let state = SimState {
            t: 0.0,
            y: antenna.y0,
            gusts: GustPieces::default(),
            adaptive_step_s: 0.0,
            adaptive_error: 1.0,
            wind_run_m: 0.0,
            payout_m: vec![0.0; params.geometry.tethers],
            wind: params.wind.clone(),
            controller: params.controller.clone(),
        };
        let (mut ros2, mut rk43) = (
            Ros2::new(dim, params.solver.tolerance, ADAPTIVE_MAX_STEP_S, ADAPTIVE_MAX_STEP_S),
            Rk43::new(dim, params.solver.tolerance, ADAPTIVE_MAX_STEP_S, ADAPTIVE_MAX_STEP_S),
        );
        (ros2.min_step, rk43.min_step) = (ADAPTIVE_MIN_STEP_S, ADAPTIVE_MIN_STEP_S);
        Ok(Self {
            system: antenna.system,
            leash: antenna.leash,
            aerostat: antenna.aerostat,
            integrator: Rk4::new(dim),
            ros2,
            rk43,
            initial: state.clone(),
            y_good: vec![0.0; dim],
            scratch: vec![0.0; dim],
            normal: p_d / p_d.norm(),
            p_d,
            state,
            params,
        })
    }

    /// The parameters it was built from (tunables as at construction).
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// Current simulation time [s].
    pub fn time(&self) -> f64 {
        self.state.t
    }

    /// Desired payload position p_d [m].
    pub fn desired_payload(&self) -> Vector3<f64> {
        self.p_d
    }

    /// The assembled system (read-only).
    pub fn system(&self) -> &System {
        &self.system
    }

    /// Work counters of the adaptive schemes (zero under RK4; RK4(3) has no factorisations).
    pub fn solver_stats(&self) -> crate::integrate::ros2::Ros2Stats {
        let (r, e) = (self.ros2.stats, self.rk43.stats);
        crate::integrate::ros2::Ros2Stats { steps: r.steps + e.steps, rejected: r.rejected + e.rejected, evaluations: r.evaluations + e.evaluations, factorizations: r.factorizations }
    }

    /// Gust velocity over the local mean speed at free node `i` now (zero
    /// before the gusts start).
    pub fn gust_over_u(&self, i: usize) -> [f64; 3] {
        let [dx, dy] = crate::wind::mean::direction(&self.state.wind);
        let r = node(&self.state.y, self.system.n_free, i);
        self.state.gusts.at_node(i, self.state.t, r.x * dx + r.y * dy, r.z)
    }

    /// Evaluates the gust sums at every right-hand-side evaluation instead of
    /// following the cubic pieces: the continuous field, several times slower;
    /// for studies of the pieces' accuracy, not a model option.
    pub fn set_exact_gusts(&mut self, exact: bool) {
        self.system.gust_exact = exact;
    }

    /// Lowers the instruction-set level of the hot loops (for benchmarks and
    /// the tests of the paths' agreement; the best the CPU runs by default).
    pub fn limit_simd(&mut self, level: crate::fastmath::Simd) {
        self.system.simd = level.usable();
    }

    /// The current state.
    pub fn state(&self) -> &SimState {
        &self.state
    }

    /// Number of tethers.
    pub fn tethers(&self) -> usize {
        self.system.winches.len()
    }

    /// Sets the payout of winch `j` (0-based) [m]: unstretched length paid out since
    /// the equilibrium, positive lengthens. Rejects NaN and payouts that would
    /// shorten a tether below 5 % of its initial length.
    pub fn set_payout(&mut self, j: usize, payout_m: f64) -> Result<(), String> {
        self.check_payout(j, payout_m)?;
        self.state.payout_m[j] = payout_m;
        Ok(())
    }

    /// Changes the wind (tunable between steps).
    pub fn set_wind(&mut self, wind: Wind) -> Result<(), String> {
        wind.validate().map_err(|e| e.to_string())?;
        if wind != self.state.wind {
            // The pieces ahead were sampled for the old wind.
            self.state.gusts.clear();
        }
        self.state.wind = wind;
        Ok(())
    }

    /// Changes the controller gains or switch (tunable between steps).
    pub fn set_controller(&mut self, c: Controller) -> Result<(), String> {
        c.validate().map_err(|e| e.to_string())?;
        self.state.controller = c;
        Ok(())
    }

    /// Pushes the state's inputs and tunables into the system.
    fn load_inputs(&mut self) {
        for (w, &p) in self.system.winches.iter_mut().zip(&self.state.payout_m) {
            w.payout_m = p;
        }
        self.system.wind.clone_from(&self.state.wind);
        self.system.controller.clone_from(&self.state.controller);
    }

    /// Tells the system whether the wind blows at time `t` (from `eps` before
    /// the onset, as the events are taken) and how far it has run by then.
    fn set_wind_clock(&mut self, t: f64, eps: f64) {
        self.system.wind_active = t >= self.state.wind.onset_s - eps;
        (self.system.wind_run_m, self.system.wind_run_t_s) = (self.state.wind_run_m, t);
    }

    /// Lends the state's gust pieces to the system, or takes them back: a
    /// swap, not a copy (they are tens of kB).
    fn swap_gust_pieces(&mut self) {
        std::mem::swap(&mut self.system.gust_pieces, &mut self.state.gusts);
    }

    /// Integrates to time `t_end` [s] with `solver.method`: fixed steps of
    /// `solver.step_s`, or the adaptive scheme's own; both stop at the wind
    /// onset and land exactly on `t_end`.
    pub fn advance_to(&mut self, t_end: f64) -> Result<(), SimError> {
        if !t_end.is_finite() || t_end < self.state.t {
            return Err(SimError::BadTime(format!("cannot advance from t = {} s to t = {t_end} s", self.state.t)));
        }
        self.load_inputs();
        self.swap_gust_pieces();
        let result = self.advance_with_pieces(t_end);
        self.swap_gust_pieces();
        // After a divergence the schemes' step is under their floor: the
        // state then says "none chosen", so that going on from it (with
        // better gains, say) starts from the largest step.
        (self.state.adaptive_step_s, self.state.adaptive_error) = match (self.params.solver.method, &result) {
            (_, Err(_)) => (0.0, 1.0),
            (Method::Ros2, _) => (self.ros2.h, 1.0),
            (Method::Rk43, _) => (self.rk43.h, self.rk43.err_prev),
            _ => (0.0, 1.0),
        };
        result
    }

    /// [`advance_to`](Self::advance_to) with the gust pieces lent to the system.
    fn advance_with_pieces(&mut self, t_end: f64) -> Result<(), SimError> {
        // The adaptive scheme starts every call from the state (a fresh
        // factorisation, the step and error the state carries), so a rollback
        // re-steps bit for bit.
        self.ros2.invalidate();
        let h0 = if self.state.adaptive_step_s > 0.0 { self.state.adaptive_step_s } else { ADAPTIVE_MAX_STEP_S };
        (self.ros2.h, self.rk43.h, self.rk43.err_prev) = (h0, h0, self.state.adaptive_error);
        self.system.reset_caches();
        let dt = self.params.solver.step_s;
        let eps = 1e-12 * t_end.abs().max(1.0);
        let mut t = self.state.t;
        while t_end - t > eps {
            // The wind onset, a jump in the forcing, falls on a step boundary,
            // whatever the communication grid. The gust pieces are C¹ at
            // their ends: steps go across them, and the system renews them
            // before the step that would pass the finest one's end.
            let onset = self.state.wind.onset_s;
            self.set_wind_clock(t, eps);
            let mut stop = t_end;
            if !self.system.wind_active && onset < stop {
                stop = onset;
            }
            let h = if stop - t < dt * (1.0 + 1e-9) { stop - t } else { dt };
            self.y_good.copy_from_slice(&self.state.y);
            // Adaptive steps go up to the onset or the end; their failure (the
            // step fell below its floor) is a divergence, with the state left
            // at the last accepted step.
            let (h, failed) = match self.params.solver.method {
                Method::Ros2 => match self.ros2.integrate(&mut self.system, t, stop, &mut self.state.y) {
                    Ok(()) => (stop - t, false),
                    Err((_, reached)) => (reached - t, true),
                },
                Method::Rk43 => match self.rk43.integrate_at(self.system.simd, &mut self.system, t, stop, &mut self.state.y) {
                    Ok(()) => (stop - t, false),
                    Err(reached) => (reached - t, true),
                },
                _ => {
                    let h = crate::integrate::allowed_step(&mut self.system, t, h, &self.state.y);
                    self.integrator.step_at(self.system.simd, &mut self.system, t, h, &mut self.state.y);
                    (h, false)
                }
            };
            if failed || !self.state_is_sane() {
                return Err(self.diverged(t, h, failed));
            }
            if self.system.wind_active {
                self.state.wind_run_m += self.state.wind.speed_m_s * h;
            }
            t += h;
            if (stop - t).abs() <= eps {
                t = stop; // land exactly on the event or the communication point
            }
        }
        self.state.t = t_end;
        Ok(())
    }

    /// Leaves the state at the last good one after a divergence in the
    /// interval from `t`: the adaptive scheme's last accepted step `h` on
    /// (when it `failed` and that state is sane), else the state at `t`. The
    /// gust pieces renewed ahead of it within the interval are dropped if
    /// they no longer cover it (the next advance starts them afresh), so the
    /// state is one a restore accepts.
    fn diverged(&mut self, t: f64, h: f64, failed: bool) -> SimError {
        let last_good = if failed && h > 0.0 && self.state_is_sane() {
            if self.system.wind_active {
                self.state.wind_run_m += self.state.wind.speed_m_s * h;
            }
            t + h
        } else {
            self.state.y.copy_from_slice(&self.y_good);
            t
        };
        let groups = self.system.gusts.as_ref().map_or(0, |g| g.groups().len());
        if self.system.gust_pieces.check(groups, self.system.n_free, last_good).is_err() {
            self.system.gust_pieces.clear();
        }
        self.state.t = last_good;
        SimError::Diverged { last_good_s: last_good }
    }

    /// Finite, and no node farther than 100 km from the origin. Checked after
    /// every step, so without early exits: one vectorised pass (NaN fails
    /// both comparisons; ±∞ fails the first).
    fn state_is_sane(&self) -> bool {
        let np = 3 * self.system.n_free;
        let (pos, rest) = self.state.y.split_at(np);
        let near = pos.iter().fold(true, |ok, v| ok & (v.abs() < 1e5));
        near & rest.iter().fold(true, |ok, v| ok & v.is_finite())
    }

    /// Starts the clock at `t0` [s] instead of 0 (before any step).
    pub fn start_at(&mut self, t0: f64) {
        self.state.t = t0;
        self.state.gusts.clear();
        self.initial.clone_from(&self.state);
    }

    /// True when `p` differs from the construction parameters only in the
    /// tunables (wind, controller), which [`SimState`] carries.
    pub fn same_structure(&self, p: &Params) -> bool {
        // Field by field, without a copy (it runs at every fmi2DoStep); the
        // pattern names every field, so a new one must be placed here.
        let Params { geometry, tether, leash, payload, aerostat, environment, wind: _, turbulence, controller: _, solver } = p;
        let s = &self.params;
        *geometry == s.geometry
            && *tether == s.tether
            && *leash == s.leash
            && *payload == s.payload
            && *aerostat == s.aerostat
            && *environment == s.environment
            && *turbulence == s.turbulence
            && *solver == s.solver
    }

    /// Checks a payout for winch `j` without applying it.
    pub fn check_payout(&self, j: usize, payout_m: f64) -> Result<(), String> {
        let w = self.system.winches.get(j).ok_or_else(|| format!("no winch {}", j + 1))?;
        if !payout_m.is_finite() {
            return Err(format!("winch{}.payout must be finite, got {payout_m}", j + 1));
        }
        let min = -(1.0 - self.system.min_length_fraction) * w.base_length_m;
        if payout_m <= min {
            return Err(format!("winch{}.payout = {payout_m} m would shorten the tether below {:.1} m", j + 1, w.base_length_m + min));
        }
        Ok(())
    }

    /// Returns to the post-construction state.
    pub fn reset(&mut self) {
        self.state.clone_from(&self.initial);
    }

    /// Replaces the dynamic state (a rollback); rejects a state of another shape.
    pub fn restore(&mut self, s: &SimState) -> Result<(), String> {
        if s.y.len() != self.state.y.len() || s.payout_m.len() != self.state.payout_m.len() {
            return Err("the state belongs to a model of another size".into());
        }
        let groups = self.system.gusts.as_ref().map_or(0, |g| g.groups().len());
        s.gusts.check(groups, self.system.n_free, s.t)?;
        if !s.t.is_finite() || s.y.iter().any(|v| !v.is_finite()) {
            return Err("the state holds non-finite values".into());
        }
        if !(s.adaptive_step_s.is_finite() && s.adaptive_step_s >= 0.0 && s.adaptive_error.is_finite() && s.adaptive_error > 0.0) {
            return Err("the state's adaptive step is not a finite positive number".into());
        }
        s.wind.validate().map_err(|e| e.to_string())?;
        s.controller.validate().map_err(|e| e.to_string())?;
        self.state.clone_from(s);
        Ok(())
    }

    /// The outputs at the current state.
    pub fn outputs(&mut self) -> Outputs {
        self.outputs_with(true)
    }

    /// The outputs at the current state; the tensions (which take an
    /// evaluation of every force, a few per cent of a 10 ms RK4 interval)
    /// only when `forces`, NaN otherwise.
    pub fn outputs_with(&mut self, forces: bool) -> Outputs {
        self.load_inputs();
        if forces {
            self.set_wind_clock(self.state.t, 1e-12 * self.state.t.abs().max(1.0));
            self.swap_gust_pieces();
            self.system.observe(self.state.t, &self.state.y, &mut self.scratch);
            self.swap_gust_pieces();
        } else {
            self.system.set_winch_lengths(&self.state.y);
        }
        let force = |v: f64| if forces { v } else { f64::NAN };
        let y = &self.state.y;
        let p = node(y, self.system.n_free, PAYLOAD);
        let v = node_velocity(y, self.system.n_free, PAYLOAD);
        let (fp, oop) = focal_plane_error(&p, &self.p_d, &self.normal);
        let winches = &self.system.winches;
        Outputs {
            payload_m: p,
            payload_velocity_m_s: v,
            focal_plane_error_m: fp,
            out_of_plane_error_m: oop,
            winch_tension_n: winches.iter().map(|w| force(self.system.cables[w.cable].tension_n[0])).collect(),
            tether_length_m: winches.iter().map(|w| self.system.cables[w.cable].length_m).collect(),
            winch_distance_m: winches.iter().map(|w| (p - w.position).norm()).collect(),
            aerostat_m: node(y, self.system.n_free, self.aerostat),
            leash_tension_n: force(self.system.cables[self.leash].tension_n[0]),
            has_forces: forces,
        }
    }

    /// Positions of every node, fixed winch nodes included [m].
    pub fn node_positions(&self) -> Vec<Vector3<f64>> {
        self.system.node_positions(&self.state.y)
    }
}
