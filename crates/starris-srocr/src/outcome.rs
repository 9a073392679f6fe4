//! What a beamformer reports: a slot's status, result and trace, the slot's input, and the
//! block's report.

use std::time::Duration;

use starris_channel::{
    BlockReport, DecodingOrder, PerSide, SlotChannel, SlotCoefficients, SlotDecision,
    SlotObjective, StatusCounts, SurfaceKind, Termination,
};

use crate::settings::BeamformingMethod;

/// How a slot's beamforming ended, and which beamformer produced it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BeamformingStatus {
    /// The beamformer that ran.
    pub beamformer: BeamformingMethod,
    /// How it ended: `converged`, `delta-floor` or `iteration-limit` (SROCR), `solver-trouble`
    /// (the first, relaxed P3 could not be solved; the start is kept), `converged` or
    /// `iteration-limit` (`gradient`), `closed-form` (`aligned`), `nothing-to-optimise` (no
    /// surface).
    pub termination: Termination,
    /// The conic status of the P3 that could not be solved, with `solver-trouble`.
    pub solver: Option<starris_conic::Status>,
}

impl std::fmt::Display for BeamformingStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.beamformer, self.termination)?;
        match self.solver {
            Some(status) => write!(f, " ({})", status.name()),
            None => Ok(()),
        }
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
    /// How it ended, and which beamformer ran.
    pub status: BeamformingStatus,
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
pub struct SlotBeamformingInput<'a> {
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
    /// What the slot raises: `None` for the letter's sum rate, or this slot's share of another
    /// objective (MODEL.md §9), by whose score every candidate is then judged.
    pub objective: Option<&'a SlotObjective>,
}

impl<'a> SlotBeamformingInput<'a> {
    /// The input of a slot whose start is `decision` (its coefficients, powers and order).
    pub fn from_decision(
        channel: &'a SlotChannel,
        kind: SurfaceKind,
        decision: &'a SlotDecision,
        noise: f64,
    ) -> SlotBeamformingInput<'a> {
        SlotBeamformingInput {
            channel,
            kind,
            start: &decision.coefficients,
            powers_w: &decision.powers_w,
            order: &decision.order,
            noise,
            objective: None,
        }
    }

    /// The same input judged by `objective` (`None`: the letter's sum rate).
    pub fn with_objective(self, objective: Option<&'a SlotObjective>) -> SlotBeamformingInput<'a> {
        SlotBeamformingInput { objective, ..self }
    }
}

/// The beamforming block's report: one [`SlotBeamforming`] per slot.
#[derive(Debug, Clone, PartialEq)]
pub struct BeamformingReport {
    /// By slot.
    pub slots: Vec<SlotBeamforming>,
}

impl BlockReport for BeamformingReport {
    fn counts(&self) -> StatusCounts {
        let mut counts = StatusCounts::of(self.slots.iter().map(|s| s.status.termination));
        counts.fell_back = self.slots.iter().filter(|s| s.fell_back).count();
        counts
    }
}
