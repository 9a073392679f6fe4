//! Thin wrappers over faer's dense kernels with the parallelism passed explicitly (no global state).

use faer::diag::Diag;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::{
    LltRegularization, cholesky_in_place, cholesky_in_place_scratch,
};
use faer::linalg::evd::tridiag::{tridiag_in_place, tridiag_in_place_scratch};
use faer::linalg::evd::{ComputeEigenvectors, self_adjoint_evd, self_adjoint_evd_scratch};
use faer::linalg::matmul::matmul;
use faer::linalg::qr::no_pivoting::factor::recommended_block_size;
use faer::linalg::triangular_solve::solve_lower_triangular_in_place;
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

/// Solves L · Y = B in place (L lower triangular).
pub(crate) fn solve_lower_in_place(l: MatRef<'_, c64>, b: &mut Mat<c64>, par: Par) {
    solve_lower_triangular_in_place(l, b.as_mut(), par);
}

/// L⁻¹ B L⁻ᴴ for lower-triangular L and Hermitian B.
pub(crate) fn congruence_by_inverse(l: MatRef<'_, c64>, b: MatRef<'_, c64>, par: Par) -> Mat<c64> {
    let mut y = b.to_owned();
    solve_lower_in_place(l, &mut y, par); // Y = L⁻¹ B
    let mut w = y.adjoint().to_owned(); // Wᴴ... = (L⁻¹B)ᴴ = B L⁻ᴴ
    solve_lower_in_place(l, &mut w, par); // L⁻¹ B L⁻ᴴ (Hermitian)
    w
}

/// The inverse of a Hermitian positive definite matrix from its Cholesky factor: L⁻ᴴ L⁻¹.
pub(crate) fn inverse_from_cholesky(l: MatRef<'_, c64>, par: Par) -> Mat<c64> {
    let n = l.nrows();
    let mut l_inv = Mat::<c64>::identity(n, n);
    solve_lower_in_place(l, &mut l_inv, par);
    let mut inverse = Mat::zeros(n, n);
    matmul(
        inverse.as_mut(),
        Accum::Replace,
        l_inv.adjoint(),
        l_inv.as_ref(),
        c64::new(1.0, 0.0),
        par,
    );
    hermitian_part_in_place(&mut inverse);
    inverse
}

/// A lower bound on the smallest eigenvalue, tight to 1e-12 of the spectral range, of a Hermitian
/// matrix (lower triangle read): Householder tridiagonalisation, then bisection
/// with Sturm counts. Step lengths need only this, and it costs a fraction of all eigenvalues.
pub(crate) fn hermitian_min_eigenvalue_bound(a: MatRef<'_, c64>, par: Par) -> Option<f64> {
    let n = a.nrows();
    if n == 0 {
        return Some(f64::INFINITY);
    }
    let mut t = Mat::<c64>::zeros(n, n);
    t.copy_from_triangular_lower(a);
    if n > 1 {
        let block = recommended_block_size::<c64>(n, n);
        let mut householder = Mat::<c64>::zeros(block, n - 1);
        let mut buffer = MemBuffer::new(tridiag_in_place_scratch::<c64>(n, par, default()));
        tridiag_in_place(
            t.as_mut(),
            householder.as_mut(),
            par,
            MemStack::new(&mut buffer),
            default(),
        );
    }
    let diagonal: Vec<f64> = (0..n).map(|i| t[(i, i)].re).collect();
    let off_squared: Vec<f64> = (0..n - 1).map(|i| t[(i + 1, i)].norm_sqr()).collect();
    tridiagonal_min_eigenvalue_bound(&diagonal, &off_squared)
}

/// A lower bound, tight to 1e-12 of the spectral range, on the smallest eigenvalue of the real
/// symmetric tridiagonal matrix with `diagonal` and squared off-diagonal `off_squared`
/// (Gershgorin interval, then bisection with Sturm counts).
fn tridiagonal_min_eigenvalue_bound(diagonal: &[f64], off_squared: &[f64]) -> Option<f64> {
    let n = diagonal.len();
    if diagonal.iter().chain(off_squared).any(|v| !v.is_finite()) {
        return None;
    }
    // Gershgorin interval, then bisection on "fewer than one eigenvalue below x".
    let off: Vec<f64> = off_squared.iter().map(|v| v.sqrt()).collect();
    let radius =
        |i: usize| off.get(i).copied().unwrap_or(0.0) + if i > 0 { off[i - 1] } else { 0.0 };
    let mut lo = (0..n).map(|i| diagonal[i] - radius(i)).fold(f64::INFINITY, f64::min);
    let mut hi = (0..n).map(|i| diagonal[i] + radius(i)).fold(f64::NEG_INFINITY, f64::max);
    let scale = lo.abs().max(hi.abs()).max(f64::MIN_POSITIVE);
    let below = |x: f64| {
        let mut count = 0;
        let mut d = 1.0;
        for i in 0..n {
            let previous = if i == 0 { 0.0 } else { off_squared[i - 1] / d };
            d = diagonal[i] - x - previous;
            if d == 0.0 {
                d = -f64::EPSILON * scale;
            }
            if d < 0.0 {
                count += 1;
            }
        }
        count
    };
    lo -= f64::EPSILON * scale;
    // Bisect to 1e-12 of the spectral range: a looser stop (1e-7 relative to λ_min) was tried
    // and cost gpp100 its last digits, where the steps are decided by tiny eigenvalues.
    for _ in 0..200 {
        let settled = hi - lo <= 1e-12 * scale.max(lo.abs()) + f64::MIN_POSITIVE;
        if settled {
            break;
        }
        let mid = 0.5 * (lo + hi);
        if below(mid) >= 1 { hi = mid } else { lo = mid }
    }
    Some(lo)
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
