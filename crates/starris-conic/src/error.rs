//! The crate's one error type: models and settings refused before any solver runs.

/// Every failure of this crate. Solver outcomes (infeasible, limits, trouble) are a
/// [`crate::Status`], not an error.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ConicError {
    /// A variable or constraint handle of another model.
    #[error("a {what} handle belongs to another model")]
    ForeignHandle {
        /// "variable" or "constraint".
        what: &'static str,
    },
    /// NaN or infinity in a coefficient or constant.
    #[error("{at}: a coefficient or constant is not finite")]
    NotFinite {
        /// The constraint name, or "objective".
        at: String,
    },
    /// A constraint with no expression.
    #[error("constraint {name} has no expression")]
    EmptyConstraint {
        /// The constraint name.
        name: String,
    },
    /// A backend that cannot take one of the model's cones.
    #[error("backend {backend} cannot take the {cone} constraint {name}")]
    Unsupported {
        /// The backend asked for.
        backend: &'static str,
        /// The cone family.
        cone: &'static str,
        /// The constraint name.
        name: String,
    },
    /// A setting outside its range.
    #[error("setting {field} = {value} is out of range")]
    InvalidSetting {
        /// The setting.
        field: &'static str,
        /// The value given.
        value: f64,
    },
    /// The backend refused the assembled problem (a defect of this crate if it happens).
    #[error("backend {backend} refused the problem: {message}")]
    Backend {
        /// The backend.
        backend: &'static str,
        /// Its message.
        message: String,
    },
}
