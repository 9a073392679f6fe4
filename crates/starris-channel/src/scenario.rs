//! Scenario files (TOML/JSON, unknown fields rejected) and their validation into [`ValidScenario`].

use serde::{Deserialize, Serialize};

use crate::error::{ChannelError, Reason};
use crate::objective::{Objective, ObjectiveSpec};
use crate::side::Side;

/// The default scenario of MODEL.md §1 as a commented TOML file (also `scenarios/paper.toml`).
pub const PAPER_SCENARIO_TOML: &str = include_str!("paper.toml");

/// Largest slot count accepted (a guard against typos that would allocate without bound).
pub const MAX_SLOTS: usize = 100_000;
/// Largest element count accepted.
pub const MAX_ELEMENTS: usize = 4_096;
/// Largest user count accepted.
pub const MAX_USERS: usize = 64;
/// Largest |coordinate| of any horizontal position, in metres (100 km).
pub const MAX_COORDINATE_M: f64 = 1e5;
/// Accepted range of the UAV altitude and the surface height, in metres.
pub const HEIGHT_RANGE_M: (f64, f64) = (0.0, 1e4);
/// Accepted range of the UAV's largest step per slot, in metres.
pub const MAX_STEP_RANGE_M: (f64, f64) = (0.0, 1e5);
/// Accepted range of the UAV's power budget, in dBm (1 µW to 1 kW).
pub const MAX_POWER_RANGE_DBM: (f64, f64) = (-30.0, 60.0);
/// Accepted range of the noise power, in dBm.
pub const NOISE_RANGE_DBM: (f64, f64) = (-200.0, 0.0);
/// Accepted range of the path gain at 1 m, in dB.
pub const REFERENCE_GAIN_RANGE_DB: (f64, f64) = (-100.0, 0.0);
/// Accepted range of the extra loss on the direct links, in dB.
pub const DIRECT_LINK_LOSS_RANGE_DB: (f64, f64) = (0.0, 300.0);
/// Accepted range of every path-loss exponent.
pub const EXPONENT_RANGE: (f64, f64) = (1.0, 10.0);
/// Accepted range of the element spacing, in wavelengths.
pub const SPACING_RANGE_WAVELENGTHS: (f64, f64) = (0.0, 10.0);

/// The path-loss exponents of a scenario's three links.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathLossExponents {
    /// o₁, the direct UAV–user link.
    pub uav_user: f64,
    /// o₂, the UAV–surface link.
    pub uav_surface: f64,
    /// o₃, the surface–user link.
    pub surface_user: f64,
}

/// A scenario as written by a user: not yet checked. Call [`Scenario::validate`] to use it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Seed of the ChaCha20 stream that draws the small-scale fading.
    pub seed: u64,
    /// The UAV and its flight.
    pub uav: Uav,
    /// The surface (STAR-RIS or the conventional pair at the same place).
    pub surface: Surface,
    /// Path loss and noise.
    pub propagation: Propagation,
    /// The ground users.
    pub users: Vec<User>,
    /// How the small-scale fading varies over the flight (MODEL.md §1); per slot by default.
    #[serde(default, skip_serializing_if = "FadingModel::is_default")]
    pub fading: FadingModel,
    /// What is maximised and which rates are guaranteed (MODEL.md §9); the letter's sum rate
    /// when absent, and then not written.
    #[serde(default, skip_serializing_if = "ObjectiveSpec::is_default")]
    pub objective: ObjectiveSpec,
}

/// How the small-scale fading h̃ of the direct links varies over the flight.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FadingModel {
    /// `slot` (h̃_kn drawn per user and slot, as the letter writes it) or `flight` (one h̃_k
    /// per user for the whole flight: block fading).
    pub coherence: Coherence,
}

impl FadingModel {
    fn is_default(&self) -> bool {
        *self == FadingModel::default()
    }
}

/// Over how long one fading draw holds.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Coherence {
    /// A new h̃_kn in every slot (the letter's model).
    #[default]
    Slot,
    /// One h̃_k per user, held for the whole flight.
    Flight,
}

/// The UAV, its flight and its power.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Uav {
    /// Number of time slots N (points q_1 … q_{N+1}).
    pub slots: usize,
    /// Flight altitude H.
    pub altitude_m: f64,
    /// Initial horizontal position q_1⁰.
    #[serde(deserialize_with = "point")]
    pub start_m: [f64; 2],
    /// Final horizontal position q_{N+1}⁰.
    #[serde(deserialize_with = "point")]
    pub end_m: [f64; 2],
    /// Largest horizontal move per slot, D.
    pub max_step_m: f64,
    /// Power budget per slot, P_max.
    pub max_power_dbm: f64,
    /// Constrain the trajectory to x ≥ x_R (the reflection side).
    pub stay_on_reflection_side: bool,
}

/// The surface: position of the first element, height, element count and spacing.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Surface {
    /// Horizontal position ω_R of the first element.
    #[serde(deserialize_with = "point")]
    pub position_m: [f64; 2],
    /// Height z_R.
    pub height_m: f64,
    /// Element count M of the STAR-RIS (M/2 per conventional RIS).
    pub elements: usize,
    /// Element spacing d/λ.
    pub spacing_wavelengths: f64,
}

/// Path gain, noise and path-loss exponents.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Propagation {
    /// Path gain ξ at 1 m.
    pub reference_gain_db: f64,
    /// Noise power σ².
    pub noise_dbm: f64,
    /// Path-loss exponent o₁ of the UAV–user (Rayleigh) link.
    pub exponent_uav_user: f64,
    /// Path-loss exponent o₂ of the UAV–surface (LoS) link.
    pub exponent_uav_surface: f64,
    /// Path-loss exponent o₃ of the surface–user (LoS) link.
    pub exponent_surface_user: f64,
    /// An extra blockage or penetration loss on every UAV–user direct link, in dB (≥ 0;
    /// default 0): h_kn = √(ξ 10^(−L/10) / d^{o₁}) h̃_kn.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub direct_link_loss_db: f64,
    /// Whether the UAV–user direct links exist at all (default true); `false` sets h_kn = 0.
    #[serde(default = "yes", skip_serializing_if = "is_true")]
    pub direct_link: bool,
}

fn is_zero(value: &f64) -> bool {
    *value == 0.0
}

fn yes() -> bool {
    true
}

fn is_true(value: &bool) -> bool {
    *value
}

/// One ground user.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct User {
    /// A unique, non-empty name used in reports.
    pub name: String,
    /// Which space of the surface the user is in; must agree with the position.
    pub side: Side,
    /// Horizontal position ω_k (users are on the ground, z = 0).
    #[serde(deserialize_with = "point")]
    pub position_m: [f64; 2],
}

/// Reads a horizontal point `[x, y]` and refuses any other length (TOML readers otherwise drop
/// a third value silently).
fn point<'de, D: serde::Deserializer<'de>>(deserializer: D) -> Result<[f64; 2], D::Error> {
    let values = Vec::<f64>::deserialize(deserializer)?;
    match values[..] {
        [x, y] => Ok([x, y]),
        _ => Err(serde::de::Error::invalid_length(values.len(), &"a point [x, y] in metres")),
    }
}

impl Scenario {
    /// The default scenario of MODEL.md §1 (the letter's setup and the project's choices).
    pub fn paper() -> Scenario {
        // The embedded file is checked by this crate's tests; failing here is a build defect.
        Scenario::from_toml(PAPER_SCENARIO_TOML).expect("the embedded paper scenario parses")
    }

    /// A small variant of [`Scenario::paper`] for examples and end-to-end tests that must run in
    /// about a second: N = 6 slots over a 100 m flight (x = 10, y from −50 to 50), M = 8
    /// elements, and the paper's first three users (R1, R2 on the reflection side, T1 on the
    /// transmission side). Everything else is the paper's.
    pub fn small() -> Scenario {
        let mut s = Scenario::paper();
        s.uav.slots = 6;
        s.uav.start_m = [10.0, -50.0];
        s.uav.end_m = [10.0, 50.0];
        s.surface.elements = 8;
        s.users.truncate(3);
        s
    }

    /// Reads a scenario from TOML. Syntax errors, missing and unknown fields are `Parse` errors.
    pub fn from_toml(text: &str) -> Result<Scenario, ChannelError> {
        toml::from_str(text).map_err(|e| ChannelError::Parse { message: e.to_string() })
    }

    /// Reads a scenario from JSON, with the same rules as [`Scenario::from_toml`].
    pub fn from_json(text: &str) -> Result<Scenario, ChannelError> {
        let mut reader = serde_json::Deserializer::from_str(text);
        let scenario: Scenario = serde_path_to_error::deserialize(&mut reader).map_err(|e| {
            let path = e.path().to_string();
            let message = e.into_inner().to_string();
            ChannelError::Parse {
                message: if path == "." { message } else { format!("{path}: {message}") },
            }
        })?;
        reader.end().map_err(|e| ChannelError::Parse { message: e.to_string() })?;
        Ok(scenario)
    }

    /// Writes the scenario as TOML (without the comments of the paper file).
    pub fn to_toml(&self) -> String {
        // Every field is a plain number, string, bool or array: serialisation cannot fail.
        toml::to_string(self).expect("a scenario always serialises to TOML")
    }

    /// Checks every field and returns the only scenario type the rest of the workspace accepts.
    pub fn validate(self) -> Result<ValidScenario, ChannelError> {
        validate(&self)?;
        let objective = self.objective.validate(self.users.len())?;
        let dbm_to_w = |dbm: f64| 10f64.powf((dbm - 30.0) / 10.0);
        Ok(ValidScenario {
            reference_gain: 10f64.powf(self.propagation.reference_gain_db / 10.0),
            noise_w: dbm_to_w(self.propagation.noise_dbm),
            max_power_w: dbm_to_w(self.uav.max_power_dbm),
            objective,
            raw: self,
        })
    }
}

fn finite(field: &str, value: f64) -> Result<f64, ChannelError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(ChannelError::invalid(field, Reason::NotFinite { value }))
    }
}

fn positive(field: &str, value: f64) -> Result<f64, ChannelError> {
    finite(field, value)?;
    if value > 0.0 {
        Ok(value)
    } else {
        Err(ChannelError::invalid(field, Reason::NotPositive { value }))
    }
}

fn non_negative(field: &str, value: f64) -> Result<f64, ChannelError> {
    finite(field, value)?;
    if value >= 0.0 {
        Ok(value)
    } else {
        Err(ChannelError::invalid(field, Reason::Negative { value }))
    }
}

/// A finite `value` in `[min, max]` (a `min` of 0 is exclusive where `positive`, as for
/// heights of the UAV and step lengths).
fn within(field: &str, value: f64, (min, max): (f64, f64)) -> Result<f64, ChannelError> {
    finite(field, value)?;
    if (min..=max).contains(&value) {
        Ok(value)
    } else {
        Err(ChannelError::invalid(field, Reason::OutsideRange { value, min, max }))
    }
}

fn finite_point(field: &str, point: [f64; 2]) -> Result<[f64; 2], ChannelError> {
    for (axis, value) in ["0", "1"].into_iter().zip(point) {
        within(&format!("{field}.{axis}"), value, (-MAX_COORDINATE_M, MAX_COORDINATE_M))?;
    }
    Ok(point)
}

fn count(field: &str, value: usize, max: usize) -> Result<usize, ChannelError> {
    match value {
        0 => Err(ChannelError::invalid(field, Reason::Zero)),
        v if v > max => Err(ChannelError::invalid(field, Reason::TooLarge { value: v, max })),
        v => Ok(v),
    }
}

fn validate(s: &Scenario) -> Result<(), ChannelError> {
    let slots = count("uav.slots", s.uav.slots, MAX_SLOTS)?;
    let altitude_m = positive("uav.altitude_m", s.uav.altitude_m)?;
    within("uav.altitude_m", altitude_m, HEIGHT_RANGE_M)?;
    let start = finite_point("uav.start_m", s.uav.start_m)?;
    let end = finite_point("uav.end_m", s.uav.end_m)?;
    let max_step_m = positive("uav.max_step_m", s.uav.max_step_m)?;
    within("uav.max_step_m", max_step_m, MAX_STEP_RANGE_M)?;
    within("uav.max_power_dbm", s.uav.max_power_dbm, MAX_POWER_RANGE_DBM)?;

    let surface = finite_point("surface.position_m", s.surface.position_m)?;
    let height_m = non_negative("surface.height_m", s.surface.height_m)?;
    within("surface.height_m", height_m, HEIGHT_RANGE_M)?;
    if altitude_m <= height_m {
        return Err(ChannelError::invalid(
            "uav.altitude_m",
            Reason::NotAbove { value: altitude_m, bound: height_m },
        ));
    }
    // An odd M is refused for the conventional pair only, when its model is built.
    count("surface.elements", s.surface.elements, MAX_ELEMENTS)?;
    let spacing = positive("surface.spacing_wavelengths", s.surface.spacing_wavelengths)?;
    within("surface.spacing_wavelengths", spacing, SPACING_RANGE_WAVELENGTHS)?;

    let p = &s.propagation;
    within("propagation.reference_gain_db", p.reference_gain_db, REFERENCE_GAIN_RANGE_DB)?;
    within("propagation.noise_dbm", p.noise_dbm, NOISE_RANGE_DBM)?;
    within("propagation.exponent_uav_user", p.exponent_uav_user, EXPONENT_RANGE)?;
    within("propagation.exponent_uav_surface", p.exponent_uav_surface, EXPONENT_RANGE)?;
    within("propagation.exponent_surface_user", p.exponent_surface_user, EXPONENT_RANGE)?;
    within("propagation.direct_link_loss_db", p.direct_link_loss_db, DIRECT_LINK_LOSS_RANGE_DB)?;

    // The UAV's endpoints lie on the reflection side: that side is defined as the UAV's.
    for (field, point) in [("uav.start_m", start), ("uav.end_m", end)] {
        let offset_m = point[0] - surface[0];
        if offset_m < 0.0 {
            return Err(ChannelError::invalid(field, Reason::NotOnReflectionSide { offset_m }));
        }
    }
    let needed_m = distance(start, end) / slots as f64;
    if max_step_m < needed_m {
        return Err(ChannelError::invalid(
            "uav.max_step_m",
            Reason::EndUnreachable { max_step_m, needed_m },
        ));
    }

    count("users", s.users.len(), MAX_USERS)?;
    for (k, user) in s.users.iter().enumerate() {
        if user.name.trim().is_empty() {
            return Err(ChannelError::invalid(format!("users[{k}].name"), Reason::Empty));
        }
        let field = format!("users[{k}].position_m");
        let position = finite_point(&field, user.position_m)?;
        let offset_m = position[0] - surface[0];
        let actual = if offset_m > 0.0 {
            Side::Reflection
        } else if offset_m < 0.0 {
            Side::Transmission
        } else {
            return Err(ChannelError::invalid(field, Reason::OnSurfacePlane));
        };
        if actual != user.side {
            return Err(ChannelError::invalid(
                format!("users[{k}].side"),
                Reason::WrongSide { label: user.side, actual, offset_m },
            ));
        }
        for (other, earlier) in s.users[..k].iter().enumerate() {
            if earlier.position_m == user.position_m {
                return Err(ChannelError::invalid(field, Reason::SamePosition { other }));
            }
            if earlier.name == user.name {
                return Err(ChannelError::invalid(
                    format!("users[{k}].name"),
                    Reason::SameName { other },
                ));
            }
        }
        if s.surface.height_m == 0.0 && position == surface {
            return Err(ChannelError::invalid(field, Reason::ZeroDistance));
        }
    }
    Ok(())
}

/// Euclidean distance of two horizontal points in metres.
pub fn distance(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// A scenario whose every field has been checked; the only scenario type the workspace accepts.
///
/// It can only be made by [`Scenario::validate`]; it serialises as the scenario it came from.
#[derive(Debug, Clone, PartialEq)]
pub struct ValidScenario {
    raw: Scenario,
    reference_gain: f64,
    noise_w: f64,
    max_power_w: f64,
    objective: Objective,
}

impl Serialize for ValidScenario {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        self.raw.serialize(serializer)
    }
}

impl ValidScenario {
    /// The scenario as written.
    pub fn scenario(&self) -> &Scenario {
        &self.raw
    }
    /// The factor on every direct link's amplitude: √(10^(−L/10)), or 0 without direct links.
    pub fn direct_link_amplitude(&self) -> f64 {
        let p = &self.raw.propagation;
        if p.direct_link { 10f64.powf(-p.direct_link_loss_db / 20.0) } else { 0.0 }
    }
    /// How the fading varies over the flight.
    pub fn coherence(&self) -> Coherence {
        self.raw.fading.coherence
    }
    /// The checked objective and guarantees.
    pub fn objective(&self) -> &Objective {
        &self.objective
    }
    /// Number of slots N.
    pub fn slots(&self) -> usize {
        self.raw.uav.slots
    }
    /// Number of users K.
    pub fn users(&self) -> usize {
        self.raw.users.len()
    }
    /// Element count M of the STAR-RIS.
    pub fn elements(&self) -> usize {
        self.raw.surface.elements
    }
    /// Side of user `k`.
    pub fn side(&self, k: usize) -> Side {
        self.raw.users[k].side
    }
    /// Horizontal position of user `k` in metres.
    pub fn user_position_m(&self, k: usize) -> [f64; 2] {
        self.raw.users[k].position_m
    }
    /// Horizontal position ω_R of the surface's first element in metres.
    pub fn surface_position_m(&self) -> [f64; 2] {
        self.raw.surface.position_m
    }
    /// Height z_R of the surface in metres.
    pub fn surface_height_m(&self) -> f64 {
        self.raw.surface.height_m
    }
    /// UAV altitude H in metres.
    pub fn altitude_m(&self) -> f64 {
        self.raw.uav.altitude_m
    }
    /// Start point q_1⁰ in metres.
    pub fn start_m(&self) -> [f64; 2] {
        self.raw.uav.start_m
    }
    /// End point q_{N+1}⁰ in metres.
    pub fn end_m(&self) -> [f64; 2] {
        self.raw.uav.end_m
    }
    /// Largest move per slot D in metres.
    pub fn max_step_m(&self) -> f64 {
        self.raw.uav.max_step_m
    }
    /// Whether the trajectory must keep x ≥ x_R.
    pub fn stay_on_reflection_side(&self) -> bool {
        self.raw.uav.stay_on_reflection_side
    }
    /// Power budget per slot P_max in watts.
    pub fn max_power_w(&self) -> f64 {
        self.max_power_w
    }
    /// Noise power σ² in watts.
    pub fn noise_w(&self) -> f64 {
        self.noise_w
    }
    /// Path gain ξ at 1 m (linear).
    pub fn reference_gain(&self) -> f64 {
        self.reference_gain
    }
    /// The path-loss exponents o₁, o₂, o₃.
    pub fn exponents(&self) -> PathLossExponents {
        let p = &self.raw.propagation;
        PathLossExponents {
            uav_user: p.exponent_uav_user,
            uav_surface: p.exponent_uav_surface,
            surface_user: p.exponent_surface_user,
        }
    }
    /// Element spacing d/λ.
    pub fn spacing_wavelengths(&self) -> f64 {
        self.raw.surface.spacing_wavelengths
    }
    /// The fading seed.
    pub fn seed(&self) -> u64 {
        self.raw.seed
    }
    /// Step per slot of the straight line at uniform speed, ‖q_{N+1}⁰ − q_1⁰‖ / N, in metres.
    pub fn straight_line_step_m(&self) -> f64 {
        distance(self.start_m(), self.end_m()) / self.slots() as f64
    }
}
