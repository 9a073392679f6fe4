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
/// | `start` | `straight-line` | the initial trajectory ([`Start`]; not written at its default) |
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
    /// The initial trajectory. Left out of serialised settings at its default, so that the
    /// results and case ids of runs that do not use it are unchanged.
    #[serde(skip_serializing_if = "Start::is_straight_line")]
    pub start: Start,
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
            start: Start::StraightLine,
            beamforming: BeamformingSettings::default(),
            trajectory: TrajectorySettings::default(),
            power: PowerSettings::default(),
        }
    }
}

/// The most threads a run accepts (a guard against a typo that would start a million).
pub const MAX_THREADS: usize = 1024;

/// The initial trajectory of a run (MODEL.md §6, "Starts"); the coefficients and powers start
/// as the initial point's on it.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default, Serialize, Deserialize,
)]
#[serde(rename_all = "kebab-case")]
pub enum Start {
    /// The letter's: the straight line at uniform speed.
    #[default]
    StraightLine,
    /// The hand-made fly–hover–leave trajectory, hovering 0.5 m beside the surface.
    Hover,
    /// The grid dynamic programme's trajectory ([`crate::dp_trajectory`], default grid).
    DpGrid,
}

impl Start {
    /// Every start, in the order above.
    pub const ALL: [Start; 3] = [Start::StraightLine, Start::Hover, Start::DpGrid];

    /// The name in settings and study files.
    pub fn name(self) -> &'static str {
        match self {
            Start::StraightLine => "straight-line",
            Start::Hover => "hover",
            Start::DpGrid => "dp-grid",
        }
    }

    /// Whether this is the default start (serde's `skip_serializing_if`).
    pub fn is_straight_line(&self) -> bool {
        *self == Start::StraightLine
    }
}

impl std::fmt::Display for Start {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Start {
    type Err = String;

    fn from_str(text: &str) -> Result<Start, String> {
        Start::ALL.into_iter().find(|start| start.name() == text).ok_or_else(|| {
            format!("unknown start `{text}`; known starts: straight-line, hover, dp-grid")
        })
    }
}
