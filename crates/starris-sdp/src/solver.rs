//! The primal-dual path-following method: HKM direction, Mehrotra predictor–corrector.
//!
//! One iteration, in [`Method::run`]'s order: measure the iterate ([`Residuals`]), record it,
//! ask [`Termination`] whether to stop, then step ([`Method::step`]): factor the iterate, build
//! the Newton system, predict, correct, find the step length and take the step.

use std::collections::VecDeque;
use std::time::Instant;

use faer::{Mat, Par, c64};

use crate::block_diagonal::{BlockDiagonal, Dense, Iterate, dot};
use crate::dense::Pool;
use crate::facial;
use crate::factors::{Factors, factorise};
use crate::newton::{Direction, Newton};
use crate::operators::Compiled;
use crate::problem::{BlockKind, Problem};
use crate::residuals::{Residuals, Scales};
use crate::settings::{Settings, Solver};
use crate::solution::{Accuracy, BlockValue, Iteration, Solution, Status, Trouble};
use crate::step::{Stepped, backtrack};
use crate::termination::{Observed, STALL_WINDOW, Termination, merit};
use crate::workspace::Workspace;

impl Solver {
    /// Solves `problem`. Never panics on a validated problem; trouble is a [`Status`].
    pub fn solve(&self, problem: &Problem) -> Solution {
        let started = Instant::now();
        let reduction = if self.settings.facial_reduction { facial::reduce(problem) } else { None };
        let Some(reduction) = reduction else {
            let Run { status, point, trace, returned } = Method::new(problem, &self.settings).run();
            let last = trace[returned];
            return Solution {
                status,
                x: values(point.x),
                y: point.y,
                z: values(point.z),
                primal_objective: last.primal_objective,
                dual_objective: last.dual_objective,
                accuracy: last.accuracy,
                iterations: trace.len() - 1,
                trace,
                removed_constraints: Vec::new(),
                solve_time: started.elapsed(),
            };
        };
        let Run { status, point, trace, returned } =
            Method::new(&reduction.problem, &self.settings).run();
        let point = reduction.lift(point, trace[returned].mu);
        // The accuracy the original problem sees.
        let data = Compiled::new(problem);
        let measured = Residuals::of(&data, &Scales::new(&data), &point, &mut Pool::default());
        let status = Termination::new(&self.settings).lifted(status, measured.accuracy);
        Solution {
            status,
            x: values(point.x),
            y: point.y,
            z: values(point.z),
            primal_objective: measured.primal_objective,
            dual_objective: measured.dual_objective,
            accuracy: measured.accuracy,
            iterations: trace.len() - 1,
            trace,
            removed_constraints: reduction.removed_constraints(),
            solve_time: started.elapsed(),
        }
    }
}

/// The best iterate so far by its merit max(gap, residuals), and its index in the trace.
#[derive(Clone, Copy)]
struct Best {
    merit: f64,
    iteration: usize,
}

/// What [`Method::run`] ends with: the status, the returned iterate and its index in the trace.
struct Run {
    status: Status,
    point: Iterate,
    trace: Vec<Iteration>,
    returned: usize,
}

/// The method running on one problem: its data, the iterate, the trace and the workspaces.
struct Method<'s> {
    settings: &'s Settings,
    termination: Termination,
    par: Par,
    data: Compiled,
    scales: Scales,
    /// The barrier degree ν (μ = ⟨X, Z⟩ / ν).
    nu: f64,
    point: Iterate,
    trace: Vec<Iteration>,
    /// The best iterate, returned when the method stops short; its point is kept here once the
    /// method has moved on from it (moved, not copied, when the step is taken).
    best: Option<Best>,
    best_point: Option<Iterate>,
    /// Cholesky factors of the current iterate, when the last step already computed them.
    carried: Option<Factors>,
    /// y of the last [`STALL_WINDOW`] + 1 iterates, oldest first: a stall's change of y.
    y_history: VecDeque<Vec<f64>>,
    work: Workspace,
}

impl<'s> Method<'s> {
    fn new(problem: &Problem, settings: &'s Settings) -> Self {
        let data = Compiled::new(problem);
        Method {
            settings,
            termination: Termination::new(settings),
            par: if settings.threads > 1 { Par::rayon(settings.threads) } else { Par::Seq },
            scales: Scales::new(&data),
            nu: problem.barrier_degree() as f64,
            point: starting_point(&data),
            data,
            trace: Vec::new(),
            best: None,
            best_point: None,
            carried: None,
            y_history: VecDeque::with_capacity(STALL_WINDOW + 1),
            work: Workspace::new(),
        }
    }

    /// The interior-point iteration until a termination test ends it.
    fn run(mut self) -> Run {
        let status = loop {
            let residuals =
                Residuals::of(&self.data, &self.scales, &self.point, &mut self.work.pool);
            let mu = self.point.x.dot(&self.point.z) / self.nu;
            self.record(&residuals, mu);
            let best = self.best_accuracy();
            let observed = Observed {
                residuals: &residuals,
                mu,
                z: &self.point.z,
                trace: &self.trace,
                best,
                y_history: &self.y_history,
                data: &self.data,
            };
            if let Some(status) = self.termination.check(&observed, &mut self.work.pool) {
                break status;
            }
            if let Err(trouble) = self.step(residuals, mu) {
                break self.termination.stopped(best, trouble);
            }
        };
        self.finish(status)
    }

    /// Appends the iterate to the trace, and keeps it as the best if its merit is.
    fn record(&mut self, residuals: &Residuals, mu: f64) {
        // The oldest entry's buffer is reused for the newest.
        let mut y = if self.y_history.len() > STALL_WINDOW {
            self.y_history.pop_front().unwrap_or_default()
        } else {
            Vec::with_capacity(self.point.y.len())
        };
        y.clear();
        y.extend_from_slice(&self.point.y);
        self.y_history.push_back(y);
        let iteration = self.trace.len();
        self.trace.push(Iteration {
            iteration,
            primal_objective: residuals.primal_objective,
            dual_objective: residuals.dual_objective,
            accuracy: residuals.accuracy,
            mu,
            sigma: 0.0,
            step_primal: 0.0,
            step_dual: 0.0,
        });
        let merit = merit(&residuals.accuracy);
        if merit.is_finite() && self.best.is_none_or(|b| merit < b.merit) {
            self.best = Some(Best { merit, iteration });
            self.best_point = None;
        }
    }

    /// The accuracy of the best iterate so far (the last one's before any has a finite merit).
    fn best_accuracy(&self) -> Accuracy {
        let last = self.trace.last().expect("recorded").accuracy;
        self.best.map_or(last, |b| self.trace[b.iteration].accuracy)
    }

    /// One predictor–corrector step from the current iterate, whose `residuals` and μ are
    /// measured; the trouble that prevented it otherwise.
    fn step(&mut self, residuals: Residuals, mu: f64) -> Result<(), Trouble> {
        let Residuals { r_p, r_d, aty, .. } = residuals;
        let Method { settings, par, data, nu, point, carried, work, .. } = self;
        let par = *par;
        work.pool.recycle(aty);
        let factors = match carried.take() {
            Some(factors) => factors,
            None => factorise(&point.x, &point.z, work, par)
                .ok_or(Trouble::IterateNotPositiveDefinite)?,
        };
        let newton = Newton::new(data, &point.x, &factors, (&r_p, &r_d), par)
            .ok_or(Trouble::SchurNotPositiveDefinite)?;
        let predicted = predict(&newton, point, &factors, (*nu, mu), work, par)?;
        let (sigma, predicted_step) = (predicted.sigma, predicted.step_min);
        let corrector = correct(&newton, &point.x, &factors, predicted, mu, &mut work.pool);
        // Equal primal and dual steps keep infeasibility and μ shrinking together; separate
        // ones gained nothing on SDPLIB (docs/performance.md, hinf1).
        let lengths = work
            .steps
            .max_steps((&point.x, &point.z), &factors, &corrector, par)
            .ok_or(Trouble::NotFinite)?;
        let fraction = settings.step_fraction.unwrap_or(0.9 + 0.09 * predicted_step);
        let step = (fraction * lengths.primal.min(lengths.dual)).min(1.0);
        if step < 1e-10 {
            return Err(Trouble::StepTooSmall);
        }
        // Take the step; if rounding put an iterate outside the cone (its Cholesky fails),
        // halve it, a few times at most. The factors found carry to the next iteration.
        let stepped = backtrack(&point.x, &point.z, &corrector, step, work, par)
            .ok_or(Trouble::IterateNotPositiveDefinite)?;
        self.advance(stepped, corrector, sigma, factors, r_d);
        Ok(())
    }

    /// Moves to the `stepped` iterate along `direction`: the trace records σ and the step, the
    /// new factors carry to the next iteration, and the old iterate is kept if it is the best.
    fn advance(
        &mut self,
        stepped: Stepped,
        direction: Direction,
        sigma: f64,
        old_factors: Factors,
        r_d: BlockDiagonal,
    ) {
        let Stepped { x, z, factors, alpha } = stepped;
        let pool = &mut self.work.pool;
        self.carried = Some(factors);
        old_factors.recycle(pool);
        let last = self.trace.last_mut().expect("recorded");
        last.sigma = sigma;
        last.step_primal = alpha;
        last.step_dual = alpha;
        let iteration = last.iteration;
        let y = self.point.y.iter().zip(&direction.dy).map(|(yi, dyi)| yi + alpha * dyi).collect();
        let old = std::mem::replace(&mut self.point, Iterate { x, y, z });
        pool.recycle(direction.dx);
        pool.recycle(direction.dz);
        pool.recycle(r_d);
        if self.best.is_some_and(|b| b.iteration == iteration) {
            self.best_point = Some(old);
        } else {
            pool.recycle(old.x);
            pool.recycle(old.z);
        }
    }

    /// An optimal or infeasible stop returns its own iterate; any other the best one seen.
    fn finish(self, status: Status) -> Run {
        let last = self.trace.len() - 1;
        let (point, returned) = match (status, self.best) {
            (
                Status::Optimal | Status::PrimalInfeasible { .. } | Status::DualInfeasible { .. },
                _,
            )
            | (_, None) => (self.point, last),
            // The best iterate is the current one unless the method moved on from it.
            (_, Some(best)) => (self.best_point.unwrap_or(self.point), best.iteration),
        };
        Run { status, point, trace: self.trace, returned }
    }
}

/// What the corrector takes from the predictor.
struct Predicted {
    /// Mehrotra's centring σ = (μ_aff/μ)³.
    sigma: f64,
    /// min(α_p, α_d) of the predictor, for the adaptive step fraction.
    step_min: f64,
    /// X R_d Z⁻¹.
    x_rd_zinv: BlockDiagonal,
    /// ΔX_a ΔZ_a Z⁻¹, the second-order term.
    second_order: BlockDiagonal,
}

/// The predictor (σ = 0): K = −X − X R_d Z⁻¹, and its step lengths for σ.
fn predict(
    newton: &Newton<'_>,
    point: &Iterate,
    factors: &Factors,
    (nu, mu): (f64, f64),
    work: &mut Workspace,
    par: Par,
) -> Result<Predicted, Trouble> {
    let Iterate { x, z, .. } = point;
    let pool = &mut work.pool;
    let x_rd_zinv = x.product(newton.dual_residual(), &factors.z_inv, pool, par);
    let k = BlockDiagonal::combination(pool, &[(-1.0, x), (-1.0, &x_rd_zinv)]);
    let predictor = newton.direction(k, pool);
    // Its steps feed σ and the adaptive step fraction; μ_aff uses each side's own exact step
    // (cheaper estimates cost accuracy: docs/performance.md).
    let lengths =
        work.steps.max_steps((x, z), factors, &predictor, par).ok_or(Trouble::NotFinite)?;
    let (alpha_p, alpha_d) = (lengths.primal.min(1.0), lengths.dual.min(1.0));
    let pool = &mut work.pool;
    let x_aff = BlockDiagonal::combination(pool, &[(1.0, x), (alpha_p, &predictor.dx)]);
    let z_aff = BlockDiagonal::combination(pool, &[(1.0, z), (alpha_d, &predictor.dz)]);
    let mu_aff = x_aff.dot(&z_aff) / nu;
    pool.recycle(x_aff);
    pool.recycle(z_aff);
    let sigma = (mu_aff / mu).clamp(0.0, 1.0).powi(3);
    let second_order = predictor.dx.product(&predictor.dz, &factors.z_inv, pool, par);
    pool.recycle(predictor.dx);
    pool.recycle(predictor.dz);
    Ok(Predicted { sigma, step_min: alpha_p.min(alpha_d), x_rd_zinv, second_order })
}

/// The corrector: K = σμ Z⁻¹ − X − (X R_d + ΔX_a ΔZ_a) Z⁻¹.
fn correct(
    newton: &Newton<'_>,
    x: &BlockDiagonal,
    factors: &Factors,
    predicted: Predicted,
    mu: f64,
    pool: &mut Pool,
) -> Direction {
    let Predicted { sigma, x_rd_zinv, second_order, .. } = predicted;
    let k = BlockDiagonal::combination(
        pool,
        &[(sigma * mu, &factors.z_inv), (-1.0, x), (-1.0, &x_rd_zinv), (-1.0, &second_order)],
    );
    pool.recycle(x_rd_zinv);
    pool.recycle(second_order);
    newton.direction(k, pool)
}

/// The blocks as the solution reports them.
fn values(blocks: BlockDiagonal) -> Vec<BlockValue> {
    blocks
        .into_iter()
        .map(|block| match block {
            Dense::Full(m) => BlockValue::Matrix(m),
            real @ Dense::Real(_) => BlockValue::Matrix(real.to_complex()),
            Dense::Diagonal(d) => BlockValue::Diagonal(d),
        })
        .collect()
}

/// The SDPT3-style starting point X = ξ I, Z = η I per block (scaled by the data's norms), y = 0.
fn starting_point(data: &Compiled) -> Iterate {
    let mut x = BlockDiagonal::default();
    let mut z = BlockDiagonal::default();
    for block in &data.blocks {
        let n = block.size as f64;
        let mut ratio: f64 = 0.0;
        let mut a_max: f64 = 0.0;
        for part in &block.parts {
            let a_norm = data.part_norm(block, part);
            ratio = ratio.max((1.0 + data.rhs[part.constraint].abs()) / (1.0 + a_norm));
            a_max = a_max.max(a_norm);
        }
        let c_norm = dot(&block.objective, &block.objective).sqrt();
        let xi = 10f64.max(n.sqrt()).max(n * ratio);
        let eta = 10f64.max(n.sqrt()).max(1.0 + a_max).max(1.0 + c_norm);
        match block.kind {
            BlockKind::Diagonal => {
                x.push(Dense::Diagonal(vec![xi; block.size]));
                z.push(Dense::Diagonal(vec![eta; block.size]));
            }
            kind => {
                let identity = |v: f64| {
                    let m = Mat::from_fn(block.size, block.size, |i, j| {
                        c64::new(if i == j { v } else { 0.0 }, 0.0)
                    });
                    Dense::of_kind(m, kind)
                };
                x.push(identity(xi));
                z.push(identity(eta));
            }
        }
    }
    Iterate { x, y: vec![0.0; data.constraints()], z }
}
