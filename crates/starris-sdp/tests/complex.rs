//! Complex Hermitian SDPs with known answers: λ_min, the real embedding, random feasible problems.

mod common;

use common::{Rng, dense, kkt, random_entries};
use proptest::prelude::*;
use starris_sdp::{
    Block, BlockKind, Mat, Par, Problem, ProblemBuilder, Settings, Solution, Status, c64,
    hermitian_eigen,
};

fn solve(problem: &Problem) -> Solution {
    Settings::default().validate().unwrap().solve(problem)
}

fn assert_kkt(problem: &Problem, solution: &Solution, tolerance: f64) {
    assert_eq!(solution.status, Status::Optimal, "{:?}", solution.accuracy);
    let k = kkt(problem, solution);
    assert!(k.relative_gap <= tolerance, "{k:?}");
    assert!(k.primal_residual <= tolerance, "{k:?}");
    assert!(k.dual_residual <= tolerance, "{k:?}");
    assert!(k.min_eigenvalue_x >= -1e-12 && k.min_eigenvalue_z >= -1e-12, "{k:?}");
}

/// min Re Tr(C X) s.t. Tr X = 1, X ⪰ 0 has the value λ_min(C).
#[test]
fn minimum_eigenvalue_of_random_hermitian_matrices() {
    for n in [1usize, 2, 5, 10, 20, 40, 60] {
        for seed in 0..2 {
            let mut rng = Rng(1000 * n as u64 + seed);
            let entries = random_entries(&mut rng, n, BlockKind::Hermitian);
            let mut builder = ProblemBuilder::new(vec![Block::hermitian(n)]);
            for &(i, j, v) in &entries {
                builder.objective_entry(0, i, j, v);
            }
            let trace = builder.add_constraint(1.0);
            for i in 0..n {
                builder.constraint_entry(trace, 0, i, i, c64::new(1.0, 0.0));
            }
            let problem = builder.build().unwrap();
            let solution = solve(&problem);
            assert_kkt(&problem, &solution, 1e-7);
            let c = dense(&problem.objective()[0].1, n);
            let lambda_min = hermitian_eigen(c.as_ref(), Par::Seq).unwrap().values[0];
            let error = (solution.primal_objective - lambda_min).abs();
            assert!(
                error <= 1e-7 * (1.0 + lambda_min.abs()),
                "n = {n}: {} vs λ_min {lambda_min}",
                solution.primal_objective
            );
        }
    }
}

/// A complex diag-constrained SDP (min Re Tr(C X), X_mm = 1) equals its real embedding
/// min ½⟨C_R, Y⟩, ½(Y_mm + Y_{m+n,m+n}) = 1, Y ⪰ 0 of size 2n, solved as a real SDP.
#[test]
fn complex_diag_constrained_problem_equals_its_real_embedding() {
    for (n, seed) in [(3usize, 1u64), (6, 2), (12, 3), (20, 4)] {
        let mut rng = Rng(seed);
        let entries = random_entries(&mut rng, n, BlockKind::Hermitian);

        let mut complex = ProblemBuilder::new(vec![Block::hermitian(n)]);
        for &(i, j, v) in &entries {
            complex.objective_entry(0, i, j, v);
        }
        for m in 0..n {
            let id = complex.add_constraint(1.0);
            complex.constraint_entry(id, 0, m, m, c64::new(1.0, 0.0));
        }
        let complex = complex.build().unwrap();

        let c = dense(&complex.objective()[0].1, n);
        let embedded = Mat::from_fn(2 * n, 2 * n, |p, q| {
            let (i, j) = (p % n, q % n);
            let v = c[(i, j)];
            match (p < n, q < n) {
                (true, true) | (false, false) => v.re,
                (true, false) => -v.im,
                (false, true) => v.im,
            }
        });
        let mut real = ProblemBuilder::new(vec![Block::symmetric(2 * n)]);
        for q in 0..2 * n {
            for p in 0..=q {
                real.objective_entry(0, p, q, c64::new(0.5 * embedded[(p, q)], 0.0));
            }
        }
        for m in 0..n {
            let id = real.add_constraint(1.0);
            real.constraint_entry(id, 0, m, m, c64::new(0.5, 0.0));
            real.constraint_entry(id, 0, m + n, m + n, c64::new(0.5, 0.0));
        }
        let real = real.build().unwrap();

        let (a, b) = (solve(&complex), solve(&real));
        assert_kkt(&complex, &a, 1e-7);
        assert_kkt(&real, &b, 1e-7);
        let difference = (a.primal_objective - b.primal_objective).abs();
        assert!(
            difference <= 1e-7 * (1.0 + a.primal_objective.abs()),
            "n = {n}: {} vs {}",
            a.primal_objective,
            b.primal_objective
        );
    }
}

/// Constraints given as rank-one terms and as their dense entries give the same optimum.
#[test]
fn low_rank_and_dense_constraints_agree() {
    let n = 9;
    let mut rng = Rng(77);
    let objective = random_entries(&mut rng, n, BlockKind::Hermitian);
    let vectors: Vec<Vec<c64>> = (0..4).map(|_| (0..n).map(|_| rng.complex()).collect()).collect();
    let build = |low_rank: bool| {
        let mut builder = ProblemBuilder::new(vec![Block::hermitian(n)]);
        for &(i, j, v) in &objective {
            builder.objective_entry(0, i, j, v);
        }
        let trace = builder.add_constraint(1.0);
        for i in 0..n {
            builder.constraint_entry(trace, 0, i, i, c64::new(1.0, 0.0));
        }
        for (k, v) in vectors.iter().enumerate() {
            let id = builder.add_constraint(0.05 * (k + 1) as f64);
            if low_rank {
                builder.constraint_low_rank(id, 0, 1.0, v.clone());
            } else {
                for q in 0..n {
                    for p in 0..=q {
                        builder.constraint_entry(id, 0, p, q, v[p] * v[q].conj());
                    }
                }
            }
        }
        builder.build().unwrap()
    };
    let (sparse, dense_problem) = (build(true), build(false));
    let (a, b) = (solve(&sparse), solve(&dense_problem));
    assert_kkt(&sparse, &a, 1e-7);
    assert_kkt(&dense_problem, &b, 1e-7);
    assert!(
        (a.primal_objective - b.primal_objective).abs() <= 1e-7 * (1.0 + a.primal_objective.abs())
    );
}

/// A random problem with strictly feasible X₀, (y₀, Z₀): b = 𝒜(X₀), C = 𝒜*(y₀) + Z₀, over
/// one Hermitian, one symmetric and one diagonal block; constraints mix sparse entries, rank-one
/// terms and dense matrices.
fn random_feasible(seed: u64, sizes: [usize; 3], constraints: usize) -> Problem {
    let mut rng = Rng(seed);
    let blocks =
        vec![Block::hermitian(sizes[0]), Block::symmetric(sizes[1]), Block::diagonal(sizes[2])];
    let mut builder = ProblemBuilder::new(blocks.clone());
    let mut matrices: Vec<Vec<Mat<c64>>> = Vec::new();
    let psd = |rng: &mut Rng, block: &Block| {
        let n = block.size;
        let g = Mat::from_fn(n, n, |i, j| match block.kind {
            BlockKind::Hermitian => rng.complex(),
            BlockKind::Symmetric => c64::new(rng.uniform(), 0.0),
            BlockKind::Diagonal => c64::new(if i == j { rng.uniform() } else { 0.0 }, 0.0),
        });
        let mut m = &g * g.adjoint();
        for i in 0..n {
            // G Gᴴ has a real diagonal mathematically; drop the rounding in its imaginary part.
            m[(i, i)] = c64::new(m[(i, i)].re + 0.5, 0.0);
        }
        m
    };
    let x0: Vec<Mat<c64>> = blocks.iter().map(|b| psd(&mut rng, b)).collect();
    let z0: Vec<Mat<c64>> = blocks.iter().map(|b| psd(&mut rng, b)).collect();
    for _ in 0..constraints {
        let mut parts = Vec::new();
        for block in &blocks {
            let n = block.size;
            let mut a = Mat::<c64>::zeros(n, n);
            match (rng.below(3), block.kind) {
                (0, BlockKind::Hermitian | BlockKind::Symmetric) => {
                    let v: Vec<c64> = (0..n)
                        .map(|_| {
                            if block.kind == BlockKind::Hermitian {
                                rng.complex()
                            } else {
                                c64::new(rng.uniform(), 0.0)
                            }
                        })
                        .collect();
                    let w = rng.uniform();
                    for i in 0..n {
                        for j in 0..n {
                            a[(i, j)] = v[i] * v[j].conj() * w;
                        }
                        a[(i, i)].im = 0.0;
                    }
                }
                (1, _) => {
                    for (i, j, v) in random_entries(&mut rng, n, block.kind) {
                        a[(i, j)] = v;
                        a[(j, i)] = v.conj();
                    }
                }
                _ => {
                    let (i, j) = (rng.below(n), rng.below(n));
                    let (i, j) = if block.kind == BlockKind::Diagonal {
                        (i, i)
                    } else {
                        (i.min(j), i.max(j))
                    };
                    let v = if block.kind == BlockKind::Hermitian && i != j {
                        rng.complex()
                    } else {
                        c64::new(rng.uniform(), 0.0)
                    };
                    a[(i, j)] = v;
                    a[(j, i)] = v.conj();
                }
            }
            parts.push(a);
        }
        matrices.push(parts);
    }
    let y0: Vec<f64> = (0..constraints).map(|_| rng.uniform()).collect();
    let re_trace = |a: &Mat<c64>, b: &Mat<c64>| {
        (a * b).diagonal().column_vector().iter().map(|v| v.re).sum::<f64>()
    };
    for parts in &matrices {
        let rhs: f64 = parts.iter().zip(&x0).map(|(a, x)| re_trace(a, x)).sum();
        let id = builder.add_constraint(rhs);
        for (b, a) in parts.iter().enumerate() {
            for q in 0..blocks[b].size {
                for p in 0..=q {
                    if a[(p, q)] != c64::new(0.0, 0.0) {
                        builder.constraint_entry(id, b, p, q, a[(p, q)]);
                    }
                }
            }
        }
    }
    for (b, block) in blocks.iter().enumerate() {
        for q in 0..block.size {
            for p in 0..=q {
                if block.kind == BlockKind::Diagonal && p != q {
                    continue;
                }
                let mut c = z0[b][(p, q)];
                for (i, parts) in matrices.iter().enumerate() {
                    c += parts[b][(p, q)] * y0[i];
                }
                if p == q {
                    c.im = 0.0;
                }
                builder.objective_entry(b, p, q, c);
            }
        }
    }
    builder.build().unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, failure_persistence: None, rng_seed: proptest::test_runner::RngSeed::Fixed(1), ..ProptestConfig::default() })]

    #[test]
    fn random_feasible_problems_reach_gap_and_residuals_of_1e_7(
        seed in any::<u64>(),
        hermitian in 1usize..8,
        symmetric in 1usize..6,
        diagonal in 1usize..5,
        constraints in 1usize..14,
    ) {
        let dimension = hermitian * hermitian + symmetric * (symmetric + 1) / 2 + diagonal;
        let problem = random_feasible(seed, [hermitian, symmetric, diagonal], constraints.min(dimension - 1).max(1));
        let solution = solve(&problem);
        prop_assert_eq!(solution.status, Status::Optimal);
        let k = kkt(&problem, &solution);
        prop_assert!(k.relative_gap <= 1e-7 && k.primal_residual <= 1e-7 && k.dual_residual <= 1e-7, "{:?}", k);
        prop_assert!(k.min_eigenvalue_x >= -1e-12 && k.min_eigenvalue_z >= -1e-12, "{:?}", k);
    }
}
