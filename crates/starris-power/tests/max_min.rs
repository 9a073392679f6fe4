//! The power block under max–min on one slot with fixed channels, against an exact reference:
//! for a fixed decoding order the guarantees R_k ≥ t are linear in the powers, so bisection on
//! t with a feasibility test is exact (MODEL.md §9).

use starris_channel::{
    BlockControl, DecodingOrder, ObjectiveKind, ObjectiveSpec, Termination, sic_rates_bps_hz,
};
use starris_power::{PowerSettings, SlotPowerInput};

/// The least powers (in order positions, weakest first) giving every user γ = 2^t − 1: from the
/// strongest user (decoded last, no interference) down, p_i ≥ γ (ψ_{i+1} + σ²/g_i), raised to
/// p_{i+1} where the power order (7i) needs it. Each bound grows with the powers after it, so
/// these are the componentwise least feasible powers.
fn least_powers(gains_in_order: &[f64], gamma: f64, noise: f64) -> Vec<f64> {
    let k = gains_in_order.len();
    let mut p = vec![0.0; k];
    let mut after = 0.0;
    for i in (0..k).rev() {
        let need = gamma * (after + noise / gains_in_order[i]);
        p[i] = if i + 1 < k { need.max(p[i + 1]) } else { need };
        after += p[i];
    }
    p
}

/// The max–min rate by bisection on t: feasible iff the least powers fit the budget.
fn max_min_by_bisection(gains_in_order: &[f64], budget: f64, noise: f64) -> f64 {
    let (mut low, mut high) = (0.0f64, 64.0f64);
    for _ in 0..200 {
        let t = 0.5 * (low + high);
        let total: f64 = least_powers(gains_in_order, t.exp2() - 1.0, noise).iter().sum();
        if total <= budget { low = t } else { high = t }
    }
    low
}

#[test]
fn max_min_power_matches_bisection() {
    let optimiser = PowerSettings::default().validate().unwrap();
    let control = BlockControl::single_thread();
    for gains in [
        vec![50.0, 400.0, 3000.0],
        vec![1000.0, 1001.0, 1002.5],
        vec![2.0, 9.0e4],
        vec![7.0, 30.0, 31.0, 800.0, 6.0e5],
    ] {
        let users = gains.len();
        let order = DecodingOrder::by_gain(&gains);
        let start = vec![1.0 / users as f64; users];
        let input = SlotPowerInput {
            gains: &gains,
            order: &order,
            start_w: &start,
            max_power_w: 1.0,
            noise: 1.0,
        };
        let objective = ObjectiveSpec { kind: ObjectiveKind::MaxMin, ..ObjectiveSpec::default() }
            .validate(users)
            .unwrap();
        let found = optimiser.optimise_objective(&[input], &objective, &control).unwrap();
        let rates = sic_rates_bps_hz(&gains, &found.powers_w[0], &order, 1.0).unwrap();
        let low = rates.iter().copied().fold(f64::INFINITY, f64::min);
        let reference = max_min_by_bisection(&gains, 1.0, 1.0);
        assert!(
            (low - reference).abs() <= 1e-6,
            "{gains:?}: block {low} ({:?}, {} steps), bisection {reference}",
            found.termination,
            found.trace.len()
        );
        assert_eq!(found.standing.value, low);
        assert_ne!(found.termination, Termination::SolverTrouble);
        let spread = found.powers_w[0].iter().fold(0.0f64, |m, p| m.max((p - start[0]).abs()));
        assert!(spread > 1e-3, "{gains:?}: max-min is not the equal split");
        assert!(found.powers_w[0].iter().sum::<f64>() <= 1.0 + 1e-12);
    }
}
