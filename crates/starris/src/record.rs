//! What a joint run records: one record per block, and the progress events it reports.

use serde::{Deserialize, Serialize};
use starris_channel::{Block, BlockStep, ObjectiveKind, StatusCounts};

/// One block of one outer iteration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BlockRecord {
    /// The outer iteration, from 1.
    pub iteration: usize,
    /// The block.
    pub block: Block,
    /// Exact objective Σ_n Σ_k R_kn before the block, bit/s/Hz.
    pub objective_before_bps_hz: f64,
    /// Exact objective of the block's output, recomputed from the channel model.
    pub objective_after_bps_hz: f64,
    /// Whether the output was kept (it is kept only if the objective did not decrease).
    pub accepted: bool,
    /// Wall time of the block in seconds.
    pub time_s: f64,
    /// The block's own statuses, counted: per slot for beamforming and power (`converged`,
    /// `delta-floor`, `optimal`, …, and `fell-back` for slots that kept their start), one for
    /// the trajectory, with `steps` its number of P6 solves.
    pub status: StatusCounts,
    /// The run's objective before and after, when it is not the letter's sum rate; the block
    /// was kept by these (MODEL.md §9), not by the sum rate above.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub objective: Option<ObjectiveStep>,
}

/// A block's effect on a run's objective and guarantees.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectiveStep {
    /// The objective's value before the block.
    pub value_before: f64,
    /// Its value at the block's output.
    pub value_after: f64,
    /// The guarantees' total shortfall before, bit/s/Hz (flight average).
    pub shortfall_before_bps_hz: f64,
    /// The shortfall at the block's output.
    pub shortfall_after_bps_hz: f64,
}

/// What the optimiser reports during a run, for progress displays: after each step of a block
/// (a slot, a P6 solve) and after each block.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    /// The outer iteration, from 1.
    pub iteration: usize,
    /// The cap on outer iterations.
    pub max_iterations: usize,
    /// The block running or just finished.
    pub block: Block,
    /// Blocks per outer iteration for this scheme.
    pub blocks_per_iteration: usize,
    /// Σ_n Σ_k R_kn of the point kept so far, bit/s/Hz.
    pub objective_bps_hz: f64,
    /// The run's own objective (MODEL.md §9).
    pub objective: ObjectiveKind,
    /// Its value at the point kept so far (`objective_bps_hz` for the letter's sum rate).
    pub objective_value: f64,
    /// Where the block is.
    pub stage: Stage,
}

/// Where a block of a run is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    /// It finished this step and goes on.
    Step(BlockStep),
    /// It finished; `accepted` says whether its proposal was kept.
    Finished {
        /// Whether the proposal raised (or kept) the exact objective and was kept.
        accepted: bool,
    },
}
