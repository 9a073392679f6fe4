//! Runs from each start (MODEL.md §6, "Starts"): the straight line, the hand-made hover, the
//! grid dynamic programme. Each run begins at its start's initial point, passes `evaluate`
//! (which recomputes that point), and the settings carry the start only when it is not the
//! default.

use starris::{
    DpGrid, JointSettings, Scenario, Scheme, StarrisError, Start, dp_trajectory, evaluate,
};
use starris_channel::{ChannelModel, distance, trajectory_violation};

fn quick(start: Start) -> JointSettings {
    JointSettings::default().with(|s| {
        s.start = start;
        s.max_outer_iterations = 2;
        s.beamforming.method = starris::BeamformingMethod::Gradient;
    })
}

#[test]
fn every_start_runs_evaluates_and_begins_where_it_says() {
    let scenario = Scenario::small().validate().unwrap();
    let model = ChannelModel::for_scenario(&scenario, Scheme::EnergySplitting.surface()).unwrap();
    let dp = dp_trajectory(&model, DpGrid::default()).unwrap();
    assert!(trajectory_violation(&scenario, &dp.trajectory_m).largest_m() <= 1e-9);
    let mut initial = Vec::new();
    for start in Start::ALL {
        let result =
            quick(start).validate().unwrap().run(&scenario, Scheme::EnergySplitting).unwrap();
        let report = evaluate(&scenario, &result).unwrap();
        let failed: Vec<_> = report.checks.iter().filter(|c| !c.passed).map(|c| &c.name).collect();
        assert!(report.passed, "{start:?}: {failed:?}");
        assert!(result.objective_bps_hz >= result.initial_objective_bps_hz);
        let json = serde_json::to_value(result.settings).unwrap();
        assert_eq!(
            json.get("start").and_then(|v| v.as_str()),
            (start != Start::StraightLine).then_some(start.name())
        );
        initial.push(result.initial_objective_bps_hz);
    }
    // The programme's start begins at its own score (the sum rate of the initial point on its
    // trajectory), which beats the straight line's, where the UAV never nears the surface.
    assert!(
        (initial[2] - dp.score_bps_hz).abs() <= 1e-9 * dp.score_bps_hz,
        "{} vs {}",
        initial[2],
        dp.score_bps_hz
    );
    assert!(initial[2] > initial[0], "dp {} vs straight line {}", initial[2], initial[0]);
}

#[test]
fn the_programme_keeps_the_side_and_the_speed_limit() {
    for stay in [true, false] {
        let mut s = Scenario::paper();
        s.uav.stay_on_reflection_side = stay;
        let s = s.validate().unwrap();
        let model = ChannelModel::for_scenario(&s, Scheme::EnergySplitting.surface()).unwrap();
        let q = dp_trajectory(&model, DpGrid::default()).unwrap().trajectory_m;
        assert_eq!((q.len(), q[0], q[s.slots()]), (s.slots() + 1, s.start_m(), s.end_m()));
        assert!(q.windows(2).all(|w| distance(w[0], w[1]) <= s.max_step_m()));
        if stay {
            assert!(q.iter().all(|p| p[0] >= s.surface_position_m()[0]));
        }
    }
}

#[test]
fn a_scheme_that_holds_the_straight_line_refuses_another_start() {
    let scenario = Scenario::small().validate().unwrap();
    for start in [Start::Hover, Start::DpGrid] {
        let e = quick(start).validate().unwrap().run(&scenario, Scheme::StraightLine).unwrap_err();
        assert!(matches!(e, StarrisError::StartForScheme { .. }), "{e}");
        assert!(
            e.to_string().contains(start.name()) && e.to_string().contains("straight-line"),
            "{e}"
        );
    }
}
