//! What a solve is asked for: the backend and its tolerances.

use crate::error::ConicError;

/// Which solver runs the model.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Backend {
    /// Chosen by the model's cones: the native SDP solver when the model has matrix variables
    /// or PSD constraints, Clarabel otherwise.
    Auto,
    /// Clarabel (interior point for LP, SOCP and exponential-cone programs; no PSD here).
    Clarabel,
    /// starris-sdp (linear, second-order, hyperbolic and PSD constraints; no exponential cone).
    NativeSdp,
}

/// Settings for [`crate::Model::solve`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct Settings {
    /// The backend.
    pub backend: Backend,
    /// Relative duality gap tolerance.
    pub tolerance_gap: f64,
    /// Feasibility tolerance.
    pub tolerance_feasibility: f64,
    /// Iteration cap.
    pub max_iterations: u32,
}

impl Settings {
    /// These settings changed by `change`: `Settings::default().with(|s| s.field = value)`.
    /// Settings are `#[non_exhaustive]` so that a new field is not a breaking change; this is
    /// how code outside the crate builds them.
    pub fn with(mut self, change: impl FnOnce(&mut Settings)) -> Settings {
        change(&mut self);
        self
    }
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            backend: Backend::Auto,
            tolerance_gap: 1e-8,
            tolerance_feasibility: 1e-8,
            max_iterations: 200,
        }
    }
}

impl Settings {
    /// The defaults with one tolerance for both the relative gap and feasibility.
    pub fn with_tolerance(tolerance: f64) -> Settings {
        Settings {
            tolerance_gap: tolerance,
            tolerance_feasibility: tolerance,
            ..Settings::default()
        }
    }

    /// Checks every field: tolerances in (0, 1), at least one iteration. Every solve checks
    /// its settings; callers that take a tolerance from a user can check it first.
    pub fn validate(&self) -> Result<(), ConicError> {
        for (field, value) in [
            ("tolerance_gap", self.tolerance_gap),
            ("tolerance_feasibility", self.tolerance_feasibility),
        ] {
            if !(value.is_finite() && value > 0.0 && value < 1.0) {
                return Err(ConicError::InvalidSetting {
                    field,
                    value,
                    reason: "must lie in (0, 1)",
                });
            }
        }
        if self.max_iterations == 0 {
            return Err(ConicError::InvalidSetting {
                field: "max_iterations",
                value: 0.0,
                reason: "must be at least 1",
            });
        }
        Ok(())
    }
}
