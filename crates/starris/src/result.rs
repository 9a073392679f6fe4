//! The result of a run, `starris-result/1`: every decision variable and the fading, so that
//! anyone can recompute every rate (docs/results.md documents it field by field).

use serde::{Deserialize, Serialize};
use starris_channel::{
    ChannelModel, DecodingOrder, Fading, ObjectiveKind, Scenario, Side, SlotCoefficients,
    SlotDecision, Standing, SurfaceKind, Termination, ValidScenario, evaluate_rates,
    flight_rates_bps_hz,
};

use crate::error::StarrisError;
use crate::record::BlockRecord;
use crate::scheme::Scheme;
use crate::settings::JointSettings;

/// The value of the `format` field.
pub const RESULT_FORMAT: &str = "starris-result/1";

/// The coefficients of one side in one slot: u_m = √β_m · e^{jθ_m}.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SideCoefficients {
    /// Energy fractions β_m ∈ [0, 1].
    pub beta: Vec<f64>,
    /// Phases θ_m in radians, in [0, 2π).
    pub theta_rad: Vec<f64>,
}

/// One slot of a result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SlotRecord {
    /// The decoding order, user indices weakest first.
    pub order: Vec<usize>,
    /// Power per user in watts.
    pub power_w: Vec<f64>,
    /// Coefficients serving the reflection side; absent without a surface.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reflection: Option<SideCoefficients>,
    /// Coefficients serving the transmission side; absent without a surface.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub transmission: Option<SideCoefficients>,
    /// R_kn per user in bit/s/Hz.
    pub rate_bps_hz: Vec<f64>,
}

/// Wall times of a run, in seconds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Timings {
    /// The whole run.
    pub total_s: f64,
    /// All beamforming blocks.
    pub beamforming_s: f64,
    /// All trajectory blocks.
    pub trajectory_s: f64,
    /// All power blocks.
    pub power_s: f64,
}

/// How a run ends on its objective, when that is not the letter's sum rate (MODEL.md §9); the
/// kind, weights and guarantees are the scenario's `objective` section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectiveOutcome {
    /// What was maximised (the scenario's `objective.kind`).
    pub kind: ObjectiveKind,
    /// Its value at the result.
    pub value: f64,
    /// Its value at the initial point.
    pub initial_value: f64,
    /// R̄_k = (1/N) Σ_n R_kn per user, bit/s/Hz.
    pub flight_rates_bps_hz: Vec<f64>,
    /// The guarantees' total shortfall, bit/s/Hz (flight average; 0 when every one holds).
    pub shortfall_bps_hz: f64,
    /// The users with a guarantee unmet, by index.
    pub unmet_users: Vec<usize>,
}

/// A finished run: what [`crate::JointOptimiser::run`] returns and `starris run` writes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunResult {
    /// Always [`RESULT_FORMAT`].
    pub format: String,
    /// The version of the `starris` crate that wrote it.
    pub version: String,
    /// The scheme.
    pub scheme: Scheme,
    /// The scenario, as validated.
    pub scenario: Scenario,
    /// The settings of the run.
    pub settings: JointSettings,
    /// The fading realisation h̃ as `[user][slot] = [re, im]`.
    pub fading: Vec<Vec<[f64; 2]>>,
    /// The N + 1 trajectory points q_1 … q_{N+1} as `[x, y]` in metres.
    pub trajectory_m: Vec<[f64; 2]>,
    /// One entry per slot n = 1…N.
    pub slots: Vec<SlotRecord>,
    /// Σ_n Σ_k R_kn in bit/s/Hz.
    pub objective_bps_hz: f64,
    /// The objective divided by N (what Fig. 2(a) plots).
    pub average_sum_rate_bps_hz: f64,
    /// The objective at the initial point.
    pub initial_objective_bps_hz: f64,
    /// How the outer loop ended: `converged`, `iteration-limit`, or `guarantees-unmet` (a
    /// rate guarantee does not hold: not a solution, and `starris run` does not write it).
    pub status: Termination,
    /// Outer iterations run.
    pub outer_iterations: usize,
    /// Slots whose decoding order was re-sorted at the start of each outer iteration.
    pub resorted_slots: Vec<usize>,
    /// Every block of every outer iteration.
    pub trace: Vec<BlockRecord>,
    /// Wall times.
    pub timings: Timings,
    /// The run's own objective, when it is not the letter's sum rate.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub objective: Option<ObjectiveOutcome>,
}

/// What [`RunResult::assemble`] is built from.
pub(crate) struct Assembly<'a> {
    pub(crate) model: &'a ChannelModel,
    pub(crate) scheme: Scheme,
    pub(crate) settings: JointSettings,
    pub(crate) trajectory_m: &'a [[f64; 2]],
    pub(crate) decisions: &'a [SlotDecision],
    pub(crate) initial_objective_bps_hz: f64,
    pub(crate) initial_standing: &'a Standing,
    pub(crate) status: Termination,
    pub(crate) outer_iterations: usize,
    pub(crate) resorted_slots: Vec<usize>,
    pub(crate) trace: Vec<BlockRecord>,
    pub(crate) timings: Timings,
}

impl ObjectiveOutcome {
    /// The outcome of rates `[slot][user]` on the scenario's objective.
    pub fn of(scenario: &ValidScenario, rates_bps_hz: &[Vec<f64>], initial_value: f64) -> Self {
        let objective = scenario.objective();
        let standing = objective.standing(rates_bps_hz);
        let flight_rates_bps_hz = flight_rates_bps_hz(rates_bps_hz, scenario.users());
        let users = scenario.users();
        let unmet_users = (0..users)
            .filter(|&k| {
                standing.shortfalls_bps_hz.iter().skip(k).step_by(users.max(1)).any(|&s| s > 0.0)
            })
            .collect();
        ObjectiveOutcome {
            kind: objective.kind(),
            value: standing.value,
            initial_value,
            flight_rates_bps_hz,
            shortfall_bps_hz: standing.shortfall_bps_hz,
            unmet_users,
        }
    }
}

fn all_finite(mut values: impl Iterator<Item = f64>) -> bool {
    values.all(f64::is_finite)
}

fn side_record(coefficients: &SlotCoefficients, side: Side) -> SideCoefficients {
    SideCoefficients { beta: coefficients.beta(side), theta_rad: coefficients.theta_rad(side) }
}

impl RunResult {
    /// Builds the record; its rates are computed from the stored (β, θ) form of the
    /// coefficients, so that the file agrees with itself to the last bit.
    pub(crate) fn assemble(a: Assembly<'_>) -> Result<RunResult, StarrisError> {
        let has_surface = a.model.kind() != SurfaceKind::NoSurface;
        let mut slots: Vec<SlotRecord> = a
            .decisions
            .iter()
            .map(|d| SlotRecord {
                order: d.order.as_slice().to_vec(),
                power_w: d.powers_w.clone(),
                reflection: has_surface.then(|| side_record(&d.coefficients, Side::Reflection)),
                transmission: has_surface.then(|| side_record(&d.coefficients, Side::Transmission)),
                rate_bps_hz: Vec::new(),
            })
            .collect();
        let mut result = RunResult {
            format: RESULT_FORMAT.to_owned(),
            version: env!("CARGO_PKG_VERSION").to_owned(),
            scheme: a.scheme,
            scenario: a.model.scenario().scenario().clone(),
            settings: a.settings,
            fading: a.model.fading().to_nested(),
            trajectory_m: a.trajectory_m.to_vec(),
            slots: Vec::new(),
            objective_bps_hz: f64::NAN,
            average_sum_rate_bps_hz: f64::NAN,
            initial_objective_bps_hz: a.initial_objective_bps_hz,
            status: a.status,
            outer_iterations: a.outer_iterations,
            resorted_slots: a.resorted_slots,
            trace: a.trace,
            timings: a.timings,
            objective: None,
        };
        result.slots = std::mem::take(&mut slots);
        let stored = result.decisions(a.model.scenario())?;
        let report = evaluate_rates(a.model, &result.trajectory_m, &stored)?;
        for (slot, rates) in result.slots.iter_mut().zip(&report.rate_bps_hz) {
            slot.rate_bps_hz.clone_from(rates);
        }
        result.objective_bps_hz = report.objective_bps_hz;
        result.average_sum_rate_bps_hz = report.average_sum_rate_bps_hz;
        let objective = a.model.scenario().objective();
        if !objective.is_letters() {
            result.objective = Some(ObjectiveOutcome::of(
                a.model.scenario(),
                &report.rate_bps_hz,
                a.initial_standing.value,
            ));
        }
        Ok(result)
    }

    /// The rates `[slot][user]` as stored.
    pub fn rates_bps_hz(&self) -> Vec<Vec<f64>> {
        self.slots.iter().map(|s| s.rate_bps_hz.clone()).collect()
    }

    /// The first field holding a NaN or an infinity, which JSON cannot carry.
    fn first_non_finite(&self) -> Option<String> {
        let scalars = [
            ("objective_bps_hz", self.objective_bps_hz),
            ("average_sum_rate_bps_hz", self.average_sum_rate_bps_hz),
            ("initial_objective_bps_hz", self.initial_objective_bps_hz),
            ("timings.total_s", self.timings.total_s),
        ];
        if let Some((name, _)) = scalars.iter().find(|(_, v)| !v.is_finite()) {
            return Some((*name).to_owned());
        }
        if let Some(o) = &self.objective {
            let values = [o.value, o.initial_value, o.shortfall_bps_hz];
            if !all_finite(values.into_iter().chain(o.flight_rates_bps_hz.iter().copied())) {
                return Some("objective".to_owned());
            }
        }
        if !all_finite(self.fading.iter().flatten().flatten().copied()) {
            return Some("fading".to_owned());
        }
        if !all_finite(self.trajectory_m.iter().flatten().copied()) {
            return Some("trajectory_m".to_owned());
        }
        for (n, slot) in self.slots.iter().enumerate() {
            let sides = [&slot.reflection, &slot.transmission];
            let coefficients =
                sides.into_iter().flatten().flat_map(|c| c.beta.iter().chain(&c.theta_rad));
            let values = slot.power_w.iter().chain(&slot.rate_bps_hz).chain(coefficients);
            if !all_finite(values.copied()) {
                return Some(format!("slots[{n}]"));
            }
        }
        self.trace
            .iter()
            .position(|b| {
                let own = b.objective.map_or([0.0; 4], |o| {
                    [
                        o.value_before,
                        o.value_after,
                        o.shortfall_before_bps_hz,
                        o.shortfall_after_bps_hz,
                    ]
                });
                !all_finite(
                    [b.objective_before_bps_hz, b.objective_after_bps_hz].into_iter().chain(own),
                )
            })
            .map(|i| format!("trace[{i}]"))
    }

    /// Serialises the result as pretty JSON (floats round-trip exactly). A NaN or infinite value,
    /// which JSON cannot hold, is refused with its field named instead of being written as null.
    pub fn to_json(&self) -> Result<String, StarrisError> {
        if let Some(field) = self.first_non_finite() {
            return Err(StarrisError::result(field, "not a finite number"));
        }
        let text = serde_json::to_string_pretty(self)
            .map_err(|e| StarrisError::result("(file)", e.to_string()))?;
        Ok(text + "\n")
    }

    /// Reads a result, refusing other formats and unknown fields.
    pub fn from_json(text: &str) -> Result<RunResult, StarrisError> {
        let value: serde_json::Value = serde_json::from_str(text)
            .map_err(|e| StarrisError::result("(file)", e.to_string()))?;
        match value.get("format").and_then(|f| f.as_str()) {
            Some(RESULT_FORMAT) => {}
            Some(other) => {
                return Err(StarrisError::result(
                    "format",
                    format!("`{other}` is not `{RESULT_FORMAT}`"),
                ));
            }
            None => return Err(StarrisError::result("format", "missing")),
        }
        // Typed from the text itself, not from the value above: duplicate keys are refused at
        // every level, and errors name the field's path.
        let mut reader = serde_json::Deserializer::from_str(text);
        let result: RunResult = serde_path_to_error::deserialize(&mut reader).map_err(|e| {
            let path = e.path().to_string();
            let field = if path == "." { "(file)".to_owned() } else { path };
            StarrisError::result(field, e.into_inner().to_string())
        })?;
        Ok(result)
    }

    /// The stored fading realisation.
    pub fn fading(&self) -> Result<Fading, StarrisError> {
        Ok(Fading::from_nested(&self.fading)?)
    }

    /// Rebuilds the per-slot decisions from the stored orders, powers and (β, θ), checking
    /// their shapes against `scenario` and the scheme's surface.
    pub fn decisions(&self, scenario: &ValidScenario) -> Result<Vec<SlotDecision>, StarrisError> {
        let kind = self.scheme.surface();
        let per_side = kind.elements_per_side(scenario.elements());
        let users = scenario.users();
        if self.slots.len() != scenario.slots() {
            return Err(StarrisError::result(
                "slots",
                format!(
                    "{} entries, the scenario has {} slots",
                    self.slots.len(),
                    scenario.slots()
                ),
            ));
        }
        self.slots
            .iter()
            .enumerate()
            .map(|(n, slot)| {
                let order =
                    DecodingOrder::from_indices(slot.order.clone(), users).map_err(|e| {
                        StarrisError::result(format!("slots[{n}].order"), e.to_string())
                    })?;
                if slot.power_w.len() != users {
                    return Err(StarrisError::result(
                        format!("slots[{n}].power_w"),
                        format!("{} entries for {users} users", slot.power_w.len()),
                    ));
                }
                let side = |record: &Option<SideCoefficients>, name: &str| {
                    let field = format!("slots[{n}].{name}");
                    match record {
                        None if per_side == 0 => Ok((Vec::new(), Vec::new())),
                        None => Err(StarrisError::result(field, "missing")),
                        Some(_) if per_side == 0 => {
                            Err(StarrisError::result(field, "present without a surface"))
                        }
                        Some(r) if r.beta.len() != per_side || r.theta_rad.len() != per_side => {
                            Err(StarrisError::result(
                                field,
                                format!("beta and theta_rad need {per_side} entries each"),
                            ))
                        }
                        Some(r) => Ok((r.beta.clone(), r.theta_rad.clone())),
                    }
                };
                let (br, tr) = side(&slot.reflection, "reflection")?;
                let (bt, tt) = side(&slot.transmission, "transmission")?;
                Ok(SlotDecision {
                    coefficients: SlotCoefficients::from_polar((&br, &tr), (&bt, &tt)),
                    powers_w: slot.power_w.clone(),
                    order,
                })
            })
            .collect()
    }
}
