//! The rate bound of the SCA in P3 (letter eqs. 10–12): f(A, B) = log2(1 + 1/(AB)) and its
//! tangent plane, a global lower bound because f is jointly convex on A, B > 0.

/// f(A, B) = log2(1 + 1/(AB)), the rate of a user with A = 1/(p S) and B = I S + σ².
pub fn rate_bound(a: f64, b: f64) -> f64 {
    (1.0 / (a * b)).ln_1p() * std::f64::consts::LOG2_E
}

/// The slopes of the rate bound at a point, as decreases: −∂f/∂A and −∂f/∂B.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RateSlopes {
    /// −∂f/∂A = log2e / (A⁰(1 + A⁰B⁰)).
    pub a: f64,
    /// −∂f/∂B = log2e / (B⁰(1 + A⁰B⁰)).
    pub b: f64,
}

/// The slopes of f at (A⁰, B⁰).
pub fn rate_slopes(a0: f64, b0: f64) -> RateSlopes {
    let common = std::f64::consts::LOG2_E / (1.0 + a0 * b0);
    RateSlopes { a: common / a0, b: common / b0 }
}

/// The tangent plane of f at (A⁰, B⁰), evaluated at (A, B).
pub fn rate_tangent(a0: f64, b0: f64, a: f64, b: f64) -> f64 {
    let RateSlopes { a: slope_a, b: slope_b } = rate_slopes(a0, b0);
    rate_bound(a0, b0) - slope_a * (a - a0) - slope_b * (b - b0)
}
