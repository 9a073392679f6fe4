//! Exponential cones through t ≤ ln(u): logarithms, a log-sum (the shape of P8), unboundedness.

use starris_conic::{Constraint, Domain, Model, Settings, Status};

#[test]
fn log_of_a_fixed_value() {
    // maximise t s.t. t ≤ ln(u), u = e⁵: t = 5 (Clarabel's own example).
    let mut m = Model::new();
    let (t, u) = (m.variable("t", Domain::Free), m.variable("u", Domain::Free));
    m.add("u", u.equals(5f64.exp())).unwrap();
    m.add("log", Constraint::below_log(t, u)).unwrap();
    m.maximise(t).unwrap();
    let s = m.solve(&Settings::default()).unwrap();
    assert_eq!(s.status, Status::Optimal);
    assert!((s.objective - 5.0).abs() < 1e-6, "{}", s.objective);
}

#[test]
fn water_filling_sum_of_logs() {
    // maximise Σ ln(1 + g_k p_k) s.t. Σ p_k = 1, p ≥ 0 with g = (1, 2): the water level ν solves
    // p_k = ν − 1/g_k, giving p = (1/4, 3/4) and ln(5/4) + ln(5/2).
    let mut m = Model::new();
    let p = m.vector("p", 2, Domain::NonNegative);
    let t = m.vector("t", 2, Domain::Free);
    let gains = [1.0, 2.0];
    m.add("budget", (p[0] + p[1]).equals(1.0)).unwrap();
    for k in 0..2 {
        m.add(&format!("rate{k}"), Constraint::below_log(t[k], p[k] * gains[k] + 1.0)).unwrap();
    }
    m.maximise(t[0] + t[1]).unwrap();
    let s = m.solve(&Settings::default()).unwrap();
    assert_eq!(s.status, Status::Optimal);
    let error = (s.objective - (1.25f64.ln() + 2.5f64.ln())).abs();
    assert!(error < 1e-6);
    // The optimum is flat (curvature 1.28 along the budget), so p is only known to about
    // √(2 · error / 1.28); the KKT condition 1/(1 + p₀) = 2/(1 + 2p₁) holds to the same order.
    let p_tolerance = 2.0 * (2.0 * error.max(1e-12) / 1.28).sqrt();
    let (p0, p1) = (s.value(p[0]).unwrap(), s.value(p[1]).unwrap());
    assert!((p0 - 0.25).abs() < p_tolerance.max(1e-6), "p0 = {p0}, error {error:e}");
    assert!((1.0 / (1.0 + p0) - 2.0 / (1.0 + 2.0 * p1)).abs() < 2.0 * p_tolerance.max(1e-6));
}

/// A recession ray of the cone (u → ∞ with t fixed) is reported unbounded. (Maximising t itself,
/// which grows only like ln u, is not: Clarabel 0.11 then reports Solved at u ≈ 1.8e14, t ≈ 32;
/// models that rely on that detection must bound u themselves.)
#[test]
fn unbounded_log() {
    let mut m = Model::new();
    let (t, u) = (m.variable("t", Domain::Free), m.variable("u", Domain::Free));
    m.add("log", Constraint::below_log(t, u)).unwrap();
    m.add("floor", t.at_least(0.0)).unwrap();
    m.maximise(u).unwrap();
    let s = m.solve(&Settings::default()).unwrap();
    let status = s.status;
    assert!(matches!(status, Status::Unbounded | Status::AlmostUnbounded), "{status:?}");
}
