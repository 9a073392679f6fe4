//! What Algorithm 3 reports: its steps, a slot's powers and status, the slot's input, and the
//! block's report.

use starris_channel::{BlockReport, DecodingOrder, Standing, StatusCounts, Termination};

use crate::kkt::KktCertificate;

/// Which direction an iteration searched along.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepKind {
    /// d = p(P8) − p, the SCA step of Algorithm 3.
    Sca,
    /// The exact gradient of the sum rate, when the SCA step gained nothing (see
    /// [`crate::PowerOptimiser::optimise_slot`]).
    Gradient,
}

/// One SCA iteration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PowerStep {
    /// Σ_k R̄_k of P8's solution (the surrogate of letter eq. 21, expanded at the iterate);
    /// NaN when the conic solver did not solve this P8.
    pub surrogate_bps_hz: f64,
    /// Σ_k R_k at the iterate after this step (exact SIC rates).
    pub exact_bps_hz: f64,
    /// The direction the kept point lies along.
    pub step: StepKind,
    /// The factor t of the kept point p + t d (for the SCA step, 1 is the plain step; 0: none
    /// kept).
    pub extrapolation: f64,
    /// Whether the step was accepted (it raised the exact sum rate).
    pub accepted: bool,
}

/// The powers of one slot and how they were found.
#[derive(Debug, Clone, PartialEq)]
pub struct SlotPower {
    /// p_k by user index, in watts (or the caller's power unit).
    pub powers_w: Vec<f64>,
    /// The exact sum rate at `powers_w`.
    pub sum_rate_bps_hz: f64,
    /// How it ended: `optimal` (a KKT certificate of P7, a concave problem in ψ, so globally
    /// optimal; see [`SlotPower::certificate`]), `converged` (the SCA stopped improving by the
    /// relative tolerance, no certificate found), `iteration-limit`, or `solver-trouble` (the
    /// last P8 was not solved and the gradient safeguard gained nothing either); the powers are
    /// the best found in every case.
    pub termination: Termination,
    /// The conic status of the P8 behind `solver-trouble`.
    pub solver: Option<starris_conic::Status>,
    /// The KKT certificate of `powers_w` when the crossover found one.
    pub certificate: Option<KktCertificate>,
    /// One entry per solved P8.
    pub trace: Vec<PowerStep>,
}

/// One slot's power problem: its gains by user, decoding order, feasible start, budget and noise.
#[derive(Debug, Clone, Copy)]
pub struct SlotPowerInput<'a> {
    /// |g_k|² by user (noise-normalised with `noise` = 1, or in any consistent unit); they must
    /// follow `order` (7h).
    pub gains: &'a [f64],
    /// The slot's decoding order, weakest first.
    pub order: &'a DecodingOrder,
    /// A start by user within the budget and non-increasing along the order (7i).
    pub start_w: &'a [f64],
    /// The budget P_max.
    pub max_power_w: f64,
    /// σ² in the gains' unit.
    pub noise: f64,
}

/// One step of the power block on an objective other than the letter's (all slots at once).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObjectivePowerStep {
    /// The objective's exact value at the step's powers (NaN if the problem was not solved).
    pub value: f64,
    /// The guarantees' exact total shortfall there, bit/s/Hz.
    pub shortfall_bps_hz: f64,
    /// The conic status of the step's problem.
    pub status: starris_conic::Status,
    /// Whether the step was kept (the exact standing did not fall).
    pub accepted: bool,
}

/// The powers of every slot on an objective other than the letter's sum rate.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectivePower {
    /// p_kn as `[slot][user]`, in watts.
    pub powers_w: Vec<Vec<f64>>,
    /// Where they stand on the objective.
    pub standing: Standing,
    /// `converged` (a step gained less than the relative tolerance), `iteration-limit`, or
    /// `solver-trouble` (a step's problem was not solved; the best powers are kept).
    pub termination: Termination,
    /// The conic status behind `solver-trouble`.
    pub solver: Option<starris_conic::Status>,
    /// One entry per step.
    pub trace: Vec<ObjectivePowerStep>,
}

/// The power block's report: one [`SlotPower`] per slot, and on an objective other than the
/// letter's, the steps over all slots.
#[derive(Debug, Clone, PartialEq)]
pub struct PowerReport {
    /// By slot. On another objective, each slot's powers and sum rate, with the whole block's
    /// termination and no trace of its own.
    pub slots: Vec<SlotPower>,
    /// The block's steps on an objective other than the letter's.
    pub objective: Option<ObjectivePower>,
}

impl BlockReport for PowerReport {
    fn counts(&self) -> StatusCounts {
        match &self.objective {
            None => StatusCounts::of(self.slots.iter().map(|slot| slot.termination)),
            Some(flight) => StatusCounts {
                steps: Some(flight.trace.len()),
                ..StatusCounts::of([flight.termination])
            },
        }
    }
}
