//! The crate's one error type: why a scenario, a set of coefficients or a rate query was refused.

use crate::side::Side;

/// Why a value was refused. Small and `Copy`, carrying the offending numbers where they help.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum Reason {
    /// NaN or ±∞ where a finite number is needed.
    #[error("is not a finite number ({value})")]
    NotFinite {
        /// The value given.
        value: f64,
    },
    /// Zero or negative where a positive number is needed.
    #[error("must be positive, got {value}")]
    NotPositive {
        /// The value given.
        value: f64,
    },
    /// Negative where a non-negative number is needed.
    #[error("must not be negative, got {value}")]
    Negative {
        /// The value given.
        value: f64,
    },
    /// A value not strictly above a bound it must exceed (the UAV flies above the surface).
    #[error("is {value}, but must be above {bound} (the surface height)")]
    NotAbove {
        /// The value given.
        value: f64,
        /// The bound it must exceed.
        bound: f64,
    },
    /// A count of zero.
    #[error("must be at least 1")]
    Zero,
    /// A count above what the project supports.
    #[error("is {value}, above the supported maximum {max}")]
    TooLarge {
        /// The value given.
        value: usize,
        /// The largest accepted value.
        max: usize,
    },
    /// An odd element count: the conventional-RIS pair needs M/2 elements per surface.
    #[error(
        "is {value}, but the conventional-RIS pair needs an even M (M/2 elements each); other \
         schemes take any M"
    )]
    Odd {
        /// The value given.
        value: usize,
    },
    /// A user's side label disagrees with the sign of `x_k − x_R`.
    #[error("is labelled {label} but x − x_R = {offset_m} m puts it in the {actual} space")]
    WrongSide {
        /// The label given.
        label: Side,
        /// The side the position implies.
        actual: Side,
        /// `x_k − x_R` in metres.
        offset_m: f64,
    },
    /// A user standing in the surface plane `x = x_R` belongs to neither space.
    #[error("lies in the surface plane x = x_R, which belongs to neither space")]
    OnSurfacePlane,
    /// A point on the transmission side where the reflection side is required.
    #[error("has x − x_R = {offset_m} m < 0, but the UAV must fly on the reflection side")]
    NotOnReflectionSide {
        /// `x − x_R` in metres.
        offset_m: f64,
    },
    /// Two users at the same horizontal position.
    #[error("is at the same position as user {other}")]
    SamePosition {
        /// Index of the other user.
        other: usize,
    },
    /// Two users with the same name.
    #[error("is the same name as user {other}")]
    SameName {
        /// Index of the other user.
        other: usize,
    },
    /// An empty name.
    #[error("must not be empty")]
    Empty,
    /// `max_step_m` below the average step the straight line already needs.
    #[error(
        "is {max_step_m} m, but reaching the end point in the given slots needs at least {needed_m} m per slot"
    )]
    EndUnreachable {
        /// The step allowed.
        max_step_m: f64,
        /// `‖q_{N+1}⁰ − q_1⁰‖ / N`.
        needed_m: f64,
    },
    /// A zero distance where the path loss needs a positive one.
    #[error("is at zero distance from the surface's first element")]
    ZeroDistance,
    /// A sequence of the wrong length.
    #[error("has length {got}, expected {expected}")]
    Length {
        /// The length given.
        got: usize,
        /// The length expected.
        expected: usize,
    },
    /// An index outside its range.
    #[error("holds index {index}, outside 0..{len}")]
    OutOfRange {
        /// The index given.
        index: usize,
        /// The exclusive upper bound.
        len: usize,
    },
    /// A number outside the physically meaningful range the project accepts (MODEL.md §1).
    #[error("is {value}, outside the accepted range [{min}, {max}]")]
    OutsideRange {
        /// The value given.
        value: f64,
        /// The smallest accepted value.
        min: f64,
        /// The largest accepted value.
        max: f64,
    },
    /// A field another one needs is missing.
    #[error("is required by {by}")]
    Required {
        /// What needs it.
        by: &'static str,
    },
    /// A field given where nothing reads it.
    #[error("is only read with {read_by}; remove it or change the kind")]
    Unused {
        /// What reads it.
        read_by: &'static str,
    },
    /// Values that may not all be zero.
    #[error("must not all be zero")]
    AllZero,
    /// An index given twice in what should be a permutation.
    #[error("holds index {index} twice")]
    Repeated {
        /// The repeated index.
        index: usize,
    },
}

/// Every failure of this crate.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ChannelError {
    /// The text is not a scenario: TOML or JSON syntax, a missing field, an unknown field or a
    /// wrong type. The message names the field.
    #[error("cannot read scenario: {message}")]
    Parse {
        /// The parser's message, naming the field and the position.
        message: String,
    },
    /// A field holds a value the model cannot take.
    #[error("invalid {field}: {reason}")]
    Invalid {
        /// Path of the field, as in the file (`uav.max_step_m`, `users[2].position_m`).
        field: String,
        /// Why.
        reason: Reason,
    },
}

impl ChannelError {
    /// Shorthand for [`ChannelError::Invalid`].
    pub fn invalid(field: impl Into<String>, reason: Reason) -> Self {
        ChannelError::Invalid { field: field.into(), reason }
    }

    /// The field an [`ChannelError::Invalid`] names, if any.
    pub fn field(&self) -> Option<&str> {
        match self {
            ChannelError::Invalid { field, .. } => Some(field),
            ChannelError::Parse { .. } => None,
        }
    }
}
