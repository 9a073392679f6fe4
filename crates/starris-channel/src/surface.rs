//! Surface kinds (STAR-RIS ES or MS, the conventional pair, none) and their per-slot coefficients.

use num_complex::Complex64;
use serde::{Deserialize, Serialize};

use crate::error::{ChannelError, Reason};
use crate::geometry::cos_uav_surface;
use crate::scenario::ValidScenario;
use crate::side::Side;

/// What stands at ω_R, and so which coefficient vectors each side has.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SurfaceKind {
    /// STAR-RIS, energy splitting: M elements serve both sides, β^r_m + β^t_m = 1, β ∈ [0, 1].
    EnergySplitting,
    /// STAR-RIS, mode selection: as energy splitting with every β ∈ {0, 1}.
    ModeSelection,
    /// A reflect-only and a transmit-only RIS of M/2 elements each, both at ω_R, each its own
    /// ULA starting at the first element; unit-modulus coefficients.
    ConventionalPair,
    /// No surface: direct links only.
    NoSurface,
}

impl SurfaceKind {
    /// Number of coefficients serving each side (the same for both) when the scenario has
    /// `elements` = M.
    pub fn elements_per_side(self, elements: usize) -> usize {
        match self {
            SurfaceKind::EnergySplitting | SurfaceKind::ModeSelection => elements,
            SurfaceKind::ConventionalPair => elements / 2,
            SurfaceKind::NoSurface => 0,
        }
    }
}

/// The coefficients u_m = √β_m e^{jθ_m} of both sides in one slot.
///
/// Convention: they enter the channel as g_kn = h_kn + r_kᴴ diag(u) g_n (the letter writes u
/// with a conjugate transpose in its definition; we name the vector that multiplies directly).
#[derive(Debug, Clone, PartialEq)]
pub struct SlotCoefficients {
    /// Coefficients serving the reflection side (length `elements_per_side`).
    pub reflection: Vec<Complex64>,
    /// Coefficients serving the transmission side (length `elements_per_side`).
    pub transmission: Vec<Complex64>,
}

impl SlotCoefficients {
    /// Builds coefficients from amplitudes β (energy fractions) and phases θ in radians.
    pub fn from_polar(
        reflection: (&[f64], &[f64]),
        transmission: (&[f64], &[f64]),
    ) -> SlotCoefficients {
        let side = |(beta, theta): (&[f64], &[f64])| {
            beta.iter()
                .zip(theta)
                .map(|(&b, &t)| Complex64::from_polar(b.max(0.0).sqrt(), t))
                .collect()
        };
        SlotCoefficients { reflection: side(reflection), transmission: side(transmission) }
    }

    /// The coefficients that keep every cascade aligned when the UAV moves from `from_m` to
    /// `to_m` (MODEL.md §4): u′_m = u_m e^{+j2π(d/λ) m (φ′ − φ)}, β unchanged, with m the
    /// element's index in its own array (each conventional RIS counts from its first element).
    /// Element m of g_n turns by e^{−j2π(d/λ) m (φ′ − φ)}, so every user's cascade
    /// Σ_m c_km u_m keeps its phase and scales by exactly (l/l′)^{o₂/2}.
    pub fn following_uav(
        &self,
        scenario: &ValidScenario,
        from_m: [f64; 2],
        to_m: [f64; 2],
    ) -> SlotCoefficients {
        let turn = 2.0
            * std::f64::consts::PI
            * scenario.spacing_wavelengths()
            * (cos_uav_surface(scenario, to_m) - cos_uav_surface(scenario, from_m));
        let side = |u: &[Complex64]| -> Vec<Complex64> {
            u.iter()
                .enumerate()
                .map(|(m, u)| u * Complex64::from_polar(1.0, turn * m as f64))
                .collect()
        };
        SlotCoefficients {
            reflection: side(&self.reflection),
            transmission: side(&self.transmission),
        }
    }

    /// Plain starting coefficients for `kind` with `per_side` coefficients per side, all phases 0:
    /// β = 1/2 on both sides (energy splitting), the first half of the elements reflecting and
    /// the rest transmitting (mode selection), β = 1 (conventional pair), none (no surface).
    pub fn initial(kind: SurfaceKind, per_side: usize) -> SlotCoefficients {
        let (reflection, transmission): (Vec<f64>, Vec<f64>) = match kind {
            SurfaceKind::EnergySplitting => (vec![0.5; per_side], vec![0.5; per_side]),
            SurfaceKind::ModeSelection => (0..per_side)
                .map(|m| if m < per_side / 2 { (1.0, 0.0) } else { (0.0, 1.0) })
                .unzip(),
            SurfaceKind::ConventionalPair => (vec![1.0; per_side], vec![1.0; per_side]),
            SurfaceKind::NoSurface => (Vec::new(), Vec::new()),
        };
        let zero = vec![0.0; reflection.len()];
        SlotCoefficients::from_polar((&reflection, &zero), (&transmission, &zero))
    }

    /// The coefficients serving `side`.
    pub fn side(&self, side: Side) -> &[Complex64] {
        match side {
            Side::Reflection => &self.reflection,
            Side::Transmission => &self.transmission,
        }
    }

    /// Energy fractions β_m = |u_m|² of one side.
    pub fn beta(&self, side: Side) -> Vec<f64> {
        self.side(side).iter().map(|u| u.norm_sqr()).collect()
    }

    /// Phases θ_m = arg u_m of one side, in [0, 2π).
    pub fn theta_rad(&self, side: Side) -> Vec<f64> {
        self.side(side).iter().map(|u| u.arg().rem_euclid(std::f64::consts::TAU)).collect()
    }

    /// The largest violation of the kind's constraints (0 when feasible): β outside [0, 1],
    /// |β^r + β^t − 1| for a STAR-RIS, the distance of β to {0, 1} for mode selection, and
    /// |β − 1| for the conventional pair. Lengths that do not fit the kind are an error.
    pub fn largest_violation(
        &self,
        kind: SurfaceKind,
        elements: usize,
    ) -> Result<f64, ChannelError> {
        let expected = kind.elements_per_side(elements);
        for (side, name) in [(Side::Reflection, "reflection"), (Side::Transmission, "transmission")]
        {
            let got = self.side(side).len();
            if got != expected {
                return Err(ChannelError::invalid(name, Reason::Length { got, expected }));
            }
        }
        let (br, bt) = (self.beta(Side::Reflection), self.beta(Side::Transmission));
        let range = |b: f64| (b - 1.0).max(-b).max(0.0);
        let mut worst = br.iter().chain(&bt).map(|&b| range(b)).fold(0.0, f64::max);
        match kind {
            SurfaceKind::EnergySplitting | SurfaceKind::ModeSelection => {
                for (&r, &t) in br.iter().zip(&bt) {
                    worst = worst.max((r + t - 1.0).abs());
                    if kind == SurfaceKind::ModeSelection {
                        worst = worst.max(r.min(1.0 - r).abs());
                    }
                }
            }
            SurfaceKind::ConventionalPair => {
                worst = br.iter().chain(&bt).map(|&b| (b - 1.0).abs()).fold(worst, f64::max);
            }
            SurfaceKind::NoSurface => {}
        }
        Ok(worst)
    }
}
