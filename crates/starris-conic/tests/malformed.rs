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
        Settings { tolerance_gap: 0.0, ..Settings::default() },
        Settings { tolerance_feasibility: f64::NAN, ..Settings::default() },
        Settings { max_iterations: 0, ..Settings::default() },
    ] {
        assert!(
            matches!(m.solve(&settings), Err(ConicError::InvalidSetting { .. })),
            "{settings:?}"
        );
    }
}
