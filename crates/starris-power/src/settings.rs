//! The settings of Algorithm 3.

use crate::error::PowerError;

/// Settings of the SCA loop.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
#[non_exhaustive]
pub struct PowerSettings {
    /// Stop when the exact sum rate improves by less than this, relative (the letter's δ').
    pub relative_tolerance: f64,
    /// Iteration cap (P8 solves per slot).
    pub max_iterations: usize,
    /// Relative gap and feasibility tolerance handed to the conic solver for each P8.
    pub solver_tolerance: f64,
    /// On an objective other than the letter's sum rate, stop the minorise–maximise loop when
    /// a step raises the objective by less than this, relative (MODEL.md §9). Left out of
    /// serialised settings at its default.
    #[serde(skip_serializing_if = "is_default_objective_tolerance")]
    pub objective_relative_tolerance: f64,
}

impl PowerSettings {
    /// These settings changed by `change`: `PowerSettings::default().with(|s| s.field = value)`.
    /// Settings are `#[non_exhaustive]` so that a new field is not a breaking change; this is
    /// how code outside the crate builds them.
    pub fn with(mut self, change: impl FnOnce(&mut PowerSettings)) -> PowerSettings {
        change(&mut self);
        self
    }
}

impl Default for PowerSettings {
    fn default() -> Self {
        PowerSettings {
            relative_tolerance: 1e-10,
            max_iterations: 50,
            solver_tolerance: 1e-10,
            objective_relative_tolerance: DEFAULT_OBJECTIVE_TOLERANCE,
        }
    }
}

/// The default of [`PowerSettings::objective_relative_tolerance`]: a thousandth of the outer
/// loop's δ'' (MODEL.md §6).
const DEFAULT_OBJECTIVE_TOLERANCE: f64 = 1e-6;

/// Whether `tolerance` is the default (serde's `skip_serializing_if`).
fn is_default_objective_tolerance(tolerance: &f64) -> bool {
    *tolerance == DEFAULT_OBJECTIVE_TOLERANCE
}

impl PowerSettings {
    /// Checks every field; the error names the first one out of range.
    pub(crate) fn check(&self) -> Result<(), PowerError> {
        let positive = |field, value: f64| {
            if value.is_finite() && value > 0.0 && value < 1.0 {
                Ok(())
            } else {
                Err(PowerError::InvalidSetting { field, value, reason: "must lie in (0, 1)" })
            }
        };
        positive("relative_tolerance", self.relative_tolerance)?;
        positive("solver_tolerance", self.solver_tolerance)?;
        positive("objective_relative_tolerance", self.objective_relative_tolerance)?;
        if self.max_iterations == 0 {
            return Err(PowerError::InvalidSetting {
                field: "max_iterations",
                value: 0.0,
                reason: "must be at least 1",
            });
        }
        Ok(())
    }
}
