//! One FMU instance: the FMI state machine, logging through the importer's
//! callback, and the bridge from value references to the simulator. Nothing
//! here is global; every instance owns all it uses.

use super::types::*;
use super::MODEL_IDENTIFIER;
use super::variables::{self, Access, Causality, Variability, Variable};
use crate::params::Params;
use crate::sim::{Outputs, SimError, SimState, Simulator};
use serde::{Deserialize, Serialize};
use std::ffi::CString;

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

/// Log categories, in the order of the modelDescription.
pub const CATEGORIES: [(&str, &str); 4] = [
    ("logStatusError", "Calls that fail: fmi2Discard (a diverged step), fmi2Error, fmi2Fatal; on by default"),
    ("logStatusWarning", "Calls that return fmi2Warning"),
    ("logEvents", "Life-cycle events: instantiation, initialisation, reset, state changes"),
    ("logAll", "Every call"),
];

/// Category indices.
#[derive(Debug, Clone, Copy)]
pub enum Category {
    /// logStatusError.
    Error = 0,
    /// logStatusWarning.
    Warning = 1,
    /// logEvents.
    Events = 2,
    /// logAll.
    All = 3,
}

/// Version of the serialised FMU-state format (3: the gust pieces keep the
/// finest group's previous piece; 4: the free nodes are numbered along the
/// leash first, and the state holds all x, then all y, ... of the nodes).
pub const STATE_FORMAT: u32 = 4;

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
    /// Inputs.
    pub payout_m: [f64; variables::WINCHES],
    /// Life-cycle phase.
    pub phase: Phase,
    /// The simulator's dynamic state, if one was built.
    pub sim: Option<SimState>,
}

impl FmuState {
    /// Checks that the state was written by this model, variable list, format
    /// and crate version.
    pub fn check_origin(&self) -> Result<(), String> {
        let version = env!("CARGO_PKG_VERSION");
        if self.model != MODEL_IDENTIFIER || self.guid != variables::guid() || self.format != STATE_FORMAT || self.crate_version != version {
            return Err(format!(
                "the FMU state belongs to another model or version (model {}, GUID {}, format {}, version {}; \
                 this is {MODEL_IDENTIFIER}, GUID {}, format {STATE_FORMAT}, version {version})",
                self.model,
                self.guid,
                self.format,
                self.crate_version,
                variables::guid()
            ));
        }
        Ok(())
    }
}

/// One instance of the FMU.
pub struct Instance {
    /// Instance name given by the importer.
    pub name: String,
    name_c: CString,
    /// Resource location URI given by the importer.
    pub resource_location: String,
    callbacks: Fmi2CallbackFunctions,
    categories: [bool; 4],
    /// Current state of the state machine.
    pub state: State,
    params: Params,
    payout_m: [f64; variables::WINCHES],
    sim: Option<Simulator>,
    outputs: Option<Outputs>,
    start_time: f64,
    stop_time: Option<f64>,
    last_successful_time: f64,
}

fn sanitize(msg: &str) -> CString {
    // The logger's message is a printf format: never pass a raw '%'.
    let clean: String = msg.replace('%', " percent").chars().filter(|&c| c != '\0').collect();
    CString::new(clean).unwrap_or_default()
}

impl Instance {
    /// A fresh instance in state Instantiated.
    pub fn new(name: &str, resource_location: &str, callbacks: Fmi2CallbackFunctions, logging_on: bool) -> Self {
        Self {
            name: name.to_string(),
            name_c: sanitize(name),
            resource_location: resource_location.to_string(),
            callbacks,
            categories: if logging_on { [true; 4] } else { [true, false, false, false] },
            state: State::Instantiated,
            params: Params::default(),
            payout_m: [0.0; variables::WINCHES],
            sim: None,
            outputs: None,
            start_time: 0.0,
            stop_time: None,
            last_successful_time: 0.0,
        }
    }

    /// Sends `msg` to the importer's logger if `category` is enabled.
    pub fn log(&self, status: Fmi2Status, category: Category, msg: &str) {
        if !self.categories[category as usize] {
            return;
        }
        if let Some(logger) = self.callbacks.logger {
            let cat = sanitize(CATEGORIES[category as usize].0);
            let m = sanitize(msg);
            // SAFETY: the importer's logger, called with valid NUL-terminated strings.
            unsafe { logger(self.callbacks.component_environment, self.name_c.as_ptr(), status, cat.as_ptr(), m.as_ptr()) };
        }
    }

    /// Logs an error and returns fmi2Error (the caller's guard moves the
    /// instance to the Error state).
    pub fn error(&mut self, msg: &str) -> Fmi2Status {
        self.log(Fmi2Status::Error, Category::Error, msg);
        Fmi2Status::Error
    }

    /// Logs a warning and returns fmi2Discard: the request cannot be met, the
    /// instance is unaffected (e.g. a status query it cannot answer).
    pub fn discard(&mut self, msg: &str) -> Fmi2Status {
        self.log(Fmi2Status::Discard, Category::Warning, msg);
        Fmi2Status::Discard
    }

    /// Checks that `function` may be called now; logs and errors otherwise.
    pub fn allowed(&mut self, function: &str, mask: Mask) -> bool {
        if mask & self.state as Mask != 0 {
            self.log(Fmi2Status::Ok, Category::All, function);
            true
        } else {
            let msg = format!("{function}: illegal call sequence (state {:?})", self.state);
            self.log(Fmi2Status::Error, Category::Error, &msg);
            false
        }
    }

    /// Turns logging categories on or off (fmi2SetDebugLogging). An unknown
    /// category is skipped with a warning: logging is no reason to stop a run.
    pub fn set_debug_logging(&mut self, on: bool, names: &[String]) -> Fmi2Status {
        if names.is_empty() {
            self.categories = [on; 4];
            return Fmi2Status::Ok;
        }
        let mut status = Fmi2Status::Ok;
        for n in names {
            match CATEGORIES.iter().position(|(c, _)| c == n) {
                Some(i) => self.categories[i] = on,
                None => {
                    self.log(Fmi2Status::Warning, Category::Warning, &format!("fmi2SetDebugLogging: unknown log category '{n}' ignored"));
                    status = Fmi2Status::Warning;
                }
            }
        }
        status
    }

    /// fmi2SetupExperiment.
    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Fmi2Status {
        // An infinite stop time means no stop time (open-ended runs).
        let stop = stop.filter(|s| *s != f64::INFINITY);
        if !start.is_finite() || stop.is_some_and(|s| !s.is_finite() || s < start) {
            return self.error(&format!("fmi2SetupExperiment: bad time interval [{start}, {stop:?}]"));
        }
        self.start_time = start;
        self.stop_time = stop;
        self.last_successful_time = start;
        Fmi2Status::Ok
    }

    /// The simulator, once built: the overhead benchmark times the FMI calls
    /// against it on the same memory (a second simulator stepped beside the
    /// instance differed in speed by more than the layer costs).
    /// The cached outputs are dropped: the caller may advance it.
    pub fn simulator_mut(&mut self) -> Option<&mut Simulator> {
        self.outputs = None;
        self.sim.as_mut()
    }

    /// Builds the simulator if there is none or a structural (fixed) parameter
    /// changed, then pushes the tunables and inputs in force into it.
    fn ensure_sim(&mut self) -> Result<&mut Simulator, String> {
        if self.sim.as_ref().is_none_or(|s| !s.same_structure(&self.params)) {
            let mut sim = Simulator::new(self.params.clone()).map_err(|e| format!("cannot build the model: {e}"))?;
            sim.start_at(self.start_time);
            self.sim = Some(sim);
            self.outputs = None;
        }
        let sim = self.sim.as_mut().expect("built above");
        sim.set_wind(self.params.wind.clone())?;
        sim.set_controller(self.params.controller.clone())?;
        for (j, &p) in self.payout_m.iter().enumerate() {
            sim.set_payout(j, p)?;
        }
        Ok(sim)
    }

    /// fmi2EnterInitializationMode.
    pub fn enter_initialization(&mut self) -> Fmi2Status {
        self.state = State::InitializationMode;
        self.log(Fmi2Status::Ok, Category::Events, "entered initialization mode");
        Fmi2Status::Ok
    }

    /// fmi2ExitInitializationMode: solves the equilibrium.
    pub fn exit_initialization(&mut self) -> Fmi2Status {
        match self.ensure_sim() {
            Ok(_) => {
                self.state = State::StepComplete;
                self.log(Fmi2Status::Ok, Category::Events, "left initialization mode: equilibrium found");
                Fmi2Status::Ok
            }
            Err(e) => self.error(&format!("fmi2ExitInitializationMode: {e}")),
        }
    }

    /// fmi2Terminate.
    pub fn terminate(&mut self) -> Fmi2Status {
        self.state = State::Terminated;
        Fmi2Status::Ok
    }

    /// fmi2Reset: back to the state right after fmi2Instantiate.
    pub fn reset(&mut self) -> Fmi2Status {
        self.params = Params::default();
        self.payout_m = [0.0; variables::WINCHES];
        self.sim = None;
        self.outputs = None;
        self.start_time = 0.0;
        self.stop_time = None;
        self.last_successful_time = 0.0;
        self.state = State::Instantiated;
        self.log(Fmi2Status::Ok, Category::Events, "reset");
        Fmi2Status::Ok
    }

    fn variable(&mut self, function: &str, vr: Fmi2ValueReference) -> Result<Variable, Fmi2Status> {
        match variables::table().get(vr as usize) {
            Some(v) => Ok(*v),
            None => Err(self.error(&format!("{function}: unknown value reference {vr}"))),
        }
    }

    /// The outputs at the current state, computed once per state; the forces
    /// only once an output that needs them is read.
    fn current_outputs(&mut self, forces: bool) -> Result<&Outputs, String> {
        if self.outputs.as_ref().is_none_or(|o| forces && !o.has_forces) {
            let o = self.ensure_sim()?.outputs_with(forces);
            self.outputs = Some(o);
        }
        Ok(self.outputs.as_ref().expect("computed above"))
    }

    /// fmi2GetReal.
    pub fn get_real(&mut self, vrs: &[Fmi2ValueReference], out: &mut [f64]) -> Fmi2Status {
        // Whether this call reads a force output: then the outputs are made
        // once, with the forces, whatever the order of the references.
        let forces = vrs.iter().any(|&vr| matches!(variables::table().get(vr as usize).map(|v| v.access), Some(Access::Output(_, true))));
        for (k, &vr) in vrs.iter().enumerate() {
            let v = match self.variable("fmi2GetReal", vr) {
                Ok(v) => v,
                Err(s) => return s,
            };
            out[k] = match v.access {
                Access::Real(get, _) => get(&self.params),
                Access::Payout(j) => self.payout_m[j],
                Access::Output(f, _) => match self.current_outputs(forces) {
                    Ok(o) => f(o),
                    Err(e) => return self.error(&format!("fmi2GetReal: {e}")),
                },
                _ => return self.error(&format!("fmi2GetReal: {} is not a Real", v.name)),
            };
        }
        Fmi2Status::Ok
    }

    /// Reads parameters of one non-Real type: `pick` returns the value if the
    /// variable is of that type (`what` names it in the error otherwise).
    fn get_params<T>(&mut self, function: &str, what: &str, vrs: &[Fmi2ValueReference], out: &mut [T], pick: impl Fn(&Access, &Params) -> Option<T>) -> Fmi2Status {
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
        Fmi2Status::Ok
    }

    /// fmi2GetInteger.
    pub fn get_integer(&mut self, vrs: &[Fmi2ValueReference], out: &mut [i32]) -> Fmi2Status {
        self.get_params("fmi2GetInteger", "an Integer", vrs, out, |a, p| if let Access::Integer(get, _) = a { Some(get(p)) } else { None })
    }

    /// fmi2GetBoolean.
    pub fn get_boolean(&mut self, vrs: &[Fmi2ValueReference], out: &mut [bool]) -> Fmi2Status {
        self.get_params("fmi2GetBoolean", "a Boolean", vrs, out, |a, p| if let Access::Boolean(get, _) = a { Some(get(p)) } else { None })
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
    fn set_values(&mut self, function: &str, vrs: &[Fmi2ValueReference], mut apply: impl FnMut(usize, &Variable, &mut Params, &mut [f64; variables::WINCHES]) -> Result<(), String>) -> Fmi2Status {
        let mut params = self.params.clone();
        let mut payout = self.payout_m;
        for (k, &vr) in vrs.iter().enumerate() {
            let v = match self.variable(function, vr) {
                Ok(v) => v,
                Err(s) => return s,
            };
            if let Err(e) = self.settable(&v).and_then(|_| apply(k, &v, &mut params, &mut payout)) {
                return self.error(&format!("{function}: {e}; nothing was changed"));
            }
        }
        if let Err(e) = params.validate() {
            // `e` names the internal field (geometry.leash_length_m); the importer
            // knows the FMI names it set (leash.length): give both.
            let names: Vec<&str> = vrs.iter().filter_map(|&vr| variables::table().get(vr as usize)).map(|v| v.name).collect();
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
        self.outputs = None;
        if self.state == State::StepComplete {
            // Tunables and inputs go straight into the running simulation.
            if let Err(e) = self.ensure_sim() {
                return self.error(&format!("{function}: {e}"));
            }
        }
        Fmi2Status::Ok
    }

    /// fmi2SetReal.
    pub fn set_real(&mut self, vrs: &[Fmi2ValueReference], values: &[f64]) -> Fmi2Status {
        self.set_values("fmi2SetReal", vrs, |k, v, p, payout| {
            let x = values[k];
            if !x.is_finite() {
                return Err(format!("{} must be finite, got {x}", v.name));
            }
            match v.access {
                Access::Real(_, set) => set(p, x),
                Access::Payout(j) => payout[j] = x,
                _ => return Err(format!("{} is not a Real", v.name)),
            }
            Ok(())
        })
    }

    /// fmi2SetInteger.
    pub fn set_integer(&mut self, vrs: &[Fmi2ValueReference], values: &[i32]) -> Fmi2Status {
        self.set_values("fmi2SetInteger", vrs, |k, v, p, _| match v.access {
            Access::Integer(_, set) if values[k] >= 0 => {
                set(p, values[k]);
                Ok(())
            }
            Access::Integer(..) => Err(format!("{} must be >= 0, got {}", v.name, values[k])),
            _ => Err(format!("{} is not an Integer", v.name)),
        })
    }

    /// fmi2SetBoolean.
    pub fn set_boolean(&mut self, vrs: &[Fmi2ValueReference], values: &[bool]) -> Fmi2Status {
        self.set_values("fmi2SetBoolean", vrs, |k, v, p, _| match v.access {
            Access::Boolean(_, set) => {
                set(p, values[k]);
                Ok(())
            }
            _ => Err(format!("{} is not a Boolean", v.name)),
        })
    }

    /// fmi2DoStep: advances exactly to t + h.
    pub fn do_step(&mut self, t: f64, h: f64) -> Fmi2Status {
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
        self.outputs = None;
        match result {
            Ok(()) => {
                self.last_successful_time = t + h;
                Fmi2Status::Ok
            }
            Err(SimError::Diverged { last_good_s }) => {
                self.last_successful_time = last_good_s;
                self.state = State::StepFailed;
                let msg = format!("fmi2DoStep: {}", SimError::Diverged { last_good_s });
                // A failed step is logged like an error: on by default.
                self.log(Fmi2Status::Discard, Category::Error, &msg);
                Fmi2Status::Discard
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
            model: MODEL_IDENTIFIER.into(),
            guid: variables::guid().into(),
            format: STATE_FORMAT,
            crate_version: env!("CARGO_PKG_VERSION").into(),
            params: self.params.clone(),
            payout_m: self.payout_m,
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
        s.check_origin()?;
        s.params.validate().map_err(|e| e.to_string())?;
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
        self.payout_m = s.payout_m;
        self.outputs = None;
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
