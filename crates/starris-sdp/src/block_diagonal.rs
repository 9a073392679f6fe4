//! Block-diagonal matrices and the blockwise algebra of the iteration (X, Z, directions, K).

use std::ops::{Deref, DerefMut};

use faer::{Mat, Par, c64};

use crate::dense::{Pool, Scalar, hermitian_part_in_place, inner, mul_into};
use crate::problem::BlockKind;

/// One block: a dense complex Hermitian matrix, a dense real symmetric one, or a diagonal.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Dense {
    /// A complex Hermitian block.
    Full(Mat<c64>),
    /// A real symmetric block, iterated in real arithmetic.
    Real(Mat<f64>),
    /// A diagonal block.
    Diagonal(Vec<f64>),
}

impl Dense {
    /// The block as a complex matrix (a diagonal block as a diagonal matrix).
    pub(crate) fn to_complex(&self) -> Mat<c64> {
        match self {
            Dense::Full(m) => m.clone(),
            Dense::Real(m) => Mat::from_fn(m.nrows(), m.ncols(), |i, j| c64::new(m[(i, j)], 0.0)),
            Dense::Diagonal(d) => Mat::from_fn(d.len(), d.len(), |i, j| {
                c64::new(if i == j { d[i] } else { 0.0 }, 0.0)
            }),
        }
    }

    /// A dense matrix in the storage of `kind`: real parts for a symmetric block.
    pub(crate) fn of_kind(m: Mat<c64>, kind: BlockKind) -> Dense {
        match kind {
            BlockKind::Hermitian => Dense::Full(m),
            BlockKind::Symmetric => {
                Dense::Real(Mat::from_fn(m.nrows(), m.ncols(), |i, j| m[(i, j)].re))
            }
            BlockKind::Diagonal => Dense::Diagonal((0..m.nrows()).map(|i| m[(i, i)].re).collect()),
        }
    }
}

/// Column by column, Σ_k c_k · (the block `index` of A_k), into a matrix from `pool`; `first`
/// is the first term's block.
fn combine<T: Stored>(
    pool: &mut Pool,
    first: &Mat<T>,
    terms: &[(f64, &BlockDiagonal)],
    index: usize,
) -> Mat<T> {
    // Every entry is assigned by the first term.
    let mut out: Mat<T> = pool.take(first.nrows());
    for j in 0..first.ncols() {
        let dst = out.col_as_slice_mut(j);
        for (a, b) in dst.iter_mut().zip(first.col_as_slice(j)) {
            *a = *b * terms[0].0;
        }
        for &(c, other) in &terms[1..] {
            let s = T::of(&other[index]).expect("blocks of one structure");
            for (a, b) in dst.iter_mut().zip(s.col_as_slice(j)) {
                *a += *b * c;
            }
        }
    }
    out
}

/// `d += c · s` for one dense block.
fn add_scaled_dense<T: Scalar>(d: &mut Mat<T>, c: f64, s: &Mat<T>) {
    for j in 0..d.ncols() {
        for (a, b) in d.col_as_slice_mut(j).iter_mut().zip(s.col_as_slice(j)) {
            *a += *b * c;
        }
    }
}

/// `a · w · z` for one dense block, in matrices from `pool`.
fn product_dense<T: Scalar>(
    a: &Mat<T>,
    w: &Mat<T>,
    z: &Mat<T>,
    pool: &mut Pool,
    par: Par,
) -> Mat<T> {
    let n = a.nrows();
    let mut t: Mat<T> = pool.take(n);
    mul_into(&mut t, a.as_ref(), w.as_ref(), false, par);
    let mut out = pool.take(n);
    mul_into(&mut out, t.as_ref(), z.as_ref(), false, par);
    pool.give(t);
    out
}

/// The dense blocks of one scalar type: how generic code finds its matrices in a [`Dense`].
pub(crate) trait Stored: Scalar {
    /// The matrix of `d`, if `d` holds this type's.
    fn of(d: &Dense) -> Option<&Mat<Self>>;
    /// `m` as a block.
    fn wrap(m: Mat<Self>) -> Dense;
}

impl Stored for c64 {
    fn of(d: &Dense) -> Option<&Mat<c64>> {
        if let Dense::Full(m) = d { Some(m) } else { None }
    }
    fn wrap(m: Mat<c64>) -> Dense {
        Dense::Full(m)
    }
}

impl Stored for f64 {
    fn of(d: &Dense) -> Option<&Mat<f64>> {
        if let Dense::Real(m) = d { Some(m) } else { None }
    }
    fn wrap(m: Mat<f64>) -> Dense {
        Dense::Real(m)
    }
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
        (Dense::Real(a), Dense::Real(b)) => inner(a.as_ref(), b.as_ref()),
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
        terms[0]
            .1
            .iter()
            .enumerate()
            .map(|(index, block)| match block {
                Dense::Full(m) => Dense::Full(combine(pool, m, terms, index)),
                Dense::Real(m) => Dense::Real(combine(pool, m, terms, index)),
                Dense::Diagonal(d) => {
                    let mut out: Vec<f64> = d.iter().map(|v| v * terms[0].0).collect();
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
                (Dense::Full(d), Dense::Full(s)) => add_scaled_dense(d, c, s),
                (Dense::Real(d), Dense::Real(s)) => add_scaled_dense(d, c, s),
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
                    Dense::Full(product_dense(am, wm, zm, pool, par))
                }
                (Dense::Real(am), Dense::Real(wm), Dense::Real(zm)) => {
                    Dense::Real(product_dense(am, wm, zm, pool, par))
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
            match block {
                Dense::Full(m) => hermitian_part_in_place(m),
                Dense::Real(m) => hermitian_part_in_place(m),
                Dense::Diagonal(_) => {}
            }
        }
    }
}

impl Pool {
    /// Keeps the dense blocks of `blocks` for reuse.
    pub(crate) fn recycle(&mut self, blocks: BlockDiagonal) {
        for block in blocks {
            match block {
                Dense::Full(m) => self.give(m),
                Dense::Real(m) => self.give(m),
                Dense::Diagonal(_) => {}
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
