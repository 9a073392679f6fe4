//! The bounds Algorithm 2 relies on (letter eqs. 16–18): the gain model in the slack distances,
//! its tangent, and the tangent of the squared slacks.

/// Path-loss exponents (o₁, o₂) of the UAV–user and UAV–surface links.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Exponents {
    /// o₁, UAV–user.
    pub uav_user: f64,
    /// o₂, UAV–surface.
    pub uav_surface: f64,
}

/// The coefficients of |g_kn|² = C / l^{o₂} + F / (l^{o₂/2} j^{o₁/2}) + G / j^{o₁} (letter
/// eq. 15), held fixed in a trajectory step: C = |A|², F = 2 Re(A B̄), G = |B|², with A the
/// cascade and B the direct channel each multiplied by its distance to the power of half the
/// exponent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GainModel {
    /// C, the cascade part.
    pub cascade: f64,
    /// F, the cross term; negative when the cascade and direct link are out of phase.
    pub cross: f64,
    /// G, the direct part.
    pub direct: f64,
}

/// The decreases of the gain S per metre: L = −∂S/∂l and J = −∂S/∂j (the letter's L_kn, J_kn).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GainSlopes {
    /// L, per metre of UAV–surface distance.
    pub l: f64,
    /// J, per metre of UAV–user distance.
    pub j: f64,
}

impl GainModel {
    /// S(l, j), the gain at UAV–surface distance `l_m` and UAV–user distance `j_m`.
    pub fn gain(&self, e: Exponents, l_m: f64, j_m: f64) -> f64 {
        self.cascade * l_m.powf(-e.uav_surface)
            + self.cross * l_m.powf(-e.uav_surface / 2.0) * j_m.powf(-e.uav_user / 2.0)
            + self.direct * j_m.powf(-e.uav_user)
    }

    /// (L, J) = −(∂S/∂l, ∂S/∂j) at (l, j) (the letter's L_kn and J_kn; its J prints l^{o₂}
    /// where the derivative has l^{o₂/2}, corrected here).
    pub fn slopes(&self, e: Exponents, l_m: f64, j_m: f64) -> GainSlopes {
        let (o1, o2) = (e.uav_user, e.uav_surface);
        let cross = self.cross * l_m.powf(-o2 / 2.0) * j_m.powf(-o1 / 2.0);
        let l_slope = o2 * self.cascade * l_m.powf(-o2 - 1.0) + o2 / 2.0 * cross / l_m;
        let j_slope = o1 * self.direct * j_m.powf(-o1 - 1.0) + o1 / 2.0 * cross / j_m;
        GainSlopes { l: l_slope, j: j_slope }
    }

    /// O(l, j), the tangent of S at (l⁰, j⁰) (letter eq. 17). A lower bound of S when F ≥ 0
    /// (then S is a sum of convex terms l^{−a} j^{−b}); not in general when F < 0.
    pub fn tangent(&self, e: Exponents, at_m: (f64, f64), l_m: f64, j_m: f64) -> f64 {
        let (l0, j0) = at_m;
        let GainSlopes { l: l_slope, j: j_slope } = self.slopes(e, l0, j0);
        self.gain(e, l0, j0) - l_slope * (l_m - l0) - j_slope * (j_m - j0)
    }
}

/// 2 x⁰ x − (x⁰)², the tangent of x² at x⁰, a lower bound of x² (letter eq. 18).
pub fn square_tangent(at: f64, x: f64) -> f64 {
    2.0 * at * x - at * at
}
