//! Shared setup of the beamforming tests: the default scenario along the straight line with
//! equal powers, each kind's `SlotCoefficients::initial` and the orders by gain there.

#![allow(dead_code)] // Each test file and the benchmark use a part.

use starris_channel::{
    ChannelModel, Scenario, SlotCoefficients, SlotDecision, SurfaceKind, decisions_along,
    geometry::straight_line_m,
};

/// The model of `kind` on `scenario`, the straight line, and per slot the start decisions.
pub(crate) fn straight_line(
    scenario: Scenario,
    kind: SurfaceKind,
) -> (ChannelModel, Vec<[f64; 2]>, Vec<SlotDecision>) {
    let s = scenario.validate().unwrap();
    let model = ChannelModel::for_scenario(&s, kind).unwrap();
    let line = straight_line_m(&s);
    let coefficients = SlotCoefficients::initial(kind, model.elements_per_side());
    let powers = vec![s.max_power_w() / s.users() as f64; s.users()];
    let decisions = decisions_along(&model, &line, &coefficients, &powers).unwrap();
    (model, line, decisions)
}
