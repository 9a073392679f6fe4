//! Independent evaluation of a result: every gain and rate recomputed from the stored decision
//! variables and fading with the channel model alone (no optimiser), and every constraint checked.

use serde::{Deserialize, Serialize};
use starris_channel::{
    Block, ChannelModel, Fading, Normalisation, SlotDecision, Termination, ValidScenario,
    evaluate_rates, trajectory_violation,
};

use crate::error::StarrisError;
use crate::initial::initial_point;
use crate::record::BlockRecord;
use crate::result::{RunResult, SideCoefficients};

/// Tolerance on trajectory constraints, metres.
pub const TRAJECTORY_TOLERANCE_M: f64 = 1e-6;
/// Tolerance on coefficient constraints (β ranges, β^r + β^t = 1, modes, unit modulus).
pub const COEFFICIENT_TOLERANCE: f64 = 1e-9;
/// Tolerance on the power constraints, relative to P_max.
pub const POWER_TOLERANCE: f64 = 1e-9;
/// Tolerance on the gain order (7h), relative to the slot's largest gain.
pub const GAIN_ORDER_TOLERANCE: f64 = 1e-9;
/// Largest accepted difference between a stored and a recomputed rate, bit/s/Hz.
pub const RATE_TOLERANCE_BPS_HZ: f64 = 1e-9;

/// One check of an evaluation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Check {
    /// What is checked.
    pub name: String,
    /// The largest violation or difference found (0 when it holds exactly).
    pub value: f64,
    /// The largest accepted value.
    pub tolerance: f64,
    /// Whether `value ≤ tolerance` (false for NaN).
    pub passed: bool,
    /// Where the largest violation is, when the check locates one (`slot 7`, a scenario field).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub detail: Option<String>,
}

/// The outcome of [`evaluate`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Evaluation {
    /// Whether every check passed.
    pub passed: bool,
    /// Every check, in a fixed order.
    pub checks: Vec<Check>,
    /// Σ_n Σ_k R_kn recomputed.
    pub objective_bps_hz: f64,
    /// The recomputed objective divided by N.
    pub average_sum_rate_bps_hz: f64,
}

impl Evaluation {
    /// The largest `value / tolerance` over the checks (≤ 1 when all pass).
    pub fn worst_ratio(&self) -> f64 {
        self.checks
            .iter()
            .map(|c| if c.value.is_nan() { f64::INFINITY } else { c.value / c.tolerance })
            .fold(0.0, f64::max)
    }
}

/// `max` that lets NaN through (a NaN anywhere makes the check fail).
/// The slot (from 0) with the largest of `per_slot`, when it is a violation (positive or NaN).
fn worst_slot(per_slot: &[f64]) -> Option<String> {
    let mut found: Option<(usize, f64)> = None;
    for (n, &v) in per_slot.iter().enumerate() {
        let larger = match found {
            None => v.is_nan() || v > 0.0,
            Some((_, best)) => !best.is_nan() && (v.is_nan() || v > best),
        };
        if larger {
            found = Some((n, v));
        }
    }
    found.map(|(n, _)| format!("slot {n}"))
}

/// The first field (dotted path) in which two scenarios differ, with both values.
fn first_difference(result: &serde_json::Value, scenario: &serde_json::Value) -> Option<String> {
    fn walk(a: &serde_json::Value, b: &serde_json::Value, path: &str) -> Option<String> {
        let join =
            |key: &str| if path.is_empty() { key.to_owned() } else { format!("{path}.{key}") };
        match (a, b) {
            (serde_json::Value::Object(x), serde_json::Value::Object(y)) => {
                let keys: std::collections::BTreeSet<&String> = x.keys().chain(y.keys()).collect();
                keys.into_iter().find_map(|k| match (x.get(k), y.get(k)) {
                    (Some(u), Some(v)) => walk(u, v, &join(k)),
                    _ => Some(join(k)),
                })
            }
            (serde_json::Value::Array(x), serde_json::Value::Array(y)) if x.len() == y.len() => x
                .iter()
                .zip(y)
                .enumerate()
                .find_map(|(i, (u, v))| walk(u, v, &join(&i.to_string()))),
            _ if a == b => None,
            _ => Some(format!(
                "{}: {b} in the scenario, {a} in the result",
                if path.is_empty() { "scenario" } else { path }
            )),
        }
    }
    walk(result, scenario, "")
}

fn worst(values: impl IntoIterator<Item = f64>) -> f64 {
    values
        .into_iter()
        .fold(0.0, |acc, v| if v.is_nan() || acc.is_nan() { f64::NAN } else { acc.max(v) })
}

/// Distance of β outside [0, 1] and of θ outside [0, 2π], NaN for non-finite values.
fn raw_coefficient_violation(side: &SideCoefficients) -> f64 {
    let outside = |v: f64, high: f64| {
        if v.is_finite() { (v - high).max(-v).max(0.0) } else { f64::NAN }
    };
    worst(
        side.beta
            .iter()
            .map(|&b| outside(b, 1.0))
            .chain(side.theta_rad.iter().map(|&t| outside(t, std::f64::consts::TAU))),
    )
}

/// Recomputes a result against `scenario` and checks every constraint of problem P (7b–7i)
/// plus the reflection side, the fading against the scenario's seed and the stored rates.
/// Structural faults (wrong lengths, a non-permutation order, missing coefficients) are errors;
/// everything measurable is a [`Check`].
pub fn evaluate(scenario: &ValidScenario, result: &RunResult) -> Result<Evaluation, StarrisError> {
    let slots = scenario.slots();
    let difference = same_users_and_slots(scenario, result)?;
    if result.trajectory_m.len() != slots + 1 {
        return Err(StarrisError::result(
            "trajectory_m",
            format!("{} points, the scenario needs {}", result.trajectory_m.len(), slots + 1),
        ));
    }
    let fading = result.fading()?;
    let kind = result.scheme.surface();
    let model = ChannelModel::new(scenario, kind, &fading, Normalisation::NoiseNormalised)?;
    let decisions = result.decisions(scenario)?;
    let mut checks = Vec::new();
    let mut check = |name: &str, value: f64, tolerance: f64| {
        let passed = value <= tolerance;
        checks.push(Check { name: name.to_owned(), value, tolerance, passed, detail: None });
    };

    check("scenario matches", f64::from(u8::from(&result.scenario != scenario.scenario())), 0.0);
    let drawn = Fading::for_scenario(scenario);
    let fading_difference = worst((0..scenario.users()).flat_map(|k| {
        let (fading, drawn) = (&fading, &drawn);
        (0..slots).map(move |n| (fading.get(k, n) - drawn.get(k, n)).norm())
    }));
    check("fading matches the seed", fading_difference, 0.0);

    let v = trajectory_violation(scenario, &result.trajectory_m);
    let finite = result.trajectory_m.iter().flatten().all(|x| x.is_finite());
    let or_nan = |x: f64| if finite { x } else { f64::NAN };
    check("endpoints (7b), m", or_nan(v.endpoints_m), TRAJECTORY_TOLERANCE_M);
    check("step length (7c), m", or_nan(v.step_m), TRAJECTORY_TOLERANCE_M);
    check("reflection side, m", or_nan(v.side_m), TRAJECTORY_TOLERANCE_M);

    let raw = worst(result.slots.iter().flat_map(|s| {
        [&s.reflection, &s.transmission].into_iter().flatten().map(raw_coefficient_violation)
    }));
    let kind_rules = decisions
        .iter()
        .map(|d| d.coefficients.largest_violation(kind, scenario.elements()))
        .collect::<Result<Vec<_>, _>>()?;
    check(
        "coefficients (7d-7f)",
        worst(kind_rules.into_iter().chain([raw])),
        COEFFICIENT_TOLERANCE,
    );

    let per_slot = slot_checks(&model, result, &decisions, &mut check)?;

    let report = evaluate_rates(&model, &result.trajectory_m, &decisions)?;
    let rate_difference = worst(result.slots.iter().zip(&report.rate_bps_hz).flat_map(|(s, r)| {
        if s.rate_bps_hz.len() == r.len() {
            s.rate_bps_hz.iter().zip(r).map(|(a, b)| (a - b).abs()).collect::<Vec<_>>()
        } else {
            vec![f64::INFINITY]
        }
    }));
    check("rates, bit/s/Hz", rate_difference, RATE_TOLERANCE_BPS_HZ);
    let scale = report.objective_bps_hz.abs().max(1.0);
    check(
        "objective, relative",
        (result.objective_bps_hz - report.objective_bps_hz).abs() / scale,
        RATE_TOLERANCE_BPS_HZ,
    );
    check(
        "average sum rate, relative",
        (result.average_sum_rate_bps_hz - report.average_sum_rate_bps_hz).abs() / scale,
        RATE_TOLERANCE_BPS_HZ,
    );
    objective_checks(scenario, result, &report.rate_bps_hz, &mut check);
    claims(&model, result, &decisions, report.objective_bps_hz, &mut check)?;
    let located = per_slot.into_iter().map(|(name, values)| (name, worst_slot(&values)));
    for (name, detail) in [("scenario matches", difference)].into_iter().chain(located) {
        if let Some(c) = checks.iter_mut().find(|c| c.name == name && !c.passed) {
            c.detail = detail;
        }
    }
    Ok(Evaluation {
        passed: checks.iter().all(|c| c.passed),
        checks,
        objective_bps_hz: report.objective_bps_hz,
        average_sum_rate_bps_hz: report.average_sum_rate_bps_hz,
    })
}

/// Where the result's scenario differs from `scenario`, if it does; refused when its users or
/// slots differ, since nothing of it can then be measured against `scenario`.
fn same_users_and_slots(
    scenario: &ValidScenario,
    result: &RunResult,
) -> Result<Option<String>, StarrisError> {
    let (stored, given) = (
        serde_json::to_value(&result.scenario).unwrap_or_default(),
        serde_json::to_value(scenario.scenario()).unwrap_or_default(),
    );
    let difference = first_difference(&stored, &given);
    if result.scenario.users.len() != scenario.users()
        || result.scenario.uav.slots != scenario.slots()
    {
        return Err(StarrisError::result(
            "scenario",
            format!(
                "the result was computed on another scenario ({}); evaluate it against the \
                 scenario it was run on",
                difference.as_deref().unwrap_or("its users or slots differ")
            ),
        ));
    }
    Ok(difference)
}

/// The per-slot constraint checks (power budget and order, gain order), and each one's
/// per-slot violations so that a failure can name its slot.
fn slot_checks(
    model: &ChannelModel,
    result: &RunResult,
    decisions: &[SlotDecision],
    check: &mut impl FnMut(&str, f64, f64),
) -> Result<[(&'static str, Vec<f64>); 3], StarrisError> {
    let (scenario, slots) = (model.scenario(), model.scenario().slots());
    let p_max = scenario.max_power_w();
    let budget: Vec<f64> = decisions
        .iter()
        .map(|d| {
            let total: f64 = d.powers_w.iter().sum();
            let negative = worst(d.powers_w.iter().map(|&p| -p));
            worst([(total - p_max) / p_max, negative / p_max])
        })
        .collect();
    check("power budget (7g)", worst(budget.iter().copied()), POWER_TOLERANCE);
    let power_order: Vec<f64> = decisions
        .iter()
        .map(|d| {
            worst(
                d.order
                    .as_slice()
                    .windows(2)
                    .map(|w| (d.powers_w[w[1]] - d.powers_w[w[0]]) / p_max),
            )
        })
        .collect();
    check("power order (7i)", worst(power_order.iter().copied()), POWER_TOLERANCE);

    let mut gain_order = Vec::with_capacity(slots);
    for (n, d) in decisions.iter().enumerate() {
        let gains = model.slot(n, result.trajectory_m[n])?.gains(&d.coefficients)?;
        let largest = worst(gains.iter().copied()).max(f64::MIN_POSITIVE);
        gain_order.push(d.order.gain_order_violation(&gains) / largest);
    }
    check("gain order (7h)", worst(gain_order.iter().copied()), GAIN_ORDER_TOLERANCE);
    Ok([
        ("power budget (7g)", budget),
        ("power order (7i)", power_order),
        ("gain order (7h)", gain_order),
    ])
}

/// 1 when `holds` is false, 0 when it is true (a check on a yes/no claim).
fn unless(holds: bool) -> f64 {
    f64::from(u8::from(!holds))
}

/// Relative difference of a claimed and a recomputed objective (NaN for non-finite claims).
fn relative(claimed: f64, recomputed: f64) -> f64 {
    if claimed.is_finite() {
        (claimed - recomputed).abs() / recomputed.abs().max(1.0)
    } else {
        f64::NAN
    }
}

/// The checks of what a result claims beyond its decisions: valid settings, the initial
/// objective recomputed from the scheme's documented initial point, the decisions the scheme
/// holds fixed, a trace that is a run of Algorithm 4 ending at the stored objective, the
/// status and counts that follow from the trace, and timings that add up.
fn claims(
    model: &ChannelModel,
    result: &RunResult,
    decisions: &[SlotDecision],
    objective_bps_hz: f64,
    check: &mut impl FnMut(&str, f64, f64),
) -> Result<(), StarrisError> {
    let settings = result.settings;
    check("settings valid", unless(settings.validate().is_ok()), 0.0);

    let (line, initial) = initial_point(model, result.scheme, settings.start)?;
    let initial_report = evaluate_rates(model, &line, &initial)?;
    let initial_objective = initial_report.objective_bps_hz;
    let objective = model.scenario().objective();
    let initial_standing = objective.standing(&initial_report.rate_bps_hz);
    if let Some(outcome) = &result.objective {
        let error = relative(outcome.initial_value, initial_standing.value);
        check("initial value, relative", error, RATE_TOLERANCE_BPS_HZ);
    }
    let initial_error = relative(result.initial_objective_bps_hz, initial_objective);
    check("initial objective, relative", initial_error, RATE_TOLERANCE_BPS_HZ);

    // What the scheme never changes: the straight line's trajectory, the random phases (and
    // amplitudes) of `random-phase`.
    let mut held = 0.0f64;
    if !result.scheme.optimises_trajectory() {
        let moved =
            result.trajectory_m.iter().zip(&line).map(|(a, b)| starris_channel::distance(*a, *b));
        held = worst(moved.chain([held]));
    }
    if !result.scheme.optimises_coefficients() {
        for (stored, start) in decisions.iter().zip(&initial) {
            let sides = [
                (&stored.coefficients.reflection, &start.coefficients.reflection),
                (&stored.coefficients.transmission, &start.coefficients.transmission),
            ];
            for (a, b) in sides {
                held = worst(a.iter().zip(b).map(|(a, b)| (a - b).norm()).chain([held]));
            }
        }
    }
    check("decisions the scheme holds", held, COEFFICIENT_TOLERANCE);

    let initial = (initial_objective, initial_standing.value, initial_standing.shortfall_bps_hz);
    let final_standing = objective.standing(&result.rates_bps_hz());
    let end = (objective_bps_hz, final_standing.value, final_standing.shortfall_bps_hz);
    check("trace", trace_violation(result, objective, initial, end), RATE_TOLERANCE_BPS_HZ);
    check(
        "status and iteration counts",
        unless(counts_hold(
            model,
            result,
            (initial_standing.value, initial_standing.shortfall_bps_hz),
        )),
        0.0,
    );

    let t = &result.timings;
    let per_block =
        |block| -> f64 { result.trace.iter().filter(|r| r.block == block).map(|r| r.time_s).sum() };
    let blocks = [
        (Block::Beamforming, t.beamforming_s),
        (Block::Trajectory, t.trajectory_s),
        (Block::Power, t.power_s),
    ];
    let finite = [t.total_s, t.beamforming_s, t.trajectory_s, t.power_s]
        .iter()
        .chain(result.trace.iter().map(|r| &r.time_s))
        .all(|v| v.is_finite() && *v >= 0.0);
    let sums = blocks
        .iter()
        .all(|&(block, total)| (per_block(block) - total).abs() <= 1e-9 * total.max(1.0));
    let within = t.beamforming_s + t.trajectory_s + t.power_s <= t.total_s * (1.0 + 1e-9) + 1e-9;
    check("timings add up", unless(finite && sums && within), 0.0);
    Ok(())
}

/// Whether the status and counts follow from the trace: every iteration but a converged last one
/// gained more than the tolerance (MODEL.md §6, §9), only the cap ends a run otherwise, and a
/// run whose guarantees do not hold says so; `initial` is the initial (value, shortfall).
fn counts_hold(model: &ChannelModel, result: &RunResult, initial: (f64, f64)) -> bool {
    let settings = result.settings;
    let objective = model.scenario().objective();
    let iterations = result.outer_iterations;
    let mut hold = iterations >= 1
        && iterations <= settings.max_outer_iterations
        && result.resorted_slots.len() == iterations
        && result.resorted_slots.iter().all(|&n| n <= model.scenario().slots());
    let standing_after = |r: &BlockRecord| match r.objective {
        Some(step) => (step.value_after, step.shortfall_after_bps_hz),
        None => (r.objective_after_bps_hz, 0.0),
    };
    let mut start =
        if objective.is_letters() { (result.initial_objective_bps_hz, 0.0) } else { initial };
    let unmet = result.objective.as_ref().is_some_and(|o| o.shortfall_bps_hz > 0.0);
    for iteration in 1..=iterations {
        let end = result
            .trace
            .iter()
            .rfind(|r| r.iteration == iteration && r.accepted)
            .map_or(start, standing_after);
        let converged = objective.converged(start, end, settings.relative_tolerance);
        let last = iteration == iterations;
        hold &= match (last, result.status) {
            (false, _) => !converged,
            (true, Termination::GuaranteesUnmet) => unmet,
            (true, _) if unmet => false,
            (true, Termination::Converged) => converged,
            (true, Termination::IterationLimit) => {
                !converged && iterations == settings.max_outer_iterations
            }
            // A joint run ends converged or at its cap, never otherwise.
            (true, _) => false,
        };
        start = end;
    }
    hold
}

/// The checks of a result's own objective (MODEL.md §9) against `rates` recomputed: for the
/// letter's sum rate, that it claims no other; otherwise its kind, value, flight rates and
/// shortfall recomputed, and every guarantee held.
fn objective_checks(
    scenario: &ValidScenario,
    result: &RunResult,
    rates: &[Vec<f64>],
    check: &mut impl FnMut(&str, f64, f64),
) {
    let objective = scenario.objective();
    let Some(outcome) = &result.objective else {
        check("objective kind", unless(objective.is_letters()), 0.0);
        return;
    };
    check(
        "objective kind",
        unless(!objective.is_letters() && outcome.kind == objective.kind()),
        0.0,
    );
    let standing = objective.standing(rates);
    check(
        "objective value, relative",
        relative(outcome.value, standing.value),
        RATE_TOLERANCE_BPS_HZ,
    );
    let flight = starris_channel::flight_rates_bps_hz(rates, scenario.users());
    let flight_difference = if outcome.flight_rates_bps_hz.len() == flight.len() {
        worst(outcome.flight_rates_bps_hz.iter().zip(&flight).map(|(a, b)| (a - b).abs()))
    } else {
        f64::INFINITY
    };
    check("flight rates, bit/s/Hz", flight_difference, RATE_TOLERANCE_BPS_HZ);
    check(
        "shortfall, bit/s/Hz",
        (outcome.shortfall_bps_hz - standing.shortfall_bps_hz).abs(),
        RATE_TOLERANCE_BPS_HZ,
    );
    check(
        "guarantees, bit/s/Hz",
        worst(standing.shortfalls_bps_hz.iter().copied()),
        RATE_TOLERANCE_BPS_HZ,
    );
}

/// The largest inconsistency of the trace with a run of Algorithm 4 (relative objective
/// differences; 1 for a structural one): the records are the scheme's blocks in order, one
/// round per outer iteration; each starts from the point kept so far (the initial one first);
/// a block is kept exactly when it does not decrease the objective (on another objective: by
/// the rule of MODEL.md §9 on its recorded value and shortfall); the last kept point is the
/// stored, recomputed one. `initial` and `end` are (sum rate, value, shortfall).
fn trace_violation(
    result: &RunResult,
    objective: &starris_channel::Objective,
    initial: (f64, f64, f64),
    end: (f64, f64, f64),
) -> f64 {
    let blocks = result.scheme.blocks();
    let expected = result.outer_iterations * blocks.len();
    if result.trace.len() != expected {
        return 1.0;
    }
    let letters = objective.is_letters();
    let mut kept = initial;
    let mut violation = 0.0f64;
    for (i, record) in result.trace.iter().enumerate() {
        let &BlockRecord { iteration, block, objective_before_bps_hz: before, .. } = record;
        if iteration != i / blocks.len() + 1 || block != blocks[i % blocks.len()] {
            return 1.0;
        }
        let after = record.objective_after_bps_hz;
        if !(before.is_finite() && after.is_finite()) || letters != record.objective.is_none() {
            return 1.0;
        }
        violation = violation.max(relative(before, kept.0));
        let next = match record.objective {
            None => {
                if record.accepted != (after >= before) {
                    return 1.0;
                }
                (after, after, 0.0)
            }
            Some(step) => {
                violation = violation
                    .max(relative(step.value_before, kept.1))
                    .max(relative(step.shortfall_before_bps_hz, kept.2));
                let (s0, s1) = (step.shortfall_before_bps_hz, step.shortfall_after_bps_hz);
                let rule = s1 <= s0 && (s1 < s0 || step.value_after >= step.value_before);
                // With every guarantee met before, the totals decide; otherwise a guarantee met
                // before and broken after can refuse a block the totals would keep.
                if (record.accepted && !rule) || (!record.accepted && rule && s0 == 0.0) {
                    return 1.0;
                }
                (after, step.value_after, s1)
            }
        };
        if record.accepted {
            kept = next;
        }
    }
    if !letters {
        violation = violation.max(relative(kept.1, end.1)).max(relative(kept.2, end.2));
    }
    violation.max(relative(kept.0, end.0))
}
