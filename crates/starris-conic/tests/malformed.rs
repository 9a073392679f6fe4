//! Malformed models and settings: typed errors when added or solved, never a panic.

use starris_conic::{Affine, ConicError, Constraint, Domain, Model, Settings};

#[test]
fn handle_of_another_model() {
    let mut a = Model::new();
    let mut b = Model::new();
    let x = a.variable("x", Domain::Free);
    let y = b.variable("y", Domain::Free);
    assert!(matches!(
        b.add("foreign", x.at_most(1.0)),
        Err(ConicError::ForeignHandle { what: "variable" })
    ));
    assert!(matches!(b.add("mixed", (x + y).at_most(1.0)), Err(ConicError::ForeignHandle { .. })));
    assert!(matches!(b.minimise(x), Err(ConicError::ForeignHandle { .. })));
    assert!(matches!(b.name_of(x), Err(ConicError::ForeignHandle { .. })));
    let id = a.add("ok", x.at_most(1.0)).unwrap();
    assert!(matches!(b.constraint_name(id), Err(ConicError::ForeignHandle { what: "constraint" })));
    a.minimise(x * -1.0).unwrap();
    let solution = a.solve(&Settings::default()).unwrap();
    assert!(matches!(solution.value(y), Err(ConicError::ForeignHandle { .. })));
    assert!(matches!(solution.evaluate(&Affine::from(y)), Err(ConicError::ForeignHandle { .. })));
}

#[test]
fn nan_and_infinite_coefficients() {
    let mut m = Model::new();
    let x = m.variable("x", Domain::Free);
    let error = m.add("nan", (x * f64::NAN).at_most(1.0)).unwrap_err();
    assert_eq!(error, ConicError::NotFinite { at: "nan".into() });
    assert!(error.to_string().contains("nan"));
    assert!(matches!(m.add("inf", x.at_most(f64::INFINITY)), Err(ConicError::NotFinite { .. })));
    assert!(
        matches!(m.minimise(x + f64::NAN), Err(ConicError::NotFinite { at }) if at == "objective")
    );
    assert!(matches!(
        m.add("log", Constraint::below_log(x, x * f64::NEG_INFINITY)),
        Err(ConicError::NotFinite { .. })
    ));
}

#[test]
fn constraints_without_expressions() {
    let mut m = Model::new();
    assert!(matches!(
        m.add("none", Constraint::Zero(vec![])),
        Err(ConicError::EmptyConstraint { .. })
    ));
    assert!(matches!(
        m.add("cone", Constraint::SecondOrder(vec![])),
        Err(ConicError::EmptyConstraint { .. })
    ));
}

#[test]
fn invalid_settings() {
    let mut m = Model::new();
    let x = m.variable("x", Domain::NonNegative);
    m.minimise(x).unwrap();
    for settings in [
        Settings::default().with(|d| d.tolerance_gap = 0.0),
        Settings::default().with(|d| d.tolerance_feasibility = f64::NAN),
        Settings::default().with(|d| d.max_iterations = 0),
    ] {
        assert!(
            matches!(m.solve(&settings), Err(ConicError::InvalidSetting { .. })),
            "{settings:?}"
        );
    }
}

#[test]
fn psd_constraint_on_a_non_square_or_asymmetric_matrix() {
    let mut m = Model::new();
    let t = m.variable("t", Domain::Free);
    let row = vec![Affine::from(t), 1.0.into()];
    assert!(matches!(
        m.add("wide", Constraint::Psd(vec![row.clone()])),
        Err(ConicError::NotSquare { rows: 1, cols: 2, .. })
    ));
    assert!(matches!(
        m.add("asymmetric", Constraint::Psd(vec![row, vec![0.0.into(), 1.0.into()]])),
        Err(ConicError::NotSymmetric { row: 1, col: 0, .. })
    ));
}

#[test]
fn exponential_cone_sent_to_the_sdp_backend() {
    let mut m = Model::new();
    let (t, u) = (m.variable("t", Domain::Free), m.variable("u", Domain::Free));
    m.add("log", Constraint::below_log(t, u)).unwrap();
    m.maximise(t).unwrap();
    let settings = Settings::default().with(|d| d.backend = starris_conic::Backend::NativeSdp);
    assert!(matches!(
        m.solve(&settings),
        Err(ConicError::Unsupported { backend: "starris-sdp", cone: "exponential", .. })
    ));
}

#[test]
fn matrix_variables_sent_to_clarabel_and_bad_matrix_terms() {
    let mut m = Model::new();
    let x = m.matrix("X", 2, starris_conic::MatrixKind::Symmetric).unwrap();
    m.minimise(x.trace()).unwrap();
    let settings = Settings::default().with(|d| d.backend = starris_conic::Backend::Clarabel);
    assert!(matches!(m.solve(&settings), Err(ConicError::Unsupported { backend: "clarabel", .. })));
    assert!(matches!(
        m.matrix("empty", 0, starris_conic::MatrixKind::Hermitian),
        Err(ConicError::EmptyMatrix { .. })
    ));
    assert!(matches!(
        m.add("outside", x.re(0, 2).equals(0.0)),
        Err(ConicError::MatrixShape { size: 2, .. })
    ));
    let complex = x.inner(&[(0, 1, starris_conic::c64::new(0.0, 1.0))]);
    assert!(matches!(m.add("complex", complex.equals(0.0)), Err(ConicError::MatrixShape { .. })));
    assert!(matches!(
        m.add("short", x.quadratic(1.0, vec![starris_conic::c64::new(1.0, 0.0)]).equals(0.0)),
        Err(ConicError::MatrixShape { .. })
    ));
}
