//! Inverse Cholesky factors of several same-size Hermitian blocks at once, one per SIMD lane.
//!
//! Each iteration needs L⁻¹ for X = L Lᴴ and Z = L Lᴴ of every full block (the step lengths'
//! congruences and Z⁻¹ = L⁻ᴴ L⁻¹). At n ≈ 40 blocked factorisations spend most of their time
//! in recursion and dispatch. Here the blocks of one size are interleaved as in
//! `spectral::SpectralWorkspace` (lane ℓ of every vector is matrix ℓ) and factored by the plain
//! right-looking Cholesky recurrence, then inverted column by column by forward substitution,
//! every operation a full vector operation. Each matrix's arithmetic is its own: its factor
//! does not depend on what else is in the batch.

use faer::{Mat, MatRef, c64};

use crate::dense::Pool;

/// Interleaved storage of one batch: the matrix (overwritten by L) and L⁻¹, split into real and
/// imaginary parts, element (i, j) at vector j n + i.
#[derive(Debug, Default)]
pub(crate) struct FactorBatch {
    l_re: Vec<f64>,
    l_im: Vec<f64>,
    inverse_re: Vec<f64>,
    inverse_im: Vec<f64>,
    /// 1 / L_jj per column, interleaved.
    inverse_diagonal: Vec<f64>,
}

/// L⁻¹ (lower triangular, upper triangle zero, in matrices from `pool`) for every one of
/// `matrices` (square, one size, lower triangles read), or `None` when one of them is not
/// numerically positive definite (a pivot not finite and positive).
pub(crate) fn inverse_cholesky_factors(
    matrices: &[MatRef<'_, c64>],
    work: &mut FactorBatch,
    pool: &mut Pool,
) -> Option<Vec<Mat<c64>>> {
    pulp::Arch::new().dispatch(Batched { work, matrices, pool })
}

struct Batched<'a, 'm> {
    work: &'a mut FactorBatch,
    matrices: &'a [MatRef<'m, c64>],
    pool: &'a mut Pool,
}

impl pulp::WithSimd for Batched<'_, '_> {
    type Output = Option<Vec<Mat<c64>>>;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, simd: S) -> Option<Vec<Mat<c64>>> {
        let lanes = S::F64_LANES;
        let mut inverses = Vec::with_capacity(self.matrices.len());
        for batch in self.matrices.chunks(lanes) {
            let n = batch[0].nrows();
            self.work.load(batch, lanes);
            if !self.work.factor(simd, batch.len()) {
                for m in inverses {
                    self.pool.give(m);
                }
                return None;
            }
            self.work.invert(simd);
            for lane in 0..batch.len() {
                let mut inverse = self.pool.take(n);
                for j in 0..n {
                    let column = inverse.col_as_slice_mut(j);
                    column[..j].fill(c64::new(0.0, 0.0));
                    for (i, value) in column.iter_mut().enumerate().skip(j) {
                        let at = (j * n + i) * lanes + lane;
                        *value = c64::new(self.work.inverse_re[at], self.work.inverse_im[at]);
                    }
                }
                inverses.push(inverse);
            }
        }
        Some(inverses)
    }
}

impl FactorBatch {
    /// Interleaves the lower triangles of `batch`; lanes past it hold the identity, which
    /// factors without trouble.
    fn load(&mut self, batch: &[MatRef<'_, c64>], lanes: usize) {
        let n = batch[0].nrows();
        // Every entry of the lower triangles is written (the upper ones are never read).
        for buffer in [&mut self.l_re, &mut self.l_im, &mut self.inverse_re, &mut self.inverse_im] {
            buffer.resize(n * n * lanes, 0.0);
        }
        self.inverse_diagonal.resize(n * lanes, 0.0);
        for j in 0..n {
            for i in j..n {
                let at = (j * n + i) * lanes;
                for lane in 0..lanes {
                    let value = match batch.get(lane) {
                        Some(a) => a[(i, j)],
                        None => c64::new(if i == j { 1.0 } else { 0.0 }, 0.0),
                    };
                    self.l_re[at + lane] = value.re;
                    self.l_im[at + lane] = if i == j { 0.0 } else { value.im };
                }
            }
        }
    }

    /// The right-looking Cholesky recurrence on the lower triangle, in place: for each column
    /// j, L_jj = √a_jj, L_ij = a_ij / L_jj below it, then a_ik −= L_ij conj(L_kj) on the
    /// trailing triangle. `false` as soon as a pivot of one of the first `used` lanes is not
    /// finite and positive.
    #[inline(always)]
    fn factor<S: pulp::Simd>(&mut self, simd: S, used: usize) -> bool {
        let lanes = S::F64_LANES;
        let n = self.inverse_diagonal.len() / lanes;
        let (l_re, _) = S::as_mut_simd_f64s(&mut self.l_re);
        let (l_im, _) = S::as_mut_simd_f64s(&mut self.l_im);
        let (inverse_diagonal, _) = S::as_mut_simd_f64s(&mut self.inverse_diagonal);
        for j in 0..n {
            let pivot = l_re[j * n + j];
            let pivots: &[f64] = pulp::bytemuck::cast_slice(core::slice::from_ref(&pivot));
            if pivots[..used].iter().any(|p| !(p.is_finite() && *p > 0.0)) {
                return false;
            }
            let diagonal = simd.sqrt_f64s(pivot);
            let inverse = simd.div_f64s(simd.splat_f64s(1.0), diagonal);
            l_re[j * n + j] = diagonal;
            inverse_diagonal[j] = inverse;
            for i in j + 1..n {
                l_re[j * n + i] = simd.mul_f64s(l_re[j * n + i], inverse);
                l_im[j * n + i] = simd.mul_f64s(l_im[j * n + i], inverse);
            }
            // a_ik −= L_ij conj(L_kj) for j < k ≤ i.
            for k in j + 1..n {
                let (c_re, c_im) = (l_re[j * n + k], l_im[j * n + k]);
                let neg_c_re = simd.neg_f64s(c_re);
                let neg_c_im = simd.neg_f64s(c_im);
                let (source_re, target_re) = l_re.split_at_mut(k * n);
                let (source_im, target_im) = l_im.split_at_mut(k * n);
                let (column_re, column_im) = (&source_re[j * n..], &source_im[j * n..]);
                for i in k..n {
                    // (x + iy)(c_re − i c_im) = (x c_re + y c_im) + i (y c_re − x c_im).
                    let (x, y) = (column_re[i], column_im[i]);
                    target_re[i] = simd.mul_add_e_f64s(
                        x,
                        neg_c_re,
                        simd.mul_add_e_f64s(y, neg_c_im, target_re[i]),
                    );
                    target_im[i] = simd.mul_add_e_f64s(
                        y,
                        neg_c_re,
                        simd.mul_add_e_f64s(x, c_im, target_im[i]),
                    );
                }
            }
        }
        true
    }

    /// L⁻¹ column by column: column j solves L x = e_j by forward substitution,
    /// x_k = b_k / L_kk and b_i −= L_ik x_k below, on whole vectors.
    #[inline(always)]
    fn invert<S: pulp::Simd>(&mut self, simd: S) {
        let lanes = S::F64_LANES;
        let n = self.inverse_diagonal.len() / lanes;
        let (l_re, _) = S::as_simd_f64s(&self.l_re);
        let (l_im, _) = S::as_simd_f64s(&self.l_im);
        let (inverse_diagonal, _) = S::as_simd_f64s(&self.inverse_diagonal);
        let (x_re, _) = S::as_mut_simd_f64s(&mut self.inverse_re);
        let (x_im, _) = S::as_mut_simd_f64s(&mut self.inverse_im);
        let zero = simd.splat_f64s(0.0);
        for j in 0..n {
            let (b_re, b_im) = (&mut x_re[j * n..(j + 1) * n], &mut x_im[j * n..(j + 1) * n]);
            b_re[j..].fill(zero);
            b_im[j..].fill(zero);
            b_re[j] = simd.splat_f64s(1.0);
            for k in j..n {
                let x_k_re = simd.mul_f64s(b_re[k], inverse_diagonal[k]);
                let x_k_im = simd.mul_f64s(b_im[k], inverse_diagonal[k]);
                b_re[k] = x_k_re;
                b_im[k] = x_k_im;
                let neg_re = simd.neg_f64s(x_k_re);
                let neg_im = simd.neg_f64s(x_k_im);
                let (column_re, column_im) = (&l_re[k * n..(k + 1) * n], &l_im[k * n..(k + 1) * n]);
                for i in k + 1..n {
                    // b_i −= L_ik x_k.
                    let (lr, li) = (column_re[i], column_im[i]);
                    b_re[i] =
                        simd.mul_add_e_f64s(lr, neg_re, simd.mul_add_e_f64s(li, x_k_im, b_re[i]));
                    b_im[i] =
                        simd.mul_add_e_f64s(lr, neg_im, simd.mul_add_e_f64s(li, neg_re, b_im[i]));
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dense::{cholesky, lower_triangular_inverse};
    use faer::Par;

    fn random_positive_definite(n: usize, seed: u64) -> Mat<c64> {
        crate::dense::random_positive_definite(n, seed, 0.5)
    }

    /// L⁻¹ A L⁻ᴴ = I for the batched factors, they agree with faer's to rounding, and a
    /// matrix's factor is the same bit for bit whatever else is in its batch.
    #[test]
    fn batched_inverse_factors_whiten_their_matrices() {
        let mut work = FactorBatch::default();
        let mut pool = Pool::default();
        for (n, count) in [(1, 1), (3, 5), (5, 4), (41, 4), (41, 6), (64, 3)] {
            let matrices: Vec<Mat<c64>> =
                (0..count).map(|s| random_positive_definite(n, 10 * n as u64 + s)).collect();
            let refs: Vec<MatRef<'_, c64>> = matrices.iter().map(|m| m.as_ref()).collect();
            let inverses = inverse_cholesky_factors(&refs, &mut work, &mut pool).unwrap();
            for (a, g) in matrices.iter().zip(&inverses) {
                let whitened = g * a * g.adjoint();
                let identity = Mat::<c64>::identity(n, n);
                let error = (&whitened - &identity).norm_l2();
                assert!(error <= 1e-10, "n {n}: ‖L⁻¹ A L⁻ᴴ − I‖ = {error:e}");
                for j in 0..n {
                    for i in 0..j {
                        assert_eq!(g[(i, j)], c64::new(0.0, 0.0), "n {n}: upper triangle");
                    }
                }
                let l = cholesky(a.as_ref(), &mut pool, Par::Seq).unwrap();
                let reference = lower_triangular_inverse(l.as_ref(), &mut pool, Par::Seq);
                let difference = (g - &reference).norm_l2() / reference.norm_l2();
                assert!(difference <= 1e-12, "n {n}: {difference:e} from faer's");
                let alone = inverse_cholesky_factors(&[a.as_ref()], &mut work, &mut pool).unwrap();
                assert_eq!(&alone[0], g, "n {n}: batch-dependent");
            }
        }
    }

    #[test]
    fn indefinite_or_non_finite_matrices_are_refused() {
        let mut work = FactorBatch::default();
        let mut pool = Pool::default();
        let good = random_positive_definite(6, 1);
        let mut indefinite = random_positive_definite(6, 2);
        indefinite[(5, 5)] = c64::new(-50.0, 0.0);
        let mut broken = random_positive_definite(6, 3);
        broken[(4, 1)] = c64::new(f64::NAN, 0.0);
        for bad in [&indefinite, &broken] {
            let refs = [good.as_ref(), bad.as_ref(), good.as_ref()];
            assert!(inverse_cholesky_factors(&refs, &mut work, &mut pool).is_none());
        }
        let refs = [good.as_ref(), good.as_ref()];
        assert!(inverse_cholesky_factors(&refs, &mut work, &mut pool).is_some());
    }
}
