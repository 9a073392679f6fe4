//! Thin wrappers over faer's dense kernels with the parallelism passed explicitly (no global state).
//!
//! Blocks of at most [`SMALL`] rows (P3's K real 2 × 2 rate blocks, SDPLIB's small blocks) take
//! plain loops instead: faer's kernels are built for large matrices, and their dispatch and
//! scratch allocation cost more than the arithmetic there.

use std::iter::Sum;
use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub, SubAssign};

use faer::Conj;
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
use faer::traits::math_utils::{is_finite, real, zero};
use faer::traits::{ComplexField, Conjugate};
use faer::{Accum, Mat, MatRef, Par, c64};

/// The entries of a dense block: complex for Hermitian blocks, real for symmetric ones. The
/// kernels below are written once over it; real blocks then cost real arithmetic (a quarter of
/// the complex multiply–adds).
pub(crate) trait Scalar:
    ComplexField<Real = f64>
    + Copy
    + PartialEq
    + std::fmt::Debug
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + Mul<f64, Output = Self>
    + Div<f64, Output = Self>
    + Sum
    + Send
    + Sync
    + 'static
{
    /// Whether the type is real (its imaginary parts are zero).
    const REAL: bool;
    /// The value of a data entry (the real part for real blocks, whose data are validated real).
    fn from_c64(value: c64) -> Self;
    /// A real number.
    fn from_re(value: f64) -> Self;
    /// As a complex number.
    fn to_c64(self) -> c64;
    /// The real part.
    fn real_part(self) -> f64;
    /// The complex conjugate.
    fn conjugate(self) -> Self;
    /// |x|².
    fn squared_modulus(self) -> f64;
    /// 1 / x.
    fn reciprocal(self) -> Self;
    /// Re(conj(x) y), one term of the real inner product.
    fn re_dot(self, other: Self) -> f64;
    /// The free-list of this kind of matrix in a pool.
    fn free(pool: &mut Pool) -> &mut Vec<Mat<Self>>;
}

impl Scalar for c64 {
    const REAL: bool = false;
    fn from_c64(value: c64) -> c64 {
        value
    }
    fn from_re(value: f64) -> c64 {
        c64::new(value, 0.0)
    }
    fn to_c64(self) -> c64 {
        self
    }
    fn real_part(self) -> f64 {
        self.re
    }
    fn conjugate(self) -> c64 {
        self.conj()
    }
    fn squared_modulus(self) -> f64 {
        self.norm_sqr()
    }
    fn reciprocal(self) -> c64 {
        self.inv()
    }
    fn re_dot(self, other: c64) -> f64 {
        self.re * other.re + self.im * other.im
    }
    fn free(pool: &mut Pool) -> &mut Vec<Mat<c64>> {
        &mut pool.free
    }
}

impl Scalar for f64 {
    const REAL: bool = true;
    fn from_c64(value: c64) -> f64 {
        value.re
    }
    fn from_re(value: f64) -> f64 {
        value
    }
    fn to_c64(self) -> c64 {
        c64::new(self, 0.0)
    }
    fn real_part(self) -> f64 {
        self
    }
    fn conjugate(self) -> f64 {
        self
    }
    fn squared_modulus(self) -> f64 {
        self * self
    }
    fn reciprocal(self) -> f64 {
        1.0 / self
    }
    fn re_dot(self, other: f64) -> f64 {
        self * other
    }
    fn free(pool: &mut Pool) -> &mut Vec<Mat<f64>> {
        &mut pool.free_real
    }
}

/// Dense blocks no longer needed, kept for reuse: an iteration forms and drops a few dozen
/// n × n matrices, and recycled ones are warm and need no zeroing.
#[derive(Debug, Default)]
pub(crate) struct Pool {
    free: Vec<Mat<c64>>,
    free_real: Vec<Mat<f64>>,
}

/// Matrices of each kind kept by a [`Pool`] at most (an iteration has fewer than this alive at
/// once).
const POOL_CAPACITY: usize = 64;

impl Pool {
    /// An n × n matrix with unspecified contents: the caller writes every entry before reading.
    pub(crate) fn take<T: Scalar>(&mut self, n: usize) -> Mat<T> {
        let free = T::free(self);
        match free.iter().rposition(|m| m.nrows() == n && m.ncols() == n) {
            Some(index) => free.swap_remove(index),
            None => Mat::zeros(n, n),
        }
    }

    /// An n × n zero matrix.
    pub(crate) fn take_zeroed<T: Scalar>(&mut self, n: usize) -> Mat<T> {
        let mut m = self.take(n);
        m.as_mut().fill(T::from_re(0.0));
        m
    }

    /// Keeps `m` for reuse.
    pub(crate) fn give<T: Scalar>(&mut self, m: Mat<T>) {
        let free = T::free(self);
        if free.len() < POOL_CAPACITY {
            free.push(m);
        }
    }
}

/// `dst ← a · b` (or `dst += a · b` with `add`).
pub(crate) fn mul_into<T, A, B>(
    dst: &mut Mat<T>,
    a: MatRef<'_, A>,
    b: MatRef<'_, B>,
    add: bool,
    par: Par,
) where
    T: Scalar,
    A: Conjugate<Canonical = T>,
    B: Conjugate<Canonical = T>,
{
    if a.nrows().max(a.ncols()).max(b.ncols()) <= SMALL {
        let (a_conjugated, b_conjugated) =
            (Conj::get::<A>() == Conj::Yes, Conj::get::<B>() == Conj::Yes);
        let (a, b) = (a.canonical(), b.canonical());
        for j in 0..b.ncols() {
            for i in 0..a.nrows() {
                let mut total = if add { dst[(i, j)] } else { T::from_re(0.0) };
                for k in 0..a.ncols() {
                    let (x, y) = (a[(i, k)], b[(k, j)]);
                    let x = if a_conjugated { x.conjugate() } else { x };
                    let y = if b_conjugated { y.conjugate() } else { y };
                    total += x * y;
                }
                dst[(i, j)] = total;
            }
        }
        return;
    }
    let accum = if add { Accum::Add } else { Accum::Replace };
    matmul(dst.as_mut(), accum, a, b, T::from_re(1.0), par);
}

/// Blocks up to this size use plain loops (see the file's header).
pub(crate) const SMALL: usize = 4;

/// `a · b` as a new matrix.
pub(crate) fn mul<T, A, B>(a: MatRef<'_, A>, b: MatRef<'_, B>, par: Par) -> Mat<T>
where
    T: Scalar,
    A: Conjugate<Canonical = T>,
    B: Conjugate<Canonical = T>,
{
    let mut dst = Mat::zeros(a.nrows(), b.ncols());
    mul_into(&mut dst, a, b, false, par);
    dst
}

/// The lower Cholesky factor L of a Hermitian positive definite `a` (only its lower triangle is
/// read), with the upper triangle zeroed; `None` when `a` is not numerically positive definite.
pub(crate) fn cholesky<T: Scalar>(a: MatRef<'_, T>, pool: &mut Pool, par: Par) -> Option<Mat<T>> {
    if a.nrows() <= SMALL {
        return small_cholesky(a, pool);
    }
    let mut l = pool.take(a.nrows());
    l.copy_from(a);
    faer_cholesky_in_place(l, par)
}

/// faer's Cholesky factor with the upper triangle zeroed, for complex and real matrices; `None`
/// unless every pivot is finite and positive.
fn faer_cholesky_in_place<T: ComplexField>(mut l: Mat<T>, par: Par) -> Option<Mat<T>> {
    let n = l.nrows();
    let mut buffer = MemBuffer::new(cholesky_in_place_scratch::<T>(n, par, default()));
    let stack = MemStack::new(&mut buffer);
    cholesky_in_place(l.as_mut(), LltRegularization::default(), par, stack, default()).ok()?;
    for j in 0..n {
        for i in 0..j {
            l[(i, j)] = zero();
        }
        if !(is_finite(&l[(j, j)]) && real(&l[(j, j)]) > zero()) {
            return None;
        }
    }
    Some(l)
}

/// [`cholesky`] for blocks of at most [`SMALL`] rows (the column-by-column recurrence).
fn small_cholesky<T: Scalar>(a: MatRef<'_, T>, pool: &mut Pool) -> Option<Mat<T>> {
    let n = a.nrows();
    let mut l: Mat<T> = pool.take_zeroed(n);
    for j in 0..n {
        let mut pivot = a[(j, j)].real_part();
        for k in 0..j {
            pivot -= l[(j, k)].squared_modulus();
        }
        if !(pivot.is_finite() && pivot > 0.0) {
            return None;
        }
        let diagonal = pivot.sqrt();
        l[(j, j)] = T::from_re(diagonal);
        for i in j + 1..n {
            let mut value = a[(i, j)];
            for k in 0..j {
                value -= l[(i, k)] * l[(j, k)].conjugate();
            }
            if !is_finite(&value) {
                return None;
            }
            l[(i, j)] = value / diagonal;
        }
    }
    Some(l)
}

/// The lower Cholesky factor of a real symmetric positive definite `a` (lower triangle read), the
/// Schur complement's; `None` when `a` is not numerically positive definite.
pub(crate) fn cholesky_real(a: MatRef<'_, f64>, par: Par) -> Option<Mat<f64>> {
    faer_cholesky_in_place(a.to_owned(), par)
}

/// Solves L Lᵀ x = b for the real Cholesky factor L.
pub(crate) fn cholesky_solve_real(l: MatRef<'_, f64>, rhs: &[f64], par: Par) -> Vec<f64> {
    let mut x = Mat::from_fn(rhs.len(), 1, |i, _| rhs[i]);
    solve_lower_triangular_in_place(l, x.as_mut(), par);
    solve_upper_triangular_in_place(l.transpose(), x.as_mut(), par);
    x.col_as_slice(0).to_vec()
}

/// The inverse of a lower-triangular L (itself lower triangular, upper triangle zero).
pub(crate) fn lower_triangular_inverse<T: Scalar>(
    l: MatRef<'_, T>,
    pool: &mut Pool,
    par: Par,
) -> Mat<T> {
    let n = l.nrows();
    let mut inverse = pool.take_zeroed(n);
    if n <= SMALL {
        // Column j of L⁻¹ by forward substitution on e_j.
        for j in 0..n {
            inverse[(j, j)] = l[(j, j)].reciprocal();
            for i in j + 1..n {
                let mut total = T::from_re(0.0);
                for k in j..i {
                    total += l[(i, k)] * inverse[(k, j)];
                }
                inverse[(i, j)] = -total / l[(i, i)];
            }
        }
        return inverse;
    }
    invert_lower_triangular(inverse.as_mut(), l, par);
    for j in 0..n {
        for i in 0..j {
            inverse[(i, j)] = T::from_re(0.0);
        }
    }
    inverse
}

/// `dst ← G B Gᴴ` for any G (the step lengths use G = L⁻¹ with X = L Lᴴ); `scratch` holds G B.
pub(crate) fn congruence_into<T: Scalar>(
    dst: &mut Mat<T>,
    scratch: &mut Mat<T>,
    g: MatRef<'_, T>,
    b: MatRef<'_, T>,
    par: Par,
) {
    let n = g.nrows();
    scratch.resize_with(n, b.ncols(), |_, _| T::from_re(0.0));
    dst.resize_with(n, n, |_, _| T::from_re(0.0));
    mul_into(scratch, g, b, false, par);
    mul_into(dst, scratch.as_ref(), g.adjoint(), false, par);
}

/// The inverse of a Hermitian positive definite matrix from the inverse of its Cholesky factor:
/// (L Lᴴ)⁻¹ = L⁻ᴴ L⁻¹.
pub(crate) fn inverse_from_cholesky_inverse<T: Scalar>(
    l_inv: MatRef<'_, T>,
    pool: &mut Pool,
    par: Par,
) -> Mat<T> {
    let mut inverse = pool.take(l_inv.nrows());
    mul_into(&mut inverse, l_inv.adjoint(), l_inv, false, par);
    hermitian_part_in_place(&mut inverse);
    inverse
}

/// The eigendecomposition of a Hermitian matrix.
#[derive(Debug, Clone, PartialEq)]
pub struct Eigen {
    /// Eigenvalues, non-decreasing.
    pub values: Vec<f64>,
    /// Eigenvectors, as columns in the order of `values`.
    pub vectors: Mat<c64>,
}

/// The eigenvalues and eigenvectors of a Hermitian matrix; `None` if the decomposition fails.
pub fn hermitian_eigen(a: MatRef<'_, c64>, par: Par) -> Option<Eigen> {
    self_adjoint_evd_of(a, par).map(|(values, vectors)| Eigen { values, vectors })
}

/// [`hermitian_eigen`], in real arithmetic when `real` (a real symmetric `a`, whose eigenvectors
/// then come out real, as a real block's data must stay).
pub(crate) fn self_adjoint_eigen(
    a: MatRef<'_, c64>,
    real: bool,
    par: Par,
) -> Option<(Vec<f64>, Mat<c64>)> {
    if !real {
        return self_adjoint_evd_of(a, par);
    }
    let real_part = Mat::from_fn(a.nrows(), a.ncols(), |i, j| a[(i, j)].re);
    let (values, u) = self_adjoint_evd_of(real_part.as_ref(), par)?;
    Some((values, Mat::from_fn(u.nrows(), u.ncols(), |i, j| c64::new(u[(i, j)], 0.0))))
}

/// faer's self-adjoint eigendecomposition (lower triangle read), values non-decreasing; `None`
/// if it fails or a value is not finite.
fn self_adjoint_evd_of<T: ComplexField<Real = f64>>(
    a: MatRef<'_, T>,
    par: Par,
) -> Option<(Vec<f64>, Mat<T>)> {
    let n = a.nrows();
    let mut values = Diag::<T>::zeros(n);
    let mut vectors = Mat::<T>::zeros(n, n);
    let mut buffer =
        MemBuffer::new(self_adjoint_evd_scratch::<T>(n, ComputeEigenvectors::Yes, par, default()));
    self_adjoint_evd(
        a,
        values.as_mut(),
        Some(vectors.as_mut()),
        par,
        MemStack::new(&mut buffer),
        default(),
    )
    .ok()?;
    let values: Vec<f64> = values.column_vector().iter().map(real).collect();
    values.iter().all(|v| v.is_finite()).then_some((values, vectors))
}

/// Replaces `a` by (a + aᴴ) / 2.
pub(crate) fn hermitian_part_in_place<T: Scalar>(a: &mut Mat<T>) {
    let n = a.nrows();
    for j in 0..n {
        a[(j, j)] = T::from_re(a[(j, j)].real_part());
        for i in 0..j {
            let mean = (a[(i, j)] + a[(j, i)].conjugate()) * 0.5;
            a[(i, j)] = mean;
            a[(j, i)] = mean.conjugate();
        }
    }
}

/// Re Tr(aᴴ b) = Σ Re(conj(a_ij) b_ij), the real inner product of two matrices.
pub(crate) fn inner<T: Scalar>(a: MatRef<'_, T>, b: MatRef<'_, T>) -> f64 {
    let mut total = 0.0;
    for j in 0..a.ncols() {
        let (x, y) = (a.col(j), b.col(j));
        for i in 0..a.nrows() {
            total += x[i].re_dot(y[i]);
        }
    }
    total
}

/// The Frobenius norm.
pub(crate) fn frobenius<T: Scalar>(a: MatRef<'_, T>) -> f64 {
    inner(a, a).sqrt()
}

/// A square matrix with entries uniform in [−½, ½) + [−½, ½) i from a xorshift stream of `seed`
/// (unit tests only).
#[cfg(test)]
pub(crate) fn random_matrix(n: usize, seed: u64) -> Mat<c64> {
    let mut state = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    Mat::from_fn(n, n, |_, _| c64::new(next(), next()))
}

/// G Gᴴ + shift · I for G = [`random_matrix`] (unit tests only).
#[cfg(test)]
pub(crate) fn random_positive_definite(n: usize, seed: u64, shift: f64) -> Mat<c64> {
    let g = random_matrix(n, seed);
    let mut a = &g * g.adjoint();
    for i in 0..n {
        a[(i, i)] += c64::new(shift, 0.0);
    }
    a
}

#[cfg(test)]
mod tests {
    use super::*;

    fn random_positive_definite(n: usize, seed: u64) -> Mat<c64> {
        super::random_positive_definite(n, seed, 0.1)
    }

    fn distance(a: MatRef<'_, c64>, b: MatRef<'_, c64>) -> f64 {
        let difference = Mat::from_fn(a.nrows(), a.ncols(), |i, j| a[(i, j)] - b[(i, j)]);
        frobenius(difference.as_ref())
    }

    /// Both sides of [`SMALL`]: the loops and faer's kernels give the same factor, inverse and
    /// products (conjugated operands included).
    #[test]
    fn small_and_large_kernels_agree() {
        for n in 1..=SMALL + 3 {
            let a = random_positive_definite(n, n as u64);
            let l =
                cholesky(a.as_ref(), &mut Pool::default(), Par::Seq).expect("positive definite");
            assert!(distance((&l * l.adjoint()).as_ref(), a.as_ref()) <= 1e-12, "n {n}: L Lᴴ");
            for j in 0..n {
                for i in 0..j {
                    assert_eq!(l[(i, j)], c64::new(0.0, 0.0), "n {n}: upper triangle");
                }
            }
            let l_inv = lower_triangular_inverse(l.as_ref(), &mut Pool::default(), Par::Seq);
            let identity = Mat::<c64>::identity(n, n);
            assert!(distance((&l_inv * &l).as_ref(), identity.as_ref()) <= 1e-10, "n {n}: L⁻¹");
            let b = random_positive_definite(n, 100 + n as u64);
            let mut product = Mat::<c64>::zeros(n, n);
            mul_into(&mut product, a.as_ref(), b.adjoint(), false, Par::Seq);
            let expected = &a * b.adjoint().to_owned();
            assert!(distance(product.as_ref(), expected.as_ref()) <= 1e-12, "n {n}: A Bᴴ");
            mul_into(&mut product, a.adjoint(), b.as_ref(), true, Par::Seq);
            let expected = &expected + a.adjoint().to_owned() * &b;
            assert!(distance(product.as_ref(), expected.as_ref()) <= 1e-12, "n {n}: + Aᴴ B");
        }
    }

    #[test]
    fn cholesky_refuses_indefinite_and_non_finite_blocks() {
        for n in [2, SMALL + 2] {
            let mut a = random_positive_definite(n, 7);
            a[(n - 1, n - 1)] = c64::new(-1.0, 0.0);
            assert!(
                cholesky(a.as_ref(), &mut Pool::default(), Par::Seq).is_none(),
                "n {n}: indefinite"
            );
            let mut a = random_positive_definite(n, 8);
            a[(n - 1, 0)] = c64::new(f64::NAN, 0.0);
            assert!(cholesky(a.as_ref(), &mut Pool::default(), Par::Seq).is_none(), "n {n}: NaN");
        }
    }

    #[test]
    fn pool_hands_back_matrices_of_the_asked_size_and_clears_on_request() {
        let mut pool = Pool::default();
        let mut dirty = Mat::<c64>::zeros(3, 3);
        dirty[(1, 2)] = c64::new(5.0, -1.0);
        pool.give(dirty);
        pool.give(Mat::<c64>::zeros(2, 2));
        // A size the pool does not hold is allocated.
        let fresh: Mat<c64> = pool.take(4);
        assert_eq!((fresh.nrows(), fresh.ncols()), (4, 4));
        let cleared: Mat<c64> = pool.take_zeroed(3);
        assert_eq!((cleared.nrows(), cleared.ncols()), (3, 3));
        assert!((0..3).all(|j| cleared.col_as_slice(j).iter().all(|v| *v == c64::new(0.0, 0.0))));
        let small: Mat<c64> = pool.take(2);
        assert_eq!((small.nrows(), small.ncols()), (2, 2));
        // Real matrices have a free-list of their own.
        let mut dirty_real = Mat::<f64>::zeros(3, 3);
        dirty_real[(0, 1)] = 2.5;
        pool.give(dirty_real);
        let real: Mat<f64> = pool.take_zeroed(3);
        assert!((0..3).all(|j| real.col_as_slice(j).iter().all(|v| *v == 0.0)));
        // Past its capacity the pool drops what it is given.
        for _ in 0..POOL_CAPACITY + 5 {
            pool.give(Mat::<c64>::zeros(1, 1));
            pool.give(Mat::<f64>::zeros(1, 1));
        }
        assert_eq!(pool.free.len(), POOL_CAPACITY);
        assert_eq!(pool.free_real.len(), POOL_CAPACITY);
    }
}
