//! Algorithm 1: its bounds, the rank-one extraction, small cases against a search of the exact
//! sum rate, and the default scenario along the straight line for the three surface kinds.

mod common;

use proptest::prelude::*;
use starris_channel::{
    BlockControl, BlockInput, BlockOptimiser, ChannelError, Complex64, ControlError, DecodingOrder,
    Scenario, Side, SlotCoefficients, SurfaceKind, User, sic_rates_bps_hz,
};
use starris_conic::{Mat, c64};
use starris_srocr::{
    BeamformingSettings, SlotBeamformingInput, SrocrError, coefficients_from, principal,
    rate_bound, rate_tangent,
};

proptest! {
    #![proptest_config(ProptestConfig { cases: 5000, failure_persistence: None, rng_seed: proptest::test_runner::RngSeed::Fixed(1), ..ProptestConfig::default() })]

    /// log2(1 + 1/(AB)) is jointly convex on A, B > 0, so its tangent plane at (A⁰, B⁰) is below
    /// it everywhere (letter eq. 12), over twelve orders of magnitude, and equal at the point.
    #[test]
    fn taylor_plane_is_a_lower_bound(
        la in -6.0f64..6.0, lb in -6.0f64..6.0, la0 in -6.0f64..6.0, lb0 in -6.0f64..6.0,
    ) {
        let (a, b, a0, b0) = (10f64.powf(la), 10f64.powf(lb), 10f64.powf(la0), 10f64.powf(lb0));
        let exact = rate_bound(a, b);
        prop_assert!(rate_tangent(a0, b0, a, b) <= exact + 1e-12 * (1.0 + exact));
        prop_assert!((rate_tangent(a0, b0, a0, b0) - rate_bound(a0, b0)).abs() <= 1e-14 * (1.0 + rate_bound(a0, b0)));
    }

    /// E = e eᴴ with e = [u; 1] gives back u to 1e-12 and λ_max / Tr = 1.
    #[test]
    fn rank_one_extraction_is_exact(
        parts in prop::collection::vec((0.0f64..1.0, -3.2f64..3.2), 1..41),
    ) {
        let mut e: Vec<c64> = parts.iter().map(|&(r, t)| c64::from_polar(r, t)).collect();
        e.push(c64::new(1.0, 0.0));
        let n = e.len();
        let lifted = Mat::from_fn(n, n, |i, j| e[i] * e[j].conj());
        let found = principal(&lifted).unwrap();
        prop_assert!((found.rank_ratio - 1.0).abs() <= 1e-12);
        let u = coefficients_from(&found.vector);
        for (got, want) in u.iter().zip(&e) {
            prop_assert!((got - want).norm() <= 1e-12, "{got} vs {want}");
        }
        prop_assert!((found.vector[n - 1] - c64::new(1.0, 0.0)).norm() <= 1e-12);
    }
}

/// One slot with `elements` elements and three users (one reflecting, two transmitting) a few
/// metres from a low surface, with a steeper UAV–user path loss (o₁ = 4), so that the cascade is
/// comparable to the direct links and the coefficients matter.
fn small_slot(
    elements: usize,
    kind: SurfaceKind,
) -> (starris_channel::SlotChannel, Vec<f64>, usize) {
    small_slot_of(Scenario::paper(), elements, kind)
}

/// [`small_slot`] from another base scenario (its propagation options).
fn small_slot_of(
    mut scenario: Scenario,
    elements: usize,
    kind: SurfaceKind,
) -> (starris_channel::SlotChannel, Vec<f64>, usize) {
    scenario.surface.elements = elements;
    scenario.surface.height_m = 2.0;
    scenario.propagation.exponent_uav_user = 4.0;
    scenario.uav.slots = 1;
    scenario.uav.start_m = [5.0, -5.0];
    scenario.uav.end_m = [5.0, 5.0];
    scenario.users = vec![
        User { name: "R1".into(), side: Side::Reflection, position_m: [3.0, 2.0] },
        User { name: "T1".into(), side: Side::Transmission, position_m: [-3.0, -2.0] },
        User { name: "T2".into(), side: Side::Transmission, position_m: [-2.0, 3.0] },
    ];
    let s = scenario.validate().unwrap();
    let model = starris_channel::ChannelModel::for_scenario(&s, kind).unwrap();
    let channel = model.slot(0, s.start_m()).unwrap();
    (channel, vec![s.max_power_w() / 3.0; 3], model.elements_per_side())
}

/// The exact sum rate of a feasible point of P1 for the slot's decoding order, −∞ where the
/// gains break that order (7h).
fn exact_rate(
    channel: &starris_channel::SlotChannel,
    powers: &[f64],
    order: &DecodingOrder,
    c: &SlotCoefficients,
) -> f64 {
    let gains = channel.gains(c).unwrap();
    if order.gain_order_violation(&gains) > 0.0 {
        return f64::NEG_INFINITY;
    }
    sic_rates_bps_hz(&gains, powers, order, 1.0).unwrap().iter().sum()
}

/// Energy-splitting coefficients from a parameter vector [β_1…β_M, θ^r_1…, θ^t_1…].
fn es_point(x: &[f64], m: usize) -> SlotCoefficients {
    SlotCoefficients::from_polar(
        (&x[..m], &x[m..2 * m]),
        (&x[..m].iter().map(|b| 1.0 - b).collect::<Vec<_>>(), &x[2 * m..]),
    )
}

/// The best exact sum rate found by coordinate search (each coordinate over a grid of 48 values,
/// then refined by halving the grid step around the best, sweeps until no gain) from `starts`
/// random starting points: a multi-start local method over β and θ.
fn multistart_best(
    channel: &starris_channel::SlotChannel,
    powers: &[f64],
    order: &DecodingOrder,
    m: usize,
    starts: usize,
) -> f64 {
    let mut state = 0x9e3779b97f4a7c15u64;
    let mut uniform = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let tau = std::f64::consts::TAU;
    let mut best = f64::NEG_INFINITY;
    for _ in 0..starts {
        let mut x: Vec<f64> =
            (0..3 * m).map(|i| if i < m { uniform() } else { tau * uniform() }).collect();
        let mut value = exact_rate(channel, powers, order, &es_point(&x, m));
        loop {
            let before = value;
            for i in 0..3 * m {
                let (lo, hi) = if i < m { (0.0, 1.0) } else { (0.0, tau) };
                let mut step = (hi - lo) / 48.0;
                let mut centre = x[i];
                for round in 0..6 {
                    let count = if round == 0 { 48 } else { 8 };
                    for j in 0..=count {
                        let candidate = if round == 0 {
                            lo + step * j as f64
                        } else {
                            centre + step * (j as f64 - count as f64 / 2.0)
                        };
                        let candidate = if i < m {
                            candidate.clamp(0.0, 1.0)
                        } else {
                            candidate.rem_euclid(tau)
                        };
                        let mut y = x.clone();
                        y[i] = candidate;
                        let v = exact_rate(channel, powers, order, &es_point(&y, m));
                        if v > value {
                            (value, x) = (v, y);
                        }
                    }
                    centre = x[i];
                    step /= 4.0;
                }
            }
            if value <= before + 1e-12 {
                break;
            }
        }
        best = best.max(value);
    }
    best
}

/// Small cases (M = 2, 4, 6; one slot): Algorithm 1 for energy splitting reaches within 1% of
/// the best exact sum rate of a 20-start coordinate search over β and θ (feasible points of P1
/// for the slot's decoding order only), and improves on its start.
#[test]
fn small_cases_match_a_multistart_search() {
    let beamformer = BeamformingSettings::default().validate().unwrap();
    for m in [2, 4, 6] {
        let (channel, powers, per_side) = small_slot(m, SurfaceKind::EnergySplitting);
        let start = SlotCoefficients::initial(SurfaceKind::EnergySplitting, per_side);
        let order = DecodingOrder::by_gain(&channel.gains(&start).unwrap());
        let result = beamformer
            .optimise_slot(&SlotBeamformingInput {
                channel: &channel,
                kind: SurfaceKind::EnergySplitting,
                start: &start,
                powers_w: &powers,
                order: &order,
                noise: 1.0,
                objective: None,
            })
            .unwrap();
        let searched = multistart_best(&channel, &powers, &order, per_side, 20);
        let ours = exact_rate(&channel, &powers, &order, &result.coefficients);
        assert!((ours - result.exact_after_bps_hz).abs() <= 1e-12 * ours);
        // Measured: M = 2: 6.89342 vs 6.89342; M = 4: 7.58437 vs 7.58405; M = 6: 8.12247 vs
        // 8.12180 (from a start of 5.85 to 5.99).
        assert!(ours >= 0.99 * searched, "M = {m}: SROCR {ours} vs search {searched}");
        assert!(result.exact_after_bps_hz > result.exact_before_bps_hz, "M = {m}: {result:?}");
    }
}

/// Without direct links (only the cascade serves, MODEL.md §3): every surface kind reaches rank
/// one on every side in some step (with the auxiliary coordinate t, λ_max/Tr stayed at most
/// M/(M + 1)), and energy splitting reaches within 1% of the 20-start search, as with direct
/// links.
#[test]
fn without_direct_links_srocr_reaches_rank_one() {
    let beamformer = BeamformingSettings::default().validate().unwrap();
    let mut scenario = Scenario::paper();
    scenario.propagation.direct_link = false;
    for kind in
        [SurfaceKind::EnergySplitting, SurfaceKind::ModeSelection, SurfaceKind::ConventionalPair]
    {
        for m in [2, 4, 6] {
            let (channel, powers, per_side) = small_slot_of(scenario.clone(), m, kind);
            assert!(channel.direct.iter().all(|h| h.norm() == 0.0));
            let start = SlotCoefficients::initial(kind, per_side);
            let order = DecodingOrder::by_gain(&channel.gains(&start).unwrap());
            let input = SlotBeamformingInput {
                channel: &channel,
                kind,
                start: &start,
                powers_w: &powers,
                order: &order,
                noise: 1.0,
                objective: None,
            };
            let result = beamformer.optimise_slot(&input).unwrap();
            let rank_one = result.trace.iter().any(|step| {
                step.rank_ratio.iter().all(|r| r.is_nan() || 1.0 - r <= 1e-4)
                    && step.rank_ratio.iter().any(|r| !r.is_nan())
            });
            assert!(rank_one, "{kind:?}, M = {m}: {:?}", result.status);
            // One element per side and no direct link: its phase changes nothing.
            if per_side > 1 {
                assert!(
                    result.exact_after_bps_hz > result.exact_before_bps_hz,
                    "{kind:?}, M = {m}"
                );
            }
            assert!(result.exact_after_bps_hz >= result.exact_before_bps_hz, "{kind:?}, M = {m}");
            if kind == SurfaceKind::EnergySplitting {
                let searched = multistart_best(&channel, &powers, &order, per_side, 20);
                let ours = exact_rate(&channel, &powers, &order, &result.coefficients);
                assert!(ours >= 0.99 * searched, "M = {m}: SROCR {ours} vs search {searched}");
            }
        }
    }
}

/// The default scenario along the straight line (M = 40, equal powers): the rank criterion on
/// at least 95% of slots, never worse than the start on any slot, better on the total; then
/// energy splitting ≥ mode selection ≥ the conventional pair on the 30-slot average.
#[test]
fn default_scenario_along_the_straight_line() {
    let beamformer = BeamformingSettings::default().validate().unwrap();
    let mut averages = Vec::new();
    for kind in
        [SurfaceKind::EnergySplitting, SurfaceKind::ModeSelection, SurfaceKind::ConventionalPair]
    {
        let (model, line, decisions) = common::straight_line(Scenario::paper(), kind);
        let slots = beamformer
            .propose(
                &BlockInput::new(&model, &line, &decisions).unwrap(),
                &BlockControl::new(2).unwrap(),
            )
            .unwrap()
            .report
            .slots;
        for (n, slot) in slots.iter().enumerate() {
            assert!(slot.exact_after_bps_hz >= slot.exact_before_bps_hz, "{kind:?}: {slot:?}");
            // The stored rate is the exact rate of the stored coefficients, order and powers.
            let gains = model.slot(n, line[n]).unwrap().gains(&slot.coefficients).unwrap();
            assert_eq!(slot.decision.order.gain_order_violation(&gains), 0.0);
            let rate: f64 =
                sic_rates_bps_hz(&gains, &slot.decision.powers_w, &slot.decision.order, 1.0)
                    .unwrap()
                    .iter()
                    .sum();
            assert!((rate - slot.exact_after_bps_hz).abs() <= 1e-12 * rate);
        }
        let before: f64 = slots.iter().map(|s| s.exact_before_bps_hz).sum();
        let after: f64 = slots.iter().map(|s| s.exact_after_bps_hz).sum();
        assert!(after > before + 1.0, "{kind:?}: {before} -> {after}");
        if kind == SurfaceKind::EnergySplitting {
            let rank_one =
                slots.iter().filter(|s| s.rank_ratio.iter().all(|r| *r >= 1.0 - 1e-4)).count();
            assert!(
                rank_one * 100 >= 95 * slots.len(),
                "{rank_one} of {} slots rank one",
                slots.len()
            );
        }
        averages.push(after / slots.len() as f64);
    }
    assert!(averages[0] >= averages[1] && averages[1] >= averages[2], "{averages:?}");
}

#[test]
fn invalid_settings_are_refused() {
    for (settings, field) in [
        (BeamformingSettings::default().with(|d| d.rank_tolerance = 0.0), "rank_tolerance"),
        (BeamformingSettings::default().with(|d| d.max_iterations = 0), "max_iterations"),
        (BeamformingSettings::default().with(|d| d.initial_delta = Some(2.0)), "initial_delta"),
        (
            BeamformingSettings::default().with(|d| d.solver_tolerance = f64::NAN),
            "solver_tolerance",
        ),
    ] {
        assert!(
            matches!(settings.validate(), Err(SrocrError::InvalidSetting { field: f, .. }) if f == field)
        );
    }
}

#[test]
fn malformed_inputs_are_refused() {
    let beamformer = BeamformingSettings::default().validate().unwrap();
    let (model, line, decisions) =
        common::straight_line(Scenario::paper(), SurfaceKind::EnergySplitting);
    let field = |e: ChannelError| e.field().map(str::to_owned);
    assert_eq!(
        BlockInput::new(&model, &line, &decisions[1..]).map_err(field).err(),
        Some(Some("decisions".to_owned()))
    );
    assert_eq!(
        BlockInput::new(&model, &line[1..], &decisions).map_err(field).err(),
        Some(Some("trajectory_m".to_owned()))
    );
    assert!(matches!(BlockControl::new(0), Err(ControlError::Threads { threads: 0, .. })));
    let channel = model.slot(0, line[0]).unwrap();
    let d = &decisions[0];
    let short =
        SlotCoefficients { reflection: vec![Complex64::new(1.0, 0.0); 3], transmission: vec![] };
    let error = beamformer
        .optimise_slot(&SlotBeamformingInput {
            channel: &channel,
            kind: SurfaceKind::EnergySplitting,
            start: &short,
            powers_w: &d.powers_w,
            order: &d.order,
            noise: 1.0,
            objective: None,
        })
        .unwrap_err();
    assert!(matches!(error, SrocrError::Channel(_)), "{error}");
    let error = beamformer
        .optimise_slot(&SlotBeamformingInput {
            channel: &channel,
            kind: SurfaceKind::EnergySplitting,
            start: &d.coefficients,
            powers_w: &[f64::NAN; 5],
            order: &d.order,
            noise: 1.0,
            objective: None,
        })
        .unwrap_err();
    assert!(matches!(error, SrocrError::Channel(_)), "{error}");
}

/// The SROCR path itself: with υ = 1e-9 the near-rank-one relaxations of the default scenario
/// (λ_max/Tr about 1 − 1e-7) do get the constraint e_maxᴴ E e_max ≥ α Tr E, with α > 0; every
/// step solved to full accuracy honours it (to 1e-6; steps at α = 1, the degenerate case of
/// docs/sdp-solver.md §6, end almost optimal and are not counted), and the slot ends no worse
/// than its start.
#[test]
fn srocr_constraint_holds_when_it_is_imposed() {
    // As the letter writes it: the polish ends these slots before any constraint is needed.
    let beamformer = BeamformingSettings::default()
        .with(|d| {
            d.rank_tolerance = 1e-9;
            d.max_iterations = 12;
            d.rank_one_polish = false;
        })
        .validate()
        .unwrap();
    let (model, line, decisions) =
        common::straight_line(Scenario::paper(), SurfaceKind::EnergySplitting);
    let mut imposed = 0;
    for n in [0, 15, 29] {
        let channel = model.slot(n, line[n]).unwrap();
        let result = beamformer
            .optimise_slot(&SlotBeamformingInput::from_decision(
                &channel,
                SurfaceKind::EnergySplitting,
                &decisions[n],
                1.0,
            ))
            .unwrap();
        assert!(result.exact_after_bps_hz >= result.exact_before_bps_hz);
        for step in result.trace.iter().filter(|s| s.status == starris_conic::Status::Optimal) {
            for p in Side::BOTH {
                if step.alpha[p] > 0.0 {
                    imposed += 1;
                    assert!(step.rank_ratio[p] >= step.alpha[p] - 1e-6, "slot {n}: {step:?}");
                }
            }
        }
    }
    assert!(imposed > 0, "the SROCR constraint was never imposed");
}

/// Where the UAV hovers (the same point in every slot; fading held over the flight, 30 dB of
/// direct-link loss, mode selection), a slot whose own start leads SROCR to a poorer local
/// optimum than a neighbour's coefficients ends at least at that neighbour's exact rate. The
/// neighbour is planted: every element transmitting, co-phased to the transmission user T2.
#[test]
fn hovering_slots_start_from_their_best_neighbour() {
    let mut scenario = Scenario::paper();
    scenario.seed = 4;
    scenario.surface.elements = 10;
    scenario.propagation.direct_link_loss_db = 30.0;
    scenario.fading.coherence = starris_channel::Coherence::Flight;
    let kind = SurfaceKind::ModeSelection;
    let (model, line, _) = common::straight_line(scenario, kind);
    let hover = vec![[0.8, -0.25]; line.len()];
    let m = model.elements_per_side();
    let powers = vec![model.scenario().max_power_w() / 5.0; 5];
    let plain = starris_channel::decisions_along(
        &model,
        &hover,
        &SlotCoefficients::initial(kind, m),
        &powers,
    )
    .unwrap();
    let channel = model.slot(1, hover[1]).unwrap();
    let theta: Vec<f64> =
        channel.cascade[3].iter().map(|c| channel.direct[3].arg() - c.arg()).collect();
    let cophased = SlotCoefficients::from_polar((&vec![0.0; m], &theta), (&vec![1.0; m], &theta));
    let mut planted = plain.clone();
    let gains = channel.gains(&cophased).unwrap();
    planted[0] = starris_channel::SlotDecision {
        coefficients: cophased.clone(),
        powers_w: powers.clone(),
        order: DecodingOrder::by_gain(&gains),
    };
    let neighbour: f64 =
        sic_rates_bps_hz(&gains, &powers, &planted[0].order, 1.0).unwrap().iter().sum();
    let beamformer = BeamformingSettings::default().validate().unwrap();
    let alone = beamformer
        .optimise_slot(&SlotBeamformingInput::from_decision(&channel, kind, &plain[1], 1.0))
        .unwrap();
    assert!(
        alone.exact_after_bps_hz < neighbour,
        "from its own start: {} vs {neighbour}",
        alone.exact_after_bps_hz
    );
    let slots = beamformer
        .propose(
            &BlockInput::new(&model, &hover, &planted).unwrap(),
            &BlockControl::new(2).unwrap(),
        )
        .unwrap()
        .report
        .slots;
    assert!(slots[1].exact_after_bps_hz >= neighbour, "{:?} below {neighbour}", slots[1]);
}

/// The largest partial derivative of the exact sum rate at `decision` (its order and powers held)
/// over energy splitting's angles: u^r_m = cos φ_m e^{jθ^r_m}, u^t_m = sin φ_m e^{jθ^t_m}; central
/// differences.
fn split_gradient_norm(
    channel: &starris_channel::SlotChannel,
    decision: &starris_channel::SlotDecision,
) -> f64 {
    let (r, t) = (&decision.coefficients.reflection, &decision.coefficients.transmission);
    let m = r.len();
    let phi = r.iter().zip(t).map(|(r, t)| t.norm().atan2(r.norm()));
    let x: Vec<f64> = phi.chain(r.iter().chain(t).map(|u| u.arg())).collect();
    let rate = |x: &[f64]| -> f64 {
        let c = SlotCoefficients {
            reflection: (0..m).map(|i| Complex64::from_polar(x[i].cos(), x[m + i])).collect(),
            transmission: (0..m).map(|i| Complex64::from_polar(x[i].sin(), x[2 * m + i])).collect(),
        };
        let gains = channel.gains(&c).unwrap();
        sic_rates_bps_hz(&gains, &decision.powers_w, &decision.order, 1.0).unwrap().iter().sum()
    };
    let h = 1e-6;
    (0..x.len())
        .map(|i| {
            let (mut up, mut down) = (x.clone(), x.clone());
            up[i] += h;
            down[i] -= h;
            ((rate(&up) - rate(&down)) / (2.0 * h)).abs()
        })
        .fold(0.0, f64::max)
}

/// Without direct links, from the straight line, Algorithm 1 as the letter writes it creeps: it
/// hits the cap of 50 solves away from a stationary point (docs/performance.md). With
/// `rank_one_polish` (the default) the slot converges in a quarter of the solves, at least as
/// high, at a stationary point of the exact rate in its own decoding order.
#[test]
fn the_rank_one_polish_ends_where_the_creep_would_not() {
    let mut scenario = Scenario::paper();
    scenario.propagation.direct_link = false;
    let kind = SurfaceKind::EnergySplitting;
    let (model, line, decisions) = common::straight_line(scenario, kind);
    let n = 12;
    let channel = model.slot(n, line[n]).unwrap();
    let input = SlotBeamformingInput::from_decision(&channel, kind, &decisions[n], 1.0);
    let run = |settings: BeamformingSettings| settings.validate().unwrap().optimise_slot(&input);
    let polished = run(BeamformingSettings::default()).unwrap();
    let letter = run(BeamformingSettings::default().with(|d| d.rank_one_polish = false)).unwrap();
    assert_eq!(polished.status.termination, starris_channel::Termination::Converged);
    assert!(!polished.ascent.is_empty() && letter.ascent.is_empty());
    assert!(
        polished.trace.len() * 4 <= letter.trace.len(),
        "{} solves polished, {} as the letter writes it",
        polished.trace.len(),
        letter.trace.len()
    );
    assert!(polished.exact_after_bps_hz >= letter.exact_after_bps_hz, "{polished:?} {letter:?}");
    let polished_gradient = split_gradient_norm(&channel, &polished.decision);
    let letter_gradient = split_gradient_norm(&channel, &letter.decision);
    assert!(polished_gradient <= 2e-5, "polished: |∂R/∂x|∞ = {polished_gradient}");
    assert!(letter_gradient >= 1e-3, "the letter's loop: |∂R/∂x|∞ = {letter_gradient}");
}

/// With `rank_one_polish`, a side that an SROCR constraint brought to rank one keeps the
/// constraint, with α at most 1 − υ/2 (MODEL.md §3): without direct links, from the straight
/// line, the constraint is held and capped, and every solved step honours it.
#[test]
fn the_polish_holds_the_constraint_that_brought_a_side_to_rank_one() {
    let mut scenario = Scenario::paper();
    scenario.propagation.direct_link = false;
    let kind = SurfaceKind::EnergySplitting;
    let settings = BeamformingSettings::default().validate().unwrap();
    let tolerance = BeamformingSettings::default().rank_tolerance;
    let cap = 1.0 - 0.5 * tolerance;
    let (model, line, decisions) = common::straight_line(scenario, kind);
    let (mut held, mut capped) = (0, 0);
    for n in [0, 7, 13] {
        let channel = model.slot(n, line[n]).unwrap();
        let input = SlotBeamformingInput::from_decision(&channel, kind, &decisions[n], 1.0);
        let result = settings.optimise_slot(&input).unwrap();
        assert!(result.exact_after_bps_hz >= result.exact_before_bps_hz, "slot {n}");
        for (i, step) in result.trace.iter().enumerate() {
            for p in Side::BOTH.into_iter().filter(|&p| step.alpha[p] > 0.0) {
                assert!(step.alpha[p] <= cap, "slot {n}, solve {i}: α above the cap: {step:?}");
                capped += usize::from(step.alpha[p] == cap);
                let rank_one_before = i > 0
                    && result.trace[i - 1].alpha[p] > 0.0
                    && 1.0 - result.trace[i - 1].rank_ratio[p] <= tolerance;
                held += usize::from(rank_one_before);
                if step.status == starris_conic::Status::Optimal {
                    assert!(step.rank_ratio[p] >= step.alpha[p] - 1e-6, "slot {n}: {step:?}");
                }
            }
        }
    }
    assert!(held > 0 && capped > 0, "held {held} times, capped {capped} times");
}
