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
//! turns every column operation into full-width vector arithmetic.

use faer::{MatRef, c64};

/// The bracket is settled at this fraction of the spectral scale (steps can be decided by tiny
/// eigenvalues).
const RELATIVE_WIDTH: f64 = 1e-12;

/// A Hermitian matrix split into real and imaginary parts (lower triangle, column-major) and
/// the vectors of its reduction.
#[derive(Debug, Default)]
pub(crate) struct SpectralWorkspace {
    re: Vec<f64>,
    im: Vec<f64>,
    u_re: Vec<f64>,
    u_im: Vec<f64>,
    p_re: Vec<f64>,
    p_im: Vec<f64>,
    diagonal: Vec<f64>,
    off_squared: Vec<f64>,
}

/// A lower bound on the smallest eigenvalue of the Hermitian `a` (its lower triangle is read),
/// tight to 1e-12 of the spectral range; `None` if `a` holds a NaN or an infinity.
pub(crate) fn hermitian_min_eigenvalue_bound(
    a: MatRef<'_, c64>,
    work: &mut SpectralWorkspace,
) -> Option<f64> {
    let n = a.nrows();
    if n == 0 {
        return Some(f64::INFINITY);
    }
    work.load(a);
    pulp::Arch::new().dispatch(SmallestEigenvalue(work))
}

/// The reduction and the eigenvalue iteration as one operation compiled for each instruction set.
struct SmallestEigenvalue<'a>(&'a mut SpectralWorkspace);

impl pulp::WithSimd for SmallestEigenvalue<'_> {
    type Output = Option<f64>;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, simd: S) -> Option<f64> {
        let work = self.0;
        work.tridiagonalise(simd);
        tridiagonal_min_eigenvalue_bound(&work.diagonal, &work.off_squared)
    }
}

impl SpectralWorkspace {
    /// Copies the lower triangle of `a` into the split parts.
    fn load(&mut self, a: MatRef<'_, c64>) {
        let n = a.nrows();
        // Every entry read later (the lower triangle) is written here: no clearing.
        for buffer in [&mut self.re, &mut self.im] {
            buffer.resize(n * n, 0.0);
        }
        for j in 0..n {
            self.re[j * n + j] = a[(j, j)].re;
            self.im[j * n + j] = 0.0;
            for i in j + 1..n {
                let value = a[(i, j)];
                self.re[j * n + i] = value.re;
                self.im[j * n + i] = value.im;
            }
        }
        for buffer in [&mut self.u_re, &mut self.u_im, &mut self.p_re, &mut self.p_im] {
            buffer.clear();
            buffer.resize(n, 0.0);
        }
        self.diagonal.clear();
        self.off_squared.clear();
    }

    /// Reduces the loaded matrix to a real tridiagonal one with the same eigenvalues, leaving its
    /// diagonal and squared off-diagonal in `diagonal` and `off_squared`.
    ///
    /// Step k takes the column x below the diagonal and the Hermitian reflector
    /// H = I − τ u uᴴ with u = x + e^{i arg x₀} ‖x‖ e₁, τ = 2 / uᴴu, which maps x to a multiple
    /// of e₁ of modulus ‖x‖ (so the off-diagonal's square is ‖x‖², and a diagonal phase makes it
    /// real). The trailing block A becomes H A H = A − u wᴴ − w uᴴ with p = τ A u and
    /// w = p − (τ/2)(uᴴp) u.
    #[inline(always)]
    fn tridiagonalise<S: pulp::Simd>(&mut self, simd: S) {
        let n = self.u_re.len();
        let Self { re, im, u_re, u_im, p_re, p_im, diagonal, off_squared } = self;
        for k in 0..n {
            diagonal.push(re[k * n + k]);
            if k + 1 == n {
                break;
            }
            let first = k + 1;
            let m = n - first;
            let column = k * n + first..k * n + n;
            let (x_re, x_im) = (&re[column.clone()], &im[column]);
            let alpha_squared = x_re[0] * x_re[0] + x_im[0] * x_im[0];
            let tail_squared: f64 =
                x_re[1..].iter().zip(&x_im[1..]).map(|(r, i)| r * r + i * i).sum();
            off_squared.push(alpha_squared + tail_squared);
            if tail_squared == 0.0 {
                continue; // x is already a multiple of e₁.
            }
            let norm = (alpha_squared + tail_squared).sqrt();
            let alpha_modulus = alpha_squared.sqrt();
            let (phase_re, phase_im) = if alpha_modulus > 0.0 {
                (x_re[0] / alpha_modulus, x_im[0] / alpha_modulus)
            } else {
                (1.0, 0.0)
            };
            let (u_re, u_im) = (&mut u_re[..m], &mut u_im[..m]);
            u_re.copy_from_slice(x_re);
            u_im.copy_from_slice(x_im);
            u_re[0] += phase_re * norm;
            u_im[0] += phase_im * norm;
            let tau = 1.0 / (norm * (norm + alpha_modulus)); // 2 / uᴴu
            // p = τ A u over the trailing block from its lower triangle: column j gives
            // p[i] += A_ij τu_j below the diagonal and p[j] += Σ_i conj(A_ij) τu_i.
            let (p_re, p_im) = (&mut p_re[..m], &mut p_im[..m]);
            p_re.fill(0.0);
            p_im.fill(0.0);
            for j in 0..m {
                let start = (first + j) * n + first + j;
                let (a_re, a_im) = (&re[start..start + m - j], &im[start..start + m - j]);
                let (uj_re, uj_im) = (tau * u_re[j], tau * u_im[j]);
                // The diagonal entry is real.
                p_re[j] += a_re[0] * uj_re;
                p_im[j] += a_re[0] * uj_im;
                let (dot_re, dot_im) = axpy_and_conjugate_dot(
                    simd,
                    (&a_re[1..], &a_im[1..]),
                    (uj_re, uj_im),
                    (&mut p_re[j + 1..], &mut p_im[j + 1..]),
                    (&u_re[j + 1..], &u_im[j + 1..]),
                );
                p_re[j] += tau * dot_re;
                p_im[j] += tau * dot_im;
            }
            // w = p − (τ/2) Re(uᴴp) u, in place of p.
            let u_dot_p: f64 = u_re
                .iter()
                .zip(u_im.iter())
                .zip(p_re.iter().zip(p_im.iter()))
                .fold(0.0, |total, ((ur, ui), (pr, pi))| total + ur * pr + ui * pi);
            let half = 0.5 * tau * u_dot_p;
            for i in 0..m {
                p_re[i] -= half * u_re[i];
                p_im[i] -= half * u_im[i];
            }
            // A ← A − u wᴴ − w uᴴ on the lower triangle.
            for j in 0..m {
                let start = (first + j) * n + first + j;
                let (a_re, a_im) = (&mut re[start..start + m - j], &mut im[start..start + m - j]);
                // Conjugates of w_j and u_j.
                let (cw_re, cw_im) = (p_re[j], -p_im[j]);
                let (cu_re, cu_im) = (u_re[j], -u_im[j]);
                subtract_rank_two(
                    simd,
                    (a_re, a_im),
                    (&u_re[j..], &u_im[j..]),
                    (cw_re, cw_im),
                    (&p_re[j..], &p_im[j..]),
                    (cu_re, cu_im),
                );
            }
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

/// Several Hermitian matrices of one size, interleaved so that one SIMD vector holds the same
/// entry of each (lane ℓ is matrix ℓ): the reduction of [`SpectralWorkspace`] then runs on all
/// of them at once with every operation a full vector operation, without the per-column
/// remainders and horizontal sums that dominate a single reduction at n ≈ 40.
#[derive(Debug, Default)]
pub(crate) struct BatchWorkspace {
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

/// [`hermitian_min_eigenvalue_bound`] of each of `matrices` (square, all of one size; lower
/// triangles read), reduced a SIMD vector's width at a time. The arithmetic of each matrix is
/// its own, whatever the others are: the bounds do not depend on how the matrices are batched.
pub(crate) fn hermitian_min_eigenvalue_bounds(
    matrices: &[MatRef<'_, c64>],
    work: &mut BatchWorkspace,
) -> Vec<Option<f64>> {
    if matrices.first().is_none_or(|m| m.nrows() == 0) {
        return vec![Some(f64::INFINITY); matrices.len()];
    }
    pulp::Arch::new().dispatch(BatchedSmallestEigenvalues { work, matrices })
}

struct BatchedSmallestEigenvalues<'a, 'm> {
    work: &'a mut BatchWorkspace,
    matrices: &'a [MatRef<'m, c64>],
}

impl pulp::WithSimd for BatchedSmallestEigenvalues<'_, '_> {
    type Output = Vec<Option<f64>>;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, simd: S) -> Vec<Option<f64>> {
        let lanes = S::F64_LANES;
        let mut bounds = Vec::with_capacity(self.matrices.len());
        for batch in self.matrices.chunks(lanes) {
            self.work.load(batch, lanes);
            self.work.tridiagonalise(simd);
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

impl BatchWorkspace {
    /// Interleaves the lower triangles of `batch` (at most `lanes` matrices of one size); lanes
    /// past the batch hold zero matrices, whose reduction is the identity.
    fn load(&mut self, batch: &[MatRef<'_, c64>], lanes: usize) {
        let n = batch[0].nrows();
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
                    let value = batch.get(lane).map_or(c64::new(0.0, 0.0), |a| a[(i, j)]);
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

    /// [`SpectralWorkspace::tridiagonalise`] lane by lane, in vector operations: the reflector of
    /// each lane is set up in scalars (a lane whose column is already a multiple of e₁ gets
    /// τ = 0, the identity), then p = τ A u, w = p − (τ/2)(uᴴp) u and A ← A − u wᴴ − w uᴴ run
    /// on whole vectors.
    #[inline(always)]
    fn tridiagonalise<S: pulp::Simd>(&mut self, simd: S) {
        let lanes = S::F64_LANES;
        let n = self.u_re.len() / lanes;
        let Self { re, im, u_re, u_im, p_re, p_im, tau, diagonal, off_squared, .. } = self;
        for k in 0..n {
            diagonal[k * lanes..(k + 1) * lanes]
                .copy_from_slice(&re[(k * n + k) * lanes..(k * n + k + 1) * lanes]);
            if k + 1 == n {
                break;
            }
            let first = k + 1;
            let m = n - first;
            let column = (k * n + first) * lanes..(k * n + n) * lanes;
            // The squared norm of each lane's column below the diagonal.
            let (x_re, x_im) = (&re[column.clone()], &im[column]);
            {
                let (xr, _) = S::as_simd_f64s(x_re);
                let (xi, _) = S::as_simd_f64s(x_im);
                let mut total = simd.splat_f64s(0.0);
                for (r, i) in xr.iter().zip(xi) {
                    total = simd.mul_add_e_f64s(*r, *r, simd.mul_add_e_f64s(*i, *i, total));
                }
                let (out, _) = S::as_mut_simd_f64s(&mut off_squared[k * lanes..(k + 1) * lanes]);
                out[0] = total;
            }
            u_re[..m * lanes].copy_from_slice(x_re);
            u_im[..m * lanes].copy_from_slice(x_im);
            for lane in 0..lanes {
                let (a_re, a_im) = (x_re[lane], x_im[lane]);
                let alpha_squared = a_re * a_re + a_im * a_im;
                let norm_squared = off_squared[k * lanes + lane];
                if norm_squared - alpha_squared <= 0.0 || !norm_squared.is_finite() {
                    // Already a multiple of e₁ (or not finite, caught by the iteration): H = I.
                    tau[lane] = if norm_squared.is_finite() { 0.0 } else { f64::NAN };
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
                tau[lane] = 1.0 / (norm * (norm + alpha_modulus));
            }
            let (tau_v, _) = S::as_simd_f64s(tau);
            let tau_v = tau_v[0];
            let (u_re_v, _) = S::as_simd_f64s(&u_re[..m * lanes]);
            let (u_im_v, _) = S::as_simd_f64s(&u_im[..m * lanes]);
            let (p_re_v, _) = S::as_mut_simd_f64s(&mut p_re[..m * lanes]);
            let (p_im_v, _) = S::as_mut_simd_f64s(&mut p_im[..m * lanes]);
            let zero = simd.splat_f64s(0.0);
            p_re_v.fill(zero);
            p_im_v.fill(zero);
            // p = τ A u from the lower triangle (as in the single reduction).
            {
                let (a_re_all, _) = S::as_simd_f64s(re);
                let (a_im_all, _) = S::as_simd_f64s(im);
                for j in 0..m {
                    let start = (first + j) * n + first + j;
                    let (a_re, a_im) =
                        (&a_re_all[start..start + m - j], &a_im_all[start..start + m - j]);
                    let uj_re = simd.mul_f64s(tau_v, u_re_v[j]);
                    let uj_im = simd.mul_f64s(tau_v, u_im_v[j]);
                    p_re_v[j] = simd.mul_add_e_f64s(a_re[0], uj_re, p_re_v[j]);
                    p_im_v[j] = simd.mul_add_e_f64s(a_re[0], uj_im, p_im_v[j]);
                    let neg_uj_im = simd.neg_f64s(uj_im);
                    // conj(a) v = (ar vr + ai vi) + i (ar vi − ai vr), in four sums that do not
                    // wait on each other (one chain of dependent fused multiply-adds would set
                    // the pace at its latency).
                    let mut dots = [zero; 4];
                    for i in 1..m - j {
                        let (ar, ai) = (a_re[i], a_im[i]);
                        let (vr, vi) = (u_re_v[j + i], u_im_v[j + i]);
                        p_re_v[j + i] = simd.mul_add_e_f64s(
                            ar,
                            uj_re,
                            simd.mul_add_e_f64s(ai, neg_uj_im, p_re_v[j + i]),
                        );
                        p_im_v[j + i] = simd.mul_add_e_f64s(
                            ar,
                            uj_im,
                            simd.mul_add_e_f64s(ai, uj_re, p_im_v[j + i]),
                        );
                        dots[0] = simd.mul_add_e_f64s(ar, vr, dots[0]);
                        dots[1] = simd.mul_add_e_f64s(ai, vi, dots[1]);
                        dots[2] = simd.mul_add_e_f64s(ar, vi, dots[2]);
                        dots[3] = simd.mul_add_e_f64s(ai, vr, dots[3]);
                    }
                    let dot_re = simd.add_f64s(dots[0], dots[1]);
                    let dot_im = simd.sub_f64s(dots[2], dots[3]);
                    p_re_v[j] = simd.mul_add_e_f64s(tau_v, dot_re, p_re_v[j]);
                    p_im_v[j] = simd.mul_add_e_f64s(tau_v, dot_im, p_im_v[j]);
                }
            }
            // w = p − (τ/2) Re(uᴴp) u, in place of p.
            let (mut real_part, mut imaginary_part) = (zero, zero);
            for i in 0..m {
                real_part = simd.mul_add_e_f64s(u_re_v[i], p_re_v[i], real_part);
                imaginary_part = simd.mul_add_e_f64s(u_im_v[i], p_im_v[i], imaginary_part);
            }
            let u_dot_p = simd.add_f64s(real_part, imaginary_part);
            let neg_half = simd.mul_f64s(simd.splat_f64s(-0.5), simd.mul_f64s(tau_v, u_dot_p));
            for i in 0..m {
                p_re_v[i] = simd.mul_add_e_f64s(neg_half, u_re_v[i], p_re_v[i]);
                p_im_v[i] = simd.mul_add_e_f64s(neg_half, u_im_v[i], p_im_v[i]);
            }
            // A ← A − u wᴴ − w uᴴ on the lower triangle.
            let (a_re_all, _) = S::as_mut_simd_f64s(re);
            let (a_im_all, _) = S::as_mut_simd_f64s(im);
            for j in 0..m {
                let start = (first + j) * n + first + j;
                let (a_re, a_im) =
                    (&mut a_re_all[start..start + m - j], &mut a_im_all[start..start + m - j]);
                // conj(w_j) and conj(u_j), with negated parts.
                let (ncw_re, cw_im) = (simd.neg_f64s(p_re_v[j]), simd.neg_f64s(p_im_v[j]));
                let (ncu_re, cu_im) = (simd.neg_f64s(u_re_v[j]), simd.neg_f64s(u_im_v[j]));
                let (ncw_im, ncu_im) = (simd.neg_f64s(cw_im), simd.neg_f64s(cu_im));
                for i in 0..m - j {
                    let (ur, ui, wr, wi) =
                        (u_re_v[j + i], u_im_v[j + i], p_re_v[j + i], p_im_v[j + i]);
                    let fma = |a, b, c| simd.mul_add_e_f64s(a, b, c);
                    a_re[i] =
                        fma(ur, ncw_re, fma(ui, cw_im, fma(wr, ncu_re, fma(wi, cu_im, a_re[i]))));
                    a_im[i] =
                        fma(ur, ncw_im, fma(ui, ncw_re, fma(wr, ncu_im, fma(wi, ncu_re, a_im[i]))));
                }
            }
        }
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
    #[test]
    fn batched_bounds_match_single_ones_and_do_not_depend_on_the_batch() {
        let mut single = SpectralWorkspace::default();
        let mut batch = BatchWorkspace::default();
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
