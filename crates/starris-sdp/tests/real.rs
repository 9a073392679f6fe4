//! The real-arithmetic path: a real problem solved with symmetric blocks (iterated in f64) and
//! again with the same data declared Hermitian (iterated in complex arithmetic) reaches the same
//! optimum, and the real solution passes the independent KKT check.

mod common;

use common::{kkt, sdplib};
use starris_sdp::{
    Block, BlockKind, BlockValue, Problem, ProblemBuilder, Settings, Solution, Status, sdpa,
};

fn solve(problem: &Problem) -> Solution {
    Settings::default().validate().unwrap().solve(problem)
}

/// `problem` with every symmetric block declared Hermitian (the same data).
fn as_hermitian(problem: &Problem) -> Problem {
    let blocks: Vec<Block> = problem
        .blocks()
        .iter()
        .map(|b| if b.kind == BlockKind::Symmetric { Block::hermitian(b.size) } else { *b })
        .collect();
    let mut builder = ProblemBuilder::new(blocks);
    for (block, data) in problem.objective() {
        for &(row, col, value) in &data.entries {
            builder.objective_entry(*block, row, col, value);
        }
        for (weight, v) in &data.low_rank {
            builder.objective_low_rank(*block, *weight, v.clone());
        }
    }
    for i in 0..problem.constraints() {
        let id = builder.add_constraint(problem.rhs()[i]);
        for (block, data) in problem.constraint(i) {
            for &(row, col, value) in &data.entries {
                builder.constraint_entry(id, *block, row, col, value);
            }
            for (weight, v) in &data.low_rank {
                builder.constraint_low_rank(id, *block, *weight, v.clone());
            }
        }
    }
    builder.build().unwrap()
}

/// SDPLIB problems of every Schur complement route: pairwise sums (control1, theta1, truss3),
/// the rows of sparse constraints (qap5) and a dense constraint (gpp100, through facial
/// reduction too).
#[test]
fn real_and_complex_paths_reach_the_same_optimum() {
    for name in ["control1", "theta1", "truss3", "qap5", "gpp100"] {
        let text = std::fs::read_to_string(sdplib().join(format!("{name}.dat-s"))).unwrap();
        let real = sdpa::read(&text).unwrap();
        assert!(real.blocks().iter().any(|b| b.kind == BlockKind::Symmetric), "{name}");
        let complex = as_hermitian(&real);
        let (r, c) = (solve(&real), solve(&complex));
        assert_eq!(r.status, Status::Optimal, "{name}: real path {:?}", r.accuracy);
        assert_eq!(c.status, Status::Optimal, "{name}: complex path {:?}", c.accuracy);
        let scale = 1.0 + r.primal_objective.abs();
        assert!(
            (r.primal_objective - c.primal_objective).abs() <= 1e-7 * scale,
            "{name}: objectives {} (real) and {} (complex)",
            r.primal_objective,
            c.primal_objective
        );
        let k = kkt(&real, &r);
        assert!(k.relative_gap <= 1e-8 && k.primal_residual <= 1e-8, "{name}: {k:?}");
        assert!(k.dual_residual <= 1e-8, "{name}: {k:?}");
        assert!(k.min_eigenvalue_x >= -1e-10 && k.min_eigenvalue_z >= -1e-10, "{name}: {k:?}");
        // A real block's reported values are real.
        for value in r.x.iter().chain(&r.z) {
            if let BlockValue::Matrix(m) = value {
                let imaginary = (0..m.ncols())
                    .flat_map(|j| (0..m.nrows()).map(move |i| (i, j)))
                    .map(|(i, j)| m[(i, j)].im.abs())
                    .fold(0.0, f64::max);
                assert_eq!(imaginary, 0.0, "{name}: imaginary parts in a real block");
            }
        }
    }
}
