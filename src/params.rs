//! Plain parameter structs, with units and defaults, and their validation.
//!
//! Defaults are the paper's values (`../shared/notes/physics.md`) and reproduce
//! scenario A with the winch controller on. Every struct is serde-serialisable,
//! so a scenario can be written to and read from a JSON file.

use serde::{Deserialize, Serialize};
use std::fmt;

/// A parameter that failed validation: which one and why.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamError {
    /// Dotted name of the offending parameter, e.g. `rope.diameter_m`.
    pub name: String,
    /// Human-readable reason.
    pub reason: String,
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "invalid parameter {}: {}", self.name, self.reason)
    }
}

impl std::error::Error for ParamError {}

fn err(name: &str, reason: impl Into<String>) -> ParamError {
    ParamError { name: name.to_string(), reason: reason.into() }
}

/// The ranges a real system could have, declared as min/max in the
/// modelDescription (the FMU's table reads them from here) and enforced by
/// validation: no rope, sphere or atmosphere lies outside them.
pub mod limits {
    /// A closed interval [min, max].
    pub type Range = (f64, f64);
    /// Rope diameter [m]: a 1 mm line to a 20 cm hawser.
    pub const ROPE_DIAMETER_M: Range = (1e-3, 0.2);
    /// Rope material density [kg/m³]: foamed polymer to tungsten.
    pub const ROPE_DENSITY_KG_M3: Range = (100.0, 20_000.0);
    /// Rope effective Young's modulus [Pa]: soft nylon (0.1 GPa) to carbon fibre (400 GPa).
    pub const ROPE_MODULUS_PA: Range = (1e8, 4e11);
    /// Rope normal drag coefficient [-].
    pub const ROPE_DRAG: Range = (0.0, 3.0);
    /// Rope damping as a fraction of critical [-].
    pub const ROPE_DAMPING: Range = (0.0, 1.0);
    /// Sphere mass [kg].
    pub const SPHERE_MASS_KG: Range = (1.0, 1e5);
    /// Payload sphere diameter [m].
    pub const PAYLOAD_DIAMETER_M: Range = (0.1, 100.0);
    /// Aerostat sphere diameter [m].
    pub const AEROSTAT_DIAMETER_M: Range = (0.5, 200.0);
    /// Sphere buoyancy [N].
    pub const BUOYANCY_N: Range = (0.0, 1e7);
    /// Gravity [m/s²] (0: the closed-form tests in vacuum).
    pub const GRAVITY_M_S2: Range = (0.0, 30.0);
    /// Air density [kg/m³] (0: vacuum).
    pub const AIR_DENSITY_KG_M3: Range = (0.0, 2.0);
    /// Air dynamic viscosity [Pa·s].
    pub const AIR_VISCOSITY_PA_S: Range = (1e-6, 1e-3);
    /// Power-law exponent of the mean wind [-].
    pub const WIND_EXPONENT: Range = (0.0, 1.0);
    /// Gradient height [m].
    pub const GRADIENT_HEIGHT_M: Range = (10.0, 5000.0);
    /// Hemisphere radius [m].
    pub const HEMISPHERE_RADIUS_M: Range = (10.0, 5000.0);
    /// Winch circle radius [m].
    pub const WINCH_RADIUS_M: Range = (20.0, 20_000.0);
    /// Unstretched leash length [m].
    pub const LEASH_LENGTH_M: Range = (1.0, 2000.0);
    /// An angle in degrees (azimuths, the wind's direction).
    pub const ANGLE_DEG: Range = (-360.0, 360.0);
    /// Rope breaking load [N]: a 1 mm line (~1 kN) to the strongest mooring hawsers (~2e7 N).
    pub const BREAKING_LOAD_N: Range = (100.0, 1e8);
    /// Ground contact stiffness per kg of node mass ω² [N/(m·kg) = 1/s²]: 0 (no
    /// ground) to ω = 1000 rad/s, where RK4 at 1 ms would no longer be stable.
    pub const GROUND_STIFFNESS_PER_KG: Range = (0.0, 1e6);
    /// Ground contact damping ratio [-].
    pub const GROUND_DAMPING: Range = (0.0, 10.0);
    /// Ground friction coefficient [-] (0: frictionless; rope on rough rock ~1).
    pub const GROUND_FRICTION: Range = (0.0, 2.0);
    /// Regularised friction's slip speed [m/s].
    pub const GROUND_SLIP_SPEED_M_S: Range = (1e-4, 1.0);
    /// Winch offset recovery time [s] (RK4 needs h/τ < 2.78).
    pub const WINCH_RECOVERY_TIME_S: Range = (1e-2, 100.0);
    /// Winch line speed [m/s].
    pub const WINCH_SPEED_M_S: Range = (0.01, 50.0);
    /// Winch power [kW].
    pub const WINCH_POWER_KW: Range = (0.1, 1e4);
    /// Winch minimum tension [N] (0: never reel in on slack).
    pub const WINCH_MIN_TENSION_N: Range = (0.0, 1e6);
    /// Design wind of the model-based controllers [m/s] (the trim raises the wind in steps to it).
    pub const DESIGN_WIND_M_S: Range = (0.0, 30.0);
    /// Heave damping ratio the scheduled PID is designed to [-].
    pub const HEAVE_DAMPING: Range = (0.01, 0.7);
    /// Elements per tether: beyond 200 a run costs more than it resolves
    /// (benches/README.md's scaling table ends at 160).
    pub const TETHER_ELEMENTS: (usize, usize) = (1, 200);
    /// Elements in the leash.
    pub const LEASH_ELEMENTS: (usize, usize) = (1, 50);
    /// Largest payout rate an input derivative may ask [m/s]: ten times a
    /// fast mooring winch's line speed.
    pub const PAYOUT_RATE_M_S: f64 = 100.0;
}

/// Checks that `v` is finite and within `range`.
fn within(name: &str, v: f64, (lo, hi): limits::Range) -> Result<(), ParamError> {
    if !v.is_finite() {
        return Err(err(name, format!("must be finite, got {v}")));
    }
    if !(lo..=hi).contains(&v) {
        return Err(err(name, format!("must be in [{lo}, {hi}], got {v}")));
    }
    Ok(())
}

/// Checks that `v` is finite and strictly positive.
fn positive(name: &str, v: f64) -> Result<(), ParamError> {
    if !v.is_finite() {
        return Err(err(name, format!("must be finite, got {v}")));
    }
    if v <= 0.0 {
        return Err(err(name, format!("must be > 0, got {v}")));
    }
    Ok(())
}

/// Checks that `v` is finite and not negative.
fn non_negative(name: &str, v: f64) -> Result<(), ParamError> {
    if !v.is_finite() {
        return Err(err(name, format!("must be finite, got {v}")));
    }
    if v < 0.0 {
        return Err(err(name, format!("must be >= 0, got {v}")));
    }
    Ok(())
}

/// Checks that `v` is finite.
fn finite(name: &str, v: f64) -> Result<(), ParamError> {
    if v.is_finite() { Ok(()) } else { Err(err(name, format!("must be finite, got {v}"))) }
}

/// Rope properties shared by the tethers and the leash (Samson Spectron, 1.85 cm).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Rope {
    /// Diameter d_c [m].
    pub diameter_m: f64,
    /// Material density ρ_c [kg/m³].
    pub density_kg_m3: f64,
    /// Effective Young's modulus E [Pa].
    pub youngs_modulus_pa: f64,
    /// Normal drag coefficient C_d [-].
    pub drag_coefficient: f64,
    /// Internal damping as a fraction ζ of each element's critical axial damping:
    /// the damping force is C_v·(rate of stretch) with C_v = ζ·sqrt(EA·μ) [N·s/m],
    /// independent of the element length (MoorDyn's convention). 0.02 is a
    /// synthetic rope's few per cent of critical damping: a physical choice, not a
    /// numerical knob.
    pub damping_ratio: f64,
    /// Breaking load [N] (a warning when a tension exceeds it). The default,
    /// 3.2e5 N, is 1.2 GPa on the default rope's nominal area π d²/4 (2.69
    /// cm²): 12-strand HMPE ropes break at 1.2–1.35 GPa of nominal area
    /// (Samson AmSteel-Blue catalogue: 7/64 in, 1650 lbf and 3/16 in, 5400
    /// lbf; the Spectron rope of the paper is the same fibre and braid). It
    /// does not follow a changed diameter: set it with the rope.
    pub breaking_load_n: f64,
}

impl Default for Rope {
    fn default() -> Self {
        Self {
            diameter_m: 0.0185,
            density_kg_m3: 840.0,
            youngs_modulus_pa: 1.7e10,
            drag_coefficient: 1.2,
            damping_ratio: 0.02,
            breaking_load_n: 3.2e5,
        }
    }
}

impl Rope {
    /// Cross-section area A = π d²/4 [m²].
    pub fn area_m2(&self) -> f64 {
        std::f64::consts::PI * self.diameter_m * self.diameter_m / 4.0
    }
    /// Axial stiffness EA [N].
    pub fn axial_stiffness_n(&self) -> f64 {
        self.youngs_modulus_pa * self.area_m2()
    }
    /// Mass per unit unstretched length μ = ρ_c A [kg/m].
    pub fn mass_per_length_kg_m(&self) -> f64 {
        self.density_kg_m3 * self.area_m2()
    }
    /// Damping coefficient C_v = ζ sqrt(EA μ) [N·s/m].
    pub fn damping_n_s_m(&self) -> f64 {
        self.damping_ratio * (self.axial_stiffness_n() * self.mass_per_length_kg_m()).sqrt()
    }

    fn validate(&self, p: &str) -> Result<(), ParamError> {
        within(&format!("{p}.diameter_m"), self.diameter_m, limits::ROPE_DIAMETER_M)?;
        within(&format!("{p}.density_kg_m3"), self.density_kg_m3, limits::ROPE_DENSITY_KG_M3)?;
        within(&format!("{p}.youngs_modulus_pa"), self.youngs_modulus_pa, limits::ROPE_MODULUS_PA)?;
        within(&format!("{p}.drag_coefficient"), self.drag_coefficient, limits::ROPE_DRAG)?;
        within(&format!("{p}.damping_ratio"), self.damping_ratio, limits::ROPE_DAMPING)?;
        within(&format!("{p}.breaking_load_n"), self.breaking_load_n, limits::BREAKING_LOAD_N)
    }
}

/// A rigid sphere lumped at a node: the payload (receiver) or the aerostat.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Sphere {
    /// Structural mass [kg] (without added mass).
    pub mass_kg: f64,
    /// Diameter [m].
    pub diameter_m: f64,
    /// Gross buoyancy (upward force, already net of any lifting gas) [N].
    pub buoyancy_n: f64,
    /// Added mass as a fraction of the displaced air mass [-] (0.5 for a sphere).
    pub added_mass_coefficient: f64,
}

impl Sphere {
    /// The paper's receiver: 500 kg in a 6 m sphere, no buoyancy (a point mass
    /// with gravity and drag, as in the paper).
    pub fn payload() -> Self {
        Self { mass_kg: 500.0, diameter_m: 6.0, buoyancy_n: 0.0, added_mass_coefficient: 0.5 }
    }
    /// The paper's aerostat: 19.7 m sphere, 610 kg, 40 870 N gross buoyancy.
    pub fn aerostat() -> Self {
        Self { mass_kg: 610.0, diameter_m: 19.7, buoyancy_n: 40_870.0, added_mass_coefficient: 0.5 }
    }
    /// Volume π d³/6 [m³].
    pub fn volume_m3(&self) -> f64 {
        std::f64::consts::PI * self.diameter_m.powi(3) / 6.0
    }
    /// Frontal area π d²/4 [m²].
    pub fn frontal_area_m2(&self) -> f64 {
        std::f64::consts::PI * self.diameter_m * self.diameter_m / 4.0
    }
    /// Added mass [kg]: the coefficient times the displaced air mass.
    pub fn added_mass_kg(&self, air_density: f64) -> f64 {
        self.added_mass_coefficient * air_density * self.volume_m3()
    }

    fn validate(&self, p: &str, diameter: limits::Range) -> Result<(), ParamError> {
        within(&format!("{p}.mass_kg"), self.mass_kg, limits::SPHERE_MASS_KG)?;
        within(&format!("{p}.diameter_m"), self.diameter_m, diameter)?;
        within(&format!("{p}.buoyancy_n"), self.buoyancy_n, limits::BUOYANCY_N)?;
        non_negative(&format!("{p}.added_mass_coefficient"), self.added_mass_coefficient)
    }
}

/// Lengths of a remeshed tether's element at the winch, as fractions of its
/// other elements' length: an element is added at the winch above the
/// upper bound and removed below the lower (the gap between 1.6 − 1 and
/// 0.4 keeps one change from undoing the last).
pub const REMESH_BAND: (f64, f64) = (0.4, 1.6);

/// Shortest length of a remeshed tether's element at the winch, as a
/// fraction of its other elements' (a floor for a reel-in faster than the
/// remeshing's checks follow).
pub const REMESH_MIN_FRACTION: f64 = 0.05;

/// Layout of the antenna: hemisphere, winches, desired payload position, mesh.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Geometry {
    /// Hemisphere radius R: payload distance from the reflector centre [m].
    pub hemisphere_radius_m: f64,
    /// Radius of the winch circle about the reflector centre [m].
    pub winch_radius_m: f64,
    /// Number of tethers (equally spaced, winch 1 on +X) [-]; at least 3.
    pub tethers: usize,
    /// Desired payload zenith angle [deg], 0..=90 (90 excluded: the payload would sit on the ground).
    pub zenith_deg: f64,
    /// Desired payload azimuth angle [deg].
    pub azimuth_deg: f64,
    /// Elements per tether n_t [-] (at the start, when remeshed).
    pub tether_elements: usize,
    /// Remeshing of the tethers: each tether's element at its winch takes
    /// up the payout, and elements are added and removed there to keep it
    /// within [`REMESH_BAND`] of the others' length (off: the paper's
    /// scheme, the payout spread over all elements in fixed proportions).
    pub tether_remesh: bool,
    /// Elements in the leash n_l [-].
    pub leash_elements: usize,
    /// Unstretched leash length [m]. The paper does not state it; it sets how
    /// strongly the aerostat's swing drives the payload. 100 m (longer than the
    /// two sphere radii, short next to the tethers) is the round value that
    /// reproduces the paper's controlled scenario A (peak focal-plane error
    /// under 5 cm: 4.4 cm here; a 50 m leash gives 5.2 cm, 70 m 4.8 cm).
    pub leash_length_m: f64,
}

impl Default for Geometry {
    fn default() -> Self {
        Self {
            hemisphere_radius_m: 500.0,
            winch_radius_m: 1200.0,
            tethers: 3,
            zenith_deg: 0.0,
            azimuth_deg: 0.0,
            tether_elements: 10,
            tether_remesh: false,
            leash_elements: 2,
            leash_length_m: 100.0,
        }
    }
}

impl Geometry {
    /// Desired payload position p_d = R [cos az sin za, sin az sin za, cos za] [m].
    pub fn desired_payload_position(&self) -> [f64; 3] {
        let (za, az) = (self.zenith_deg.to_radians(), self.azimuth_deg.to_radians());
        let r = self.hemisphere_radius_m;
        [r * az.cos() * za.sin(), r * az.sin() * za.sin(), r * za.cos()]
    }
    /// Ground position of winch `j` (0-based) [m].
    pub fn winch_position(&self, j: usize) -> [f64; 3] {
        let a = 2.0 * std::f64::consts::PI * j as f64 / self.tethers as f64;
        [self.winch_radius_m * a.cos(), self.winch_radius_m * a.sin(), 0.0]
    }

    fn validate(&self) -> Result<(), ParamError> {
        within("geometry.hemisphere_radius_m", self.hemisphere_radius_m, limits::HEMISPHERE_RADIUS_M)?;
        within("geometry.winch_radius_m", self.winch_radius_m, limits::WINCH_RADIUS_M)?;
        if self.tethers < 3 {
            return Err(err("geometry.tethers", format!("needs at least 3 tethers to hold the payload, got {}", self.tethers)));
        }
        if self.tethers > 64 {
            return Err(err("geometry.tethers", format!("at most 64 tethers, got {}", self.tethers)));
        }
        finite("geometry.zenith_deg", self.zenith_deg)?;
        if !(0.0..90.0).contains(&self.zenith_deg) {
            return Err(err("geometry.zenith_deg", format!("must be in [0, 90), got {}", self.zenith_deg)));
        }
        within("geometry.azimuth_deg", self.azimuth_deg, limits::ANGLE_DEG)?;
        let (lo, hi) = limits::TETHER_ELEMENTS;
        if !(lo..=hi).contains(&self.tether_elements) {
            return Err(err("geometry.tether_elements", format!("must be {lo}..={hi}, got {}", self.tether_elements)));
        }
        let (lo, hi) = limits::LEASH_ELEMENTS;
        if !(lo..=hi).contains(&self.leash_elements) {
            return Err(err("geometry.leash_elements", format!("must be {lo}..={hi}, got {}", self.leash_elements)));
        }
        within("geometry.leash_length_m", self.leash_length_m, limits::LEASH_LENGTH_M)?;
        if self.winch_radius_m <= self.hemisphere_radius_m * (self.zenith_deg.to_radians().sin()) {
            return Err(err("geometry.winch_radius_m", "the payload must lie inside the winch circle"));
        }
        Ok(())
    }
}

/// Air and gravity.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Environment {
    /// Gravitational acceleration g [m/s²].
    pub gravity_m_s2: f64,
    /// Air density ρ [kg/m³].
    pub air_density_kg_m3: f64,
    /// Dynamic viscosity of air μ [Pa·s] (for the spheres' Reynolds number).
    pub air_viscosity_pa_s: f64,
}

impl Default for Environment {
    fn default() -> Self {
        Self { gravity_m_s2: 9.81, air_density_kg_m3: 1.225, air_viscosity_pa_s: 1.8e-5 }
    }
}

impl Environment {
    fn validate(&self) -> Result<(), ParamError> {
        within("environment.gravity_m_s2", self.gravity_m_s2, limits::GRAVITY_M_S2)?;
        within("environment.air_density_kg_m3", self.air_density_kg_m3, limits::AIR_DENSITY_KG_M3)?;
        within("environment.air_viscosity_pa_s", self.air_viscosity_pa_s, limits::AIR_VISCOSITY_PA_S)
    }
}

/// Contact with the ground at z = 0 (see `model::ground`): a spring and
/// dashpot normal to it and regularised Coulomb friction along it, for every
/// cable node and both spheres (at their lowest point).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Ground {
    /// Contact stiffness per kg of node mass, ω² of a node on the ground
    /// [N/(m·kg)]; 0: no ground. 9e4 (ω = 300 rad/s): a node at rest on the
    /// ground sinks g/ω² = 0.11 mm, and ω·h = 0.3 at RK4's 1 ms (stable up
    /// to 2.8; the elements' own modes add in quadrature, ~70 rad/s at 10
    /// elements per tether). A rope falling at its ~13 m/s terminal speed
    /// sinks v/ω ≈ 4 cm undamped, less with the dashpot; deeper only where
    /// a snatching tether drives a node into the ground.
    pub stiffness_per_mass_n_m_kg: f64,
    /// Damping as a fraction of each node's critical contact damping [-]:
    /// 1, soil takes a falling rope without a rebound.
    pub damping_ratio: f64,
    /// Coulomb friction coefficient μ [-]: 0.6, DNV-OS-E301's (Position
    /// Mooring, table of seabed friction) sliding value for wire rope,
    /// within the 0.5–1 of synthetic rope on soil and grass.
    pub friction_coefficient: f64,
    /// Slip speed v_s of the regularised friction [m/s]: below it friction
    /// is viscous, μ F_n/v_s. 0.01 m/s: a rope at rest sees a damping rate
    /// μ g / v_s = 590 1/s, with the dashpot's 2ζω = 600 1/s 1.19 per RK4
    /// step of 1 ms (stable up to 2.78).
    pub slip_speed_m_s: f64,
}

impl Default for Ground {
    fn default() -> Self {
        Self { stiffness_per_mass_n_m_kg: 9e4, damping_ratio: 1.0, friction_coefficient: 0.6, slip_speed_m_s: 0.01 }
    }
}

impl Ground {
    /// No ground contact (the paper's model).
    pub fn none() -> Self {
        Self { stiffness_per_mass_n_m_kg: 0.0, ..Self::default() }
    }
    /// Natural frequency ω of a node on the ground [rad/s].
    pub fn omega_rad_s(&self) -> f64 {
        self.stiffness_per_mass_n_m_kg.sqrt()
    }
    /// Static penetration g/ω² of a node lying on the ground [m] (∞ with no ground).
    pub fn static_penetration_m(&self, gravity_m_s2: f64) -> f64 {
        gravity_m_s2 / self.stiffness_per_mass_n_m_kg
    }
    fn validate(&self) -> Result<(), ParamError> {
        within("ground.stiffness_per_mass_n_m_kg", self.stiffness_per_mass_n_m_kg, limits::GROUND_STIFFNESS_PER_KG)?;
        within("ground.damping_ratio", self.damping_ratio, limits::GROUND_DAMPING)?;
        within("ground.friction_coefficient", self.friction_coefficient, limits::GROUND_FRICTION)?;
        within("ground.slip_speed_m_s", self.slip_speed_m_s, limits::GROUND_SLIP_SPEED_M_S)
    }
}

/// Mean wind (power-law boundary layer) and its onset.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Wind {
    /// Wind speed U_g at and above the gradient height [m/s].
    pub speed_m_s: f64,
    /// Azimuth the wind blows toward [deg] (0: toward +X, i.e. toward winch 1).
    pub direction_deg: f64,
    /// Time at which the wind (mean and gusts) switches on [s].
    pub onset_s: f64,
    /// Power-law exponent α [-] (0.19: rural terrain).
    pub exponent: f64,
    /// Gradient height h_g [m].
    pub gradient_height_m: f64,
}

impl Default for Wind {
    fn default() -> Self {
        Self { speed_m_s: 10.0, direction_deg: 0.0, onset_s: 5.0, exponent: 0.19, gradient_height_m: 500.0 }
    }
}

impl Wind {
    /// Validates the tunable wind values.
    pub fn validate(&self) -> Result<(), ParamError> {
        non_negative("wind.speed_m_s", self.speed_m_s)?;
        if self.speed_m_s > 100.0 {
            return Err(err("wind.speed_m_s", format!("at most 100 m/s, got {}", self.speed_m_s)));
        }
        within("wind.direction_deg", self.direction_deg, limits::ANGLE_DEG)?;
        finite("wind.onset_s", self.onset_s)?;
        within("wind.exponent", self.exponent, limits::WIND_EXPONENT)?;
        within("wind.gradient_height_m", self.gradient_height_m, limits::GRADIENT_HEIGHT_M)
    }
}

/// Von Kármán turbulence, sum of sinusoids, frozen field.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Turbulence {
    /// Gusts on or off.
    pub enabled: bool,
    /// Seed of the random wave numbers and phases (same seed, same gusts).
    pub seed: u64,
    /// Interval between gust samples of the shortest waves at each node [s]
    /// (longer waves are sampled 4, 16 and 64 times less often), between
    /// which the gusts follow cubic pieces in time (see `wind::schedule`);
    /// shortened to whole milliseconds so that the shortest wave (Ω ≈ 4.5
    /// rad/m) turns by at most `forcing::gusts::GUST_TURN_RAD` per interval in the
    /// gradient wind and moves by at most `forcing::gusts::GUST_SHIFT_RAD` past a
    /// node (`Gusts::prepare_step`). 30 ms:
    /// 1.37 rad at 10 m/s; the payload then stays within 0.11 mm of the
    /// continuous field over scenario A (benches/README.md).
    pub sample_interval_s: f64,
}

impl Default for Turbulence {
    fn default() -> Self {
        Self { enabled: true, seed: 1, sample_interval_s: 0.03 }
    }
}

impl Turbulence {
    fn validate(&self) -> Result<(), ParamError> {
        positive("turbulence.sample_interval_s", self.sample_interval_s)?;
        // Finer sampling resolves nothing more and would cost a renewal per sliver step.
        if !(1e-4..=1.0).contains(&self.sample_interval_s) {
            return Err(err("turbulence.sample_interval_s", format!("must be in [1e-4, 1] s, got {}", self.sample_interval_s)));
        }
        Ok(())
    }
}

/// The paper's independent PID loop per winch, on the payload-to-winch distance:
/// l_u = l_ff + payout + k_p (L_d − L) + k_d (L̇_d − L̇) + k_i ∫ (L_d − L) dt,
/// l_ff the feed-forward length (inverse statics at p_d) or, with the
/// feed-forward off, the initial equilibrium's l_u0.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Controller {
    /// Internal controller on (its correction adds to the winch payout input).
    pub enabled: bool,
    /// Feed-forward tether lengths from the inverse statics at the desired
    /// point on (off: the initial lengths, today's law). At a held initial
    /// pointing both give the same lengths, bit for bit.
    pub feed_forward: bool,
    /// Proportional gain k_p [-].
    pub kp: f64,
    /// Integral gain k_i [1/s].
    pub ki: f64,
    /// Derivative gain k_d [s].
    pub kd: f64,
}

impl Default for Controller {
    fn default() -> Self {
        Self { enabled: true, feed_forward: true, kp: 5.0, ki: 5.0, kd: 2.0 }
    }
}

impl Controller {
    /// The paper's scenario-B gains (k_d = 4 s, k_p = 1, k_i = 1 1/s).
    pub fn scenario_b() -> Self {
        Self { enabled: true, feed_forward: true, kp: 1.0, ki: 1.0, kd: 4.0 }
    }
    /// Validates the tunable gains.
    pub fn validate(&self) -> Result<(), ParamError> {
        finite("controller.kp", self.kp)?;
        finite("controller.ki", self.ki)?;
        finite("controller.kd", self.kd)
    }
}

/// Which law the winches follow (`controller.type`); all act on the
/// payload-to-winch distance errors e, ė and ∫e, and all go through the
/// winch limits with anti-windup (`forcing::winch`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum ControllerType {
    /// The paper's independent PID per winch, gains `controller.kp/ki/kd`.
    #[default]
    Pid,
    /// Independent PID with gains scheduled over zenith, designed from the
    /// linear model to keep the heave's damping (`linear::schedule`).
    ScheduledPid,
    /// LQR on the linear model, gain-scheduled over zenith: matrix gains on
    /// every winch's e, ė, ∫e (`linear::schedule`).
    Lqr,
}

impl ControllerType {
    /// Every type, in the order of their FMI codes.
    pub const ALL: [ControllerType; 3] = [ControllerType::Pid, ControllerType::ScheduledPid, ControllerType::Lqr];
    /// Short name.
    pub fn label(self) -> &'static str {
        match self {
            ControllerType::Pid => "PID",
            ControllerType::ScheduledPid => "PID scheduled",
            ControllerType::Lqr => "LQR",
        }
    }
}

/// The design of the model-based laws (fixed: the gains are computed when
/// the model is built).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ControlDesign {
    /// The law.
    pub kind: ControllerType,
    /// Steady wind of the operating point the scheduled PID and the LQR are
    /// designed at [m/s] (toward `wind.direction`): 10 m/s, the paper's.
    pub design_wind_m_s: f64,
    /// Least damping ratio the scheduled PID keeps on the payload's reduced
    /// closed loop (its heave) [-]: 0.2.
    pub heave_damping_ratio: f64,
}

impl Default for ControlDesign {
    fn default() -> Self {
        Self { kind: ControllerType::Pid, design_wind_m_s: 10.0, heave_damping_ratio: 0.2 }
    }
}

impl ControlDesign {
    fn validate(&self) -> Result<(), ParamError> {
        within("controller.design_wind_m_s", self.design_wind_m_s, limits::DESIGN_WIND_M_S)?;
        within("controller.heave_damping_ratio", self.heave_damping_ratio, limits::HEAVE_DAMPING)
    }
}

/// The winches' limits: line speed, power and a minimum tension (see
/// `forcing::winch`). Within them the paper's law sets each tether's length
/// at once, exactly as without them; a limit holds the drum back by an
/// offset (a state per winch) that the drum makes up once free.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct WinchDrive {
    /// Limits on; off: the paper's unlimited law and no offset states.
    pub enabled: bool,
    /// Time in which a drum makes up its offset once no limit holds it [s]
    /// (its catch-up speed is offset / time, within the limits): 1 s.
    pub recovery_time_s: f64,
    /// Largest line speed [m/s]. 2 m/s: 50 kW at 25 kN, the tethers' working
    /// tension (scenario A's PID asks at most 1.3 m/s).
    pub max_speed_m_s: f64,
    /// Largest mechanical power |T·l̇| [kW], motoring or braking: 50 kW, the
    /// 2002 journal follow-up's winches (scenario A's PID asks at most 28 kW).
    pub max_power_kw: f64,
    /// Tension below which the winch reels in [N], at a speed growing to the
    /// largest as the tension falls to 0: 2 kN, a tenth of the tethers'
    /// ~20 kN still-air tension (scenario A stays above 16 kN).
    pub min_tension_n: f64,
}

impl Default for WinchDrive {
    fn default() -> Self {
        Self { enabled: true, recovery_time_s: 1.0, max_speed_m_s: 2.0, max_power_kw: 50.0, min_tension_n: 2000.0 }
    }
}

impl WinchDrive {
    /// The paper's unlimited winch law.
    pub fn off() -> Self {
        Self { enabled: false, ..Self::default() }
    }
    fn validate(&self) -> Result<(), ParamError> {
        within("winch.recovery_time_s", self.recovery_time_s, limits::WINCH_RECOVERY_TIME_S)?;
        within("winch.max_speed_m_s", self.max_speed_m_s, limits::WINCH_SPEED_M_S)?;
        within("winch.max_power_kw", self.max_power_kw, limits::WINCH_POWER_KW)?;
        within("winch.min_tension_n", self.min_tension_n, limits::WINCH_MIN_TENSION_N)
    }
}

/// Integration scheme.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum Method {
    /// The paper's classical fourth-order Runge–Kutta, fixed step.
    #[default]
    Rk4,
    /// ROS2, a two-stage linearly implicit (Rosenbrock-W) scheme with the
    /// cables' axial stiffness in its Jacobian and step-size control to
    /// `solver.tolerance`: its step follows the accuracy, not the stiffest
    /// element, so its cost grows linearly with the number of elements.
    Ros2,
    /// RK4 with an embedded third-order estimate and step-size control to
    /// `solver.tolerance` (explicit: its step stays below the stiffest
    /// element's stability limit, so it suits coarse meshes).
    Rk43,
    /// Bogacki and Shampine's third-order pair with a second-order estimate
    /// and step-size control to `solver.tolerance`: three evaluations a step
    /// against RK4(3)'s four, and a stability limit of 0.61 of RK4(3)'s,
    /// which on the default mesh still allows a 10 ms step.
    Bs32,
}

impl Method {
    /// Every scheme.
    pub const ALL: [Method; 4] = [Method::Rk4, Method::Ros2, Method::Rk43, Method::Bs32];

    /// Short human-readable name.
    pub fn label(self) -> &'static str {
        match self {
            Method::Rk4 => "RK4, fixed step",
            Method::Ros2 => "ROS2, adaptive (W-method)",
            Method::Rk43 => "RK4(3), adaptive explicit",
            Method::Bs32 => "BS3(2), adaptive explicit",
        }
    }
}

/// Integrator settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Solver {
    /// Scheme.
    pub method: Method,
    /// Fixed internal step of RK4 [s] (the paper's 1 ms).
    pub step_s: f64,
    /// Error tolerance per step of the adaptive schemes, absolute, on every
    /// state component in its unit (m, m/s) [-]. With the default, over
    /// scenario A, ROS2 keeps the payload within 0.55 mm of RK4 at 1 ms,
    /// RK4(3) within 3 µm (0.6 µm without turbulence) and BS3(2) within 3 µm
    /// (1.3 µm without).
    pub tolerance: f64,
}

impl Default for Solver {
    fn default() -> Self {
        Self { method: Method::Rk4, step_s: 1e-3, tolerance: 1e-4 }
    }
}

impl Solver {
    fn validate(&self) -> Result<(), ParamError> {
        positive("solver.tolerance", self.tolerance)?;
        if !(1e-12..=1.0).contains(&self.tolerance) {
            return Err(err("solver.tolerance", format!("must be in [1e-12, 1], got {}", self.tolerance)));
        }
        positive("solver.step_s", self.step_s)?;
        // Below 1 µs a simulated second would take over a million steps (and
        // t + h could stop advancing at large t).
        if !(1e-6..=0.1).contains(&self.step_s) {
            return Err(err("solver.step_s", format!("must be in [1e-6, 0.1] s, got {}", self.step_s)));
        }
        Ok(())
    }
}

/// Everything that defines one simulation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Params {
    /// Antenna layout and mesh.
    pub geometry: Geometry,
    /// Tether rope.
    pub tether: Rope,
    /// Leash rope.
    pub leash: Rope,
    /// The receiver sphere at the confluence point.
    pub payload: Sphere,
    /// The aerostat sphere at the top of the leash.
    pub aerostat: Sphere,
    /// Gravity and air.
    pub environment: Environment,
    /// Ground contact.
    pub ground: Ground,
    /// Mean wind.
    pub wind: Wind,
    /// Gusts.
    pub turbulence: Turbulence,
    /// Winch PID.
    pub controller: Controller,
    /// Which law, and the model-based laws' design.
    pub control: ControlDesign,
    /// Winch drives.
    pub winch: WinchDrive,
    /// Integrator.
    pub solver: Solver,
}

impl Default for Params {
    fn default() -> Self {
        Self {
            geometry: Geometry::default(),
            tether: Rope::default(),
            leash: Rope::default(),
            payload: Sphere::payload(),
            aerostat: Sphere::aerostat(),
            environment: Environment::default(),
            ground: Ground::default(),
            wind: Wind::default(),
            turbulence: Turbulence::default(),
            controller: Controller::default(),
            control: ControlDesign::default(),
            winch: WinchDrive::default(),
            solver: Solver::default(),
        }
    }
}

impl Params {
    /// The paper's scenario A: zenith 0, wind 10 m/s toward azimuth 0 from t = 5 s,
    /// gains k_d = 2 s, k_p = 5, k_i = 5 1/s.
    pub fn scenario_a() -> Self {
        Self::default()
    }
    /// The paper's scenario B: zenith 60°, same wind, gains lowered to
    /// k_d = 4 s, k_p = 1, k_i = 1 1/s.
    pub fn scenario_b() -> Self {
        let mut p = Self::default();
        p.geometry.zenith_deg = 60.0;
        p.controller = Controller::scenario_b();
        p
    }

    /// Checks every value for NaN, sign and range; the first problem found is returned.
    pub fn validate(&self) -> Result<(), ParamError> {
        self.geometry.validate()?;
        self.tether.validate("tether")?;
        self.leash.validate("leash")?;
        self.payload.validate("payload", limits::PAYLOAD_DIAMETER_M)?;
        self.aerostat.validate("aerostat", limits::AEROSTAT_DIAMETER_M)?;
        self.environment.validate()?;
        self.ground.validate()?;
        self.wind.validate()?;
        self.turbulence.validate()?;
        self.controller.validate()?;
        self.control.validate()?;
        self.winch.validate()?;
        self.solver.validate()?;
        let g = self.environment.gravity_m_s2;
        let weight = (self.payload.mass_kg + self.aerostat.mass_kg) * g;
        if self.aerostat.buoyancy_n + self.payload.buoyancy_n <= weight {
            return Err(err(
                "aerostat.buoyancy_n",
                format!("the lift must exceed the weight of the spheres ({weight:.0} N) to keep the tethers taut"),
            ));
        }
        Ok(())
    }

    /// Reads a scenario from JSON (missing fields take their defaults) and validates it.
    pub fn from_json(text: &str) -> Result<Self, String> {
        let p: Params = serde_json::from_str(text).map_err(|e| format!("scenario file: {e}"))?;
        p.validate().map_err(|e| e.to_string())?;
        Ok(p)
    }

    /// Writes the scenario as pretty JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("params serialise")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_round_trip_through_json() {
        let p = Params::default();
        p.validate().unwrap();
        assert_eq!(Params::from_json(&p.to_json()).unwrap(), p);
        Params::scenario_b().validate().unwrap();
    }

    #[test]
    fn bad_values_are_named() {
        let mut p = Params::default();
        p.geometry.zenith_deg = 95.0;
        assert_eq!(p.validate().unwrap_err().name, "geometry.zenith_deg");
        let mut p = Params::default();
        p.geometry.leash_length_m = -1.0;
        assert_eq!(p.validate().unwrap_err().name, "geometry.leash_length_m");
        let mut p = Params::default();
        p.geometry.tether_elements = 0;
        assert_eq!(p.validate().unwrap_err().name, "geometry.tether_elements");
        let mut p = Params::default();
        p.tether.youngs_modulus_pa = f64::NAN;
        assert_eq!(p.validate().unwrap_err().name, "tether.youngs_modulus_pa");
        let mut p = Params::default();
        p.aerostat.buoyancy_n = 1000.0;
        assert_eq!(p.validate().unwrap_err().name, "aerostat.buoyancy_n");
        // Regression: a 1e-300 s step or a 1e-13 s gust interval hung fmi2DoStep.
        let mut p = Params::default();
        p.solver.step_s = 1e-300;
        assert_eq!(p.validate().unwrap_err().name, "solver.step_s");
        let mut p = Params::default();
        p.turbulence.sample_interval_s = 1e-13;
        assert_eq!(p.validate().unwrap_err().name, "turbulence.sample_interval_s");
    }

    #[test]
    fn missing_fields_take_defaults() {
        let p = Params::from_json(r#"{"geometry": {"zenith_deg": 30.0}}"#).unwrap();
        assert_eq!(p.geometry.zenith_deg, 30.0);
        assert_eq!(p.geometry.tether_elements, 10);
    }
}
