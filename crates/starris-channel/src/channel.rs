//! The channel model of MODEL.md §2: direct Rayleigh links, LoS cascades, combined channel g_kn (eq. 4).

use num_complex::Complex64;

use crate::error::{ChannelError, Reason};
use crate::fading::Fading;
use crate::geometry::{
    cos_surface_user, cos_uav_surface, steering_vector, surface_user_distance_m,
    uav_surface_distance_m, uav_user_distance_m,
};
use crate::scenario::ValidScenario;
use crate::side::Side;
use crate::surface::{SlotCoefficients, SurfaceKind};

/// Whether channels are in physical units or divided by σ (so that the noise power is 1).
///
/// Every optimisation layer works noise-normalised: raw gains are 1e-9…1e-13 against σ² = 1e-11,
/// which makes conic solvers fail or lie. Rates are the same either way.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Normalisation {
    /// Channels in √W units; noise power σ².
    Raw,
    /// Channels divided by σ; noise power 1.
    NoiseNormalised,
}

/// The channel of one scenario with one surface kind: everything but the UAV position is fixed.
#[derive(Debug, Clone)]
pub struct ChannelModel {
    scenario: ValidScenario,
    kind: SurfaceKind,
    fading: Fading,
    normalisation: Normalisation,
    /// σ-scaling applied to every channel (1 or 1/σ).
    amplitude_scale: f64,
    /// r_k of every user (surface–user link), of the length of its side's array.
    surface_user: Vec<Vec<Complex64>>,
}

impl ChannelModel {
    /// Builds the model; the fading must have the scenario's users and slots.
    pub fn new(
        scenario: &ValidScenario,
        kind: SurfaceKind,
        fading: &Fading,
        normalisation: Normalisation,
    ) -> Result<ChannelModel, ChannelError> {
        if fading.users() != scenario.users() {
            return Err(ChannelError::invalid(
                "fading",
                Reason::Length { got: fading.users(), expected: scenario.users() },
            ));
        }
        if fading.slots() != scenario.slots() {
            return Err(ChannelError::invalid(
                "fading[0]",
                Reason::Length { got: fading.slots(), expected: scenario.slots() },
            ));
        }
        // Only the conventional pair splits the surface, M/2 elements each.
        if kind == SurfaceKind::ConventionalPair && scenario.elements() % 2 == 1 {
            let value = scenario.elements();
            return Err(ChannelError::invalid("surface.elements", Reason::Odd { value }));
        }
        let o3 = scenario.exponents().surface_user;
        let xi = scenario.reference_gain();
        let per_side = kind.elements_per_side(scenario.elements());
        let surface_user = (0..scenario.users())
            .map(|k| {
                let amplitude = (xi / surface_user_distance_m(scenario, k).powf(o3)).sqrt();
                steering_vector(
                    cos_surface_user(scenario, k),
                    per_side,
                    scenario.spacing_wavelengths(),
                )
                .into_iter()
                .map(|a| a * amplitude)
                .collect()
            })
            .collect();
        let amplitude_scale = match normalisation {
            Normalisation::Raw => 1.0,
            Normalisation::NoiseNormalised => 1.0 / scenario.noise_w().sqrt(),
        };
        Ok(ChannelModel {
            scenario: scenario.clone(),
            kind,
            fading: fading.clone(),
            normalisation,
            amplitude_scale,
            surface_user,
        })
    }

    /// The model every optimisation layer works on: the fading drawn from the scenario's seed
    /// ([`Fading::for_scenario`]) and the channels noise-normalised.
    pub fn for_scenario(
        scenario: &ValidScenario,
        kind: SurfaceKind,
    ) -> Result<ChannelModel, ChannelError> {
        ChannelModel::new(
            scenario,
            kind,
            &Fading::for_scenario(scenario),
            Normalisation::NoiseNormalised,
        )
    }

    /// The scenario.
    pub fn scenario(&self) -> &ValidScenario {
        &self.scenario
    }

    /// The surface kind.
    pub fn kind(&self) -> SurfaceKind {
        self.kind
    }

    /// The fading realisation.
    pub fn fading(&self) -> &Fading {
        &self.fading
    }

    /// Raw or noise-normalised.
    pub fn normalisation(&self) -> Normalisation {
        self.normalisation
    }

    /// The noise power in this model's units: σ² in watts (raw) or 1 (normalised).
    pub fn noise_power(&self) -> f64 {
        match self.normalisation {
            Normalisation::Raw => self.scenario.noise_w(),
            Normalisation::NoiseNormalised => 1.0,
        }
    }

    /// Coefficients per side of this model's surface kind.
    pub fn elements_per_side(&self) -> usize {
        self.kind.elements_per_side(self.scenario.elements())
    }

    /// All channels of slot `slot` (from 0) with the UAV at `uav_m`.
    pub fn slot(&self, slot: usize, uav_m: [f64; 2]) -> Result<SlotChannel, ChannelError> {
        let s = &self.scenario;
        if slot >= s.slots() {
            return Err(ChannelError::invalid(
                "slot",
                Reason::OutOfRange { index: slot, len: s.slots() },
            ));
        }
        for value in uav_m {
            if !value.is_finite() {
                return Err(ChannelError::invalid("uav_m", Reason::NotFinite { value }));
            }
        }
        let (o1, o2) = (s.exponents().uav_user, s.exponents().uav_surface);
        let xi = s.reference_gain();
        let direct_amplitude = s.direct_link_amplitude() * self.amplitude_scale;
        let l = uav_surface_distance_m(s, uav_m);
        let uav_surface_amplitude = (xi / l.powf(o2)).sqrt() * self.amplitude_scale;
        let uav_surface: Vec<Complex64> = steering_vector(
            cos_uav_surface(s, uav_m),
            self.elements_per_side(),
            s.spacing_wavelengths(),
        )
        .into_iter()
        .map(|a| a * uav_surface_amplitude)
        .collect();
        let mut direct = Vec::with_capacity(s.users());
        let mut cascade = Vec::with_capacity(s.users());
        let mut sides = Vec::with_capacity(s.users());
        for k in 0..s.users() {
            let d = uav_user_distance_m(s, uav_m, k);
            // Exactly +0 without direct links (0 · h̃ can be −0, whose arg is π).
            direct.push(if direct_amplitude == 0.0 {
                Complex64::new(0.0, 0.0)
            } else {
                self.fading.get(k, slot) * ((xi / d.powf(o1)).sqrt() * direct_amplitude)
            });
            cascade.push(
                self.surface_user[k].iter().zip(&uav_surface).map(|(r, g)| r.conj() * g).collect(),
            );
            sides.push(s.side(k));
        }
        Ok(SlotChannel { direct, cascade, sides })
    }
}

/// The channels of one slot: the direct link h_kn and the cascade c_kn = conj(r_k) ∘ g_n.
///
/// With coefficients u of the user's side, g_kn = h_kn + Σ_m c_kn,m u_m. In the lifted form of
/// MODEL.md §3, v_kn = [c_knᵀ, h_kn] and |g_kn|² = Tr(V_kn E) with V = vᴴv, E = e eᴴ, e = [u; 1].
#[derive(Debug, Clone, PartialEq)]
pub struct SlotChannel {
    /// h_kn per user.
    pub direct: Vec<Complex64>,
    /// c_kn per user, of the length of the user's side array.
    pub cascade: Vec<Vec<Complex64>>,
    /// The side of each user.
    pub sides: Vec<Side>,
}

impl SlotChannel {
    /// Combined channels g_kn of every user for the given coefficients.
    pub fn combined(
        &self,
        coefficients: &SlotCoefficients,
    ) -> Result<Vec<Complex64>, ChannelError> {
        self.direct
            .iter()
            .zip(&self.cascade)
            .zip(&self.sides)
            .map(|((&h, c), &side)| {
                let u = coefficients.side(side);
                if u.len() != c.len() {
                    return Err(ChannelError::invalid(
                        side.to_string(),
                        Reason::Length { got: u.len(), expected: c.len() },
                    ));
                }
                Ok(h + c.iter().zip(u).map(|(c, u)| c * u).sum::<Complex64>())
            })
            .collect()
    }

    /// Channel gains |g_kn|² of every user for the given coefficients.
    pub fn gains(&self, coefficients: &SlotCoefficients) -> Result<Vec<f64>, ChannelError> {
        Ok(self.combined(coefficients)?.iter().map(|g| g.norm_sqr()).collect())
    }

    /// The lifted row vector v_kn = [c_knᵀ, h_kn] of user `user` (length M_side + 1).
    pub fn lifted(&self, user: usize) -> Vec<Complex64> {
        let mut v = self.cascade[user].clone();
        v.push(self.direct[user]);
        v
    }
}
