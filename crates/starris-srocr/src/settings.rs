//! The settings of every beamformer: Algorithm 1's, the method choice, and the fast
//! beamformers' ascent limits.

use crate::error::SrocrError;

/// Settings of Algorithm 1; [`BeamformingSettings::validate`] turns them into the
/// [`crate::Beamformer`] that runs it.
///
/// | field | default | meaning |
/// |---|---|---|
/// | `rank_tolerance` (υ) | 1e-4 | stop once λ_max/Tr ≥ 1 − υ on every side … |
/// | `objective_tolerance` | 1e-6 | … and the SDP objective changed by less than this, relative |
/// | `delta_floor` | 1e-6 | stop when halving Δ takes it below this |
/// | `initial_delta` | `None` | Δ⁰; `None`: 0.5 (1 − λ_max/Tr) of the relaxed solution, per side |
/// | `max_iterations` | 50 | cap on P3 solves per run |
/// | `solver_tolerance` | 1e-8 | relative gap and residual tolerance of each SDP |
/// | `method` | `srocr` | the beamformer: `srocr` (Algorithm 1), `aligned` or `gradient` |
/// | `gradient_tolerance` | 1e-9 | `gradient`: stop when an iteration gains less, relative |
/// | `gradient_max_iterations` | 500 | `gradient`: cap on iterations per start |
/// | `rank_one_polish` | `true` | `srocr`: ascend from rank-one points (MODEL.md §8) |
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
#[non_exhaustive]
pub struct BeamformingSettings {
    /// υ: the rank criterion |1 − λ_max/Tr| ≤ υ.
    pub rank_tolerance: f64,
    /// Relative change of the SDP objective below which it has converged.
    pub objective_tolerance: f64,
    /// Floor of the SROCR step Δ.
    pub delta_floor: f64,
    /// Δ⁰ (the same on both sides); `None` for the rule in the table.
    pub initial_delta: Option<f64>,
    /// Cap on P3 solves per run (mode selection runs twice).
    pub max_iterations: usize,
    /// Tolerance of each SDP.
    pub solver_tolerance: f64,
    /// Which beamformer runs (MODEL.md §3).
    pub method: BeamformingMethod,
    /// `gradient`: relative gain of an iteration below which the ascent stops.
    pub gradient_tolerance: f64,
    /// `gradient`: cap on iterations per start.
    pub gradient_max_iterations: usize,
    /// `srocr`: once every side's solution is rank one, the extracted point is improved by the
    /// `gradient` ascent (same feasible set and limits) before it becomes the next Taylor point
    /// (MODEL.md §8); `false` runs Algorithm 1 as the letter writes it.
    pub rank_one_polish: bool,
}

impl BeamformingSettings {
    /// These settings changed by `change`: `BeamformingSettings::default().with(|s| s.field = value)`.
    /// Settings are `#[non_exhaustive]` so that a new field is not a breaking change; this is
    /// how code outside the crate builds them.
    pub fn with(mut self, change: impl FnOnce(&mut BeamformingSettings)) -> BeamformingSettings {
        change(&mut self);
        self
    }
}

/// The beamformer of a slot (MODEL.md §3); every one keeps the decoding order feasible and never
/// returns a slot below its start by the exact sum rate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BeamformingMethod {
    /// Algorithm 1: SCA with SROCR on the lifted SDP P3 (the letter's method).
    #[default]
    Srocr,
    /// Closed form: each side co-phased to one of its users, the split or the element
    /// assignment searched on the exact sum rate; no solver.
    Aligned,
    /// L-BFGS ascent on the exact sum rate, from `aligned` and from the slot's start.
    Gradient,
}

impl BeamformingMethod {
    /// Every method, in the order of the CLI's help.
    pub const ALL: [BeamformingMethod; 3] =
        [BeamformingMethod::Srocr, BeamformingMethod::Aligned, BeamformingMethod::Gradient];

    /// The name in settings files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            BeamformingMethod::Srocr => "srocr",
            BeamformingMethod::Aligned => "aligned",
            BeamformingMethod::Gradient => "gradient",
        }
    }
}

impl std::fmt::Display for BeamformingMethod {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for BeamformingMethod {
    type Err = SrocrError;

    fn from_str(text: &str) -> Result<Self, Self::Err> {
        BeamformingMethod::ALL
            .into_iter()
            .find(|method| method.name() == text)
            .ok_or_else(|| SrocrError::UnknownMethod { name: text.to_owned() })
    }
}

impl Default for BeamformingSettings {
    fn default() -> Self {
        BeamformingSettings {
            rank_tolerance: 1e-4,
            objective_tolerance: 1e-6,
            delta_floor: 1e-6,
            initial_delta: None,
            max_iterations: 50,
            solver_tolerance: 1e-8,
            method: BeamformingMethod::Srocr,
            gradient_tolerance: 1e-9,
            gradient_max_iterations: 500,
            rank_one_polish: true,
        }
    }
}

impl BeamformingSettings {
    /// Checks every field; the error names the first one out of range.
    pub(crate) fn check(&self) -> Result<(), SrocrError> {
        let check = |field, value: f64, ok: bool, reason| {
            if value.is_finite() && ok {
                Ok(())
            } else {
                Err(SrocrError::InvalidSetting { field, value, reason })
            }
        };
        let (rank, objective) = (self.rank_tolerance, self.objective_tolerance);
        check("rank_tolerance", rank, rank > 0.0 && rank < 1.0, "must lie in (0, 1)")?;
        check("objective_tolerance", objective, objective > 0.0, "must be positive")?;
        check("delta_floor", self.delta_floor, self.delta_floor > 0.0, "must be positive")?;
        if let Some(delta) = self.initial_delta {
            check("initial_delta", delta, delta > 0.0 && delta <= 1.0, "must lie in (0, 1]")?;
        }
        let solver = self.solver_tolerance;
        check("solver_tolerance", solver, solver > 0.0 && solver < 1e-2, "must lie in (0, 0.01)")?;
        let gradient = self.gradient_tolerance;
        check(
            "gradient_tolerance",
            gradient,
            gradient > 0.0 && gradient < 1.0,
            "must lie in (0, 1)",
        )?;
        for (field, cap) in [
            ("max_iterations", self.max_iterations),
            ("gradient_max_iterations", self.gradient_max_iterations),
        ] {
            if cap == 0 {
                return Err(SrocrError::InvalidSetting {
                    field,
                    value: 0.0,
                    reason: "must be at least 1",
                });
            }
        }
        Ok(())
    }
}
