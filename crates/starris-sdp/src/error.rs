//! The crate's one error type: malformed problems, settings and SDPA files, refused before solving.

const GIB: f64 = (1u64 << 30) as f64;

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
    /// The line of a section (the block structure, the vector c) does not hold the number of
    /// values the header declares (nblocks, m): the count and the data disagree.
    SectionLength {
        /// Which section.
        section: &'static str,
        /// The values the header declares.
        expected: usize,
        /// The values on the section's line.
        found: usize,
    },
}

impl std::fmt::Display for SdpaReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SdpaReason::Truncated(section) => {
                write!(f, "the file ends before {section} is complete")
            }
            SdpaReason::NotANumber => f.write_str("a token that should be a number is not one"),
            SdpaReason::BadCount => f.write_str("a count (m or nblocks) is out of range"),
            SdpaReason::ZeroBlockSize => f.write_str("a block has size zero"),
            SdpaReason::EntryFields(n) => {
                write!(f, "an entry line needs 5 fields (matrix block row column value), got {n}")
            }
            SdpaReason::MatrixOutOfRange => f.write_str("the matrix number is outside 0…m"),
            SdpaReason::BlockOutOfRange => f.write_str("the block number is outside 1…nblocks"),
            SdpaReason::IndexOutOfRange => {
                f.write_str("the row or column is outside 1…the block's size")
            }
            SdpaReason::OffDiagonalInDiagonalBlock => {
                f.write_str("an off-diagonal entry in a diagonal (negative-size) block")
            }
            SdpaReason::NotFinite => f.write_str("a value is NaN or infinite"),
            SdpaReason::Duplicate => f.write_str("a position is given twice with different values"),
            SdpaReason::SectionLength { section, expected, found } => write!(
                f,
                "the header declares {expected} values for {section}, but its line holds \
                 {found}: the count (m or nblocks) and the data disagree"
            ),
        }
    }
}

/// Why a JSON problem file does not parse.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum JsonReason {
    /// Not JSON at that point.
    #[error("syntax error")]
    Syntax,
    /// The text ends early.
    #[error("unexpected end of the file")]
    Truncated,
    /// A required field is absent from the object ending there.
    #[error("a required field is missing")]
    MissingField,
    /// A field the format does not have.
    #[error("a field the format does not have")]
    UnknownField,
    /// A field given twice.
    #[error("a field given twice")]
    DuplicateField,
    /// A value of the wrong type (a string for a number, …).
    #[error("a value of the wrong type")]
    WrongType,
    /// A value of the right type outside its range (a negative size, an unknown kind).
    #[error("a value outside its range")]
    WrongValue,
    /// An array of the wrong length.
    #[error("an array of the wrong length")]
    WrongLength,
    /// Anything else serde reports.
    #[error("the data does not fit the format")]
    Other,
}

impl JsonReason {
    /// Classifies a serde_json error (its category, then its message's first words).
    pub(crate) fn of(error: &serde_json::Error) -> JsonReason {
        use serde_json::error::Category;
        let message = error.to_string();
        match error.classify() {
            Category::Syntax => JsonReason::Syntax,
            Category::Eof => JsonReason::Truncated,
            _ if message.starts_with("missing field") => JsonReason::MissingField,
            _ if message.starts_with("unknown field") => JsonReason::UnknownField,
            _ if message.starts_with("duplicate field") => JsonReason::DuplicateField,
            _ if message.starts_with("invalid type") => JsonReason::WrongType,
            _ if message.starts_with("invalid value") || message.starts_with("unknown variant") => {
                JsonReason::WrongValue
            }
            _ if message.starts_with("invalid length") => JsonReason::WrongLength,
            _ => JsonReason::Other,
        }
    }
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
    #[error("setting {field} = {value} is out of range: {reason}")]
    InvalidSetting {
        /// The setting.
        field: &'static str,
        /// The value given.
        value: f64,
        /// What is accepted.
        reason: &'static str,
    },
    /// A malformed SDPA file.
    #[error("SDPA line {line}: {reason}")]
    Sdpa {
        /// Line number (from 1).
        line: usize,
        /// What is wrong.
        reason: SdpaReason,
    },
    /// A JSON problem file that does not parse (syntax, missing or unknown fields, types).
    #[error("JSON problem, line {line}, column {column}: {reason}")]
    Json {
        /// Line (from 1).
        line: usize,
        /// Column (from 1).
        column: usize,
        /// What is wrong there.
        reason: JsonReason,
    },
    /// A JSON problem file whose `format` is not `starris-sdp-problem/1`.
    #[error("JSON problem: the format tag is not starris-sdp-problem/1")]
    UnknownFormat,
    /// The solver would need more memory than the limit allows (an estimate made before
    /// anything that size is allocated).
    #[error(
        "the solver would need about {:.2} GiB for this problem, above the limit of {:.2} GiB \
         (raise it with ProblemBuilder::memory_limit_bytes, or `starris sdp --memory-limit-gib`)",
        *needed_bytes as f64 / GIB, *limit_bytes as f64 / GIB
    )]
    TooLarge {
        /// The estimate ([`crate::Problem::estimated_solver_bytes`]).
        needed_bytes: u64,
        /// The limit in force.
        limit_bytes: u64,
    },
    /// A problem with complex data cannot be written in the real SDPA format.
    #[error("{location}: complex data cannot be written in SDPA format")]
    NotRealForSdpa {
        /// Which matrix.
        location: Location,
    },
}
