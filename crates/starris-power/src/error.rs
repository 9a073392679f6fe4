//! The crate's one error type: power problems refused before any solver runs.

/// Why a power problem was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PowerError {
    /// Gains, powers and order of different lengths.
    #[error("{field} has length {got}, expected {expected}")]
    Length {
        /// The field.
        field: &'static str,
        /// Its length.
        got: usize,
        /// The number of users.
        expected: usize,
    },
    /// NaN, infinite or negative where a non-negative number is needed.
    #[error("{field}[{index}] = {value} is not a finite non-negative number")]
    NotFinite {
        /// The field.
        field: &'static str,
        /// The entry.
        index: usize,
        /// The value.
        value: f64,
    },
    /// A budget that is not a positive finite number.
    #[error("the power budget {value} W is not positive and finite")]
    Budget {
        /// The budget given.
        value: f64,
    },
    /// The gains contradict the decoding order (7h): the user at `position` is stronger than
    /// the one after it.
    #[error("gains against the decoding order at position {position}: {weaker} > {stronger}")]
    GainsAgainstOrder {
        /// Position in the order (from 0).
        position: usize,
        /// The gain there.
        weaker: f64,
        /// The gain of the next user.
        stronger: f64,
    },
    /// A starting allocation outside the feasible set (budget or power order 7i).
    #[error("the starting powers are infeasible: {reason}")]
    InfeasibleStart {
        /// What is violated.
        reason: &'static str,
    },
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
    /// The block's control: the stop flag was set (no result), or its threads could not run.
    #[error(transparent)]
    Control(#[from] starris_channel::ControlError),
    /// The block refused one slot's input.
    #[error("slot {slot}: {error}")]
    Slot {
        /// The slot (from 0).
        slot: usize,
        /// The refusal.
        error: Box<PowerError>,
    },
    /// The order is not a permutation (from the channel crate).
    #[error(transparent)]
    Channel(#[from] starris_channel::ChannelError),
    /// The modelling layer refused the problem (a defect of this crate if it happens).
    #[error(transparent)]
    Conic(#[from] starris_conic::ConicError),
}
