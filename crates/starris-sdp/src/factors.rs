//! The Cholesky factors of an iterate: L⁻¹ of X's and Z's full blocks, and Z⁻¹.

use faer::{Mat, MatRef, Par, c64};

use crate::block_diagonal::{BlockDiagonal, Dense};
use crate::cholesky_batch::inverse_cholesky_factors;
use crate::dense::{
    Pool, SMALL, cholesky, inverse_from_cholesky_inverse, lower_triangular_inverse,
};
use crate::workspace::Workspace;

/// What the Newton system and the step lengths need of an iterate (X, Z).
pub(crate) struct Factors {
    /// Inverses of the Cholesky factors of X and Z for dense blocks, in the block's scalar type
    /// (None for diagonal blocks).
    pub(crate) lx_inv: Vec<Option<Dense>>,
    pub(crate) lz_inv: Vec<Option<Dense>>,
    pub(crate) z_inv: BlockDiagonal,
}

impl Factors {
    /// Gives the factors' matrices back to `pool`.
    pub(crate) fn recycle(self, pool: &mut Pool) {
        pool.recycle(self.lx_inv.into_iter().chain(self.lz_inv).flatten().collect());
        pool.recycle(self.z_inv);
    }
}

/// Same-size blocks from this many on have their λ_min reduced together, a SIMD vector's width
/// at a time ([`hermitian_min_eigenvalue_bounds`](crate::spectral::hermitian_min_eigenvalue_bounds));
/// fewer leave too many lanes idle.
pub(crate) const BATCH_FROM: usize = 3;

/// The inverse Cholesky factors of X's and Z's dense blocks and Z⁻¹, or `None` if a block is
/// not numerically positive definite. Same-size complex blocks, from [`BATCH_FROM`] on, are
/// factored together ([`inverse_cholesky_factors`]), the others (real ones too) one by one.
pub(crate) fn factorise(
    x: &BlockDiagonal,
    z: &BlockDiagonal,
    work: &mut Workspace,
    par: Par,
) -> Option<Factors> {
    let Workspace { pool, factor_batch: batch, .. } = work;
    let blocks = x.len();
    // Per side and block (X's first), L⁻¹ of the dense blocks.
    let mut inverse_factors: Vec<Option<Dense>> = (0..2 * blocks).map(|_| None).collect();
    let mut full: Vec<(usize, usize)> = Vec::with_capacity(2 * blocks);
    let mut real: Vec<(usize, &Mat<f64>)> = Vec::new();
    for (block, (xb, zb)) in x.iter().zip(z).enumerate() {
        match (xb, zb) {
            (Dense::Full(xm), Dense::Full(_)) => {
                full.push((block, xm.nrows()));
                full.push((blocks + block, xm.nrows()));
            }
            (Dense::Real(xm), Dense::Real(zm)) => {
                real.push((block, xm));
                real.push((blocks + block, zm));
            }
            (Dense::Diagonal(xd), Dense::Diagonal(zd)) => {
                if xd.iter().chain(zd).any(|v| !(*v > 0.0 && v.is_finite())) {
                    return None;
                }
            }
            _ => unreachable!("blocks of one structure"),
        }
    }
    let matrix = |index: usize| {
        let Dense::Full(m) = (if index < blocks { &x[index] } else { &z[index - blocks] }) else {
            unreachable!("listed as complex")
        };
        m.as_ref()
    };
    let mut factored = true;
    for (index, m) in real {
        let Some(l) = cholesky(m.as_ref(), pool, par) else {
            factored = false;
            break;
        };
        inverse_factors[index] = Some(Dense::Real(lower_triangular_inverse(l.as_ref(), pool, par)));
        pool.give(l);
    }
    // Group by size (stable: the blocks' order within a group).
    full.sort_by_key(|&(_, size)| size);
    for group in full.chunk_by(|a, b| a.1 == b.1) {
        if !factored {
            break;
        }
        if group[0].1 > SMALL && group.len() >= BATCH_FROM {
            let matrices: Vec<MatRef<'_, c64>> = group.iter().map(|&(i, _)| matrix(i)).collect();
            let Some(inverses) = inverse_cholesky_factors(&matrices, batch, pool) else {
                factored = false;
                break;
            };
            for (&(index, _), inverse) in group.iter().zip(inverses) {
                inverse_factors[index] = Some(Dense::Full(inverse));
            }
        } else {
            for &(index, _) in group {
                let Some(l) = cholesky(matrix(index), pool, par) else {
                    factored = false;
                    break;
                };
                inverse_factors[index] =
                    Some(Dense::Full(lower_triangular_inverse(l.as_ref(), pool, par)));
                pool.give(l);
            }
        }
    }
    if !factored {
        pool.recycle(inverse_factors.into_iter().flatten().collect());
        return None;
    }
    let lz_inv = inverse_factors.split_off(blocks);
    let lx_inv = inverse_factors;
    let z_inv = z
        .iter()
        .zip(&lz_inv)
        .map(|(zb, l)| match (zb, l) {
            (Dense::Full(_), Some(Dense::Full(l_inv))) => {
                Dense::Full(inverse_from_cholesky_inverse(l_inv.as_ref(), pool, par))
            }
            (Dense::Real(_), Some(Dense::Real(l_inv))) => {
                Dense::Real(inverse_from_cholesky_inverse(l_inv.as_ref(), pool, par))
            }
            (Dense::Diagonal(zd), None) => Dense::Diagonal(zd.iter().map(|v| 1.0 / v).collect()),
            _ => unreachable!("factored above"),
        })
        .collect();
    Some(Factors { lx_inv, lz_inv, z_inv })
}
