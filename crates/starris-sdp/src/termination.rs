//! When the method stops, and with which status: every termination test in one place.

use std::collections::VecDeque;

use crate::block_diagonal::{BlockDiagonal, Dense, vector_norm};
use crate::dense::Pool;
use crate::operators::Compiled;
use crate::residuals::Residuals;
use crate::settings::Settings;
use crate::solution::{Accuracy, Iteration, Status, Trouble};
use crate::spectral::{SpectralWorkspace, hermitian_min_eigenvalue_bound};

/// Iterations over which progress is judged for [`Trouble::Stalled`].
pub(crate) const STALL_WINDOW: usize = 15;

/// At or below this merit a stall is judged by the merit alone ([`stalled`]).
const STALL_MERIT: f64 = 1e-3;

/// The merit of an iterate: its worst of gap and residuals, max(gap, primal, dual).
pub(crate) fn merit(accuracy: &Accuracy) -> f64 {
    accuracy.relative_gap.max(accuracy.primal_infeasibility).max(accuracy.dual_infeasibility)
}

/// What the termination tests see of an iterate: its residuals and μ, its dual slack, the trace
/// so far (the iterate last), the accuracy of the best iterate so far, y over the last
/// [`STALL_WINDOW`] + 1 iterates (oldest first) and the problem's data.
pub(crate) struct Observed<'a> {
    pub(crate) residuals: &'a Residuals,
    pub(crate) mu: f64,
    pub(crate) z: &'a BlockDiagonal,
    pub(crate) trace: &'a [Iteration],
    pub(crate) best: Accuracy,
    pub(crate) y_history: &'a VecDeque<Vec<f64>>,
    pub(crate) data: &'a Compiled,
}

/// The termination tests with their tolerances.
pub(crate) struct Termination {
    tolerance_gap: f64,
    tolerance_feasibility: f64,
    tolerance_infeasibility: f64,
    tolerance_near: f64,
    max_iterations: usize,
}

impl Termination {
    pub(crate) fn new(settings: &Settings) -> Self {
        Termination {
            tolerance_gap: settings.tolerance_gap,
            tolerance_feasibility: settings.tolerance_feasibility,
            tolerance_infeasibility: settings.tolerance_infeasibility,
            tolerance_near: settings.tolerance_near,
            max_iterations: settings.max_iterations,
        }
    }

    /// Gap and residuals within the optimality tolerances.
    pub(crate) fn is_optimal(&self, accuracy: &Accuracy) -> bool {
        accuracy.relative_gap <= self.tolerance_gap
            && accuracy.primal_infeasibility <= self.tolerance_feasibility
            && accuracy.dual_infeasibility <= self.tolerance_feasibility
    }

    /// The status of a stop short of the tolerances for `trouble`, where the best iterate
    /// `reached` its accuracy: near optimal within `tolerance_near`, else the limit or failure.
    pub(crate) fn stopped(&self, reached: Accuracy, trouble: Trouble) -> Status {
        let near = self.tolerance_near;
        let is_near = reached.relative_gap <= near
            && reached.primal_infeasibility <= near
            && reached.dual_infeasibility <= near;
        match (is_near, trouble) {
            (true, _) => Status::NearOptimal { reached, stopped: trouble },
            (false, Trouble::IterationLimit) => Status::IterationLimit { reached },
            (false, trouble) => Status::NumericalFailure { reached, trouble },
        }
    }

    /// The status the method ends with at the last iterate of `at.trace`, if it ends there.
    /// Tested in order: values not finite, optimality, the infeasibility certificates (see
    /// [`Status`]), the iteration cap, a stall (diagnosed as [`Trouble::NoInterior`] when the
    /// change of y over it certifies that no X is strictly feasible).
    pub(crate) fn check(&self, at: &Observed<'_>, pool: &mut Pool) -> Option<Status> {
        let Observed { residuals, mu, z, trace, best, .. } = *at;
        let Residuals { primal_objective, dual_objective, accuracy, .. } = *residuals;
        if ![primal_objective, dual_objective, mu].iter().all(|v| v.is_finite()) {
            return Some(self.stopped(best, Trouble::NotFinite));
        }
        if self.is_optimal(&accuracy) {
            return Some(Status::Optimal);
        }
        // Certificates (only while the other side is not already feasible).
        if dual_objective > 0.0 && accuracy.primal_infeasibility > self.tolerance_feasibility {
            let certificate = BlockDiagonal::combination(pool, &[(1.0, &residuals.aty), (1.0, z)]);
            let residual = certificate.norm() / dual_objective;
            pool.recycle(certificate);
            if residual <= self.tolerance_infeasibility {
                return Some(Status::PrimalInfeasible { certificate_residual: residual });
            }
        }
        if primal_objective < 0.0 && accuracy.dual_infeasibility > self.tolerance_feasibility {
            let residual = vector_norm(&residuals.ax) / -primal_objective;
            if residual <= self.tolerance_infeasibility {
                return Some(Status::DualInfeasible { certificate_residual: residual });
            }
        }
        if trace.len() > self.max_iterations {
            return Some(self.stopped(best, Trouble::IterationLimit));
        }
        if stalled(trace) {
            let no_interior = match (at.y_history.front(), at.y_history.back()) {
                (Some(start), Some(end)) => {
                    let d: Vec<f64> = end.iter().zip(start).map(|(e, s)| e - s).collect();
                    self.reveals_no_interior(at.data, &d, pool)
                }
                _ => false,
            };
            let trouble = if no_interior { Trouble::NoInterior } else { Trouble::Stalled };
            return Some(self.stopped(best, trouble));
        }
        None
    }

    /// The status of a solve of a facially reduced problem once its solution is lifted back:
    /// an optimal one stays optimal only if the original problem's `measured` accuracy is within
    /// the tolerances ([`Trouble::Lifting`] otherwise).
    pub(crate) fn lifted(&self, status: Status, measured: Accuracy) -> Status {
        match status {
            Status::Optimal if !self.is_optimal(&measured) => {
                self.stopped(measured, Trouble::Lifting)
            }
            status => status,
        }
    }

    /// Whether `d`, the change of the multipliers over a stall, certifies that no X is strictly
    /// feasible ([`Trouble::NoInterior`]): W = −𝒜*(d) has λ_min(W) ≥ −tol ‖W‖_F and
    /// |bᵀd| ≤ tol ‖b‖ ‖d‖ with tol = `tolerance_near`.
    fn reveals_no_interior(&self, data: &Compiled, d: &[f64], pool: &mut Pool) -> bool {
        let minus_d: Vec<f64> = d.iter().map(|v| -v).collect();
        let w = data.adjoint(&minus_d, pool);
        let norm = w.norm();
        let mut spectral = SpectralWorkspace::default();
        let smallest = w
            .iter()
            .map(|block| smallest_eigenvalue(block, &mut spectral))
            .try_fold(f64::INFINITY, |a, b| b.map(|b| a.min(b)));
        pool.recycle(w);
        let Some(smallest) = smallest else { return false };
        let tol = self.tolerance_near;
        let b_dot_d: f64 = data.rhs.iter().zip(d).map(|(b, d)| b * d).sum();
        norm > 0.0
            && norm.is_finite()
            && smallest >= -tol * norm
            && b_dot_d.abs() <= tol * vector_norm(&data.rhs) * vector_norm(d)
    }
}

/// A lower bound on a block's smallest eigenvalue (the step length's kernel); `None` if the
/// block holds a NaN or an infinity.
fn smallest_eigenvalue(block: &Dense, spectral: &mut SpectralWorkspace) -> Option<f64> {
    match block {
        Dense::Diagonal(d) => Some(d.iter().copied().fold(f64::INFINITY, f64::min)),
        Dense::Full(m) => hermitian_min_eigenvalue_bound(m.as_ref(), spectral),
        Dense::Real(m) => hermitian_min_eigenvalue_bound(m.as_ref(), spectral),
    }
}

/// Over the last [`STALL_WINDOW`] iterates either the best merit is not 10% below the best
/// before them, near a solution (merit ≤ [`STALL_MERIT`]); or, anywhere, none of the gap and
/// the two residuals is: a problem without interior and without certificate crawls so, with
/// steps below 1e-3 and a rising μ, until the steps fall below 1e-10 a hundred iterations
/// later. (Far from a solution the merit alone is no test: it can sit at a gap of 0.9 for
/// twenty iterations while both residuals halve every other one, and the solve still ends
/// optimal.)
fn stalled(trace: &[Iteration]) -> bool {
    const MEASURES: [fn(&Accuracy) -> f64; 3] =
        [|a| a.relative_gap, |a| a.primal_infeasibility, |a| a.dual_infeasibility];
    let iteration = trace.len() - 1;
    if iteration <= STALL_WINDOW {
        return false;
    }
    let (before, recent) = trace.split_at(iteration - STALL_WINDOW);
    let best_of = |part: &[Iteration], measure: fn(&Accuracy) -> f64| {
        part.iter().map(|i| measure(&i.accuracy)).fold(f64::INFINITY, f64::min)
    };
    let no_progress =
        |measure: fn(&Accuracy) -> f64| best_of(recent, measure) > 0.9 * best_of(before, measure);
    let merit_before = best_of(before, merit);
    (merit_before <= STALL_MERIT && no_progress(merit)) || MEASURES.into_iter().all(no_progress)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn trace(rows: impl Iterator<Item = (f64, f64, f64)>) -> Vec<Iteration> {
        rows.enumerate()
            .map(|(iteration, (relative_gap, primal_infeasibility, dual_infeasibility))| {
                Iteration {
                    iteration,
                    primal_objective: 0.0,
                    dual_objective: 0.0,
                    accuracy: Accuracy { relative_gap, primal_infeasibility, dual_infeasibility },
                    mu: 1.0,
                    sigma: 0.0,
                    step_primal: 0.0,
                    step_dual: 0.0,
                }
            })
            .collect()
    }

    /// The crawl of an SROCR step without interior (slot 12 without direct links, energy
    /// splitting, M = 40): both residuals fixed near their values of iteration 12, the gap
    /// rising after it.
    #[test]
    fn a_crawl_far_from_a_solution_is_a_stall() {
        let rows = (0..40).map(|i| {
            if i <= 12 {
                (0.5 * 0.75f64.powi(i), 1e-4 * 2f64.powi(12 - i), 3e-5 * 2f64.powi(12 - i))
            } else {
                (0.03 + 0.05 * f64::from(i - 12), 1.07e-4, 3.4e-5)
            }
        });
        let trace = trace(rows);
        let first = (1..=trace.len()).find(|&n| stalled(&trace[..n])).map(|n| n - 1);
        // The first window without progress holds iterates 13 to 28, after the best at 12.
        assert_eq!(first, Some(12 + STALL_WINDOW + 1), "stalled at {first:?}");
    }

    /// Far from a solution the merit can sit at a gap of 0.9 while both residuals halve every
    /// other iteration (solves at M = 10 without direct links that end optimal after 34–36
    /// iterations): no stall.
    #[test]
    fn falling_residuals_under_a_flat_gap_are_progress() {
        let rows = (0..24).map(|i| (0.9, 2f64.powi(-i / 2), 2f64.powi(1 - i / 2)));
        let trace = trace(rows);
        assert!((1..=trace.len()).all(|n| !stalled(&trace[..n])));
    }

    /// A 2 × 2 problem with ⟨E₁₁, X⟩ = 0 and tr X = 1 has no interior: d = (−1, 0) certifies
    /// it (𝒜*(d) = −E₁₁ ⪯ 0, bᵀd = 0); d = (1, 0), d = (−1, 1e-3) and d = (0, −1) do not.
    #[test]
    fn the_no_interior_certificate_is_checked() {
        use crate::problem::{Block, ProblemBuilder};
        let mut builder = ProblemBuilder::new(vec![Block::symmetric(2)]);
        let corner = builder.add_constraint(0.0);
        builder.constraint_entry(corner, 0, 0, 0, faer::c64::new(1.0, 0.0));
        let trace = builder.add_constraint(1.0);
        for i in 0..2 {
            builder.constraint_entry(trace, 0, i, i, faer::c64::new(1.0, 0.0));
        }
        let data = Compiled::new(&builder.build().unwrap());
        let termination = Termination::new(&Settings::default());
        let mut pool = Pool::default();
        assert!(termination.reveals_no_interior(&data, &[-1.0, 0.0], &mut pool));
        assert!(termination.reveals_no_interior(&data, &[-3.0, 0.0], &mut pool));
        assert!(!termination.reveals_no_interior(&data, &[1.0, 0.0], &mut pool));
        assert!(!termination.reveals_no_interior(&data, &[-1.0, 1e-3], &mut pool));
        // 𝒜*(d) = −I ⪯ 0, but bᵀd = −1: tr X = 1 rules out no X ≻ 0.
        assert!(!termination.reveals_no_interior(&data, &[0.0, -1.0], &mut pool));
        assert!(!termination.reveals_no_interior(&data, &[0.0, 0.0], &mut pool));
    }

    /// Near a solution the merit alone decides: a gap stuck at 1e-5 while the residuals still
    /// fall (hinf1's kind) is a stall.
    #[test]
    fn a_gap_stuck_near_a_solution_is_a_stall() {
        let rows = (0..40).map(|i| (1e-5, 1e-6 * 0.8f64.powi(i), 1e-6 * 0.8f64.powi(i)));
        let trace = trace(rows);
        assert!(stalled(&trace));
    }
}
