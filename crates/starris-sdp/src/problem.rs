//! SDPs in standard form with block-diagonal variables: blocks, sparse and low-rank data, the builder.

use faer::c64;

use crate::error::{Location, SdpError};

/// The kind of one diagonal block of X and Z.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BlockKind {
    /// A complex Hermitian positive semidefinite block.
    Hermitian,
    /// A real symmetric positive semidefinite block.
    Symmetric,
    /// A diagonal block: a non-negative orthant, for linear inequalities.
    Diagonal,
}

/// One diagonal block of the variables: kind and size.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub struct Block {
    /// The kind.
    pub kind: BlockKind,
    /// The size n (the block is n × n; a diagonal block holds n scalars).
    pub size: usize,
}

impl Block {
    /// A complex Hermitian block of size `size`.
    pub fn hermitian(size: usize) -> Block {
        Block { kind: BlockKind::Hermitian, size }
    }
    /// A real symmetric block of size `size`.
    pub fn symmetric(size: usize) -> Block {
        Block { kind: BlockKind::Symmetric, size }
    }
    /// A diagonal (LP) block of `size` scalars.
    pub fn diagonal(size: usize) -> Block {
        Block { kind: BlockKind::Diagonal, size }
    }
}

/// The part of one data matrix (C or A_i) in one block: sparse upper-triangle entries plus
/// weighted rank-one terms w · v vᴴ.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct BlockData {
    /// (row, col, value) with row ≤ col; the mirrored entry is the conjugate.
    pub entries: Vec<(usize, usize, c64)>,
    /// (w, v) for the term w · v vᴴ.
    pub low_rank: Vec<(f64, Vec<c64>)>,
}

/// A data matrix: its parts by block index (blocks not listed are zero).
pub type BlockMatrix = Vec<(usize, BlockData)>;

/// A validated SDP: minimise ⟨C, X⟩ s.t. ⟨A_i, X⟩ = b_i, X ⪰ 0, with its dual
/// maximise bᵀy s.t. Σ y_i A_i + Z = C, Z ⪰ 0. ⟨A, X⟩ = Re Tr(A X) blockwise.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    pub(crate) blocks: Vec<Block>,
    pub(crate) objective: BlockMatrix,
    pub(crate) constraints: Vec<BlockMatrix>,
    pub(crate) rhs: Vec<f64>,
}

impl Problem {
    /// The block structure.
    pub fn blocks(&self) -> &[Block] {
        &self.blocks
    }
    /// Number of equality constraints m.
    pub fn constraints(&self) -> usize {
        self.rhs.len()
    }
    /// The right-hand side b.
    pub fn rhs(&self) -> &[f64] {
        &self.rhs
    }
    /// The objective C by block.
    pub fn objective(&self) -> &BlockMatrix {
        &self.objective
    }
    /// Constraint matrix A_i by block.
    pub fn constraint(&self, i: usize) -> &BlockMatrix {
        &self.constraints[i]
    }
    /// The barrier degree ν = Σ block sizes (a complex n-block counts n).
    pub fn barrier_degree(&self) -> usize {
        self.blocks.iter().map(|b| b.size).sum()
    }

    /// An estimate of the solver's peak memory on this problem, in bytes: dense complex
    /// n × n matrices per full block (iterates, factors, directions, workspace; real symmetric
    /// blocks, iterated in half the bytes, are counted as complex too, an upper bound), vectors
    /// per diagonal block, and the dense m × m Schur complement with its factor. Measured peaks
    /// are below it (docs/performance.md, "Memory").
    pub fn estimated_solver_bytes(&self) -> u64 {
        let mut bytes = 0f64;
        for block in &self.blocks {
            let n = block.size as f64;
            bytes += match block.kind {
                BlockKind::Diagonal => DIAGONAL_BLOCK_VECTORS * 8.0 * n,
                _ => FULL_BLOCK_MATRICES * 16.0 * n * n,
            };
        }
        let m = self.constraints() as f64;
        bytes += SCHUR_MATRICES * 8.0 * m * m;
        if bytes >= u64::MAX as f64 { u64::MAX } else { bytes as u64 }
    }
}

/// The memory limit a built problem's estimated solver memory must stay within unless the
/// builder is given another ([`ProblemBuilder::memory_limit_bytes`]): 8 GiB.
pub const DEFAULT_MEMORY_LIMIT_BYTES: u64 = 8 << 30;
/// Dense n × n matrices the solver holds per full block at its peak, with a margin
/// (docs/performance.md, "Memory", has the measurement).
const FULL_BLOCK_MATRICES: f64 = 32.0;
/// Length-n vectors the solver holds per diagonal block at its peak, with a margin.
const DIAGONAL_BLOCK_VECTORS: f64 = 64.0;
/// Dense m × m matrices of the Schur complement step (the matrix, its factor, a copy).
const SCHUR_MATRICES: f64 = 4.0;

/// Builds a [`Problem`]; every check happens in [`ProblemBuilder::build`].
///
/// Entries are positions of a Hermitian matrix: giving (i, j) sets (j, i) to the conjugate.
/// Giving both (i, j) and (j, i) is accepted only if they are conjugate; giving one position
/// twice is an error.
#[derive(Debug, Clone, Default)]
pub struct ProblemBuilder {
    blocks: Vec<Block>,
    objective: Vec<(usize, Term)>,
    constraints: Vec<Vec<(usize, Term)>>,
    rhs: Vec<f64>,
    /// The first handle given that no constraint of this builder has, reported by `build`.
    unknown_handle: Option<usize>,
    /// The limit on the estimated solver memory (None: [`DEFAULT_MEMORY_LIMIT_BYTES`]).
    memory_limit_bytes: Option<u64>,
}

/// One term of a data matrix as given to the builder: an entry (row, col, value) or a weighted
/// rank-one term (w, v) for w · v vᴴ.
#[derive(Debug, Clone)]
pub(crate) enum Term {
    Entry(usize, usize, c64),
    LowRank(f64, Vec<c64>),
}

/// Handle of a constraint added to a [`ProblemBuilder`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ConstraintId(pub usize);

impl ProblemBuilder {
    /// A builder for variables with the given block structure.
    pub fn new(blocks: Vec<Block>) -> ProblemBuilder {
        ProblemBuilder { blocks, ..Default::default() }
    }

    /// Adds `value` at (row, col) of block `block` of C (rows and columns from 0).
    pub fn objective_entry(
        &mut self,
        block: usize,
        row: usize,
        col: usize,
        value: c64,
    ) -> &mut Self {
        self.objective.push((block, Term::Entry(row, col, value)));
        self
    }

    /// Adds the term `weight · v vᴴ` to block `block` of C.
    pub fn objective_low_rank(&mut self, block: usize, weight: f64, v: Vec<c64>) -> &mut Self {
        self.objective.push((block, Term::LowRank(weight, v)));
        self
    }

    /// Adds `term` to block `block` of C (for in-crate callers holding terms).
    pub(crate) fn objective_term(&mut self, block: usize, term: Term) -> &mut Self {
        self.objective.push((block, term));
        self
    }

    /// Adds `term` to block `block` of constraint `id` (for in-crate callers holding terms).
    pub(crate) fn constraint_term(
        &mut self,
        id: ConstraintId,
        block: usize,
        term: Term,
    ) -> &mut Self {
        self.push(id, block, term)
    }

    /// Adds a constraint ⟨A, X⟩ = `rhs` with A = 0 so far; returns its handle.
    pub fn add_constraint(&mut self, rhs: f64) -> ConstraintId {
        self.constraints.push(Vec::new());
        self.rhs.push(rhs);
        ConstraintId(self.rhs.len() - 1)
    }

    /// Adds `value` at (row, col) of block `block` of constraint `id`.
    pub fn constraint_entry(
        &mut self,
        id: ConstraintId,
        block: usize,
        row: usize,
        col: usize,
        value: c64,
    ) -> &mut Self {
        self.push(id, block, Term::Entry(row, col, value))
    }

    /// Adds `weight · v vᴴ` to block `block` of constraint `id`.
    pub fn constraint_low_rank(
        &mut self,
        id: ConstraintId,
        block: usize,
        weight: f64,
        v: Vec<c64>,
    ) -> &mut Self {
        self.push(id, block, Term::LowRank(weight, v))
    }

    fn push(&mut self, id: ConstraintId, block: usize, term: Term) -> &mut Self {
        match self.constraints.get_mut(id.0) {
            Some(terms) => terms.push((block, term)),
            None => {
                self.unknown_handle.get_or_insert(id.0);
            }
        }
        self
    }

    /// Sets the limit on the solver memory a built problem may need
    /// ([`Problem::estimated_solver_bytes`]); [`DEFAULT_MEMORY_LIMIT_BYTES`] otherwise.
    pub fn memory_limit_bytes(&mut self, limit_bytes: u64) -> &mut Self {
        self.memory_limit_bytes = Some(limit_bytes);
        self
    }

    /// Checks everything and returns the problem; a problem whose estimated solver memory
    /// exceeds the limit is refused ([`SdpError::TooLarge`]) before anything that size is
    /// allocated.
    pub fn build(self) -> Result<Problem, SdpError> {
        for (block, b) in self.blocks.iter().enumerate() {
            if b.size == 0 {
                return Err(SdpError::EmptyBlock { block });
            }
        }
        if let Some(index) = self.unknown_handle {
            return Err(SdpError::ConstraintOutOfRange {
                index,
                constraints: self.constraints.len(),
            });
        }
        for (i, &value) in self.rhs.iter().enumerate() {
            if !value.is_finite() {
                return Err(SdpError::NotFinite { location: Location::Rhs(i), block: 0 });
            }
        }
        let objective = assemble(&self.blocks, Location::Objective, self.objective)?;
        let constraints = self
            .constraints
            .into_iter()
            .enumerate()
            .map(|(i, terms)| assemble(&self.blocks, Location::Constraint(i), terms))
            .collect::<Result<_, _>>()?;
        let problem = Problem { blocks: self.blocks, objective, constraints, rhs: self.rhs };
        let limit_bytes = self.memory_limit_bytes.unwrap_or(DEFAULT_MEMORY_LIMIT_BYTES);
        let needed_bytes = problem.estimated_solver_bytes();
        if needed_bytes > limit_bytes {
            return Err(SdpError::TooLarge { needed_bytes, limit_bytes });
        }
        Ok(problem)
    }
}

fn assemble(
    blocks: &[Block],
    location: Location,
    terms: Vec<(usize, Term)>,
) -> Result<BlockMatrix, SdpError> {
    let mut parts: Vec<(usize, BlockData)> = Vec::new();
    // Normalised position → (given in the lower triangle, normalised value), to tell a second
    // value at one position (an error) from a consistent mirror (accepted once).
    let mut seen: std::collections::HashMap<(usize, usize, usize), (bool, c64)> =
        Default::default();
    for (block, term) in terms {
        let Some(spec) = blocks.get(block) else {
            return Err(SdpError::BlockOutOfRange { location, block, blocks: blocks.len() });
        };
        let index = match parts.iter().position(|(b, _)| *b == block) {
            Some(index) => index,
            None => {
                parts.push((block, BlockData::default()));
                parts.len() - 1
            }
        };
        let data = &mut parts[index].1;
        match term {
            Term::Entry(row, col, value) => {
                if row >= spec.size || col >= spec.size {
                    return Err(SdpError::IndexOutOfRange {
                        location,
                        block,
                        row,
                        col,
                        size: spec.size,
                    });
                }
                if !(value.re.is_finite() && value.im.is_finite()) {
                    return Err(SdpError::NotFinite { location, block });
                }
                if spec.kind != BlockKind::Hermitian && value.im != 0.0 {
                    return Err(SdpError::ComplexInRealBlock { location, block, row, col });
                }
                if spec.kind == BlockKind::Diagonal && row != col {
                    return Err(SdpError::NotDiagonal { location, block });
                }
                if row == col && value.im != 0.0 {
                    return Err(SdpError::NonHermitian { location, block, row, col });
                }
                let lower = row > col;
                let (r, c, v) = if lower { (col, row, value.conj()) } else { (row, col, value) };
                match seen.get(&(block, r, c)) {
                    Some(&(was_lower, _)) if was_lower == lower || r == c => {
                        return Err(SdpError::DuplicateEntry { location, block, row, col });
                    }
                    Some(&(_, existing)) if existing != v => {
                        return Err(SdpError::NonHermitian { location, block, row, col });
                    }
                    Some(_) => continue, // The consistent mirror of an entry already held.
                    None => {
                        seen.insert((block, r, c), (lower, v));
                    }
                }
                if v != c64::new(0.0, 0.0) {
                    data.entries.push((r, c, v));
                }
            }
            Term::LowRank(weight, v) => {
                if spec.kind == BlockKind::Diagonal {
                    return Err(SdpError::NotDiagonal { location, block });
                }
                if v.len() != spec.size {
                    return Err(SdpError::LowRankLength {
                        location,
                        block,
                        got: v.len(),
                        expected: spec.size,
                    });
                }
                if !weight.is_finite() || v.iter().any(|x| !(x.re.is_finite() && x.im.is_finite()))
                {
                    return Err(SdpError::NotFinite { location, block });
                }
                if spec.kind == BlockKind::Symmetric && v.iter().any(|x| x.im != 0.0) {
                    return Err(SdpError::ComplexInRealBlock { location, block, row: 0, col: 0 });
                }
                if weight != 0.0 {
                    data.low_rank.push((weight, v));
                }
            }
        }
    }
    parts.retain(|(_, d)| !(d.entries.is_empty() && d.low_rank.is_empty()));
    parts.sort_by_key(|(b, _)| *b);
    Ok(parts)
}
