//! Second-order cones: a norm ball, a distance to a point, an infeasible pair of balls.

mod common;

use starris_conic::{Affine, Constraint, Domain, Model, Settings, Status};

#[test]
fn closest_point_of_a_line_to_the_origin() {
    // minimise ‖(x, y)‖ s.t. x + y = 2: the optimum is √2 at (1, 1).
    let mut m = Model::new();
    let (x, y, t) = (
        m.variable("x", Domain::Free),
        m.variable("y", Domain::Free),
        m.variable("t", Domain::Free),
    );
    m.add("line", (x + y).equals(2.0)).unwrap();
    m.add("norm", Constraint::norm_at_most(vec![x.into(), y.into()], t)).unwrap();
    m.minimise(t).unwrap();
    let s = m.solve(&Settings::default()).unwrap();
    assert_eq!(s.status, Status::Optimal);
    assert!((s.objective - 2f64.sqrt()).abs() < 1e-7);
    assert!((s.value(x).unwrap() - 1.0).abs() < 1e-6 && (s.value(y).unwrap() - 1.0).abs() < 1e-6);
}

#[test]
fn farthest_point_of_a_ball_along_a_direction() {
    let s = common::ball_direction().solve(&Settings::default()).unwrap();
    assert_eq!(s.status, Status::Optimal);
    assert!((s.objective - 21.0).abs() < 1e-7, "{}", s.objective);
}

#[test]
fn two_disjoint_balls_are_infeasible() {
    let mut m = Model::new();
    let (x, y) = (m.variable("x", Domain::Free), m.variable("y", Domain::Free));
    m.add("left", Constraint::norm_at_most(vec![x + 2.0, Affine::from(y)], 1.0)).unwrap();
    m.add("right", Constraint::norm_at_most(vec![x - 2.0, Affine::from(y)], 1.0)).unwrap();
    m.minimise(x).unwrap();
    assert_eq!(m.solve(&Settings::default()).unwrap().status, Status::Infeasible);
}
