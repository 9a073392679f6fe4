//! A crate outside the workspace that depends on starris-channel and starris-sdp by path only:
//! `cargo xtask downstream` builds and runs it, so the two crates work as plain dependencies.

use starris_channel::{
    ChannelModel, Scenario, SlotCoefficients, SurfaceKind, decisions_along, evaluate_rates,
    geometry::straight_line_m,
};
use starris_sdp::{Block, ProblemBuilder, Settings, Status, c64};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // The channel model: the default scenario's objective along the straight line.
    let scenario = Scenario::paper().validate()?;
    let kind = SurfaceKind::EnergySplitting;
    let model = ChannelModel::for_scenario(&scenario, kind)?;
    let line = straight_line_m(&scenario);
    let powers_w = vec![scenario.max_power_w() / scenario.users() as f64; scenario.users()];
    let coefficients = SlotCoefficients::initial(kind, model.elements_per_side());
    let decisions = decisions_along(&model, &line, &coefficients, &powers_w)?;
    let report = evaluate_rates(&model, &line, &decisions)?;
    let rates: f64 = report.rate_bps_hz.iter().flatten().sum();
    assert!((rates - report.objective_bps_hz).abs() <= 1e-9 * report.objective_bps_hz);

    // The SDP solver: minimise Re Tr(C X) s.t. Tr X = 1, X ⪰ 0; the value is λ_min(C) = −√2
    // for C = [[0, 1 + j], [1 − j, 0]].
    let mut p = ProblemBuilder::new(vec![Block::hermitian(2)]);
    p.objective_entry(0, 0, 1, c64::new(1.0, 1.0));
    let trace = p.add_constraint(1.0);
    for i in 0..2 {
        p.constraint_entry(trace, 0, i, i, c64::new(1.0, 0.0));
    }
    let solution = Settings::default().validate()?.solve(&p.build()?);
    assert_eq!(solution.status, Status::Optimal);
    assert!((solution.primal_objective + 2f64.sqrt()).abs() < 1e-7);

    println!(
        "downstream: objective {:.4} bit/s/Hz along the line; SDP value {:.9} in {} iterations",
        report.objective_bps_hz, solution.primal_objective, solution.iterations
    );
    Ok(())
}
