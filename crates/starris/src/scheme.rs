//! The schemes a run can use: the letter's three surfaces and three baselines (MODEL.md §6).

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};
use starris_channel::SurfaceKind;

use crate::error::StarrisError;
use starris_channel::Block;

/// What is optimised, and with which surface.
///
/// | scheme | surface | coefficients | trajectory | power |
/// |---|---|---|---|---|
/// | `energy-splitting` | STAR-RIS, β ∈ [0, 1] | SROCR | SCA | SCA |
/// | `mode-selection` | STAR-RIS, β ∈ {0, 1} | SROCR, rounded, phases re-solved | SCA | SCA |
/// | `conventional-ris` | reflect-only + transmit-only RIS, M/2 each | SROCR, unit modulus | SCA | SCA |
/// | `no-surface` | none | — | SCA | SCA |
/// | `random-phase` | STAR-RIS, β = 1/2, random θ | held | SCA | SCA |
/// | `straight-line` | STAR-RIS, energy splitting | SROCR | held on the straight line | SCA |
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Scheme {
    /// The letter's proposal: STAR-RIS with energy splitting, all three blocks.
    EnergySplitting,
    /// STAR-RIS with mode selection (each element all-reflect or all-transmit).
    ModeSelection,
    /// A reflect-only and a transmit-only conventional RIS of M/2 elements each.
    ConventionalRis,
    /// No surface: direct links only, trajectory and power optimised.
    NoSurface,
    /// STAR-RIS with β = 1/2 and phases drawn uniformly at random (held), trajectory and power
    /// optimised.
    RandomPhase,
    /// Energy splitting with the trajectory held on the straight line.
    StraightLine,
}

impl Scheme {
    /// Every scheme, in the order of the table above.
    pub const ALL: [Scheme; 6] = [
        Scheme::EnergySplitting,
        Scheme::ModeSelection,
        Scheme::ConventionalRis,
        Scheme::NoSurface,
        Scheme::RandomPhase,
        Scheme::StraightLine,
    ];

    /// The scheme's name on the command line and in result files.
    pub fn name(self) -> &'static str {
        match self {
            Scheme::EnergySplitting => "energy-splitting",
            Scheme::ModeSelection => "mode-selection",
            Scheme::ConventionalRis => "conventional-ris",
            Scheme::NoSurface => "no-surface",
            Scheme::RandomPhase => "random-phase",
            Scheme::StraightLine => "straight-line",
        }
    }

    /// The names of every scheme.
    pub fn names() -> Vec<&'static str> {
        Scheme::ALL.iter().map(|s| s.name()).collect()
    }

    /// The surface the scheme's channel model has.
    pub fn surface(self) -> SurfaceKind {
        match self {
            Scheme::EnergySplitting | Scheme::RandomPhase | Scheme::StraightLine => {
                SurfaceKind::EnergySplitting
            }
            Scheme::ModeSelection => SurfaceKind::ModeSelection,
            Scheme::ConventionalRis => SurfaceKind::ConventionalPair,
            Scheme::NoSurface => SurfaceKind::NoSurface,
        }
    }

    /// Whether the beamforming block runs.
    pub fn optimises_coefficients(self) -> bool {
        !matches!(self, Scheme::NoSurface | Scheme::RandomPhase)
    }

    /// Whether its initial point draws random phases from the seed (stream 1, MODEL.md §1).
    pub fn draws_random_phases(self) -> bool {
        self == Scheme::RandomPhase
    }

    /// Whether the trajectory block runs.
    pub fn optimises_trajectory(self) -> bool {
        self != Scheme::StraightLine
    }

    /// The blocks an outer iteration runs for this scheme, in the letter's order.
    pub fn blocks(self) -> Vec<Block> {
        [
            (Block::Beamforming, self.optimises_coefficients()),
            (Block::Trajectory, self.optimises_trajectory()),
            (Block::Power, true),
        ]
        .into_iter()
        .filter_map(|(block, runs)| runs.then_some(block))
        .collect()
    }
}

impl fmt::Display for Scheme {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Scheme {
    type Err = StarrisError;
    fn from_str(name: &str) -> Result<Scheme, StarrisError> {
        Scheme::ALL.into_iter().find(|s| s.name() == name).ok_or_else(|| {
            StarrisError::UnknownScheme { name: name.to_owned(), known: Scheme::names().join(", ") }
        })
    }
}
