//! The simulator: the antenna's model, its forcing (in the state), one
//! stepper and the clock. It sub-steps to any requested time, passes the
//! right-hand side the forcing of each step, guards against divergence, and
//! computes the outputs. No FFI here.

use crate::fastmath::Simd;
use crate::forcing::{FeedForward, Forcing, Gusts, Pointing, WindClock, pointing, winch};
use crate::integrate::ros2::FactorPoint;
use crate::integrate::stepper::Reached;
use crate::integrate::{Scheme, StepStats, Stepper};
use crate::lar::{self, PAYLOAD};
use crate::model::Model;
use crate::params::{Controller, Method, Params, Wind, limits};
use crate::rhs::Rhs;
use crate::wind::schedule::GustPieces;
use crate::workspace::{Extremes, Workspace};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Largest step of the adaptive schemes (ROS2, RK4(3), BS3(2)) [s]: their error control decides below it.
const ADAPTIVE_MAX_STEP_S: f64 = 0.05;
/// Below this the adaptive schemes call the run diverged: a thousandth of
/// the paper's RK4 step, thousands of times shorter than the period of the
/// stiffest mode even at 160 elements per tether (~1100 rad/s). Without it a
/// run away under a destabilising gain took millions of ever shorter steps
/// (a minute of CPU for half a simulated second) before failing.
const ADAPTIVE_MIN_STEP_S: f64 = 1e-6;

/// Depth below the ground at which a node's state is called unphysical [m]:
/// forty times the deepest touchdown of a 35 m/s storm, four thousand times
/// the contact's static penetration (without ground contact, a node this
/// deep has fallen through the ground).
pub const UNPHYSICAL_DEPTH_M: f64 = 1.0;
/// A tension no rope holds [N]: the upper end of `tether.breaking_load`'s range.
pub const UNPHYSICAL_TENSION_N: f64 = crate::params::limits::BREAKING_LOAD_N.1;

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
    /// A step reached a state no real antenna has: a node deeper than
    /// [`UNPHYSICAL_DEPTH_M`] below the ground or a tension above
    /// [`UNPHYSICAL_TENSION_N`]; the simulator is left at the last good state.
    Unphysical {
        /// Time of the last good state [s].
        last_good_s: f64,
        /// What was found.
        reason: String,
    },
}

impl std::fmt::Display for SimError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SimError::BadTime(s) => write!(f, "{s}"),
            SimError::Diverged { last_good_s } => {
                write!(f, "the simulation diverged after t = {last_good_s} s (state not finite or absurd, or the adaptive step under its floor); check the gains and the solver step")
            }
            SimError::Unphysical { last_good_s, reason } => write!(f, "the simulation diverged into an unphysical state after t = {last_good_s} s: {reason}"),
        }
    }
}

impl std::error::Error for SimError {}

impl SimError {
    /// The time of the last good state, when the advance stepped at all.
    pub fn last_good_s(&self) -> Option<f64> {
        match self {
            SimError::BadTime(_) => None,
            SimError::Diverged { last_good_s } | SimError::Unphysical { last_good_s, .. } => Some(*last_good_s),
        }
    }
}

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
    /// The explicit pairs' (RK4(3), BS3(2)) derivative f(t, y) at this state, from their last step (its
    /// first stage-last-as-first, carried across communication points: one
    /// evaluation less per interval); empty when none holds (another
    /// scheme, the start, or inputs or tunables changed since). Part of
    /// the state, so that a rollback re-steps bit for bit.
    #[serde(default)]
    pub rate: Vec<f64>,
    /// Whether `rate` was evaluated with the wind blowing (it holds only
    /// for an advance that starts on the same side of the onset).
    #[serde(default)]
    pub rate_wind_active: bool,
    /// ROS2's factorisation of W, kept across communication points: the
    /// state it was made at (empty: none; the next step makes one), its
    /// time, step and age in steps. Part of the state, so that a rollback
    /// makes the same W again and re-steps bit for bit.
    #[serde(default)]
    pub jacobian_y: Vec<f64>,
    /// See `jacobian_y` [s].
    #[serde(default)]
    pub jacobian_t_s: f64,
    /// See `jacobian_y` [s].
    #[serde(default)]
    pub jacobian_h_s: f64,
    /// See `jacobian_y`.
    #[serde(default)]
    pub jacobian_age: u32,
    /// Winch payout inputs [m] at `payout_t_s`.
    pub payout_m: Vec<f64>,
    /// Their rates [m/s] (input derivatives; zero: held over a step).
    pub payout_rate_m_s: Vec<f64>,
    /// Time at which `payout_m` holds [s].
    pub payout_t_s: f64,
    /// Tunable wind.
    pub wind: Wind,
    /// Tunable controller.
    pub controller: Controller,
    /// The pointing inputs (desired zenith and azimuth as ramps).
    pub pointing: Pointing,
    /// The feed-forward lengths over the last (or current) advance.
    pub feed_forward: FeedForward,
    /// Elements of each tether (`tether.remesh` changes them; empty: the
    /// parameters' count, as in a state written before remeshing).
    #[serde(default)]
    pub tether_elements: Vec<usize>,
    /// With the winch limits, the law's jumps at input changes still to
    /// ramp out over the next advance.
    #[serde(default)]
    pub catch_up: winch::CatchUp,
}

impl SimState {
    /// Drops what the schemes carry across communication points (the
    /// explicit pairs' last stage, ROS2's factorisation point): the forcing changed.
    pub fn forget_carried(&mut self) {
        self.rate.clear();
        self.jacobian_y.clear();
    }
}

impl Clone for SimState {
    fn clone(&self) -> Self {
        let Self { t, y, gusts, wind_run_m, adaptive_step_s, adaptive_error, rate, rate_wind_active, jacobian_y, jacobian_t_s, jacobian_h_s, jacobian_age, payout_m, payout_rate_m_s, payout_t_s, wind, controller, pointing, feed_forward, tether_elements, catch_up } = self;
        Self {
            tether_elements: tether_elements.clone(),
            catch_up: catch_up.clone(),
            pointing: *pointing,
            feed_forward: feed_forward.clone(),
            t: *t,
            y: y.clone(),
            gusts: gusts.clone(),
            wind_run_m: *wind_run_m,
            adaptive_step_s: *adaptive_step_s,
            adaptive_error: *adaptive_error,
            rate: rate.clone(),
            rate_wind_active: *rate_wind_active,
            jacobian_y: jacobian_y.clone(),
            jacobian_t_s: *jacobian_t_s,
            jacobian_h_s: *jacobian_h_s,
            jacobian_age: *jacobian_age,
            payout_m: payout_m.clone(),
            payout_rate_m_s: payout_rate_m_s.clone(),
            payout_t_s: *payout_t_s,
            wind: wind.clone(),
            controller: controller.clone(),
        }
    }
    /// Field by field, reusing the buffers: rollbacks (`restore`, `reset`)
    /// copy a state at every step in some importers. (The destructuring
    /// makes a new field a compile error here, not a field left behind.)
    fn clone_from(&mut self, s: &Self) {
        let Self { t, y, gusts, wind_run_m, adaptive_step_s, adaptive_error, rate, rate_wind_active, jacobian_y, jacobian_t_s, jacobian_h_s, jacobian_age, payout_m, payout_rate_m_s, payout_t_s, wind, controller, pointing, feed_forward, tether_elements, catch_up } = s;
        self.tether_elements.clone_from(tether_elements);
        self.catch_up.clone_from(catch_up);
        self.pointing = *pointing;
        self.feed_forward.clone_from(feed_forward);
        (self.t, self.wind_run_m, self.adaptive_step_s, self.adaptive_error, self.payout_t_s) = (*t, *wind_run_m, *adaptive_step_s, *adaptive_error, *payout_t_s);
        self.y.clone_from(y);
        self.rate.clone_from(rate);
        self.rate_wind_active = *rate_wind_active;
        self.jacobian_y.clone_from(jacobian_y);
        (self.jacobian_t_s, self.jacobian_h_s, self.jacobian_age) = (*jacobian_t_s, *jacobian_h_s, *jacobian_age);
        self.gusts.clone_from(gusts);
        self.payout_m.clone_from(payout_m);
        self.payout_rate_m_s.clone_from(payout_rate_m_s);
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
    /// Feed-forward length of every tether now [m]: the inverse statics at
    /// p_d (with `controller.feed_forward` off, the initial lengths, which the law then uses).
    pub feed_forward_length_m: Vec<f64>,
    /// Elements in each tether now.
    pub tether_elements: Vec<usize>,
    /// Desired payload position p_d now [m].
    pub desired_m: Vector3<f64>,
    /// Payload-to-winch distance of every tether [m].
    pub winch_distance_m: Vec<f64>,
    /// Its rate of change [m/s].
    pub winch_distance_rate_m_s: Vec<f64>,
    /// Payload acceleration [m/s²] (with the forces; NaN without).
    pub payload_acceleration_m_s2: Vector3<f64>,
    /// Aerostat position [m].
    pub aerostat_m: Vector3<f64>,
    /// Tension of the leash's bottom element, at the payload [N].
    pub leash_tension_n: f64,
    /// Per tether, its lowest element tension over the evaluations of the
    /// last advance (0: slack somewhere; before any advance, of the state) [N].
    pub tether_min_tension_n: Vec<f64>,
    /// Per tether, its highest element tension over the last advance [N].
    pub tether_max_tension_n: Vec<f64>,
    /// Lowest point of any free node (a sphere's bottom) over the last
    /// advance, negative below the ground [m].
    pub lowest_point_m: f64,
    /// Per winch, its largest line speed |l̇| over the last advance [m/s]:
    /// the limited drum's, or the law's rate without the limits.
    pub winch_peak_speed_m_s: Vec<f64>,
    /// Per winch, its largest power |T l̇| at the drum over the last advance [kW].
    pub winch_peak_power_kw: Vec<f64>,
    /// Whether the tensions were computed (see [`Refresh`]). Without them
    /// they are NaN.
    pub has_forces: bool,
    /// Whether the payload acceleration was (a whole right-hand-side
    /// evaluation, [`Refresh::Full`]). Without it it is NaN.
    pub has_acceleration: bool,
}

impl Outputs {
    /// Outputs with nothing in them yet (NaN, empty), to be filled by
    /// [`Simulator::outputs_into`].
    pub fn empty() -> Self {
        let nan = Vector3::repeat(f64::NAN);
        Self {
            payload_m: nan,
            payload_velocity_m_s: nan,
            focal_plane_error_m: f64::NAN,
            out_of_plane_error_m: f64::NAN,
            winch_tension_n: Vec::new(),
            tether_length_m: Vec::new(),
            feed_forward_length_m: Vec::new(),
            tether_elements: Vec::new(),
            desired_m: nan,
            winch_distance_m: Vec::new(),
            winch_distance_rate_m_s: Vec::new(),
            payload_acceleration_m_s2: nan,
            aerostat_m: nan,
            leash_tension_n: f64::NAN,
            tether_min_tension_n: Vec::new(),
            tether_max_tension_n: Vec::new(),
            lowest_point_m: f64::NAN,
            winch_peak_speed_m_s: Vec::new(),
            winch_peak_power_kw: Vec::new(),
            has_forces: false,
            has_acceleration: false,
        }
    }

    /// What was computed.
    pub fn refresh(&self) -> Refresh {
        match (self.has_forces, self.has_acceleration) {
            (_, true) => Refresh::Full,
            (true, false) => Refresh::Tensions,
            _ => Refresh::Kinematics,
        }
    }
}

/// What an outputs refresh computes beyond the state's kinematics, cheapest first.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Refresh {
    /// Positions, velocities, lengths and distances; tensions and acceleration NaN.
    Kinematics,
    /// And the element tensions (no gusts, drag or accelerations: a fraction
    /// of an evaluation, the same bits).
    Tensions,
    /// And the payload acceleration: one whole right-hand-side evaluation.
    Full,
}

/// Checks a payout rate for winch `j` (0-based): finite and within what any
/// winch reels ([`limits::PAYOUT_RATE_M_S`]).
pub fn check_payout_rate(j: usize, rate_m_s: f64) -> Result<(), String> {
    let max = limits::PAYOUT_RATE_M_S;
    if !(rate_m_s.is_finite() && rate_m_s.abs() <= max) {
        return Err(format!("winch{}.payout's rate must be finite and within ±{max} m/s, got {rate_m_s}", j + 1));
    }
    Ok(())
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
    model: Model,
    gusts: Gusts,
    ws: Workspace,
    stepper: Stepper,
    leash: usize,
    aerostat: usize,
    state: SimState,
    initial: SimState,
    y_good: Vec<f64>,
    scratch: Vec<f64>,
    /// p_d at the pointing's reference time (the forcing's, while it is held).
    desired_ref: Vector3<f64>,
    simd: Simd,
    // The extremes of the last advance (of the state itself before any).
    step_extremes: Extremes,
    // Remeshing suspended (`hold_mesh`).
    mesh_held: bool,
    // The law's lengths before and after an input changes (`keeping_the_drums`).
    law_scratch: [Vec<f64>; 2],
    // The workspace holds the evaluation at the state as it is now (an
    // explicit pair's last stage of the last advance, nothing changed since): its tensions
    // and lengths are the outputs' (cleared by any evaluation or change).
    tensions_fresh: bool,
}

/// The stepper of `params`' scheme for a state of `dim`.
fn stepper_for(params: &Params, dim: usize) -> Stepper {
    let scheme = match params.solver.method {
        Method::Rk4 => Scheme::Rk4 { step_s: params.solver.step_s },
        Method::Ros2 => Scheme::Ros2 { tolerance: params.solver.tolerance },
        Method::Rk43 => Scheme::Rk43 { tolerance: params.solver.tolerance },
        Method::Bs32 => Scheme::Bs32 { tolerance: params.solver.tolerance },
    };
    Stepper::new(scheme, dim, ADAPTIVE_MAX_STEP_S, ADAPTIVE_MIN_STEP_S)
}

/// Interval of simulated time at which a remeshed antenna's winch elements
/// are checked within an advance [s] (and at every advance's start): at the
/// winch limits' 2 m/s a tether's length changes by 0.2 m between checks,
/// against the band's 0.2 of an element (26 m for the default tethers).
pub const REMESH_CHECK_S: f64 = 0.1;

/// The right-hand side over the simulator's parts with the state's forcing
/// and `clock` (a macro, so that the borrows stay field by field).
macro_rules! rhs {
    ($s:ident, $clock:expr) => {{
        $s.tensions_fresh = false;
        Rhs {
            model: &$s.model,
            forcing: Forcing {
                wind: &$s.state.wind,
                controller: &$s.state.controller,
                payout_m: &$s.state.payout_m,
                payout_rate_m_s: &$s.state.payout_rate_m_s,
                payout_t_s: $s.state.payout_t_s,
                clock: $clock,
                pointing: &$s.state.pointing,
                desired_m: $s.desired_ref,
                feed_forward: &$s.state.feed_forward,
                catch_up: &$s.state.catch_up,
            },
            gusts: &mut $s.gusts,
            pieces: &mut $s.state.gusts,
            ws: &mut $s.ws,
            simd: $s.simd,
        }
    }};
}

impl Simulator {
    /// Builds the antenna of `params` at rest at its equilibrium, t = 0.
    pub fn new(params: Params) -> Result<Self, String> {
        let gains = crate::linear::schedule::winch_gains(&params)?;
        Self::with_winch_gains(params, gains)
    }

    /// Builds like [`Simulator::new`], with the winch law's matrix gains
    /// over zenith `gains` (any multivariable law on the winches' distance
    /// errors, their rates and integrals; none: the paper's PID with the
    /// tunable gains) in place of `controller.type`'s design.
    pub fn with_winch_gains(params: Params, gains: Option<crate::control::GainSchedule>) -> Result<Self, String> {
        if let Some(g) = &gains
            && (!g.is_valid() || g.winches() != params.geometry.tethers)
        {
            return Err(format!("winch gains: a well-formed schedule of {} × {} finite gains expected", params.geometry.tethers, params.geometry.tethers));
        }
        let mut antenna = lar::build(&params)?;
        antenna.plant.model.winch_gains = gains;
        let dim = antenna.y0.len();
        let plant = antenna.plant;
        let state = SimState {
            pointing: plant.pointing,
            feed_forward: plant.feed_forward.clone(),
            t: 0.0,
            y: antenna.y0,
            gusts: GustPieces::default(),
            adaptive_step_s: 0.0,
            adaptive_error: 1.0,
            rate: Vec::new(),
            rate_wind_active: false,
            jacobian_y: Vec::new(),
            jacobian_t_s: 0.0,
            jacobian_h_s: 0.0,
            jacobian_age: 0,
            wind_run_m: 0.0,
            payout_m: vec![0.0; params.geometry.tethers],
            payout_rate_m_s: vec![0.0; params.geometry.tethers],
            payout_t_s: 0.0,
            wind: params.wind.clone(),
            controller: params.controller.clone(),
            tether_elements: vec![params.geometry.tether_elements; params.geometry.tethers],
            catch_up: winch::CatchUp::default(),
        };
        let step_extremes = plant.ws.extremes().clone();
        Ok(Self {
            desired_ref: plant.pointing.desired_at(plant.pointing.t_s).0,
            stepper: stepper_for(&params, dim),
            mesh_held: false,
            law_scratch: [Vec::new(), Vec::new()],
            model: plant.model,
            gusts: plant.gusts,
            ws: plant.ws,
            leash: antenna.leash,
            aerostat: antenna.aerostat,
            initial: state.clone(),
            y_good: vec![0.0; dim],
            scratch: vec![0.0; dim],
            state,
            step_extremes,
            params,
            simd: Simd::detect(),
            tensions_fresh: false,
        })
        .map(|mut s: Self| {
            s.extremes_of_state();
            s
        })
    }

    /// Sets the step's extremes to those of the current state alone (one
    /// evaluation): before any advance, and after a reset or a restore.
    fn extremes_of_state(&mut self) {
        let t = self.state.t;
        let clock = self.wind_clock(t, 1e-12 * t.abs().max(1.0));
        self.ws.reset_extremes();
        rhs!(self, clock).observe(t, &self.state.y, &mut self.scratch);
        self.step_extremes.clone_from(self.ws.extremes());
    }

    /// The parameters it was built from (tunables as at construction).
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// Current simulation time [s].
    pub fn time(&self) -> f64 {
        self.state.t
    }

    /// Desired payload position p_d now [m].
    pub fn desired_payload(&self) -> Vector3<f64> {
        self.state.pointing.desired_at(self.state.t).0
    }

    /// The desired (zenith, azimuth) now [deg].
    pub fn pointing_now_deg(&self) -> [f64; 2] {
        self.state.pointing.angles_at(self.state.t)
    }

    /// Sets the pointing inputs: desired zenith and azimuth [deg] now, and
    /// their rates [deg/s] from now on (zero: held). Checked first (zenith in
    /// [0, 90) with the payload inside the winch circle, finite rates within
    /// ±[`pointing::MAX_RATE_DEG_S`]); nothing changes on an error.
    pub fn set_pointing(&mut self, angles_deg: [f64; 2], rates_deg_s: [f64; 2]) -> Result<(), String> {
        self.tensions_fresh = false;
        self.keeping_the_drums(|s| s.set_pointing_now(angles_deg, rates_deg_s))
    }

    fn set_pointing_now(&mut self, angles_deg: [f64; 2], rates_deg_s: [f64; 2]) -> Result<(), String> {
        self.check_pointing(angles_deg, rates_deg_s)?;
        let before = self.state.pointing;
        let p = &mut self.state.pointing;
        [p.zenith_deg, p.azimuth_deg] = angles_deg;
        [p.zenith_rate_deg_s, p.azimuth_rate_deg_s] = rates_deg_s;
        p.t_s = self.state.t;
        // The forcing changed: what the schemes carry was made for the old one.
        if self.state.pointing.angles_at(self.state.t) != before.angles_at(self.state.t) || rates_deg_s != [before.zenith_rate_deg_s, before.azimuth_rate_deg_s] {
            self.state.forget_carried();
        }
        self.refresh_desired();
        Ok(())
    }

    /// Sets the pointing inputs as ramps that hold `angles_deg` at `t_ref_s`
    /// with `rates_deg_s` (the FMU's inputs as the importer left them),
    /// checked at the value now; nothing changes on an error.
    pub fn set_pointing_ramp(&mut self, angles_deg: [f64; 2], rates_deg_s: [f64; 2], t_ref_s: f64) -> Result<(), String> {
        let p = &self.state.pointing;
        if [p.zenith_deg, p.azimuth_deg] == angles_deg && [p.zenith_rate_deg_s, p.azimuth_rate_deg_s] == rates_deg_s && p.t_s == t_ref_s {
            // The same ramps (the FMU sets them before every step and read):
            // checked at the value now, nothing else to do.
            return self.set_pointing_ramp_now(angles_deg, rates_deg_s, t_ref_s);
        }
        self.tensions_fresh = false;
        self.keeping_the_drums(|s| s.set_pointing_ramp_now(angles_deg, rates_deg_s, t_ref_s))
    }

    fn set_pointing_ramp_now(&mut self, angles_deg: [f64; 2], rates_deg_s: [f64; 2], t_ref_s: f64) -> Result<(), String> {
        if !t_ref_s.is_finite() {
            return Err(format!("the pointing's time must be finite, got {t_ref_s}"));
        }
        let radius_m = self.state.pointing.radius_m;
        let p = Pointing { zenith_deg: angles_deg[0], azimuth_deg: angles_deg[1], zenith_rate_deg_s: rates_deg_s[0], azimuth_rate_deg_s: rates_deg_s[1], t_s: t_ref_s, radius_m };
        self.check_pointing(p.angles_at(self.state.t), rates_deg_s)?;
        // The same ramps (the FMU sets them at every step) keep what the schemes carry.
        if p != self.state.pointing {
            self.state.forget_carried();
        }
        self.state.pointing = p;
        self.refresh_desired();
        Ok(())
    }

    /// Checks pointing inputs without applying them (see [`set_pointing`](Self::set_pointing)).
    pub fn check_pointing(&self, [za, az]: [f64; 2], [zr, ar]: [f64; 2]) -> Result<(), String> {
        let geo = &self.params.geometry;
        pointing::check_zenith(za, geo.hemisphere_radius_m, geo.winch_radius_m)?;
        pointing::check_azimuth(az)?;
        pointing::check_rate("pointing.zenith", zr)?;
        pointing::check_rate("pointing.azimuth", ar)
    }

    /// The feed-forward length of winch `j` now [m].
    pub fn feed_forward_now_m(&self, j: usize) -> f64 {
        self.state.feed_forward.length_at(j, self.state.t)
    }

    fn refresh_desired(&mut self) {
        self.desired_ref = self.state.pointing.desired_at(self.state.pointing.t_s).0;
    }

    /// Readies the feed-forward lengths for an advance to `t_end`: from their
    /// value now to the inverse statics at p_d(t_end), solved from the last
    /// lengths (warm, else cold) unless the pointing there is the one last
    /// solved. A pointing the statics cannot hold (a tether would go slack)
    /// keeps the lengths of now.
    fn prepare_feed_forward(&mut self, t_end: f64) {
        if !self.state.controller.feed_forward {
            return;
        }
        let now = self.state.t;
        let target = self.state.pointing.angles_at(t_end);
        let ff = &mut self.state.feed_forward;
        for j in 0..ff.from_m.len() {
            ff.from_m[j] = ff.length_at(j, now);
        }
        if target != ff.solved_at_deg {
            let p = pointing::desired_point(self.state.pointing.radius_m, target[0], target[1]);
            // Warm from the last lengths; from the chords if that fails (a
            // jump too far for the damped Newton from the old lengths).
            let solved = crate::statics::equilibrium_at(&self.params, p, Some(&ff.to_m)).or_else(|_| crate::statics::equilibrium_at(&self.params, p, None));
            match solved {
                Ok(eq) => ff.to_m.copy_from_slice(&eq.tether_length_m),
                Err(_) => ff.to_m.copy_from_slice(&ff.from_m),
            }
            ff.solved_at_deg = target;
        }
        ff.from_t_s = now;
        ff.to_t_s = t_end;
    }

    /// The model (read-only).
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// Global index of the aerostat node.
    pub fn aerostat_node(&self) -> usize {
        self.aerostat
    }

    /// Index of the leash in the model's cables.
    pub fn leash_cable(&self) -> usize {
        self.leash
    }

    /// Tension of every element of cable `c` at the last outputs with
    /// forces ([`outputs`](Self::outputs)) [N], from its A end.
    pub fn element_tensions_n(&self, c: usize) -> &[f64] {
        let e = &self.model.cable_first_element;
        &self.ws.element_tensions_n()[e[c]..e[c + 1]]
    }

    /// Unstretched length of every element of cable `c` at the last
    /// outputs [m], from its A end (a tether's winch).
    pub fn element_unstretched_lengths_m(&self, c: usize) -> &[f64] {
        let e = &self.model.cable_first_element;
        &self.ws.elements().lu[e[c]..e[c + 1]]
    }

    /// Every node's inertia at the last outputs with forces [kg] (bodies,
    /// rope and added mass; the rope's share follows the cable lengths).
    pub fn node_masses_kg(&self) -> &[f64] {
        self.ws.node_masses_kg()
    }

    /// Current unstretched length of every cable at the last outputs [m].
    pub fn cable_lengths_m(&self) -> &[f64] {
        self.ws.cable_lengths_m()
    }

    /// Work counters of the adaptive schemes (zero under RK4; the explicit pairs have no factorisations).
    pub fn solver_stats(&self) -> StepStats {
        self.stepper.stats()
    }

    /// Gust velocity over the local mean speed at free node `i` now (zero
    /// before the gusts start).
    pub fn gust_over_u(&self, i: usize) -> [f64; 3] {
        let [dx, dy] = crate::wind::mean::direction(&self.state.wind);
        let r = self.model.layout.position(&self.state.y, i);
        self.state.gusts.at_node(i, self.state.t, r.x * dx + r.y * dy, r.z)
    }

    /// Evaluates the gust sums at every right-hand-side evaluation instead of
    /// following the cubic pieces: the continuous field, several times slower;
    /// for studies of the pieces' accuracy, not a model option.
    pub fn set_exact_gusts(&mut self, exact: bool) {
        self.tensions_fresh = false;
        self.gusts.set_exact(exact);
    }

    /// The instruction-set level its hot loops run at: the CPU's best, capped
    /// by the environment's `TETHERED_AEROSTAT_SIMD` at construction
    /// ([`Simd::detect`]) and by [`limit_simd`](Self::limit_simd).
    pub fn simd(&self) -> Simd {
        self.simd
    }

    /// Lowers the instruction-set level of the hot loops (for benchmarks and
    /// the tests of the paths' agreement; the best the CPU runs by default).
    pub fn limit_simd(&mut self, level: Simd) {
        self.tensions_fresh = false;
        self.simd = level.usable();
        self.state.forget_carried();
    }

    /// Drops the scratch and caches and makes them anew (they never change a
    /// result between advances: a test shows it).
    pub fn rebuild_workspace(&mut self) {
        self.tensions_fresh = false;
        self.ws = Workspace::new(&self.model);
        // ROS2's factorisation lived in the old workspace: the next advance
        // makes it again at the point the state keeps (the same W).
        self.stepper.forget_factorisation();
    }

    /// The current state.
    pub fn state(&self) -> &SimState {
        &self.state
    }

    /// Number of tethers.
    pub fn tethers(&self) -> usize {
        self.model.winches.len()
    }

    /// Sets the payout of winch `j` (0-based) [m]: unstretched length paid out since
    /// the equilibrium, positive lengthens. Rejects NaN and payouts that would
    /// shorten a tether below 5 % of its initial length.
    pub fn set_payout(&mut self, j: usize, payout_m: f64) -> Result<(), String> {
        self.tensions_fresh = false;
        self.keeping_the_drums(|s| s.set_payout_now(j, payout_m))
    }

    fn set_payout_now(&mut self, j: usize, payout_m: f64) -> Result<(), String> {
        self.check_payout(j, payout_m)?;
        self.fold_payout_ramps();
        if self.state.payout_m[j] != payout_m {
            self.state.forget_carried();
        }
        self.state.payout_m[j] = payout_m;
        Ok(())
    }

    /// Sets the payout rate of winch `j` [m/s] from now on: its payout becomes
    /// a ramp from its present value, inside the steps too (an input
    /// derivative). Zero holds it again.
    pub fn set_payout_rate(&mut self, j: usize, rate_m_s: f64) -> Result<(), String> {
        self.tensions_fresh = false;
        check_payout_rate(j, rate_m_s)?;
        self.fold_payout_ramps();
        if self.state.payout_rate_m_s[j] != rate_m_s {
            self.state.forget_carried();
        }
        self.state.payout_rate_m_s[j] = rate_m_s;
        Ok(())
    }

    /// Sets every payout, its rate and the time at which the payouts hold at
    /// once (the FMU's inputs as the importer left them); all or nothing.
    pub fn set_payouts(&mut self, payout_m: &[f64], rate_m_s: &[f64], t_ref_s: f64) -> Result<(), String> {
        let s = &self.state;
        if s.payout_m == payout_m && s.payout_rate_m_s == rate_m_s && s.payout_t_s == t_ref_s {
            // The same ramps (see `set_pointing_ramp`): checked, nothing else.
            return self.set_payouts_now(payout_m, rate_m_s, t_ref_s);
        }
        self.tensions_fresh = false;
        self.keeping_the_drums(|s| s.set_payouts_now(payout_m, rate_m_s, t_ref_s))
    }

    fn set_payouts_now(&mut self, payout_m: &[f64], rate_m_s: &[f64], t_ref_s: f64) -> Result<(), String> {
        let now = self.state.t;
        if payout_m.len() != self.tethers() || rate_m_s.len() != self.tethers() {
            return Err(format!("{} payouts and {} rates for {} winches", payout_m.len(), rate_m_s.len(), self.tethers()));
        }
        if !t_ref_s.is_finite() {
            return Err(format!("the payouts' time must be finite, got {t_ref_s}"));
        }
        for (j, (&u, &r)) in payout_m.iter().zip(rate_m_s).enumerate() {
            check_payout_rate(j, r)?;
            self.check_payout(j, winch::ramp(u, r, t_ref_s, now))?;
        }
        let s = &mut self.state;
        // The same ramps (the FMU sets them at every step) keep the rate.
        if s.payout_m != payout_m || s.payout_rate_m_s != rate_m_s || s.payout_t_s != t_ref_s {
            s.forget_carried();
        }
        s.payout_m.copy_from_slice(payout_m);
        s.payout_rate_m_s.copy_from_slice(rate_m_s);
        s.payout_t_s = t_ref_s;
        Ok(())
    }

    /// Winch `j`'s payout now [m] (the ramp's value, if it has a rate).
    pub fn payout_now_m(&self, j: usize) -> f64 {
        let s = &self.state;
        winch::ramp(s.payout_m[j], s.payout_rate_m_s[j], s.payout_t_s, s.t)
    }

    /// Makes the payouts their ramps' values now, with the reference time now.
    fn fold_payout_ramps(&mut self) {
        let s = &mut self.state;
        winch::fold_ramps(&mut s.payout_m, &s.payout_rate_m_s, &mut s.payout_t_s, s.t);
    }

    /// Changes the wind (tunable between steps).
    pub fn set_wind(&mut self, wind: Wind) -> Result<(), String> {
        wind.validate().map_err(|e| e.to_string())?;
        if wind != self.state.wind {
            self.tensions_fresh = false;
            // The pieces ahead were sampled for the old wind.
            self.state.gusts.clear();
            self.state.forget_carried();
        }
        self.state.wind = wind;
        Ok(())
    }

    /// The winches' law lengths now, into `out` (one per cable).
    fn law_lengths_now(&mut self, out: &mut Vec<f64>) {
        let t = self.state.t;
        let clock = self.wind_clock(t, 1e-12 * t.abs().max(1.0));
        let n = self.model.cables.len();
        out.resize(2 * n, 1.0);
        let (lengths, ratio) = out.split_at_mut(n);
        let rhs = rhs!(self, clock);
        winch::cable_lengths(rhs.model, &rhs.forcing, t, &self.state.y, lengths, ratio, None);
    }

    /// Makes `change` (of an input or a tunable), keeping the drums where
    /// they are when the winch limits are on: a jump of the law's length is
    /// ramped out over the next advance ([`winch::CatchUp`]), within the
    /// drums' speed and power (before, a pointing stepped at every
    /// communication point, as importers without input derivatives do,
    /// kicked the payload past what the drums could take back at each step,
    /// and their offsets ratcheted away).
    fn keeping_the_drums<T>(&mut self, change: impl FnOnce(&mut Self) -> Result<T, String>) -> Result<T, String> {
        let (result, jumped) = self.law_jumps_into_catch_up(change)?;
        if jumped {
            self.state.forget_carried();
        }
        Ok(result)
    }

    /// Makes `change` and puts the law's jumps it makes into the catch-up,
    /// with whether there were any.
    fn law_jumps_into_catch_up<T>(&mut self, change: impl FnOnce(&mut Self) -> Result<T, String>) -> Result<(T, bool), String> {
        if self.model.drive.is_none() {
            return change(self).map(|r| (r, false));
        }
        let [mut before, mut after] = std::mem::take(&mut self.law_scratch);
        self.law_lengths_now(&mut before);
        let result = change(self);
        self.law_lengths_now(&mut after);
        let t = self.state.t;
        let mut any = false;
        if result.is_ok() {
            let c = &mut self.state.catch_up;
            let n = self.model.winches.len();
            let pending: [f64; 64] = std::array::from_fn(|j| if j < n { c.at(j, t) } else { 0.0 });
            c.jump_m.resize(n, 0.0);
            for (j, w) in self.model.winches.iter().enumerate() {
                let jump = after[w.cable] - before[w.cable];
                any |= jump != 0.0;
                c.jump_m[j] = pending[j] + jump;
            }
            if any {
                (c.from_t_s, c.to_t_s) = (t, t);
            }
        }
        self.law_scratch = [before, after];
        result.map(|r| (r, any))
    }

    /// Changes the controller gains or switch (tunable between steps).
    pub fn set_controller(&mut self, c: Controller) -> Result<(), String> {
        if c == self.state.controller {
            // Unchanged (see `set_pointing_ramp`).
            c.validate().map_err(|e| e.to_string())?;
            self.state.controller = c;
            return Ok(());
        }
        self.tensions_fresh = false;
        self.keeping_the_drums(|s| s.set_controller_now(c))
    }

    fn set_controller_now(&mut self, c: Controller) -> Result<(), String> {
        c.validate().map_err(|e| e.to_string())?;
        if c != self.state.controller {
            self.state.forget_carried();
        }
        self.state.controller = c;
        Ok(())
    }

    /// The wind's clock at time `t` (it blows from `eps` before the onset,
    /// as the events are taken).
    fn wind_clock(&self, t: f64, eps: f64) -> WindClock {
        WindClock { active: t >= self.state.wind.onset_s - eps, run_m: self.state.wind_run_m, run_t_s: t }
    }

    /// Integrates to time `t_end` [s] with `solver.method`: fixed steps of
    /// `solver.step_s`, or the adaptive scheme's own; both stop at the wind
    /// onset and land exactly on `t_end`.
    pub fn advance_to(&mut self, t_end: f64) -> Result<(), SimError> {
        self.tensions_fresh = false;
        if !t_end.is_finite() || t_end < self.state.t {
            return Err(SimError::BadTime(format!("cannot advance from t = {} s to t = {t_end} s", self.state.t)));
        }
        // The scheme starts every call from the state (a fresh factorisation,
        // the step and error the state carries), and the workspace's series
        // afresh, so a rollback re-steps bit for bit.
        // A payout set since the last advance may have moved a winch element out of its band.
        self.remesh_if_due();
        // The law's jumps since the last advance ramp out over this one.
        let c = &mut self.state.catch_up;
        if c.is_pending() && c.to_t_s <= c.from_t_s {
            (c.from_t_s, c.to_t_s) = (self.state.t, t_end);
        }
        let s = &self.state;
        let jacobian = (!s.jacobian_y.is_empty()).then(|| FactorPoint { t: s.jacobian_t_s, h: s.jacobian_h_s, age: s.jacobian_age, y: &s.jacobian_y });
        self.stepper.begin(s.adaptive_step_s, s.adaptive_error, jacobian);
        self.ws.begin();
        self.refresh_desired();
        self.prepare_feed_forward(t_end);
        self.ws.reset_extremes();
        let evaluations = self.stepper.stats().evaluations;
        let result = self.advance_steps(t_end);
        // An explicit pair's last evaluation was its last stage, f at the end state,
        // with the forcing as it is now: the workspace holds the outputs'
        // tensions and lengths (a remeshed antenna always refreshes).
        self.tensions_fresh = result.is_ok()
            && !self.params.geometry.tether_remesh
            && self.stepper.stats().evaluations > evaluations
            && self.stepper.evaluated_end_s().is_some_and(|t| t.to_bits() == self.state.t.to_bits());
        // The rate at the end, for the next advance (the explicit pairs only).
        match (&result, self.stepper.rate()) {
            (Ok(()), Some(rate)) => { self.state.rate.clear(); self.state.rate.extend_from_slice(rate) },
            _ => self.state.rate.clear(),
        }
        match (&result, self.stepper.factor_point()) {
            (Ok(()), Some(p)) => {
                let s = &mut self.state;
                s.jacobian_y.clear();
                s.jacobian_y.extend_from_slice(p.y);
                (s.jacobian_t_s, s.jacobian_h_s, s.jacobian_age) = (p.t, p.h, p.age);
            }
            _ => self.state.jacobian_y.clear(),
        }
        // A catch-up ramped out is over (its rate no longer in the law).
        let c = &mut self.state.catch_up;
        if result.is_ok() && c.is_pending() && c.to_t_s > c.from_t_s && self.state.t >= c.to_t_s {
            c.jump_m.fill(0.0);
            self.state.rate.clear();
        }
        // After a divergence the schemes' step is under their floor: the
        // state then says "none chosen", so that going on from it (with
        // better gains, say) starts from the largest step.
        (self.state.adaptive_step_s, self.state.adaptive_error) = if result.is_err() { (0.0, 1.0) } else { self.stepper.memory() };
        self.step_extremes.clone_from(self.ws.extremes());
        result
    }

    fn advance_steps(&mut self, t_end: f64) -> Result<(), SimError> {
        let eps = 1e-12 * t_end.abs().max(1.0);
        let mut t = self.state.t;
        while t_end - t > eps {
            // The wind onset, a jump in the forcing, falls on a step boundary,
            // whatever the communication grid. The gust pieces are C¹ at
            // their ends: steps go across them, and the gusts are renewed
            // before the step that would pass the finest one's end.
            let clock = self.wind_clock(t, eps);
            let mut stop = if !clock.active && self.state.wind.onset_s < t_end { self.state.wind.onset_s } else { t_end };
            // A remeshed antenna's adaptive steps stop on the checks' grid (RK4's steps are short).
            let remesh = self.params.geometry.tether_remesh;
            let check_index = ((t + eps) / REMESH_CHECK_S).floor();
            if remesh && !matches!(self.stepper, Stepper::Rk4(..)) {
                let next = (check_index + 1.0) * REMESH_CHECK_S;
                if next < stop - eps {
                    stop = next;
                }
            }
            self.y_good.copy_from_slice(&self.state.y);
            // Adaptive steps go up to the onset or the end; their failure (the
            // step fell below its floor) is a divergence, with the state left
            // at the last accepted step.
            // A rate carried in the state holds if it was evaluated on
            // this side of the wind onset (the forcing jumps there).
            let carried = (self.state.rate.len() == self.state.y.len() && self.state.rate_wind_active == clock.active).then_some(&self.state.rate[..]);
            self.stepper.start_with(carried);
            self.state.rate_wind_active = clock.active;
            let mut rhs = rhs!(self, clock);
            let (h, failed) = match self.stepper.advance(self.simd, &mut rhs, t, stop, &mut self.state.y) {
                Reached::Stepped(h) => (h, false),
                Reached::Failed(h) => (h, true),
            };
            // Used or not, it no longer belongs to the state.
            self.state.rate.clear();
            if failed || !self.state_is_sane() {
                return Err(self.diverged(t, h, failed, clock.active));
            }
            if let Some(reason) = self.unphysical() {
                // Back to the state before the step (`diverged` without a failure).
                let _ = self.diverged(t, h, false, clock.active);
                return Err(SimError::Unphysical { last_good_s: self.state.t, reason });
            }
            if clock.active {
                self.state.wind_run_m += self.state.wind.speed_m_s * h;
            }
            t += h;
            if (stop - t).abs() <= eps {
                t = stop; // land exactly on the event or the communication point
            }
            if remesh && t_end - t > eps && ((t + eps) / REMESH_CHECK_S).floor() > check_index {
                self.state.t = t;
                self.remesh_if_due();
            }
        }
        self.state.t = t_end;
        Ok(())
    }

    /// Suspends (or resumes) `tether.remesh`'s changes of the mesh: for
    /// studies of what a change does (the same run with and without it).
    pub fn hold_mesh(&mut self, hold: bool) {
        self.mesh_held = hold;
    }

    /// Each tether's element count now.
    pub fn tether_elements(&self) -> Vec<usize> {
        self.model.cables[..self.tethers()].iter().map(|c| c.elements()).collect()
    }

    /// With `tether.remesh`, adds or removes elements at the winches whose
    /// element there left its band ([`crate::params::REMESH_BAND`]) at the
    /// state's time; true if the mesh changed.
    pub fn remesh_if_due(&mut self) -> bool {
        // (A change rebuilds the workspace, which marks the outputs stale.)
        if !self.params.geometry.tether_remesh || self.mesh_held {
            return false;
        }
        let lengths = &self.state.y[self.model.layout.mesh_run()];
        let (lo, hi) = crate::params::REMESH_BAND;
        let max = limits::TETHER_ELEMENTS.1;
        // On the stack: this runs within the advance (tethers ≤ 64).
        let n_tethers = self.state.tether_elements.len();
        let mut buf = [0usize; 64];
        let counts = &mut buf[..n_tethers];
        counts.copy_from_slice(&self.state.tether_elements);
        for (j, n) in counts.iter_mut().enumerate() {
            let element_m = lar::remesh_element_m(&self.params, self.model.winches[j].base_length_m);
            let mut first_m = lengths[j] - (*n - 1) as f64 * element_m;
            while first_m > hi * element_m && *n < max {
                *n += 1;
                first_m -= element_m;
            }
            while first_m < lo * element_m && *n > 1 {
                *n -= 1;
                first_m += element_m;
            }
        }
        let changed = *counts != self.state.tether_elements[..];
        if changed {
            let lengths = lengths.to_vec();
            self.remesh_to(&buf[..n_tethers], &lengths);
        }
        changed
    }

    /// Moves the state onto a mesh of `counts` elements per tether, the
    /// tethers' mesh lengths `length_m` now [m]: elements added at a winch split its
    /// element there at equal strain (nodes on its chord, their velocities
    /// in proportion, as along a straight element); elements removed take
    /// the nodes next to the winch away. Positions elsewhere, the payload's
    /// among them, do not move.
    fn remesh_to(&mut self, counts: &[usize], length_m: &[f64]) {
        let new = lar::model_for_mesh(&self.params, &self.base_lengths_m(), counts);
        let (nf, of) = (new.n_free(), self.model.n_free());
        // Per new free node: its old node, or (old node, fraction) along the winch element's chord.
        let mut source: Vec<(usize, f64, usize)> = (0..nf).map(|i| (i, 1.0, 0)).collect();
        for (j, (oc, nc)) in self.model.cables.iter().zip(&new.cables).take(counts.len()).enumerate() {
            let (n_old, n_new) = (oc.elements(), nc.elements());
            let element_m = lar::remesh_element_m(&self.params, self.model.winches[j].base_length_m);
            let first_old_m = length_m[j] - (n_old - 1) as f64 * element_m;
            let first_new_m = length_m[j] - (n_new - 1) as f64 * element_m;
            for k in 1..n_new {
                let i = nc.nodes[k];
                source[i] = if k + n_old > n_new {
                    (oc.nodes[k + n_old - n_new], 1.0, j)
                } else {
                    (oc.nodes[1], (first_new_m + (k - 1) as f64 * element_m) / first_old_m, j)
                };
            }
        }
        let (ol, nl) = (self.model.layout, new.layout);
        let mut y = vec![0.0; new.dim()];
        for (i, &(o, f, j)) in source.iter().enumerate() {
            let (p, v) = (ol.position(&self.state.y, o), ol.velocity(&self.state.y, o));
            let (p, v) = if f == 1.0 {
                (p, v)
            } else {
                let w = self.model.winches[j].position;
                (w + (p - w) * f, v * f)
            };
            for k in 0..3 {
                y[nl.position_run(k)][i] = p[k];
                y[nl.velocity_run(k)][i] = v[k];
            }
        }
        // The integrals, offsets and mesh lengths.
        let tail = 6 * of..ol.dim();
        y[6 * nf..].copy_from_slice(&self.state.y[tail]);
        self.state.y = y;
        self.rebuild_for_mesh(new, counts);
    }

    /// The winches' base lengths [m].
    fn base_lengths_m(&self) -> Vec<f64> {
        self.model.winches.iter().map(|w| w.base_length_m).collect()
    }

    /// Makes `model` (of `counts` elements per tether) the simulator's,
    /// with everything sized by it; the gust pieces and what the schemes
    /// carry start afresh, the step and the advance's extremes go on.
    fn rebuild_for_mesh(&mut self, mut model: Model, counts: &[usize]) {
        self.tensions_fresh = false;
        model.winch_gains = self.model.winch_gains.take();
        let dim = model.dim();
        self.gusts.resize(model.n_free());
        let mut ws = Workspace::new(&model);
        ws.extremes.clone_from(self.ws.extremes());
        ws.winch_speed_m_s.clone_from(&self.ws.winch_speed_m_s);
        let (h, error) = self.stepper.memory();
        self.stepper = stepper_for(&self.params, dim);
        self.stepper.begin(h, error, None);
        self.ws = ws;
        self.model = model;
        self.y_good = vec![0.0; dim];
        self.scratch = vec![0.0; dim];
        self.state.gusts.clear();
        self.state.forget_carried();
        self.state.tether_elements = counts.to_vec();
    }

    /// Leaves the state at the last good one after a divergence in the
    /// interval from `t`: the adaptive scheme's last accepted step `h` on
    /// (when it `failed` and that state is sane), else the state at `t`. The
    /// gust pieces renewed ahead of it within the interval are dropped if
    /// they no longer cover it (the next advance starts them afresh), so the
    /// state is one a restore accepts.
    fn diverged(&mut self, t: f64, h: f64, failed: bool, wind_active: bool) -> SimError {
        let last_good = if failed && h > 0.0 && self.state_is_sane() {
            if wind_active {
                self.state.wind_run_m += self.state.wind.speed_m_s * h;
            }
            t + h
        } else {
            self.state.y.copy_from_slice(&self.y_good);
            t
        };
        if self.state.gusts.check(self.gusts.groups(), self.model.n_free(), last_good).is_err() {
            self.state.gusts.clear();
        }
        self.state.t = last_good;
        SimError::Diverged { last_good_s: last_good }
    }

    /// Finite, and no node farther than 100 km from the origin. Checked after
    /// every step, so without early exits: one vectorised pass (NaN fails
    /// both comparisons; ±∞ fails the first).
    fn state_is_sane(&self) -> bool {
        let layout = &self.model.layout;
        let (pos, rest) = self.state.y.split_at(layout.positions().end);
        let near = pos.iter().fold(true, |ok, v| ok & (v.abs() < 1e5));
        near & rest.iter().fold(true, |ok, v| ok & v.is_finite())
    }

    /// Why the state just stepped to is unphysical, if it is: a node's lowest
    /// point deeper than [`UNPHYSICAL_DEPTH_M`] below the ground, or a
    /// tension over [`UNPHYSICAL_TENSION_N`] at any evaluation of the advance.
    fn unphysical(&self) -> Option<String> {
        let (layout, off) = (&self.model.layout, &self.ws.ground_offset_m);
        let z = &self.state.y[layout.position_run(2)];
        let (i, depth) = z.iter().zip(off).map(|(z, o)| o - z).enumerate().fold((0, f64::NEG_INFINITY), |a, (i, d)| if d > a.1 { (i, d) } else { a });
        if depth > UNPHYSICAL_DEPTH_M {
            return Some(format!("node {i} is {depth:.3} m below the ground (the ground contact holds nodes within centimetres; check ground.stiffness)"));
        }
        let ex = self.ws.extremes();
        if let Some((c, t)) = ex.cable_max_tension_n.iter().enumerate().find(|(_, t)| **t > UNPHYSICAL_TENSION_N) {
            let what = if c == self.leash { "the leash".to_string() } else { format!("tether {}", c + 1) };
            return Some(format!("{what} holds {t:.3e} N, more than any rope ({UNPHYSICAL_TENSION_N:.0e} N)"));
        }
        None
    }

    /// Per tether (winch order): its lowest and highest element tension and
    /// the lowest point of its nodes over the last advance's evaluations
    /// (before any, of the state) [N, N, m].
    pub fn tether_extremes(&self, j: usize) -> (f64, f64, f64) {
        let (c, ex) = (self.model.winches[j].cable, &self.step_extremes);
        (ex.cable_min_tension_n[c], ex.cable_max_tension_n[c], ex.cable_min_clearance_m[c])
    }

    /// Starts the clock at `t0` [s] instead of 0 (before any step).
    pub fn start_at(&mut self, t0: f64) {
        self.tensions_fresh = false;
        self.state.t = t0;
        self.state.gusts.clear();
        self.state.forget_carried();
        self.initial.clone_from(&self.state);
    }

    /// True when `p` differs from the construction parameters only in the
    /// tunables (wind, controller), which [`SimState`] carries.
    pub fn same_structure(&self, p: &Params) -> bool {
        // Field by field, without a copy (it runs at every fmi2DoStep); the
        // pattern names every field, so a new one must be placed here.
        let Params { geometry, tether, leash, payload, aerostat, environment, ground, wind: _, turbulence, controller: _, control, winch, solver } = p;
        let s = &self.params;
        *geometry == s.geometry
            && *tether == s.tether
            && *leash == s.leash
            && *payload == s.payload
            && *aerostat == s.aerostat
            && *environment == s.environment
            && *ground == s.ground
            && *winch == s.winch
            && *control == s.control
            && *turbulence == s.turbulence
            && *solver == s.solver
    }

    /// Checks a payout for winch `j` without applying it.
    pub fn check_payout(&self, j: usize, payout_m: f64) -> Result<(), String> {
        let w = self.model.winches.get(j).ok_or_else(|| format!("no winch {}", j + 1))?;
        if !payout_m.is_finite() {
            return Err(format!("winch{}.payout must be finite, got {payout_m}", j + 1));
        }
        let min = -(1.0 - self.model.min_length_fraction) * w.base_length_m;
        if payout_m <= min {
            return Err(format!("winch{}.payout = {payout_m} m would shorten the tether below {:.1} m", j + 1, w.base_length_m + min));
        }
        Ok(())
    }

    /// Returns to the post-construction state.
    pub fn reset(&mut self) {
        self.tensions_fresh = false;
        self.mesh_for(&self.initial.tether_elements.clone());
        self.state.clone_from(&self.initial);
        self.extremes_of_state();
    }

    /// Rebuilds the model for `counts` elements per tether if it has others.
    fn mesh_for(&mut self, counts: &[usize]) {
        if counts != self.tether_elements() {
            let model = lar::model_for_mesh(&self.params, &self.base_lengths_m(), counts);
            self.rebuild_for_mesh(model, counts);
        }
    }

    /// The state's elements per tether (the parameters' when it names none),
    /// if the simulator can take them.
    fn mesh_of(&self, s: &SimState) -> Result<Vec<usize>, String> {
        let geo = &self.params.geometry;
        if s.tether_elements.is_empty() {
            return Ok(vec![geo.tether_elements; geo.tethers]);
        }
        let (lo, hi) = limits::TETHER_ELEMENTS;
        let fixed = !geo.tether_remesh && s.tether_elements.iter().any(|&n| n != geo.tether_elements);
        if s.tether_elements.len() != geo.tethers || fixed || s.tether_elements.iter().any(|n| !(lo..=hi).contains(n)) {
            return Err("the state's mesh (elements per tether) is not one of this model's".into());
        }
        Ok(s.tether_elements.clone())
    }

    /// Replaces the dynamic state (a rollback); rejects a state of another shape.
    pub fn restore(&mut self, s: &SimState) -> Result<(), String> {
        self.tensions_fresh = false;
        let mesh = self.mesh_of(s)?;
        let free = lar::free_nodes(&self.params, &mesh);
        if s.y.len() != self.state.y.len() - 6 * self.model.n_free() + 6 * free || s.payout_m.len() != self.state.payout_m.len() || s.payout_rate_m_s.len() != s.payout_m.len() {
            return Err("the state belongs to a model of another size".into());
        }
        s.gusts.check(self.gusts.groups(), free, s.t)?;
        if !s.t.is_finite() || s.y.iter().any(|v| !v.is_finite()) {
            return Err("the state holds non-finite values".into());
        }
        if !s.payout_t_s.is_finite() || s.payout_m.iter().any(|v| !v.is_finite()) {
            return Err("the state's payouts are not finite".into());
        }
        for (j, &r) in s.payout_rate_m_s.iter().enumerate() {
            check_payout_rate(j, r)?;
        }
        if !(s.rate.is_empty() || (s.rate.len() == s.y.len() && s.rate.iter().all(|v| v.is_finite()))) {
            return Err("the state's carried rate is malformed".into());
        }
        if !(s.jacobian_y.is_empty() || (s.jacobian_y.len() == s.y.len() && s.jacobian_y.iter().all(|v| v.is_finite()) && s.jacobian_t_s.is_finite() && s.jacobian_h_s.is_finite() && s.jacobian_h_s > 0.0)) {
            return Err("the state's kept factorisation point is malformed".into());
        }
        if !(s.adaptive_step_s.is_finite() && s.adaptive_step_s >= 0.0 && s.adaptive_error.is_finite() && s.adaptive_error > 0.0) {
            return Err("the state's adaptive step is not a finite positive number".into());
        }
        s.wind.validate().map_err(|e| e.to_string())?;
        s.controller.validate().map_err(|e| e.to_string())?;
        let p = &s.pointing;
        if !(p.t_s.is_finite() && p.radius_m == self.state.pointing.radius_m) {
            return Err("the state's pointing is malformed".into());
        }
        self.check_pointing([p.zenith_deg, p.azimuth_deg], [p.zenith_rate_deg_s, p.azimuth_rate_deg_s])?;
        let ff = &s.feed_forward;
        let n = self.tethers();
        if ff.from_m.len() != n || ff.to_m.len() != n || ff.from_m.iter().chain(&ff.to_m).any(|l| !(l.is_finite() && *l > 0.0)) || !(ff.from_t_s.is_finite() && ff.to_t_s.is_finite()) {
            return Err("the state's feed-forward lengths are malformed".into());
        }
        let c = &s.catch_up;
        if !(c.jump_m.is_empty() || c.jump_m.len() == self.tethers()) || !c.jump_m.iter().all(|v| v.is_finite()) || !(c.from_t_s.is_finite() && c.to_t_s.is_finite()) {
            return Err("the state's catch-up of the winch law is malformed".into());
        }
        self.mesh_for(&mesh);
        self.state.clone_from(s);
        self.state.tether_elements = mesh;
        self.extremes_of_state();
        Ok(())
    }

    /// The outputs at the current state, with the forces and acceleration.
    pub fn outputs(&mut self) -> Outputs {
        self.outputs_with(true)
    }

    /// The outputs at the current state; the tensions and the payload
    /// acceleration (which take an evaluation of every force, a few per cent
    /// of a 10 ms RK4 interval) only when `forces`, NaN otherwise.
    pub fn outputs_with(&mut self, forces: bool) -> Outputs {
        let mut o = Outputs::empty();
        self.outputs_into(if forces { Refresh::Full } else { Refresh::Kinematics }, &mut o);
        o
    }

    /// Whether the workspace holds the outputs' tensions and lengths for
    /// this state and forcing (an explicit pair's last stage, nothing
    /// changed since): reading them then takes no refresh.
    pub fn outputs_are_fresh(&self) -> bool {
        self.tensions_fresh
    }

    /// The outputs at the current state into `out`, computing what `level`
    /// asks for; reuses `out`'s buffers (no allocation once they are sized).
    pub fn outputs_into(&mut self, level: Refresh, out: &mut Outputs) {
        let t = self.state.t;
        let clock = self.wind_clock(t, 1e-12 * t.abs().max(1.0));
        self.refresh_desired();
        // Fresh from the advance (same state, same forcing, same clock): the
        // same bits as a refresh would make.
        let fresh = level <= Refresh::Tensions && self.tensions_fresh && self.state.rate_wind_active == clock.active;
        if !fresh {
            let mut rhs = rhs!(self, clock);
            match level {
                Refresh::Full => rhs.observe(t, &self.state.y, &mut self.scratch),
                Refresh::Tensions => rhs.observe_tensions(t, &self.state.y),
                Refresh::Kinematics => rhs.set_cable_lengths(t, &self.state.y),
            }
        }
        let forces = level >= Refresh::Tensions;
        let force = |v: f64| if forces { v } else { f64::NAN };
        let (model, y) = (&self.model, &self.state.y);
        let layout = &model.layout;
        let p = layout.position(y, PAYLOAD);
        let v = layout.velocity(y, PAYLOAD);
        let p_d = self.state.pointing.desired_at(t).0;
        let (fp, oop) = focal_plane_error(&p, &p_d, &(p_d / p_d.norm()));
        let (tensions, lengths, first) = (self.ws.element_tensions_n(), self.ws.cable_lengths_m(), &model.cable_first_element);
        let winches = &model.winches;
        let refill = |buf: &mut Vec<f64>, f: &dyn Fn(&crate::model::Winch) -> f64| {
            buf.clear();
            buf.extend(winches.iter().map(f));
        };
        let ex = &self.step_extremes;
        refill(&mut out.winch_tension_n, &|w| force(tensions[first[w.cable]]));
        refill(&mut out.tether_length_m, &|w| lengths[w.cable]);
        let ff = &self.state.feed_forward;
        let ff_on = self.state.controller.feed_forward;
        out.feed_forward_length_m.clear();
        out.feed_forward_length_m.extend(winches.iter().enumerate().map(|(j, w)| if ff_on { ff.length_at(j, t) } else { w.base_length_m }));
        out.tether_elements.clear();
        out.tether_elements.extend(winches.iter().map(|w| model.cables[w.cable].elements()));
        out.desired_m = p_d;
        refill(&mut out.winch_distance_m, &|w| (p - w.position).norm());
        refill(&mut out.winch_distance_rate_m_s, &|w| crate::control::distance_and_rate(&w.position, &p, &v).1);
        refill(&mut out.tether_min_tension_n, &|w| ex.cable_min_tension_n[w.cable]);
        refill(&mut out.tether_max_tension_n, &|w| ex.cable_max_tension_n[w.cable]);
        out.winch_peak_speed_m_s.clone_from(&ex.winch_peak_speed_m_s);
        out.winch_peak_power_kw.clear();
        out.winch_peak_power_kw.extend(ex.winch_peak_power_w.iter().map(|p| 1e-3 * p));
        out.lowest_point_m = ex.min_clearance_m;
        out.payload_m = p;
        out.payload_velocity_m_s = v;
        out.focal_plane_error_m = fp;
        out.out_of_plane_error_m = oop;
        out.payload_acceleration_m_s2 = if level == Refresh::Full { layout.velocity(&self.scratch, PAYLOAD) } else { Vector3::repeat(f64::NAN) };
        out.aerostat_m = layout.position(y, self.aerostat);
        out.leash_tension_n = force(tensions[first[self.leash]]);
        out.has_forces = forces;
        out.has_acceleration = level == Refresh::Full;
    }

    /// The outputs' partial derivatives with respect to each winch's own
    /// payout at the current state, without a step: (∂length/∂payout,
    /// ∂tension/∂payout) per winch [-, N/m]. The length follows the payout one
    /// for one (zero where it is held at its minimum); the winch-end element's
    /// tension EA (l − l_u)/l_u + C_v l̇ has ∂T/∂l_u = −EA·l/l_u², and its
    /// l_u is its share of the tether's length (zero while it is slack).
    /// Exact, for one evaluation of the forces. With the winch limits on
    /// both are zero: the drum holds the length where it is, and follows.
    pub fn winch_partials(&mut self) -> Vec<[f64; 2]> {
        self.outputs_into(Refresh::Tensions, &mut Outputs::empty());
        let (model, ws) = (&self.model, &self.ws);
        let el = ws.elements();
        model
            .winches
            .iter()
            .map(|w| {
                let e = model.cable_first_element[w.cable];
                let clamped = ws.cable_lengths_m()[w.cable] <= model.min_length_fraction * w.base_length_m;
                // With the winch limits on the drum holds the length at a payout's change.
                let dl_dp = if clamped || model.drive.is_some() { 0.0 } else { 1.0 };
                let l = (el.dx[0][e].powi(2) + el.dx[1][e].powi(2) + el.dx[2][e].powi(2)).sqrt();
                let lu = el.lu[e];
                let dt_dp = if el.t[e] > 0.0 { -el.ea[e] * l / (lu * lu) * model.el_share[e] * dl_dp } else { 0.0 };
                [dl_dp, dt_dp]
            })
            .collect()
    }

    /// The outputs (with the forces) at the pointing moved by ±h·`seed_deg`
    /// from now, without a step, and h [-]: for the outputs' directional
    /// derivatives along a pointing direction, (o₊ − o₋) / 2h (central
    /// differences; the outputs are smooth in the pointing, and h is 1e-4°
    /// along the seed, well above rounding). The state is left as it was.
    pub fn pointing_outputs(&mut self, seed_deg: [f64; 2]) -> (Outputs, Outputs, f64) {
        let saved = self.state.pointing;
        let h = 1e-4 / seed_deg[0].hypot(seed_deg[1]).max(f64::MIN_POSITIVE);
        let [za, az] = saved.angles_at(self.state.t);
        // The drums hold their lengths (the law's change goes into the catch-up, as a set does).
        let catch_up = self.state.catch_up.clone();
        let at = |sign: f64, sim: &mut Self| {
            let moved = Pointing { zenith_deg: za + sign * h * seed_deg[0], azimuth_deg: az + sign * h * seed_deg[1], t_s: sim.state.t, ..saved };
            let _ = sim.law_jumps_into_catch_up(|s| {
                s.state.pointing = moved;
                s.refresh_desired();
                Ok(())
            });
            let o = sim.outputs_with(true);
            sim.state.catch_up.clone_from(&catch_up);
            sim.state.pointing = saved;
            sim.refresh_desired();
            o
        };
        let plus = at(1.0, self);
        let minus = at(-1.0, self);
        self.state.pointing = saved;
        self.refresh_desired();
        (plus, minus, h)
    }

    /// Positions of every node, fixed winch nodes included [m].
    pub fn node_positions(&self) -> Vec<Vector3<f64>> {
        self.model.node_positions(&self.state.y)
    }
}
