//! End-to-end runs of the joint optimiser: every scheme on the small scenario re-checked by
//! `evaluate`, the default scenario's energy-splitting run, determinism, and tampered results.

use serde_json::Value;
use starris::{
    Block, JointSettings, ObjectiveKind, ObjectiveSpec, RATE_TOLERANCE_BPS_HZ, RunResult, Scenario,
    Scheme, Termination, ValidScenario, evaluate,
};

fn small() -> ValidScenario {
    Scenario::small().validate().unwrap()
}

fn run(scenario: &ValidScenario, scheme: Scheme) -> RunResult {
    let optimiser = JointSettings::default().with(|d| d.threads = 2).validate().unwrap();
    optimiser.run(scenario, scheme).unwrap()
}

/// The exact objective never decreases along the trace, rejected blocks keep the point, and the
/// final objective is the trace's last.
fn assert_monotone(result: &RunResult) {
    let mut current = result.initial_objective_bps_hz;
    for record in &result.trace {
        assert!(
            (record.objective_before_bps_hz - current).abs() <= 1e-9 * current,
            "{record:?} does not start where the last block ended ({current})"
        );
        assert_eq!(record.accepted, record.objective_after_bps_hz >= current, "{record:?}");
        if record.accepted {
            current = record.objective_after_bps_hz;
        }
    }
    assert!((result.objective_bps_hz - current).abs() <= 1e-9 * current);
}

/// The same on the run's own objective (MODEL.md §9): every kept block raised it (value, or
/// shortfall first), rejected ones kept the point, and the result's value is the trace's last.
fn assert_monotone_in_own_objective(result: &RunResult) {
    let outcome = result.objective.as_ref().expect("an objective section");
    let mut current = (outcome.initial_value, 0.0);
    for record in &result.trace {
        let step = record.objective.expect("every record carries the objective");
        let before = (step.value_before, step.shortfall_before_bps_hz);
        assert!((before.0 - current.0).abs() <= 1e-9 * current.0.abs().max(1.0), "{record:?}");
        let gains = step.shortfall_after_bps_hz < before.1
            || (step.shortfall_after_bps_hz == before.1 && step.value_after >= before.0);
        assert!(!record.accepted || gains, "{record:?}");
        if record.accepted {
            current = (step.value_after, step.shortfall_after_bps_hz);
        }
    }
    assert!((outcome.value - current.0).abs() <= 1e-9 * current.0.abs().max(1.0));
}

#[test]
fn every_scheme_runs_on_every_objective_monotone_in_it() {
    for kind in
        [ObjectiveKind::WeightedSumRate, ObjectiveKind::ProportionalFairness, ObjectiveKind::MaxMin]
    {
        let mut s = Scenario::small();
        let weights = (kind == ObjectiveKind::WeightedSumRate).then(|| vec![1.0, 3.0, 2.0]);
        s.objective = ObjectiveSpec { kind, weights, guarantee: None };
        let s = s.validate().unwrap();
        for scheme in Scheme::ALL {
            let result = run(&s, scheme);
            assert_monotone_in_own_objective(&result);
            let outcome = result.objective.as_ref().unwrap();
            assert!(outcome.value >= outcome.initial_value, "{kind} {scheme}");
            let read_back = RunResult::from_json(&result.to_json().unwrap()).unwrap();
            assert_eq!(read_back, result, "{kind} {scheme}");
            let evaluation = evaluate(&s, &read_back).unwrap();
            assert!(evaluation.passed, "{kind} {scheme}: {evaluation:#?}");
        }
    }
}

#[test]
fn every_scheme_runs_and_its_result_passes_evaluation() {
    let s = small();
    for scheme in Scheme::ALL {
        let result = run(&s, scheme);
        assert_eq!(result.scheme, scheme);
        assert_monotone(&result);
        assert!(result.objective_bps_hz >= result.initial_objective_bps_hz, "{scheme}");
        let blocks: Vec<Block> =
            result.trace.iter().filter(|r| r.iteration == 1).map(|r| r.block).collect();
        let expected = match scheme {
            Scheme::NoSurface | Scheme::RandomPhase => vec![Block::Trajectory, Block::Power],
            Scheme::StraightLine => vec![Block::Beamforming, Block::Power],
            _ => vec![Block::Beamforming, Block::Trajectory, Block::Power],
        };
        assert_eq!(scheme.blocks(), expected, "{scheme}");
        assert_eq!(blocks, expected, "{scheme}");
        // The file round-trips exactly, and the evaluation of the read-back file passes with
        // every stored rate within 1e-9 of its recomputation.
        let read_back = RunResult::from_json(&result.to_json().unwrap()).unwrap();
        assert_eq!(read_back, result, "{scheme}");
        let evaluation = evaluate(&s, &read_back).unwrap();
        assert!(evaluation.passed, "{scheme}: {evaluation:#?}");
        let rates = evaluation.checks.iter().find(|c| c.name.starts_with("rates")).unwrap();
        assert!(rates.value <= RATE_TOLERANCE_BPS_HZ);
        assert!((evaluation.objective_bps_hz - result.objective_bps_hz).abs() <= 1e-9);
        // The stored shape follows the scheme's surface.
        let slot = &result.slots[0];
        let per_side = scheme.surface().elements_per_side(s.elements());
        match (&slot.reflection, &slot.transmission) {
            (Some(r), Some(t)) => {
                assert_eq!((r.beta.len(), t.theta_rad.len()), (per_side, per_side), "{scheme}")
            }
            (None, None) => assert_eq!(per_side, 0, "{scheme}"),
            _ => panic!("{scheme}: one side stored without the other"),
        }
    }
}

#[test]
fn schemes_keep_what_they_hold() {
    let s = small();
    let straight = run(&s, Scheme::StraightLine);
    assert_eq!(straight.trajectory_m, starris_channel::geometry::straight_line_m(&s));
    let mode = run(&s, Scheme::ModeSelection);
    for slot in &mode.slots {
        let r = slot.reflection.as_ref().unwrap();
        assert!(r.beta.iter().all(|&b| b.min(1.0 - b).abs() <= 1e-12), "{:?}", r.beta);
    }
    let random = run(&s, Scheme::RandomPhase);
    let first = random.slots[0].reflection.as_ref().unwrap();
    assert!(first.beta.iter().all(|&b| (b - 0.5).abs() <= 1e-15));
    // Phases are held from the initial draw: every outer iteration leaves them alone.
    let again = run(&s, Scheme::RandomPhase);
    assert_eq!(again.slots[0].reflection, random.slots[0].reflection);
}

/// Every number of two results, timings aside, compared exactly.
fn same_numbers(a: &Value, b: &Value, path: &str) {
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            assert_eq!(x.keys().collect::<Vec<_>>(), y.keys().collect::<Vec<_>>(), "{path}");
            for (key, value) in x {
                if key == "timings" || key == "time_s" {
                    continue;
                }
                same_numbers(value, &y[key], &format!("{path}.{key}"));
            }
        }
        (Value::Array(x), Value::Array(y)) => {
            assert_eq!(x.len(), y.len(), "{path}");
            for (i, (u, v)) in x.iter().zip(y).enumerate() {
                same_numbers(u, v, &format!("{path}[{i}]"));
            }
        }
        (Value::Number(x), Value::Number(y)) => {
            assert_eq!(x.as_f64(), y.as_f64(), "{path}");
        }
        _ => assert_eq!(a, b, "{path}"),
    }
}

#[test]
fn same_seed_same_numbers_other_seed_other_fading() {
    let s = small();
    let first: Value =
        serde_json::from_str(&run(&s, Scheme::EnergySplitting).to_json().unwrap()).unwrap();
    let single = JointSettings::default().with(|d| d.threads = 1).validate().unwrap();
    let second = single.run(&s, Scheme::EnergySplitting).unwrap();
    let mut second: Value = serde_json::from_str(&second.to_json().unwrap()).unwrap();
    // The thread count is recorded; the numbers must not depend on it.
    second["settings"]["threads"] = first["settings"]["threads"].clone();
    same_numbers(&first, &second, "result");

    let mut other = Scenario::small();
    other.seed += 1;
    let other = run(&other.validate().unwrap(), Scheme::EnergySplitting);
    let other: Value = serde_json::from_str(&other.to_json().unwrap()).unwrap();
    assert_ne!(first["fading"], other["fading"]);
    assert_ne!(first["objective_bps_hz"], other["objective_bps_hz"]);
}

#[test]
fn tampered_results_fail_the_check_that_covers_them() {
    let s = small();
    let good = run(&s, Scheme::EnergySplitting);
    let failing = |result: &RunResult| -> Vec<String> {
        evaluate(&s, result)
            .unwrap()
            .checks
            .into_iter()
            .filter(|c| !c.passed)
            .map(|c| c.name)
            .collect()
    };
    assert!(failing(&good).is_empty());
    let expect = |mutate: &dyn Fn(&mut RunResult), check: &str| {
        let mut bad = good.clone();
        mutate(&mut bad);
        let failed = failing(&bad);
        assert!(failed.iter().any(|name| name.starts_with(check)), "{check}: {failed:?}");
    };
    expect(&|r| r.slots[2].power_w[0] *= 1.5, "power budget");
    expect(&|r| r.slots[1].rate_bps_hz[1] += 1e-6, "rates");
    expect(&|r| r.objective_bps_hz += 1e-3, "objective");
    expect(&|r| r.trajectory_m[0][1] -= 1.0, "endpoints");
    expect(&|r| r.trajectory_m[3][1] += 40.0, "step length");
    expect(&|r| r.trajectory_m[3][0] = -1.0, "reflection side");
    expect(&|r| r.slots[0].reflection.as_mut().unwrap().beta[0] += 0.1, "coefficients");
    expect(&|r| r.slots[0].transmission.as_mut().unwrap().beta[4] = f64::NAN, "coefficients");
    expect(&|r| r.slots[0].reflection.as_mut().unwrap().theta_rad[0] = 7.0, "coefficients");
    expect(&|r| r.fading[0][0][0] += 1e-12, "fading");
    expect(&|r| r.scenario.uav.altitude_m += 1.0, "scenario");
    expect(
        &|r| {
            let slot = &mut r.slots[0];
            slot.order.swap(0, 2);
        },
        "gain order",
    );
    expect(
        &|r| {
            let slot = &mut r.slots[0];
            let (weak, strong) = (slot.order[0], slot.order[2]);
            slot.power_w[weak] = 0.1;
            slot.power_w[strong] = 0.5;
        },
        "power order",
    );
    // Structural faults are errors, not checks.
    let mut short = good.clone();
    short.slots.pop();
    assert!(evaluate(&s, &short).is_err());
    let mut not_a_permutation = good.clone();
    not_a_permutation.slots[0].order = vec![0, 0, 1];
    assert!(evaluate(&s, &not_a_permutation).is_err());
    let mut negative = good.clone();
    negative.slots[2].power_w[0] = -1e-3;
    assert!(evaluate(&s, &negative).unwrap_err().to_string().contains("powers_w[0]"));
    let mut missing = good.clone();
    missing.slots[0].transmission = None;
    assert!(evaluate(&s, &missing).is_err());
    let mut not_a_number = good.clone();
    not_a_number.slots[4].rate_bps_hz[2] = f64::NAN;
    assert!(not_a_number.to_json().unwrap_err().to_string().contains("slots[4]"));
    let text = good.to_json().unwrap().replace("starris-result/1", "starris-result/0");
    assert!(RunResult::from_json(&text).unwrap_err().to_string().contains("format"));
}

/// The default scenario at M = 40 with energy splitting: the run the letter's Fig. 2(c) shows.
#[test]
fn default_scenario_energy_splitting_converges_above_its_start() {
    let s = Scenario::paper().validate().unwrap();
    let result = run(&s, Scheme::EnergySplitting);
    assert_monotone(&result);
    assert_eq!(result.status, Termination::Converged);
    assert!(result.outer_iterations < JointSettings::default().max_outer_iterations);
    assert!(
        result.objective_bps_hz > 1.1 * result.initial_objective_bps_hz,
        "{} against {}",
        result.objective_bps_hz,
        result.initial_objective_bps_hz
    );
    assert!(evaluate(&s, &result).unwrap().passed);
}
