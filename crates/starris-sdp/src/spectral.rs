//! The smallest eigenvalue of a small Hermitian matrix, the kernel of the step lengths.
//!
//! A step length needs λ_min(L⁻¹ ΔX L⁻ᴴ) only, on blocks of a few dozen rows, four times per
//! iteration and block. General-purpose tridiagonalisation is built for large matrices (blocked
//! updates, overflow-safe norms) and pays for that at n ≈ 40; this file does the unblocked
//! Householder reduction on split real and imaginary parts, lower triangle only, with explicit
//! SIMD (pulp's `Simd` trait, dispatched by `pulp::Arch` to the instruction set found at run
//! time), and then Laguerre's iteration from below, safeguarded by Sturm counts, on the real
//! tridiagonal matrix. Several matrices of one size (the blocks of X and Z in one step length)
//! can be reduced together, one per SIMD lane ([`hermitian_min_eigenvalue_bounds`]), which
//! turns every column operation into full-width vector arithmetic. The reduction is written
//! once ([`SpectralWorkspace::tridiagonalise`]); a [`Layout`] says how its column operations
//! meet the vectors (along one matrix's columns, or across the interleaved matrices).

use faer::MatRef;

use crate::dense::Scalar;
pub(crate) use crate::householder::SpectralWorkspace;
use crate::householder::{Columns, Interleaved};
use crate::tridiagonal::tridiagonal_min_eigenvalue_bound;

/// A lower bound on the smallest eigenvalue of the Hermitian `a` (its lower triangle is read),
/// tight to 1e-12 of the spectral range; `None` if `a` holds a NaN or an infinity.
pub(crate) fn hermitian_min_eigenvalue_bound<T: Scalar>(
    a: MatRef<'_, T>,
    work: &mut SpectralWorkspace,
) -> Option<f64> {
    let n = a.nrows();
    if n == 0 {
        return Some(f64::INFINITY);
    }
    pulp::Arch::new().dispatch(SmallestEigenvalue { work, a })
}

/// The reduction of one matrix (SIMD along its columns) and the eigenvalue iteration as one
/// operation compiled for each instruction set.
struct SmallestEigenvalue<'a, 'm, T> {
    work: &'a mut SpectralWorkspace,
    a: MatRef<'m, T>,
}

impl<T: Scalar> pulp::WithSimd for SmallestEigenvalue<'_, '_, T> {
    type Output = Option<f64>;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, simd: S) -> Option<f64> {
        let work = self.work;
        let n = self.a.nrows();
        work.load(&[self.a], 1);
        work.tridiagonalise(Columns(simd));
        tridiagonal_min_eigenvalue_bound(&work.diagonal, &work.off_squared[..n - 1])
    }
}

/// [`hermitian_min_eigenvalue_bound`] of each of `matrices` (square, all of one size; lower
/// triangles read), reduced a SIMD vector's width at a time, one matrix per lane: every
/// operation is then a full vector operation, without the per-column remainders and
/// horizontal sums that dominate a single reduction at n ≈ 40. The arithmetic of each matrix
/// is its own, whatever the others are: the bounds do not depend on how the matrices are
/// batched.
pub(crate) fn hermitian_min_eigenvalue_bounds<T: Scalar>(
    matrices: &[MatRef<'_, T>],
    work: &mut SpectralWorkspace,
) -> Vec<Option<f64>> {
    if matrices.first().is_none_or(|m| m.nrows() == 0) {
        return vec![Some(f64::INFINITY); matrices.len()];
    }
    pulp::Arch::new().dispatch(BatchedSmallestEigenvalues { work, matrices })
}

struct BatchedSmallestEigenvalues<'a, 'm, T> {
    work: &'a mut SpectralWorkspace,
    matrices: &'a [MatRef<'m, T>],
}

impl<T: Scalar> pulp::WithSimd for BatchedSmallestEigenvalues<'_, '_, T> {
    type Output = Vec<Option<f64>>;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, simd: S) -> Vec<Option<f64>> {
        let lanes = S::F64_LANES;
        let mut bounds = Vec::with_capacity(self.matrices.len());
        for batch in self.matrices.chunks(lanes) {
            self.work.load(batch, lanes);
            self.work.tridiagonalise(Interleaved(simd));
            let n = batch[0].nrows();
            let work = &mut *self.work;
            for lane in 0..batch.len() {
                work.lane_diagonal.clear();
                work.lane_diagonal.extend((0..n).map(|k| work.diagonal[k * lanes + lane]));
                work.lane_off_squared.clear();
                work.lane_off_squared
                    .extend((0..n - 1).map(|k| work.off_squared[k * lanes + lane]));
                bounds.push(tridiagonal_min_eigenvalue_bound(
                    &work.lane_diagonal,
                    &work.lane_off_squared,
                ));
            }
        }
        bounds
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::{Mat, c64};

    fn random_hermitian(n: usize, seed: u64) -> Mat<c64> {
        let g = crate::dense::random_matrix(n, seed);
        Mat::from_fn(n, n, |i, j| (g[(i, j)] + g[(j, i)].conj()) * 0.5)
    }

    fn smallest_by_faer(a: &Mat<c64>) -> f64 {
        a.self_adjoint_eigenvalues(faer::Side::Lower).expect("converges")[0]
    }

    #[test]
    fn matches_all_eigenvalues_on_random_hermitian_matrices() {
        let mut work = SpectralWorkspace::default();
        for (n, seed) in [(1, 1), (2, 2), (3, 3), (7, 4), (20, 5), (41, 6), (41, 7), (100, 8)] {
            let a = random_hermitian(n, seed);
            let exact = smallest_by_faer(&a);
            let bound = hermitian_min_eigenvalue_bound(a.as_ref(), &mut work).expect("finite");
            let spread = a.norm_l2().max(1.0);
            assert!(bound <= exact + 1e-13 * spread, "n {n}: bound {bound} above {exact}");
            assert!(exact - bound <= 1e-11 * spread, "n {n}: bound {bound} far below {exact}");
        }
    }

    #[test]
    fn handles_diagonal_real_and_repeated_spectra() {
        let mut work = SpectralWorkspace::default();
        // Already diagonal: no reflector is needed at any step.
        let diagonal =
            Mat::from_fn(5, 5, |i, j| c64::new(if i == j { i as f64 - 2.0 } else { 0.0 }, 0.0));
        let bound = hermitian_min_eigenvalue_bound(diagonal.as_ref(), &mut work).unwrap();
        assert!((bound + 2.0).abs() <= 1e-11, "{bound}");
        // The all-ones matrix: eigenvalues 0 (four times) and 5.
        let ones = Mat::from_fn(5, 5, |_, _| c64::new(1.0, 0.0));
        let bound = hermitian_min_eigenvalue_bound(ones.as_ref(), &mut work).unwrap();
        assert!((-1e-11..=0.0).contains(&bound), "{bound}");
        // A purely imaginary off-diagonal: [[0, i], [-i, 0]] has eigenvalues ±1.
        let mut rotation = Mat::<c64>::zeros(2, 2);
        rotation[(1, 0)] = c64::new(0.0, -1.0);
        rotation[(0, 1)] = c64::new(0.0, 1.0);
        let bound = hermitian_min_eigenvalue_bound(rotation.as_ref(), &mut work).unwrap();
        assert!((bound + 1.0).abs() <= 1e-11, "{bound}");
        // Identity times a large number.
        let big = Mat::from_fn(4, 4, |i, j| c64::new(if i == j { 1e8 } else { 0.0 }, 0.0));
        let bound = hermitian_min_eigenvalue_bound(big.as_ref(), &mut work).unwrap();
        assert!(bound <= 1e8 && 1e8 - bound <= 1e-3, "{bound}");
    }

    /// H D H with the Householder reflector H = I − 2 v vᴴ / vᴴv of a random v: a Hermitian
    /// matrix with the eigenvalues `spectrum` and no structure the reduction could exploit.
    fn with_spectrum(spectrum: &[f64], seed: u64) -> Mat<c64> {
        let n = spectrum.len();
        let v = random_hermitian(n, seed).col(0).to_owned();
        let norm_squared: f64 = v.iter().map(|x| x.norm_sqr()).sum();
        let h = Mat::from_fn(n, n, |i, j| {
            let identity = if i == j { 1.0 } else { 0.0 };
            c64::new(identity, 0.0) - v[i] * v[j].conj() * (2.0 / norm_squared)
        });
        let d = Mat::from_fn(n, n, |i, j| c64::new(if i == j { spectrum[i] } else { 0.0 }, 0.0));
        &h * &d * &h
    }

    #[test]
    fn clustered_and_graded_spectra_keep_the_bound_tight() {
        let mut work = SpectralWorkspace::default();
        // A fourfold smallest eigenvalue (Laguerre converges only linearly there) with a
        // near-copy 1e-13 above it, then the rest.
        let mut clustered = vec![-1.0, -1.0, -1.0, -1.0, -1.0 + 1e-13];
        clustered.extend((0..36).map(|i| i as f64 * 0.1));
        // A step-length matrix near the end of a solve: λ_min tiny against λ_max.
        let mut graded = vec![-1e-9, 1e-6, 1e-3, 1.0];
        graded.extend((0..37).map(|i| 10f64.powi(i % 5)));
        for (spectrum, seed) in [(clustered, 11), (graded, 12)] {
            let a = with_spectrum(&spectrum, seed);
            let exact = spectrum.iter().copied().fold(f64::INFINITY, f64::min);
            let spread = spectrum.iter().map(|v| v.abs()).fold(1.0, f64::max);
            let bound = hermitian_min_eigenvalue_bound(a.as_ref(), &mut work).expect("finite");
            // The reduction's rounding moves eigenvalues by a few ulps of the spread.
            assert!(bound <= exact + 1e-13 * spread, "bound {bound} above {exact}");
            assert!(exact - bound <= 1e-11 * spread, "bound {bound} far below {exact}");
        }
    }

    /// Batched bounds are as tight as single ones, and a matrix's bound is the same bit for bit
    /// whatever else is in its batch.
    /// Real matrices take the reduction without imaginary parts; its numbers are those of the
    /// complex reduction of the same matrices (their imaginary parts zero), single and batched.
    #[test]
    fn real_matrices_give_the_complex_reductions_bounds() {
        let mut work = SpectralWorkspace::default();
        for (n, count) in [(1, 1), (3, 3), (7, 5), (41, 4), (100, 2)] {
            let real: Vec<Mat<f64>> = (0..count)
                .map(|s| {
                    let h = random_hermitian(n, 7 * n as u64 + s as u64);
                    Mat::from_fn(n, n, |i, j| h[(i, j)].re)
                })
                .collect();
            let complex: Vec<Mat<c64>> =
                real.iter().map(|m| Mat::from_fn(n, n, |i, j| c64::new(m[(i, j)], 0.0))).collect();
            let real_refs: Vec<MatRef<'_, f64>> = real.iter().map(|m| m.as_ref()).collect();
            let complex_refs: Vec<MatRef<'_, c64>> = complex.iter().map(|m| m.as_ref()).collect();
            let batched = hermitian_min_eigenvalue_bounds(&real_refs, &mut work);
            assert_eq!(batched, hermitian_min_eigenvalue_bounds(&complex_refs, &mut work), "n {n}");
            for (r, c) in real_refs.iter().zip(&complex_refs) {
                let single = hermitian_min_eigenvalue_bound(*r, &mut work);
                assert_eq!(single, hermitian_min_eigenvalue_bound(*c, &mut work), "n {n}");
                let exact = smallest_by_faer(&Mat::from_fn(n, n, |i, j| c[(i, j)]));
                let bound = single.expect("finite");
                assert!(bound <= exact + 1e-12 && exact - bound <= 1e-10, "n {n}: {bound} {exact}");
            }
        }
    }

    #[test]
    fn batched_bounds_match_single_ones_and_do_not_depend_on_the_batch() {
        let mut single = SpectralWorkspace::default();
        let mut batch = SpectralWorkspace::default();
        for (n, count) in [(1, 1), (2, 3), (5, 6), (41, 4), (41, 9), (100, 2)] {
            let matrices: Vec<Mat<c64>> =
                (0..count).map(|s| random_hermitian(n, 100 * n as u64 + s as u64)).collect();
            let refs: Vec<MatRef<'_, c64>> = matrices.iter().map(|m| m.as_ref()).collect();
            let bounds = hermitian_min_eigenvalue_bounds(&refs, &mut batch);
            assert_eq!(bounds.len(), count);
            for (a, bound) in matrices.iter().zip(&bounds) {
                let bound = bound.expect("finite");
                let exact = smallest_by_faer(a);
                let spread = a.norm_l2().max(1.0);
                assert!(bound <= exact + 1e-13 * spread, "n {n}: bound {bound} above {exact}");
                assert!(exact - bound <= 1e-11 * spread, "n {n}: bound {bound} far below {exact}");
                let alone = hermitian_min_eigenvalue_bounds(&[a.as_ref()], &mut batch)[0];
                assert_eq!(alone, Some(bound), "n {n}: batch-dependent");
                let close = hermitian_min_eigenvalue_bound(a.as_ref(), &mut single).unwrap();
                // Each is within 1e-12 of the Gershgorin scale (up to √n ‖a‖) below λ_min.
                assert!((close - bound).abs() <= 1e-11 * spread, "n {n}: {close} vs {bound}");
            }
        }
        // Spectra the single kernel is tested on: clustered and graded, and non-finite entries.
        let mut graded = vec![-1e-9, 1e-6, 1e-3, 1.0];
        graded.extend((0..37).map(|i| 10f64.powi(i % 5)));
        let a = with_spectrum(&graded, 12);
        let bound = hermitian_min_eigenvalue_bounds(&[a.as_ref()], &mut batch)[0].unwrap();
        assert!(bound <= -1e-9 + 1e-13 * 1e4 && -1e-9 - bound <= 1e-11 * 1e4, "{bound}");
        let mut broken = random_hermitian(4, 9);
        broken[(2, 1)] = c64::new(f64::NAN, 0.0);
        let fine = random_hermitian(4, 10);
        let bounds = hermitian_min_eigenvalue_bounds(&[broken.as_ref(), fine.as_ref()], &mut batch);
        assert_eq!(bounds[0], None);
        assert!(bounds[1].is_some());
    }

    #[test]
    fn refuses_non_finite_entries() {
        let mut work = SpectralWorkspace::default();
        let mut a = random_hermitian(4, 9);
        a[(2, 1)] = c64::new(f64::NAN, 0.0);
        assert_eq!(hermitian_min_eigenvalue_bound(a.as_ref(), &mut work), None);
        assert_eq!(tridiagonal_min_eigenvalue_bound(&[1.0, f64::INFINITY], &[0.5]), None);
    }
}
