//! Models both backends accept give the same optimum (to 1e-6) and the same infeasible and
//! unbounded statuses.

use starris_conic::{Backend, Constraint, Domain, Model, Settings, Status};

fn both(model: &Model) -> [starris_conic::Solution; 2] {
    [Backend::Clarabel, Backend::NativeSdp]
        .map(|backend| model.solve(&Settings { backend, ..Settings::default() }).unwrap())
}

fn assert_agree(model: &Model, expected: f64) {
    let [a, b] = both(model);
    assert_eq!((a.backend, b.backend), (Backend::Clarabel, Backend::NativeSdp));
    assert_eq!(a.status, Status::Optimal);
    assert_eq!(b.status, Status::Optimal);
    assert!((a.objective - expected).abs() < 1e-6, "clarabel {}", a.objective);
    assert!(
        (a.objective - b.objective).abs() < 1e-6 * (1.0 + expected.abs()),
        "{} vs {}",
        a.objective,
        b.objective
    );
}

#[test]
fn linear_program() {
    let mut m = Model::new();
    let x = m.variable("x", Domain::NonNegative);
    let y = m.variable("y", Domain::NonNegative);
    m.add("a", (x + y).at_most(4.0)).unwrap();
    m.add("b", (x + y * 3.0).at_most(6.0)).unwrap();
    m.add("c", x.at_most(3.0)).unwrap();
    m.maximise(x * 3.0 + y * 2.0).unwrap();
    assert_agree(&m, 11.0);
}

#[test]
fn second_order_cone_program() {
    let mut m = Model::new();
    let (x, y) = (m.variable("x", Domain::Free), m.variable("y", Domain::Free));
    m.add("ball", Constraint::norm_at_most(vec![x - 1.0, y - 2.0], 2.0)).unwrap();
    m.maximise(x * 3.0 + y * 4.0).unwrap();
    assert_agree(&m, 21.0);
}

#[test]
fn hyperbolic_program() {
    let mut m = Model::new();
    let (w, x, y) = (
        m.variable("w", Domain::Free),
        m.variable("x", Domain::Free),
        m.variable("y", Domain::Free),
    );
    m.add("budget", (x + y).equals(2.0)).unwrap();
    m.add("mean", Constraint::hyperbolic(x, y, vec![w.into()])).unwrap();
    m.maximise(w).unwrap();
    assert_agree(&m, 1.0);
}

#[test]
fn infeasible_and_unbounded_on_both() {
    let mut m = Model::new();
    let x = m.variable("x", Domain::NonNegative);
    m.add("negative", x.at_most(-1.0)).unwrap();
    m.minimise(x).unwrap();
    for s in both(&m) {
        assert_eq!(s.status, Status::Infeasible, "{:?}", s.backend);
    }
    let mut m = Model::new();
    let x = m.variable("x", Domain::NonNegative);
    m.add("floor", x.at_least(1.0)).unwrap();
    m.maximise(x).unwrap();
    for s in both(&m) {
        assert_eq!(s.status, Status::Unbounded, "{:?}", s.backend);
    }
}
