//! The one table of FMI variables. The modelDescription.xml, the GUID, the
//! documentation and the get/set dispatch are all derived from it; start values
//! are read from `Params::default()`, so they always equal the FMU's defaults.

use crate::params::Params;
use crate::sim::Outputs;

/// FMI base type of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarType {
    /// fmi2Real.
    Real,
    /// fmi2Integer.
    Integer,
    /// fmi2Boolean.
    Boolean,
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
    /// Changes continuously in time.
    Continuous,
}

/// How the FMU reads and writes a variable.
#[derive(Clone, Copy)]
pub enum Access {
    /// A real parameter of `Params`.
    Real(fn(&Params) -> f64, fn(&mut Params, f64)),
    /// An integer parameter of `Params`.
    Integer(fn(&Params) -> i32, fn(&mut Params, i32)),
    /// A boolean parameter of `Params`.
    Boolean(fn(&Params) -> bool, fn(&mut Params, bool)),
    /// The payout input of winch `j` (0-based).
    Payout(usize),
    /// An output computed from the simulator's outputs; `true` when it needs
    /// the forces (see [`Outputs::has_forces`]).
    Output(fn(&Outputs) -> f64, bool),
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
            Access::Output(..) => None,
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
    ("Pa", [1, -1, -2, 0], 1.0),
    ("Pa.s", [1, -1, -1, 0], 1.0),
    ("kg/m3", [1, -3, 0, 0], 1.0),
];

/// Number of winches the FMU exposes (the tether count is fixed at the paper's 3).
pub const WINCHES: usize = 3;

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

/// An output of the state alone (`output!`) or of the forces too (`output!(forces ...)`).
macro_rules! output {
    (forces $name:expr, $unit:expr, $desc:expr, $f:expr) => {
        output!(@ $name, $unit, $desc, $f, true)
    };
    ($name:expr, $unit:expr, $desc:expr, $f:expr) => {
        output!(@ $name, $unit, $desc, $f, false)
    };
    (@ $name:expr, $unit:expr, $desc:expr, $f:expr, $forces:expr) => {
        Variable {
            name: $name,
            causality: Causality::Output,
            variability: Variability::Continuous,
            unit: Some($unit),
            description: $desc,
            access: Access::Output($f, $forces),
            range: (None, None),
        }
    };
}

fn input(j: usize) -> Variable {
    Variable {
        name: ["winch1.payout", "winch2.payout", "winch3.payout"][j],
        causality: Causality::Input,
        variability: Variability::Continuous,
        unit: Some("m"),
        description: "Unstretched tether length paid out by the winch since the initial equilibrium (positive lengthens)",
        access: Access::Payout(j),
        range: (None, None),
    }
}

/// The table, in value-reference order (the value reference is the index).
pub fn table() -> &'static [Variable] {
    static TABLE: std::sync::OnceLock<Vec<Variable>> = std::sync::OnceLock::new();
    TABLE.get_or_init(build_table)
}

fn build_table() -> Vec<Variable> {
    let mut v = vec![input(0), input(1), input(2)];
    v.extend([
        output!("payload.x", "m", "Payload (receiver) position, X (toward winch 1)", |o| o.payload_m.x),
        output!("payload.y", "m", "Payload position, Y", |o| o.payload_m.y),
        output!("payload.z", "m", "Payload position, Z (up)", |o| o.payload_m.z),
        output!("payload.vx", "m/s", "Payload velocity, X", |o| o.payload_velocity_m_s.x),
        output!("payload.vy", "m/s", "Payload velocity, Y", |o| o.payload_velocity_m_s.y),
        output!("payload.vz", "m/s", "Payload velocity, Z", |o| o.payload_velocity_m_s.z),
        output!("error.focal_plane", "m", "Magnitude of the payload error in the focal plane (tangent to the hemisphere at the desired position)", |o| o.focal_plane_error_m),
        output!("error.out_of_plane", "m", "Payload error along the hemisphere normal (signed, positive outward)", |o| o.out_of_plane_error_m),
        output!(forces "winch1.tension", "N", "Tether 1 tension at the winch end (the load on the winch)", |o| o.winch_tension_n[0]),
        output!(forces "winch2.tension", "N", "Tether 2 tension at the winch end", |o| o.winch_tension_n[1]),
        output!(forces "winch3.tension", "N", "Tether 3 tension at the winch end", |o| o.winch_tension_n[2]),
        output!("winch1.length", "m", "Tether 1 current unstretched length", |o| o.tether_length_m[0]),
        output!("winch2.length", "m", "Tether 2 current unstretched length", |o| o.tether_length_m[1]),
        output!("winch3.length", "m", "Tether 3 current unstretched length", |o| o.tether_length_m[2]),
        output!("winch1.distance", "m", "Distance from winch 1 to the payload", |o| o.winch_distance_m[0]),
        output!("winch2.distance", "m", "Distance from winch 2 to the payload", |o| o.winch_distance_m[1]),
        output!("winch3.distance", "m", "Distance from winch 3 to the payload", |o| o.winch_distance_m[2]),
        output!("aerostat.x", "m", "Aerostat position, X", |o| o.aerostat_m.x),
        output!("aerostat.y", "m", "Aerostat position, Y", |o| o.aerostat_m.y),
        output!("aerostat.z", "m", "Aerostat position, Z", |o| o.aerostat_m.z),
        output!(forces "leash.tension", "N", "Leash tension at the payload end", |o| o.leash_tension_n),
    ]);
    v.extend([
        real_param!("payload.zenith", Fixed, Some("deg"), "Desired payload zenith angle, 0 to below 90", geometry.zenith_deg).range(Some(0.0), Some(89.99)),
        real_param!("payload.azimuth", Fixed, Some("deg"), "Desired payload azimuth angle", geometry.azimuth_deg),
        real_param!("wind.speed", Tunable, Some("m/s"), "Mean wind speed U_g at and above the gradient height", wind.speed_m_s).range(Some(0.0), Some(100.0)),
        real_param!("wind.direction", Tunable, Some("deg"), "Azimuth the wind blows toward (0: toward +X, winch 1)", wind.direction_deg),
        real_param!("wind.onset", Tunable, Some("s"), "Time at which the wind and gusts switch on", wind.onset_s),
        real_param!("wind.exponent", Fixed, None, "Power-law exponent alpha of the mean profile", wind.exponent).range(Some(0.0), None),
        real_param!("wind.gradient_height", Fixed, Some("m"), "Gradient height h_g of the mean profile", wind.gradient_height_m),
        bool_param!("turbulence.enabled", Fixed, "Von Karman gusts on or off", turbulence.enabled),
        Variable {
            name: "turbulence.seed",
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            unit: None,
            description: "Seed of the gust field (same seed, same gusts), 0 or more",
            access: Access::Integer(|p| p.turbulence.seed as i32, |p, v| p.turbulence.seed = v as u64),
            range: (Some(0.0), None),
        },
        real_param!("turbulence.sample_interval", Fixed, Some("s"), "Interval between gust samples of the shortest waves at each node, joined by cubic pieces in time (shortened for strong winds and long runs; longer waves are sampled 4, 16 and 64 times less often)", turbulence.sample_interval_s).range(Some(1e-4), Some(1.0)),
        bool_param!("controller.enabled", Tunable, "Internal PID on: its correction adds to the winch payout inputs", controller.enabled),
        real_param!("controller.kp", Tunable, None, "Proportional gain k_p on the payload-to-winch distance error", controller.kp),
        real_param!("controller.ki", Tunable, Some("1/s"), "Integral gain k_i", controller.ki),
        real_param!("controller.kd", Tunable, Some("s"), "Derivative gain k_d", controller.kd),
        Variable {
            name: "tether.elements",
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            unit: None,
            description: "Lumped-mass elements per tether (n_t), 1 or more",
            access: Access::Integer(|p| p.geometry.tether_elements as i32, |p, v| p.geometry.tether_elements = v as usize),
            range: (Some(1.0), Some(10000.0)),
        },
        Variable {
            name: "leash.elements",
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            unit: None,
            description: "Lumped-mass elements in the leash (n_l), 1 or more",
            access: Access::Integer(|p| p.geometry.leash_elements as i32, |p, v| p.geometry.leash_elements = v as usize),
            range: (Some(1.0), Some(10000.0)),
        },
        real_param!("leash.length", Fixed, Some("m"), "Unstretched leash length (not stated in the paper; 100 m reproduces its controlled scenario A)", geometry.leash_length_m),
        real_param!("solver.step", Fixed, Some("s"), "Internal fixed integration step of RK4 (solver.method = 0)", solver.step_s).range(Some(1e-6), Some(0.1)),
        real_param!("geometry.hemisphere_radius", Fixed, Some("m"), "Hemisphere radius R (payload distance from the reflector centre)", geometry.hemisphere_radius_m),
        real_param!("geometry.winch_radius", Fixed, Some("m"), "Radius of the winch circle", geometry.winch_radius_m),
        real_param!("tether.diameter", Fixed, Some("m"), "Tether rope diameter", tether.diameter_m),
        real_param!("tether.density", Fixed, Some("kg/m3"), "Tether rope material density", tether.density_kg_m3),
        real_param!("tether.youngs_modulus", Fixed, Some("Pa"), "Tether rope effective Young's modulus", tether.youngs_modulus_pa),
        real_param!("tether.drag_coefficient", Fixed, None, "Tether normal drag coefficient", tether.drag_coefficient).range(Some(0.0), None),
        real_param!("tether.damping_ratio", Fixed, None, "Tether internal damping as a fraction of each element's critical axial damping", tether.damping_ratio).range(Some(0.0), None),
        real_param!("leash.diameter", Fixed, Some("m"), "Leash rope diameter", leash.diameter_m),
        real_param!("leash.density", Fixed, Some("kg/m3"), "Leash rope material density", leash.density_kg_m3),
        real_param!("leash.youngs_modulus", Fixed, Some("Pa"), "Leash rope effective Young's modulus", leash.youngs_modulus_pa),
        real_param!("leash.drag_coefficient", Fixed, None, "Leash normal drag coefficient", leash.drag_coefficient).range(Some(0.0), None),
        real_param!("leash.damping_ratio", Fixed, None, "Leash internal damping as a fraction of each element's critical axial damping", leash.damping_ratio).range(Some(0.0), None),
        real_param!("payload.mass", Fixed, Some("kg"), "Payload (receiver) mass", payload.mass_kg),
        real_param!("payload.diameter", Fixed, Some("m"), "Payload sphere diameter", payload.diameter_m),
        real_param!("payload.buoyancy", Fixed, Some("N"), "Payload buoyancy (the paper: 0)", payload.buoyancy_n).range(Some(0.0), None),
        real_param!("aerostat.mass", Fixed, Some("kg"), "Aerostat mass", aerostat.mass_kg),
        real_param!("aerostat.diameter", Fixed, Some("m"), "Aerostat sphere diameter", aerostat.diameter_m),
        real_param!("aerostat.buoyancy", Fixed, Some("N"), "Aerostat gross buoyancy, net of the lifting gas", aerostat.buoyancy_n),
        real_param!("environment.gravity", Fixed, Some("m/s2"), "Gravitational acceleration", environment.gravity_m_s2).range(Some(0.0), None),
        real_param!("environment.air_density", Fixed, Some("kg/m3"), "Air density", environment.air_density_kg_m3).range(Some(0.0), None),
        real_param!("environment.air_viscosity", Fixed, Some("Pa.s"), "Air dynamic viscosity (sphere Reynolds number)", environment.air_viscosity_pa_s),
        Variable {
            name: "solver.method",
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            unit: None,
            description: "Integration scheme: 0 = RK4 at solver.step (the paper's), 1 = ROS2, adaptive linearly implicit, 2 = RK4(3), adaptive explicit (both to solver.tolerance)",
            access: Access::Integer(|p| p.solver.method.code(), |p, v| p.solver.method = crate::params::Method::from_code(v)),
            range: (Some(0.0), Some(2.0)),
        },
        real_param!("solver.tolerance", Fixed, None, "Error tolerance per step of the adaptive schemes (solver.method 1 or 2), absolute, in the state's units (m, m/s)", solver.tolerance).range(Some(1e-12), Some(1.0)),
    ]);
    v
}

/// Canonical text of the table: what the GUID is a hash of.
pub fn canonical() -> String {
    let mut s = String::from("TetheredAerostat/fmi2/");
    for (vr, v) in table().iter().enumerate() {
        s += &format!("{vr}|{}|{:?}|{:?}|{:?}|{:?}|{:?};", v.name, v.var_type(), v.causality, v.variability, v.unit, v.start_text());
    }
    s
}

/// GUID of this variable list: [`guid_of`] the [`canonical`] text (computed once).
pub fn guid() -> &'static str {
    static GUID: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    GUID.get_or_init(|| guid_of(&canonical()))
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
        let t = table();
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
}
