//! Shared setup of the trajectory tests: the default scenario with held coefficients and
//! equal powers along the straight line.

use starris_channel::{
    BlockControl, BlockInput, BlockOptimiser, BlockOutcome, ChannelModel, Scenario,
    SlotCoefficients, SlotDecision, SurfaceKind, ValidScenario, decisions_along,
    geometry::straight_line_m,
};
use starris_trajectory::{TrajectoryError, TrajectoryOptimiser, TrajectoryReport};

/// The scenario, its normalised energy-splitting model, the straight line and decisions with
/// β = 1/2, θ = 0 on both sides, equal powers and each slot's order sorted by its gains there.
pub(crate) fn held_decisions(
    scenario: Scenario,
) -> (ValidScenario, ChannelModel, Vec<[f64; 2]>, Vec<SlotDecision>) {
    let s = scenario.validate().unwrap();
    let model = ChannelModel::for_scenario(&s, SurfaceKind::EnergySplitting).unwrap();
    let line = straight_line_m(&s);
    let m = model.elements_per_side();
    let coefficients = SlotCoefficients::initial(SurfaceKind::EnergySplitting, m);
    let powers = vec![s.max_power_w() / s.users() as f64; s.users()];
    let decisions = decisions_along(&model, &line, &coefficients, &powers).unwrap();
    (s, model, line, decisions)
}

/// The block from `trajectory_m` and `decisions`, on one thread, never stopped.
#[allow(dead_code)]
pub(crate) fn propose(
    optimiser: &TrajectoryOptimiser,
    model: &ChannelModel,
    trajectory_m: &[[f64; 2]],
    decisions: &[SlotDecision],
) -> Result<BlockOutcome<TrajectoryReport>, TrajectoryError> {
    let input = BlockInput::new(model, trajectory_m, decisions)?;
    optimiser.propose(&input, &BlockControl::single_thread())
}
