//! When the method stops, and with which status: every termination test in one place.

use crate::block_diagonal::{BlockDiagonal, vector_norm};
use crate::dense::Pool;
use crate::residuals::Residuals;
use crate::settings::Settings;
use crate::solution::{Accuracy, Iteration, Status, Trouble};

/// Iterations over which progress is judged for [`Trouble::Stalled`].
const STALL_WINDOW: usize = 15;

/// The merit of an iterate: its worst of gap and residuals, max(gap, primal, dual).
pub(crate) fn merit(accuracy: &Accuracy) -> f64 {
    accuracy.relative_gap.max(accuracy.primal_infeasibility).max(accuracy.dual_infeasibility)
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

    /// The status the method ends with at the last iterate of `trace` (its `residuals`, μ and
    /// dual slack `z`), if it ends there; `best` is the accuracy of the best iterate so far.
    /// Tested in order: values not finite, optimality, the infeasibility certificates (see
    /// [`Status`]), the iteration cap, a stall.
    pub(crate) fn check(
        &self,
        residuals: &Residuals,
        mu: f64,
        z: &BlockDiagonal,
        trace: &[Iteration],
        best: Accuracy,
        pool: &mut Pool,
    ) -> Option<Status> {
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
            return Some(self.stopped(best, Trouble::Stalled));
        }
        None
    }
}

/// The best merit of the last [`STALL_WINDOW`] iterates is not 10% below the best before them,
/// near a solution or far from one (a problem without interior crawls there with steps below 1e-3
/// and a rising μ until they fall below 1e-10, a hundred iterations later).
fn stalled(trace: &[Iteration]) -> bool {
    let iteration = trace.len() - 1;
    if iteration <= STALL_WINDOW {
        return false;
    }
    let split = iteration - STALL_WINDOW;
    let best_of =
        |part: &[Iteration]| part.iter().map(|i| merit(&i.accuracy)).fold(f64::INFINITY, f64::min);
    let (before, recent) = (best_of(&trace[..split]), best_of(&trace[split..]));
    recent > 0.9 * before
}
