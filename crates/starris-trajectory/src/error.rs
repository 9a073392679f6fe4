//! The crate's one error type: trajectory problems refused before any solver runs.

/// Why a trajectory problem was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrajectoryError {
    /// NaN or infinite where a finite number is needed.
    #[error("{field}[{index}] = {value} is not finite")]
    NotFinite {
        /// The field.
        field: &'static str,
        /// The entry.
        index: usize,
        /// The value.
        value: f64,
    },
    /// The starting trajectory breaks a constraint of P4 (endpoints, step length, side).
    #[error("the starting trajectory is infeasible: {what} violated by {violation_m} m")]
    InfeasibleStart {
        /// Which constraint.
        what: &'static str,
        /// By how much, in metres.
        violation_m: f64,
    },
    /// The starting gains of a slot contradict its decoding order (7h).
    #[error("slot {slot}: the gains contradict the decoding order by {violation}")]
    GainOrder {
        /// The slot (from 0).
        slot: usize,
        /// The largest violation, in normalised gain units.
        violation: f64,
    },
    /// The block's control: the stop flag was set (no result).
    #[error(transparent)]
    Control(#[from] starris_channel::ControlError),
    /// Invalid settings.
    #[error("setting {field} = {value} is out of range: {reason}")]
    InvalidSetting {
        /// The setting.
        field: &'static str,
        /// The value.
        value: f64,
        /// What is accepted.
        reason: &'static str,
    },
    /// The channel model refused a query (a bad coefficient length, order or power).
    #[error(transparent)]
    Channel(#[from] starris_channel::ChannelError),
    /// The modelling layer refused P6 (a defect of this crate if it happens).
    #[error(transparent)]
    Conic(#[from] starris_conic::ConicError),
}
