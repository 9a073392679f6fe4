//! Test helpers: dense data, an independent KKT check of a solution, and a small seeded RNG.

#![allow(dead_code, unreachable_pub)] // Each test file (and the benchmark) uses a different subset.

use starris_sdp::{
    Block, BlockData, BlockKind, BlockValue, Mat, Par, Problem, Solution, c64, hermitian_eigen,
};

/// The SDPLIB folder: `$STARRIS_SDPLIB` when set (another copy, e.g. the whole library), else
/// the subset kept in the repository (`tests/data/sdplib/`, its README names the source).
pub fn sdplib() -> std::path::PathBuf {
    let path = match std::env::var_os("STARRIS_SDPLIB") {
        Some(path) => std::path::PathBuf::from(path),
        None => std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/sdplib"),
    };
    assert!(path.is_dir(), "SDPLIB not found at {}; set STARRIS_SDPLIB", path.display());
    path
}

/// The dense n × n matrix of one block's data (both triangles, low-rank terms expanded).
pub fn dense(data: &BlockData, size: usize) -> Mat<c64> {
    let mut m = Mat::<c64>::zeros(size, size);
    for &(r, c, v) in &data.entries {
        m[(r, c)] += v;
        if r != c {
            m[(c, r)] += v.conj();
        }
    }
    for (w, v) in &data.low_rank {
        for i in 0..size {
            for j in 0..size {
                m[(i, j)] += v[i] * v[j].conj() * *w;
            }
        }
    }
    m
}

fn value_dense(value: &BlockValue, block: &Block) -> Mat<c64> {
    match value {
        BlockValue::Matrix(m) => m.clone(),
        BlockValue::Diagonal(d) => Mat::from_fn(block.size, block.size, |i, j| {
            c64::new(if i == j { d[i] } else { 0.0 }, 0.0)
        }),
    }
}

fn re_trace_product(a: &Mat<c64>, b: &Mat<c64>) -> f64 {
    let mut total = 0.0;
    for i in 0..a.nrows() {
        for j in 0..a.ncols() {
            total += (a[(i, j)] * b[(j, i)]).re;
        }
    }
    total
}

/// KKT measures recomputed from the problem's public data and the returned iterates.
#[derive(Debug)]
pub struct Kkt {
    pub primal_objective: f64,
    pub dual_objective: f64,
    pub relative_gap: f64,
    pub primal_residual: f64,
    pub dual_residual: f64,
    pub min_eigenvalue_x: f64,
    pub min_eigenvalue_z: f64,
}

pub fn kkt(problem: &Problem, solution: &Solution) -> Kkt {
    let blocks = problem.blocks();
    let x: Vec<Mat<c64>> = solution.x.iter().zip(blocks).map(|(v, b)| value_dense(v, b)).collect();
    let z: Vec<Mat<c64>> = solution.z.iter().zip(blocks).map(|(v, b)| value_dense(v, b)).collect();
    let matrix = |parts: &starris_sdp::BlockMatrix, b: usize| {
        parts.iter().find(|(k, _)| *k == b).map(|(_, d)| dense(d, blocks[b].size))
    };
    let mut primal_objective = 0.0;
    let mut c_norm = 0.0;
    let mut dual_residual = 0.0;
    for (b, block) in blocks.iter().enumerate() {
        let c =
            matrix(problem.objective(), b).unwrap_or_else(|| Mat::zeros(block.size, block.size));
        primal_objective += re_trace_product(&c, &x[b]);
        let mut r = c.clone();
        for i in 0..problem.constraints() {
            if let Some(a) = matrix(problem.constraint(i), b) {
                for p in 0..block.size {
                    for q in 0..block.size {
                        r[(p, q)] -= a[(p, q)] * solution.y[i];
                    }
                }
            }
        }
        for p in 0..block.size {
            for q in 0..block.size {
                c_norm += c[(p, q)].norm_sqr();
                r[(p, q)] -= z[b][(p, q)];
                dual_residual += r[(p, q)].norm_sqr();
            }
        }
    }
    let mut primal_residual = 0.0;
    let mut b_norm = 0.0;
    for i in 0..problem.constraints() {
        let mut value = 0.0;
        for (b, data) in problem.constraint(i) {
            value += re_trace_product(&dense(data, blocks[*b].size), &x[*b]);
        }
        primal_residual += (problem.rhs()[i] - value).powi(2);
        b_norm += problem.rhs()[i].powi(2);
    }
    let dual_objective: f64 = problem.rhs().iter().zip(&solution.y).map(|(b, y)| b * y).sum();
    let min_eigenvalue = |ms: &[Mat<c64>]| {
        ms.iter()
            .map(|m| hermitian_eigen(m.as_ref(), Par::Seq).unwrap().values[0])
            .fold(f64::INFINITY, f64::min)
    };
    Kkt {
        primal_objective,
        dual_objective,
        relative_gap: (primal_objective - dual_objective).abs()
            / (1.0 + primal_objective.abs() + dual_objective.abs()),
        primal_residual: primal_residual.sqrt() / (1.0 + b_norm.sqrt()),
        dual_residual: dual_residual.sqrt() / (1.0 + c_norm.sqrt()),
        min_eigenvalue_x: min_eigenvalue(&x),
        min_eigenvalue_z: min_eigenvalue(&z),
    }
}

/// SplitMix64: a tiny seeded generator for test data.
pub struct Rng(pub u64);

impl Rng {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [−1, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
    pub fn complex(&mut self) -> c64 {
        c64::new(self.uniform(), self.uniform())
    }
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
}

/// A random Hermitian (or real symmetric when `real`) n × n matrix, upper triangle entries.
pub fn random_entries(rng: &mut Rng, n: usize, kind: BlockKind) -> Vec<(usize, usize, c64)> {
    let mut entries = Vec::new();
    for j in 0..n {
        for i in 0..=j {
            let v = match kind {
                BlockKind::Hermitian if i != j => rng.complex(),
                BlockKind::Diagonal if i != j => continue,
                _ => c64::new(rng.uniform(), 0.0),
            };
            entries.push((i, j, v));
        }
    }
    entries
}
pub mod p3;
