//! starris: joint optimisation of a STAR-RIS assisted UAV NOMA downlink, the crate most users
//! depend on.
//!
//! Zhang et al., "Joint Optimization of STAR-RIS Assisted UAV Communication Systems" (IEEE WCL
//! 2022) maximise the sum rate Σ_n Σ_k R_kn of problem P (eq. 7) over the surface coefficients
//! (7d–7f), the UAV trajectory (7b, 7c) and the NOMA power split (7g–7i). Algorithm 4 alternates
//! three blocks, each in its own crate: beamforming (P3, Algorithm 1, `starris-srocr`),
//! trajectory (P6, Algorithm 2, `starris-trajectory`) and power (P8, Algorithm 3,
//! `starris-power`). This crate runs that loop ([`JointOptimiser`]) for every [`Scheme`], keeps
//! each block only if the exact objective does not decrease, records a [`BlockRecord`] per block,
//! and returns a [`RunResult`] (`starris-result/1`) that [`evaluate`] re-checks with the channel
//! model alone.
//!
//! ```no_run
//! use starris::{JointSettings, Scenario, Scheme};
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let scenario = Scenario::paper().validate()?;
//! let optimiser = JointSettings::default().with(|d| d.threads = 2).validate()?;
//! let result = optimiser.run(&scenario, Scheme::EnergySplitting)?;
//! assert!(starris::evaluate(&scenario, &result)?.passed);
//! println!("{:.3} bit/s/Hz per slot", result.average_sum_rate_bps_hz);
//! # Ok(()) }
//! ```
//!
//! Coefficients enter the channel as u_m = √β_m · e^{jθ_m} in g_kn = h_kn + r_kᴴ diag(u) g_n.

/// The examples of this crate's README.md, compiled and run as doc tests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeExamples;

mod beamform;
mod coefficients;
mod dp;
mod error;
mod evaluate;
mod files;
mod hand_made;
mod initial;
mod joint;
mod record;
mod result;
mod scheme;
mod settings;
mod sweep;

pub use beamform::beamform_block;
pub use dp::{DpGrid, DpTrajectory, dp_trajectory};
pub use error::StarrisError;
pub use evaluate::{
    COEFFICIENT_TOLERANCE, Check, Evaluation, GAIN_ORDER_TOLERANCE, POWER_TOLERANCE,
    RATE_TOLERANCE_BPS_HZ, TRAJECTORY_TOLERANCE_M, evaluate,
};
pub use files::{check_writable, resolve_target, write_atomically};
pub use hand_made::{HandMade, fly_hover_leave, hand_made};
pub use initial::RANDOM_PHASE_STREAM;
pub use joint::JointOptimiser;
pub use record::{BlockRecord, ObjectiveStep, Progress, Stage};
pub use result::{
    ObjectiveOutcome, RESULT_FORMAT, RunResult, SideCoefficients, SlotRecord, Timings,
};
pub use scheme::Scheme;
pub use settings::{JointSettings, MAX_THREADS, Start};
pub use starris_channel::{
    Block, BlockControl, BlockEvent, BlockInput, BlockOptimiser, BlockOutcome, BlockReport,
    BlockStep, ControlError, GuaranteeScope, GuaranteeSpec, GuaranteedRates, Objective,
    ObjectiveKind, ObjectiveSpec, Observer, Scenario, Standing, StatusCounts, Termination,
    ValidScenario,
};
pub use starris_power::PowerSettings;
pub use starris_srocr::{
    BeamformingMethod, BeamformingReport, BeamformingSettings, BeamformingStatus, SlotBeamforming,
    SrocrStep,
};
pub use starris_trajectory::TrajectorySettings;
pub use sweep::{
    Case, CaseLabel, SWEEP_FORMAT, SWEEP_SUMMARY_FORMAT, SweepManifest, SweepSpec, SweepSummary,
    case_id, computation_key, describe_case, result_is_case, shard,
};
