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
    /// A matrix variable of size zero.
    #[error("matrix variable {name} has size zero")]
    EmptyMatrix {
        /// Its name.
        name: String,
    },
    /// A matrix term outside its matrix (index, vector length) or complex on a real matrix.
    #[error("{at}: a matrix term does not fit its {size} × {size} matrix")]
    MatrixShape {
        /// The constraint name, or "objective".
        at: String,
        /// The matrix size.
        size: usize,
    },
    /// A PSD constraint whose matrix of expressions is not square.
    #[error("PSD constraint {name} is {rows} × {cols}, not square")]
    NotSquare {
        /// The constraint name.
        name: String,
        /// Rows.
        rows: usize,
        /// Columns of the first row that differs.
        cols: usize,
    },
    /// A PSD constraint whose matrix of expressions is not symmetric.
    #[error("PSD constraint {name} is not symmetric at ({row}, {col})")]
    NotSymmetric {
        /// The constraint name.
        name: String,
        /// Row.
        row: usize,
        /// Column.
        col: usize,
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
    #[error("setting {field} = {value} is out of range: {reason}")]
    InvalidSetting {
        /// The setting.
        field: &'static str,
        /// The value given.
        value: f64,
        /// What is accepted.
        reason: &'static str,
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
