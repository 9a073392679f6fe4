//! The one error type of the `starris` crate: bad input, and the blocks' own refusals.

use starris_channel::{ChannelError, ControlError};
use starris_power::PowerError;
use starris_srocr::SrocrError;
use starris_trajectory::TrajectoryError;

/// Everything `starris` refuses. A run that does not converge is not an error: it is a
/// [`starris_channel::Termination`] in the result.
#[derive(Debug, thiserror::Error)]
pub enum StarrisError {
    /// A scheme name that is not one of [`crate::Scheme::ALL`].
    #[error("unknown scheme `{name}`; known schemes: {known}")]
    UnknownScheme {
        /// The name given.
        name: String,
        /// The known names, comma-separated.
        known: String,
    },
    /// A setting outside its range.
    #[error("setting {field} = {value} is out of range: {reason}")]
    InvalidSetting {
        /// The setting.
        field: &'static str,
        /// The value given.
        value: f64,
        /// What is accepted.
        reason: &'static str,
    },
    /// No hand-made solution for this scheme or scenario.
    #[error("no hand-made solution: {reason}")]
    NoHandMade {
        /// Why not.
        reason: &'static str,
    },
    /// A start other than the straight line for a scheme that holds the straight line.
    #[error(
        "the start `{start}` cannot be used with the scheme `{scheme}`, which holds the straight line"
    )]
    StartForScheme {
        /// The start asked for, by name.
        start: &'static str,
        /// The scheme, by name.
        scheme: &'static str,
    },
    /// A result file that cannot be read as `starris-result/1`.
    #[error("invalid result file: {field}: {reason}")]
    InvalidResult {
        /// The offending field (a JSON path such as `slots[3].power_w`).
        field: String,
        /// Why it is refused.
        reason: String,
    },
    /// A sweep that cannot be expanded.
    #[error("invalid sweep: {field}: {reason}")]
    InvalidSweep {
        /// The offending field (`grid.surface.elements`, `seeds`, …).
        field: String,
        /// Why it is refused.
        reason: String,
    },
    /// An objective no point of the scheme can give a finite value: proportional fairness with
    /// a user that no direct link and no element of the scheme's surface reaches (MODEL.md §9).
    #[error(
        "objective proportional-fairness is -inf for every point of {scheme}: no direct link \
         and no element reaches {users}; choose another objective or scheme"
    )]
    UnreachableUsers {
        /// The scheme.
        scheme: String,
        /// The users' names, comma-separated.
        users: String,
    },
    /// The caller's stop flag was set before the run finished ([`crate::JointOptimiser::run_until`]);
    /// there is no result.
    #[error("the run was stopped before it finished")]
    Stopped,
    /// The channel model refused its input.
    #[error(transparent)]
    Channel(#[from] ChannelError),
    // The block errors below print their inner error in their own message and so do not also
    // report it as a `source()`: chained printing (`{:#}` in anyhow) would show it twice.
    /// The beamforming block refused its input.
    #[error("beamforming block: {0}")]
    Beamforming(SrocrError),
    /// The trajectory block refused its input.
    #[error("trajectory block: {0}")]
    Trajectory(TrajectoryError),
    /// The power block refused its settings or input.
    #[error("power block: {0}")]
    Power(PowerError),
}

impl From<ControlError> for StarrisError {
    fn from(error: ControlError) -> StarrisError {
        match error {
            ControlError::Stopped => StarrisError::Stopped,
            ControlError::Threads { threads, reason } => {
                StarrisError::InvalidSetting { field: "threads", value: threads as f64, reason }
            }
        }
    }
}

impl From<SrocrError> for StarrisError {
    fn from(error: SrocrError) -> StarrisError {
        match error {
            SrocrError::Control(control) => control.into(),
            error => StarrisError::Beamforming(error),
        }
    }
}

impl From<PowerError> for StarrisError {
    fn from(error: PowerError) -> StarrisError {
        match error {
            PowerError::Control(control) => control.into(),
            error => StarrisError::Power(error),
        }
    }
}

impl From<TrajectoryError> for StarrisError {
    fn from(error: TrajectoryError) -> StarrisError {
        match error {
            TrajectoryError::Control(control) => control.into(),
            error => StarrisError::Trajectory(error),
        }
    }
}

impl StarrisError {
    pub(crate) fn sweep(field: impl Into<String>, reason: impl Into<String>) -> StarrisError {
        StarrisError::InvalidSweep { field: field.into(), reason: reason.into() }
    }

    pub(crate) fn result(field: impl Into<String>, reason: impl Into<String>) -> StarrisError {
        StarrisError::InvalidResult { field: field.into(), reason: reason.into() }
    }
}
