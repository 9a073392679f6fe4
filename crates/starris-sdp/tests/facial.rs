//! Facial reduction: problems without a strictly feasible X, solved on the face and lifted back.
//!
//! Every solution is checked by the independent KKT measures of `common::kkt` on the original
//! problem (residuals from the public data, eigenvalues of X and Z), against closed forms where
//! there are some.

#![allow(clippy::print_stderr)] // Each solve reports what it reached (shown with --nocapture).

mod common;

use common::{Rng, kkt, random_entries, sdplib};
use starris_sdp::{
    Block, BlockKind, BlockValue, Eigen, Mat, Par, Problem, ProblemBuilder, Settings, Solution,
    Status, Trouble, c64, hermitian_eigen, sdpa,
};

fn solve_with(problem: &Problem, facial_reduction: bool) -> Solution {
    Settings::default()
        .with(|d| d.facial_reduction = facial_reduction)
        .validate()
        .unwrap()
        .solve(problem)
}

/// The original problem's KKT measures: gap and primal residual within `tolerance`, X ⪰ 0 and
/// Z ⪰ 0 up to rounding relative to their size, the reported objectives the measured ones; and
/// the dual residual within `tolerance` and the status optimal when `dual_attained`.
fn assert_certified(problem: &Problem, solution: &Solution, tolerance: f64, dual_attained: bool) {
    let k = kkt(problem, solution);
    eprintln!("{:?}: {k:?}", solution.status);
    assert!(k.relative_gap <= tolerance, "{k:?}");
    assert!(k.primal_residual <= tolerance, "{k:?}");
    let size = |values: &[BlockValue]| {
        values
            .iter()
            .map(|v| match v {
                BlockValue::Matrix(m) => m.norm_l2(),
                BlockValue::Diagonal(d) => d.iter().map(|x| x * x).sum::<f64>().sqrt(),
            })
            .fold(1.0, f64::max)
    };
    assert!(k.min_eigenvalue_x >= -1e-14 * size(&solution.x), "{k:?}");
    assert!(k.min_eigenvalue_z >= -1e-14 * size(&solution.z), "{k:?}");
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * (1.0 + a.abs());
    assert!(close(solution.primal_objective, k.primal_objective), "{k:?}");
    assert!(close(solution.dual_objective, k.dual_objective), "{k:?}");
    if dual_attained {
        assert_eq!(solution.status, Status::Optimal, "{:?}", solution.accuracy);
        assert!(k.dual_residual <= tolerance, "{k:?}");
    } else {
        // The dropped multiplier grows like 1/μ, and Z's rounding with it: the lift says so
        // when that rounding passes the tolerance.
        match solution.status {
            Status::Optimal => assert!(k.dual_residual <= tolerance, "{k:?}"),
            Status::NearOptimal { stopped: Trouble::Lifting, reached } => {
                assert!(reached.dual_infeasibility > 1e-8, "{reached:?}");
                assert!(k.dual_residual <= 1e-5, "{k:?}");
            }
            status => panic!("{status:?}"),
        }
    }
}

/// λ_min(Vᴴ C V) for an orthonormal basis V of the vectors orthogonal to every `u`.
fn restricted_min_eigenvalue(c: &Mat<c64>, orthogonal_to: &[Vec<c64>]) -> f64 {
    let n = c.nrows();
    let projector =
        Mat::from_fn(n, n, |i, j| orthogonal_to.iter().map(|u| u[i] * u[j].conj()).sum::<c64>());
    let Eigen { values, vectors } = hermitian_eigen(projector.as_ref(), Par::Seq).unwrap();
    let null: Vec<usize> = (0..n).filter(|&i| values[i] < 1e-9).collect();
    let v = Mat::from_fn(n, null.len(), |i, j| vectors[(i, null[j])]);
    let restricted = v.adjoint() * c * &v;
    hermitian_eigen(restricted.as_ref(), Par::Seq).unwrap().values[0]
}

/// min Re Tr(C X) s.t. Tr X = 1, ⟨u uᴴ, X⟩ = 0, X ⪰ 0: no strictly feasible X, and the value
/// is λ_min of C on u's orthogonal complement. With two such constraints (the second met only
/// after the first reduction) the reduction runs twice. For a C that couples the face to u's
/// span (random C) the dual optimum is not attained: y_u → −∞ along the central path. With C
/// block diagonal in [face, span of the u] it is, and the lifted solution is a certified one.
#[test]
fn rank_one_faces_give_the_restricted_minimum_eigenvalue() {
    for (n, faces, seed) in [(3, 1, 1), (8, 1, 2), (20, 1, 3), (8, 2, 4), (30, 2, 5)] {
        for attained in [true, false] {
            let mut rng = Rng(seed);
            let directions: Vec<Vec<c64>> =
                (0..faces).map(|_| (0..n).map(|_| rng.complex()).collect()).collect();
            let random = random_hermitian(&mut rng, n);
            let c = if attained { block_diagonal(&random, &directions) } else { random };
            let mut builder = ProblemBuilder::new(vec![Block::hermitian(n)]);
            for j in 0..n {
                for i in 0..=j {
                    builder.objective_entry(0, i, j, c[(i, j)]);
                }
            }
            let trace = builder.add_constraint(1.0);
            for i in 0..n {
                builder.constraint_entry(trace, 0, i, i, c64::new(1.0, 0.0));
            }
            for u in &directions {
                let face = builder.add_constraint(0.0);
                builder.constraint_low_rank(face, 0, 2.5, u.clone());
            }
            let problem = builder.build().unwrap();
            let solution = solve_with(&problem, true);
            assert_eq!(solution.removed_constraints, (1..=faces).collect::<Vec<_>>());
            assert_certified(&problem, &solution, 1e-7, attained);
            let exact = restricted_min_eigenvalue(&c, &directions);
            assert!(
                (solution.primal_objective - exact).abs() <= 1e-7 * (1.0 + exact.abs()),
                "n {n}: {} against {exact}",
                solution.primal_objective
            );
            // Without the reduction the value agrees, to the looser accuracy such problems allow.
            let unreduced = solve_with(&problem, false);
            assert!(unreduced.removed_constraints.is_empty());
            assert!((unreduced.primal_objective - exact).abs() <= 1e-5 * (1.0 + exact.abs()));
        }
    }
}

fn random_hermitian(rng: &mut Rng, n: usize) -> Mat<c64> {
    let mut c = Mat::<c64>::zeros(n, n);
    for &(i, j, v) in &random_entries(rng, n, BlockKind::Hermitian) {
        c[(i, j)] += v;
        if i != j {
            c[(j, i)] += v.conj();
        }
    }
    c
}

/// P C P + Q with P the projector onto the complement of the `directions` and Q = Σ u uᴴ: no
/// coupling between the face and the directions' span.
fn block_diagonal(c: &Mat<c64>, directions: &[Vec<c64>]) -> Mat<c64> {
    let n = c.nrows();
    let q = Mat::from_fn(n, n, |i, j| directions.iter().map(|u| u[i] * u[j].conj()).sum::<c64>());
    let Eigen { values, vectors } = hermitian_eigen(q.as_ref(), Par::Seq).unwrap();
    let null: Vec<usize> = (0..n).filter(|&i| values[i] < 1e-9).collect();
    let v = Mat::from_fn(n, null.len(), |i, j| vectors[(i, null[j])]);
    let p = &v * v.adjoint();
    let projected = &p * c * &p;
    Mat::from_fn(n, n, |i, j| {
        let value = projected[(i, j)] + q[(i, j)];
        // Exactly Hermitian, as the builder requires of mirrored entries.
        if i == j { c64::new(value.re, 0.0) } else { value }
    })
}

/// A negative semidefinite sparse constraint on a real block (−Σ of a 2 × 2 all-ones pattern,
/// so the face is x₀ = −x₁ in X's range) next to an untouched diagonal block.
#[test]
fn negative_semidefinite_sparse_faces_on_real_blocks() {
    let n = 5;
    let mut rng = Rng(7);
    let mut builder = ProblemBuilder::new(vec![Block::symmetric(n), Block::diagonal(2)]);
    let mut c = Mat::<c64>::zeros(n, n);
    for j in 0..n {
        for i in 0..=j {
            let value = rng.uniform();
            builder.objective_entry(0, i, j, c64::new(value, 0.0));
            c[(i, j)] += c64::new(value, 0.0);
            if i != j {
                c[(j, i)] += c64::new(value, 0.0);
            }
        }
    }
    builder.objective_entry(1, 0, 0, c64::new(1.0, 0.0));
    builder.objective_entry(1, 1, 1, c64::new(2.0, 0.0));
    let trace = builder.add_constraint(1.0);
    for i in 0..n {
        builder.constraint_entry(trace, 0, i, i, c64::new(1.0, 0.0));
    }
    let face = builder.add_constraint(0.0);
    builder.constraint_entry(face, 0, 0, 0, c64::new(-1.0, 0.0));
    builder.constraint_entry(face, 0, 1, 1, c64::new(-1.0, 0.0));
    builder.constraint_entry(face, 0, 0, 1, c64::new(-1.0, 0.0));
    // x₀ + x₁ ≥ 1 on the diagonal block through a slack: x₀ + x₁ = 1 with both ≥ 0.
    let lp = builder.add_constraint(1.0);
    builder.constraint_entry(lp, 1, 0, 0, c64::new(1.0, 0.0));
    builder.constraint_entry(lp, 1, 1, 1, c64::new(1.0, 0.0));
    let problem = builder.build().unwrap();
    let solution = solve_with(&problem, true);
    assert_eq!(solution.removed_constraints, vec![1]);
    assert_certified(&problem, &solution, 1e-7, false);
    let u = {
        let mut u = vec![c64::new(0.0, 0.0); n];
        u[0] = c64::new(1.0, 0.0);
        u[1] = c64::new(1.0, 0.0);
        u
    };
    let exact = restricted_min_eigenvalue(&c, &[u]) + 1.0;
    assert!((solution.primal_objective - exact).abs() <= 1e-7 * (1.0 + exact.abs()));
    // The real block's iterates stay real.
    let BlockValue::Matrix(x) = &solution.x[0] else { panic!("a full block") };
    assert!((0..n).all(|j| (0..n).all(|i| x[(i, j)].im == 0.0)));
}

/// A constraint that vanishes on the face goes with it (b = 0: its multiplier is zero); one
/// that vanishes with b ≠ 0 makes the problem infeasible, and the reduction is not applied.
#[test]
fn constraints_vanishing_on_the_face() {
    let build = |rhs: f64| {
        let mut builder = ProblemBuilder::new(vec![Block::hermitian(3)]);
        builder.objective_entry(0, 0, 1, c64::new(0.3, -0.2));
        builder.objective_entry(0, 2, 2, c64::new(1.0, 0.0));
        let trace = builder.add_constraint(1.0);
        for i in 0..3 {
            builder.constraint_entry(trace, 0, i, i, c64::new(1.0, 0.0));
        }
        let face = builder.add_constraint(0.0);
        builder.constraint_entry(face, 0, 0, 0, c64::new(1.0, 0.0));
        let vanishing = builder.add_constraint(rhs);
        builder.constraint_entry(vanishing, 0, 0, 0, c64::new(2.0, 0.0));
        builder.build().unwrap()
    };
    let problem = build(0.0);
    let solution = solve_with(&problem, true);
    assert_eq!(solution.removed_constraints, vec![1, 2]);
    assert_certified(&problem, &solution, 1e-7, true);
    // X = diag(0, 1, 0) costs 0 and X's block on rows 1, 2 sees C = diag(0, 1): the optimum is 0.
    assert!(solution.primal_objective.abs() <= 1e-7, "{}", solution.primal_objective);
    let infeasible = solve_with(&build(1.0), true);
    assert!(infeasible.removed_constraints.is_empty());
    assert!(!matches!(infeasible.status, Status::Optimal), "{:?}", infeasible.status);
}

/// Nothing to reduce: indefinite b = 0 constraints, parts in diagonal blocks, b ≠ 0.
#[test]
fn problems_without_faces_are_solved_as_given() {
    let mut builder = ProblemBuilder::new(vec![Block::hermitian(3), Block::diagonal(1)]);
    builder.objective_entry(0, 0, 0, c64::new(1.0, 0.0));
    builder.objective_entry(0, 1, 2, c64::new(0.0, 0.5));
    let trace = builder.add_constraint(1.0);
    for i in 0..3 {
        builder.constraint_entry(trace, 0, i, i, c64::new(1.0, 0.0));
    }
    // Indefinite: E₀₀ − E₁₁.
    let indefinite = builder.add_constraint(0.0);
    builder.constraint_entry(indefinite, 0, 0, 0, c64::new(1.0, 0.0));
    builder.constraint_entry(indefinite, 0, 1, 1, c64::new(-1.0, 0.0));
    // Off-diagonal without diagonal support: indefinite too.
    let off = builder.add_constraint(0.0);
    builder.constraint_entry(off, 0, 0, 2, c64::new(1.0, 0.0));
    // Semidefinite, but with a part in the diagonal block.
    let mixed = builder.add_constraint(0.0);
    builder.constraint_entry(mixed, 0, 2, 2, c64::new(1.0, 0.0));
    builder.constraint_entry(mixed, 1, 0, 0, c64::new(1.0, 0.0));
    let problem = builder.build().unwrap();
    let solution = solve_with(&problem, true);
    assert!(solution.removed_constraints.is_empty());
    assert_eq!(solution.status, Status::Optimal, "{:?}", solution.accuracy);
}

/// SDPLIB's gpp100 (⟨J, X⟩ = 0 with diag X = 1, J the all-ones matrix): reduced, it is a
/// problem with an interior, solved to the tolerances on the original problem's own measures.
#[test]
fn gpp100_is_solved_on_its_face() {
    let text = std::fs::read_to_string(sdplib().join("gpp100.dat-s")).unwrap();
    let problem = sdpa::read(&text).unwrap();
    let solution = solve_with(&problem, true);
    eprintln!(
        "gpp100: {:?} after {} iterations, {:?}, removed {:?}, y_J {:e}",
        solution.status,
        solution.iterations,
        solution.accuracy,
        solution.removed_constraints,
        solution.y[0]
    );
    assert_eq!(solution.removed_constraints, vec![0]);
    assert_certified(&problem, &solution, 1e-8, true);
    // The certified interval between the two objectives holds the value SDPA-GMP computes in
    // 200-bit arithmetic (−44.943550775891146).
    let sdpa::SdpaObjectives { primal, dual } = sdpa::sdpa_objectives(&solution);
    let (low, high) = (primal.min(dual), primal.max(dual));
    assert!((low - 1e-9..=high + 1e-9).contains(&-44.943_550_775_891_15), "[{low}, {high}]");
    // X is on the face: J X = 0 to rounding.
    let BlockValue::Matrix(x) = &solution.x[0] else { panic!("a full block") };
    let row_sums_norm =
        (0..100).map(|i| (0..100).map(|j| x[(i, j)]).sum::<c64>().norm_sqr()).sum::<f64>().sqrt();
    assert!(row_sums_norm <= 1e-9, "‖X e‖ = {row_sums_norm:e}");
}
