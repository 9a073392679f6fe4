//! The initial coefficients of one slot (MODEL.md §6): the kind's plain amplitudes with phases
//! aligned to the strongest user of each side, or drawn.

use std::f64::consts::TAU;

use rand_chacha::ChaCha20Rng;
use rand_core::Rng;
use starris_channel::{Complex64, Side, SlotChannel, SlotCoefficients, SurfaceKind};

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
