//! The initial point of Algorithm 4 (MODEL.md §6): straight line, equal powers, and per slot the
//! kind's plain amplitudes with phases aligned to the strongest user of each side.

use std::f64::consts::TAU;

use rand_chacha::ChaCha20Rng;
use rand_core::{Rng, SeedableRng};
use starris_channel::{
    ChannelModel, Complex64, DecodingOrder, Side, SlotChannel, SlotCoefficients, SlotDecision,
    SurfaceKind, geometry::straight_line_m,
};

use crate::dp::{DpGrid, dp_trajectory};
use crate::error::StarrisError;
use crate::hand_made::{fly_hover_leave, hover_point_m};
use crate::scheme::Scheme;
use crate::settings::Start;

/// The ChaCha20 stream (of the scenario's seed) that draws the `random-phase` scheme's phases;
/// the fading uses stream 0.
pub const RANDOM_PHASE_STREAM: u64 = 1;

/// How the initial phases are chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Phases {
    /// Aligned to the strongest user of each side.
    Aligned,
    /// Uniform in [0, 2π), drawn from the scenario's seed on [`RANDOM_PHASE_STREAM`].
    Random,
}

/// Phases that add each cascade term of user `k` in phase with its direct link:
/// θ_m = arg h_k − arg c_km.
fn aligned_phases(channel: &SlotChannel, user: usize) -> Vec<f64> {
    let h = channel.direct[user].arg();
    channel.cascade[user].iter().map(|c| (h - c.arg()).rem_euclid(TAU)).collect()
}

/// The user of `side` with the largest coherent gain bound |h_k| + Σ_m |c_km|, if any.
fn strongest_user(channel: &SlotChannel, side: Side) -> Option<usize> {
    let bound = |k: usize| {
        channel.direct[k].norm() + channel.cascade[k].iter().map(|c| c.norm()).sum::<f64>()
    };
    (0..channel.sides.len())
        .filter(|&k| channel.sides[k] == side)
        .max_by(|&a, &b| bound(a).total_cmp(&bound(b)))
}

/// Where one slot's initial phases come from.
pub(crate) enum PhaseSource<'a> {
    /// Aligned to the strongest user of each side.
    Aligned,
    /// The next draws of this stream.
    Random(&'a mut ChaCha20Rng),
}

/// Coefficients of one slot: the kind's plain amplitudes ([`SlotCoefficients::initial`]) with
/// the given phases.
pub(crate) fn slot_coefficients(
    kind: SurfaceKind,
    per_side: usize,
    channel: &SlotChannel,
    mut phases: PhaseSource<'_>,
) -> SlotCoefficients {
    let plain = SlotCoefficients::initial(kind, per_side);
    let mut side_phases = |side: Side| -> Vec<f64> {
        match &mut phases {
            PhaseSource::Random(rng) => (0..per_side)
                .map(|_| (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64) * TAU)
                .collect(),
            PhaseSource::Aligned => match strongest_user(channel, side) {
                Some(k) => aligned_phases(channel, k),
                None => vec![0.0; per_side],
            },
        }
    };
    let theta_r = side_phases(Side::Reflection);
    let theta_t = side_phases(Side::Transmission);
    let with = |u: &[Complex64], theta: &[f64]| -> Vec<Complex64> {
        u.iter().zip(theta).map(|(u, &t)| Complex64::from_polar(u.norm(), t)).collect()
    };
    SlotCoefficients {
        reflection: with(&plain.reflection, &theta_r),
        transmission: with(&plain.transmission, &theta_t),
    }
}

/// The documented initial point of `scheme` (MODEL.md §6) from `start`: the straight line at
/// uniform speed (or the start's trajectory; schemes that hold the straight line refuse
/// another), the equal power split, and per slot the coefficients above (random phases for
/// `random-phase`, aligned ones otherwise). The joint optimiser starts here and `evaluate`
/// recomputes it.
pub(crate) fn initial_point(
    model: &ChannelModel,
    scheme: Scheme,
    start: Start,
) -> Result<(Vec<[f64; 2]>, Vec<SlotDecision>), StarrisError> {
    let s = model.scenario();
    let trajectory_m = match start {
        Start::StraightLine => straight_line_m(s),
        _ if !scheme.optimises_trajectory() => {
            return Err(StarrisError::StartForScheme {
                start: start.name(),
                scheme: scheme.name(),
            });
        }
        Start::Hover => fly_hover_leave(s, hover_point_m(s))?,
        Start::DpGrid => dp_trajectory(model, DpGrid::default())?.trajectory_m,
    };
    let powers_w = vec![s.max_power_w() / s.users() as f64; s.users()];
    let phases = if scheme.draws_random_phases() { Phases::Random } else { Phases::Aligned };
    let decisions = initial_decisions(model, &trajectory_m, &powers_w, phases)?;
    Ok((trajectory_m, decisions))
}

/// One decision per slot along `trajectory_m`: coefficients as above, the equal power split
/// `powers_w`, and each slot's decoding order sorted by its gains there.
pub(crate) fn initial_decisions(
    model: &ChannelModel,
    trajectory_m: &[[f64; 2]],
    powers_w: &[f64],
    phases: Phases,
) -> Result<Vec<SlotDecision>, StarrisError> {
    let s = model.scenario();
    let mut rng = ChaCha20Rng::seed_from_u64(s.seed());
    rng.set_stream(RANDOM_PHASE_STREAM);
    (0..s.slots())
        .map(|n| {
            let channel = model.slot(n, trajectory_m[n])?;
            let source = match phases {
                Phases::Aligned => PhaseSource::Aligned,
                Phases::Random => PhaseSource::Random(&mut rng),
            };
            let coefficients =
                slot_coefficients(model.kind(), model.elements_per_side(), &channel, source);
            let gains = channel.gains(&coefficients)?;
            Ok(SlotDecision {
                coefficients,
                powers_w: powers_w.to_vec(),
                order: DecodingOrder::by_gain(&gains),
            })
        })
        .collect()
}
