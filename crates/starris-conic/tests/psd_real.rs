//! Real symmetric PSD variables and linear matrix inequalities on the native backend.

use starris_conic::{Backend, Constraint, Domain, MatrixKind, Model, Settings, Status, c64};

#[test]
fn minimum_eigenvalue_of_a_symmetric_matrix() {
    // min Tr(C X) s.t. Tr X = 1, X ⪰ 0 with C = [[2, 1, 0], [1, 2, 0], [0, 0, 3]]: λ_min = 1.
    let mut m = Model::new();
    let x = m.matrix("X", 3, MatrixKind::Symmetric).unwrap();
    m.add("trace", x.trace().equals(1.0)).unwrap();
    let one = |v: f64| c64::new(v, 0.0);
    m.minimise(x.inner(&[(0, 0, one(2.0)), (0, 1, one(1.0)), (1, 1, one(2.0)), (2, 2, one(3.0))]))
        .unwrap();
    let s = m.solve(&Settings::default()).unwrap();
    assert_eq!(s.backend, Backend::NativeSdp);
    assert_eq!(s.status, Status::Optimal);
    assert!((s.objective - 1.0).abs() < 1e-7, "{}", s.objective);
    // The optimum is the eigenvector (1, −1, 0)/√2: X = v vᵀ.
    let value = s.matrix_value(x).unwrap();
    assert!((value[(0, 1)].re + 0.5).abs() < 1e-6 && value[(2, 2)].re.abs() < 1e-6);
}

#[test]
fn linear_matrix_inequality_in_a_scalar() {
    // maximise t s.t. [[1, t], [t, 1]] ⪰ 0: t = 1.
    let mut m = Model::new();
    let t = m.variable("t", Domain::Free);
    m.add("lmi", Constraint::Psd(vec![vec![1.0.into(), t.into()], vec![t.into(), 1.0.into()]]))
        .unwrap();
    m.maximise(t).unwrap();
    let s = m.solve(&Settings::default()).unwrap();
    assert_eq!(s.status, Status::Optimal);
    assert!((s.objective - 1.0).abs() < 1e-7, "{}", s.objective);
}

#[test]
fn infeasible_lmi() {
    // [[t, 0], [0, −1 − t]] ⪰ 0 needs t ≥ 0 and t ≤ −1.
    let mut m = Model::new();
    let t = m.variable("t", Domain::Free);
    m.add(
        "lmi",
        Constraint::Psd(vec![vec![t.into(), 0.0.into()], vec![0.0.into(), (t * -1.0) - 1.0]]),
    )
    .unwrap();
    m.minimise(t).unwrap();
    assert_eq!(m.solve(&Settings::default()).unwrap().status, Status::Infeasible);
}
