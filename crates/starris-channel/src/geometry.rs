//! Distances, direction cosines, ULA steering vectors and the straight-line trajectory (letter eqs. 1–3).

use num_complex::Complex64;

use crate::scenario::{ValidScenario, distance};

/// UAV–user distance d_kn = √(H² + ‖q − ω_k‖²) in metres.
pub fn uav_user_distance_m(s: &ValidScenario, uav_m: [f64; 2], user: usize) -> f64 {
    s.altitude_m().hypot(distance(uav_m, s.user_position_m(user)))
}

/// UAV–surface distance l_n = √((H − z_R)² + ‖q − ω_R‖²) in metres.
pub fn uav_surface_distance_m(s: &ValidScenario, uav_m: [f64; 2]) -> f64 {
    (s.altitude_m() - s.surface_height_m()).hypot(distance(uav_m, s.surface_position_m()))
}

/// Surface–user distance e_k = √(z_R² + ‖ω_R − ω_k‖²) in metres.
pub fn surface_user_distance_m(s: &ValidScenario, user: usize) -> f64 {
    s.surface_height_m().hypot(distance(s.surface_position_m(), s.user_position_m(user)))
}

/// Cosine of the angle of arrival at the surface, φ_n = (x_R − x_n) / l_n.
pub fn cos_uav_surface(s: &ValidScenario, uav_m: [f64; 2]) -> f64 {
    (s.surface_position_m()[0] - uav_m[0]) / uav_surface_distance_m(s, uav_m)
}

/// Cosine of the angle of departure towards user k, φ_k = (x_R − x_k) / e_k.
pub fn cos_surface_user(s: &ValidScenario, user: usize) -> f64 {
    (s.surface_position_m()[0] - s.user_position_m(user)[0]) / surface_user_distance_m(s, user)
}

/// ULA steering vector a(φ)_m = exp(−j 2π (d/λ) (m − 1) φ), m = 1…`elements`.
pub fn steering_vector(cosine: f64, elements: usize, spacing_wavelengths: f64) -> Vec<Complex64> {
    let step = -2.0 * std::f64::consts::PI * spacing_wavelengths * cosine;
    (0..elements).map(|m| Complex64::from_polar(1.0, step * m as f64)).collect()
}

/// The straight line from q_1⁰ to q_{N+1}⁰ at uniform speed: N + 1 points.
pub fn straight_line_m(s: &ValidScenario) -> Vec<[f64; 2]> {
    let (start, end, slots) = (s.start_m(), s.end_m(), s.slots());
    (0..=slots)
        .map(|n| {
            let t = n as f64 / slots as f64;
            [start[0] + t * (end[0] - start[0]), start[1] + t * (end[1] - start[1])]
        })
        .collect()
}
