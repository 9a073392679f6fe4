//! The optimiser against a solution a researcher could write by hand, where the surface matters
//! (direct links made negligible): fly at full speed to just beside the surface, hover, leave at
//! uniform speed; per slot, each side's phases co-phased to one of its users in closed form and
//! one uniform β from 11 values, the best of those per slot; equal powers.

use starris::{JointSettings, Scenario, Scheme, ValidScenario, evaluate};
use starris_channel::{
    ChannelModel, DecodingOrder, Side, SlotCoefficients, SlotDecision, SurfaceKind, distance,
    evaluate_rates, sic_rates_bps_hz,
};

/// Fly–hover–leave: at `max_step_m` towards `hover_m`, hover, then to the end at uniform speed.
fn fly_hover_leave(s: &ValidScenario, hover_m: [f64; 2]) -> Vec<[f64; 2]> {
    let (start, end, slots, step) = (s.start_m(), s.end_m(), s.slots(), s.max_step_m());
    let towards =
        |a: [f64; 2], b: [f64; 2], t: f64| [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
    let arrive = (distance(start, hover_m) / step).ceil() as usize;
    let leave = (distance(hover_m, end) / step).ceil() as usize;
    assert!(arrive + leave <= slots, "no time to hover");
    let mut points = Vec::with_capacity(slots + 1);
    for i in 0..arrive {
        let t = (i as f64 * step / distance(start, hover_m)).min(1.0);
        points.push(towards(start, hover_m, t));
    }
    points.extend(std::iter::repeat_n(hover_m, slots + 1 - arrive - leave));
    for i in 1..=leave {
        points.push(towards(hover_m, end, i as f64 / leave as f64));
    }
    assert_eq!(points.len(), slots + 1);
    points
}

/// The best per-slot coefficients of the hand-made family and the slot's decision.
fn hand_made_slot(model: &ChannelModel, n: usize, q: [f64; 2], powers_w: &[f64]) -> SlotDecision {
    let s = model.scenario();
    let channel = model.slot(n, q).unwrap();
    let aligned = |k: usize| -> Vec<f64> {
        let h = channel.direct[k].arg();
        channel.cascade[k].iter().map(|c| h - c.arg()).collect()
    };
    let users_of = |side| (0..s.users()).filter(move |&k| s.side(k) == side);
    let mut best: Option<(f64, SlotDecision)> = None;
    for kr in users_of(Side::Reflection) {
        for kt in users_of(Side::Transmission) {
            for step in 0..=10 {
                let beta_r = step as f64 / 10.0;
                let m = model.elements_per_side();
                let coefficients = SlotCoefficients::from_polar(
                    (&vec![beta_r; m], &aligned(kr)),
                    (&vec![1.0 - beta_r; m], &aligned(kt)),
                );
                let gains = channel.gains(&coefficients).unwrap();
                let order = DecodingOrder::by_gain(&gains);
                let rate: f64 = sic_rates_bps_hz(&gains, powers_w, &order, model.noise_power())
                    .unwrap()
                    .iter()
                    .sum();
                if best.as_ref().is_none_or(|(r, _)| rate > *r) {
                    let decision =
                        SlotDecision { coefficients, powers_w: powers_w.to_vec(), order };
                    best = Some((rate, decision));
                }
            }
        }
    }
    best.unwrap().1
}

/// The hand-made solution's objective, bit/s/Hz.
fn hand_made(s: &ValidScenario) -> f64 {
    let model = ChannelModel::for_scenario(s, SurfaceKind::EnergySplitting).unwrap();
    let surface = s.surface_position_m();
    let trajectory = fly_hover_leave(s, [surface[0] + 0.5, surface[1]]);
    let powers = vec![s.max_power_w() / s.users() as f64; s.users()];
    let decisions: Vec<SlotDecision> =
        (0..s.slots()).map(|n| hand_made_slot(&model, n, trajectory[n], &powers)).collect();
    evaluate_rates(&model, &trajectory, &decisions).unwrap().objective_bps_hz
}

/// The default scenario made small (10 slots, 8 elements, three users) with negligible direct
/// links (o₁ = 10), where only the cascade can serve the users.
fn cascade_dominated() -> ValidScenario {
    let mut s = Scenario::small();
    s.uav.slots = 10;
    s.propagation.exponent_uav_user = 10.0;
    s.validate().unwrap()
}

#[test]
fn the_optimiser_beats_the_hand_made_solution_where_the_surface_matters() {
    let s = cascade_dominated();
    let reference = hand_made(&s);
    assert!(reference > 0.0 && reference.is_finite());
    let optimiser = JointSettings { threads: 2, ..JointSettings::default() }.validate().unwrap();
    let result = optimiser.run(&s, Scheme::EnergySplitting).unwrap();
    assert!(evaluate(&s, &result).unwrap().passed);
    assert!(
        result.objective_bps_hz >= reference,
        "energy splitting {} < hand-made {reference}",
        result.objective_bps_hz
    );
}
