//! The settings of Algorithm 2.

use starris_conic::Settings;

use crate::error::TrajectoryError;

/// Settings of Algorithm 2, checked by [`TrajectorySettings::validate`].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
#[non_exhaustive]
pub struct TrajectorySettings {
    /// Stop when an accepted step raises the exact objective by less than this, relative
    /// (the letter's δ).
    pub relative_tolerance: f64,
    /// Cap on P6 solves.
    pub max_iterations: usize,
    /// The first trust radius ‖q_n − q_n⁰‖ ≤ r, in metres.
    pub initial_trust_radius_m: f64,
    /// Stop when a rejected step halves the radius below this, in metres.
    pub min_trust_radius_m: f64,
    /// The radius never grows beyond this, in metres.
    pub max_trust_radius_m: f64,
    /// P6 keeps its step-length and side constraints this far inside, in metres, so that the
    /// solver's feasibility tolerance cannot push a returned point over them.
    pub margin_m: f64,
    /// Gap and feasibility tolerance handed to the conic solver.
    pub solver_tolerance: f64,
    /// Whether each candidate's surface phases follow the UAV
    /// ([`SlotCoefficients::following_uav`]), which keeps every cascade aligned and makes the
    /// letter's eq. 15 with constant C, F, G exact (MODEL.md §4); `false` holds the coefficients
    /// as the letter's Algorithm 2 is written.
    ///
    /// [`SlotCoefficients::following_uav`]: starris_channel::SlotCoefficients::following_uav
    pub coefficients_follow_uav: bool,
}

impl TrajectorySettings {
    /// These settings changed by `change`: `TrajectorySettings::default().with(|s| s.field = value)`.
    /// Settings are `#[non_exhaustive]` so that a new field is not a breaking change; this is
    /// how code outside the crate builds them.
    pub fn with(mut self, change: impl FnOnce(&mut TrajectorySettings)) -> TrajectorySettings {
        change(&mut self);
        self
    }
}

impl Default for TrajectorySettings {
    fn default() -> Self {
        TrajectorySettings {
            relative_tolerance: 1e-6,
            max_iterations: 60,
            initial_trust_radius_m: 10.0,
            min_trust_radius_m: 1e-2,
            max_trust_radius_m: 100.0,
            margin_m: 1e-6,
            solver_tolerance: 1e-9,
            coefficients_follow_uav: true,
        }
    }
}

impl TrajectorySettings {
    /// Checks every field; the error names the first one out of range.
    pub(crate) fn check(&self) -> Result<(), TrajectoryError> {
        let check = |field, value: f64, ok: bool, reason| {
            if value.is_finite() && ok {
                Ok(())
            } else {
                Err(TrajectoryError::InvalidSetting { field, value, reason })
            }
        };
        let r = self;
        let tolerance = "must lie in (0, 1)";
        let (rel, solver) = (r.relative_tolerance, r.solver_tolerance);
        check("relative_tolerance", rel, rel > 0.0 && rel < 1.0, tolerance)?;
        // The same range the conic layer checks when it solves, so that a bad value is refused
        // here, under its own name, before a run starts.
        let solver_ok = Settings::with_tolerance(solver).validate().is_ok();
        check("solver_tolerance", solver, solver_ok, tolerance)?;
        check("margin_m", r.margin_m, r.margin_m >= 0.0, "must not be negative")?;
        let (min, initial, max) =
            (r.min_trust_radius_m, r.initial_trust_radius_m, r.max_trust_radius_m);
        check("min_trust_radius_m", min, min > 0.0, "must be positive")?;
        check("max_trust_radius_m", max, max >= min, "must not be below min_trust_radius_m")?;
        check(
            "initial_trust_radius_m",
            initial,
            (min..=max).contains(&initial),
            "must lie between min_trust_radius_m and max_trust_radius_m",
        )?;
        if r.max_iterations == 0 {
            return Err(TrajectoryError::InvalidSetting {
                field: "max_iterations",
                value: 0.0,
                reason: "must be at least 1",
            });
        }
        Ok(())
    }
}
