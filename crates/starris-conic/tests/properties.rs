//! Random LPs and SOCPs feasible and bounded by construction: zero duality gap, invariance under
//! redundant constraints, and the optimum scaling with the objective.

use proptest::prelude::*;
use starris_conic::{Affine, Constraint, Domain, Model, Settings, Status, Var};

/// minimise cᵀx s.t. A x ≤ b, x ≥ 0 with b = A x₀ + slack (x₀ ≥ 0) and c = z₀ − Aᵀy₀
/// (y₀, z₀ ≥ 0): primal and dual feasible, so an optimum exists.
fn random_lp(data: &[f64], n: usize, m: usize, scale: f64, redundant: bool) -> (Model, Vec<Var>) {
    let mut next = data.iter().copied().cycle();
    let mut draw = move || next.next().unwrap();
    let a: Vec<Vec<f64>> = (0..m).map(|_| (0..n).map(|_| 2.0 * draw() - 1.0).collect()).collect();
    let x0: Vec<f64> = (0..n).map(|_| draw()).collect();
    let y0: Vec<f64> = (0..m).map(|_| draw()).collect();
    let z0: Vec<f64> = (0..n).map(|_| draw() + 0.1).collect();
    let mut model = Model::new();
    let x = model.vector("x", n, Domain::NonNegative);
    for (i, row) in a.iter().enumerate() {
        let lhs =
            Affine::linear(&row.iter().copied().zip(x.iter().copied()).collect::<Vec<_>>(), 0.0);
        let b = row.iter().zip(&x0).map(|(a, x)| a * x).sum::<f64>() + 0.1 + draw();
        model.add(&format!("row{i}"), lhs.clone().at_most(b)).unwrap();
        if redundant && i == 0 {
            // Implied by the row itself: the same row with a looser bound.
            model.add("redundant", lhs.at_most(b + 1.0)).unwrap();
        }
    }
    let c: Vec<f64> =
        (0..n).map(|j| z0[j] - (0..m).map(|i| a[i][j] * y0[i]).sum::<f64>()).collect();
    let objective = Affine::linear(
        &c.iter().map(|c| c * scale).zip(x.iter().copied()).collect::<Vec<_>>(),
        0.0,
    );
    model.minimise(objective).unwrap();
    (model, x)
}

/// minimise cᵀx s.t. ‖x − x₀‖ ≤ 1 and ‖B_i x − f_i‖ ≤ t_i, with t_i chosen so that x₀ is strictly
/// inside: feasible, and bounded by the ball.
fn random_socp(data: &[f64], n: usize, cones: usize, scale: f64, redundant: bool) -> Model {
    let mut next = data.iter().copied().cycle();
    let mut draw = move || next.next().unwrap();
    let mut model = Model::new();
    let x = model.vector("x", n, Domain::Free);
    let x0: Vec<f64> = (0..n).map(|_| 2.0 * draw() - 1.0).collect();
    let ball: Vec<Affine> = x.iter().zip(&x0).map(|(&xj, &c)| xj - c).collect();
    model.add("ball", Constraint::norm_at_most(ball.clone(), 1.0)).unwrap();
    if redundant {
        model.add("bigger ball", Constraint::norm_at_most(ball, 2.0)).unwrap();
    }
    for k in 0..cones {
        let rows: Vec<Vec<f64>> =
            (0..2).map(|_| (0..n).map(|_| 2.0 * draw() - 1.0).collect()).collect();
        let f: Vec<f64> = (0..2).map(|_| draw()).collect();
        let at_x0: f64 = rows
            .iter()
            .zip(&f)
            .map(|(r, fi)| (r.iter().zip(&x0).map(|(a, b)| a * b).sum::<f64>() - fi).powi(2))
            .sum::<f64>()
            .sqrt();
        let exprs: Vec<Affine> = rows
            .iter()
            .zip(&f)
            .map(|(r, &fi)| {
                Affine::linear(&r.iter().copied().zip(x.iter().copied()).collect::<Vec<_>>(), -fi)
            })
            .collect();
        model
            .add(&format!("cone{k}"), Constraint::norm_at_most(exprs, at_x0 + 0.5 + draw()))
            .unwrap();
    }
    let c: Vec<(f64, Var)> = x.iter().map(|&xj| (scale * (2.0 * draw() - 1.0), xj)).collect();
    model.minimise(Affine::linear(&c, 0.0)).unwrap();
    model
}

fn gap(objective: f64, dual: f64) -> f64 {
    (objective - dual).abs() / (1.0 + objective.abs())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, failure_persistence: None, rng_seed: proptest::test_runner::RngSeed::Fixed(1), ..ProptestConfig::default() })]

    #[test]
    fn random_lps(data in prop::collection::vec(0.0f64..1.0, 64), n in 1usize..6, m in 1usize..6, scale in 0.1f64..10.0) {
        let solve = |model: &Model| model.solve(&Settings::default()).unwrap();
        let (plain, _) = random_lp(&data, n, m, 1.0, false);
        let base = solve(&plain);
        prop_assert_eq!(base.status, Status::Optimal);
        prop_assert!(gap(base.objective, base.dual_objective) <= 1e-7, "{} vs {}", base.objective, base.dual_objective);
        let redundant = solve(&random_lp(&data, n, m, 1.0, true).0);
        prop_assert!((redundant.objective - base.objective).abs() <= 1e-7 * (1.0 + base.objective.abs()));
        // The optimum of s·c is s times that of c; the solver's errors scale with s too, so the
        // two are compared in the base problem's units.
        let scaled = solve(&random_lp(&data, n, m, scale, false).0);
        prop_assert!((scaled.objective / scale - base.objective).abs() <= 1e-7 * (1.0 + base.objective.abs()), "{} vs {}", scaled.objective / scale, base.objective);
    }

    #[test]
    fn random_socps(data in prop::collection::vec(0.0f64..1.0, 64), n in 1usize..6, cones in 0usize..4, scale in 0.1f64..10.0) {
        let solve = |model: &Model| model.solve(&Settings::default()).unwrap();
        let base = solve(&random_socp(&data, n, cones, 1.0, false));
        prop_assert_eq!(base.status, Status::Optimal);
        prop_assert!(gap(base.objective, base.dual_objective) <= 1e-7, "{} vs {}", base.objective, base.dual_objective);
        let redundant = solve(&random_socp(&data, n, cones, 1.0, true));
        prop_assert!((redundant.objective - base.objective).abs() <= 1e-7 * (1.0 + base.objective.abs()));
        let scaled = solve(&random_socp(&data, n, cones, scale, false));
        prop_assert!((scaled.objective / scale - base.objective).abs() <= 1e-7 * (1.0 + base.objective.abs()), "{} vs {}", scaled.objective / scale, base.objective);
    }
}
