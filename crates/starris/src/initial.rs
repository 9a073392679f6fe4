//! The initial point of Algorithm 4 (MODEL.md §6): straight line, equal powers, and per slot the
//! kind's plain amplitudes with phases aligned to the strongest user of each side.

use rand_chacha::ChaCha20Rng;
use rand_core::SeedableRng;
use starris_channel::{ChannelModel, DecodingOrder, SlotDecision, geometry::straight_line_m};

use crate::coefficients::{PhaseSource, slot_coefficients};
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
