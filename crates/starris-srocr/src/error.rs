//! The crate's one error type: beamforming problems refused before any solver runs.

/// Why a beamforming problem was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SrocrError {
    /// Invalid settings.
    #[error("setting {field} = {value} is out of range: {reason}")]
    InvalidSetting {
        /// The setting.
        field: &'static str,
        /// The value given.
        value: f64,
        /// What is accepted.
        reason: &'static str,
    },
    /// A beamformer name that is not one of [`crate::BeamformingMethod::ALL`].
    #[error("unknown beamformer {name:?}: expected srocr, aligned or gradient")]
    UnknownMethod {
        /// The name given.
        name: String,
    },
    /// A list of the wrong length (slots, powers, coefficients).
    #[error("{field} has length {got}, expected {expected}")]
    Length {
        /// The field.
        field: &'static str,
        /// Its length.
        got: usize,
        /// The expected length.
        expected: usize,
    },
    /// The block's control: the stop flag was set (no result), or its threads could not run.
    #[error(transparent)]
    Control(#[from] starris_channel::ControlError),
    /// The channel model refused a query (bad coefficients, powers or order).
    #[error(transparent)]
    Channel(#[from] starris_channel::ChannelError),
    /// The modelling layer refused P3 (a defect of this crate if it happens).
    #[error(transparent)]
    Conic(#[from] starris_conic::ConicError),
}
