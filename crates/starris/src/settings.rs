//! The settings of a joint run: the outer loop's and each block's own.

use serde::{Deserialize, Serialize};
use starris_power::PowerSettings;
use starris_srocr::BeamformingSettings;
use starris_trajectory::TrajectorySettings;

/// Settings of a joint run, checked by [`JointSettings::validate`].
///
/// | field | default | meaning |
/// |---|---|---|
/// | `relative_tolerance` | 1e-3 | stop when an outer iteration gains less than this fraction (MODEL.md §6's δ'') |
/// | `max_outer_iterations` | 20 | cap on outer iterations |
/// | `threads` | 1 | threads of the beamforming and power blocks (their slots are independent) |
/// | `beamforming`, `trajectory`, `power` | each crate's defaults | the blocks' own settings |
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
#[non_exhaustive]
pub struct JointSettings {
    /// Relative improvement of one outer iteration below which the run has converged.
    pub relative_tolerance: f64,
    /// Cap on outer iterations.
    pub max_outer_iterations: usize,
    /// Threads of the beamforming and power blocks. Results do not depend on it.
    pub threads: usize,
    /// Algorithm 1's settings.
    pub beamforming: BeamformingSettings,
    /// Algorithm 2's settings.
    pub trajectory: TrajectorySettings,
    /// Algorithm 3's settings.
    pub power: PowerSettings,
}

impl JointSettings {
    /// These settings changed by `change`: `JointSettings::default().with(|s| s.field = value)`.
    /// Settings are `#[non_exhaustive]` so that a new field is not a breaking change; this is
    /// how code outside the crate builds them.
    pub fn with(mut self, change: impl FnOnce(&mut JointSettings)) -> JointSettings {
        change(&mut self);
        self
    }
}

impl Default for JointSettings {
    fn default() -> JointSettings {
        JointSettings {
            relative_tolerance: 1e-3,
            max_outer_iterations: 20,
            threads: 1,
            beamforming: BeamformingSettings::default(),
            trajectory: TrajectorySettings::default(),
            power: PowerSettings::default(),
        }
    }
}

/// The most threads a run accepts (a guard against a typo that would start a million).
pub const MAX_THREADS: usize = 1024;
