//! Algorithm 2 on the default scenario, the bounds it relies on, and refused inputs.

mod common;

use proptest::prelude::*;
use starris_channel::{ChannelError, Scenario, Termination};
use starris_trajectory::{
    Exponents, GainModel, GainSlopes, StepOutcome, TrajectoryError, TrajectorySettings,
    square_tangent, trajectory_violation,
};

const EXPONENTS: Exponents = Exponents { uav_user: 3.0, uav_surface: 2.0 };

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, failure_persistence: None, rng_seed: proptest::test_runner::RngSeed::Fixed(1), ..ProptestConfig::default() })]

    /// 2 x⁰ x − (x⁰)² ≤ x² (letter eq. 18), with equality at x = x⁰.
    #[test]
    fn square_tangent_is_below(at in 1.0f64..1e3, x in 1.0f64..1e3) {
        prop_assert!(square_tangent(at, x) <= x * x * (1.0 + 1e-15));
        prop_assert!((square_tangent(at, at) - at * at).abs() <= 1e-12 * at * at);
    }

    /// With F ≥ 0, S(l, j) is a sum of convex terms and its tangent (eq. 17) is a lower bound,
    /// over distances from 1 m to 1 km and coefficients over many orders of magnitude.
    #[test]
    fn gain_tangent_is_a_lower_bound_when_f_is_non_negative(
        log_c in -6.0f64..6.0, log_g in -6.0f64..6.0, share in 0.0f64..1.0,
        log_l0 in 0.0f64..3.0, log_j0 in 0.0f64..3.0, log_l in 0.0f64..3.0, log_j in 0.0f64..3.0,
        o1 in 2.0f64..4.0, o2 in 2.0f64..4.0,
    ) {
        let (c, g) = (10f64.powf(log_c), 10f64.powf(log_g));
        // Physical cross terms satisfy |F| ≤ 2√(CG) (|A|² + 2Re(AB̄) + |B|² ≥ 0).
        let model = GainModel { cascade: c, cross: share * 2.0 * (c * g).sqrt(), direct: g };
        let e = Exponents { uav_user: o1, uav_surface: o2 };
        let at = (10f64.powf(log_l0), 10f64.powf(log_j0));
        let (l, j) = (10f64.powf(log_l), 10f64.powf(log_j));
        let s = model.gain(e, l, j);
        prop_assert!(model.tangent(e, at, l, j) <= s + 1e-12 * s.max(model.gain(e, at.0, at.1)));
    }
}

/// The reason for the trust region (MODEL.md §4): with F < 0 the tangent overestimates the
/// gain, here eightfold, so maximising the surrogate can lower the true rate.
#[test]
fn gain_tangent_is_not_a_lower_bound_when_f_is_negative() {
    // |F| = 3.9 ≤ 2√(CG) = 4: a physical cascade nearly opposite in phase to the direct link.
    let model = GainModel { cascade: 4.0, cross: -3.9, direct: 1.0 };
    let (exact, tangent) =
        (model.gain(EXPONENTS, 0.7, 4.0), model.tangent(EXPONENTS, (0.5, 0.5), 0.7, 4.0));
    assert!(tangent > 8.0 * exact, "tangent {tangent} vs exact {exact}");
}

#[test]
fn slopes_match_central_differences() {
    let model = GainModel { cascade: 2.0, cross: -1.5, direct: 3.0 };
    let (l, j) = (40.0, 60.0);
    let GainSlopes { l: l_slope, j: j_slope } = model.slopes(EXPONENTS, l, j);
    let h = 1e-4;
    let dl = (model.gain(EXPONENTS, l + h, j) - model.gain(EXPONENTS, l - h, j)) / (2.0 * h);
    let dj = (model.gain(EXPONENTS, l, j + h) - model.gain(EXPONENTS, l, j - h)) / (2.0 * h);
    assert!((l_slope + dl).abs() <= 1e-7 * dl.abs());
    assert!((j_slope + dj).abs() <= 1e-7 * dj.abs());
}

/// The default scenario with β = 1/2, θ = 0 and equal powers held: the optimised trajectory is
/// feasible to 1e-6 m, the accepted exact objectives never decrease, and it beats the line.
#[test]
fn default_scenario_beats_the_straight_line() {
    let (s, model, line, decisions) = common::held_decisions(Scenario::paper());
    let result = TrajectorySettings::default()
        .validate()
        .and_then(|o| common::propose(&o, &model, &line, &decisions))
        .unwrap();
    assert_ne!(result.report.termination, Termination::IterationLimit, "{:?}", result.report.trace);
    assert!(trajectory_violation(&s, &result.trajectory_m).largest_m() <= 1e-6);
    let mut accepted = vec![result.report.initial_objective_bps_hz];
    accepted.extend(
        result
            .report
            .trace
            .iter()
            .filter(|t| t.outcome == StepOutcome::Accepted)
            .map(|t| t.exact_bps_hz),
    );
    assert!(accepted.windows(2).all(|w| w[1] >= w[0]), "{accepted:?}");
    assert_eq!(*accepted.last().unwrap(), result.report.objective_bps_hz);
    // A real gain, not rounding (measured +22.6%: `cargo run --release --example straight_line`).
    assert!(
        result.report.objective_bps_hz > result.report.initial_objective_bps_hz * 1.05,
        "{result:?}"
    );
}

#[test]
fn mismatched_slot_counts() {
    let (_, model, line, decisions) = common::held_decisions(Scenario::paper());
    let s = TrajectorySettings::default();
    let error =
        s.validate().and_then(|o| common::propose(&o, &model, &line, &decisions[1..])).unwrap_err();
    assert_eq!(error.to_string(), "invalid decisions: has length 29, expected 30");
    let error =
        s.validate().and_then(|o| common::propose(&o, &model, &line[1..], &decisions)).unwrap_err();
    assert_eq!(error.to_string(), "invalid trajectory_m: has length 30, expected 31");
}

#[test]
fn nan_and_infeasible_starts() {
    let (_, model, line, decisions) = common::held_decisions(Scenario::paper());
    let s = TrajectorySettings::default();
    let mut bad = line.clone();
    bad[3][1] = f64::NAN;
    let error =
        s.validate().and_then(|o| common::propose(&o, &model, &bad, &decisions)).unwrap_err();
    assert!(matches!(error, TrajectoryError::NotFinite { field: "trajectory_m", index: 7, .. }));
    let mut bad = line.clone();
    bad[3][1] += 30.0; // a 47 m step next to a 25 m limit
    let error =
        s.validate().and_then(|o| common::propose(&o, &model, &bad, &decisions)).unwrap_err();
    assert!(matches!(error, TrajectoryError::InfeasibleStart { what: "step length (7c)", .. }));
    let mut bad = line.clone();
    bad[0][0] += 1.0;
    let error =
        s.validate().and_then(|o| common::propose(&o, &model, &bad, &decisions)).unwrap_err();
    assert!(matches!(error, TrajectoryError::InfeasibleStart { what: "endpoints (7b)", .. }));
}

#[test]
fn powers_or_orders_that_do_not_fit() {
    let (_, model, line, mut decisions) = common::held_decisions(Scenario::paper());
    let s = TrajectorySettings::default();
    let reversed: Vec<usize> = decisions[4].order.as_slice().iter().rev().copied().collect();
    decisions[4].order = starris_channel::DecodingOrder::from_indices(reversed, 5).unwrap();
    let error =
        s.validate().and_then(|o| common::propose(&o, &model, &line, &decisions)).unwrap_err();
    assert!(matches!(error, TrajectoryError::GainOrder { slot: 4, .. }), "{error}");
    decisions[4].powers_w[0] = f64::NAN;
    let error =
        s.validate().and_then(|o| common::propose(&o, &model, &line, &decisions)).unwrap_err();
    assert!(matches!(error, TrajectoryError::Channel(_)), "{error}");
}

#[test]
fn step_limit_below_the_straight_line_is_a_scenario_error() {
    let mut scenario = Scenario::paper();
    scenario.uav.max_step_m = 10.0; // the line needs 500 m / 30 = 16.7 m per slot
    assert!(
        matches!(scenario.validate(), Err(ChannelError::Invalid { field, .. }) if field.contains("max_step_m"))
    );
}

#[test]
fn invalid_settings() {
    let (_, model, line, decisions) = common::held_decisions(Scenario::paper());
    for (settings, field) in [
        (TrajectorySettings::default().with(|d| d.max_iterations = 0), "max_iterations"),
        (
            TrajectorySettings::default().with(|d| d.relative_tolerance = f64::NAN),
            "relative_tolerance",
        ),
        (
            TrajectorySettings::default().with(|d| d.min_trust_radius_m = 20.0),
            "initial_trust_radius_m",
        ),
        // The field the user set is the one named (it was once blamed on the maximum).
        (
            TrajectorySettings::default().with(|d| d.initial_trust_radius_m = 1000.0),
            "initial_trust_radius_m",
        ),
        // A tolerance the conic layer would refuse mid-run is refused here, under its own name.
        (TrajectorySettings::default().with(|d| d.solver_tolerance = 2.0), "solver_tolerance"),
        (TrajectorySettings::default().with(|d| d.max_trust_radius_m = 1e-9), "max_trust_radius_m"),
    ] {
        let error = settings
            .validate()
            .and_then(|o| common::propose(&o, &model, &line, &decisions))
            .unwrap_err();
        assert!(
            matches!(error, TrajectoryError::InvalidSetting { field: f, .. } if f == field),
            "{error}"
        );
    }
}
