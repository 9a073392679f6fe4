//! Link budgets before any optimisation: mean direct-link and coherent-cascade SNRs at full
//! power, and an upper bound of every rate wherever the UAV flies.

use crate::fading::Fading;
use crate::geometry::{surface_user_distance_m, uav_surface_distance_m, uav_user_distance_m};
use crate::scenario::ValidScenario;

/// Mean SNR of the direct link of `user` with the whole budget P_max, in dB:
/// P_max ξ 10^(−L/10) d_kn^{−o₁} / σ² with the direct-link loss L applied (the fading has unit
/// mean power); −∞ when the scenario has no direct links.
pub fn mean_direct_snr_db(s: &ValidScenario, uav_m: [f64; 2], user: usize) -> f64 {
    let o1 = s.exponents().uav_user;
    let gain = s.reference_gain() * s.direct_link_amplitude().powi(2)
        / uav_user_distance_m(s, uav_m, user).powf(o1);
    10.0 * (s.max_power_w() * gain / s.noise_w()).log10()
}

/// SNR of the cascaded link of `user` with all `elements` coefficients phase-aligned at β = 1,
/// the whole budget P_max, and no direct link, in dB: P_max M² ξ² l_n^{−o₂} e_k^{−o₃} / σ².
pub fn coherent_cascade_snr_db(
    s: &ValidScenario,
    uav_m: [f64; 2],
    user: usize,
    elements: usize,
) -> f64 {
    let (o2, o3) = (s.exponents().uav_surface, s.exponents().surface_user);
    let amplitude = elements as f64
        * s.reference_gain()
        * (uav_surface_distance_m(s, uav_m).powf(o2) * surface_user_distance_m(s, user).powf(o3))
            .sqrt()
            .recip();
    10.0 * (s.max_power_w() * amplitude * amplitude / s.noise_w()).log10()
}

/// An upper bound of R_kn, bit/s/Hz, over every UAV position, coefficient and power split:
/// user k alone with the whole budget, the UAV straight above it (d_kn = H) and straight above
/// the surface (l_n = H − z_R) at once, and `elements` elements co-phased at β = 1:
/// log2(1 + P_max (|h̃_kn| √(ξ 10^(−L/10) / H^o₁) + M ξ / √((H − z_R)^o₂ e_k^o₃))² / σ²).
/// `elements` = 0 bounds the rate without a surface.
pub fn rate_upper_bound_bps_hz(
    s: &ValidScenario,
    fading: &Fading,
    user: usize,
    slot: usize,
    elements: usize,
) -> f64 {
    let o = s.exponents();
    let direct = fading.get(user, slot).norm()
        * (s.reference_gain() * s.direct_link_amplitude().powi(2)
            / s.altitude_m().powf(o.uav_user))
        .sqrt();
    let lifted = s.altitude_m() - s.surface_height_m();
    let cascade = elements as f64 * s.reference_gain()
        / (lifted.powf(o.uav_surface) * surface_user_distance_m(s, user).powf(o.surface_user))
            .sqrt();
    let amplitude = direct + cascade;
    (s.max_power_w() * amplitude * amplitude / s.noise_w()).ln_1p() / std::f64::consts::LN_2
}
