//! The Householder reduction of small Hermitian matrices to real symmetric tridiagonal form, on
//! split real and imaginary parts, lower triangle only, with explicit SIMD (pulp's `Simd` trait):
//! along one matrix's columns ([`Columns`]) or across several interleaved matrices, one per lane
//! ([`Interleaved`]). The reduction is written once ([`SpectralWorkspace::tridiagonalise`]); a
//! [`Layout`] says how its column operations meet the vectors.

use faer::{MatRef, c64};

use crate::dense::Scalar;

/// Hermitian matrices of one size split into real and imaginary parts (lower triangles,
/// column-major), `lanes` of them interleaved (entry (i, j) of every matrix at (j n + i) · lanes,
/// one matrix when `lanes` is 1), and the vectors of their reduction.
#[derive(Debug, Default)]
pub(crate) struct SpectralWorkspace {
    /// Whether the loaded matrices are real: their imaginary parts are zero and stay zero, so
    /// the reduction skips them (the same numbers as the complex reduction, a quarter of its
    /// multiply–adds).
    pub(crate) real: bool,
    pub(crate) re: Vec<f64>,
    pub(crate) im: Vec<f64>,
    pub(crate) u_re: Vec<f64>,
    pub(crate) u_im: Vec<f64>,
    pub(crate) p_re: Vec<f64>,
    pub(crate) p_im: Vec<f64>,
    /// Per step, τ of each lane.
    pub(crate) tau: Vec<f64>,
    /// Diagonal and squared off-diagonal of the tridiagonal matrices, interleaved.
    pub(crate) diagonal: Vec<f64>,
    pub(crate) off_squared: Vec<f64>,
    /// One lane's diagonal and squared off-diagonal, for the eigenvalue iteration.
    pub(crate) lane_diagonal: Vec<f64>,
    pub(crate) lane_off_squared: Vec<f64>,
}

impl SpectralWorkspace {
    /// Interleaves the lower triangles of `batch` (at most `lanes` matrices of one size); lanes
    /// past the batch hold zero matrices, whose reduction is the identity.
    pub(crate) fn load<T: Scalar>(&mut self, batch: &[MatRef<'_, T>], lanes: usize) {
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
    pub(crate) fn tridiagonalise<L: Layout>(&mut self, layout: L) {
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
pub(crate) trait Layout: Copy {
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
pub(crate) struct Columns<S>(pub(crate) S);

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
pub(crate) struct Interleaved<S>(pub(crate) S);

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
