//! The trajectory block: the runner [`TrajectoryOptimiser`] its settings validate into, and the
//! block contract.

use starris_channel::{Block, BlockControl, BlockInput, BlockOptimiser, BlockOutcome};

use crate::algorithm::algorithm_2;
use crate::error::TrajectoryError;
use crate::outcome::TrajectoryReport;
use crate::settings::TrajectorySettings;

impl TrajectorySettings {
    /// Checks every field (the error names the first one out of range) and returns the
    /// optimiser that runs with them.
    pub fn validate(self) -> Result<TrajectoryOptimiser, TrajectoryError> {
        self.check()?;
        Ok(TrajectoryOptimiser { settings: self })
    }
}

/// Runs Algorithm 2; built by [`TrajectorySettings::validate`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrajectoryOptimiser {
    settings: TrajectorySettings,
}

impl TrajectoryOptimiser {
    /// The settings it runs with.
    pub fn settings(&self) -> &TrajectorySettings {
        &self.settings
    }

    /// The same optimiser with the coefficients held while the UAV moves
    /// ([`TrajectorySettings::coefficients_follow_uav`] off; every other setting stays valid).
    pub fn holding_coefficients(self) -> TrajectoryOptimiser {
        TrajectoryOptimiser { settings: self.settings.with(|d| d.coefficients_follow_uav = false) }
    }
}

impl BlockOptimiser for TrajectoryOptimiser {
    const BLOCK: Block = Block::Trajectory;
    type Report = TrajectoryReport;
    type Error = TrajectoryError;

    /// The trajectory block of Algorithm 4: Algorithm 2 from the input's feasible trajectory
    /// with every slot's coefficients, powers and decoding order held, on a noise-normalised or
    /// raw model alike. It solves one P6 at a time on the calling thread (the control's thread
    /// count does not change it), checks the stop flag before each and reports each.
    ///
    /// Each P6 (letter eq. 20, with the corrections of MODEL.md §4) linearises the gains in the
    /// slack distances l_n, j_kn with C, F, G held at the expansion point (the letter's phase
    /// alignment), adds a trust region ‖q_n − q_n⁰‖ ≤ r, and is solved by Clarabel. A candidate is
    /// accepted only when the exact objective, recomputed from the channel model at the new points,
    /// does not decrease; by default its coefficients follow the UAV
    /// ([`TrajectorySettings::coefficients_follow_uav`]), so the phase alignment the surrogate
    /// assumes holds exactly, and otherwise they are held. A slot whose exact gains at the candidate break
    /// its decoding order (7h) is re-sorted before that evaluation, its power values re-assigned
    /// non-increasing along the new order (7i), so every evaluated point is feasible for P; the
    /// proposal carries the decisions in force: the coefficients as given (followed to the new
    /// trajectory when [`TrajectorySettings::coefficients_follow_uav`]), the decoding orders
    /// and power assignments re-sorted where accepted steps broke the gain order (7h). On acceptance
    /// the radius doubles when the step realised at least half its predicted gain; on rejection it
    /// halves.
    fn propose(
        &self,
        input: &BlockInput<'_>,
        control: &BlockControl<'_>,
    ) -> Result<BlockOutcome<TrajectoryReport>, TrajectoryError> {
        algorithm_2(&self.settings, input, control)
    }
}
