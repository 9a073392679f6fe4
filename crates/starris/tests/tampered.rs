//! Tampered results: no forged decision or claim passes `evaluate` (a relabelled scheme, a forged
//! initial objective, status, iteration count, trace, timing or settings once did).

use proptest::prelude::*;
use serde_json::{Value, json};
use starris::{JointSettings, RunResult, Scenario, Scheme, ValidScenario, evaluate};

fn scenario() -> ValidScenario {
    Scenario::small().validate().unwrap()
}

/// One run per scheme of the small scenario, as JSON (computed once per test binary).
fn runs() -> &'static [(Scheme, Value)] {
    static RUNS: std::sync::OnceLock<Vec<(Scheme, Value)>> = std::sync::OnceLock::new();
    RUNS.get_or_init(|| {
        let optimiser = JointSettings::default().with(|d| d.threads = 1).validate().unwrap();
        [Scheme::EnergySplitting, Scheme::StraightLine, Scheme::RandomPhase, Scheme::NoSurface]
            .into_iter()
            .map(|scheme| {
                let result = optimiser.run(&scenario(), scheme).unwrap();
                assert!(evaluate(&scenario(), &result).unwrap().passed, "{scheme}");
                (scheme, serde_json::from_str(&result.to_json().unwrap()).unwrap())
            })
            .collect()
    })
}

fn run_of(scheme: Scheme) -> Value {
    runs().iter().find(|(s, _)| *s == scheme).unwrap().1.clone()
}

/// Whether the JSON is refused when read or fails a check of `evaluate`; the failed checks.
fn refused(value: &Value) -> Result<Vec<String>, String> {
    let Ok(result) = RunResult::from_json(&value.to_string()) else {
        return Ok(vec!["read".into()]);
    };
    match evaluate(&scenario(), &result) {
        Err(_) => Ok(vec!["error".into()]),
        Ok(e) if !e.passed => {
            Ok(e.checks.into_iter().filter(|c| !c.passed).map(|c| c.name).collect())
        }
        Ok(_) => Err("passed".into()),
    }
}

fn scale(value: &mut Value, factor: f64) {
    *value = json!(value.as_f64().unwrap() * factor);
}

#[test]
fn forged_claims_are_caught() {
    type Tamper = fn(&mut Value);
    // (what is forged, the run, a check that must fail, the forgery)
    let tampers: Vec<(&str, Scheme, &str, Tamper)> = vec![
        ("relabelled straight-line", Scheme::EnergySplitting, "holds", |v| {
            v["scheme"] = json!("straight-line")
        }),
        ("relabelled random-phase", Scheme::EnergySplitting, "holds", |v| {
            v["scheme"] = json!("random-phase")
        }),
        ("initial objective", Scheme::EnergySplitting, "initial objective", |v| {
            scale(&mut v["initial_objective_bps_hz"], 1.01)
        }),
        ("status", Scheme::EnergySplitting, "status", |v| v["status"] = json!("iteration-limit")),
        ("outer iterations", Scheme::EnergySplitting, "trace", |v| {
            v["outer_iterations"] = json!(v["outer_iterations"].as_u64().unwrap() + 1)
        }),
        ("max outer iterations 0", Scheme::EnergySplitting, "settings", |v| {
            v["settings"]["max_outer_iterations"] = json!(0)
        }),
        ("negative tolerance", Scheme::EnergySplitting, "settings", |v| {
            v["settings"]["relative_tolerance"] = json!(-1.0)
        }),
        ("a trace objective", Scheme::EnergySplitting, "trace", |v| {
            scale(&mut v["trace"][0]["objective_after_bps_hz"], 1.001)
        }),
        ("a trace verdict", Scheme::EnergySplitting, "trace", |v| {
            let accepted = v["trace"][0]["accepted"].as_bool().unwrap();
            v["trace"][0]["accepted"] = json!(!accepted)
        }),
        ("a dropped trace record", Scheme::EnergySplitting, "trace", |v| {
            v["trace"].as_array_mut().unwrap().pop();
        }),
        ("a block time", Scheme::EnergySplitting, "timings", |v| {
            scale(&mut v["trace"][0]["time_s"], 2.0)
        }),
        ("a negative total time", Scheme::EnergySplitting, "timings", |v| {
            v["timings"]["total_s"] = json!(-1.0)
        }),
        ("a block total", Scheme::EnergySplitting, "timings", |v| {
            scale(&mut v["timings"]["power_s"], 3.0)
        }),
        ("resorted slots", Scheme::EnergySplitting, "status", |v| {
            v["resorted_slots"].as_array_mut().unwrap().push(json!(0))
        }),
        ("a moved straight line", Scheme::StraightLine, "holds", |v| {
            let x = v["trajectory_m"][2][0].as_f64().unwrap();
            v["trajectory_m"][2][0] = json!(x + 1.0);
        }),
        ("changed random phases", Scheme::RandomPhase, "holds", |v| {
            let t = v["slots"][0]["reflection"]["theta_rad"][0].as_f64().unwrap();
            v["slots"][0]["reflection"]["theta_rad"][0] = json!((t + 0.5) % 6.0);
        }),
        ("a no-surface run relabelled", Scheme::NoSurface, "error", |v| {
            v["scheme"] = json!("energy-splitting")
        }),
    ];
    for (name, scheme, expected, tamper) in tampers {
        let mut value = run_of(scheme);
        tamper(&mut value);
        match refused(&value) {
            Ok(failed) => {
                assert!(failed.iter().any(|c| c.contains(expected)), "{name}: failed {failed:?}")
            }
            Err(_) => panic!("{name}: the tampered {scheme} result passes evaluate"),
        }
    }
}

#[test]
fn a_duplicate_key_is_refused() {
    let text = run_of(Scheme::NoSurface).to_string();
    let duplicated = text.replacen('{', "{\"format\":\"starris-result/1\",", 1);
    let error = RunResult::from_json(&duplicated).unwrap_err().to_string();
    assert!(error.contains("duplicate field `format`"), "{error}");
}

/// The numbers of a result that decide its value, as JSON pointers into an energy-splitting run.
fn decision_pointers(value: &Value) -> Vec<String> {
    let mut pointers = Vec::new();
    for n in 0..value["slots"].as_array().unwrap().len() {
        for side in ["reflection", "transmission"] {
            // A phase moves a rate only where its element carries energy.
            let beta = value["slots"][n][side]["beta"].as_array().unwrap();
            if let Some(m) = beta.iter().position(|b| b.as_f64().unwrap() > 1e-3) {
                pointers.push(format!("/slots/{n}/{side}/theta_rad/{m}"));
            }
            pointers.push(format!("/slots/{n}/{side}/beta/1"));
        }
        pointers.push(format!("/slots/{n}/power_w/0"));
        pointers.push(format!("/slots/{n}/rate_bps_hz/1"));
        pointers.push(format!("/trajectory_m/{}/1", n + 1));
    }
    pointers.extend(
        ["/objective_bps_hz", "/average_sum_rate_bps_hz", "/initial_objective_bps_hz"]
            .map(String::from),
    );
    pointers
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, failure_persistence: None, rng_seed: proptest::test_runner::RngSeed::Fixed(1), ..ProptestConfig::default() })]

    /// Any decision or stored value moved by a relative 1e-6 … 10 (either sign, at least 1e-4)
    /// fails, unless it is a phase whose change moves no rate measurably.
    #[test]
    fn any_moved_decision_fails(pick in any::<prop::sample::Index>(), exponent in -6.0f64..1.0, sign in any::<bool>()) {
        let mut value = run_of(Scheme::EnergySplitting);
        let pointers = decision_pointers(&value);
        let pointer = &pointers[pick.index(pointers.len())];
        let target = value.pointer_mut(pointer).unwrap();
        let old = target.as_f64().unwrap();
        // At least 1e-4 absolute: far above every tolerance of evaluate (1e-9, 1e-6 m).
        let step = (old.abs() * 10f64.powf(exponent)).max(1e-4);
        let delta = if sign || old - step < 0.0 { step } else { -step };
        *target = json!(old + delta);
        // Either evaluate refuses it, or the forgery moved nothing it can measure: every
        // recomputed rate within the tolerance of the honest run's (a phase of an element whose
        // cascade is negligible for every user).
        if refused(&value).is_err() {
            let honest = RunResult::from_json(&run_of(Scheme::EnergySplitting).to_string()).unwrap();
            let forged = RunResult::from_json(&value.to_string()).unwrap();
            let (a, b) = (evaluate(&scenario(), &honest).unwrap(), evaluate(&scenario(), &forged).unwrap());
            prop_assert!(pointer.contains("theta_rad"), "{pointer}: {old} moved by {delta} passes");
            prop_assert!((a.objective_bps_hz - b.objective_bps_hz).abs() <= 1e-9 * a.objective_bps_hz,
                "{pointer}: {old} moved by {delta} passes with another objective");
        }
    }
}
