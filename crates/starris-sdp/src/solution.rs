//! What a solve returns: its status, accuracy, trace and solution (plain types).

use std::time::Duration;

use faer::{Mat, c64};
use serde::Serialize;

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
    /// No progress over the last fifteen iterates: the best max(gap, residuals) not 10% below
    /// the best before them near a solution (≤ 1e-3), or none of the gap and the residuals
    /// 10% below its best before them anywhere.
    Stalled,
    /// A stall (as [`Trouble::Stalled`]) whose multipliers grew along a direction d that
    /// certifies that no X is strictly feasible: W = −𝒜*(d) ⪰ 0 and bᵀd = 0, so every feasible
    /// X has ⟨W, X⟩ = 0 and lies in W's null space, a face of the cone that no single constraint
    /// shows (facial reduction removes only those). d is the change of y over the stall's
    /// iterates, and the certificate is accepted at `tolerance_near`: λ_min(W) ≥ −tol ‖W‖_F and
    /// |bᵀd| ≤ tol ‖b‖ ‖d‖. SDPLIB's hinf1 ends so.
    NoInterior,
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
    /// Constraints removed by facial reduction (see
    /// [`Settings::facial_reduction`](crate::Settings::facial_reduction)), in
    /// increasing order: the method ran on the problem without them, restricted to their face,
    /// and their multipliers in `y` were recovered afterwards so that Z ⪰ 0. X, y, Z, the
    /// objectives and `accuracy` are the original problem's.
    pub removed_constraints: Vec<usize>,
    /// Wall time of the solve.
    pub solve_time: Duration,
}
