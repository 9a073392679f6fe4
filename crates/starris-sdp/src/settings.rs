//! The solver's settings, their validation, and the solver they validate into.

use serde::Serialize;

use crate::error::SdpError;

/// Solver settings. Check them with [`Settings::validate`]; the solver takes only the result.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
#[non_exhaustive]
pub struct Settings {
    /// Relative duality gap |⟨C,X⟩ − bᵀy| / (1 + |⟨C,X⟩| + |bᵀy|) for optimality.
    pub tolerance_gap: f64,
    /// Relative primal and dual residuals ‖b − 𝒜X‖/(1+‖b‖), ‖C − Z − 𝒜*y‖/(1+‖C‖) for optimality.
    pub tolerance_feasibility: f64,
    /// Certificate residual below which infeasibility is declared (see [`Status`](crate::Status)).
    pub tolerance_infeasibility: f64,
    /// Accuracy accepted as [`Status::NearOptimal`](crate::Status::NearOptimal) when the method cannot reach the tolerances.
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
    /// (SDPLIB's gpp100), and the solution lifted back; see
    /// [`Solution::removed_constraints`](crate::Solution::removed_constraints).
    pub facial_reduction: bool,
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

/// The interior-point solver with validated settings ([`Solver::solve`] runs it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Solver {
    pub(crate) settings: Settings,
}

impl Solver {
    /// The settings in use.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }
}
