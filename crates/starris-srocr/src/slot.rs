//! One slot as every beamformer sees it: its input, its exact sum rate (the order re-sorted when
//! the gains break it), a run's outcome and the result and statuses it reports, and the rounding
//! of an energy split to mode selection that SROCR and `gradient` share.

use std::time::Duration;

use starris_channel::{
    Complex64, DecodingOrder, PerSide, Side, SlotChannel, SlotCoefficients, SlotDecision,
    SurfaceKind, sic_rates_bps_hz,
};

use crate::error::SrocrError;

/// How a slot's beamforming ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SrocrStatus {
    /// λ_max/Tr ≥ 1 − υ on every side and the SDP objective converged.
    Converged,
    /// An infeasible step halved Δ below its floor; the best rank-one point found is returned.
    DeltaFloor,
    /// The iteration cap was reached.
    IterationLimit,
    /// The first (relaxed) P3 could not be solved; the start is returned.
    SolverTrouble(starris_conic::Status),
    /// The surface kind has nothing to optimise (no surface).
    NothingToOptimise,
    /// `aligned`: the closed form was evaluated (no iteration to converge).
    ClosedForm,
}

impl SrocrStatus {
    /// The status as the trace counts it: `converged`, `delta-floor`, `iteration-limit`,
    /// `solver-trouble`, `nothing-to-optimise`, `closed-form`.
    pub fn name(&self) -> &'static str {
        match self {
            SrocrStatus::Converged => "converged",
            SrocrStatus::DeltaFloor => "delta-floor",
            SrocrStatus::IterationLimit => "iteration-limit",
            SrocrStatus::SolverTrouble(_) => "solver-trouble",
            SrocrStatus::NothingToOptimise => "nothing-to-optimise",
            SrocrStatus::ClosedForm => "closed-form",
        }
    }
}

impl std::fmt::Display for SrocrStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// One P3 solve of Algorithm 1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SrocrStep {
    /// α per side used in this solve; 0 is the plain relaxation, NaN for a side without a
    /// matrix.
    pub alpha: PerSide<f64>,
    /// The conic status.
    pub status: starris_conic::Status,
    /// The surrogate sum rate Σ R̄_k of the solution (NaN if unsolved).
    pub sdp_objective_bps_hz: f64,
    /// λ_max/Tr per side of the solution (NaN if unsolved).
    pub rank_ratio: PerSide<f64>,
    /// The exact sum rate of the extracted rank-one point (NaN if unsolved).
    pub exact_bps_hz: f64,
}

impl SrocrStep {
    /// A solve that ended without a solution.
    pub(crate) fn unsolved(alpha: PerSide<f64>, status: starris_conic::Status) -> SrocrStep {
        let nan = PerSide::both(f64::NAN);
        SrocrStep {
            alpha,
            status,
            sdp_objective_bps_hz: f64::NAN,
            rank_ratio: nan,
            exact_bps_hz: f64::NAN,
        }
    }
}

/// The beamforming of one slot.
#[derive(Debug, Clone, PartialEq)]
pub struct SlotBeamforming {
    /// The coefficients found (the start when nothing better was found).
    pub coefficients: SlotCoefficients,
    /// The decoding order in force at `coefficients`: the caller's, re-sorted (with the power
    /// values re-assigned non-increasing along it) if the new gains broke it.
    pub decision: SlotDecision,
    /// The exact sum rate at the start.
    pub exact_before_bps_hz: f64,
    /// The exact sum rate at `coefficients` (≥ `exact_before_bps_hz`).
    pub exact_after_bps_hz: f64,
    /// The last solved SDP objective (NaN if none).
    pub sdp_objective_bps_hz: f64,
    /// α per side at the end.
    pub alpha: PerSide<f64>,
    /// λ_max/Tr per side of the last solved SDP.
    pub rank_ratio: PerSide<f64>,
    /// P3 solves (`srocr`) or ascent iterations (`gradient`); 0 for `aligned`.
    pub iterations: usize,
    /// How it ended.
    pub status: SrocrStatus,
    /// True when no extracted point beat the start and the start was returned.
    pub fell_back: bool,
    /// Wall time.
    pub time: Duration,
    /// One entry per P3 solve (`srocr`; empty for the other methods).
    pub trace: Vec<SrocrStep>,
    /// One entry per iteration of the ascent (`gradient`; empty for the other methods).
    pub ascent: Vec<AscentStep>,
}

/// Where a `gradient` ascent started.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AscentStart {
    /// From the `aligned` closed form.
    Aligned,
    /// From the slot's start.
    SlotStart,
    /// Mode selection: the phases re-optimised on the rounded element assignment.
    Rounded,
    /// `srocr` with `rank_one_polish`: a rank-one point of Algorithm 1, before it becomes the
    /// next Taylor point.
    RankOnePoint,
}

/// One iteration of the `gradient` beamformer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AscentStep {
    /// The start of the ascent this iteration belongs to.
    pub start: AscentStart,
    /// The sum rate in the start's decoding order after the iteration (the ascent's objective).
    pub objective_bps_hz: f64,
    /// The exact sum rate (order re-sorted if the gains broke it) after the iteration.
    pub exact_bps_hz: f64,
    /// The Euclidean norm of the objective's gradient before the step.
    pub gradient_norm: f64,
    /// The step length taken along the search direction.
    pub step: f64,
}

/// One slot to beamform.
#[derive(Debug, Clone, Copy)]
pub struct SlotInput<'a> {
    /// The slot's channels at the UAV position (noise-normalised or raw, with `noise`).
    pub channel: &'a SlotChannel,
    /// The surface kind (the channel's array lengths must match it).
    pub kind: SurfaceKind,
    /// The starting coefficients, feasible for `kind`.
    pub start: &'a SlotCoefficients,
    /// Powers (by user), order (weakest first), held; the start's gains must follow the order.
    pub powers_w: &'a [f64],
    /// The decoding order.
    pub order: &'a DecodingOrder,
    /// σ² in the channel's units (1 when noise-normalised).
    pub noise: f64,
}

impl<'a> SlotInput<'a> {
    /// The input of a slot whose start is `decision` (its coefficients, powers and order).
    pub fn from_decision(
        channel: &'a SlotChannel,
        kind: SurfaceKind,
        decision: &'a SlotDecision,
        noise: f64,
    ) -> SlotInput<'a> {
        SlotInput {
            channel,
            kind,
            start: &decision.coefficients,
            powers_w: &decision.powers_w,
            order: &decision.order,
            noise,
        }
    }
}

/// The beamforming block's outcome: one [`SlotBeamforming`] per slot.
#[derive(Debug, Clone, PartialEq)]
pub struct BeamformingBlock {
    /// By slot.
    pub slots: Vec<SlotBeamforming>,
}
/// The exact sum rate of coefficients (re-sorting the order if their gains break it).
pub(crate) fn exact(
    input: &SlotInput<'_>,
    coefficients: &SlotCoefficients,
) -> Result<(f64, SlotDecision), SrocrError> {
    let gains = input.channel.gains(coefficients)?;
    let mut decision = SlotDecision {
        coefficients: coefficients.clone(),
        powers_w: input.powers_w.to_vec(),
        order: input.order.clone(),
    };
    decision.resort_to_gains(&gains);
    let rate =
        sic_rates_bps_hz(&gains, &decision.powers_w, &decision.order, input.noise)?.iter().sum();
    Ok((rate, decision))
}

/// The exact sum rate at these gains |g_k|² (re-sorting the order if they break it), as
/// [`exact`] without the coefficients.
pub(crate) fn exact_rate(input: &SlotInput<'_>, gains: &[f64]) -> Result<f64, SrocrError> {
    let mut decision = SlotDecision {
        coefficients: SlotCoefficients { reflection: Vec::new(), transmission: Vec::new() },
        powers_w: input.powers_w.to_vec(),
        order: input.order.clone(),
    };
    decision.resort_to_gains(gains);
    Ok(sic_rates_bps_hz(gains, &decision.powers_w, &decision.order, input.noise)?.iter().sum())
}
/// The outcome of one beamformer's run on a slot.
pub(crate) struct Run {
    pub(crate) best: SlotCoefficients,
    /// Whether `best` beat the floor (at least the start's exact rate).
    pub(crate) improved: bool,
    pub(crate) sdp_objective: f64,
    pub(crate) alpha: PerSide<f64>,
    pub(crate) rank_ratio: PerSide<f64>,
    pub(crate) status: SrocrStatus,
    pub(crate) trace: Vec<SrocrStep>,
    pub(crate) ascent: Vec<AscentStep>,
}

impl Run {
    /// The run of a method without an SDP: no SDP objective, α or rank ratio.
    pub(crate) fn without_sdp(
        best: SlotCoefficients,
        improved: bool,
        status: SrocrStatus,
        ascent: Vec<AscentStep>,
    ) -> Run {
        let nan = PerSide::both(f64::NAN);
        Run {
            best,
            improved,
            sdp_objective: f64::NAN,
            alpha: nan,
            rank_ratio: nan,
            status,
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
    input: &SlotInput<'_>,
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
