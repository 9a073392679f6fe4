//! The crate's one error type: a study file or a sample refused, naming the field and the reason.

/// Why a study file or a sample was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StudyError {
    /// The file is not TOML of the study format; `path` is the field where it failed.
    #[error("study file: {path}: {reason}")]
    Parse {
        /// The field's path (empty when the TOML itself is malformed).
        path: String,
        /// What the parser said.
        reason: String,
    },
    /// A field out of range or inconsistent with another.
    #[error("study file: {field} {reason}")]
    Invalid {
        /// The field's path.
        field: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A case whose scenario the channel model refuses.
    #[error("study case {case}: {reason}")]
    Case {
        /// The case in words.
        case: String,
        /// Why its scenario was refused.
        reason: String,
    },
    /// A case file that cannot be read as a result.
    #[error("case file {path}: {reason}")]
    Read {
        /// The file.
        path: String,
        /// Why.
        reason: String,
    },
    /// A report table that cannot be read back.
    #[error("report table, line {line}: {reason}")]
    Csv {
        /// The line (from 1, the header's).
        line: usize,
        /// What is wrong.
        reason: String,
    },
    /// A confidence level outside (0, 1).
    #[error("confidence {value} is not in (0, 1)")]
    Confidence {
        /// The level given.
        value: f64,
    },
    /// An interval of fewer than two replications.
    #[error("{got} replications: an interval needs at least 2")]
    TooFewReplications {
        /// How many there were.
        got: usize,
    },
    /// A replication's quantity that is not a finite number.
    #[error("replication {index} has the quantity {value}, which is not finite")]
    NotFinite {
        /// Its position (from 0).
        index: usize,
        /// The value.
        value: f64,
    },
    /// Paired samples of different lengths.
    #[error("paired samples of {left} and {right} replications")]
    Unpaired {
        /// The first sample's length.
        left: usize,
        /// The second's.
        right: usize,
    },
}
