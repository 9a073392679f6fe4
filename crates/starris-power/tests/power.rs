//! Algorithm 3 against the closed form, the bounds it relies on, and refused inputs.

use proptest::prelude::*;
use starris_channel::{
    BlockControl, BlockInput, BlockOptimiser, ControlError, DecodingOrder, Termination,
    sic_rates_bps_hz,
};
use starris_power::{
    PowerError, PowerSettings, SlotPower, SlotPowerInput, equal_split, surrogate_bps_hz,
};

/// Algorithm 3 on one slot (gains, order, budget, start; noise 1) with `settings`.
fn optimise_slot(
    gains: &[f64],
    order: &DecodingOrder,
    max_power_w: f64,
    start_w: &[f64],
    settings: &PowerSettings,
) -> Result<SlotPower, PowerError> {
    let input = SlotPowerInput { gains, order, start_w, max_power_w, noise: 1.0 };
    settings.validate()?.optimise_slot(&input)
}

/// Gains (noise-normalised) from exponents in [−1, 4], sorted so that `order` is the weakest-
/// first order, and a feasible start: non-increasing powers along the order within the budget.
fn instance(
    exponents: &[f64],
    shares: &[f64],
    fill: f64,
    shuffle: &[u32],
    budget: f64,
) -> (Vec<f64>, DecodingOrder, Vec<f64>) {
    let k = exponents.len();
    let mut sorted: Vec<f64> = exponents.iter().map(|e| 10f64.powf(*e)).collect();
    sorted.sort_by(f64::total_cmp);
    let mut order: Vec<usize> = (0..k).collect();
    order.sort_by_key(|&u| shuffle[u]);
    let mut gains = vec![0.0; k];
    let mut start = vec![0.0; k];
    let mut descending: Vec<f64> = shares.to_vec();
    descending.sort_by(|a, b| b.total_cmp(a));
    let total: f64 = descending.iter().sum::<f64>().max(1e-12);
    for (i, &u) in order.iter().enumerate() {
        gains[u] = sorted[i];
        start[u] = descending[i] / total * fill * budget;
    }
    (gains, DecodingOrder::from_indices(order, k).unwrap(), start)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 4000, failure_persistence: None, rng_seed: proptest::test_runner::RngSeed::Fixed(1), ..ProptestConfig::default() })]

    /// From random feasible starts (K from 2 to 8) the SCA converges to P_max/K per user (run
    /// locally with 20 000 cases four times before this count was set).
    #[test]
    fn sca_converges_to_the_equal_split(
        k in 2usize..=8,
        exponents in prop::collection::vec(-1.0f64..4.0, 8),
        shares in prop::collection::vec(0.0f64..1.0, 8),
        fill in 0.05f64..1.0,
        shuffle in prop::collection::vec(any::<u32>(), 8),
        budget in 0.1f64..10.0,
    ) {
        let (gains, order, start) = instance(&exponents[..k], &shares[..k], fill, &shuffle[..k], budget);
        let result = optimise_slot(&gains, &order, budget, &start, &PowerSettings::default()).unwrap();
        prop_assert_eq!(result.termination, Termination::Optimal);
        for (p, q) in result.powers_w.iter().zip(equal_split(k, budget)) {
            prop_assert!((p - q).abs() <= 1e-6 * q, "{:?} vs {}", result.powers_w, q);
        }
        // The exact objective trace never decreases from the start.
        let start_rate: f64 = sic_rates_bps_hz(&gains, &start, &order, 1.0).unwrap().iter().sum();
        prop_assert!(result.sum_rate_bps_hz >= start_rate - 1e-12);
        for pair in result.trace.windows(2) {
            prop_assert!(pair[1].exact_bps_hz >= pair[0].exact_bps_hz - 1e-12);
        }
        let certificate = result.certificate.expect("an optimal slot carries its certificate");
        prop_assert!(certificate.smallest_multiplier >= -1e-12);
    }

    /// Σ R̄ ≤ Σ R everywhere (f(ψ) = log2(gψ' + 1) concave ⇒ its tangent is above it) and = at ψ⁰.
    #[test]
    fn surrogate_is_a_tight_lower_bound(
        k in 1usize..=8,
        exponents in prop::collection::vec(-1.0f64..4.0, 8),
        a in prop::collection::vec(0.0f64..1.0, 8),
        b in prop::collection::vec(0.0f64..1.0, 8),
    ) {
        let mut g: Vec<f64> = exponents[..k].iter().map(|e| 10f64.powf(*e)).collect();
        g.sort_by(f64::total_cmp);
        let psi_of = |p: &[f64]| (0..k).map(|i| p[i..k].iter().sum::<f64>()).collect::<Vec<f64>>();
        let (psi, psi0) = (psi_of(&a[..k]), psi_of(&b[..k]));
        let order = DecodingOrder::from_indices((0..k).collect(), k).unwrap();
        let exact = |psi: &[f64]| {
            let p: Vec<f64> = (0..k).map(|i| psi[i] - if i + 1 < k { psi[i + 1] } else { 0.0 }).collect();
            sic_rates_bps_hz(&g, &p, &order, 1.0).unwrap().iter().sum::<f64>()
        };
        prop_assert!(surrogate_bps_hz(&g, &psi, &psi0, 1.0) <= exact(&psi) + 1e-12);
        prop_assert!((surrogate_bps_hz(&g, &psi0, &psi0, 1.0) - exact(&psi0)).abs() <= 1e-12 * (1.0 + exact(&psi0)));
    }

    /// The equal split is at least as good as any feasible allocation (MODEL.md §5).
    #[test]
    fn equal_split_beats_feasible_allocations(
        k in 2usize..=8,
        exponents in prop::collection::vec(-1.0f64..4.0, 8),
        shares in prop::collection::vec(0.0f64..1.0, 8),
        fill in 0.0f64..1.0,
        shuffle in prop::collection::vec(any::<u32>(), 8),
    ) {
        let (gains, order, start) = instance(&exponents[..k], &shares[..k], fill, &shuffle[..k], 1.0);
        let rate = |p: &[f64]| sic_rates_bps_hz(&gains, p, &order, 1.0).unwrap().iter().sum::<f64>();
        prop_assert!(rate(&equal_split(k, 1.0)) >= rate(&start) - 1e-12);
    }
}

fn simple() -> (Vec<f64>, DecodingOrder, Vec<f64>) {
    (
        vec![1.0, 4.0, 9.0],
        DecodingOrder::from_indices(vec![0, 1, 2], 3).unwrap(),
        vec![0.5, 0.3, 0.2],
    )
}

#[test]
fn gains_against_the_order() {
    let (_, order, start) = simple();
    let error = optimise_slot(&[4.0, 1.0, 9.0], &order, 1.0, &start, &PowerSettings::default())
        .unwrap_err();
    assert_eq!(error, PowerError::GainsAgainstOrder { position: 0, weaker: 4.0, stronger: 1.0 });
}

#[test]
fn negative_or_nan_budget() {
    let (gains, order, start) = simple();
    for budget in [-1.0, 0.0, f64::NAN] {
        let error =
            optimise_slot(&gains, &order, budget, &start, &PowerSettings::default()).unwrap_err();
        assert!(matches!(error, PowerError::Budget { .. }), "{error}");
    }
}

#[test]
fn malformed_inputs() {
    let (gains, order, start) = simple();
    let s = PowerSettings::default();
    assert!(matches!(
        optimise_slot(&gains[..2], &order, 1.0, &start, &s),
        Err(PowerError::Length { field: "gains", .. })
    ));
    assert!(matches!(
        optimise_slot(&[1.0, f64::NAN, 9.0], &order, 1.0, &start, &s),
        Err(PowerError::NotFinite { field: "gains", index: 1, .. })
    ));
    assert!(matches!(
        optimise_slot(&gains, &order, 1.0, &[0.9, 0.9, 0.9], &s),
        Err(PowerError::InfeasibleStart { .. })
    ));
    assert!(matches!(
        optimise_slot(&gains, &order, 1.0, &[0.1, 0.2, 0.3], &s),
        Err(PowerError::InfeasibleStart { .. })
    ));
    assert!(matches!(
        optimise_slot(&gains, &order, 1.0, &start, &s.with(|d| d.max_iterations = 0)),
        Err(PowerError::InvalidSetting { .. })
    ));
}

/// A start far from the optimum needs real SCA steps (the crossover alone cannot certify it),
/// and the trace records them.
#[test]
fn far_start_takes_sca_steps() {
    let gains = [3000.0, 3010.0, 0.2];
    let order = DecodingOrder::by_gain(&gains);
    let mut start = [0.0; 3];
    start[order.as_slice()[0]] = 1.0;
    let result = optimise_slot(&gains, &order, 1.0, &start, &PowerSettings::default()).unwrap();
    assert_eq!(result.termination, Termination::Optimal);
    assert!(!result.trace.is_empty() && result.trace.iter().any(|e| e.accepted));
    for p in result.powers_w {
        assert!((p - 1.0 / 3.0).abs() <= 1e-6 / 3.0);
    }
}

/// The block on the default scenario along the straight line (M = 40, β = 1/2, θ = 0), from all
/// power on each slot's weakest user: every slot ends at the equal split with a KKT
/// certificate, on one thread and on two alike; malformed blocks are refused, a bad slot by
/// its index.
#[test]
fn the_block_certifies_every_slot_and_names_a_bad_one() {
    use starris_channel::{
        ChannelModel, Scenario, SlotCoefficients, SurfaceKind, decisions_along,
        geometry::straight_line_m,
    };
    let s = Scenario::paper().validate().unwrap();
    let model = ChannelModel::for_scenario(&s, SurfaceKind::EnergySplitting).unwrap();
    let line = straight_line_m(&s);
    let coefficients =
        SlotCoefficients::initial(SurfaceKind::EnergySplitting, model.elements_per_side());
    let equal = equal_split(s.users(), s.max_power_w());
    let mut decisions = decisions_along(&model, &line, &coefficients, &equal).unwrap();
    for d in &mut decisions {
        d.powers_w = vec![0.0; s.users()];
        d.powers_w[d.order.as_slice()[0]] = s.max_power_w();
    }
    let optimiser = PowerSettings::default().validate().unwrap();
    let input = BlockInput::new(&model, &line, &decisions).unwrap();
    let one = optimiser.propose(&input, &BlockControl::new(1).unwrap()).unwrap();
    let two = optimiser.propose(&input, &BlockControl::new(2).unwrap()).unwrap();
    assert_eq!(one, two);
    for (n, decision) in one.decisions.iter().enumerate() {
        assert_eq!(decision.powers_w, one.report.slots[n].powers_w);
        assert_eq!(
            (&decision.coefficients, &decision.order),
            (&decisions[n].coefficients, &decisions[n].order)
        );
    }
    let one = one.report;
    assert_eq!(one.slots.len(), s.slots());
    for slot in &one.slots {
        assert_eq!(slot.termination, Termination::Optimal);
        assert_eq!(slot.termination.name(), "optimal");
        for (p, q) in slot.powers_w.iter().zip(&equal) {
            assert!((p - q).abs() <= 1e-6 * q, "{:?}", slot.powers_w);
        }
    }
    let short = BlockInput::new(&model, &line[1..], &decisions).unwrap_err();
    assert_eq!(short.to_string(), "invalid trajectory_m: has length 30, expected 31");
    let short = BlockInput::new(&model, &line, &decisions[1..]).unwrap_err();
    assert_eq!(short.to_string(), "invalid decisions: has length 29, expected 30");
    assert!(matches!(BlockControl::new(0), Err(ControlError::Threads { threads: 0, .. })));
    decisions[7].powers_w[0] = f64::NAN;
    let input = BlockInput::new(&model, &line, &decisions).unwrap();
    let error = optimiser.propose(&input, &BlockControl::new(2).unwrap()).unwrap_err();
    assert!(matches!(&error, PowerError::Slot { slot: 7, .. }), "{error}");
    assert!(error.to_string().starts_with("slot 7: "), "{error}");
}
