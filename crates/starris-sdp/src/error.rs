//! The crate's one error type: malformed problems, settings and SDPA files, refused before solving.

/// Which matrix of the problem an error is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Location {
    /// The objective matrix C.
    Objective,
    /// Constraint matrix A_i (from 0).
    Constraint(usize),
    /// Right-hand side b_i (from 0).
    Rhs(usize),
}

impl std::fmt::Display for Location {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Location::Objective => f.write_str("objective C"),
            Location::Constraint(i) => write!(f, "constraint A_{i}"),
            Location::Rhs(i) => write!(f, "right-hand side b_{i}"),
        }
    }
}

/// Why an SDPA file was refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SdpaReason {
    /// The file ended before the named section was complete.
    Truncated(&'static str),
    /// A token that should be a number is not one.
    NotANumber,
    /// A count (m, number of blocks) is negative or zero where it must be positive.
    BadCount,
    /// A block size of zero.
    ZeroBlockSize,
    /// An entry line without exactly five fields.
    EntryFields(usize),
    /// An entry's matrix number is outside 0…m.
    MatrixOutOfRange,
    /// An entry's block number is outside 1…nblocks.
    BlockOutOfRange,
    /// An entry's row or column is outside 1…block size.
    IndexOutOfRange,
    /// An off-diagonal entry in a diagonal (negative-size) block.
    OffDiagonalInDiagonalBlock,
    /// NaN or infinity.
    NotFinite,
    /// The same position given twice with different values.
    Duplicate,
}

/// Every failure of this crate. Small and `Copy`.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum SdpError {
    /// A block of size zero.
    #[error("block {block} has size zero")]
    EmptyBlock {
        /// The block.
        block: usize,
    },
    /// A block index beyond the block structure.
    #[error("{location}: block {block} does not exist (the problem has {blocks})")]
    BlockOutOfRange {
        /// Which matrix.
        location: Location,
        /// The block given.
        block: usize,
        /// Number of blocks.
        blocks: usize,
    },
    /// A row or column outside the block.
    #[error("{location}: entry ({row}, {col}) is outside block {block} of size {size}")]
    IndexOutOfRange {
        /// Which matrix.
        location: Location,
        /// The block.
        block: usize,
        /// Row given (from 0).
        row: usize,
        /// Column given (from 0).
        col: usize,
        /// The block's size.
        size: usize,
    },
    /// NaN or infinity in the data.
    #[error("{location}: a value in block {block} is not finite")]
    NotFinite {
        /// Which matrix.
        location: Location,
        /// The block (0 for right-hand sides).
        block: usize,
    },
    /// Data that is not Hermitian: a complex diagonal entry, or (i, j) and (j, i) not conjugate.
    #[error("{location}: block {block} is not Hermitian at ({row}, {col})")]
    NonHermitian {
        /// Which matrix.
        location: Location,
        /// The block.
        block: usize,
        /// Row (from 0).
        row: usize,
        /// Column (from 0).
        col: usize,
    },
    /// A complex value in a real symmetric or diagonal block.
    #[error("{location}: block {block} is real but entry ({row}, {col}) is complex")]
    ComplexInRealBlock {
        /// Which matrix.
        location: Location,
        /// The block.
        block: usize,
        /// Row (from 0).
        row: usize,
        /// Column (from 0).
        col: usize,
    },
    /// An off-diagonal entry or a low-rank term in a diagonal (LP) block.
    #[error("{location}: block {block} is diagonal but has an off-diagonal or low-rank term")]
    NotDiagonal {
        /// Which matrix.
        location: Location,
        /// The block.
        block: usize,
    },
    /// The same entry given twice.
    #[error("{location}: entry ({row}, {col}) of block {block} is given twice")]
    DuplicateEntry {
        /// Which matrix.
        location: Location,
        /// The block.
        block: usize,
        /// Row (from 0).
        row: usize,
        /// Column (from 0).
        col: usize,
    },
    /// A low-rank vector whose length is not the block size.
    #[error("{location}: a low-rank vector of block {block} has length {got}, expected {expected}")]
    LowRankLength {
        /// Which matrix.
        location: Location,
        /// The block.
        block: usize,
        /// Length given.
        got: usize,
        /// The block size.
        expected: usize,
    },
    /// A constraint handle beyond the constraints added.
    #[error("constraint {index} does not exist (the problem has {constraints})")]
    ConstraintOutOfRange {
        /// The index given.
        index: usize,
        /// Number of constraints.
        constraints: usize,
    },
    /// A setting outside its range.
    #[error("setting {field} = {value} is out of range: {expected}")]
    InvalidSetting {
        /// The setting.
        field: &'static str,
        /// The value given.
        value: f64,
        /// What is accepted.
        expected: &'static str,
    },
    /// A malformed SDPA file.
    #[error("SDPA line {line}: {reason:?}")]
    Sdpa {
        /// Line number (from 1).
        line: usize,
        /// What is wrong.
        reason: SdpaReason,
    },
    /// A JSON problem file that does not parse (syntax, missing or unknown fields, types).
    #[error("JSON problem: cannot parse at line {line}, column {column}")]
    Json {
        /// Line (from 1).
        line: usize,
        /// Column (from 1).
        column: usize,
    },
    /// A JSON problem file whose `format` is not `starris-sdp-problem/1`.
    #[error("JSON problem: the format tag is not starris-sdp-problem/1")]
    UnknownFormat,
    /// A problem with complex data cannot be written in the real SDPA format.
    #[error("{location}: complex data cannot be written in SDPA format")]
    NotRealForSdpa {
        /// Which matrix.
        location: Location,
    },
}
