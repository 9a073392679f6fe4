//! Shared setup of the beamforming tests: the default scenario along the straight line with
//! equal powers, each kind's plain starting coefficients and the orders by gain there.

#![allow(dead_code)] // Each test file and the benchmark use a part.

use starris_channel::{
    ChannelModel, Fading, Normalisation, Scenario, SlotCoefficients, SlotDecision, SurfaceKind,
    decisions_along, geometry::straight_line_m,
};

/// θ = 0 and, per kind: β = 1/2 on both sides (energy splitting), the first half of the
/// elements reflecting and the rest transmitting (mode selection), β = 1 (conventional pair).
pub(crate) fn start_coefficients(kind: SurfaceKind, per_side: usize) -> SlotCoefficients {
    let zero = vec![0.0; per_side];
    let (r, t): (Vec<f64>, Vec<f64>) = match kind {
        SurfaceKind::EnergySplitting => (vec![0.5; per_side], vec![0.5; per_side]),
        SurfaceKind::ModeSelection => {
            (0..per_side).map(|m| if m < per_side / 2 { (1.0, 0.0) } else { (0.0, 1.0) }).unzip()
        }
        SurfaceKind::ConventionalPair => (vec![1.0; per_side], vec![1.0; per_side]),
        SurfaceKind::NoSurface => (vec![], vec![]),
    };
    SlotCoefficients::from_polar((&r, &zero[..r.len()]), (&t, &zero[..t.len()]))
}

/// The model of `kind` on `scenario`, the straight line, and per slot the start decisions.
pub(crate) fn straight_line(
    scenario: Scenario,
    kind: SurfaceKind,
) -> (ChannelModel, Vec<[f64; 2]>, Vec<SlotDecision>) {
    let s = scenario.validate().unwrap();
    let fading = Fading::for_scenario(&s);
    let model = ChannelModel::new(&s, kind, &fading, Normalisation::NoiseNormalised).unwrap();
    let line = straight_line_m(&s);
    let coefficients = start_coefficients(kind, model.elements_per_side());
    let powers = vec![s.max_power_w() / s.users() as f64; s.users()];
    let decisions = decisions_along(&model, &line, &coefficients, &powers).unwrap();
    (model, line, decisions)
}
