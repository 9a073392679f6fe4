//! Whole runs on objectives other than the sum rate (MODEL.md §9): each run scores at least as
//! high on its own objective as the sum-rate run and the hand-made solution, its trace is
//! monotone in its own objective, and guarantees are met or the run says they are not.

use starris::{
    BeamformingMethod, GuaranteeScope, GuaranteeSpec, GuaranteedRates, JointSettings,
    ObjectiveKind, ObjectiveSpec, RunResult, Scenario, Scheme, Termination, ValidScenario,
    evaluate, hand_made,
};
use starris_channel::{ChannelModel, evaluate_rates, flight_rates_bps_hz};

/// The small scenario with an objective section.
fn with_objective(direct_link: bool, objective: ObjectiveSpec) -> ValidScenario {
    let mut s = Scenario::small();
    s.propagation.direct_link = direct_link;
    s.objective = objective;
    s.validate().unwrap()
}

fn kind(kind: ObjectiveKind) -> ObjectiveSpec {
    let weights = (kind == ObjectiveKind::WeightedSumRate).then(|| vec![4.0, 1.0, 2.0]);
    ObjectiveSpec { kind, weights, guarantee: None }
}

fn run(s: &ValidScenario, method: BeamformingMethod) -> RunResult {
    let optimiser = JointSettings::default()
        .with(|j| {
            j.threads = 2;
            j.beamforming.method = method;
        })
        .validate()
        .unwrap();
    optimiser.run(s, Scheme::EnergySplitting).unwrap()
}

/// `result`'s decisions re-scored on `s`'s objective.
fn value_on(s: &ValidScenario, result: &RunResult) -> f64 {
    let model = ChannelModel::for_scenario(s, Scheme::EnergySplitting.surface()).unwrap();
    let decisions = result.decisions(s).unwrap();
    let rates = evaluate_rates(&model, &result.trajectory_m, &decisions).unwrap().rate_bps_hz;
    s.objective().value(&rates)
}

/// Every kept block raised the run's own objective (the trace's own values), and the last one
/// is the result's (recomputed from the stored (β, θ), so equal to rounding).
fn assert_monotone(result: &RunResult) {
    let outcome = result.objective.as_ref().expect("an objective outcome");
    let mut kept = outcome.initial_value;
    for record in &result.trace {
        let step = record.objective.expect("every record carries the objective");
        assert_eq!(step.value_before, kept, "{record:?}");
        if record.accepted {
            assert!(step.value_after >= step.value_before, "{record:?}");
            kept = step.value_after;
        }
    }
    assert!((kept - outcome.value).abs() <= 1e-12 * outcome.value.abs().max(1.0));
}

#[test]
fn each_objective_beats_the_sum_rate_run_and_the_hand_made_solution_on_itself() {
    for direct_link in [true, false] {
        let letters = with_objective(direct_link, ObjectiveSpec::default());
        for method in [BeamformingMethod::Gradient, BeamformingMethod::Srocr] {
            let sum_rate = run(&letters, method);
            let made = hand_made(&letters, Scheme::EnergySplitting).unwrap();
            for objective in [
                ObjectiveKind::WeightedSumRate,
                ObjectiveKind::ProportionalFairness,
                ObjectiveKind::MaxMin,
            ] {
                let s = with_objective(direct_link, kind(objective));
                let own = run(&s, method);
                assert_eq!(own.status, Termination::Converged, "{objective} {method}");
                let evaluation = evaluate(&s, &own).unwrap();
                assert!(evaluation.passed, "{objective} {method}: {evaluation:?}");
                assert_monotone(&own);
                let (mine, theirs) = (value_on(&s, &own), value_on(&s, &sum_rate));
                let model =
                    ChannelModel::for_scenario(&s, Scheme::EnergySplitting.surface()).unwrap();
                let made_rates =
                    evaluate_rates(&model, &made.trajectory_m, &made.decisions).unwrap();
                let by_hand = s.objective().value(&made_rates.rate_bps_hz);
                let line = format!(
                    "direct {direct_link} {method} {objective}: {mine:.6} against sum-rate run \
                     {theirs:.6}, hand-made {by_hand:.6}"
                );
                assert!(mine >= theirs - 1e-9 * theirs.abs(), "{line}");
                assert!(mine >= by_hand, "{line}");
            }
        }
    }
}

#[test]
fn max_min_lifts_the_starved_user() {
    let letters = with_objective(true, ObjectiveSpec::default());
    let sum_rate = run(&letters, BeamformingMethod::Gradient);
    let s = with_objective(true, kind(ObjectiveKind::MaxMin));
    let fair = run(&s, BeamformingMethod::Gradient);
    let low = |r: &RunResult| {
        flight_rates_bps_hz(&r.rates_bps_hz(), 3).into_iter().fold(f64::INFINITY, f64::min)
    };
    assert!(
        low(&fair) > low(&sum_rate) + 1e-3,
        "least flight rate: sum-rate run {}, max-min run {}",
        low(&sum_rate),
        low(&fair)
    );
}

#[test]
fn guarantees_are_met_or_named() {
    let letters = with_objective(true, ObjectiveSpec::default());
    let sum_rate = run(&letters, BeamformingMethod::Gradient);
    let rates = flight_rates_bps_hz(&sum_rate.rates_bps_hz(), 3);
    let least = rates.iter().copied().fold(f64::INFINITY, f64::min);
    for (scope, r) in [(GuaranteeScope::Flight, 0.5 * least), (GuaranteeScope::Slot, 0.1 * least)] {
        let guarantee = GuaranteeSpec { rate_bps_hz: GuaranteedRates::All(r), over: scope };
        let s = with_objective(
            true,
            ObjectiveSpec {
                guarantee: Some(guarantee),
                ..kind(ObjectiveKind::ProportionalFairness)
            },
        );
        let result = run(&s, BeamformingMethod::Gradient);
        assert_eq!(result.status, Termination::Converged, "{scope:?}");
        let evaluation = evaluate(&s, &result).unwrap();
        assert!(evaluation.passed, "{evaluation:?}");
        let outcome = result.objective.as_ref().unwrap();
        assert_eq!(outcome.shortfall_bps_hz, 0.0);
        for slot in &result.slots {
            assert!(scope == GuaranteeScope::Flight || slot.rate_bps_hz.iter().all(|&x| x >= r));
        }
        assert!(outcome.flight_rates_bps_hz.iter().all(|&x| x >= r - 1e-9));
    }
    // Far above what max-min reaches: the run says which users miss it.
    let s = with_objective(true, kind(ObjectiveKind::MaxMin));
    let best = run(&s, BeamformingMethod::Gradient).objective.unwrap().value;
    let guarantee = GuaranteeSpec {
        rate_bps_hz: GuaranteedRates::All(3.0 * best),
        over: GuaranteeScope::Flight,
    };
    let s = with_objective(
        true,
        ObjectiveSpec { guarantee: Some(guarantee), ..ObjectiveSpec::default() },
    );
    let result = run(&s, BeamformingMethod::Gradient);
    assert_eq!(result.status, Termination::GuaranteesUnmet);
    let outcome = result.objective.unwrap();
    assert!(!outcome.unmet_users.is_empty() && outcome.shortfall_bps_hz > 0.0);
}

#[test]
fn proportional_fairness_with_an_unreachable_user_is_refused_before_the_run() {
    // Without direct links and without a surface nothing reaches any user: Σ ln R̄_k is −∞.
    let s = with_objective(false, kind(ObjectiveKind::ProportionalFairness));
    let optimiser = JointSettings::default().validate().unwrap();
    let error = optimiser.run(&s, Scheme::NoSurface).unwrap_err().to_string();
    assert!(
        error.contains("-inf for every point of no-surface") && error.contains("R1"),
        "{error}"
    );
    // Max–min there is 0 everywhere, finite: the run ends and its result is written.
    let s = with_objective(false, kind(ObjectiveKind::MaxMin));
    let result = optimiser.run(&s, Scheme::NoSurface).unwrap();
    assert_eq!(result.objective.as_ref().unwrap().value, 0.0);
    assert!(result.to_json().is_ok());
}
