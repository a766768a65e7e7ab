//! One FMU instance: the co-simulation state machine, logging through a
//! [`Logger`], and the bridge from value references to the simulator. Nothing
//! here is global; every instance owns all it uses.

use super::variables::{Access, Causality, Variability, Variable, Variant, WinchOutput};
use super::{CATEGORIES, Category, Logger, Status};
use crate::fastmath::{SIMD_ENV, Simd};
use crate::forcing::{Pointing, pointing, winch};
use crate::params::Params;
use crate::sim::check_payout_rate;
use crate::recording::{self, FrameBuffers, Precision, Recorder};
use crate::sim::{Outputs, Refresh, SimError, SimState, Simulator};
use serde::{Deserialize, Serialize};

/// A value reference.
pub type ValueReference = u32;

/// States of the FMI 2.0 co-simulation state machine, as bit flags.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum State {
    /// After fmi2Instantiate.
    Instantiated = 1 << 0,
    /// Between fmi2EnterInitializationMode and fmi2ExitInitializationMode.
    InitializationMode = 1 << 1,
    /// Ready for fmi2DoStep.
    StepComplete = 1 << 2,
    /// An asynchronous step is running (never: steps are synchronous).
    StepInProgress = 1 << 3,
    /// The last fmi2DoStep returned fmi2Discard.
    StepFailed = 1 << 4,
    /// A step was cancelled (never).
    StepCanceled = 1 << 5,
    /// After fmi2Terminate.
    Terminated = 1 << 6,
    /// A call returned fmi2Error.
    Error = 1 << 7,
    /// A call returned fmi2Fatal.
    Fatal = 1 << 8,
}

/// A set of states in which a function may be called.
pub type Mask = u32;

/// Masks of the FMI 2.0 standard's co-simulation state machine.
pub mod mask {
    use super::State::*;
    use super::Mask;
    const INST: Mask = Instantiated as Mask;
    const INIT: Mask = InitializationMode as Mask;
    const DONE: Mask = StepComplete as Mask;
    const PROG: Mask = StepInProgress as Mask;
    const FAIL: Mask = StepFailed as Mask;
    const CANC: Mask = StepCanceled as Mask;
    const TERM: Mask = Terminated as Mask;
    const ERR: Mask = Error as Mask;
    /// fmi2SetDebugLogging.
    pub const SET_DEBUG_LOGGING: Mask = INST | INIT | DONE | PROG | FAIL | CANC | TERM | ERR;
    /// fmi2SetupExperiment, fmi2EnterInitializationMode.
    pub const SETUP: Mask = INST;
    /// fmi2ExitInitializationMode.
    pub const EXIT_INIT: Mask = INIT;
    /// fmi2Terminate.
    pub const TERMINATE: Mask = DONE | FAIL;
    /// fmi2Reset, fmi2FreeInstance and the FMU-state functions.
    pub const RESET: Mask = INST | INIT | DONE | FAIL | CANC | TERM | ERR;
    /// fmi2GetReal/Integer/Boolean/String.
    pub const GET: Mask = INIT | DONE | FAIL | CANC | TERM | ERR;
    /// fmi2SetReal/Integer/Boolean/String, fmi2SetRealInputDerivatives.
    pub const SET: Mask = INST | INIT | DONE;
    /// fmi2GetDirectionalDerivative.
    pub const DERIVATIVES: Mask = INIT | DONE | FAIL | CANC | TERM | ERR;
    /// fmi2GetRealOutputDerivatives (not in initialization mode, unlike the directional derivatives).
    pub const OUTPUT_DERIVATIVES: Mask = DONE | FAIL | CANC | TERM | ERR;
    /// fmi2DoStep.
    pub const DO_STEP: Mask = DONE;
    /// fmi2CancelStep.
    pub const CANCEL_STEP: Mask = PROG;
    /// fmi2Get*Status.
    pub const STATUS: Mask = DONE | PROG | FAIL | TERM;
}

/// Version of the serialised FMU-state format (3: the gust pieces keep the
/// finest group's previous piece; 4: the free nodes are numbered along the
/// leash first, and the state holds all x, then all y, ... of the nodes;
/// 5: the payout inputs' rates and reference time; 6: the pointing inputs
/// and the feed-forward lengths).
pub const STATE_FORMAT: u32 = 6;

/// Where in its life an instance was when its state was saved.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Phase {
    /// Instantiated, not yet in initialisation mode.
    Instantiated,
    /// In initialisation mode.
    Initialization,
    /// Stepping (step complete, failed, terminated or error: restored as step complete).
    Stepping,
}

/// A saved FMU state (what fmi2GetFMUstate returns, boxed). Unknown fields are
/// rejected, so a state written by a build with another layout fails loudly.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FmuState {
    /// Model identifier, checked on restore.
    pub model: String,
    /// GUID of the variable list, checked on restore.
    pub guid: String,
    /// Format version, checked on restore.
    pub format: u32,
    /// Version of the crate that wrote it, checked on restore.
    pub crate_version: String,
    /// Parameters in effect.
    pub params: Params,
    /// Inputs at `payout_t_s`.
    pub payout_m: Vec<f64>,
    /// Their rates (input derivatives).
    pub payout_rate_m_s: Vec<f64>,
    /// Time at which `payout_m` holds.
    pub payout_t_s: f64,
    /// The pointing inputs (ramps).
    pub pointing: Pointing,
    /// Life-cycle phase.
    pub phase: Phase,
    /// The simulator's dynamic state, if one was built.
    pub sim: Option<SimState>,
}

impl FmuState {
    /// Checks that the state was written by the FMU `variant`, its variable
    /// list, this format and crate version.
    pub fn check_origin(&self, variant: Variant) -> Result<(), String> {
        let version = env!("CARGO_PKG_VERSION");
        let (id, guid) = (variant.model_identifier(), variant.guid());
        if self.model != id || self.guid != guid || self.format != STATE_FORMAT || self.crate_version != version || self.payout_m.len() != variant.tethers() {
            return Err(format!(
                "the FMU state belongs to another model or version (model {}, GUID {}, format {}, version {}; \
                 this is {id}, GUID {guid}, format {STATE_FORMAT}, version {version})",
                self.model, self.guid, self.format, self.crate_version
            ));
        }
        Ok(())
    }
}

/// One instance of the FMU.
pub struct Instance {
    /// Instance name given by the importer.
    pub name: String,
    /// Resource location URI given by the importer.
    pub resource_location: String,
    variant: Variant,
    logger: Box<dyn Logger>,
    categories: [bool; 4],
    /// Current state of the state machine.
    pub state: State,
    params: Params,
    /// The payout inputs as ramps u_j + r_j (t − t_ref): values, rates, t_ref.
    payout_m: Vec<f64>,
    payout_rate_m_s: Vec<f64>,
    payout_t_s: f64,
    /// The pointing inputs as ramps (before initialisation the initial
    /// pointing parameters payload.zenith/azimuth, which they set).
    pointing: Pointing,
    record_file: String,
    recorder: Option<Recorder>,
    frame: FrameBuffers,
    /// The String values last read ([`get_string`](Self::get_string)): an
    /// importer may hold them until its next call.
    pub strings_out: Vec<std::ffi::CString>,
    sim: Option<Simulator>,
    outputs: Option<Outputs>,
    /// The buffers of outputs made stale, for the next refresh (no allocation per step).
    spare_outputs: Option<Outputs>,
    start_time: f64,
    stop_time: Option<f64>,
    last_successful_time: f64,
    /// Per tether: whether it is slack, touches the ground, holds more than
    /// its breaking load (as of the last step): a warning when one begins.
    tether_events: Vec<[bool; 3]>,
}

impl Instance {
    /// A fresh instance of the FMU `variant` in state Instantiated, logging to `logger`.
    pub fn new(variant: Variant, name: &str, resource_location: &str, logger: Box<dyn Logger>, logging_on: bool) -> Self {
        Self {
            name: name.to_string(),
            resource_location: resource_location.to_string(),
            variant,
            logger,
            categories: if logging_on { [true; 4] } else { [true, false, false, false] },
            state: State::Instantiated,
            params: Self::default_params(variant),
            payout_m: vec![0.0; variant.tethers()],
            payout_rate_m_s: vec![0.0; variant.tethers()],
            payout_t_s: 0.0,
            pointing: Self::initial_pointing(&Self::default_params(variant)),
            record_file: String::new(),
            recorder: None,
            frame: FrameBuffers::default(),
            strings_out: Vec::new(),
            sim: None,
            outputs: None,
            spare_outputs: None,
            start_time: 0.0,
            stop_time: None,
            last_successful_time: 0.0,
            tether_events: vec![[false; 3]; variant.tethers()],
        }
    }

    /// Logs a warning (logStatusWarning) for each tether event that began in
    /// the last step: a tether went slack, touched the ground, or exceeded its
    /// breaking load. Events that go on are not logged again; one that ends
    /// may begin anew. The step itself stays fmi2OK: the run is valid, and an
    /// importer that stops at fmi2Warning would stop every storm study.
    fn tether_warnings(&mut self, t: f64) -> Status {
        let Some(sim) = self.sim.as_ref() else { return Status::Ok };
        let breaking = sim.params().tether.breaking_load_n;
        for j in 0..self.tether_events.len() {
            let (lo, hi, low) = sim.tether_extremes(j);
            let now = [lo <= 0.0, low < 0.0, hi > breaking];
            for (k, (&was, &is)) in self.tether_events[j].iter().zip(&now).enumerate() {
                if is && !was {
                    let n = j + 1;
                    let msg = match k {
                        0 => format!("t = {t} s: tether {n} went slack (its lowest tension over the step is 0 N)"),
                        1 => format!("t = {t} s: tether {n} touches the ground (its lowest point reached z = {low:.4} m)"),
                        _ => format!("t = {t} s: tether {n} holds {hi:.4e} N, more than its breaking load tether.breaking_load = {breaking:.4e} N"),
                    };
                    self.logger_warning(&msg);
                }
            }
            self.tether_events[j] = now;
        }
        Status::Ok
    }

    fn logger_warning(&self, msg: &str) {
        self.log(Status::Warning, Category::Warning, msg);
    }

    /// The defaults of the FMU `variant` (its number of tethers).
    fn default_params(variant: Variant) -> Params {
        let mut p = Params::default();
        p.geometry.tethers = variant.tethers();
        p
    }

    /// The held pointing of `p`'s initial pointing parameters.
    fn initial_pointing(p: &Params) -> Pointing {
        Pointing::hold(p.geometry.hemisphere_radius_m, p.geometry.zenith_deg, p.geometry.azimuth_deg)
    }

    /// Whether the pointing inputs still are the initial pointing (before
    /// fmi2ExitInitializationMode).
    fn pointing_is_initial(&self) -> bool {
        matches!(self.state, State::Instantiated | State::InitializationMode)
    }

    /// The FMU this instance is of.
    pub fn variant(&self) -> Variant {
        self.variant
    }

    /// Sends `msg` to the logger if `category` is enabled.
    pub fn log(&self, status: Status, category: Category, msg: &str) {
        if self.categories[category as usize] {
            self.logger.log(status, CATEGORIES[category as usize].0, msg);
        }
    }

    /// Logs an error and returns fmi2Error (the caller's guard moves the
    /// instance to the Error state).
    pub fn error(&mut self, msg: &str) -> Status {
        self.log(Status::Error, Category::Error, msg);
        Status::Error
    }

    /// Logs a warning and returns fmi2Discard: the request cannot be met, the
    /// instance is unaffected (e.g. a status query it cannot answer).
    pub fn discard(&mut self, msg: &str) -> Status {
        self.log(Status::Discard, Category::Warning, msg);
        Status::Discard
    }

    /// Checks that `function` may be called now; logs and errors otherwise.
    pub fn allowed(&mut self, function: &str, mask: Mask) -> bool {
        if mask & self.state as Mask != 0 {
            self.log(Status::Ok, Category::All, function);
            true
        } else {
            let msg = format!("{function}: illegal call sequence (state {:?})", self.state);
            self.log(Status::Error, Category::Error, &msg);
            false
        }
    }

    /// Turns logging categories on or off (fmi2SetDebugLogging). An unknown
    /// category is skipped with a warning: logging is no reason to stop a run.
    pub fn set_debug_logging(&mut self, on: bool, names: &[String]) -> Status {
        if names.is_empty() {
            self.categories = [on; 4];
            return Status::Ok;
        }
        let mut status = Status::Ok;
        for n in names {
            match CATEGORIES.iter().position(|(c, _)| c == n) {
                Some(i) => self.categories[i] = on,
                None => {
                    self.log(Status::Warning, Category::Warning, &format!("fmi2SetDebugLogging: unknown log category '{n}' ignored"));
                    status = Status::Warning;
                }
            }
        }
        status
    }

    /// fmi2SetupExperiment.
    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Status {
        // An infinite stop time means no stop time (open-ended runs).
        let stop = stop.filter(|s| *s != f64::INFINITY);
        if !start.is_finite() || stop.is_some_and(|s| !s.is_finite() || s < start) {
            return self.error(&format!("fmi2SetupExperiment: bad time interval [{start}, {stop:?}]"));
        }
        self.start_time = start;
        self.stop_time = stop;
        self.last_successful_time = start;
        Status::Ok
    }

    /// The simulator, once built: the overhead benchmark times the FMI calls
    /// against it on the same memory (a second simulator stepped beside the
    /// instance differed in speed by more than the layer costs).
    /// The cached outputs are dropped: the caller may advance it.
    pub fn simulator_mut(&mut self) -> Option<&mut Simulator> {
        self.stale_outputs();
        self.sim.as_mut()
    }

    /// Builds the simulator if there is none or a structural (fixed) parameter
    /// changed, then pushes the tunables and inputs in force into it.
    fn ensure_sim(&mut self) -> Result<&mut Simulator, String> {
        if self.sim.as_ref().is_none_or(|s| !s.same_structure(&self.params)) {
            let mut sim = Simulator::new(self.params.clone()).map_err(|e| format!("cannot build the model: {e}"))?;
            sim.start_at(self.start_time);
            self.log_simd(&sim);
            self.sim = Some(sim);
            self.stale_outputs();
        }
        let sim = self.sim.as_mut().expect("built above");
        sim.set_wind(self.params.wind.clone())?;
        sim.set_controller(self.params.controller.clone())?;
        sim.set_payouts(&self.payout_m, &self.payout_rate_m_s, self.payout_t_s)?;
        let p = &self.pointing;
        sim.set_pointing_ramp([p.zenith_deg, p.azimuth_deg], [p.zenith_rate_deg_s, p.azimuth_rate_deg_s], p.t_s)?;
        Ok(sim)
    }

    /// Says which SIMD build the model runs (and why a cap in the
    /// environment was not taken).
    fn log_simd(&self, sim: &Simulator) {
        if let Err(e) = Simd::requested() {
            self.log(Status::Warning, Category::Warning, &e);
        }
        let msg = format!("SIMD build: {} (CPU: {}; {}={})", sim.simd().name(), Simd::cpu().name(), SIMD_ENV, std::env::var(SIMD_ENV).unwrap_or_default());
        self.log(Status::Ok, Category::Events, &msg);
    }

    /// fmi2EnterInitializationMode.
    pub fn enter_initialization(&mut self) -> Status {
        self.state = State::InitializationMode;
        self.log(Status::Ok, Category::Events, "entered initialization mode");
        Status::Ok
    }

    /// fmi2ExitInitializationMode: solves the equilibrium.
    pub fn exit_initialization(&mut self) -> Status {
        match self.ensure_sim().map(|_| ()).and_then(|()| self.start_recording()) {
            Ok(()) => {
                self.state = State::StepComplete;
                self.log(Status::Ok, Category::Events, "left initialization mode: equilibrium found");
                Status::Ok
            }
            Err(e) => self.error(&format!("fmi2ExitInitializationMode: {e}")),
        }
    }

    /// Opens `viewer.record_file` (if set) and records the initial frame: a
    /// path that cannot be written is an error here, not later.
    fn start_recording(&mut self) -> Result<(), String> {
        self.recorder = None;
        if self.record_file.is_empty() {
            return Ok(());
        }
        let sim = self.sim.as_mut().expect("built");
        let header = recording::header_of(sim, &self.name, Precision::F32);
        let mut r = Recorder::create(&self.record_file, &header).map_err(|e| format!("viewer.record_file: {e}"))?;
        let o = sim.outputs();
        r.push_frame(&recording::frame_of(sim, &o, &mut self.frame)).map_err(|e| format!("viewer.record_file: {e}"))?;
        self.outputs = Some(o);
        self.recorder = Some(r);
        Ok(())
    }

    /// Records the frame of the current state, with the outputs (they are
    /// then cached for the importer's reads). A write that fails stops the
    /// recording with a warning; the run goes on.
    fn record_frame(&mut self) {
        let (Some(r), Some(sim)) = (self.recorder.as_mut(), self.sim.as_mut()) else { return };
        let o = sim.outputs();
        let result = r.push_frame(&recording::frame_of(sim, &o, &mut self.frame));
        self.outputs = Some(o);
        if let Err(e) = result {
            self.recorder = None;
            self.log(Status::Warning, Category::Warning, &format!("viewer.record_file: recording stopped: {e}"));
        }
    }

    /// fmi2Terminate: the recording is finished and flushed.
    pub fn terminate(&mut self) -> Status {
        self.state = State::Terminated;
        if let Some(mut r) = self.recorder.take()
            && let Err(e) = r.finish()
        {
            return self.error(&format!("fmi2Terminate: viewer.record_file: {e}"));
        }
        Status::Ok
    }

    /// fmi2Reset: back to the state right after fmi2Instantiate.
    pub fn reset(&mut self) -> Status {
        self.params = Self::default_params(self.variant);
        self.payout_m.fill(0.0);
        self.payout_rate_m_s.fill(0.0);
        self.payout_t_s = 0.0;
        self.pointing = Self::initial_pointing(&self.params);
        self.record_file.clear();
        self.recorder = None;
        self.sim = None;
        self.stale_outputs();
        self.start_time = 0.0;
        self.stop_time = None;
        self.last_successful_time = 0.0;
        self.tether_events.iter_mut().for_each(|e| *e = [false; 3]);
        self.state = State::Instantiated;
        self.log(Status::Ok, Category::Events, "reset");
        Status::Ok
    }

    fn variable(&mut self, function: &str, vr: ValueReference) -> Result<Variable, Status> {
        match self.variant.table().get(vr as usize) {
            Some(v) => Ok(*v),
            None => Err(self.error(&format!("{function}: unknown value reference {vr}"))),
        }
    }

    /// The cached outputs no longer hold (their buffers are kept for the next refresh).
    fn stale_outputs(&mut self) {
        if let Some(o) = self.outputs.take() {
            self.spare_outputs = Some(o);
        }
    }

    /// The outputs at the current state, computed once per state; the
    /// tensions only once an output that needs them is read, the whole
    /// evaluation only for the payload's acceleration.
    fn current_outputs(&mut self, level: Refresh) -> Result<&Outputs, String> {
        if self.outputs.as_ref().is_none_or(|o| o.refresh() < level) {
            let mut o = self.outputs.take().or_else(|| self.spare_outputs.take()).unwrap_or_else(Outputs::empty);
            self.ensure_sim()?.outputs_into(level, &mut o);
            self.outputs = Some(o);
        }
        Ok(self.outputs.as_ref().expect("computed above"))
    }

    /// fmi2GetReal.
    pub fn get_real(&mut self, vrs: &[ValueReference], out: &mut [f64]) -> Status {
        // The rows borrowed from the static table (no copy per value), and
        // the outputs made once, with the tensions if one of them is read,
        // whatever the order of the references.
        let table = self.variant.table();
        let mut level = None;
        for &vr in vrs {
            match table.get(vr as usize) {
                Some(v) if matches!(v.access, Access::Output(..) | Access::Winch(..)) => {
                    let need = if v.needs_forces() { Refresh::Tensions } else { Refresh::Kinematics };
                    level = level.max(Some(need));
                }
                Some(_) => {}
                None => return self.error(&format!("fmi2GetReal: unknown value reference {vr}")),
            }
        }
        if let Some(level) = level
            && let Err(e) = self.current_outputs(level)
        {
            return self.error(&format!("fmi2GetReal: {e}"));
        }
        let now = self.now();
        for (k, &vr) in vrs.iter().enumerate() {
            let v = &table[vr as usize];
            out[k] = match v.access {
                Access::Real(get, _) => get(&self.params),
                Access::Payout(j) => winch::ramp(self.payout_m[j], self.payout_rate_m_s[j], self.payout_t_s, now),
                Access::Pointing(k) => self.pointing.angles_at(now)[k],
                Access::Output(..) | Access::Winch(..) => match v.output_value(self.outputs.as_ref().expect("made above")).expect("an output") {
                    x if x.is_finite() => x,
                    // Never a non-finite output with OK (the step guard
                    // should have stopped the run first).
                    x => return self.error(&format!("fmi2GetReal: {} is {x}: the state is not physical", v.name)),
                },
                _ => return self.error(&format!("fmi2GetReal: {} is not a Real", v.name)),
            };
        }
        Status::Ok
    }

    /// Reads parameters of one non-Real type: `pick` returns the value if the
    /// variable is of that type (`what` names it in the error otherwise).
    fn get_params<T>(&mut self, function: &str, what: &str, vrs: &[ValueReference], out: &mut [T], pick: impl Fn(&Access, &Params) -> Option<T>) -> Status {
        for (k, &vr) in vrs.iter().enumerate() {
            let v = match self.variable(function, vr) {
                Ok(v) => v,
                Err(s) => return s,
            };
            match pick(&v.access, &self.params) {
                Some(x) => out[k] = x,
                None => return self.error(&format!("{function}: {} is not {what}", v.name)),
            }
        }
        Status::Ok
    }

    /// fmi2GetInteger.
    pub fn get_integer(&mut self, vrs: &[ValueReference], out: &mut [i32]) -> Status {
        self.get_params("fmi2GetInteger", "an Integer", vrs, out, |a, p| if let Access::Integer(get, _) = a { Some(get(p)) } else { None })
    }

    /// fmi2GetBoolean.
    pub fn get_boolean(&mut self, vrs: &[ValueReference], out: &mut [bool]) -> Status {
        self.get_params("fmi2GetBoolean", "a Boolean", vrs, out, |a, p| if let Access::Boolean(get, _) = a { Some(get(p)) } else { None })
    }

    /// fmi2GetDirectionalDerivative: `dv_unknown = J dv_known`, J the partial
    /// derivatives of the outputs `unknowns` with respect to the inputs
    /// `knowns` at the current state (direct feedthrough only: zero but for a
    /// winch's length and tension with respect to its own payout, exact, and
    /// the declared dependents of the pointing, by central differences).
    pub fn directional_derivative(&mut self, unknowns: &[ValueReference], knowns: &[ValueReference], dv_known: &[f64], dv_unknown: &mut [f64]) -> Status {
        const F: &str = "fmi2GetDirectionalDerivative";
        let mut known_winch = Vec::with_capacity(knowns.len());
        let mut pointing_seed = [0.0; 2];
        for (&vr, &dv) in knowns.iter().zip(dv_known) {
            match self.variable(F, vr) {
                Ok(v) => match v.access {
                    Access::Payout(j) => known_winch.push((j, dv)),
                    Access::Pointing(k) => pointing_seed[k] += dv,
                    _ => return self.error(&format!("{F}: {} (value reference {vr}) is not an input: the payouts and the pointing are the known variables", v.name)),
                },
                Err(s) => return s,
            }
        }
        let mut unknown = Vec::with_capacity(unknowns.len());
        for &vr in unknowns {
            match self.variable(F, vr) {
                Ok(v) if v.causality == Causality::Output => unknown.push(v),
                Ok(v) => return self.error(&format!("{F}: {} (value reference {vr}) is not an output", v.name)),
                Err(s) => return s,
            }
        }
        if let Some(x) = dv_known.iter().find(|x| !x.is_finite()) {
            return self.error(&format!("{F}: a seed is not finite ({x})"));
        }
        let (partials, along_pointing) = match self.ensure_sim() {
            Ok(sim) => {
                let moved = (pointing_seed != [0.0; 2]).then(|| sim.pointing_outputs(pointing_seed));
                (sim.winch_partials(), moved)
            }
            Err(e) => return self.error(&format!("{F}: {e}")),
        };
        self.stale_outputs();
        for (out, v) in dv_unknown.iter_mut().zip(&unknown) {
            let payouts: f64 = known_winch
                .iter()
                .map(|&(j, dv)| match v.access {
                    Access::Winch(WinchOutput::Length, k) if k == j => partials[j][0] * dv,
                    Access::Winch(WinchOutput::Tension, k) if k == j => partials[j][1] * dv,
                    _ => 0.0,
                })
                .sum();
            // Along the pointing seed: only the declared dependents move.
            let pointing = match &along_pointing {
                Some((plus, minus, h)) if !v.direct_inputs().is_empty() => {
                    (v.output_value(plus).expect("an output") - v.output_value(minus).expect("an output")) / (2.0 * h)
                }
                _ => 0.0,
            };
            *out = payouts + pointing;
            if !out.is_finite() {
                return self.error(&format!("{F}: the derivative of {} is not finite: the state is not physical", v.name));
            }
        }
        Status::Ok
    }

    /// fmi2GetString: the values into [`strings_out`](Self::strings_out).
    pub fn get_string(&mut self, vrs: &[ValueReference]) -> Status {
        let mut out = Vec::with_capacity(vrs.len());
        for &vr in vrs {
            let v = match self.variable("fmi2GetString", vr) {
                Ok(v) => v,
                Err(s) => return s,
            };
            match v.access {
                Access::RecordFile => out.push(std::ffi::CString::new(self.record_file.as_str()).unwrap_or_default()),
                _ => return self.error(&format!("fmi2GetString: {} is not a String", v.name)),
            }
        }
        self.strings_out = out;
        Status::Ok
    }

    /// fmi2SetString (all or nothing).
    pub fn set_string(&mut self, vrs: &[ValueReference], values: &[String]) -> Status {
        let mut file = self.record_file.clone();
        for (&vr, value) in vrs.iter().zip(values) {
            let v = match self.variable("fmi2SetString", vr) {
                Ok(v) => v,
                Err(s) => return s,
            };
            if let Err(e) = self.settable(&v) {
                return self.error(&format!("fmi2SetString: {e}; nothing was changed"));
            }
            match v.access {
                Access::RecordFile => file.clone_from(value),
                _ => return self.error(&format!("fmi2SetString: {} is not a String; nothing was changed", v.name)),
            }
        }
        self.record_file = file;
        Status::Ok
    }

    /// Whether variable `v` may be set now; an error message otherwise.
    fn settable(&self, v: &Variable) -> Result<(), String> {
        match (v.causality, v.variability) {
            (Causality::Output, _) => Err(format!("{} is an output and cannot be set", v.name)),
            (Causality::Parameter, Variability::Fixed) if !matches!(self.state, State::Instantiated | State::InitializationMode) => {
                Err(format!("{} is a fixed parameter: it can only be set before fmi2ExitInitializationMode", v.name))
            }
            _ => Ok(()),
        }
    }

    /// Applies a batch of parameter/input changes atomically: all or nothing.
    fn set_values(&mut self, function: &str, vrs: &[ValueReference], mut apply: impl FnMut(usize, &Variable, &mut Params, &mut [f64], &mut Pointing) -> Result<(), String>) -> Status {
        let mut params = self.params.clone();
        // A new value starts from now; the other winches' ramps go on.
        let (mut payout, mut t_ref) = (self.payout_m.clone(), self.payout_t_s);
        winch::fold_ramps(&mut payout, &self.payout_rate_m_s, &mut t_ref, self.now());
        let mut pointing = self.pointing;
        pointing.fold(self.now());
        let mut pointing_set = false;
        for (k, &vr) in vrs.iter().enumerate() {
            let v = match self.variable(function, vr) {
                Ok(v) => v,
                Err(s) => return s,
            };
            pointing_set |= matches!(v.access, Access::Pointing(_));
            if let Err(e) = self.settable(&v).and_then(|_| apply(k, &v, &mut params, &mut payout, &mut pointing)) {
                return self.error(&format!("{function}: {e}; nothing was changed"));
            }
        }
        let geo = &params.geometry;
        if let Err(e) = pointing::check_zenith(pointing.zenith_deg, geo.hemisphere_radius_m, geo.winch_radius_m).and_then(|()| pointing::check_azimuth(pointing.azimuth_deg)) {
            return self.error(&format!("{function}: {e}; nothing was changed"));
        }
        if self.pointing_is_initial() {
            // Before initialisation the pointing inputs are the initial pointing.
            if pointing_set {
                (params.geometry.zenith_deg, params.geometry.azimuth_deg) = (pointing.zenith_deg, pointing.azimuth_deg);
            }
            pointing = Pointing { t_s: pointing.t_s, ..Self::initial_pointing(&params) };
        }
        if let Err(e) = params.validate() {
            // `e` names the internal field (geometry.leash_length_m); the importer
            // knows the FMI names it set (leash.length): give both.
            let names: Vec<&str> = vrs.iter().filter_map(|&vr| self.variant.table().get(vr as usize)).map(|v| v.name).collect();
            return self.error(&format!("{function}: setting {}: {e}; nothing was changed", names.join(", ")));
        }
        if let Some(sim) = &self.sim {
            for (j, &p) in payout.iter().enumerate() {
                if let Err(e) = sim.check_payout(j, p) {
                    return self.error(&format!("{function}: {e}; nothing was changed"));
                }
            }
        }
        self.params = params;
        self.payout_m = payout;
        self.payout_t_s = t_ref;
        self.pointing = pointing;
        self.commit_inputs(function)
    }

    /// The instance's time: the simulator's, or the start time before it is built.
    fn now(&self) -> f64 {
        self.sim.as_ref().map_or(self.start_time, Simulator::time)
    }

    /// After a change of parameters or inputs: the outputs are stale, and
    /// while stepping the change goes straight into the simulation.
    fn commit_inputs(&mut self, function: &str) -> Status {
        self.stale_outputs();
        if self.state == State::StepComplete {
            // Tunables and inputs go straight into the running simulation.
            if let Err(e) = self.ensure_sim() {
                return self.error(&format!("{function}: {e}"));
            }
        }
        Status::Ok
    }

    /// fmi2SetRealInputDerivatives: the first derivatives of payout inputs.
    /// From now on each such payout is a ramp from its present value, inside
    /// the steps too, until a new rate is set (zero holds it again; fmi2Reset
    /// zeroes them). All or nothing.
    pub fn set_input_derivatives(&mut self, vrs: &[ValueReference], orders: &[i32], values: &[f64]) -> Status {
        const F: &str = "fmi2SetRealInputDerivatives";
        let mut rates = self.payout_rate_m_s.clone();
        let mut pointing_rates = [self.pointing.zenith_rate_deg_s, self.pointing.azimuth_rate_deg_s];
        for ((&vr, &order), &r) in vrs.iter().zip(orders).zip(values) {
            let v = match self.variable(F, vr) {
                Ok(v) => v,
                Err(s) => return s,
            };
            if !matches!(v.access, Access::Payout(_) | Access::Pointing(_)) {
                return self.error(&format!("{F}: {} is not a Real input (the winch payouts and the pointing are); nothing was changed", v.name));
            }
            if order != 1 {
                return self.error(&format!("{F}: {}: derivative order {order}: the inputs take first derivatives only; nothing was changed", v.name));
            }
            let checked = match v.access {
                Access::Payout(j) => check_payout_rate(j, r).map(|()| rates[j] = r),
                Access::Pointing(_) if self.pointing_is_initial() && r != 0.0 => Err(format!("{}: a pointing rate can only be set after fmi2ExitInitializationMode (before it the pointing is the initial one)", v.name)),
                Access::Pointing(k) => pointing::check_rate(v.name, r).map(|()| pointing_rates[k] = r),
                _ => unreachable!("checked above"),
            };
            if let Err(e) = checked {
                return self.error(&format!("{F}: {e}; nothing was changed"));
            }
        }
        let now = self.now();
        winch::fold_ramps(&mut self.payout_m, &self.payout_rate_m_s, &mut self.payout_t_s, now);
        self.payout_rate_m_s = rates;
        self.pointing.fold(now);
        [self.pointing.zenith_rate_deg_s, self.pointing.azimuth_rate_deg_s] = pointing_rates;
        self.commit_inputs(F)
    }

    /// fmi2GetRealOutputDerivatives: the outputs' time derivatives at the
    /// current state (see [`Variable::output_derivative`] for which).
    pub fn output_derivatives(&mut self, vrs: &[ValueReference], orders: &[i32], out: &mut [f64]) -> Status {
        const F: &str = "fmi2GetRealOutputDerivatives";
        for (k, (&vr, &order)) in vrs.iter().zip(orders).enumerate() {
            let v = match self.variable(F, vr) {
                Ok(v) => v,
                Err(s) => return s,
            };
            // The payload position's second derivative is its acceleration: a whole evaluation.
            let value = match self.current_outputs(Refresh::Full) {
                Ok(o) => v.output_derivative(o, order),
                Err(e) => Err(e),
            };
            match value {
                Ok(x) if x.is_finite() => out[k] = x,
                Ok(x) => return self.error(&format!("{F}: d^{order}/dt^{order} {} is {x}: the state is not physical", v.name)),
                Err(e) => return self.error(&format!("{F}: {e}")),
            }
        }
        Status::Ok
    }

    /// fmi2SetReal.
    pub fn set_real(&mut self, vrs: &[ValueReference], values: &[f64]) -> Status {
        self.set_values("fmi2SetReal", vrs, |k, v, p, payout, pointing| {
            let x = values[k];
            if !x.is_finite() {
                return Err(format!("{} must be finite, got {x}", v.name));
            }
            match v.access {
                Access::Real(_, set) => set(p, x),
                Access::Payout(j) => payout[j] = x,
                Access::Pointing(0) => pointing.zenith_deg = x,
                Access::Pointing(_) => pointing.azimuth_deg = x,
                _ => return Err(format!("{} is not a Real", v.name)),
            }
            Ok(())
        })
    }

    /// fmi2SetInteger.
    pub fn set_integer(&mut self, vrs: &[ValueReference], values: &[i32]) -> Status {
        self.set_values("fmi2SetInteger", vrs, |k, v, p, _, _| match v.access {
            Access::Integer(_, set) if values[k] >= 0 => set(p, values[k]).map_err(|e| format!("{}: {e}", v.name)),
            Access::Integer(..) => Err(format!("{} must be >= 0, got {}", v.name, values[k])),
            _ => Err(format!("{} is not an Integer", v.name)),
        })
    }

    /// fmi2SetBoolean.
    pub fn set_boolean(&mut self, vrs: &[ValueReference], values: &[bool]) -> Status {
        self.set_values("fmi2SetBoolean", vrs, |k, v, p, _, _| match v.access {
            Access::Boolean(_, set) => {
                set(p, values[k]);
                Ok(())
            }
            _ => Err(format!("{} is not a Boolean", v.name)),
        })
    }

    /// fmi2DoStep: advances exactly to t + h.
    pub fn do_step(&mut self, t: f64, h: f64) -> Status {
        if !h.is_finite() || h <= 0.0 {
            return self.error(&format!("fmi2DoStep: the communication step must be positive and finite, got {h}"));
        }
        let stop = self.stop_time;
        let sim = match self.ensure_sim() {
            Ok(s) => s,
            Err(e) => return self.error(&format!("fmi2DoStep: {e}")),
        };
        let now = sim.time();
        if !t.is_finite() || (t - now).abs() > 1e-9 * now.abs().max(1.0) {
            return self.error(&format!("fmi2DoStep: currentCommunicationPoint {t} does not match the FMU's time {now}"));
        }
        if let Some(stop) = stop
            && t + h > stop + 1e-9 * stop.abs().max(1.0)
        {
            return self.error(&format!("fmi2DoStep: t + h = {} is past the stop time {stop}", t + h));
        }
        let result = sim.advance_to(t + h);
        self.stale_outputs();
        match result {
            Ok(()) => {
                self.last_successful_time = t + h;
                self.record_frame();
                self.tether_warnings(t + h)
            }
            Err(e @ (SimError::Diverged { .. } | SimError::Unphysical { .. })) => {
                self.last_successful_time = e.last_good_s().unwrap_or(now);
                self.state = State::StepFailed;
                let msg = format!("fmi2DoStep: {e}");
                // A failed step is logged like an error: on by default.
                self.log(Status::Discard, Category::Error, &msg);
                Status::Discard
            }
            Err(e) => self.error(&format!("fmi2DoStep: {e}")),
        }
    }

    /// fmi2GetRealStatus(fmi2LastSuccessfulTime).
    pub fn last_successful_time(&self) -> f64 {
        self.last_successful_time
    }

    /// fmi2GetFMUstate: a snapshot of everything that changes.
    pub fn snapshot(&self) -> FmuState {
        FmuState {
            model: self.variant.model_identifier(),
            guid: self.variant.guid().into(),
            format: STATE_FORMAT,
            crate_version: env!("CARGO_PKG_VERSION").into(),
            params: self.params.clone(),
            payout_m: self.payout_m.clone(),
            payout_rate_m_s: self.payout_rate_m_s.clone(),
            payout_t_s: self.payout_t_s,
            pointing: self.pointing,
            phase: match self.state {
                State::Instantiated => Phase::Instantiated,
                State::InitializationMode => Phase::Initialization,
                _ => Phase::Stepping,
            },
            sim: self.sim.as_ref().map(|s| s.state().clone()),
        }
    }

    /// fmi2SetFMUstate: restores a snapshot (checked first; untouched on error).
    pub fn restore(&mut self, s: &FmuState) -> Result<(), String> {
        s.check_origin(self.variant)?;
        if s.payout_rate_m_s.len() != s.payout_m.len() || !s.payout_t_s.is_finite() || s.payout_m.iter().any(|u| !u.is_finite()) {
            return Err("the FMU state's payout inputs are malformed".into());
        }
        for (j, &r) in s.payout_rate_m_s.iter().enumerate() {
            check_payout_rate(j, r)?;
        }
        s.params.validate().map_err(|e| e.to_string())?;
        let (p, geo) = (&s.pointing, &s.params.geometry);
        pointing::check_zenith(p.zenith_deg, geo.hemisphere_radius_m, geo.winch_radius_m)?;
        pointing::check_azimuth(p.azimuth_deg)?;
        pointing::check_rate("pointing.zenith", p.zenith_rate_deg_s)?;
        pointing::check_rate("pointing.azimuth", p.azimuth_rate_deg_s)?;
        if !p.t_s.is_finite() {
            return Err("the FMU state's pointing inputs are malformed".into());
        }
        match (&mut self.sim, &s.sim) {
            // Same structure: restore in place (Simulator::restore checks before it writes).
            (Some(cur), Some(st)) if cur.same_structure(&s.params) => cur.restore(st)?,
            (_, Some(st)) => {
                let mut fresh = Simulator::new(s.params.clone())?;
                fresh.restore(st)?;
                self.sim = Some(fresh);
            }
            (_, None) => self.sim = None,
        }
        self.params = s.params.clone();
        self.payout_m.clone_from(&s.payout_m);
        self.payout_rate_m_s.clone_from(&s.payout_rate_m_s);
        self.payout_t_s = s.payout_t_s;
        self.pointing = s.pointing;
        self.stale_outputs();
        if let Some(sim) = &self.sim {
            self.last_successful_time = sim.time();
        }
        self.state = match s.phase {
            Phase::Instantiated => State::Instantiated,
            Phase::Initialization => State::InitializationMode,
            Phase::Stepping => State::StepComplete,
        };
        Ok(())
    }
}
