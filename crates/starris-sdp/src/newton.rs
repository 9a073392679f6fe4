//! The HKM search direction: the Schur complement, its factor and the Newton system's solution.

use faer::{Mat, MatRef, Par};

use crate::block_diagonal::{BlockDiagonal, vector_norm};
use crate::dense::{Pool, cholesky_real, cholesky_solve_real};
use crate::factors::Factors;
use crate::operators::{Compiled, LowRankProducts};

/// A search direction (ΔX, Δy, ΔZ).
pub(crate) struct Direction {
    pub(crate) dx: BlockDiagonal,
    pub(crate) dz: BlockDiagonal,
    pub(crate) dy: Vec<f64>,
}

/// The Newton system of one iterate, factored once and solved for several right-hand sides.
pub(crate) struct Newton<'a> {
    data: &'a Compiled,
    x: &'a BlockDiagonal,
    factors: &'a Factors,
    r_p: &'a [f64],
    r_d: &'a BlockDiagonal,
    low_rank: LowRankProducts,
    schur_factor: Mat<f64>,
    par: Par,
}

impl<'a> Newton<'a> {
    /// The system at X (with its `factors`) for the residuals `r_p`, `r_d`: the Schur complement
    /// M_ij = Re Tr(A_i X A_j Z⁻¹) and its Cholesky factor, or `None` if M is not positive
    /// definite even with regularisation.
    pub(crate) fn new(
        data: &'a Compiled,
        x: &'a BlockDiagonal,
        factors: &'a Factors,
        (r_p, r_d): (&'a [f64], &'a BlockDiagonal),
        par: Par,
    ) -> Option<Self> {
        let low_rank = data.low_rank_products(x, &factors.z_inv, par);
        let schur = data.schur(x, &factors.z_inv, &low_rank, par);
        let schur_factor = factor_schur(schur.as_ref(), par)?;
        Some(Newton { data, x, factors, r_p, r_d, low_rank, schur_factor, par })
    }

    /// R_d = C − Z − 𝒜*(y), the dual residual the system was built for.
    pub(crate) fn dual_residual(&self) -> &BlockDiagonal {
        self.r_d
    }

    /// The HKM direction for K = σμ Z⁻¹ − X − (X R_d + second-order term) Z⁻¹:
    /// M Δy = r_p − 𝒜(K), ΔZ = R_d − 𝒜*(Δy), ΔX = H(K + X 𝒜*(Δy) Z⁻¹).
    pub(crate) fn direction(&self, k: BlockDiagonal, pool: &mut Pool) -> Direction {
        let (data, par) = (self.data, self.par);
        let ak = data.apply(&k);
        let rhs: Vec<f64> = self.r_p.iter().zip(&ak).map(|(r, a)| r - a).collect();
        let mut dy = cholesky_solve_real(self.schur_factor.as_ref(), &rhs, par);
        let adjoint = data.adjoint(&dy, pool);
        let mut dz = BlockDiagonal::combination(pool, &[(1.0, self.r_d), (-1.0, &adjoint)]);
        pool.recycle(adjoint);
        let z_inv = &self.factors.z_inv;
        let mut dx = k;
        let correction = data.x_adjoint_z_inv(self.x, z_inv, &self.low_rank, &dy, pool, par);
        dx.add_scaled(1.0, &correction);
        pool.recycle(correction);
        // Iterative refinement against the operator itself: ΔX depends on Δy through
        // X 𝒜*(Δy) Z⁻¹, so a residual r = r_p − 𝒜(ΔX) is removed by δ = M⁻¹ r. An
        // ill-conditioned M (dense constraints next to sparse ones) otherwise lets the primal
        // residual grow.
        let r_p_norm = vector_norm(self.r_p);
        let b_norm = vector_norm(&data.rhs);
        let mut previous_norm = f64::INFINITY;
        for _ in 0..REFINEMENTS {
            let adx = data.apply(&dx);
            let residual: Vec<f64> = self.r_p.iter().zip(&adx).map(|(r, a)| r - a).collect();
            let residual_norm = vector_norm(&residual);
            let converged = residual_norm <= REFINED * r_p_norm
                || residual_norm <= f64::EPSILON * (1.0 + b_norm);
            // Stop when refinement no longer halves the residual (the factor is too poor, or
            // the residual is NaN).
            let halved = residual_norm < 0.5 * previous_norm;
            if converged || !halved {
                break;
            }
            previous_norm = residual_norm;
            let delta = cholesky_solve_real(self.schur_factor.as_ref(), &residual, par);
            for (d, e) in dy.iter_mut().zip(&delta) {
                *d += e;
            }
            let adjoint = data.adjoint(&delta, pool);
            dz.add_scaled(-1.0, &adjoint);
            pool.recycle(adjoint);
            let correction = data.x_adjoint_z_inv(self.x, z_inv, &self.low_rank, &delta, pool, par);
            dx.add_scaled(1.0, &correction);
            pool.recycle(correction);
        }
        dx.make_hermitian();
        Direction { dx, dz, dy }
    }
}

/// Refinement steps of the Newton system per direction, at most.
const REFINEMENTS: usize = 6;

/// Refinement stops once ‖r_p − 𝒜(ΔX)‖ ≤ REFINED ‖r_p‖: enough for the primal residual to fall
/// with the step.
const REFINED: f64 = 1e-3;

/// Cholesky of the Schur complement, with growing diagonal regularisation if it fails.
fn factor_schur(schur: MatRef<'_, f64>, par: Par) -> Option<Mat<f64>> {
    if let Some(l) = cholesky_real(schur, par) {
        return Some(l);
    }
    let m = schur.nrows();
    let diagonal_max =
        (0..m).map(|i| schur[(i, i)].abs()).fold(0.0, f64::max).max(f64::MIN_POSITIVE);
    for exponent in [-14, -12, -10] {
        let delta = diagonal_max * 10f64.powi(exponent);
        let regularised =
            Mat::from_fn(m, m, |i, j| schur[(i, j)] + if i == j { delta } else { 0.0 });
        if let Some(l) = cholesky_real(regularised.as_ref(), par) {
            return Some(l);
        }
    }
    None
}
