//! Models both backends accept give the same optimum (to 1e-6) and the same infeasible and
//! unbounded statuses.

mod common;

use starris_conic::{Backend, Domain, Model, Settings, Status};

fn both(model: &Model) -> [starris_conic::Solution; 2] {
    [Backend::Clarabel, Backend::NativeSdp]
        .map(|backend| model.solve(&Settings::default().with(|d| d.backend = backend)).unwrap())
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
    assert_agree(&common::vertex_lp().0, 11.0);
}

#[test]
fn second_order_cone_program() {
    assert_agree(&common::ball_direction(), 21.0);
}

#[test]
fn hyperbolic_program() {
    assert_agree(&common::geometric_mean().0, 1.0);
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
