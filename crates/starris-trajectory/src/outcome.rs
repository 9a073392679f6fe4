//! What Algorithm 2 reports: each P6 step and the whole block's status.

use starris_channel::{BlockReport, StatusCounts, Termination};
use starris_conic::Status;

/// What happened to one P6 step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepOutcome {
    /// The exact objective did not decrease and the gain order held: the step was taken.
    Accepted,
    /// The exact objective decreased at the candidate.
    ObjectiveDecreased,
    /// The conic solver did not solve P6.
    SolverFailed(Status),
}

/// One P6 solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrajectoryStep {
    /// The trust radius of this step, in metres.
    pub trust_radius_m: f64,
    /// The surrogate's prediction of the objective at the candidate: the exact objective at the
    /// expansion point plus the linear gain of P6 (NaN when the solver failed).
    pub surrogate_bps_hz: f64,
    /// Σ_n Σ_k R_kn at the candidate (NaN when the solver failed).
    pub exact_bps_hz: f64,
    /// Slots whose decoding order was re-sorted at the candidate (their exact gains broke it).
    pub resorted_slots: usize,
    /// What happened.
    pub outcome: StepOutcome,
}

/// The trajectory block's report (Algorithm 2); the proposal's trajectory and decisions are in
/// the [`starris_channel::BlockOutcome`] around it.
#[derive(Debug, Clone, PartialEq)]
pub struct TrajectoryReport {
    /// Σ_n Σ_k R_kn at the start.
    pub initial_objective_bps_hz: f64,
    /// Σ_n Σ_k R_kn at the proposed trajectory.
    pub objective_bps_hz: f64,
    /// How it ended: `converged` (an accepted step improved the exact objective by less than
    /// the relative tolerance), `trust-region-floor` (rejected steps shrank the trust radius
    /// below its floor) or `iteration-limit`; the trajectory is feasible in every case.
    pub termination: Termination,
    /// One entry per P6 solve.
    pub trace: Vec<TrajectoryStep>,
}

impl BlockReport for TrajectoryReport {
    fn counts(&self) -> StatusCounts {
        StatusCounts { steps: Some(self.trace.len()), ..StatusCounts::of([self.termination]) }
    }
}
