//! Block-diagonal matrices and the blockwise algebra of the iteration (X, Z, directions, K).

use std::ops::{Deref, DerefMut};

use faer::{Mat, Par, c64};

use crate::dense::{Pool, hermitian_part_in_place, inner, mul_into};
use crate::problem::BlockKind;

/// One block: a dense Hermitian (or real symmetric) matrix, or a diagonal.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Dense {
    /// A Hermitian or real symmetric block.
    Full(Mat<c64>),
    /// A diagonal block.
    Diagonal(Vec<f64>),
}

/// A block-diagonal matrix: one [`Dense`] per block, every operand of an operation having the
/// same block structure.
#[derive(Debug, Clone, PartialEq, Default)]
pub(crate) struct BlockDiagonal(Vec<Dense>);

impl Deref for BlockDiagonal {
    type Target = Vec<Dense>;
    fn deref(&self) -> &Vec<Dense> {
        &self.0
    }
}

impl DerefMut for BlockDiagonal {
    fn deref_mut(&mut self) -> &mut Vec<Dense> {
        &mut self.0
    }
}

impl FromIterator<Dense> for BlockDiagonal {
    fn from_iter<I: IntoIterator<Item = Dense>>(iter: I) -> Self {
        BlockDiagonal(iter.into_iter().collect())
    }
}

impl IntoIterator for BlockDiagonal {
    type Item = Dense;
    type IntoIter = std::vec::IntoIter<Dense>;
    fn into_iter(self) -> Self::IntoIter {
        self.0.into_iter()
    }
}

impl<'a> IntoIterator for &'a BlockDiagonal {
    type Item = &'a Dense;
    type IntoIter = std::slice::Iter<'a, Dense>;
    fn into_iter(self) -> Self::IntoIter {
        self.0.iter()
    }
}

/// ⟨A, B⟩ = Re Tr(Aᴴ B) for one block.
pub(crate) fn dot(a: &Dense, b: &Dense) -> f64 {
    match (a, b) {
        (Dense::Full(a), Dense::Full(b)) => inner(a.as_ref(), b.as_ref()),
        (Dense::Diagonal(a), Dense::Diagonal(b)) => a.iter().zip(b).map(|(x, y)| x * y).sum(),
        _ => unreachable!("blocks of one structure"),
    }
}

impl BlockDiagonal {
    /// An empty matrix with room for `blocks` blocks.
    pub(crate) fn with_capacity(blocks: usize) -> Self {
        BlockDiagonal(Vec::with_capacity(blocks))
    }

    /// ⟨self, other⟩ over all blocks.
    pub(crate) fn dot(&self, other: &BlockDiagonal) -> f64 {
        self.iter().zip(other).map(|(x, y)| dot(x, y)).sum()
    }

    /// The Frobenius norm over all blocks.
    pub(crate) fn norm(&self) -> f64 {
        self.dot(self).sqrt()
    }

    /// Σ_k c_k · A_k blockwise, written column by column in one pass per term, into matrices
    /// from `pool`.
    pub(crate) fn combination(pool: &mut Pool, terms: &[(f64, &BlockDiagonal)]) -> BlockDiagonal {
        let (first_scale, first) = terms[0];
        first
            .iter()
            .enumerate()
            .map(|(index, block)| match block {
                Dense::Full(m) => {
                    // Every entry is assigned by the first term.
                    let mut out = pool.take(m.nrows());
                    for j in 0..m.ncols() {
                        let dst = out.col_as_slice_mut(j);
                        for (a, b) in dst.iter_mut().zip(m.col_as_slice(j)) {
                            *a = b * first_scale;
                        }
                        for &(c, other) in &terms[1..] {
                            let Dense::Full(s) = &other[index] else {
                                unreachable!("blocks of one structure")
                            };
                            for (a, b) in dst.iter_mut().zip(s.col_as_slice(j)) {
                                *a += b * c;
                            }
                        }
                    }
                    Dense::Full(out)
                }
                Dense::Diagonal(d) => {
                    let mut out: Vec<f64> = d.iter().map(|v| v * first_scale).collect();
                    for &(c, other) in &terms[1..] {
                        let Dense::Diagonal(s) = &other[index] else {
                            unreachable!("blocks of one structure")
                        };
                        for (a, b) in out.iter_mut().zip(s) {
                            *a += c * b;
                        }
                    }
                    Dense::Diagonal(out)
                }
            })
            .collect()
    }

    /// `self += c · src` blockwise (the arithmetic of [`BlockDiagonal::combination`] with
    /// `self` first).
    pub(crate) fn add_scaled(&mut self, c: f64, src: &BlockDiagonal) {
        for (d, s) in self.iter_mut().zip(src) {
            match (d, s) {
                (Dense::Full(d), Dense::Full(s)) => {
                    for j in 0..d.ncols() {
                        for (a, b) in d.col_as_slice_mut(j).iter_mut().zip(s.col_as_slice(j)) {
                            *a += b * c;
                        }
                    }
                }
                (Dense::Diagonal(d), Dense::Diagonal(s)) => {
                    for (a, b) in d.iter_mut().zip(s) {
                        *a += c * b;
                    }
                }
                _ => unreachable!("blocks of one structure"),
            }
        }
    }

    /// `self · W · Z⁻¹` blockwise (elementwise on diagonal blocks), in matrices from `pool`.
    pub(crate) fn product(
        &self,
        w: &BlockDiagonal,
        z_inv: &BlockDiagonal,
        pool: &mut Pool,
        par: Par,
    ) -> BlockDiagonal {
        self.iter()
            .zip(w)
            .zip(z_inv)
            .map(|((ab, wb), zb)| match (ab, wb, zb) {
                (Dense::Full(am), Dense::Full(wm), Dense::Full(zm)) => {
                    let n = am.nrows();
                    let mut t = pool.take(n);
                    mul_into(&mut t, am.as_ref(), wm.as_ref(), false, par);
                    let mut out = pool.take(n);
                    mul_into(&mut out, t.as_ref(), zm.as_ref(), false, par);
                    pool.give(t);
                    Dense::Full(out)
                }
                (Dense::Diagonal(ad), Dense::Diagonal(wd), Dense::Diagonal(zd)) => {
                    Dense::Diagonal((0..ad.len()).map(|i| ad[i] * wd[i] * zd[i]).collect())
                }
                _ => unreachable!("blocks of one structure"),
            })
            .collect()
    }

    /// Replaces every dense block by its Hermitian part.
    pub(crate) fn make_hermitian(&mut self) {
        for block in self.iter_mut() {
            if let Dense::Full(m) = block {
                hermitian_part_in_place(m);
            }
        }
    }

    /// Keeps an iterate Hermitian, and real in real blocks.
    pub(crate) fn project(&mut self, kinds: &[BlockKind]) {
        for (block, kind) in self.iter_mut().zip(kinds) {
            if let Dense::Full(m) = block {
                hermitian_part_in_place(m);
                if *kind == BlockKind::Symmetric {
                    for j in 0..m.ncols() {
                        m.col_as_slice_mut(j).iter_mut().for_each(|v| v.im = 0.0);
                    }
                }
            }
        }
    }
}

impl Pool {
    /// Keeps the dense blocks of `blocks` for reuse.
    pub(crate) fn recycle(&mut self, blocks: BlockDiagonal) {
        for block in blocks {
            if let Dense::Full(m) = block {
                self.give(m);
            }
        }
    }
}

/// The Euclidean norm of a vector.
pub(crate) fn vector_norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// A primal-dual point (X, y, Z).
pub(crate) struct Iterate {
    pub(crate) x: BlockDiagonal,
    pub(crate) y: Vec<f64>,
    pub(crate) z: BlockDiagonal,
}
