//! Hyperbolic constraints x·y ≥ ‖z‖² (x, y ≥ 0): a reciprocal, a geometric mean, infeasibility.

mod common;

use starris_conic::{Constraint, Domain, Model, Settings, Status};

#[test]
fn reciprocal_bound() {
    // minimise t s.t. t·x ≥ 1, x = 4: t = 1/4 (the form of P3's 1/A ≤ p S).
    let mut m = Model::new();
    let (t, x) = (m.variable("t", Domain::Free), m.variable("x", Domain::Free));
    m.add("fix", x.equals(4.0)).unwrap();
    m.add("reciprocal", Constraint::hyperbolic(t, x, vec![1.0.into()])).unwrap();
    m.minimise(t).unwrap();
    let s = m.solve(&Settings::default()).unwrap();
    assert_eq!(s.status, Status::Optimal);
    assert!((s.objective - 0.25).abs() < 1e-7);
}

#[test]
fn geometric_mean() {
    let (m, x) = common::geometric_mean();
    let s = m.solve(&Settings::default()).unwrap();
    assert_eq!(s.status, Status::Optimal);
    assert!((s.objective - 1.0).abs() < 1e-7);
    assert!((s.value(x).unwrap() - 1.0).abs() < 1e-6);
}

#[test]
fn negative_side_is_infeasible() {
    let mut m = Model::new();
    let x = m.variable("x", Domain::Free);
    m.add("negative", x.at_most(-1.0)).unwrap();
    m.add("cone", Constraint::hyperbolic(x, 1.0, vec![0.0.into()])).unwrap();
    m.minimise(x).unwrap();
    assert_eq!(m.solve(&Settings::default()).unwrap().status, Status::Infeasible);
}
