//! A solution a researcher could write by hand, the yardstick of the joint optimiser where the
//! surface matters (MODEL.md §6): fly to just beside the surface, hover, leave; per slot, each
//! side's phases co-phased to one of its users in closed form, a few amplitude patterns, the best
//! of those by exact sum rate; equal powers.

use starris_channel::{
    ChannelModel, DecodingOrder, Side, SlotCoefficients, SlotDecision, SurfaceKind, distance,
    evaluate_rates, sic_rates_bps_hz,
};

use crate::error::StarrisError;
use crate::scheme::Scheme;
use starris_channel::ValidScenario;

/// The hand-made solution of one scheme.
#[derive(Debug, Clone, PartialEq)]
pub struct HandMade {
    /// q_1 … q_{N+1}, metres.
    pub trajectory_m: Vec<[f64; 2]>,
    /// Per slot: coefficients, equal powers, the decoding order by gain.
    pub decisions: Vec<SlotDecision>,
    /// Σ_n Σ_k R_kn, bit/s/Hz.
    pub objective_bps_hz: f64,
}

/// Fly–hover–leave: towards `hover_m` at the largest step D, hover, then to the end at uniform
/// speed. An error when N slots cannot hold the two flights.
pub fn fly_hover_leave(
    scenario: &ValidScenario,
    hover_m: [f64; 2],
) -> Result<Vec<[f64; 2]>, StarrisError> {
    let (start, end, slots) = (scenario.start_m(), scenario.end_m(), scenario.slots());
    let step = scenario.max_step_m();
    let towards =
        |a: [f64; 2], b: [f64; 2], t: f64| [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
    let (arrive_m, leave_m) = (distance(start, hover_m), distance(hover_m, end));
    let arrive = (arrive_m / step).ceil() as usize;
    let leave = (leave_m / step).ceil() as usize;
    if arrive + leave > slots {
        return Err(StarrisError::NoHandMade {
            reason: "too few slots (uav.slots) to fly to the surface and on to the end at the \
                     largest step",
        });
    }
    let mut points = Vec::with_capacity(slots + 1);
    for i in 0..arrive {
        let t = if arrive_m > 0.0 { (i as f64 * step / arrive_m).min(1.0) } else { 1.0 };
        points.push(towards(start, hover_m, t));
    }
    points.extend(std::iter::repeat_n(hover_m, slots + 1 - arrive - leave));
    for i in 1..=leave {
        points.push(towards(hover_m, end, i as f64 / leave as f64));
    }
    Ok(points)
}

/// Where the hand-made trajectory hovers: 0.5 m beside the surface on the reflection side.
pub(crate) fn hover_point_m(scenario: &ValidScenario) -> [f64; 2] {
    let surface = scenario.surface_position_m();
    [surface[0] + 0.5, surface[1]]
}

/// The amplitude patterns (β^r per element) the hand-made family tries for a surface kind:
/// 11 uniform values for energy splitting; all reflecting, all transmitting and half each for
/// mode selection; β = 1 for the conventional pair (the β^t are 1 − β^r, or 1 for the pair).
fn amplitude_patterns(kind: SurfaceKind, per_side: usize) -> Vec<(Vec<f64>, Vec<f64>)> {
    let split = |beta_r: Vec<f64>| {
        let beta_t = beta_r.iter().map(|b| 1.0 - b).collect();
        (beta_r, beta_t)
    };
    match kind {
        SurfaceKind::EnergySplitting => {
            (0..=10).map(|i| split(vec![f64::from(i) / 10.0; per_side])).collect()
        }
        SurfaceKind::ModeSelection => vec![
            split(vec![1.0; per_side]),
            split(vec![0.0; per_side]),
            split((0..per_side).map(|m| if m < per_side / 2 { 1.0 } else { 0.0 }).collect()),
        ],
        SurfaceKind::ConventionalPair => vec![(vec![1.0; per_side], vec![1.0; per_side])],
        SurfaceKind::NoSurface => Vec::new(),
    }
}

/// The best slot decision of the hand-made family at `uav_m`.
fn best_slot(
    model: &ChannelModel,
    slot: usize,
    uav_m: [f64; 2],
    powers_w: &[f64],
) -> Result<SlotDecision, StarrisError> {
    let s = model.scenario();
    let channel = model.slot(slot, uav_m)?;
    // Phases that put user k's cascade in phase with its direct link (any phase without one).
    let aligned = |k: usize| -> Vec<f64> {
        let h = channel.direct[k].arg();
        channel.cascade[k].iter().map(|c| h - c.arg()).collect()
    };
    let users_of = |side| (0..s.users()).filter(move |&k| s.side(k) == side).collect::<Vec<_>>();
    // A side without users keeps phases 0.
    let candidates = |side| {
        let users = users_of(side);
        if users.is_empty() { vec![None] } else { users.into_iter().map(Some).collect() }
    };
    let per_side = model.elements_per_side();
    let zero = vec![0.0; per_side];
    let mut best: Option<(f64, SlotDecision)> = None;
    for kr in candidates(Side::Reflection) {
        for kt in candidates(Side::Transmission) {
            let theta_r = kr.map_or_else(|| zero.clone(), aligned);
            let theta_t = kt.map_or_else(|| zero.clone(), aligned);
            for (beta_r, beta_t) in amplitude_patterns(model.kind(), per_side) {
                let coefficients =
                    SlotCoefficients::from_polar((&beta_r, &theta_r), (&beta_t, &theta_t));
                let gains = channel.gains(&coefficients)?;
                let order = DecodingOrder::by_gain(&gains);
                let rate: f64 =
                    sic_rates_bps_hz(&gains, powers_w, &order, model.noise_power())?.iter().sum();
                if best.as_ref().is_none_or(|(r, _)| rate > *r) {
                    let decision =
                        SlotDecision { coefficients, powers_w: powers_w.to_vec(), order };
                    best = Some((rate, decision));
                }
            }
        }
    }
    best.map(|(_, d)| d)
        .ok_or(StarrisError::NoHandMade { reason: "it needs a surface to co-phase" })
}

/// The hand-made solution of `scheme` (energy splitting, mode selection or the conventional
/// pair): fly–hover–leave to 0.5 m beside the surface on the reflection side, the best slot of
/// the family, equal powers P_max/K. Schemes without a surface to co-phase are an error.
pub fn hand_made(scenario: &ValidScenario, scheme: Scheme) -> Result<HandMade, StarrisError> {
    let kind = match scheme {
        Scheme::EnergySplitting | Scheme::ModeSelection | Scheme::ConventionalRis => {
            scheme.surface()
        }
        Scheme::NoSurface | Scheme::RandomPhase | Scheme::StraightLine => {
            return Err(StarrisError::NoHandMade {
                reason: "it exists for energy splitting, mode selection and the conventional pair",
            });
        }
    };
    let model = ChannelModel::for_scenario(scenario, kind)?;
    let trajectory_m = fly_hover_leave(scenario, hover_point_m(scenario))?;
    let powers_w = vec![scenario.max_power_w() / scenario.users() as f64; scenario.users()];
    let decisions = (0..scenario.slots())
        .map(|n| best_slot(&model, n, trajectory_m[n], &powers_w))
        .collect::<Result<Vec<_>, _>>()?;
    let objective_bps_hz = evaluate_rates(&model, &trajectory_m, &decisions)?.objective_bps_hz;
    Ok(HandMade { trajectory_m, decisions, objective_bps_hz })
}
