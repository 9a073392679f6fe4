//! The constraints of P4 on a trajectory (letter 7b, 7c and the reflection side of MODEL.md §1),
//! measured in metres: what every returned trajectory is checked against, by the optimiser and
//! by anyone re-checking a result.

use crate::scenario::{ValidScenario, distance};

/// The largest violation of each trajectory constraint, in metres (0 where it holds).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TrajectoryViolation {
    /// Distance of q_1 from the start and of q_{N+1} from the end (7b), the larger.
    pub endpoints_m: f64,
    /// Largest excess of ‖q_{n+1} − q_n‖ over D (7c).
    pub step_m: f64,
    /// Largest x_R − x_n when the scenario keeps the UAV on the reflection side.
    pub side_m: f64,
}

impl TrajectoryViolation {
    /// The largest of the three.
    pub fn largest_m(&self) -> f64 {
        self.endpoints_m.max(self.step_m).max(self.side_m)
    }
}

/// Measures every constraint of P4 on `trajectory_m` (N + 1 points, not checked for length).
pub fn trajectory_violation(s: &ValidScenario, trajectory_m: &[[f64; 2]]) -> TrajectoryViolation {
    let (Some(first), Some(last)) = (trajectory_m.first(), trajectory_m.last()) else {
        return TrajectoryViolation { endpoints_m: f64::INFINITY, ..Default::default() };
    };
    let endpoints_m = distance(*first, s.start_m()).max(distance(*last, s.end_m()));
    let step_m = trajectory_m
        .windows(2)
        .map(|w| (distance(w[0], w[1]) - s.max_step_m()).max(0.0))
        .fold(0.0, f64::max);
    let side_m = if s.stay_on_reflection_side() {
        let x_r = s.surface_position_m()[0];
        trajectory_m.iter().map(|q| (x_r - q[0]).max(0.0)).fold(0.0, f64::max)
    } else {
        0.0
    };
    TrajectoryViolation { endpoints_m, step_m, side_m }
}
