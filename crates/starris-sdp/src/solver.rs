//! The primal-dual path-following method: HKM direction, Mehrotra predictor–corrector.

use std::time::{Duration, Instant};

use faer::{Mat, MatRef, Par, c64};
use serde::Serialize;

use crate::dense::{
    Pool, SMALL, cholesky, cholesky_real, cholesky_solve_real, congruence_into, frobenius,
    hermitian_part_in_place, inverse_from_cholesky_inverse, lower_triangular_inverse, mul_into,
};
use crate::error::SdpError;
use crate::facial;
use crate::factor::{FactorBatch, inverse_cholesky_factors};
use crate::operators::{BlockDiagonal, Compiled, Dense, LowRankProducts, dot_all};
use crate::problem::{BlockKind, Problem};
use crate::spectral::{
    BatchWorkspace, SpectralWorkspace, hermitian_min_eigenvalue_bound,
    hermitian_min_eigenvalue_bounds,
};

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
    /// Fraction γ of the distance to the cone boundary taken per step: `None` (the default) for
    /// SDPT3's adaptive γ = 0.9 + 0.09 min(α_p, α_d) with the predictor's step lengths α, which
    /// comes close to the boundary only when the affine step could go far; `Some(γ)` with
    /// γ ∈ (0, 1) for a fixed fraction.
    pub step_fraction: Option<f64>,
    /// Threads for the dense kernels (1 = sequential; only large blocks profit).
    pub threads: usize,
    /// Whether constraints ⟨A, X⟩ = 0 with A ⪰ 0 or A ⪯ 0 are removed before the solve by
    /// restricting X to the face they define, where the problem can have the interior it lacks
    /// (SDPLIB's gpp100), and the solution lifted back; see [`Solution::removed_constraints`].
    pub facial_reduction: bool,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            tolerance_gap: 1e-8,
            tolerance_feasibility: 1e-8,
            tolerance_infeasibility: 1e-8,
            tolerance_near: 1e-5,
            max_iterations: 100,
            step_fraction: None,
            threads: 1,
            facial_reduction: true,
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
                Err(SdpError::InvalidSetting { field, value, reason: "must lie in (0, 1)" })
            }
        };
        tolerance("tolerance_gap", self.tolerance_gap)?;
        tolerance("tolerance_feasibility", self.tolerance_feasibility)?;
        tolerance("tolerance_infeasibility", self.tolerance_infeasibility)?;
        tolerance("tolerance_near", self.tolerance_near)?;
        if let Some(fraction) = self.step_fraction {
            tolerance("step_fraction", fraction)?;
        }
        if self.max_iterations == 0 {
            return Err(SdpError::InvalidSetting {
                field: "max_iterations",
                value: 0.0,
                reason: "must be at least 1",
            });
        }
        if self.threads == 0 || self.threads > 1024 {
            return Err(SdpError::InvalidSetting {
                field: "threads",
                value: self.threads as f64,
                reason: "must be at least 1 and at most 1024",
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
    /// The facially reduced problem was solved, but its solution lifted back to the original
    /// problem misses the tolerances there.
    Lifting,
}

/// How a solve ended. Infeasible, limited and troubled solves are statuses, not errors.
///
/// Infeasibility is declared by certificate tests on the iterates (as CSDP and SDPT3 do):
/// * primal infeasible when bᵀy > 0, the primal residual is above its tolerance and
///   ‖𝒜*(y) + Z‖_F / bᵀy ≤ `tolerance_infeasibility`. Then ŷ = y / bᵀy has bᵀŷ = 1 and
///   −𝒜*(ŷ) = Ẑ − (𝒜*(ŷ) + Ẑ) with Ẑ = Z / bᵀy ⪰ 0, so −𝒜*(ŷ) ⪰ −residual · I: a Farkas
///   certificate up to the residual reported;
/// * dual infeasible when ⟨C, X⟩ < 0, the dual residual is above its tolerance and
///   ‖𝒜(X)‖ / (−⟨C, X⟩) ≤ `tolerance_infeasibility`: X̂ = X / (−⟨C, X⟩) ⪰ 0 has ⟨C, X̂⟩ = −1
///   and ‖𝒜(X̂)‖ ≤ residual.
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
    /// The primal is infeasible: y / bᵀy is the certificate (see above).
    PrimalInfeasible {
        /// ‖𝒜*(y) + Z‖_F / bᵀy, the certificate's residual.
        certificate_residual: f64,
    },
    /// The dual is infeasible (the primal unbounded if feasible): X / (−⟨C, X⟩) is the
    /// certificate (see above).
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
    /// One entry per iterate (of the reduced problem when constraints were removed).
    pub trace: Vec<Iteration>,
    /// Constraints removed by facial reduction (see [`Settings::facial_reduction`]), in
    /// increasing order: the method ran on the problem without them, restricted to their face,
    /// and their multipliers in `y` were recovered afterwards so that Z ⪰ 0. X, y, Z, the
    /// objectives and `accuracy` are the original problem's.
    pub removed_constraints: Vec<usize>,
    /// Wall time of the solve.
    pub solve_time: Duration,
}

/// The interior-point solver with validated settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Solver {
    settings: Settings,
}

struct Factors {
    /// Inverses of the Cholesky factors of X and Z for full blocks (None for diagonal blocks).
    lx_inv: Vec<Option<Mat<c64>>>,
    lz_inv: Vec<Option<Mat<c64>>>,
    z_inv: BlockDiagonal,
}

impl Factors {
    /// Gives the factors' matrices back to `pool`.
    fn recycle(self, pool: &mut Pool) {
        for m in self.lx_inv.into_iter().chain(self.lz_inv).flatten() {
            pool.give(m);
        }
        pool.recycle(self.z_inv);
    }
}

impl Solver {
    /// The settings in use.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// Solves `problem`. Never panics on a validated problem; trouble is a [`Status`].
    pub fn solve(&self, problem: &Problem) -> Solution {
        let started = Instant::now();
        let reduction = if self.settings.facial_reduction { facial::reduce(problem) } else { None };
        let Some(reduction) = reduction else {
            let run = self.iterate(problem);
            let last = run.trace[run.returned];
            return Solution {
                status: run.status,
                x: run.x.into_iter().map(into_value).collect(),
                y: run.y,
                z: run.z.into_iter().map(into_value).collect(),
                primal_objective: last.primal_objective,
                dual_objective: last.dual_objective,
                accuracy: last.accuracy,
                iterations: run.trace.len() - 1,
                trace: run.trace,
                removed_constraints: Vec::new(),
                solve_time: started.elapsed(),
            };
        };
        let run = self.iterate(&reduction.problem);
        let (x, y, z) = reduction.lift(run.x, run.y, run.z, run.trace[run.returned].mu);
        // The accuracy the original problem sees.
        let data = Compiled::new(problem);
        let objective: BlockDiagonal = data.blocks.iter().map(|b| b.objective.clone()).collect();
        let mut pool = Pool::default();
        let norms = (norm(&data.rhs), norm_all(&objective));
        let measured = measure(&data, (&objective, norms), &x, &y, &z, &mut pool);
        let s = &self.settings;
        let within = |a: &Accuracy| {
            a.relative_gap <= s.tolerance_gap
                && a.primal_infeasibility <= s.tolerance_feasibility
                && a.dual_infeasibility <= s.tolerance_feasibility
        };
        let status = match run.status {
            Status::Optimal if !within(&measured.accuracy) => {
                stopped(measured.accuracy, Trouble::Lifting, s.tolerance_near)
            }
            status => status,
        };
        Solution {
            status,
            x: x.into_iter().map(into_value).collect(),
            y,
            z: z.into_iter().map(into_value).collect(),
            primal_objective: measured.primal_objective,
            dual_objective: measured.dual_objective,
            accuracy: measured.accuracy,
            iterations: run.trace.len() - 1,
            trace: run.trace,
            removed_constraints: reduction.removed_constraints(),
            solve_time: started.elapsed(),
        }
    }

    /// The interior-point iteration on `problem` as given.
    fn iterate(&self, problem: &Problem) -> Run {
        let s = &self.settings;
        let par = if s.threads > 1 { Par::rayon(s.threads) } else { Par::Seq };
        let data = Compiled::new(problem);
        let nu = problem.barrier_degree() as f64;
        let kinds: Vec<BlockKind> = data.blocks.iter().map(|b| b.kind).collect();
        let (mut x, mut z) = starting_point(&data);
        let mut y = vec![0.0; data.constraints()];
        let objective: BlockDiagonal = data.blocks.iter().map(|b| b.objective.clone()).collect();
        let norms = (norm(&data.rhs), norm_all(&objective));
        let mut trace: Vec<Iteration> = Vec::new();
        // The best iterate by max(gap, residuals), returned when the method stops short: its
        // merit and index, and the iterate itself once the method has moved on from it
        // (moved, not copied, when the step is taken).
        let mut best: Option<Best> = None;
        let mut best_iterate: Option<(BlockDiagonal, Vec<f64>, BlockDiagonal)> = None;
        // Cholesky factors of the current iterate, when the last step already computed them.
        let mut carried: Option<Factors> = None;
        let mut step_work = StepWorkspace::new();
        let mut pool = Pool::default();
        let mut factor_batch = FactorBatch::default();

        let status = loop {
            let iteration = trace.len();
            let Measured { primal_objective, dual_objective, ax, r_p, aty, r_d, accuracy } =
                measure(&data, (&objective, norms), &x, &y, &z, &mut pool);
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
            if merit.is_finite() && best.is_none_or(|b| merit < b.merit) {
                best = Some(Best { merit, iteration });
                best_iterate = None;
            }
            let best_accuracy = best.map_or(accuracy, |b| trace[b.iteration].accuracy);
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
                let certificate = combine(&mut pool, &[(1.0, &aty), (1.0, &z)]);
                let residual = norm_all(&certificate) / dual_objective;
                pool.recycle(certificate);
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
            pool.recycle(aty);
            let factors = match carried.take() {
                Some(factors) => factors,
                None => match factorise(&x, &z, (&mut pool, &mut factor_batch), par) {
                    Some(factors) => factors,
                    None => break stop(Trouble::IterateNotPositiveDefinite),
                },
            };
            let low_rank = data.low_rank_products(&x, &factors.z_inv, par);
            let schur = data.schur(&x, &factors.z_inv, &low_rank, par);
            let Some(schur_factor) = factor_schur(schur.as_ref(), par) else {
                break stop(Trouble::SchurNotPositiveDefinite);
            };
            let newton = Newton {
                data: &data,
                schur_factor: &schur_factor,
                x: &x,
                factors: &factors,
                low_rank: &low_rank,
                r_p: &r_p,
                r_d: &r_d,
                par,
            };

            // Predictor (σ = 0): K = −X − X R_d Z⁻¹. X R_d Z⁻¹ serves the corrector too.
            let x_rd_zinv = product(&x, &r_d, &factors.z_inv, &mut pool, par);
            let predictor_k = combine(&mut pool, &[(-1.0, &x), (-1.0, &x_rd_zinv)]);
            let predictor = newton.direction(predictor_k, &mut pool);
            // Its steps feed Mehrotra's σ = (μ_aff/μ)³ and the adaptive step fraction; μ_aff uses
            // each side's own exact step (cheaper estimates cost accuracy: docs/performance.md).
            let (alpha_p, alpha_d) = match max_steps(
                [(&x, &factors.lx_inv, &predictor.dx), (&z, &factors.lz_inv, &predictor.dz)],
                &mut step_work,
                par,
            ) {
                Some((p, d)) => (p.min(1.0), d.min(1.0)),
                None => break stop(Trouble::NotFinite),
            };
            let x_aff = combine(&mut pool, &[(1.0, &x), (alpha_p, &predictor.dx)]);
            let z_aff = combine(&mut pool, &[(1.0, &z), (alpha_d, &predictor.dz)]);
            let mu_aff = dot_all(&x_aff, &z_aff) / nu;
            pool.recycle(x_aff);
            pool.recycle(z_aff);
            let sigma = (mu_aff / mu).clamp(0.0, 1.0).powi(3);
            // Corrector: K = σμ Z⁻¹ − X − (X R_d + ΔX_a ΔZ_a) Z⁻¹.
            let second_order =
                product(&predictor.dx, &predictor.dz, &factors.z_inv, &mut pool, par);
            pool.recycle(predictor.dx);
            pool.recycle(predictor.dz);
            let corrector_k = combine(
                &mut pool,
                &[
                    (sigma * mu, &factors.z_inv),
                    (-1.0, &x),
                    (-1.0, &x_rd_zinv),
                    (-1.0, &second_order),
                ],
            );
            pool.recycle(x_rd_zinv);
            pool.recycle(second_order);
            let corrector = newton.direction(corrector_k, &mut pool);
            // Equal primal and dual steps keep infeasibility and μ shrinking together; with
            // separate steps μ outran the primal residual on SDPLIB's control2 and stalled.
            let step = match max_steps(
                [(&x, &factors.lx_inv, &corrector.dx), (&z, &factors.lz_inv, &corrector.dz)],
                &mut step_work,
                par,
            ) {
                Some((p, d)) => {
                    let fraction = s.step_fraction.unwrap_or(0.9 + 0.09 * alpha_p.min(alpha_d));
                    (fraction * p.min(d)).min(1.0)
                }
                None => break stop(Trouble::NotFinite),
            };
            if step < 1e-10 {
                break stop(Trouble::StepTooSmall);
            }
            // Take the step; if rounding put an iterate outside the cone (its Cholesky fails),
            // halve it, a few times at most. The factors found carry to the next iteration.
            let Some(Stepped { x: new_x, z: new_z, factors: new_factors, alpha: taken }) =
                backtrack(&x, &z, &corrector, step, &kinds, (&mut pool, &mut factor_batch), par)
            else {
                break stop(Trouble::IterateNotPositiveDefinite);
            };
            carried = Some(new_factors);
            factors.recycle(&mut pool);
            let (taken_p, taken_d) = (taken, taken);
            let last = trace.last_mut().expect("pushed above");
            last.sigma = sigma;
            last.step_primal = taken_p;
            last.step_dual = taken_d;
            let new_y = y.iter().zip(&corrector.dy).map(|(yi, dyi)| yi + taken_d * dyi).collect();
            let old_x = std::mem::replace(&mut x, new_x);
            let old_z = std::mem::replace(&mut z, new_z);
            let old_y = std::mem::replace(&mut y, new_y);
            pool.recycle(corrector.dx);
            pool.recycle(corrector.dz);
            pool.recycle(r_d);
            if best.is_some_and(|b| b.iteration == iteration) {
                best_iterate = Some((old_x, old_y, old_z));
            } else {
                pool.recycle(old_x);
                pool.recycle(old_z);
            }
        };

        // An optimal or infeasible stop returns its own iterate; any other the best one seen.
        let returned = match (status, best) {
            (
                Status::Optimal | Status::PrimalInfeasible { .. } | Status::DualInfeasible { .. },
                _,
            )
            | (_, None) => trace.len() - 1,
            (_, Some(Best { iteration: index, .. })) => {
                // The best iterate is the current one unless the method moved on from it.
                if let Some((bx, by, bz)) = best_iterate {
                    (x, y, z) = (bx, by, bz);
                }
                index
            }
        };
        Run { status, x, y, z, trace, returned }
    }
}

/// The best iterate so far by its merit max(gap, residuals), and its index in the trace.
#[derive(Clone, Copy)]
struct Best {
    merit: f64,
    iteration: usize,
}

/// What [`Solver::iterate`] ends with: the status, the returned iterate and its index in the trace.
struct Run {
    status: Status,
    x: BlockDiagonal,
    y: Vec<f64>,
    z: BlockDiagonal,
    trace: Vec<Iteration>,
    returned: usize,
}

/// Objectives, residuals and accuracy of one iterate.
struct Measured {
    primal_objective: f64,
    dual_objective: f64,
    /// 𝒜(X).
    ax: Vec<f64>,
    /// b − 𝒜(X).
    r_p: Vec<f64>,
    /// 𝒜*(y).
    aty: BlockDiagonal,
    /// C − Z − 𝒜*(y).
    r_d: BlockDiagonal,
    accuracy: Accuracy,
}

/// Measures (X, y, Z) against `data` (`objective` is its C, `norms` are ‖b‖ and ‖C‖_F), with
/// matrices from `pool`.
fn measure(
    data: &Compiled,
    (objective, norms): (&BlockDiagonal, (f64, f64)),
    x: &BlockDiagonal,
    y: &[f64],
    z: &BlockDiagonal,
    pool: &mut Pool,
) -> Measured {
    let primal_objective = data.objective_value(x);
    let dual_objective: f64 = data.rhs.iter().zip(y).map(|(b, y)| b * y).sum();
    let ax = data.apply(x);
    let r_p: Vec<f64> = data.rhs.iter().zip(&ax).map(|(b, a)| b - a).collect();
    let aty = data.adjoint(y, pool);
    let r_d = combine(pool, &[(1.0, objective), (-1.0, z), (-1.0, &aty)]);
    let accuracy = Accuracy {
        relative_gap: (primal_objective - dual_objective).abs()
            / (1.0 + primal_objective.abs() + dual_objective.abs()),
        primal_infeasibility: norm(&r_p) / (1.0 + norms.0),
        dual_infeasibility: norm_all(&r_d) / (1.0 + norms.1),
    };
    Measured { primal_objective, dual_objective, ax, r_p, aty, r_d, accuracy }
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

/// `dst += c · src` blockwise (the same arithmetic as [`combine`] with `dst` first).
fn add_in_place(dst: &mut BlockDiagonal, c: f64, src: &BlockDiagonal) {
    for (d, s) in dst.iter_mut().zip(src) {
        match (d, s) {
            (Dense::Full(d), Dense::Full(s)) => {
                for j in 0..d.ncols() {
                    for (a, b) in d.col_as_slice_mut(j).iter_mut().zip(s.col_as_slice(j)) {
                        *a += b * c;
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

/// Σ_k c_k · A_k blockwise, written column by column in one pass per term, into matrices from
/// `pool`.
fn combine(pool: &mut Pool, terms: &[(f64, &BlockDiagonal)]) -> BlockDiagonal {
    let (first_scale, first) = terms[0];
    first
        .iter()
        .enumerate()
        .map(|(index, block)| match block {
            Dense::Full(m) => {
                // Every entry is assigned by the first term.
                let mut out = pool.take(m.nrows());
                for j in 0..m.ncols() {
                    let dst = out.col_as_slice_mut(j);
                    for (a, b) in dst.iter_mut().zip(m.col_as_slice(j)) {
                        *a = b * first_scale;
                    }
                    for &(c, other) in &terms[1..] {
                        let Dense::Full(s) = &other[index] else {
                            unreachable!("blocks of one structure")
                        };
                        for (a, b) in dst.iter_mut().zip(s.col_as_slice(j)) {
                            *a += b * c;
                        }
                    }
                }
                Dense::Full(out)
            }
            Dense::Diagonal(d) => {
                let mut out: Vec<f64> = d.iter().map(|v| v * first_scale).collect();
                for &(c, other) in &terms[1..] {
                    let Dense::Diagonal(s) = &other[index] else {
                        unreachable!("blocks of one structure")
                    };
                    for (a, b) in out.iter_mut().zip(s) {
                        *a += c * b;
                    }
                }
                Dense::Diagonal(out)
            }
        })
        .collect()
}

/// Keeps iterates Hermitian, and real in real blocks.
fn project(blocks: &mut BlockDiagonal, kinds: &[BlockKind]) {
    for (block, kind) in blocks.iter_mut().zip(kinds) {
        if let Dense::Full(m) = block {
            hermitian_part_in_place(m);
            if *kind == BlockKind::Symmetric {
                for j in 0..m.ncols() {
                    m.col_as_slice_mut(j).iter_mut().for_each(|v| v.im = 0.0);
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

/// The iterate after a step, with its factors.
struct Stepped {
    x: BlockDiagonal,
    z: BlockDiagonal,
    factors: Factors,
    /// The step length α taken.
    alpha: f64,
}

/// (X, Z) + α(ΔX, ΔZ) for the largest α ∈ {step, step/2, …} (five tries) at which every block
/// passes Cholesky, with the factors of the new iterate.
fn backtrack(
    x: &BlockDiagonal,
    z: &BlockDiagonal,
    direction: &Direction,
    step: f64,
    kinds: &[BlockKind],
    (pool, batch): (&mut Pool, &mut FactorBatch),
    par: Par,
) -> Option<Stepped> {
    let mut alpha = step;
    for _ in 0..5 {
        let mut new_x = combine(pool, &[(1.0, x), (alpha, &direction.dx)]);
        let mut new_z = combine(pool, &[(1.0, z), (alpha, &direction.dz)]);
        project(&mut new_x, kinds);
        project(&mut new_z, kinds);
        if let Some(factors) = factorise(&new_x, &new_z, (&mut *pool, &mut *batch), par) {
            return Some(Stepped { x: new_x, z: new_z, factors, alpha });
        }
        pool.recycle(new_x);
        pool.recycle(new_z);
        alpha *= 0.5;
    }
    None
}

/// The inverse Cholesky factors of X's and Z's full blocks and Z⁻¹, or `None` if a block is not
/// numerically positive definite. Same-size full blocks, from [`BATCH_FROM`] on, are factored
/// together ([`inverse_cholesky_factors`]), the others one by one with faer.
fn factorise(
    x: &BlockDiagonal,
    z: &BlockDiagonal,
    (pool, batch): (&mut Pool, &mut FactorBatch),
    par: Par,
) -> Option<Factors> {
    let blocks = x.len();
    // Per side and block (X's first), L⁻¹ of the full blocks.
    let mut inverse_factors: Vec<Option<Mat<c64>>> = (0..2 * blocks).map(|_| None).collect();
    let mut full: Vec<(usize, usize)> = Vec::with_capacity(2 * blocks);
    for (block, (xb, zb)) in x.iter().zip(z).enumerate() {
        match (xb, zb) {
            (Dense::Full(xm), Dense::Full(_)) => {
                full.push((block, xm.nrows()));
                full.push((blocks + block, xm.nrows()));
            }
            (Dense::Diagonal(xd), Dense::Diagonal(zd)) => {
                if xd.iter().chain(zd).any(|v| !(*v > 0.0 && v.is_finite())) {
                    return None;
                }
            }
            _ => unreachable!("blocks of one structure"),
        }
    }
    let matrix = |index: usize| {
        let Dense::Full(m) = (if index < blocks { &x[index] } else { &z[index - blocks] }) else {
            unreachable!("listed as full")
        };
        m.as_ref()
    };
    // Group by size (stable: the blocks' order within a group).
    full.sort_by_key(|&(_, size)| size);
    let mut factored = true;
    for group in full.chunk_by(|a, b| a.1 == b.1) {
        if group[0].1 > SMALL && group.len() >= BATCH_FROM {
            let matrices: Vec<MatRef<'_, c64>> = group.iter().map(|&(i, _)| matrix(i)).collect();
            let Some(inverses) = inverse_cholesky_factors(&matrices, batch, pool) else {
                factored = false;
                break;
            };
            for (&(index, _), inverse) in group.iter().zip(inverses) {
                inverse_factors[index] = Some(inverse);
            }
        } else {
            for &(index, _) in group {
                let Some(l) = cholesky(matrix(index), pool, par) else {
                    factored = false;
                    break;
                };
                inverse_factors[index] = Some(lower_triangular_inverse(l.as_ref(), pool, par));
                pool.give(l);
            }
            if !factored {
                break;
            }
        }
    }
    if !factored {
        for m in inverse_factors.into_iter().flatten() {
            pool.give(m);
        }
        return None;
    }
    let lz_inv = inverse_factors.split_off(blocks);
    let lx_inv = inverse_factors;
    let z_inv = z
        .iter()
        .zip(&lz_inv)
        .map(|(zb, l)| match (zb, l) {
            (Dense::Full(_), Some(l_inv)) => {
                Dense::Full(inverse_from_cholesky_inverse(l_inv.as_ref(), pool, par))
            }
            (Dense::Diagonal(zd), None) => Dense::Diagonal(zd.iter().map(|v| 1.0 / v).collect()),
            _ => unreachable!("factored above"),
        })
        .collect();
    Some(Factors { lx_inv, lz_inv, z_inv })
}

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

/// A search direction.
struct Direction {
    dx: BlockDiagonal,
    dz: BlockDiagonal,
    dy: Vec<f64>,
}

/// The Newton system of one iterate, factored once and solved for several right-hand sides.
struct Newton<'a> {
    data: &'a Compiled,
    schur_factor: &'a Mat<f64>,
    x: &'a BlockDiagonal,
    factors: &'a Factors,
    low_rank: &'a LowRankProducts,
    r_p: &'a [f64],
    r_d: &'a BlockDiagonal,
    par: Par,
}

impl Newton<'_> {
    /// The HKM direction for K = σμ Z⁻¹ − X − (X R_d + second-order term) Z⁻¹:
    /// M Δy = r_p − 𝒜(K), ΔZ = R_d − 𝒜*(Δy), ΔX = H(K + X 𝒜*(Δy) Z⁻¹).
    fn direction(&self, k: BlockDiagonal, pool: &mut Pool) -> Direction {
        let (data, par) = (self.data, self.par);
        let ak = data.apply(&k);
        let rhs: Vec<f64> = self.r_p.iter().zip(&ak).map(|(r, a)| r - a).collect();
        let mut dy = cholesky_solve_real(self.schur_factor.as_ref(), &rhs, par);
        let adjoint = data.adjoint(&dy, pool);
        let mut dz = combine(pool, &[(1.0, self.r_d), (-1.0, &adjoint)]);
        pool.recycle(adjoint);
        let z_inv = &self.factors.z_inv;
        let mut dx = k;
        let correction = data.x_adjoint_z_inv(self.x, z_inv, self.low_rank, &dy, pool, par);
        add_in_place(&mut dx, 1.0, &correction);
        pool.recycle(correction);
        // Iterative refinement against the operator itself: ΔX depends on Δy through
        // X 𝒜*(Δy) Z⁻¹, so a residual r = r_p − 𝒜(ΔX) is removed by δ = M⁻¹ r. An
        // ill-conditioned M (dense constraints next to sparse ones) otherwise lets the primal
        // residual grow.
        let r_p_norm = norm(self.r_p);
        let b_norm = norm(&data.rhs);
        let mut previous_norm = f64::INFINITY;
        for _ in 0..REFINEMENTS {
            let adx = data.apply(&dx);
            let residual: Vec<f64> = self.r_p.iter().zip(&adx).map(|(r, a)| r - a).collect();
            let residual_norm = norm(&residual);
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
            add_in_place(&mut dz, -1.0, &adjoint);
            pool.recycle(adjoint);
            let correction = data.x_adjoint_z_inv(self.x, z_inv, self.low_rank, &delta, pool, par);
            add_in_place(&mut dx, 1.0, &correction);
            pool.recycle(correction);
        }
        for block in dx.iter_mut() {
            if let Dense::Full(m) = block {
                hermitian_part_in_place(m);
            }
        }
        Direction { dx, dz, dy }
    }
}

/// Iterations over which progress is judged for [`Trouble::Stalled`].
const STALL_WINDOW: usize = 15;

/// Stalls are judged only near a solution (far from one, the certificates or the cap decide).
const STALL_MERIT: f64 = 1e-3;

/// Refinement steps of the Newton system per direction, at most.
const REFINEMENTS: usize = 6;

/// Refinement stops once ‖r_p − 𝒜(ΔX)‖ ≤ REFINED ‖r_p‖: enough for the primal residual to fall
/// with the step.
const REFINED: f64 = 1e-3;

/// A W Z⁻¹ blockwise (elementwise on diagonal blocks), in matrices from `pool`.
fn product(
    a: &BlockDiagonal,
    w: &BlockDiagonal,
    z_inv: &BlockDiagonal,
    pool: &mut Pool,
    par: Par,
) -> BlockDiagonal {
    a.iter()
        .zip(w)
        .zip(z_inv)
        .map(|((ab, wb), zb)| match (ab, wb, zb) {
            (Dense::Full(am), Dense::Full(wm), Dense::Full(zm)) => {
                let n = am.nrows();
                let mut t = pool.take(n);
                mul_into(&mut t, am.as_ref(), wm.as_ref(), false, par);
                let mut out = pool.take(n);
                mul_into(&mut out, t.as_ref(), zm.as_ref(), false, par);
                pool.give(t);
                Dense::Full(out)
            }
            (Dense::Diagonal(ad), Dense::Diagonal(wd), Dense::Diagonal(zd)) => {
                Dense::Diagonal((0..ad.len()).map(|i| ad[i] * wd[i] * zd[i]).collect())
            }
            _ => unreachable!("blocks of one structure"),
        })
        .collect()
}

/// Scratch space of [`max_steps`], kept across iterations.
struct StepWorkspace {
    spectral: SpectralWorkspace,
    batch: BatchWorkspace,
    /// Per side and block, L⁻¹ ΔV L⁻ᴴ and L⁻¹ ΔV (one pair each, so that blocks of different
    /// sizes do not resize and refill a shared pair at every call).
    products: Vec<(Mat<c64>, Mat<c64>)>,
}

impl StepWorkspace {
    fn new() -> Self {
        StepWorkspace {
            spectral: SpectralWorkspace::default(),
            batch: BatchWorkspace::default(),
            products: Vec::new(),
        }
    }
}

/// One side of a step: the iterate V, the inverse Cholesky factors L⁻¹ of its full blocks and
/// the direction ΔV.
type Side<'a> = (&'a BlockDiagonal, &'a [Option<Mat<c64>>], &'a BlockDiagonal);

/// Same-size blocks from this many on have their λ_min reduced together, a SIMD vector's width
/// at a time ([`hermitian_min_eigenvalue_bounds`]); fewer leave too many lanes idle.
const BATCH_FROM: usize = 3;

/// The largest α_p with X + α_p ΔX ⪰ 0 and α_d with Z + α_d ΔZ ⪰ 0 over all blocks (∞ when a
/// side allows any α), from λ_min(L⁻¹ ΔV L⁻ᴴ) of every full block and the entries of the
/// diagonal ones; `None` if a value is not finite.
fn max_steps(sides: [Side<'_>; 2], work: &mut StepWorkspace, par: Par) -> Option<(f64, f64)> {
    let mut alpha = [f64::INFINITY; 2];
    let blocks = sides[0].0.len();
    let StepWorkspace { spectral, batch, products } = work;
    products.resize_with(2 * blocks, || (Mat::new(), Mat::new()));
    // (side, index into `products`) of every full block's congruence.
    let mut full: Vec<(usize, usize)> = Vec::with_capacity(2 * blocks);
    for (side, (v, inverse_factors, dv)) in sides.iter().enumerate() {
        for (block, ((vb, lb), db)) in
            v.iter().zip(inverse_factors.iter()).zip(dv.iter()).enumerate()
        {
            match (vb, lb, db) {
                (Dense::Full(_), Some(l_inv), Dense::Full(d)) => {
                    let index = side * blocks + block;
                    let (scaled, half) = &mut products[index];
                    congruence_into(scaled, half, l_inv.as_ref(), d.as_ref(), par);
                    full.push((side, index));
                }
                (Dense::Diagonal(vd), None, Dense::Diagonal(d)) => {
                    for (value, delta) in vd.iter().zip(d) {
                        if *delta < 0.0 {
                            alpha[side] = alpha[side].min(-value / delta);
                        }
                    }
                }
                _ => return None,
            }
        }
    }
    // Group by size (the sort is stable: the order within a group is the blocks' order).
    full.sort_by_key(|&(_, index)| products[index].0.nrows());
    for group in full.chunk_by(|a, b| products[a.1].0.nrows() == products[b.1].0.nrows()) {
        let matrices: Vec<MatRef<'_, c64>> =
            group.iter().map(|&(_, index)| products[index].0.as_ref()).collect();
        let bounds = if matrices.len() >= BATCH_FROM {
            hermitian_min_eigenvalue_bounds(&matrices, batch)
        } else {
            matrices.iter().map(|m| hermitian_min_eigenvalue_bound(*m, spectral)).collect()
        };
        for (&(side, _), bound) in group.iter().zip(bounds) {
            let lambda_min = bound?;
            if lambda_min < 0.0 {
                alpha[side] = alpha[side].min(-1.0 / lambda_min);
            }
        }
    }
    if alpha.iter().any(|a| a.is_nan()) { None } else { Some((alpha[0], alpha[1])) }
}
