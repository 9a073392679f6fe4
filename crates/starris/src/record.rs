//! What a joint run records: its blocks, one record per block, how it ended, and the progress
//! events it reports.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

/// The three blocks of Algorithm 4, in the order they run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Block {
    /// Surface coefficients (Algorithm 1).
    Beamforming,
    /// UAV trajectory (Algorithm 2).
    Trajectory,
    /// NOMA power split (Algorithm 3).
    Power,
}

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
    /// `delta-floor`, `optimal`, …, plus `fell-back` for slots that kept their start), one for
    /// the trajectory, with `steps` its number of P6 solves.
    pub status: BTreeMap<String, usize>,
}

/// How the outer loop ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RunStatus {
    /// An outer iteration gained less than the relative tolerance.
    Converged,
    /// The iteration cap was reached first.
    IterationLimit,
}

/// What the optimiser reports after each block, for progress displays.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    /// The outer iteration, from 1.
    pub iteration: usize,
    /// The cap on outer iterations.
    pub max_iterations: usize,
    /// The block just finished.
    pub block: Block,
    /// Blocks per outer iteration for this scheme.
    pub blocks_per_iteration: usize,
    /// The exact objective now, bit/s/Hz.
    pub objective_bps_hz: f64,
}
