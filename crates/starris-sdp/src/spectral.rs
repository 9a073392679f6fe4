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

use faer::{MatRef, c64};

use crate::dense::Scalar;

/// The bracket is settled at this fraction of the spectral scale (steps can be decided by tiny
/// eigenvalues).
const RELATIVE_WIDTH: f64 = 1e-12;

/// Hermitian matrices of one size split into real and imaginary parts (lower triangles,
/// column-major), `lanes` of them interleaved (entry (i, j) of every matrix at (j n + i) · lanes,
/// one matrix when `lanes` is 1), and the vectors of their reduction.
#[derive(Debug, Default)]
pub(crate) struct SpectralWorkspace {
    /// Whether the loaded matrices are real: their imaginary parts are zero and stay zero, so
    /// the reduction skips them (the same numbers as the complex reduction, a quarter of its
    /// multiply–adds).
    real: bool,
    re: Vec<f64>,
    im: Vec<f64>,
    u_re: Vec<f64>,
    u_im: Vec<f64>,
    p_re: Vec<f64>,
    p_im: Vec<f64>,
    /// Per step, τ of each lane.
    tau: Vec<f64>,
    /// Diagonal and squared off-diagonal of the tridiagonal matrices, interleaved.
    diagonal: Vec<f64>,
    off_squared: Vec<f64>,
    /// One lane's diagonal and squared off-diagonal, for the eigenvalue iteration.
    lane_diagonal: Vec<f64>,
    lane_off_squared: Vec<f64>,
}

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

impl SpectralWorkspace {
    /// Interleaves the lower triangles of `batch` (at most `lanes` matrices of one size); lanes
    /// past the batch hold zero matrices, whose reduction is the identity.
    fn load<T: Scalar>(&mut self, batch: &[MatRef<'_, T>], lanes: usize) {
        let n = batch[0].nrows();
        self.real = T::REAL;
        // Every entry read later (the lower triangle, but for the imaginary parts of the
        // diagonal, which are never read) is written here, for every lane: no clearing.
        for buffer in [&mut self.re, &mut self.im] {
            buffer.resize(n * n * lanes, 0.0);
        }
        for j in 0..n {
            for i in j..n {
                let at = (j * n + i) * lanes;
                let (re, im) = (&mut self.re[at..at + lanes], &mut self.im[at..at + lanes]);
                for lane in 0..lanes {
                    let value = batch.get(lane).map_or(c64::new(0.0, 0.0), |a| a[(i, j)].to_c64());
                    re[lane] = value.re;
                    im[lane] = value.im;
                }
            }
        }
        for buffer in [&mut self.u_re, &mut self.u_im, &mut self.p_re, &mut self.p_im] {
            buffer.clear();
            buffer.resize(n * lanes, 0.0);
        }
        self.tau.clear();
        self.tau.resize(lanes, 0.0);
        self.diagonal.clear();
        self.diagonal.resize(n * lanes, 0.0);
        self.off_squared.clear();
        self.off_squared.resize(n * lanes, 0.0);
    }

    /// Reduces the loaded matrices to real tridiagonal ones with the same eigenvalues, leaving
    /// their diagonals and squared off-diagonals in `diagonal` and `off_squared`.
    ///
    /// Step k takes the column x below the diagonal and the Hermitian reflector
    /// H = I − τ u uᴴ with u = x + e^{i arg x₀} ‖x‖ e₁, τ = 2 / uᴴu, which maps x to a multiple
    /// of e₁ of modulus ‖x‖ (so the off-diagonal's square is ‖x‖², and a diagonal phase makes it
    /// real). The trailing block A becomes H A H = A − u wᴴ − w uᴴ with p = τ A u and
    /// w = p − (τ/2)(uᴴp) u. The reflector of each lane is set up in scalars (a lane whose
    /// column is already a multiple of e₁ gets τ = 0, the identity); the column operations run
    /// in `layout`'s vectors.
    #[inline(always)]
    fn tridiagonalise<L: Layout>(&mut self, layout: L) {
        let lanes = layout.lanes();
        let n = self.u_re.len() / lanes;
        let Self { real, re, im, u_re, u_im, p_re, p_im, tau, diagonal, off_squared, .. } = self;
        let real = *real;
        for k in 0..n {
            diagonal[k * lanes..(k + 1) * lanes]
                .copy_from_slice(&re[(k * n + k) * lanes..(k * n + k + 1) * lanes]);
            if k + 1 == n {
                break;
            }
            let first = k + 1;
            let m = n - first;
            let column = (k * n + first) * lanes..(k * n + n) * lanes;
            let (x_re, x_im) = (&re[column.clone()], &im[column]);
            let norm_squared = layout.squared_norm(layout.values(x_re), layout.values(x_im));
            layout.values_mut(&mut off_squared[k * lanes..(k + 1) * lanes])[0] = norm_squared;
            u_re[..m * lanes].copy_from_slice(x_re);
            u_im[..m * lanes].copy_from_slice(x_im);
            let mut reflects = false;
            for lane in 0..lanes {
                let (a_re, a_im) = (x_re[lane], x_im[lane]);
                let alpha_squared = a_re * a_re + a_im * a_im;
                let norm_squared = off_squared[k * lanes + lane];
                if norm_squared - alpha_squared <= 0.0 || !norm_squared.is_finite() {
                    // Already a multiple of e₁ (or not finite, caught by the iteration): H = I.
                    tau[lane] = if norm_squared.is_finite() { 0.0 } else { f64::NAN };
                    reflects |= tau[lane].is_nan();
                    continue;
                }
                let norm = norm_squared.sqrt();
                let alpha_modulus = alpha_squared.sqrt();
                let (phase_re, phase_im) = if alpha_modulus > 0.0 {
                    (a_re / alpha_modulus, a_im / alpha_modulus)
                } else {
                    (1.0, 0.0)
                };
                u_re[lane] += phase_re * norm;
                u_im[lane] += phase_im * norm;
                tau[lane] = 1.0 / (norm * (norm + alpha_modulus)); // 2 / uᴴu
                reflects = true;
            }
            if !reflects {
                continue; // every lane's H is the identity
            }
            let tau = layout.values(tau)[0];
            let (u_re, u_im) =
                (layout.values(&u_re[..m * lanes]), layout.values(&u_im[..m * lanes]));
            let (p_re, p_im) = (
                layout.values_mut(&mut p_re[..m * lanes]),
                layout.values_mut(&mut p_im[..m * lanes]),
            );
            p_re.fill(layout.splat(0.0));
            p_im.fill(layout.splat(0.0));
            // p = τ A u over the trailing block from its lower triangle: column j gives
            // p[i] += A_ij τu_j below the diagonal and p[j] += Σ_i conj(A_ij) τu_i.
            let (a_re_all, a_im_all) = (layout.values(re), layout.values(im));
            for j in 0..m {
                let start = (first + j) * n + first + j;
                let (a_re, a_im) =
                    (&a_re_all[start..start + m - j], &a_im_all[start..start + m - j]);
                let (uj_re, uj_im) = (layout.mul(tau, u_re[j]), layout.mul(tau, u_im[j]));
                // The diagonal entry is real.
                p_re[j] = layout.mul_add(a_re[0], uj_re, p_re[j]);
                if real {
                    let dot =
                        layout.axpy_and_dot(&a_re[1..], uj_re, &mut p_re[j + 1..], &u_re[j + 1..]);
                    p_re[j] = layout.mul_add(tau, dot, p_re[j]);
                    continue;
                }
                p_im[j] = layout.mul_add(a_re[0], uj_im, p_im[j]);
                let (dot_re, dot_im) = layout.axpy_and_conjugate_dot(
                    (&a_re[1..], &a_im[1..]),
                    (uj_re, uj_im),
                    (&mut p_re[j + 1..], &mut p_im[j + 1..]),
                    (&u_re[j + 1..], &u_im[j + 1..]),
                );
                p_re[j] = layout.mul_add(tau, dot_re, p_re[j]);
                p_im[j] = layout.mul_add(tau, dot_im, p_im[j]);
            }
            // w = p − (τ/2) Re(uᴴp) u, in place of p.
            let u_dot_p = layout.real_dot((u_re, u_im), (p_re, p_im));
            let neg_half = layout.mul(layout.splat(-0.5), layout.mul(tau, u_dot_p));
            layout.axpy(neg_half, u_re, p_re);
            layout.axpy(neg_half, u_im, p_im);
            let (a_re, a_im) = (layout.values_mut(re), layout.values_mut(im));
            rank_two_update(layout, real, (first, n), (a_re, a_im), (u_re, u_im), (p_re, p_im));
        }
    }
}

/// A ← A − u wᴴ − w uᴴ on the lower triangle of the trailing block from row and column `first`
/// of the n × n matrices (w in `w`), real parts only when `real`.
#[inline(always)]
fn rank_two_update<L: Layout>(
    layout: L,
    real: bool,
    (first, n): (usize, usize),
    (a_re, a_im): (&mut [L::Value], &mut [L::Value]),
    (u_re, u_im): (&[L::Value], &[L::Value]),
    (w_re, w_im): (&[L::Value], &[L::Value]),
) {
    let m = n - first;
    for j in 0..m {
        let start = (first + j) * n + first + j;
        if real {
            let a = &mut a_re[start..start + m - j];
            layout.subtract_real_rank_two(a, &u_re[j..], w_re[j], &w_re[j..], u_re[j]);
            continue;
        }
        layout.subtract_rank_two(
            (&mut a_re[start..start + m - j], &mut a_im[start..start + m - j]),
            (&u_re[j..], &u_im[j..]),
            (w_re[j], w_im[j]),
            (&w_re[j..], &w_im[j..]),
            (u_re[j], u_im[j]),
        );
    }
}

/// How a reduction's numbers meet the SIMD vectors: one matrix with each column's operations
/// vectorised along the column ([`Columns`]), or one matrix per lane with every operation on
/// whole vectors ([`Interleaved`]). A `Value` is one entry of every lane.
trait Layout: Copy {
    type Value: Copy;
    /// Matrices reduced together.
    fn lanes(self) -> usize;
    /// A buffer of `lanes`-interleaved entries as values.
    fn values(self, entries: &[f64]) -> &[Self::Value];
    fn values_mut(self, entries: &mut [f64]) -> &mut [Self::Value];
    fn splat(self, value: f64) -> Self::Value;
    fn mul(self, a: Self::Value, b: Self::Value) -> Self::Value;
    /// a b + c.
    fn mul_add(self, a: Self::Value, b: Self::Value, c: Self::Value) -> Self::Value;
    /// Σ |x_i|² over a split complex column.
    fn squared_norm(self, re: &[Self::Value], im: &[Self::Value]) -> Self::Value;
    /// `y += a s` over split complex columns, returning Σ conj(a_i) v_i.
    fn axpy_and_conjugate_dot(
        self,
        a: (&[Self::Value], &[Self::Value]),
        s: (Self::Value, Self::Value),
        y: (&mut [Self::Value], &mut [Self::Value]),
        v: (&[Self::Value], &[Self::Value]),
    ) -> (Self::Value, Self::Value);
    /// Re(uᴴp) over split complex columns.
    fn real_dot(
        self,
        u: (&[Self::Value], &[Self::Value]),
        p: (&[Self::Value], &[Self::Value]),
    ) -> Self::Value;
    /// [`Layout::axpy_and_conjugate_dot`] over real columns: `y += a s`, returning Σ a_i v_i.
    fn axpy_and_dot(
        self,
        a: &[Self::Value],
        s: Self::Value,
        y: &mut [Self::Value],
        v: &[Self::Value],
    ) -> Self::Value;
    /// [`Layout::subtract_rank_two`] over real columns: `a −= u w_j + w u_j`.
    fn subtract_real_rank_two(
        self,
        a: &mut [Self::Value],
        u: &[Self::Value],
        w_j: Self::Value,
        w: &[Self::Value],
        u_j: Self::Value,
    );
    /// `p += c u` over a real column.
    fn axpy(self, c: Self::Value, u: &[Self::Value], p: &mut [Self::Value]);
    /// `a −= u conj(w_j) + w conj(u_j)` over split complex columns.
    fn subtract_rank_two(
        self,
        a: (&mut [Self::Value], &mut [Self::Value]),
        u: (&[Self::Value], &[Self::Value]),
        w_j: (Self::Value, Self::Value),
        w: (&[Self::Value], &[Self::Value]),
        u_j: (Self::Value, Self::Value),
    );
}

/// One matrix, each column operation vectorised along the column.
#[derive(Clone, Copy)]
struct Columns<S>(S);

impl<S: pulp::Simd> Layout for Columns<S> {
    type Value = f64;

    #[inline(always)]
    fn lanes(self) -> usize {
        1
    }
    #[inline(always)]
    fn values(self, entries: &[f64]) -> &[f64] {
        entries
    }
    #[inline(always)]
    fn values_mut(self, entries: &mut [f64]) -> &mut [f64] {
        entries
    }
    #[inline(always)]
    fn splat(self, value: f64) -> f64 {
        value
    }
    #[inline(always)]
    fn mul(self, a: f64, b: f64) -> f64 {
        a * b
    }
    #[inline(always)]
    fn mul_add(self, a: f64, b: f64, c: f64) -> f64 {
        a * b + c
    }
    #[inline(always)]
    fn squared_norm(self, re: &[f64], im: &[f64]) -> f64 {
        let tail: f64 = re[1..].iter().zip(&im[1..]).map(|(r, i)| r * r + i * i).sum();
        re[0] * re[0] + im[0] * im[0] + tail
    }
    #[inline(always)]
    fn axpy_and_conjugate_dot(
        self,
        a: (&[f64], &[f64]),
        s: (f64, f64),
        y: (&mut [f64], &mut [f64]),
        v: (&[f64], &[f64]),
    ) -> (f64, f64) {
        axpy_and_conjugate_dot(self.0, a, s, y, v)
    }
    #[inline(always)]
    fn axpy_and_dot(self, a: &[f64], s: f64, y: &mut [f64], v: &[f64]) -> f64 {
        axpy_and_dot(self.0, a, s, y, v)
    }
    #[inline(always)]
    fn subtract_real_rank_two(self, a: &mut [f64], u: &[f64], w_j: f64, w: &[f64], u_j: f64) {
        subtract_real_rank_two(self.0, a, u, w_j, w, u_j);
    }
    #[inline(always)]
    fn real_dot(self, (u_re, u_im): (&[f64], &[f64]), (p_re, p_im): (&[f64], &[f64])) -> f64 {
        u_re.iter()
            .zip(u_im)
            .zip(p_re.iter().zip(p_im))
            .fold(0.0, |total, ((ur, ui), (pr, pi))| total + ur * pr + ui * pi)
    }
    #[inline(always)]
    fn axpy(self, c: f64, u: &[f64], p: &mut [f64]) {
        for (p, u) in p.iter_mut().zip(u) {
            *p += c * u;
        }
    }
    #[inline(always)]
    fn subtract_rank_two(
        self,
        a: (&mut [f64], &mut [f64]),
        u: (&[f64], &[f64]),
        (w_j_re, w_j_im): (f64, f64),
        w: (&[f64], &[f64]),
        (u_j_re, u_j_im): (f64, f64),
    ) {
        subtract_rank_two(self.0, a, u, (w_j_re, -w_j_im), w, (u_j_re, -u_j_im));
    }
}

/// One matrix per SIMD lane: a column operation is a loop of vector operations.
#[derive(Clone, Copy)]
struct Interleaved<S>(S);

impl<S: pulp::Simd> Layout for Interleaved<S> {
    type Value = S::f64s;

    #[inline(always)]
    fn lanes(self) -> usize {
        S::F64_LANES
    }
    #[inline(always)]
    fn values(self, entries: &[f64]) -> &[S::f64s] {
        S::as_simd_f64s(entries).0
    }
    #[inline(always)]
    fn values_mut(self, entries: &mut [f64]) -> &mut [S::f64s] {
        S::as_mut_simd_f64s(entries).0
    }
    #[inline(always)]
    fn splat(self, value: f64) -> S::f64s {
        self.0.splat_f64s(value)
    }
    #[inline(always)]
    fn mul(self, a: S::f64s, b: S::f64s) -> S::f64s {
        self.0.mul_f64s(a, b)
    }
    #[inline(always)]
    fn mul_add(self, a: S::f64s, b: S::f64s, c: S::f64s) -> S::f64s {
        self.0.mul_add_e_f64s(a, b, c)
    }
    #[inline(always)]
    fn squared_norm(self, re: &[S::f64s], im: &[S::f64s]) -> S::f64s {
        let simd = self.0;
        re.iter().zip(im).fold(simd.splat_f64s(0.0), |total, (r, i)| {
            simd.mul_add_e_f64s(*r, *r, simd.mul_add_e_f64s(*i, *i, total))
        })
    }
    #[inline(always)]
    fn axpy_and_conjugate_dot(
        self,
        (a_re, a_im): (&[S::f64s], &[S::f64s]),
        (s_re, s_im): (S::f64s, S::f64s),
        (y_re, y_im): (&mut [S::f64s], &mut [S::f64s]),
        (v_re, v_im): (&[S::f64s], &[S::f64s]),
    ) -> (S::f64s, S::f64s) {
        let simd = self.0;
        let neg_s_im = simd.neg_f64s(s_im);
        // conj(a) v = (ar vr + ai vi) + i (ar vi − ai vr), in four sums that do not wait on
        // each other (one chain of dependent fused multiply-adds would set the pace at its
        // latency).
        let mut dots = [simd.splat_f64s(0.0); 4];
        for i in 0..a_re.len() {
            let (ar, ai, vr, vi) = (a_re[i], a_im[i], v_re[i], v_im[i]);
            y_re[i] = simd.mul_add_e_f64s(ar, s_re, simd.mul_add_e_f64s(ai, neg_s_im, y_re[i]));
            y_im[i] = simd.mul_add_e_f64s(ar, s_im, simd.mul_add_e_f64s(ai, s_re, y_im[i]));
            dots[0] = simd.mul_add_e_f64s(ar, vr, dots[0]);
            dots[1] = simd.mul_add_e_f64s(ai, vi, dots[1]);
            dots[2] = simd.mul_add_e_f64s(ar, vi, dots[2]);
            dots[3] = simd.mul_add_e_f64s(ai, vr, dots[3]);
        }
        (simd.add_f64s(dots[0], dots[1]), simd.sub_f64s(dots[2], dots[3]))
    }
    #[inline(always)]
    fn axpy_and_dot(self, a: &[S::f64s], s: S::f64s, y: &mut [S::f64s], v: &[S::f64s]) -> S::f64s {
        let simd = self.0;
        // One sum, in the complex kernel's order for its real part (the same numbers).
        let mut dot = simd.splat_f64s(0.0);
        let (a, v) = (&a[..y.len()], &v[..y.len()]);
        for i in 0..y.len() {
            y[i] = simd.mul_add_e_f64s(a[i], s, y[i]);
            dot = simd.mul_add_e_f64s(a[i], v[i], dot);
        }
        dot
    }
    #[inline(always)]
    fn subtract_real_rank_two(
        self,
        a: &mut [S::f64s],
        u: &[S::f64s],
        w_j: S::f64s,
        w: &[S::f64s],
        u_j: S::f64s,
    ) {
        let simd = self.0;
        let (nw_j, nu_j) = (simd.neg_f64s(w_j), simd.neg_f64s(u_j));
        let (u, w) = (&u[..a.len()], &w[..a.len()]);
        for i in 0..a.len() {
            a[i] = simd.mul_add_e_f64s(u[i], nw_j, simd.mul_add_e_f64s(w[i], nu_j, a[i]));
        }
    }
    #[inline(always)]
    fn real_dot(
        self,
        (u_re, u_im): (&[S::f64s], &[S::f64s]),
        (p_re, p_im): (&[S::f64s], &[S::f64s]),
    ) -> S::f64s {
        let simd = self.0;
        let (mut real_part, mut imaginary_part) = (simd.splat_f64s(0.0), simd.splat_f64s(0.0));
        for i in 0..u_re.len() {
            real_part = simd.mul_add_e_f64s(u_re[i], p_re[i], real_part);
            imaginary_part = simd.mul_add_e_f64s(u_im[i], p_im[i], imaginary_part);
        }
        simd.add_f64s(real_part, imaginary_part)
    }
    #[inline(always)]
    fn axpy(self, c: S::f64s, u: &[S::f64s], p: &mut [S::f64s]) {
        for (p, u) in p.iter_mut().zip(u) {
            *p = self.0.mul_add_e_f64s(c, *u, *p);
        }
    }
    #[inline(always)]
    fn subtract_rank_two(
        self,
        (a_re, a_im): (&mut [S::f64s], &mut [S::f64s]),
        (u_re, u_im): (&[S::f64s], &[S::f64s]),
        (w_j_re, w_j_im): (S::f64s, S::f64s),
        (w_re, w_im): (&[S::f64s], &[S::f64s]),
        (u_j_re, u_j_im): (S::f64s, S::f64s),
    ) {
        let simd = self.0;
        // conj(w_j) and conj(u_j), with negated parts.
        let (ncw_re, cw_im) = (simd.neg_f64s(w_j_re), simd.neg_f64s(w_j_im));
        let (ncu_re, cu_im) = (simd.neg_f64s(u_j_re), simd.neg_f64s(u_j_im));
        let (ncw_im, ncu_im) = (simd.neg_f64s(cw_im), simd.neg_f64s(cu_im));
        let fma = |a, b, c| simd.mul_add_e_f64s(a, b, c);
        for i in 0..a_re.len() {
            let (ur, ui, wr, wi) = (u_re[i], u_im[i], w_re[i], w_im[i]);
            a_re[i] = fma(ur, ncw_re, fma(ui, cw_im, fma(wr, ncu_re, fma(wi, cu_im, a_re[i]))));
            a_im[i] = fma(ur, ncw_im, fma(ui, ncw_re, fma(wr, ncu_im, fma(wi, ncu_re, a_im[i]))));
        }
    }
}

/// `y += a s` over split complex vectors, returning Σ conj(a_i) v_i from the same pass over a.
#[inline(always)]
fn axpy_and_conjugate_dot<S: pulp::Simd>(
    simd: S,
    (a_re, a_im): (&[f64], &[f64]),
    (s_re, s_im): (f64, f64),
    (y_re, y_im): (&mut [f64], &mut [f64]),
    (v_re, v_im): (&[f64], &[f64]),
) -> (f64, f64) {
    let len = a_re.len();
    let (a_im, y_re, y_im, v_re, v_im) =
        (&a_im[..len], &mut y_re[..len], &mut y_im[..len], &v_re[..len], &v_im[..len]);
    let (a_re_body, a_re_tail) = S::as_simd_f64s(a_re);
    let (a_im_body, a_im_tail) = S::as_simd_f64s(a_im);
    let (y_re_body, y_re_tail) = S::as_mut_simd_f64s(y_re);
    let (y_im_body, y_im_tail) = S::as_mut_simd_f64s(y_im);
    let (v_re_body, v_re_tail) = S::as_simd_f64s(v_re);
    let (v_im_body, v_im_tail) = S::as_simd_f64s(v_im);
    let (sr, si, nsi) = (simd.splat_f64s(s_re), simd.splat_f64s(s_im), simd.splat_f64s(-s_im));
    let mut dot_re = simd.splat_f64s(0.0);
    let mut dot_im = simd.splat_f64s(0.0);
    let inputs = a_re_body.iter().zip(a_im_body).zip(v_re_body.iter().zip(v_im_body));
    for (((ar, ai), (vr, vi)), (yr, yi)) in
        inputs.zip(y_re_body.iter_mut().zip(y_im_body.iter_mut()))
    {
        let (ar, ai, vr, vi) = (*ar, *ai, *vr, *vi);
        *yr = simd.mul_add_e_f64s(ar, sr, simd.mul_add_e_f64s(ai, nsi, *yr));
        *yi = simd.mul_add_e_f64s(ar, si, simd.mul_add_e_f64s(ai, sr, *yi));
        // conj(a) v = (ar vr + ai vi) + i (ar vi − ai vr).
        dot_re = simd.mul_add_e_f64s(ar, vr, simd.mul_add_e_f64s(ai, vi, dot_re));
        dot_im = simd.mul_add_e_f64s(ar, vi, simd.mul_add_e_f64s(simd.neg_f64s(ai), vr, dot_im));
    }
    let (mut tail_re, mut tail_im) = (0.0, 0.0);
    for i in 0..a_re_tail.len() {
        let (ar, ai, vr, vi) = (a_re_tail[i], a_im_tail[i], v_re_tail[i], v_im_tail[i]);
        y_re_tail[i] += ar * s_re - ai * s_im;
        y_im_tail[i] += ar * s_im + ai * s_re;
        tail_re += ar * vr + ai * vi;
        tail_im += ar * vi - ai * vr;
    }
    (simd.reduce_sum_f64s(dot_re) + tail_re, simd.reduce_sum_f64s(dot_im) + tail_im)
}

/// [`axpy_and_conjugate_dot`] over real vectors: `y += a s`, returning Σ a_i v_i.
#[inline(always)]
fn axpy_and_dot<S: pulp::Simd>(simd: S, a: &[f64], s: f64, y: &mut [f64], v: &[f64]) -> f64 {
    let len = a.len();
    let (y, v) = (&mut y[..len], &v[..len]);
    let (a_body, a_tail) = S::as_simd_f64s(a);
    let (y_body, y_tail) = S::as_mut_simd_f64s(y);
    let (v_body, v_tail) = S::as_simd_f64s(v);
    let splat_s = simd.splat_f64s(s);
    let mut dot = simd.splat_f64s(0.0);
    for ((a, v), y) in a_body.iter().zip(v_body).zip(y_body.iter_mut()) {
        *y = simd.mul_add_e_f64s(*a, splat_s, *y);
        dot = simd.mul_add_e_f64s(*a, *v, dot);
    }
    let mut tail = 0.0;
    for i in 0..a_tail.len() {
        y_tail[i] += a_tail[i] * s;
        tail += a_tail[i] * v_tail[i];
    }
    simd.reduce_sum_f64s(dot) + tail
}

/// `a −= u c_w + w c_u` over real vectors (c_w, c_u scalars).
#[inline(always)]
fn subtract_real_rank_two<S: pulp::Simd>(
    simd: S,
    a: &mut [f64],
    u: &[f64],
    c_w: f64,
    w: &[f64],
    c_u: f64,
) {
    let len = a.len();
    let (u, w) = (&u[..len], &w[..len]);
    let (a_body, a_tail) = S::as_mut_simd_f64s(a);
    let (u_body, u_tail) = S::as_simd_f64s(u);
    let (w_body, w_tail) = S::as_simd_f64s(w);
    let (nc_w, nc_u) = (simd.splat_f64s(-c_w), simd.splat_f64s(-c_u));
    for (a, (u, w)) in a_body.iter_mut().zip(u_body.iter().zip(w_body)) {
        *a = simd.mul_add_e_f64s(*u, nc_w, simd.mul_add_e_f64s(*w, nc_u, *a));
    }
    for i in 0..a_tail.len() {
        a_tail[i] -= u_tail[i] * c_w + w_tail[i] * c_u;
    }
}

/// `a −= u c_w + w c_u` over split complex vectors (c_w, c_u scalars).
#[inline(always)]
fn subtract_rank_two<S: pulp::Simd>(
    simd: S,
    (a_re, a_im): (&mut [f64], &mut [f64]),
    (u_re, u_im): (&[f64], &[f64]),
    (cw_re, cw_im): (f64, f64),
    (w_re, w_im): (&[f64], &[f64]),
    (cu_re, cu_im): (f64, f64),
) {
    let len = a_re.len();
    let (a_im, u_re, u_im, w_re, w_im) =
        (&mut a_im[..len], &u_re[..len], &u_im[..len], &w_re[..len], &w_im[..len]);
    let (a_re_body, a_re_tail) = S::as_mut_simd_f64s(a_re);
    let (a_im_body, a_im_tail) = S::as_mut_simd_f64s(a_im);
    let (u_re_body, u_re_tail) = S::as_simd_f64s(u_re);
    let (u_im_body, u_im_tail) = S::as_simd_f64s(u_im);
    let (w_re_body, w_re_tail) = S::as_simd_f64s(w_re);
    let (w_im_body, w_im_tail) = S::as_simd_f64s(w_im);
    let splat = |v: f64| simd.splat_f64s(v);
    let (ncw_re, cw_im_s, ncw_im) = (splat(-cw_re), splat(cw_im), splat(-cw_im));
    let (ncu_re, cu_im_s, ncu_im) = (splat(-cu_re), splat(cu_im), splat(-cu_im));
    let vectors = u_re_body.iter().zip(u_im_body).zip(w_re_body.iter().zip(w_im_body));
    for ((ar, ai), ((ur, ui), (wr, wi))) in
        a_re_body.iter_mut().zip(a_im_body.iter_mut()).zip(vectors)
    {
        let (ur, ui, wr, wi) = (*ur, *ui, *wr, *wi);
        let fma = |a, b, c| simd.mul_add_e_f64s(a, b, c);
        *ar = fma(ur, ncw_re, fma(ui, cw_im_s, fma(wr, ncu_re, fma(wi, cu_im_s, *ar))));
        *ai = fma(ur, ncw_im, fma(ui, ncw_re, fma(wr, ncu_im, fma(wi, ncu_re, *ai))));
    }
    for i in 0..a_re_tail.len() {
        let (ur, ui, wr, wi) = (u_re_tail[i], u_im_tail[i], w_re_tail[i], w_im_tail[i]);
        a_re_tail[i] -= ur * cw_re - ui * cw_im + wr * cu_re - wi * cu_im;
        a_im_tail[i] -= ur * cw_im + ui * cw_re + wr * cu_im + wi * cu_re;
    }
}

/// A lower bound, tight to 1e-12 of the spectral range, on the smallest eigenvalue λ₁ of the real
/// symmetric tridiagonal matrix T with `diagonal` and squared off-diagonal `off_squared`.
///
/// The bracket [lo, hi] starts as the Gershgorin interval; a point joins it as lo when all
/// pivots of the LDLᵀ of T − x I are positive (no eigenvalue below x, the Sturm count), as hi
/// otherwise. Candidates come from Laguerre's iteration on det(T − x I) from lo, which for a
/// polynomial with real roots increases monotonically to λ₁ from below and converges cubically
/// at a simple root; the pivot recurrence gives g = Σ 1/(x − λ_j) and h = Σ 1/(x − λ_j)² on
/// the way. A candidate outside the bracket, or any non-finite value, falls back to bisection,
/// and a step shorter than the tolerance is lengthened to it, so that the stop is a bracket
/// narrower than the tolerance.
#[inline(always)]
pub(crate) fn tridiagonal_min_eigenvalue_bound(
    diagonal: &[f64],
    off_squared: &[f64],
) -> Option<f64> {
    let n = diagonal.len();
    if diagonal.iter().chain(off_squared).any(|v| !v.is_finite()) {
        return None;
    }
    if n == 0 {
        return Some(f64::INFINITY);
    }
    let off = |i: usize| off_squared.get(i).map_or(0.0, |v| v.sqrt());
    let radius = |i: usize| off(i) + if i > 0 { off(i - 1) } else { 0.0 };
    let mut lo = (0..n).map(|i| diagonal[i] - radius(i)).fold(f64::INFINITY, f64::min);
    let mut hi = (0..n).map(|i| diagonal[i] + radius(i)).fold(f64::NEG_INFINITY, f64::max);
    let scale = lo.abs().max(hi.abs()).max(f64::MIN_POSITIVE);
    let pivot_floor = -f64::EPSILON * scale;
    lo -= f64::EPSILON * scale;
    let width = |lo: f64| RELATIVE_WIDTH * scale.max(lo.abs()) + f64::MIN_POSITIVE;
    // The Laguerre candidate from lo, if lo's pivots are all positive.
    let mut from_lo = laguerre_candidate(diagonal, off_squared, lo, pivot_floor);
    // Whether hi was just lowered to a rejected Laguerre point.
    let mut rejected = false;
    for _ in 0..MAX_EVALUATIONS {
        let tolerance = width(lo);
        if hi - lo <= tolerance {
            break;
        }
        // A converged Laguerre step (shorter than the tolerance) tests lo + tolerance, which
        // closes the bracket when λ₁ is that close. A Laguerre point from below lies below λ₁
        // but for rounding, so one that was rejected (or a candidate at or above hi) puts λ₁
        // just below hi: hi − tolerance is tested once, which closes the bracket then; any
        // other case bisects.
        let x = match from_lo {
            Some(candidate) if candidate < hi && !rejected => candidate.max(lo + tolerance),
            Some(_) if !rejected => hi - tolerance,
            _ if rejected => hi - tolerance,
            _ => 0.5 * (lo + hi),
        };
        let x = if x > lo && x < hi { x } else { 0.5 * (lo + hi) };
        if !(x > lo && x < hi) {
            break; // The bracket cannot be split in floating point.
        }
        let tested_below_hi = x == hi - tolerance;
        match laguerre_candidate(diagonal, off_squared, x, pivot_floor) {
            Some(next) => {
                lo = x;
                from_lo = Some(next);
                rejected = false;
            }
            None => {
                hi = x;
                // A rejected Laguerre point is followed by one test just below it; a rejected
                // test just below hi by bisection.
                rejected = !tested_below_hi && from_lo.is_some();
                from_lo = None;
            }
        }
    }
    Some(lo)
}

/// Candidate evaluations at most (Laguerre needs a handful; bisection alone about 45).
const MAX_EVALUATIONS: usize = 200;

/// `None` when T − x I has a non-positive pivot (an eigenvalue at or below x); otherwise
/// Laguerre's next point from x, or NaN where its formula is not finite.
#[inline(always)]
fn laguerre_candidate(
    diagonal: &[f64],
    off_squared: &[f64],
    x: f64,
    pivot_floor: f64,
) -> Option<f64> {
    // Pivots d_i = a_i − x − e_i / d_{i−1} with derivatives in x, d_i' and d_i''.
    let (mut d, mut d1, mut d2) = (1.0f64, 0.0f64, 0.0f64);
    let (mut g, mut h) = (0.0, 0.0);
    for (i, a) in diagonal.iter().enumerate() {
        let e = if i == 0 { 0.0 } else { off_squared[i - 1] };
        let inverse = 1.0 / d;
        let ratio = d1 * inverse;
        let next_d = a - x - e * inverse;
        let next_d1 = -1.0 + e * ratio * inverse;
        let next_d2 = e * inverse * inverse * (d2 - 2.0 * d1 * ratio);
        d = if next_d == 0.0 { pivot_floor } else { next_d };
        if d <= 0.0 {
            return None;
        }
        d1 = next_d1;
        d2 = next_d2;
        // (log det)' = Σ d_i'/d_i = Σ 1/(x − λ_j) and −(log det)'' = Σ ((d_i'/d_i)² − d_i''/d_i).
        let q = d1 / d;
        g += q;
        h += q * q - d2 / d;
    }
    let count = diagonal.len() as f64;
    // g < 0 below λ₁; the root's sign is chosen so that the step is positive and the smaller.
    let root = ((count - 1.0) * (count * h - g * g)).max(0.0).sqrt();
    Some(x + count / (root - g))
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::Mat;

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
