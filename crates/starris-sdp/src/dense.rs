//! Thin wrappers over faer's dense kernels with the parallelism passed explicitly (no global state).

use faer::diag::Diag;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::{
    LltRegularization, cholesky_in_place, cholesky_in_place_scratch,
};
use faer::linalg::evd::{ComputeEigenvectors, self_adjoint_evd, self_adjoint_evd_scratch};
use faer::linalg::matmul::matmul;
use faer::linalg::triangular_inverse::invert_lower_triangular;
use faer::linalg::triangular_solve::{
    solve_lower_triangular_in_place, solve_upper_triangular_in_place,
};
use faer::prelude::default;
use faer::traits::Conjugate;
use faer::{Accum, Mat, MatRef, Par, c64};

/// `dst ← a · b` (or `dst += a · b` with `add`).
pub(crate) fn mul_into<A, B>(
    dst: &mut Mat<c64>,
    a: MatRef<'_, A>,
    b: MatRef<'_, B>,
    add: bool,
    par: Par,
) where
    A: Conjugate<Canonical = c64>,
    B: Conjugate<Canonical = c64>,
{
    let accum = if add { Accum::Add } else { Accum::Replace };
    matmul(dst.as_mut(), accum, a, b, c64::new(1.0, 0.0), par);
}

/// `a · b` as a new matrix.
pub(crate) fn mul<A, B>(a: MatRef<'_, A>, b: MatRef<'_, B>, par: Par) -> Mat<c64>
where
    A: Conjugate<Canonical = c64>,
    B: Conjugate<Canonical = c64>,
{
    let mut dst = Mat::zeros(a.nrows(), b.ncols());
    mul_into(&mut dst, a, b, false, par);
    dst
}

/// The lower Cholesky factor L of a Hermitian positive definite `a` (only its lower triangle is
/// read), with the upper triangle zeroed; `None` when `a` is not numerically positive definite.
pub(crate) fn cholesky(a: MatRef<'_, c64>, par: Par) -> Option<Mat<c64>> {
    let n = a.nrows();
    let mut l = a.to_owned();
    let mut buffer = MemBuffer::new(cholesky_in_place_scratch::<c64>(n, par, default()));
    let stack = MemStack::new(&mut buffer);
    cholesky_in_place(l.as_mut(), LltRegularization::default(), par, stack, default()).ok()?;
    for j in 0..n {
        for i in 0..j {
            l[(i, j)] = c64::new(0.0, 0.0);
        }
        if !(l[(j, j)].re.is_finite() && l[(j, j)].re > 0.0) {
            return None;
        }
    }
    Some(l)
}

/// The lower Cholesky factor of a real symmetric positive definite `a` (lower triangle read), the
/// Schur complement's; `None` when `a` is not numerically positive definite.
pub(crate) fn cholesky_real(a: MatRef<'_, f64>, par: Par) -> Option<Mat<f64>> {
    let n = a.nrows();
    let mut l = a.to_owned();
    let mut buffer = MemBuffer::new(cholesky_in_place_scratch::<f64>(n, par, default()));
    let stack = MemStack::new(&mut buffer);
    cholesky_in_place(l.as_mut(), LltRegularization::default(), par, stack, default()).ok()?;
    for j in 0..n {
        for i in 0..j {
            l[(i, j)] = 0.0;
        }
        if !(l[(j, j)].is_finite() && l[(j, j)] > 0.0) {
            return None;
        }
    }
    Some(l)
}

/// Solves L Lᵀ x = b for the real Cholesky factor L.
pub(crate) fn cholesky_solve_real(l: MatRef<'_, f64>, rhs: &[f64], par: Par) -> Vec<f64> {
    let mut x = Mat::from_fn(rhs.len(), 1, |i, _| rhs[i]);
    solve_lower_triangular_in_place(l, x.as_mut(), par);
    solve_upper_triangular_in_place(l.transpose(), x.as_mut(), par);
    x.col_as_slice(0).to_vec()
}

/// The inverse of a lower-triangular L (itself lower triangular, upper triangle zero).
pub(crate) fn lower_triangular_inverse(l: MatRef<'_, c64>, par: Par) -> Mat<c64> {
    let n = l.nrows();
    let mut inverse = Mat::<c64>::zeros(n, n);
    invert_lower_triangular(inverse.as_mut(), l, par);
    for j in 0..n {
        for i in 0..j {
            inverse[(i, j)] = c64::new(0.0, 0.0);
        }
    }
    inverse
}

/// `dst ← G B Gᴴ` for any G (the step lengths use G = L⁻¹ with X = L Lᴴ); `scratch` holds G B.
pub(crate) fn congruence_into(
    dst: &mut Mat<c64>,
    scratch: &mut Mat<c64>,
    g: MatRef<'_, c64>,
    b: MatRef<'_, c64>,
    par: Par,
) {
    let n = g.nrows();
    scratch.resize_with(n, b.ncols(), |_, _| c64::new(0.0, 0.0));
    dst.resize_with(n, n, |_, _| c64::new(0.0, 0.0));
    mul_into(scratch, g, b, false, par);
    mul_into(dst, scratch.as_ref(), g.adjoint(), false, par);
}

/// The inverse of a Hermitian positive definite matrix from the inverse of its Cholesky factor:
/// (L Lᴴ)⁻¹ = L⁻ᴴ L⁻¹.
pub(crate) fn inverse_from_cholesky_inverse(l_inv: MatRef<'_, c64>, par: Par) -> Mat<c64> {
    let mut inverse = mul(l_inv.adjoint(), l_inv, par);
    hermitian_part_in_place(&mut inverse);
    inverse
}

/// Eigenvalues (non-decreasing) and eigenvectors (columns) of a Hermitian matrix.
pub fn hermitian_eigen(a: MatRef<'_, c64>, par: Par) -> Option<(Vec<f64>, Mat<c64>)> {
    let n = a.nrows();
    let mut values = Diag::<c64>::zeros(n);
    let mut vectors = Mat::<c64>::zeros(n, n);
    let mut buffer = MemBuffer::new(self_adjoint_evd_scratch::<c64>(
        n,
        ComputeEigenvectors::Yes,
        par,
        default(),
    ));
    self_adjoint_evd(
        a,
        values.as_mut(),
        Some(vectors.as_mut()),
        par,
        MemStack::new(&mut buffer),
        default(),
    )
    .ok()?;
    let values: Vec<f64> = values.column_vector().iter().map(|v| v.re).collect();
    values.iter().all(|v| v.is_finite()).then_some((values, vectors))
}

/// Replaces `a` by (a + aᴴ) / 2.
pub(crate) fn hermitian_part_in_place(a: &mut Mat<c64>) {
    let n = a.nrows();
    for j in 0..n {
        a[(j, j)].im = 0.0;
        for i in 0..j {
            let mean = (a[(i, j)] + a[(j, i)].conj()) * 0.5;
            a[(i, j)] = mean;
            a[(j, i)] = mean.conj();
        }
    }
}

/// Re Tr(aᴴ b) = Σ Re(conj(a_ij) b_ij), the real inner product of two matrices.
pub(crate) fn inner(a: MatRef<'_, c64>, b: MatRef<'_, c64>) -> f64 {
    let mut total = 0.0;
    for j in 0..a.ncols() {
        let (x, y) = (a.col(j), b.col(j));
        for i in 0..a.nrows() {
            let (x, y) = (x[i], y[i]);
            total += x.re * y.re + x.im * y.im;
        }
    }
    total
}

/// The Frobenius norm.
pub(crate) fn frobenius(a: MatRef<'_, c64>) -> f64 {
    inner(a, a).sqrt()
}
