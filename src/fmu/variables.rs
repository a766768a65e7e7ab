//! The one table of FMI variables, for any number of tethers: the rows per
//! winch are generated from it. The modelDescription.xml, the GUID, the
//! documentation and the get/set dispatch are all derived from it; start
//! values are read from `Params::default()`, so they always equal the FMU's
//! defaults.

use crate::params::{ControllerType, Method, Params, limits};
use crate::sim::Outputs;
use std::sync::OnceLock;

/// FMI base type of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarType {
    /// fmi2Real.
    Real,
    /// fmi2Integer.
    Integer,
    /// fmi2Boolean.
    Boolean,
    /// fmi2String.
    String,
}

/// FMI causality.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    /// Set by the importer before initialisation.
    Parameter,
    /// Set by the importer between steps.
    Input,
    /// Computed by the FMU.
    Output,
}

/// FMI variability.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    /// Fixed after initialisation.
    Fixed,
    /// May change between steps.
    Tunable,
    /// Changes only at communication points (an output).
    Discrete,
    /// Changes continuously in time.
    Continuous,
}

/// How the FMU reads and writes a variable.
#[derive(Clone, Copy)]
pub enum Access {
    /// A real parameter of `Params`.
    Real(fn(&Params) -> f64, fn(&mut Params, f64)),
    /// An integer parameter of `Params` (its setter may refuse a value).
    Integer(fn(&Params) -> i32, fn(&mut Params, i32) -> Result<(), String>),
    /// A boolean parameter of `Params`.
    Boolean(fn(&Params) -> bool, fn(&mut Params, bool)),
    /// The payout input of winch `j` (0-based).
    Payout(usize),
    /// A pointing input: 0 the desired zenith, 1 the desired azimuth [deg].
    Pointing(usize),
    /// An output of winch `j` (0-based).
    Winch(WinchOutput, usize),
    /// The recording's file (a String parameter the instance holds).
    RecordFile,
    /// An output computed from the simulator's outputs; `true` when it needs
    /// the forces (see [`Outputs::has_forces`]); the time derivatives it
    /// provides (fmi2GetRealOutputDerivatives).
    Output(fn(&Outputs) -> f64, bool, Derivatives),
}

/// The time derivatives an output provides: element k is the (k + 1)-th, from
/// outputs with the forces (none: not provided).
pub type Derivatives = &'static [fn(&Outputs) -> f64];

/// The highest output derivative order any output provides
/// (`maxOutputDerivativeOrder`): the payload position's acceleration.
pub const MAX_OUTPUT_DERIVATIVE_ORDER: usize = 2;

/// The outputs each winch has.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WinchOutput {
    /// Tension at the winch end [N] (needs the forces).
    Tension,
    /// Unstretched length [m].
    Length,
    /// Distance from the winch to the payload [m].
    Distance,
    /// Lowest tension anywhere in the tether over the last step [N] (0: slack).
    MinTension,
    /// Highest tension anywhere in the tether over the last step [N].
    MaxTension,
    /// Largest line speed over the last step [m/s].
    PeakSpeed,
    /// Largest power at the drum over the last step [kW].
    PeakPower,
    /// Feed-forward length (inverse statics at the desired point) [m].
    FeedForward,
    /// Elements in the tether now (`tether.remesh` changes it).
    Elements,
}

/// An input of the FMU.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Input {
    /// Winch `j`'s payout.
    Payout(usize),
    /// Pointing input `k` (0 zenith, 1 azimuth).
    Pointing(usize),
}

/// Both pointing inputs.
const POINTING: [Input; 2] = [Input::Pointing(0), Input::Pointing(1)];

impl WinchOutput {
    /// Its value for winch `j` in `o`.
    pub fn value(self, o: &Outputs, j: usize) -> f64 {
        match self {
            WinchOutput::Tension => o.winch_tension_n[j],
            WinchOutput::Length => o.tether_length_m[j],
            WinchOutput::Distance => o.winch_distance_m[j],
            WinchOutput::MinTension => o.tether_min_tension_n[j],
            WinchOutput::MaxTension => o.tether_max_tension_n[j],
            WinchOutput::PeakSpeed => o.winch_peak_speed_m_s[j],
            WinchOutput::PeakPower => o.winch_peak_power_kw[j],
            WinchOutput::FeedForward => o.feed_forward_length_m[j],
            WinchOutput::Elements => o.tether_elements[j] as f64,
        }
    }
}

/// One row of the table.
#[derive(Clone, Copy)]
pub struct Variable {
    /// Structured name, e.g. `payload.x`.
    pub name: &'static str,
    /// Causality.
    pub causality: Causality,
    /// Variability.
    pub variability: Variability,
    /// Unit name (one of [`UNITS`]), if any.
    pub unit: Option<&'static str>,
    /// One-line description.
    pub description: &'static str,
    /// Get/set dispatch.
    pub access: Access,
    /// Inclusive bounds the FMU enforces, declared as min/max in the XML.
    pub range: (Option<f64>, Option<f64>),
}

impl Variable {
    /// Its value in `o` when it is an output.
    pub fn output_value(&self, o: &Outputs) -> Option<f64> {
        match self.access {
            Access::Output(f, ..) => Some(f(o)),
            Access::Winch(kind, j) => Some(kind.value(o, j)),
            _ => None,
        }
    }

    /// Its `order`-th time derivative in `o` (outputs with the forces), or
    /// why it has none.
    pub fn output_derivative(&self, o: &Outputs, order: i32) -> Result<f64, String> {
        let k = usize::try_from(order).unwrap_or(0);
        match self.access {
            Access::Output(_, _, d) if (1..=d.len()).contains(&k) => Ok(d[k - 1](o)),
            Access::Winch(WinchOutput::Distance, j) if k == 1 => Ok(o.winch_distance_rate_m_s[j]),
            Access::Output(..) | Access::Winch(..) => Err(format!(
                "{} has no derivative of order {order} (provided: the payload position's first and second, \
                 the payload velocity's and the winch distances' first)",
                self.name
            )),
            _ => Err(format!("{} is not an output", self.name)),
        }
    }

    /// The inputs this output depends on directly (without a step): a
    /// winch's unstretched length and its tension at the winch end follow its
    /// payout and, through the PID's L_d, the pointing at once; the errors and
    /// the desired point follow the pointing; positions, velocities,
    /// distances, the feed-forward lengths (which ramp from their value now)
    /// and the leash tension are of the state alone.
    pub fn direct_inputs(&self) -> Vec<Input> {
        match self.access {
            Access::Winch(WinchOutput::Tension | WinchOutput::Length, j) => vec![Input::Payout(j), POINTING[0], POINTING[1]],
            // p_d's height is R cos(zenith): of the zenith alone.
            Access::Output(..) if self.name == "desired.z" => vec![POINTING[0]],
            Access::Output(..) if self.name.starts_with("error.") || self.name.starts_with("desired.") => POINTING.to_vec(),
            _ => Vec::new(),
        }
    }

    /// Whether reading it needs the forces (see [`Outputs::has_forces`]).
    pub fn needs_forces(&self) -> bool {
        matches!(self.access, Access::Output(_, true, _) | Access::Winch(WinchOutput::Tension, _))
    }

    /// The same variable with the declared bounds of a physical range.
    pub const fn within(self, (lo, hi): limits::Range) -> Self {
        self.range(Some(lo), Some(hi))
    }

    /// The same variable with declared inclusive bounds.
    pub const fn range(mut self, min: Option<f64>, max: Option<f64>) -> Self {
        self.range = (min, max);
        self
    }

    /// FMI base type.
    pub fn var_type(&self) -> VarType {
        match self.access {
            Access::Integer(..) => VarType::Integer,
            Access::Boolean(..) => VarType::Boolean,
            Access::RecordFile => VarType::String,
            _ => VarType::Real,
        }
    }

    /// Start value as XML text, read from the defaults; `None` for outputs.
    pub fn start_text(&self) -> Option<String> {
        let d = Params::default();
        match self.access {
            Access::Real(get, _) => Some(fmt_real(get(&d))),
            Access::Integer(get, _) => Some(get(&d).to_string()),
            Access::Boolean(get, _) => Some(get(&d).to_string()),
            Access::Payout(_) => Some("0".into()),
            Access::Pointing(0) => Some(fmt_real(d.geometry.zenith_deg)),
            Access::Pointing(_) => Some(fmt_real(d.geometry.azimuth_deg)),
            Access::RecordFile => Some(String::new()),
            Access::Output(..) | Access::Winch(..) => None,
        }
    }
}

/// Shortest text that reads back to the same f64.
pub fn fmt_real(v: f64) -> String {
    format!("{v:?}")
}

/// Units used by the table: (name, SI base-unit exponents kg, m, s, rad, factor).
pub const UNITS: &[(&str, [i32; 4], f64)] = &[
    ("m", [0, 1, 0, 0], 1.0),
    ("s", [0, 0, 1, 0], 1.0),
    ("N", [1, 1, -2, 0], 1.0),
    ("kg", [1, 0, 0, 0], 1.0),
    ("deg", [0, 0, 0, 1], std::f64::consts::PI / 180.0),
    ("m/s", [0, 1, -1, 0], 1.0),
    ("m/s2", [0, 1, -2, 0], 1.0),
    ("1/s", [0, 0, -1, 0], 1.0),
    ("1/s2", [0, 0, -2, 0], 1.0),
    ("kW", [1, 2, -3, 0], 1000.0),
    ("Pa", [1, -1, -2, 0], 1.0),
    ("Pa.s", [1, -1, -1, 0], 1.0),
    ("kg/m3", [1, -3, 0, 0], 1.0),
];

/// One FMU per number of tethers: its table, GUID and model identifier.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Variant {
    tethers: usize,
}

/// Fewest and most tethers an FMU may have (as `geometry.tethers`).
pub const TETHERS: std::ops::RangeInclusive<usize> = 3..=64;

impl Variant {
    /// The paper's three tethers: `TetheredAerostat`.
    pub const PAPER: Variant = Variant { tethers: 3 };

    /// The FMU of `tethers` tethers.
    pub fn new(tethers: usize) -> Result<Self, String> {
        if TETHERS.contains(&tethers) { Ok(Self { tethers }) } else { Err(format!("an FMU has {} to {} tethers, not {tethers}", TETHERS.start(), TETHERS.end())) }
    }

    /// Its number of tethers.
    pub fn tethers(self) -> usize {
        self.tethers
    }

    /// Its model identifier (the `.so`'s name): `TetheredAerostat` for three
    /// tethers, `TetheredAerostatN` for N.
    pub fn model_identifier(self) -> String {
        if self == Self::PAPER { "TetheredAerostat".into() } else { format!("TetheredAerostat{}", self.tethers) }
    }

    /// Its variables, in value-reference order (the value reference is the index).
    pub fn table(self) -> &'static [Variable] {
        static TABLES: [OnceLock<Vec<Variable>>; 65] = [const { OnceLock::new() }; 65];
        TABLES[self.tethers].get_or_init(|| build_table(self.tethers))
    }

    /// The GUID of its variable list: [`guid_of`] the [`canonical`](Self::canonical) text.
    pub fn guid(self) -> &'static str {
        static GUIDS: [OnceLock<String>; 65] = [const { OnceLock::new() }; 65];
        GUIDS[self.tethers].get_or_init(|| guid_of(&self.canonical()))
    }

    /// Value reference of winch `j`'s payout input.
    pub fn input_vr(self, j: usize) -> usize {
        self.vr_of(Input::Payout(j))
    }

    /// Value reference of `input`.
    pub fn vr_of(self, input: Input) -> usize {
        self.table()
            .iter()
            .position(|v| match (v.access, input) {
                (Access::Payout(k), Input::Payout(j)) | (Access::Pointing(k), Input::Pointing(j)) => k == j,
                _ => false,
            })
            .expect("every input has a row")
    }

    /// The variant whose GUID is `guid`.
    pub fn from_guid(guid: &str) -> Option<Variant> {
        TETHERS.map(|n| Variant { tethers: n }).find(|v| v.guid() == guid)
    }

    /// Canonical text of the table: what the GUID is a hash of.
    pub fn canonical(self) -> String {
        let mut s = String::from("TetheredAerostat/fmi2/");
        for (vr, v) in self.table().iter().enumerate() {
            s += &format!("{vr}|{}|{:?}|{:?}|{:?}|{:?}|{:?};", v.name, v.var_type(), v.causality, v.variability, v.unit, v.start_text());
        }
        s
    }
}

/// FMI code of a scheme in `solver.method`: 0 = RK4, 1 = ROS2, 2 = RK4(3), 3 = BS3(2).
pub fn method_code(m: Method) -> i32 {
    match m {
        Method::Rk4 => 0,
        Method::Ros2 => 1,
        Method::Rk43 => 2,
        Method::Bs32 => 3,
    }
}

/// The scheme of FMI code `code`.
pub fn method_from_code(code: i32) -> Result<Method, String> {
    Method::ALL.into_iter().find(|&m| method_code(m) == code).ok_or_else(|| format!("unknown scheme {code} (0 = RK4, 1 = ROS2, 2 = RK4(3), 3 = BS3(2))"))
}

/// FMI code of a controller type (`controller.type`).
pub fn controller_type_code(k: ControllerType) -> i32 {
    match k {
        ControllerType::Pid => 0,
        ControllerType::ScheduledPid => 1,
        ControllerType::Lqr => 2,
    }
}

/// The controller type of FMI code `code`.
pub fn controller_type_from_code(code: i32) -> Result<ControllerType, String> {
    ControllerType::ALL.into_iter().find(|&k| controller_type_code(k) == code).ok_or_else(|| format!("unknown controller type {code} (0 = PID, 1 = gain-scheduled PID, 2 = LQR)"))
}

/// A name or description made once per table (the tables live for the
/// process, one per number of tethers asked for).
fn leak(s: String) -> &'static str {
    Box::leak(s.into_boxed_str())
}

macro_rules! real_param {
    ($name:expr, $var:ident, $unit:expr, $desc:expr, $($field:ident).+) => {
        Variable {
            name: $name,
            causality: Causality::Parameter,
            variability: Variability::$var,
            unit: $unit,
            description: $desc,
            access: Access::Real(|p| p.$($field).+, |p, v| p.$($field).+ = v),
            range: (None, None),
        }
    };
}

macro_rules! bool_param {
    ($name:expr, $var:ident, $desc:expr, $($field:ident).+) => {
        Variable {
            name: $name,
            causality: Causality::Parameter,
            variability: Variability::$var,
            unit: None,
            description: $desc,
            access: Access::Boolean(|p| p.$($field).+, |p, v| p.$($field).+ = v),
            range: (None, None),
        }
    };
}

/// A fixed element count (a `usize` of `Params`) within `(min, max)`.
macro_rules! count_param {
    ($name:expr, $desc:expr, $($field:ident).+, $limits:expr) => {
        Variable {
            name: $name,
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            unit: None,
            description: $desc,
            access: Access::Integer(|p| p.$($field).+ as i32, |p, v| {
                p.$($field).+ = v as usize;
                Ok(())
            }),
            range: (Some($limits.0 as f64), Some($limits.1 as f64)),
        }
    };
}

/// An output of the state alone (`output!`) or of the forces too (`output!(forces ...)`).
/// `; d1, d2` after the value lists the time derivatives it provides.
macro_rules! output {
    (forces $name:expr, $unit:expr, $desc:expr, $f:expr) => {
        output!(@ $name, $unit, $desc, $f, true, &[])
    };
    ($name:expr, $unit:expr, $desc:expr, $f:expr $(; $($d:expr),+)?) => {
        output!(@ $name, $unit, $desc, $f, false, &[$($($d),+)?])
    };
    (@ $name:expr, $unit:expr, $desc:expr, $f:expr, $forces:expr, $derivatives:expr) => {
        Variable {
            name: $name,
            causality: Causality::Output,
            variability: Variability::Continuous,
            unit: Some($unit),
            description: $desc,
            access: Access::Output($f, $forces, $derivatives),
            range: (None, None),
        }
    };
}

fn input(j: usize) -> Variable {
    Variable {
        name: leak(format!("winch{}.payout", j + 1)),
        causality: Causality::Input,
        variability: Variability::Continuous,
        unit: Some("m"),
        description: "Unstretched tether length paid out by the winch since the initial equilibrium (positive lengthens)",
        access: Access::Payout(j),
        range: (None, None),
    }
}

fn winch_output(kind: WinchOutput, j: usize) -> Variable {
    let (n, w) = (j + 1, format!("winch{}", j + 1));
    let (name, unit, description) = match kind {
        WinchOutput::Tension => (format!("{w}.tension"), "N", format!("Tether {n} tension at the winch end{}", if j == 0 { " (the load on the winch)" } else { "" })),
        WinchOutput::Length => (format!("{w}.length"), "m", format!("Tether {n} current unstretched length")),
        WinchOutput::Distance => (format!("{w}.distance"), "m", format!("Distance from winch {n} to the payload")),
        WinchOutput::MinTension => (format!("{w}.min_tension"), "N", format!("Lowest tension anywhere in tether {n} over the last step (0: slack), at every evaluation of the integrator")),
        WinchOutput::MaxTension => (format!("{w}.max_tension"), "N", format!("Highest tension anywhere in tether {n} over the last step, at every evaluation of the integrator (compare tether.breaking_load)")),
        WinchOutput::PeakSpeed => (format!("{w}.peak_speed"), "m/s", format!("Largest line speed of winch {n} over the last step (compare winch.max_speed)")),
        WinchOutput::PeakPower => (format!("{w}.peak_power"), "kW", format!("Largest power of winch {n} at the drum, tension times line speed, over the last step (compare winch.max_power)")),
        WinchOutput::FeedForward => (
            format!("{w}.feed_forward"),
            "m",
            format!("Tether {n} feed-forward length: the still-air equilibrium length at the desired point (inverse statics; the initial length with controller.feed_forward off)"),
        ),
        WinchOutput::Elements => (format!("{w}.elements"), "", format!("Elements in tether {n} now (tether.remesh adds and removes them at the winch; else tether.elements)")),
    };
    let (variability, unit) = if kind == WinchOutput::Elements { (Variability::Discrete, None) } else { (Variability::Continuous, Some(unit)) };
    Variable { name: leak(name), causality: Causality::Output, variability, unit, description: leak(description), access: Access::Winch(kind, j), range: (None, None) }
}

fn build_table(tethers: usize) -> Vec<Variable> {
    let mut v: Vec<Variable> = (0..tethers).map(input).collect();
    v.extend([
        output!("payload.x", "m", "Payload (receiver) position, X (toward winch 1)", |o| o.payload_m.x; |o| o.payload_velocity_m_s.x, |o| o.payload_acceleration_m_s2.x),
        output!("payload.y", "m", "Payload position, Y", |o| o.payload_m.y; |o| o.payload_velocity_m_s.y, |o| o.payload_acceleration_m_s2.y),
        output!("payload.z", "m", "Payload position, Z (up)", |o| o.payload_m.z; |o| o.payload_velocity_m_s.z, |o| o.payload_acceleration_m_s2.z),
        output!("payload.vx", "m/s", "Payload velocity, X", |o| o.payload_velocity_m_s.x; |o| o.payload_acceleration_m_s2.x),
        output!("payload.vy", "m/s", "Payload velocity, Y", |o| o.payload_velocity_m_s.y; |o| o.payload_acceleration_m_s2.y),
        output!("payload.vz", "m/s", "Payload velocity, Z", |o| o.payload_velocity_m_s.z; |o| o.payload_acceleration_m_s2.z),
        output!("error.focal_plane", "m", "Magnitude of the payload error in the focal plane (tangent to the hemisphere at the desired position)", |o| o.focal_plane_error_m),
        output!("error.out_of_plane", "m", "Payload error along the hemisphere normal (signed, positive outward)", |o| o.out_of_plane_error_m),
    ]);
    for kind in [WinchOutput::Tension, WinchOutput::Length, WinchOutput::Distance, WinchOutput::MinTension, WinchOutput::MaxTension, WinchOutput::PeakSpeed, WinchOutput::PeakPower] {
        v.extend((0..tethers).map(|j| winch_output(kind, j)));
    }
    v.extend([
        output!("aerostat.x", "m", "Aerostat position, X", |o| o.aerostat_m.x),
        output!("aerostat.y", "m", "Aerostat position, Y", |o| o.aerostat_m.y),
        output!("aerostat.z", "m", "Aerostat position, Z", |o| o.aerostat_m.z),
        output!(forces "leash.tension", "N", "Leash tension at the payload end", |o| o.leash_tension_n),
        output!("ground.lowest_point", "m", "Lowest point of any cable node or sphere over the last step (negative: into the ground)", |o| o.lowest_point_m),
    ]);
    v.extend([
        real_param!("payload.zenith", Fixed, Some("deg"), "Desired payload zenith angle, 0 to below 90", geometry.zenith_deg).range(Some(0.0), Some(89.99)),
        real_param!("payload.azimuth", Fixed, Some("deg"), "Desired payload azimuth angle", geometry.azimuth_deg).within(limits::ANGLE_DEG),
        real_param!("wind.speed", Tunable, Some("m/s"), "Mean wind speed U_g at and above the gradient height", wind.speed_m_s).range(Some(0.0), Some(100.0)),
        real_param!("wind.direction", Tunable, Some("deg"), "Azimuth the wind blows toward (0: toward +X, winch 1)", wind.direction_deg).within(limits::ANGLE_DEG),
        real_param!("wind.onset", Tunable, Some("s"), "Time at which the wind and gusts switch on", wind.onset_s),
        real_param!("wind.exponent", Fixed, None, "Power-law exponent alpha of the mean profile", wind.exponent).within(limits::WIND_EXPONENT),
        real_param!("wind.gradient_height", Fixed, Some("m"), "Gradient height h_g of the mean profile", wind.gradient_height_m).within(limits::GRADIENT_HEIGHT_M),
        bool_param!("turbulence.enabled", Fixed, "Von Karman gusts on or off", turbulence.enabled),
        Variable {
            name: "turbulence.seed",
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            unit: None,
            description: "Seed of the gust field (same seed, same gusts), 0 or more",
            access: Access::Integer(|p| p.turbulence.seed as i32, |p, v| {
                p.turbulence.seed = v as u64;
                Ok(())
            }),
            range: (Some(0.0), None),
        },
        real_param!("turbulence.sample_interval", Fixed, Some("s"), "Interval between gust samples of the shortest waves at each node, joined by cubic pieces in time (shortened for strong winds and long runs; longer waves are sampled 4, 16 and 64 times less often)", turbulence.sample_interval_s).range(Some(1e-4), Some(1.0)),
        bool_param!("controller.enabled", Tunable, "Internal PID on: its correction adds to the winch payout inputs", controller.enabled),
        real_param!("controller.kp", Tunable, None, "Proportional gain k_p on the payload-to-winch distance error", controller.kp),
        real_param!("controller.ki", Tunable, Some("1/s"), "Integral gain k_i", controller.ki),
        real_param!("controller.kd", Tunable, Some("s"), "Derivative gain k_d", controller.kd),
        Variable {
            name: "controller.type",
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            unit: None,
            description: "Winch law: 0 = the paper's PID (controller.kp, ki, kd), 1 = PID with the paper's k_p and k_i and k_d scheduled over zenith to keep the payload's heave damped (controller.heave_damping), 2 = LQR gain-scheduled over zenith (matrix gains on every winch's distance error, its rate and integral); 1 and 2 are designed from the linear model at controller.design_wind; all go through the winch limits",
            access: Access::Integer(|p| controller_type_code(p.control.kind), |p, v| {
                p.control.kind = controller_type_from_code(v)?;
                Ok(())
            }),
            range: (Some(0.0), Some(2.0)),
        },
        real_param!("controller.design_wind", Fixed, Some("m/s"), "Steady wind (toward wind.direction) of the operating point the scheduled PID and the LQR are designed at", control.design_wind_m_s).within(limits::DESIGN_WIND_M_S),
        real_param!("controller.heave_damping", Fixed, None, "Least damping ratio the scheduled PID (controller.type = 1) gives the payload's reduced closed loop (its heave)", control.heave_damping_ratio).within(limits::HEAVE_DAMPING),
        bool_param!("winch.limits", Fixed, "Winch limits on: line speed, power and minimum tension (reeling in below it) hold a drum back from the payout and PID law, with anti-windup of the integral; within them the law is the paper's; off: unlimited", winch.enabled),
        real_param!("winch.recovery_time", Fixed, Some("s"), "Time in which a drum makes up the length a limit held it back by, once free (within the limits)", winch.recovery_time_s).within(limits::WINCH_RECOVERY_TIME_S),
        real_param!("winch.max_speed", Fixed, Some("m/s"), "Largest winch line speed", winch.max_speed_m_s).within(limits::WINCH_SPEED_M_S),
        real_param!("winch.max_power", Fixed, Some("kW"), "Largest winch power, the magnitude of tension times line speed (the 2002 follow-up: 50 kW)", winch.max_power_kw).within(limits::WINCH_POWER_KW),
        real_param!("winch.min_tension", Fixed, Some("N"), "Tension below which a winch reels in (at up to winch.max_speed as the tension falls to 0)", winch.min_tension_n).within(limits::WINCH_MIN_TENSION_N),
        count_param!("tether.elements", "Lumped-mass elements per tether (n_t), 1 or more", geometry.tether_elements, limits::TETHER_ELEMENTS),
        count_param!("leash.elements", "Lumped-mass elements in the leash (n_l), 1 or more", geometry.leash_elements, limits::LEASH_ELEMENTS),
        real_param!("leash.length", Fixed, Some("m"), "Unstretched leash length (not stated in the paper; 100 m reproduces its controlled scenario A)", geometry.leash_length_m).within(limits::LEASH_LENGTH_M),
        real_param!("solver.step", Fixed, Some("s"), "Internal fixed integration step of RK4 (solver.method = 0)", solver.step_s).range(Some(1e-6), Some(0.1)),
        real_param!("geometry.hemisphere_radius", Fixed, Some("m"), "Hemisphere radius R (payload distance from the reflector centre)", geometry.hemisphere_radius_m).within(limits::HEMISPHERE_RADIUS_M),
        real_param!("geometry.winch_radius", Fixed, Some("m"), "Radius of the winch circle", geometry.winch_radius_m).within(limits::WINCH_RADIUS_M),
        real_param!("tether.diameter", Fixed, Some("m"), "Tether rope diameter", tether.diameter_m).within(limits::ROPE_DIAMETER_M),
        real_param!("tether.density", Fixed, Some("kg/m3"), "Tether rope material density", tether.density_kg_m3).within(limits::ROPE_DENSITY_KG_M3),
        real_param!("tether.youngs_modulus", Fixed, Some("Pa"), "Tether rope effective Young's modulus", tether.youngs_modulus_pa).within(limits::ROPE_MODULUS_PA),
        real_param!("tether.drag_coefficient", Fixed, None, "Tether normal drag coefficient", tether.drag_coefficient).within(limits::ROPE_DRAG),
        real_param!("tether.damping_ratio", Fixed, None, "Tether internal damping as a fraction of each element's critical axial damping", tether.damping_ratio).within(limits::ROPE_DAMPING),
        real_param!("tether.breaking_load", Fixed, Some("N"), "Tether rope breaking load (a warning when a tension exceeds it); default: 1.2 GPa on the default rope's area, 12-strand HMPE", tether.breaking_load_n).within(limits::BREAKING_LOAD_N),
        real_param!("leash.breaking_load", Fixed, Some("N"), "Leash rope breaking load (a warning when a tension exceeds it)", leash.breaking_load_n).within(limits::BREAKING_LOAD_N),
        real_param!("ground.stiffness", Fixed, Some("1/s2"), "Ground contact stiffness per kg of node mass (omega^2 of a node on the ground; static penetration g/omega^2); 0: no ground", ground.stiffness_per_mass_n_m_kg).within(limits::GROUND_STIFFNESS_PER_KG),
        real_param!("ground.damping_ratio", Fixed, None, "Ground contact damping as a fraction of each node's critical contact damping", ground.damping_ratio).within(limits::GROUND_DAMPING),
        real_param!("ground.friction", Fixed, None, "Coulomb friction coefficient along the ground (regularised below ground.slip_speed)", ground.friction_coefficient).within(limits::GROUND_FRICTION),
        real_param!("ground.slip_speed", Fixed, Some("m/s"), "Slip speed below which the ground friction is viscous (regularised Coulomb)", ground.slip_speed_m_s).within(limits::GROUND_SLIP_SPEED_M_S),
        real_param!("leash.diameter", Fixed, Some("m"), "Leash rope diameter", leash.diameter_m).within(limits::ROPE_DIAMETER_M),
        real_param!("leash.density", Fixed, Some("kg/m3"), "Leash rope material density", leash.density_kg_m3).within(limits::ROPE_DENSITY_KG_M3),
        real_param!("leash.youngs_modulus", Fixed, Some("Pa"), "Leash rope effective Young's modulus", leash.youngs_modulus_pa).within(limits::ROPE_MODULUS_PA),
        real_param!("leash.drag_coefficient", Fixed, None, "Leash normal drag coefficient", leash.drag_coefficient).within(limits::ROPE_DRAG),
        real_param!("leash.damping_ratio", Fixed, None, "Leash internal damping as a fraction of each element's critical axial damping", leash.damping_ratio).within(limits::ROPE_DAMPING),
        real_param!("payload.mass", Fixed, Some("kg"), "Payload (receiver) mass", payload.mass_kg).within(limits::SPHERE_MASS_KG),
        real_param!("payload.diameter", Fixed, Some("m"), "Payload sphere diameter", payload.diameter_m).within(limits::PAYLOAD_DIAMETER_M),
        real_param!("payload.buoyancy", Fixed, Some("N"), "Payload buoyancy (the paper: 0)", payload.buoyancy_n).within(limits::BUOYANCY_N),
        real_param!("aerostat.mass", Fixed, Some("kg"), "Aerostat mass", aerostat.mass_kg).within(limits::SPHERE_MASS_KG),
        real_param!("aerostat.diameter", Fixed, Some("m"), "Aerostat sphere diameter", aerostat.diameter_m).within(limits::AEROSTAT_DIAMETER_M),
        real_param!("aerostat.buoyancy", Fixed, Some("N"), "Aerostat gross buoyancy, net of the lifting gas", aerostat.buoyancy_n).within(limits::BUOYANCY_N),
        real_param!("environment.gravity", Fixed, Some("m/s2"), "Gravitational acceleration", environment.gravity_m_s2).within(limits::GRAVITY_M_S2),
        real_param!("environment.air_density", Fixed, Some("kg/m3"), "Air density", environment.air_density_kg_m3).within(limits::AIR_DENSITY_KG_M3),
        real_param!("environment.air_viscosity", Fixed, Some("Pa.s"), "Air dynamic viscosity (sphere Reynolds number)", environment.air_viscosity_pa_s).within(limits::AIR_VISCOSITY_PA_S),
        Variable {
            name: "solver.method",
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            unit: None,
            description: "Integration scheme: 0 = RK4 at solver.step (the paper's), 1 = ROS2, adaptive linearly implicit, 2 = RK4(3), adaptive explicit, 3 = BS3(2), adaptive explicit, three evaluations a step (the adaptive ones to solver.tolerance)",
            access: Access::Integer(|p| method_code(p.solver.method), |p, v| {
                p.solver.method = method_from_code(v)?;
                Ok(())
            }),
            range: (Some(0.0), Some(3.0)),
        },
        real_param!("solver.tolerance", Fixed, None, "Error tolerance per step of the adaptive schemes (solver.method 1, 2 or 3), absolute, in the state's units (m, m/s)", solver.tolerance).range(Some(1e-12), Some(1.0)),
        Variable {
            name: "viewer.record_file",
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            unit: None,
            description: "Recording of the run for the 3-D viewer (every node, element tension, the desired point and the wind at each communication point), written to this file; empty: off",
            access: Access::RecordFile,
            range: (None, None),
        },
    ]);
    // Appended, so that the older rows keep their value references.
    v.extend([pointing_input(0), pointing_input(1)]);
    v.extend((0..tethers).map(|j| winch_output(WinchOutput::FeedForward, j)));
    v.extend([
        output!("desired.x", "m", "Desired payload position p_d(t), X (from the pointing inputs)", |o| o.desired_m.x),
        output!("desired.y", "m", "Desired payload position p_d(t), Y", |o| o.desired_m.y),
        output!("desired.z", "m", "Desired payload position p_d(t), Z", |o| o.desired_m.z),
        bool_param!("controller.feed_forward", Tunable, "Feed-forward tether lengths from the inverse statics at the desired point (off: the initial lengths; the PID corrects the rest either way)", controller.feed_forward),
        bool_param!("tether.remesh", Fixed, "Remeshing: the element at each winch takes up the payout, and elements are added or removed there (0.4 to 1.6 of the others' length), so rope reeled in leaves at the winch; off: the payout spread over the elements in fixed proportions (the paper's)", geometry.tether_remesh),
    ]);
    v.extend((0..tethers).map(|j| winch_output(WinchOutput::Elements, j)));
    v
}

fn pointing_input(k: usize) -> Variable {
    let (name, description) = if k == 0 {
        ("pointing.zenith", "Desired payload zenith angle p_d(t), 0 to below 90 (start: the initial pointing payload.zenith, which it sets before initialisation)")
    } else {
        ("pointing.azimuth", "Desired payload azimuth p_d(t) (start: the initial pointing payload.azimuth, which it sets before initialisation)")
    };
    let range = if k == 0 { (Some(0.0), Some(89.99)) } else { (Some(limits::ANGLE_DEG.0), Some(limits::ANGLE_DEG.1)) };
    Variable { name, causality: Causality::Input, variability: Variability::Continuous, unit: Some("deg"), description, access: Access::Pointing(k), range }
}

/// A GUID-shaped hash of `text`: two FNV-1a 64-bit hashes.
pub fn guid_of(text: &str) -> String {
    let fnv = |seed: u64, text: &str| {
        text.bytes().fold(seed, |h, b| (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3))
    };
    let a = fnv(0xcbf2_9ce4_8422_2325, text);
    let b = fnv(a ^ 0x9e37_79b9_7f4a_7c15, text);
    format!(
        "{{{:08x}-{:04x}-{:04x}-{:04x}-{:012x}}}",
        a >> 32,
        (a >> 16) & 0xffff,
        a & 0xffff,
        b >> 48,
        b & 0xffff_ffff_ffff
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_and_parameters_round_trip() {
        let t = Variant::PAPER.table();
        let mut names: Vec<_> = t.iter().map(|v| v.name).collect();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), t.len());
        for v in t {
            if let Access::Real(get, set) = v.access {
                let mut p = Params::default();
                let bumped = get(&p) + 1.0;
                set(&mut p, bumped);
                assert_eq!(get(&p), get(&Params::default()) + 1.0, "{}", v.name);
            }
        }
    }

    #[test]
    fn each_number_of_tethers_has_its_own_rows_and_guid() {
        let (three, six) = (Variant::PAPER, Variant::new(6).unwrap());
        let count = |v: Variant, suffix: &str| v.table().iter().filter(|r| r.name.starts_with("winch") && r.name.ends_with(suffix)).count();
        for suffix in [".payout", ".tension", ".length", ".distance"] {
            assert_eq!((count(three, suffix), count(six, suffix)), (3, 6), "{suffix}");
        }
        assert_ne!(three.guid(), six.guid());
        assert_eq!(Variant::from_guid(six.guid()), Some(six));
        assert_eq!(six.model_identifier(), "TetheredAerostat6");
        assert!(Variant::new(2).is_err() && Variant::new(65).is_err());
        assert!(method_from_code(4).is_err() && method_from_code(-1).is_err());
        assert!(controller_type_from_code(3).is_err() && controller_type_from_code(-1).is_err());
        for k in ControllerType::ALL {
            assert_eq!(controller_type_from_code(controller_type_code(k)), Ok(k));
        }
    }
}
