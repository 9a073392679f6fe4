//! Complex Hermitian PSD variables: eigenvalues, a diag-constrained problem, rank-one terms.

use starris_conic::{Constraint, MatrixKind, Model, Settings, Status, c64};

#[test]
fn minimum_eigenvalue_of_a_hermitian_matrix() {
    // min Re Tr(C X) s.t. Tr X = 1 with C = [[0, j], [−j, 0]]: λ_min = −1.
    let mut m = Model::new();
    let x = m.matrix("X", 2, MatrixKind::Hermitian).unwrap();
    m.add("trace", x.trace().equals(1.0)).unwrap();
    m.minimise(x.inner(&[(0, 1, c64::new(0.0, 1.0))])).unwrap();
    let s = m.solve(&Settings::default()).unwrap();
    assert_eq!(s.status, Status::Optimal);
    assert!((s.objective + 1.0).abs() < 1e-7, "{}", s.objective);
}

#[test]
fn diag_constrained_phase_problem() {
    // min Re Tr(C X), X_11 = X_22 = 1 with C = [[0, 1 + j], [1 − j, 0]]: X = [[1, z], [z̄, 1]],
    // |z| ≤ 1 and the value 2 Re((1 + j) z̄) ≥ −2√2, reached at z = −(1 + j)/√2. This is the
    // shape of the conventional-RIS SDP (unit-modulus diagonal).
    let mut m = Model::new();
    let x = m.matrix("E", 2, MatrixKind::Hermitian).unwrap();
    m.add("e1", x.re(0, 0).equals(1.0)).unwrap();
    m.add("e2", x.re(1, 1).equals(1.0)).unwrap();
    m.minimise(x.inner(&[(0, 1, c64::new(1.0, 1.0))])).unwrap();
    let s = m.solve(&Settings::default()).unwrap();
    assert_eq!(s.status, Status::Optimal);
    assert!((s.objective + 2.0 * 2f64.sqrt()).abs() < 1e-7, "{}", s.objective);
    let z = s.matrix_value(x).unwrap()[(0, 1)];
    assert!((z - c64::new(-1.0, -1.0) / 2f64.sqrt()).norm() < 1e-5, "{z}");
    assert!((s.evaluate(&x.re(0, 1)).unwrap() - z.re).abs() < 1e-9);
    assert!((s.evaluate(&x.im(0, 1)).unwrap() - z.im).abs() < 1e-9);
}

#[test]
fn rank_one_terms_and_a_hyperbolic_bound() {
    // maximise vᴴ X v s.t. Tr X = 1 for v = (1, j): the value ‖v‖² = 2; then bound
    // t · (vᴴ X v) ≥ 1 and minimise t: t = 1/2 (the shape of P3's 1/A ≤ p S).
    let v = vec![c64::new(1.0, 0.0), c64::new(0.0, 1.0)];
    let mut m = Model::new();
    let x = m.matrix("X", 2, MatrixKind::Hermitian).unwrap();
    m.add("trace", x.trace().equals(1.0)).unwrap();
    m.maximise(x.quadratic(1.0, v.clone())).unwrap();
    let s = m.solve(&Settings::default()).unwrap();
    assert_eq!(s.status, Status::Optimal);
    assert!((s.objective - 2.0).abs() < 1e-7);

    let mut m = Model::new();
    let x = m.matrix("X", 2, MatrixKind::Hermitian).unwrap();
    let t = m.variable("t", starris_conic::Domain::Free);
    m.add("trace", x.trace().equals(1.0)).unwrap();
    m.add("reciprocal", Constraint::hyperbolic(t, x.quadratic(1.0, v), vec![1.0.into()])).unwrap();
    m.minimise(t).unwrap();
    let s = m.solve(&Settings::default()).unwrap();
    assert_eq!(s.status, Status::Optimal);
    assert!((s.objective - 0.5).abs() < 1e-7, "{}", s.objective);
}
