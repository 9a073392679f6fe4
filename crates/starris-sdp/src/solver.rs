//! The primal-dual path-following method: HKM direction, Mehrotra predictor–corrector.

use std::time::{Duration, Instant};

use faer::{Mat, MatRef, Par, c64};
use serde::Serialize;

use crate::dense::{
    cholesky, congruence_by_inverse, frobenius, hermitian_eigenvalues, hermitian_part_in_place,
    inverse_from_cholesky, mul_into,
};
use crate::error::SdpError;
use crate::operators::{BlockDiagonal, Compiled, Dense, dot_all};
use crate::problem::{BlockKind, Problem};

/// Solver settings. Check them with [`Settings::validate`]; the solver takes only the result.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Settings {
    /// Relative duality gap |⟨C,X⟩ − bᵀy| / (1 + |⟨C,X⟩| + |bᵀy|) for optimality.
    pub tolerance_gap: f64,
    /// Relative primal and dual residuals ‖b − 𝒜X‖/(1+‖b‖), ‖C − Z − 𝒜*y‖/(1+‖C‖) for optimality.
    pub tolerance_feasibility: f64,
    /// Certificate residual below which infeasibility is declared (see [`Status`]).
    pub tolerance_infeasibility: f64,
    /// Accuracy accepted as [`Status::NearOptimal`] when the method cannot reach the tolerances.
    pub tolerance_near: f64,
    /// Iteration cap.
    pub max_iterations: usize,
    /// Fraction of the distance to the cone boundary taken per step, in (0, 1).
    pub step_fraction: f64,
    /// Threads for the dense kernels (1 = sequential; only large blocks profit).
    pub threads: usize,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            tolerance_gap: 1e-8,
            tolerance_feasibility: 1e-8,
            tolerance_infeasibility: 1e-8,
            tolerance_near: 1e-5,
            max_iterations: 100,
            step_fraction: 0.95,
            threads: 1,
        }
    }
}

impl Settings {
    /// Checks every field.
    pub fn validate(self) -> Result<Solver, SdpError> {
        let tolerance = |field: &'static str, value: f64| {
            if value.is_finite() && value > 0.0 && value < 1.0 {
                Ok(())
            } else {
                Err(SdpError::InvalidSetting { field, value, expected: "a number in (0, 1)" })
            }
        };
        tolerance("tolerance_gap", self.tolerance_gap)?;
        tolerance("tolerance_feasibility", self.tolerance_feasibility)?;
        tolerance("tolerance_infeasibility", self.tolerance_infeasibility)?;
        tolerance("tolerance_near", self.tolerance_near)?;
        tolerance("step_fraction", self.step_fraction)?;
        if self.max_iterations == 0 {
            return Err(SdpError::InvalidSetting {
                field: "max_iterations",
                value: 0.0,
                expected: "at least 1",
            });
        }
        if self.threads == 0 {
            return Err(SdpError::InvalidSetting {
                field: "threads",
                value: 0.0,
                expected: "at least 1",
            });
        }
        Ok(Solver { settings: self })
    }
}

/// The accuracy an iterate reached.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Accuracy {
    /// Relative duality gap.
    pub relative_gap: f64,
    /// Relative primal residual.
    pub primal_infeasibility: f64,
    /// Relative dual residual.
    pub dual_infeasibility: f64,
}

/// Why the method stopped short of its tolerances.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Trouble {
    /// The iteration cap was reached.
    IterationLimit,
    /// The Schur complement lost positive definiteness even with regularisation.
    SchurNotPositiveDefinite,
    /// An iterate left the interior of the cone numerically (Cholesky failed).
    IterateNotPositiveDefinite,
    /// Both step lengths fell below 1e-10.
    StepTooSmall,
    /// Near a solution (merit ≤ 1e-3), the best max(gap, residuals) of the last fifteen
    /// iterates is not 10% below the best before them.
    Stalled,
    /// A NaN or infinity appeared.
    NotFinite,
}

/// How a solve ended. Infeasible, limited and troubled solves are statuses, not errors.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum Status {
    /// Gap and residuals within their tolerances.
    Optimal,
    /// Stopped for `stopped`, with gap and residuals within `tolerance_near`.
    NearOptimal {
        /// The accuracy reached.
        reached: Accuracy,
        /// Why it stopped.
        stopped: Trouble,
    },
    /// The primal is infeasible: y/bᵀy certifies it (bᵀy = 1, −𝒜*y ⪰ −residual·I in norm).
    PrimalInfeasible {
        /// ‖𝒜*(y) + Z‖_F / bᵀy, the certificate's residual.
        certificate_residual: f64,
    },
    /// The dual is infeasible (the primal unbounded if feasible): X/(−⟨C,X⟩) certifies it.
    DualInfeasible {
        /// ‖𝒜(X)‖ / (−⟨C,X⟩), the certificate's residual.
        certificate_residual: f64,
    },
    /// The iteration cap was reached without near-optimality.
    IterationLimit {
        /// The accuracy reached.
        reached: Accuracy,
    },
    /// Numerical trouble without near-optimality.
    NumericalFailure {
        /// The accuracy reached.
        reached: Accuracy,
        /// What went wrong.
        trouble: Trouble,
    },
}

impl Status {
    /// Whether the solution can be used as an optimum (optimal or near-optimal).
    pub fn is_solved(&self) -> bool {
        matches!(self, Status::Optimal | Status::NearOptimal { .. })
    }
}

/// One iterate of the trace.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Iteration {
    /// Iteration number (0 is the starting point).
    pub iteration: usize,
    /// ⟨C, X⟩.
    pub primal_objective: f64,
    /// bᵀy.
    pub dual_objective: f64,
    /// Accuracy of this iterate.
    pub accuracy: Accuracy,
    /// ⟨X, Z⟩ / ν.
    pub mu: f64,
    /// Centring parameter σ of the step taken from this iterate (0 if none).
    pub sigma: f64,
    /// Primal step length taken from this iterate (0 if none).
    pub step_primal: f64,
    /// Dual step length taken from this iterate (0 if none).
    pub step_dual: f64,
}

/// One block of a primal or dual matrix.
#[derive(Debug, Clone, PartialEq)]
pub enum BlockValue {
    /// A Hermitian (or real symmetric, with zero imaginary parts) block.
    Matrix(Mat<c64>),
    /// A diagonal block.
    Diagonal(Vec<f64>),
}

/// The result of a solve: status, iterates, objectives, accuracy and trace.
#[derive(Debug, Clone)]
pub struct Solution {
    /// How it ended.
    pub status: Status,
    /// The primal X, by block.
    pub x: Vec<BlockValue>,
    /// The dual multipliers y.
    pub y: Vec<f64>,
    /// The dual slack Z, by block.
    pub z: Vec<BlockValue>,
    /// ⟨C, X⟩.
    pub primal_objective: f64,
    /// bᵀy.
    pub dual_objective: f64,
    /// The accuracy of the returned iterate.
    pub accuracy: Accuracy,
    /// Iterations taken.
    pub iterations: usize,
    /// One entry per iterate.
    pub trace: Vec<Iteration>,
    /// Wall time of the solve.
    pub solve_time: Duration,
}

/// The interior-point solver with validated settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Solver {
    settings: Settings,
}

struct Factors {
    /// Cholesky factors of X and Z for full blocks (None for diagonal blocks).
    lx: Vec<Option<Mat<c64>>>,
    lz: Vec<Option<Mat<c64>>>,
    z_inv: BlockDiagonal,
}

impl Solver {
    /// The settings in use.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// Solves `problem`. Never panics on a validated problem; trouble is a [`Status`].
    pub fn solve(&self, problem: &Problem) -> Solution {
        let started = Instant::now();
        let s = &self.settings;
        let par = if s.threads > 1 { Par::rayon(s.threads) } else { Par::Seq };
        let data = Compiled::new(problem);
        let nu = problem.barrier_degree() as f64;
        let kinds: Vec<BlockKind> = data.blocks.iter().map(|b| b.kind).collect();
        let (mut x, mut z) = starting_point(&data);
        let mut y = vec![0.0; data.constraints()];
        let b_norm = data.rhs.iter().map(|v| v * v).sum::<f64>().sqrt();
        let objective: BlockDiagonal = data.blocks.iter().map(|b| b.objective.clone()).collect();
        let c_norm = norm_all(&objective);
        let mut trace: Vec<Iteration> = Vec::new();
        // The best iterate by max(gap, residuals), returned when the method stops short.
        let mut best: Option<(f64, usize, BlockDiagonal, Vec<f64>, BlockDiagonal)> = None;

        let status = loop {
            let iteration = trace.len();
            let primal_objective = data.objective_value(&x);
            let dual_objective: f64 = data.rhs.iter().zip(&y).map(|(b, y)| b * y).sum();
            let ax = data.apply(&x);
            let r_p: Vec<f64> = data.rhs.iter().zip(&ax).map(|(b, a)| b - a).collect();
            let aty = data.adjoint(&y);
            let r_d = combine(&[(1.0, &objective), (-1.0, &z), (-1.0, &aty)]);
            let accuracy = Accuracy {
                relative_gap: (primal_objective - dual_objective).abs()
                    / (1.0 + primal_objective.abs() + dual_objective.abs()),
                primal_infeasibility: norm(&r_p) / (1.0 + b_norm),
                dual_infeasibility: norm_all(&r_d) / (1.0 + c_norm),
            };
            let mu = dot_all(&x, &z) / nu;
            trace.push(Iteration {
                iteration,
                primal_objective,
                dual_objective,
                accuracy,
                mu,
                sigma: 0.0,
                step_primal: 0.0,
                step_dual: 0.0,
            });
            let merit = accuracy
                .relative_gap
                .max(accuracy.primal_infeasibility)
                .max(accuracy.dual_infeasibility);
            if merit.is_finite() && best.as_ref().is_none_or(|b| merit < b.0) {
                best = Some((merit, iteration, x.clone(), y.clone(), z.clone()));
            }
            let best_accuracy = best.as_ref().map_or(accuracy, |b| trace[b.1].accuracy);
            let stop = |trouble: Trouble| stopped(best_accuracy, trouble, s.tolerance_near);
            let stalled = iteration > STALL_WINDOW && {
                let merit_of = |i: &Iteration| {
                    i.accuracy
                        .relative_gap
                        .max(i.accuracy.primal_infeasibility)
                        .max(i.accuracy.dual_infeasibility)
                };
                let split = iteration - STALL_WINDOW;
                let before = trace[..split].iter().map(merit_of).fold(f64::INFINITY, f64::min);
                let recent = trace[split..].iter().map(merit_of).fold(f64::INFINITY, f64::min);
                before <= STALL_MERIT && recent > 0.9 * before
            };
            if ![primal_objective, dual_objective, mu].iter().all(|v| v.is_finite()) {
                break stop(Trouble::NotFinite);
            }
            if accuracy.relative_gap <= s.tolerance_gap
                && accuracy.primal_infeasibility <= s.tolerance_feasibility
                && accuracy.dual_infeasibility <= s.tolerance_feasibility
            {
                break Status::Optimal;
            }
            // Certificates (only while the other side is not already feasible).
            if dual_objective > 0.0 && accuracy.primal_infeasibility > s.tolerance_feasibility {
                let residual = norm_all(&combine(&[(1.0, &aty), (1.0, &z)])) / dual_objective;
                if residual <= s.tolerance_infeasibility {
                    break Status::PrimalInfeasible { certificate_residual: residual };
                }
            }
            if primal_objective < 0.0 && accuracy.dual_infeasibility > s.tolerance_feasibility {
                let residual = norm(&ax) / -primal_objective;
                if residual <= s.tolerance_infeasibility {
                    break Status::DualInfeasible { certificate_residual: residual };
                }
            }
            if iteration >= s.max_iterations {
                break stop(Trouble::IterationLimit);
            }
            if stalled {
                break stop(Trouble::Stalled);
            }
            let Some(factors) = factorise(&x, &z, par) else {
                break stop(Trouble::IterateNotPositiveDefinite);
            };
            let schur = data.schur(&x, &factors.z_inv, par);
            let Some(schur_factor) = factor_schur(schur.as_ref(), par) else {
                break stop(Trouble::SchurNotPositiveDefinite);
            };

            // Predictor (σ = 0), then corrector with Mehrotra's σ and second-order term.
            let predictor =
                direction(&data, &schur_factor, &x, &factors, &r_p, &r_d, 0.0, None, par);
            let (alpha_p, alpha_d) = match (
                max_step(&x, &factors.lx, &predictor.0, par),
                max_step(&z, &factors.lz, &predictor.1, par),
            ) {
                (Some(p), Some(d)) => (p.min(1.0), d.min(1.0)),
                _ => break stop(Trouble::NotFinite),
            };
            let x_aff = combine(&[(1.0, &x), (alpha_p, &predictor.0)]);
            let z_aff = combine(&[(1.0, &z), (alpha_d, &predictor.1)]);
            let mu_aff = dot_all(&x_aff, &z_aff) / nu;
            let sigma = (mu_aff / mu).clamp(0.0, 1.0).powi(3);
            let corrector = direction(
                &data,
                &schur_factor,
                &x,
                &factors,
                &r_p,
                &r_d,
                sigma * mu,
                Some((&predictor.0, &predictor.1)),
                par,
            );
            let (step_p, step_d) = match (
                max_step(&x, &factors.lx, &corrector.0, par),
                max_step(&z, &factors.lz, &corrector.1, par),
            ) {
                (Some(p), Some(d)) => {
                    ((s.step_fraction * p).min(1.0), (s.step_fraction * d).min(1.0))
                }
                _ => break stop(Trouble::NotFinite),
            };
            // Equal primal and dual steps keep infeasibility and μ shrinking together; with
            // separate steps μ outran the primal residual on SDPLIB's control2 and stalled.
            let step_p = step_p.min(step_d);
            let step_d = step_p;
            if step_p < 1e-10 && step_d < 1e-10 {
                break stop(Trouble::StepTooSmall);
            }
            // Take the steps; if rounding put an iterate outside the cone (its Cholesky fails),
            // halve that step, a few times at most.
            let Some((new_x, taken_p)) = backtrack(&x, &corrector.0, step_p, &kinds, par) else {
                break stop(Trouble::IterateNotPositiveDefinite);
            };
            let Some((new_z, taken_d)) = backtrack(&z, &corrector.1, step_d, &kinds, par) else {
                break stop(Trouble::IterateNotPositiveDefinite);
            };
            let last = trace.last_mut().expect("pushed above");
            last.sigma = sigma;
            last.step_primal = taken_p;
            last.step_dual = taken_d;
            x = new_x;
            z = new_z;
            for (yi, dyi) in y.iter_mut().zip(&corrector.2) {
                *yi += taken_d * dyi;
            }
        };

        // An optimal or infeasible stop returns its own iterate; any other the best one seen.
        let returned = match (status, best) {
            (
                Status::Optimal | Status::PrimalInfeasible { .. } | Status::DualInfeasible { .. },
                _,
            )
            | (_, None) => trace.len() - 1,
            (_, Some((_, index, bx, by, bz))) => {
                (x, y, z) = (bx, by, bz);
                index
            }
        };
        let last = trace[returned];
        Solution {
            status,
            x: x.into_iter().map(into_value).collect(),
            y,
            z: z.into_iter().map(into_value).collect(),
            primal_objective: last.primal_objective,
            dual_objective: last.dual_objective,
            accuracy: last.accuracy,
            iterations: trace.len() - 1,
            trace,
            solve_time: started.elapsed(),
        }
    }
}

fn stopped(reached: Accuracy, trouble: Trouble, near: f64) -> Status {
    let is_near = reached.relative_gap <= near
        && reached.primal_infeasibility <= near
        && reached.dual_infeasibility <= near;
    match (is_near, trouble) {
        (true, _) => Status::NearOptimal { reached, stopped: trouble },
        (false, Trouble::IterationLimit) => Status::IterationLimit { reached },
        (false, trouble) => Status::NumericalFailure { reached, trouble },
    }
}

fn into_value(block: Dense) -> BlockValue {
    match block {
        Dense::Full(m) => BlockValue::Matrix(m),
        Dense::Diagonal(d) => BlockValue::Diagonal(d),
    }
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

fn norm_all(a: &BlockDiagonal) -> f64 {
    dot_all(a, a).sqrt()
}

/// Σ_k c_k · A_k blockwise.
fn combine(terms: &[(f64, &BlockDiagonal)]) -> BlockDiagonal {
    let mut out = terms[0].1.clone();
    for block in out.iter_mut() {
        scale(block, terms[0].0);
    }
    for &(c, other) in &terms[1..] {
        for (dst, src) in out.iter_mut().zip(other) {
            match (dst, src) {
                (Dense::Full(d), Dense::Full(s)) => {
                    for j in 0..d.ncols() {
                        for i in 0..d.nrows() {
                            d[(i, j)] += s[(i, j)] * c;
                        }
                    }
                }
                (Dense::Diagonal(d), Dense::Diagonal(s)) => {
                    for (a, b) in d.iter_mut().zip(s) {
                        *a += c * b;
                    }
                }
                _ => unreachable!("blocks of one structure"),
            }
        }
    }
    out
}

fn scale(block: &mut Dense, c: f64) {
    match block {
        Dense::Full(m) => {
            for j in 0..m.ncols() {
                for i in 0..m.nrows() {
                    m[(i, j)] *= c;
                }
            }
        }
        Dense::Diagonal(d) => d.iter_mut().for_each(|v| *v *= c),
    }
}

/// Keeps iterates Hermitian, and real in real blocks.
fn project(blocks: &mut BlockDiagonal, kinds: &[BlockKind]) {
    for (block, kind) in blocks.iter_mut().zip(kinds) {
        if let Dense::Full(m) = block {
            hermitian_part_in_place(m);
            if *kind == BlockKind::Symmetric {
                for j in 0..m.ncols() {
                    for i in 0..m.nrows() {
                        m[(i, j)].im = 0.0;
                    }
                }
            }
        }
    }
}

/// The SDPT3-style starting point X = ξ I, Z = η I per block, scaled by the data's norms.
fn starting_point(data: &Compiled) -> (BlockDiagonal, BlockDiagonal) {
    let mut x = Vec::new();
    let mut z = Vec::new();
    for block in &data.blocks {
        let n = block.size as f64;
        let mut ratio: f64 = 0.0;
        let mut a_max: f64 = 0.0;
        for part in &block.parts {
            let a_norm = match block.kind {
                BlockKind::Diagonal => {
                    part.full_entries.iter().map(|e| e.2.norm_sqr()).sum::<f64>().sqrt()
                }
                _ => frobenius(data.dense_part(block, part).as_ref()),
            };
            ratio = ratio.max((1.0 + data.rhs[part.constraint].abs()) / (1.0 + a_norm));
            a_max = a_max.max(a_norm);
        }
        let c_norm = crate::operators::dot(&block.objective, &block.objective).sqrt();
        let xi = 10f64.max(n.sqrt()).max(n * ratio);
        let eta = 10f64.max(n.sqrt()).max(1.0 + a_max).max(1.0 + c_norm);
        match block.kind {
            BlockKind::Diagonal => {
                x.push(Dense::Diagonal(vec![xi; block.size]));
                z.push(Dense::Diagonal(vec![eta; block.size]));
            }
            _ => {
                let identity = |v: f64| {
                    Mat::from_fn(block.size, block.size, |i, j| {
                        c64::new(if i == j { v } else { 0.0 }, 0.0)
                    })
                };
                x.push(Dense::Full(identity(xi)));
                z.push(Dense::Full(identity(eta)));
            }
        }
    }
    (x, z)
}

/// V + αΔV for the largest α ∈ {step, step/2, …} (five tries) whose blocks pass Cholesky.
fn backtrack(
    v: &BlockDiagonal,
    dv: &BlockDiagonal,
    step: f64,
    kinds: &[BlockKind],
    par: Par,
) -> Option<(BlockDiagonal, f64)> {
    let mut alpha = step;
    for _ in 0..5 {
        let mut candidate = combine(&[(1.0, v), (alpha, dv)]);
        project(&mut candidate, kinds);
        let inside = candidate.iter().all(|block| match block {
            Dense::Full(m) => cholesky(m.as_ref(), par).is_some(),
            Dense::Diagonal(d) => d.iter().all(|x| *x > 0.0 && x.is_finite()),
        });
        if inside {
            return Some((candidate, alpha));
        }
        alpha *= 0.5;
    }
    None
}

fn factorise(x: &BlockDiagonal, z: &BlockDiagonal, par: Par) -> Option<Factors> {
    let mut factors = Factors { lx: Vec::new(), lz: Vec::new(), z_inv: Vec::new() };
    for (xb, zb) in x.iter().zip(z) {
        match (xb, zb) {
            (Dense::Full(xm), Dense::Full(zm)) => {
                let lx = cholesky(xm.as_ref(), par)?;
                let lz = cholesky(zm.as_ref(), par)?;
                factors.z_inv.push(Dense::Full(inverse_from_cholesky(lz.as_ref(), par)));
                factors.lx.push(Some(lx));
                factors.lz.push(Some(lz));
            }
            (Dense::Diagonal(xd), Dense::Diagonal(zd)) => {
                if xd.iter().chain(zd).any(|v| !(*v > 0.0 && v.is_finite())) {
                    return None;
                }
                factors.z_inv.push(Dense::Diagonal(zd.iter().map(|v| 1.0 / v).collect()));
                factors.lx.push(None);
                factors.lz.push(None);
            }
            _ => unreachable!("blocks of one structure"),
        }
    }
    Some(factors)
}

/// Cholesky of the Schur complement, with growing diagonal regularisation if it fails.
fn factor_schur(schur: MatRef<'_, f64>, par: Par) -> Option<Mat<c64>> {
    let m = schur.nrows();
    let complex = Mat::from_fn(m, m, |i, j| c64::new(schur[(i, j)], 0.0));
    if let Some(l) = cholesky(complex.as_ref(), par) {
        return Some(l);
    }
    let diagonal_max =
        (0..m).map(|i| schur[(i, i)].abs()).fold(0.0, f64::max).max(f64::MIN_POSITIVE);
    for exponent in [-14, -12, -10] {
        let delta = diagonal_max * 10f64.powi(exponent);
        let regularised = Mat::from_fn(m, m, |i, j| {
            c64::new(schur[(i, j)] + if i == j { delta } else { 0.0 }, 0.0)
        });
        if let Some(l) = cholesky(regularised.as_ref(), par) {
            return Some(l);
        }
    }
    None
}

fn solve_schur(l: &Mat<c64>, rhs: &[f64], par: Par) -> Vec<f64> {
    let mut v = Mat::from_fn(rhs.len(), 1, |i, _| c64::new(rhs[i], 0.0));
    crate::dense::solve_lower_in_place(l.as_ref(), &mut v, par);
    let mut w = v.to_owned();
    faer::linalg::triangular_solve::solve_upper_triangular_in_place(l.adjoint(), w.as_mut(), par);
    (0..rhs.len()).map(|i| w[(i, 0)].re).collect()
}

/// The HKM direction for the target `sigma_mu`, with the Mehrotra second-order term of a
/// predictor (ΔX_a, ΔZ_a) when given. Returns (ΔX, ΔZ, Δy).
#[allow(clippy::too_many_arguments)]
fn direction(
    data: &Compiled,
    schur_factor: &Mat<c64>,
    x: &BlockDiagonal,
    factors: &Factors,
    r_p: &[f64],
    r_d: &BlockDiagonal,
    sigma_mu: f64,
    second_order: Option<(&BlockDiagonal, &BlockDiagonal)>,
    par: Par,
) -> (BlockDiagonal, BlockDiagonal, Vec<f64>) {
    // K = σμ Z⁻¹ − X − (X R_d + ΔX_a ΔZ_a) Z⁻¹; then M Δy = r_p − 𝒜(K).
    let k = hkm_rhs(x, r_d, factors, sigma_mu, second_order, par);
    let ak = data.apply(&k);
    let rhs: Vec<f64> = r_p.iter().zip(&ak).map(|(r, a)| r - a).collect();
    let mut dy = solve_schur(schur_factor, &rhs, par);
    let mut dz = combine(&[(1.0, r_d), (-1.0, &data.adjoint(&dy))]);
    let mut dx = hkm_rhs(x, &dz, factors, sigma_mu, second_order, par);
    // Iterative refinement against the operator itself: ΔX depends on Δy through
    // X 𝒜*(Δy) Z⁻¹, so a residual r = r_p − 𝒜(ΔX) is removed by δ = M⁻¹ r. An ill-conditioned
    // M (dense constraints next to sparse ones) otherwise lets the primal residual grow.
    let r_p_norm = norm(r_p);
    for _ in 0..REFINEMENTS {
        let adx = data.apply(&dx);
        let residual: Vec<f64> = r_p.iter().zip(&adx).map(|(r, a)| r - a).collect();
        let residual_norm = norm(&residual);
        if !(residual_norm > 1e-3 * r_p_norm
            && residual_norm > f64::EPSILON * (1.0 + norm(&data.rhs)))
        {
            break;
        }
        let delta = solve_schur(schur_factor, &residual, par);
        let a_delta = data.adjoint(&delta);
        for (d, e) in dy.iter_mut().zip(&delta) {
            *d += e;
        }
        dz = combine(&[(1.0, &dz), (-1.0, &a_delta)]);
        dx = combine(&[(1.0, &dx), (1.0, &x_w_z_inv(x, &a_delta, factors, None, par))]);
    }
    for block in dx.iter_mut() {
        if let Dense::Full(m) = block {
            hermitian_part_in_place(m);
        }
    }
    (dx, dz, dy)
}

/// Iterations over which progress is judged for [`Trouble::Stalled`].
const STALL_WINDOW: usize = 15;

/// Stalls are judged only near a solution (far from one, the certificates or the cap decide).
const STALL_MERIT: f64 = 1e-3;

/// Refinement steps of the Newton system per direction.
const REFINEMENTS: usize = 2;

/// σμ Z⁻¹ − X − (X W + ΔX_a ΔZ_a) Z⁻¹ blockwise.
fn hkm_rhs(
    x: &BlockDiagonal,
    w: &BlockDiagonal,
    factors: &Factors,
    sigma_mu: f64,
    second_order: Option<(&BlockDiagonal, &BlockDiagonal)>,
    par: Par,
) -> BlockDiagonal {
    let product = x_w_z_inv(x, w, factors, second_order, par);
    combine(&[(sigma_mu, &factors.z_inv), (-1.0, x), (-1.0, &product)])
}

/// (X W + ΔX_a ΔZ_a) Z⁻¹ blockwise (the second term only when given).
fn x_w_z_inv(
    x: &BlockDiagonal,
    w: &BlockDiagonal,
    factors: &Factors,
    second_order: Option<(&BlockDiagonal, &BlockDiagonal)>,
    par: Par,
) -> BlockDiagonal {
    let mut out = Vec::with_capacity(x.len());
    for (b, (xb, wb)) in x.iter().zip(w).enumerate() {
        let second = second_order.map(|(a, c)| (&a[b], &c[b]));
        match (xb, wb, &factors.z_inv[b], second) {
            (Dense::Full(xm), Dense::Full(wm), Dense::Full(zi), second) => {
                let n = xm.nrows();
                let mut t = Mat::<c64>::zeros(n, n);
                mul_into(&mut t, xm.as_ref(), wm.as_ref(), false, par);
                if let Some((Dense::Full(a), Dense::Full(c))) = second {
                    mul_into(&mut t, a.as_ref(), c.as_ref(), true, par);
                }
                let mut tz = Mat::<c64>::zeros(n, n);
                mul_into(&mut tz, t.as_ref(), zi.as_ref(), false, par);
                out.push(Dense::Full(tz));
            }
            (Dense::Diagonal(xd), Dense::Diagonal(wd), Dense::Diagonal(zi), second) => {
                let block = (0..xd.len())
                    .map(|i| {
                        let extra = match second {
                            Some((Dense::Diagonal(a), Dense::Diagonal(c))) => a[i] * c[i],
                            _ => 0.0,
                        };
                        (xd[i] * wd[i] + extra) * zi[i]
                    })
                    .collect();
                out.push(Dense::Diagonal(block));
            }
            _ => unreachable!("blocks of one structure"),
        }
    }
    out
}

/// The largest α with V + αΔV ⪰ 0 over all blocks (∞ when every block allows any α).
fn max_step(
    v: &BlockDiagonal,
    factors: &[Option<Mat<c64>>],
    dv: &BlockDiagonal,
    par: Par,
) -> Option<f64> {
    let mut alpha = f64::INFINITY;
    for ((vb, lb), db) in v.iter().zip(factors).zip(dv) {
        match (vb, lb, db) {
            (Dense::Full(_), Some(l), Dense::Full(d)) => {
                let scaled = congruence_by_inverse(l.as_ref(), d.as_ref(), par);
                let lambda_min = *hermitian_eigenvalues(scaled.as_ref(), par)?.first()?;
                if lambda_min < 0.0 {
                    alpha = alpha.min(-1.0 / lambda_min);
                }
            }
            (Dense::Diagonal(vd), None, Dense::Diagonal(d)) => {
                for (value, delta) in vd.iter().zip(d) {
                    if *delta < 0.0 {
                        alpha = alpha.min(-value / delta);
                    }
                }
            }
            _ => return None,
        }
    }
    if alpha.is_nan() { None } else { Some(alpha) }
}
