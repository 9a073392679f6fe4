//! Models with known optima shared by the test files (each file uses a subset).

#![allow(dead_code, unreachable_pub)]

use starris_conic::{Constraint, Domain, Model, Var};

/// maximise 3x + 2y s.t. x + y ≤ 4, x + 3y ≤ 6, x ≤ 3, x, y ≥ 0: optimum 11 at (3, 1).
pub fn vertex_lp() -> (Model, Var, Var) {
    let mut m = Model::new();
    let x = m.variable("x", Domain::NonNegative);
    let y = m.variable("y", Domain::NonNegative);
    m.add("a", (x + y).at_most(4.0)).unwrap();
    m.add("b", (x + y * 3.0).at_most(6.0)).unwrap();
    m.add("c", x.at_most(3.0)).unwrap();
    m.maximise(x * 3.0 + y * 2.0).unwrap();
    (m, x, y)
}

/// maximise 3x + 4y s.t. ‖(x − 1, y − 2)‖ ≤ 2: optimum 3 + 8 + 2·5 = 21.
pub fn ball_direction() -> Model {
    let mut m = Model::new();
    let (x, y) = (m.variable("x", Domain::Free), m.variable("y", Domain::Free));
    m.add("ball", Constraint::norm_at_most(vec![x - 1.0, y - 2.0], 2.0)).unwrap();
    m.maximise(x * 3.0 + y * 4.0).unwrap();
    m
}

/// maximise w s.t. w² ≤ x·y, x + y = 2: w = 1 at x = y = 1.
pub fn geometric_mean() -> (Model, Var) {
    let mut m = Model::new();
    let (w, x, y) = (
        m.variable("w", Domain::Free),
        m.variable("x", Domain::Free),
        m.variable("y", Domain::Free),
    );
    m.add("budget", (x + y).equals(2.0)).unwrap();
    m.add("mean", Constraint::hyperbolic(x, y, vec![w.into()])).unwrap();
    m.maximise(w).unwrap();
    (m, x)
}
