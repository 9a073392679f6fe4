//! What every beamformer shares on a slot: its exact score (the sum rate, or the slot's share of
//! another objective; the order re-sorted when the gains break it), a run's outcome, and the
//! rounding of an energy split to mode selection.

use starris_channel::{
    Complex64, PerSide, Side, SlotCoefficients, SlotDecision, Termination, sic_rates_bps_hz,
};

use crate::error::SrocrError;
use crate::outcome::{AscentStep, SlotBeamformingInput, SrocrStep};

/// What a slot's candidates are judged by at exact rates R_k: their sum (the letter), or the
/// score of the slot's objective ([`starris_channel::SlotObjective::score`]).
pub(crate) fn score(input: &SlotBeamformingInput<'_>, rates_bps_hz: &[f64]) -> f64 {
    match input.objective {
        None => rates_bps_hz.iter().sum(),
        Some(objective) => objective.score(rates_bps_hz),
    }
}

/// The exact score of coefficients (re-sorting the order if their gains break it): the sum
/// rate for the letter's objective.
pub(crate) fn exact(
    input: &SlotBeamformingInput<'_>,
    coefficients: &SlotCoefficients,
) -> Result<(f64, SlotDecision), SrocrError> {
    let gains = input.channel.gains(coefficients)?;
    let mut decision = SlotDecision {
        coefficients: coefficients.clone(),
        powers_w: input.powers_w.to_vec(),
        order: input.order.clone(),
    };
    decision.resort_to_gains(&gains);
    let rates = sic_rates_bps_hz(&gains, &decision.powers_w, &decision.order, input.noise)?;
    let mut best = score(input, &rates);
    // Max–min: a slot's powers answer its coefficients (MODEL.md §9); without them, coefficients
    // that raise one user's rate at another's cost never score above a tie.
    if let Some(powers) =
        input.objective.and_then(|o| o.max_min_powers(&gains, &decision.order, input.noise))
    {
        let rates = sic_rates_bps_hz(&gains, &powers, &decision.order, input.noise)?;
        let with_powers = score(input, &rates);
        if with_powers > best {
            (best, decision.powers_w) = (with_powers, powers);
        }
    }
    Ok((best, decision))
}

/// The exact score at these gains |g_k|² (re-sorting the order if they break it), as
/// [`exact`] without the coefficients.
pub(crate) fn exact_rate(
    input: &SlotBeamformingInput<'_>,
    gains: &[f64],
) -> Result<f64, SrocrError> {
    let mut decision = SlotDecision {
        coefficients: SlotCoefficients { reflection: Vec::new(), transmission: Vec::new() },
        powers_w: input.powers_w.to_vec(),
        order: input.order.clone(),
    };
    decision.resort_to_gains(gains);
    let rates = sic_rates_bps_hz(gains, &decision.powers_w, &decision.order, input.noise)?;
    Ok(score(input, &rates))
}

/// The outcome of one beamformer's run on a slot.
pub(crate) struct Run {
    pub(crate) best: SlotCoefficients,
    /// Whether `best` beat the floor (at least the start's exact rate).
    pub(crate) improved: bool,
    pub(crate) sdp_objective: f64,
    pub(crate) alpha: PerSide<f64>,
    pub(crate) rank_ratio: PerSide<f64>,
    pub(crate) termination: Termination,
    /// The conic status behind `solver-trouble`.
    pub(crate) solver: Option<starris_conic::Status>,
    pub(crate) trace: Vec<SrocrStep>,
    pub(crate) ascent: Vec<AscentStep>,
}

impl Run {
    /// The run of a method without an SDP: no SDP objective, α or rank ratio.
    pub(crate) fn without_sdp(
        best: SlotCoefficients,
        improved: bool,
        termination: Termination,
        ascent: Vec<AscentStep>,
    ) -> Run {
        let nan = PerSide::both(f64::NAN);
        Run {
            best,
            improved,
            sdp_objective: f64::NAN,
            alpha: nan,
            rank_ratio: nan,
            termination,
            solver: None,
            trace: Vec::new(),
            ascent,
        }
    }
}

/// The best rounding of energy-splitting coefficients to mode selection.
pub(crate) struct Rounded {
    pub(crate) coefficients: SlotCoefficients,
    /// Its exact sum rate.
    pub(crate) rate: f64,
    /// Per element: whether it reflects.
    pub(crate) to_reflection: Vec<bool>,
}

/// Rounds by a threshold on β^r, keeping the phases: every threshold is tried (the M + 1
/// prefixes of the elements sorted by β^r) and the best by exact sum rate kept.
pub(crate) fn best_rounding(
    input: &SlotBeamformingInput<'_>,
    split: &SlotCoefficients,
) -> Result<Rounded, SrocrError> {
    let elements = split.reflection.len();
    let beta_r = split.beta(Side::Reflection);
    let mut by_beta: Vec<usize> = (0..elements).collect();
    by_beta.sort_by(|&a, &b| beta_r[b].total_cmp(&beta_r[a]));
    let mut to_reflection = vec![false; elements];
    let mut rounded = round_modes(split, &to_reflection);
    let (mut rounded_rate, _) = exact(input, &rounded)?;
    let mut candidate = to_reflection.clone();
    for &m in &by_beta {
        candidate[m] = true;
        let coefficients = round_modes(split, &candidate);
        let (rate, _) = exact(input, &coefficients)?;
        if rate > rounded_rate {
            (rounded, rounded_rate) = (coefficients, rate);
            to_reflection.clone_from(&candidate);
        }
    }
    Ok(Rounded { coefficients: rounded, rate: rounded_rate, to_reflection })
}

/// Mode selection from energy-splitting coefficients: each element wholly to one side, with the
/// phase it had there.
pub(crate) fn round_modes(split: &SlotCoefficients, to_reflection: &[bool]) -> SlotCoefficients {
    let unit = |u: Complex64, on: bool| {
        if on { Complex64::from_polar(1.0, u.arg()) } else { Complex64::new(0.0, 0.0) }
    };
    SlotCoefficients {
        reflection: split.reflection.iter().zip(to_reflection).map(|(&u, &r)| unit(u, r)).collect(),
        transmission: split
            .transmission
            .iter()
            .zip(to_reflection)
            .map(|(&u, &r)| unit(u, !r))
            .collect(),
    }
}
