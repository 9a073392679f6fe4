//! Linear cones: equalities and inequalities, non-negative variables, infeasible and unbounded LPs.

mod common;

use starris_conic::{Affine, Backend, Domain, Model, Settings, Status};

#[test]
fn a_small_lp_with_a_known_vertex() {
    let (m, x, y) = common::vertex_lp();
    let s = m.solve(&Settings::default()).unwrap();
    assert_eq!(s.status, Status::Optimal);
    assert_eq!(s.backend, Backend::Clarabel);
    assert!((s.objective - 11.0).abs() < 1e-7 && (s.dual_objective - 11.0).abs() < 1e-7);
    assert!((s.value(x).unwrap() - 3.0).abs() < 1e-7 && (s.value(y).unwrap() - 1.0).abs() < 1e-7);
}

#[test]
fn equalities_and_constants() {
    // minimise x − y + 5 s.t. x + y = 2, x − y ≥ −1, free variables: optimum 4 at (0.5, 1.5).
    let mut m = Model::new();
    let x = m.variable("x", Domain::Free);
    let y = m.variable("y", Domain::Free);
    m.add("sum", (x + y).equals(2.0)).unwrap();
    m.add("gap", (x - y).at_least(-1.0)).unwrap();
    m.minimise(x - y + 5.0).unwrap();
    let s = m.solve(&Settings::default()).unwrap();
    assert_eq!(s.status, Status::Optimal);
    assert!((s.objective - 4.0).abs() < 1e-7);
    assert!((s.evaluate(&(Affine::from(x) + y)).unwrap() - 2.0).abs() < 1e-8);
}

#[test]
fn infeasible_lp() {
    let mut m = Model::new();
    let x = m.variable("x", Domain::NonNegative);
    m.add("negative", x.at_most(-1.0)).unwrap();
    m.minimise(x).unwrap();
    let s = m.solve(&Settings::default()).unwrap();
    assert_eq!(s.status, Status::Infeasible);
    assert!(s.objective.is_nan());
}

#[test]
fn unbounded_lp() {
    let mut m = Model::new();
    let x = m.variable("x", Domain::Free);
    m.add("floor", x.at_least(0.0)).unwrap();
    m.maximise(x).unwrap();
    assert_eq!(m.solve(&Settings::default()).unwrap().status, Status::Unbounded);
}
