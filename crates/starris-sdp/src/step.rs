//! Step lengths: how far X and Z can move along a direction and stay positive definite, and
//! the step itself.

use faer::{Mat, MatRef, Par, c64};

use crate::block_diagonal::{BlockDiagonal, Dense};
use crate::dense::{Scalar, congruence_into};
use crate::factors::{BATCH_FROM, Factors, factorise};
use crate::newton::Direction;
use crate::spectral::{
    SpectralWorkspace, hermitian_min_eigenvalue_bound, hermitian_min_eigenvalue_bounds,
};
use crate::workspace::{StepWorkspace, Workspace};

/// The iterate after a step, with its factors.
pub(crate) struct Stepped {
    pub(crate) x: BlockDiagonal,
    pub(crate) z: BlockDiagonal,
    pub(crate) factors: Factors,
    /// The step length α taken.
    pub(crate) alpha: f64,
}

/// (X, Z) + α(ΔX, ΔZ) for the largest α ∈ {step, step/2, …} (five tries) at which every block
/// passes Cholesky, with the factors of the new iterate.
pub(crate) fn backtrack(
    x: &BlockDiagonal,
    z: &BlockDiagonal,
    direction: &Direction,
    step: f64,
    work: &mut Workspace,
    par: Par,
) -> Option<Stepped> {
    let mut alpha = step;
    for _ in 0..5 {
        let pool = &mut work.pool;
        let mut new_x = BlockDiagonal::combination(pool, &[(1.0, x), (alpha, &direction.dx)]);
        let mut new_z = BlockDiagonal::combination(pool, &[(1.0, z), (alpha, &direction.dz)]);
        new_x.make_hermitian();
        new_z.make_hermitian();
        if let Some(factors) = factorise(&new_x, &new_z, work, par) {
            return Some(Stepped { x: new_x, z: new_z, factors, alpha });
        }
        work.pool.recycle(new_x);
        work.pool.recycle(new_z);
        alpha *= 0.5;
    }
    None
}

/// The largest steps α_p, α_d along a direction that keep X and Z positive semidefinite.
#[derive(Debug, Clone, Copy)]
pub(crate) struct StepLengths {
    pub(crate) primal: f64,
    pub(crate) dual: f64,
}

/// Lower bounds on λ_min of `matrices` (one size), batched from [`BATCH_FROM`] on.
fn min_eigenvalue_bounds<T: Scalar>(
    matrices: &[MatRef<'_, T>],
    spectral: &mut SpectralWorkspace,
) -> Vec<Option<f64>> {
    if matrices.len() >= BATCH_FROM {
        hermitian_min_eigenvalue_bounds(matrices, spectral)
    } else {
        matrices.iter().map(|m| hermitian_min_eigenvalue_bound(*m, spectral)).collect()
    }
}

impl StepWorkspace {
    /// The largest α_p with X + α_p ΔX ⪰ 0 and α_d with Z + α_d ΔZ ⪰ 0 over all blocks (∞ when
    /// a side allows any α), from λ_min(L⁻¹ ΔV L⁻ᴴ) of every dense block (with the `factors` of
    /// (X, Z)) and the entries of the diagonal ones; `None` if a value is not finite.
    pub(crate) fn max_steps(
        &mut self,
        (x, z): (&BlockDiagonal, &BlockDiagonal),
        factors: &Factors,
        direction: &Direction,
        par: Par,
    ) -> Option<StepLengths> {
        // Per side (X's first): the iterate V, the inverse factors of its dense blocks and ΔV.
        let sides = [(x, &factors.lx_inv, &direction.dx), (z, &factors.lz_inv, &direction.dz)];
        let mut alpha = [f64::INFINITY; 2];
        let blocks = sides[0].0.len();
        let StepWorkspace { spectral, products, products_real } = self;
        products.resize_with(2 * blocks, || (Mat::new(), Mat::new()));
        products_real.resize_with(2 * blocks, || (Mat::new(), Mat::new()));
        // (side, index into `products` or `products_real`) of every dense block's congruence.
        let mut complex: Vec<(usize, usize)> = Vec::with_capacity(2 * blocks);
        let mut real: Vec<(usize, usize)> = Vec::new();
        for (side, (v, inverse_factors, dv)) in sides.iter().enumerate() {
            for (block, ((vb, lb), db)) in
                v.iter().zip(inverse_factors.iter()).zip(dv.iter()).enumerate()
            {
                let index = side * blocks + block;
                match (vb, lb, db) {
                    (Dense::Full(_), Some(Dense::Full(l_inv)), Dense::Full(d)) => {
                        let (scaled, half) = &mut products[index];
                        congruence_into(scaled, half, l_inv.as_ref(), d.as_ref(), par);
                        complex.push((side, index));
                    }
                    (Dense::Real(_), Some(Dense::Real(l_inv)), Dense::Real(d)) => {
                        let (scaled, half) = &mut products_real[index];
                        congruence_into(scaled, half, l_inv.as_ref(), d.as_ref(), par);
                        real.push((side, index));
                    }
                    (Dense::Diagonal(vd), None, Dense::Diagonal(d)) => {
                        for (value, delta) in vd.iter().zip(d) {
                            if *delta < 0.0 {
                                alpha[side] = alpha[side].min(-value / delta);
                            }
                        }
                    }
                    _ => return None,
                }
            }
        }
        let grouped = |blocks: &mut Vec<(usize, usize)>, size: &dyn Fn(usize) -> usize| {
            // Group by size (the sort is stable: the order within a group is the blocks' order).
            blocks.sort_by_key(|&(_, index)| size(index));
            blocks.chunk_by(|a, b| size(a.1) == size(b.1)).map(|g| g.to_vec()).collect::<Vec<_>>()
        };
        let complex_groups = grouped(&mut complex, &|i| products[i].0.nrows());
        let real_groups = grouped(&mut real, &|i| products_real[i].0.nrows());
        let mut found: Vec<(usize, Option<f64>)> = Vec::with_capacity(2 * blocks);
        for group in complex_groups {
            let matrices: Vec<MatRef<'_, c64>> =
                group.iter().map(|&(_, index)| products[index].0.as_ref()).collect();
            let bounds = min_eigenvalue_bounds(&matrices, spectral);
            found.extend(group.iter().map(|&(side, _)| side).zip(bounds));
        }
        for group in real_groups {
            let matrices: Vec<MatRef<'_, f64>> =
                group.iter().map(|&(_, index)| products_real[index].0.as_ref()).collect();
            let bounds = min_eigenvalue_bounds(&matrices, spectral);
            found.extend(group.iter().map(|&(side, _)| side).zip(bounds));
        }
        for (side, bound) in found {
            let lambda_min = bound?;
            if lambda_min < 0.0 {
                alpha[side] = alpha[side].min(-1.0 / lambda_min);
            }
        }
        if alpha.iter().any(|a| a.is_nan()) {
            None
        } else {
            Some(StepLengths { primal: alpha[0], dual: alpha[1] })
        }
    }
}
