//! The data in the forms the iteration uses, and the operators 𝒜, 𝒜* and the Schur complement.
//!
//! Every block holds dense matrices as complex `Mat` (real symmetric blocks too: their iterates
//! stay real and are projected back after each update) or, for diagonal blocks, vectors.

use faer::{Mat, Par, c64};

use crate::block_diagonal::{BlockDiagonal, Dense, dot};
use crate::dense::{Pool, mul, mul_into};
use crate::problem::{BlockData, BlockKind, Problem};

/// Per block, X V and Z⁻¹ V for the block's low-rank vectors V (`None` for diagonal
/// blocks); see [`Compiled::low_rank_products`].
pub(crate) type LowRankProducts = Vec<Option<(Mat<c64>, Mat<c64>)>>;

/// One constraint's data in one block, in the forms the Schur complement uses.
#[derive(Debug, Clone)]
pub(crate) struct Part {
    pub(crate) constraint: usize,
    /// Entries of both triangles: (row, col, value) with A[row, col] = value.
    pub(crate) full_entries: Vec<(usize, usize, c64)>,
    /// (weight, column of the block's low-rank vectors).
    pub(crate) low_rank: Vec<(f64, usize)>,
    /// Whether the Schur rows of this part go through a dense G = Z⁻¹ A X.
    pub(crate) heavy: bool,
}

/// One block with the parts of every constraint touching it.
#[derive(Debug, Clone)]
pub(crate) struct CompiledBlock {
    pub(crate) kind: BlockKind,
    pub(crate) size: usize,
    /// The objective C in this block.
    pub(crate) objective: Dense,
    /// All low-rank vectors of this block's constraints, as columns.
    pub(crate) low_rank_vectors: Mat<c64>,
    /// Constraint parts, sorted by constraint.
    pub(crate) parts: Vec<Part>,
}

/// The problem compiled for the iteration.
#[derive(Debug, Clone)]
pub(crate) struct Compiled {
    pub(crate) blocks: Vec<CompiledBlock>,
    pub(crate) rhs: Vec<f64>,
}

fn full_entries(data: &BlockData) -> Vec<(usize, usize, c64)> {
    let mut entries = Vec::with_capacity(2 * data.entries.len());
    for &(r, c, v) in &data.entries {
        entries.push((r, c, v));
        if r != c {
            entries.push((c, r, v.conj()));
        }
    }
    entries
}

/// m += scale · v vᴴ.
fn add_rank_one(m: &mut Mat<c64>, v: &[c64], scale: f64) {
    for (j, vj) in v.iter().enumerate() {
        let vj = vj.conj() * scale;
        for (mij, vi) in m.col_as_slice_mut(j).iter_mut().zip(v) {
            *mij += vi * vj;
        }
    }
}

/// c with 𝒜*(y)'s low-rank part in `block` = V diag(c) Vᴴ: each low-rank vector's weight times its
/// constraint's y, summed.
fn low_rank_weights(block: &CompiledBlock, y: &[f64]) -> Vec<f64> {
    let mut weights = vec![0.0; block.low_rank_vectors.ncols()];
    for part in &block.parts {
        for &(w, column) in &part.low_rank {
            weights[column] += w * y[part.constraint];
        }
    }
    weights
}

/// Re Tr(A W) = Σ Re(A_rc W_cr) over the full entries of A.
fn re_trace_with_entries(entries: &[(usize, usize, c64)], w: &Mat<c64>) -> f64 {
    entries
        .iter()
        .map(|&(r, c, v)| {
            let x = w[(c, r)];
            v.re * x.re - v.im * x.im
        })
        .sum()
}

/// vᴴ W v.
fn quadratic_form(v: &[c64], w: &Mat<c64>) -> c64 {
    (0..v.len())
        .map(|j| {
            w.col_as_slice(j).iter().zip(v).map(|(wij, vi)| vi.conj() * wij).sum::<c64>() * v[j]
        })
        .sum()
}

/// Adds `scale · data` to a dense block.
fn add_scaled(dst: &mut Dense, data: &BlockData, scale: f64) {
    match dst {
        Dense::Full(m) => {
            for (r, c, v) in full_entries(data) {
                m[(r, c)] += v * scale;
            }
            for (w, v) in &data.low_rank {
                add_rank_one(m, v, w * scale);
            }
        }
        Dense::Diagonal(d) => {
            for &(r, _, v) in &data.entries {
                d[r] += v.re * scale;
            }
        }
    }
}

pub(crate) fn zeros_like(kind: BlockKind, size: usize) -> Dense {
    match kind {
        BlockKind::Diagonal => Dense::Diagonal(vec![0.0; size]),
        _ => Dense::Full(Mat::zeros(size, size)),
    }
}

impl Compiled {
    pub(crate) fn new(problem: &Problem) -> Compiled {
        let mut blocks: Vec<CompiledBlock> = problem
            .blocks
            .iter()
            .map(|b| CompiledBlock {
                kind: b.kind,
                size: b.size,
                objective: zeros_like(b.kind, b.size),
                low_rank_vectors: Mat::zeros(b.size, 0),
                parts: Vec::new(),
            })
            .collect();
        for (block, data) in &problem.objective {
            add_scaled(&mut blocks[*block].objective, data, 1.0);
        }
        let mut vectors: Vec<Vec<Vec<c64>>> = vec![Vec::new(); blocks.len()];
        for (i, matrix) in problem.constraints.iter().enumerate() {
            for (block, data) in matrix {
                let columns = &mut vectors[*block];
                let low_rank = data
                    .low_rank
                    .iter()
                    .map(|(w, v)| {
                        columns.push(v.clone());
                        (*w, columns.len() - 1)
                    })
                    .collect();
                let full = full_entries(data);
                let size = blocks[*block].size;
                // Pairwise sums cost nnz_i · nnz_j; past about n entries a dense G is cheaper.
                let heavy = blocks[*block].kind != BlockKind::Diagonal && full.len() > size.max(4);
                blocks[*block].parts.push(Part {
                    constraint: i,
                    full_entries: full,
                    low_rank,
                    heavy,
                });
            }
        }
        for (block, columns) in blocks.iter_mut().zip(vectors) {
            block.low_rank_vectors = Mat::from_fn(block.size, columns.len(), |i, j| columns[j][i]);
        }
        Compiled { blocks, rhs: problem.rhs.clone() }
    }

    pub(crate) fn constraints(&self) -> usize {
        self.rhs.len()
    }

    /// Dense A_i restricted to one block (for norms and the heavy Schur route).
    pub(crate) fn dense_part(&self, block: &CompiledBlock, part: &Part) -> Mat<c64> {
        let n = block.size;
        let mut m = Mat::zeros(n, n);
        for &(r, c, v) in &part.full_entries {
            m[(r, c)] += v;
        }
        for &(w, column) in &part.low_rank {
            add_rank_one(&mut m, block.low_rank_vectors.col_as_slice(column), w);
        }
        m
    }

    /// 𝒜(W)_i = Re Tr(A_i W) summed over blocks, for any (not necessarily Hermitian) W.
    pub(crate) fn apply(&self, w: &BlockDiagonal) -> Vec<f64> {
        let mut out = vec![0.0; self.constraints()];
        for (block, wb) in self.blocks.iter().zip(w) {
            match wb {
                Dense::Full(wm) => {
                    // vᴴ W v for every low-rank vector.
                    let wv = mul(wm.as_ref(), block.low_rank_vectors.as_ref(), Par::Seq);
                    for part in &block.parts {
                        let mut total = re_trace_with_entries(&part.full_entries, wm);
                        for &(weight, column) in &part.low_rank {
                            let v = block.low_rank_vectors.col(column);
                            let mut q = c64::new(0.0, 0.0);
                            for i in 0..block.size {
                                q += v[i].conj() * wv[(i, column)];
                            }
                            total += weight * q.re;
                        }
                        out[part.constraint] += total;
                    }
                }
                Dense::Diagonal(d) => {
                    for part in &block.parts {
                        out[part.constraint] +=
                            part.full_entries.iter().map(|&(r, _, v)| v.re * d[r]).sum::<f64>();
                    }
                }
            }
        }
        out
    }

    /// 𝒜*(y) = Σ y_i A_i, blockwise dense, in matrices from `pool`.
    pub(crate) fn adjoint(&self, y: &[f64], pool: &mut Pool) -> BlockDiagonal {
        self.blocks
            .iter()
            .map(|block| {
                let mut out = match block.kind {
                    BlockKind::Diagonal => Dense::Diagonal(vec![0.0; block.size]),
                    _ => Dense::Full(pool.take_zeroed(block.size)),
                };
                match &mut out {
                    Dense::Full(m) => {
                        for part in &block.parts {
                            let yi = y[part.constraint];
                            for &(r, c, v) in &part.full_entries {
                                m[(r, c)] += v * yi;
                            }
                        }
                        // The low-rank terms as one product V diag(weights) Vᴴ.
                        let weights = low_rank_weights(block, y);
                        if !weights.is_empty() {
                            let weighted = Mat::from_fn(block.size, weights.len(), |i, j| {
                                block.low_rank_vectors[(i, j)] * weights[j]
                            });
                            mul_into(
                                m,
                                weighted.as_ref(),
                                block.low_rank_vectors.adjoint(),
                                true,
                                Par::Seq,
                            );
                        }
                    }
                    Dense::Diagonal(d) => {
                        for part in &block.parts {
                            for &(r, _, v) in &part.full_entries {
                                d[r] += v.re * y[part.constraint];
                            }
                        }
                    }
                }
                out
            })
            .collect()
    }

    /// X V and Z⁻¹ V for each full block's low-rank vectors V (`None` for diagonal
    /// blocks): the Schur complement and every X 𝒜*(y) Z⁻¹ of one iteration use them.
    pub(crate) fn low_rank_products(
        &self,
        x: &BlockDiagonal,
        z_inv: &BlockDiagonal,
        par: Par,
    ) -> LowRankProducts {
        self.blocks
            .iter()
            .zip(x)
            .zip(z_inv)
            .map(|((block, xb), zb)| match (xb, zb) {
                (Dense::Full(xm), Dense::Full(zm)) => Some((
                    mul(xm.as_ref(), block.low_rank_vectors.as_ref(), par),
                    mul(zm.as_ref(), block.low_rank_vectors.as_ref(), par),
                )),
                _ => None,
            })
            .collect()
    }

    /// X 𝒜*(y) Z⁻¹ blockwise, from the structure of 𝒜*(y) = S + V diag(c) Vᴴ (S the sparse
    /// entries, c the low-rank weights): (X S) Z⁻¹ + (X V) diag(c) (Z⁻¹ V)ᴴ, one dense product
    /// per block where forming 𝒜*(y) and multiplying would take two.
    pub(crate) fn x_adjoint_z_inv(
        &self,
        x: &BlockDiagonal,
        z_inv: &BlockDiagonal,
        low_rank: &LowRankProducts,
        y: &[f64],
        pool: &mut Pool,
        par: Par,
    ) -> BlockDiagonal {
        let mut out = BlockDiagonal::with_capacity(self.blocks.len());
        for (((block, xb), zb), products) in self.blocks.iter().zip(x).zip(z_inv).zip(low_rank) {
            out.push(match (xb, zb, products) {
                (Dense::Full(xm), Dense::Full(zm), Some((xv, zv))) => {
                    Dense::Full(self.x_adjoint_z_inv_full(block, (xm, zm), (xv, zv), y, pool, par))
                }
                (Dense::Diagonal(xd), Dense::Diagonal(zd), None) => {
                    let mut adjoint = vec![0.0; block.size];
                    for part in &block.parts {
                        for &(r, _, v) in &part.full_entries {
                            adjoint[r] += v.re * y[part.constraint];
                        }
                    }
                    Dense::Diagonal((0..block.size).map(|i| xd[i] * adjoint[i] * zd[i]).collect())
                }
                _ => unreachable!("X, Z⁻¹ and the low-rank products share the block structure"),
            });
        }
        out
    }

    fn x_adjoint_z_inv_full(
        &self,
        block: &CompiledBlock,
        (x, z_inv): (&Mat<c64>, &Mat<c64>),
        (xv, zv): (&Mat<c64>, &Mat<c64>),
        y: &[f64],
        pool: &mut Pool,
        par: Par,
    ) -> Mat<c64> {
        let n = block.size;
        let entries: usize = block.parts.iter().map(|part| part.full_entries.len()).sum();
        // X S: a column of X per entry while that is cheaper than the dense product.
        let sparse_route = entries <= n * n / 2;
        let mut x_s = if sparse_route { pool.take_zeroed(n) } else { pool.take(n) };
        if sparse_route {
            for part in &block.parts {
                let yi = y[part.constraint];
                for &(r, c, v) in &part.full_entries {
                    let scale = v * yi;
                    let source = x.col_as_slice(r);
                    for (dst, src) in x_s.col_as_slice_mut(c).iter_mut().zip(source) {
                        *dst += src * scale;
                    }
                }
            }
        } else {
            let mut sparse = pool.take_zeroed(n);
            for part in &block.parts {
                for &(r, c, v) in &part.full_entries {
                    sparse[(r, c)] += v * y[part.constraint];
                }
            }
            mul_into(&mut x_s, x.as_ref(), sparse.as_ref(), false, par);
            pool.give(sparse);
        }
        let mut out;
        if entries > 0 {
            out = pool.take(n);
            mul_into(&mut out, x_s.as_ref(), z_inv.as_ref(), false, par);
        } else {
            out = pool.take_zeroed(n);
        }
        pool.give(x_s);
        let weights = low_rank_weights(block, y);
        if weights.iter().any(|w| *w != 0.0) {
            let weighted = Mat::from_fn(n, weights.len(), |i, j| xv[(i, j)] * weights[j]);
            mul_into(&mut out, weighted.as_ref(), zv.adjoint(), true, par);
        }
        out
    }

    /// The Schur complement M_ij = Σ_blocks Re Tr(A_i X A_j Z⁻¹) (diagonal blocks:
    /// Σ a_i x a_j / z), symmetric positive definite for X, Z ≻ 0 and independent A_i.
    pub(crate) fn schur(
        &self,
        x: &BlockDiagonal,
        z_inv: &BlockDiagonal,
        low_rank: &LowRankProducts,
        par: Par,
    ) -> Mat<f64> {
        let m = self.constraints();
        let mut schur = Mat::<f64>::zeros(m, m);
        for (((block, xb), zb), products) in self.blocks.iter().zip(x).zip(z_inv).zip(low_rank) {
            match (xb, zb, products) {
                (Dense::Full(xm), Dense::Full(zm), Some((xv, zv))) => {
                    self.schur_full(block, xm, zm, (xv, zv), &mut schur, par)
                }
                (Dense::Diagonal(xd), Dense::Diagonal(zd), None) => {
                    let mut scaled = vec![0.0; block.size];
                    for (a, part) in block.parts.iter().enumerate() {
                        for &(r, _, v) in &part.full_entries {
                            scaled[r] = v.re * xd[r] * zd[r];
                        }
                        for other in &block.parts[a..] {
                            let value: f64 =
                                other.full_entries.iter().map(|&(r, _, v)| v.re * scaled[r]).sum();
                            schur[(part.constraint, other.constraint)] += value;
                            if other.constraint != part.constraint {
                                schur[(other.constraint, part.constraint)] += value;
                            }
                        }
                        for &(r, _, _) in &part.full_entries {
                            scaled[r] = 0.0;
                        }
                    }
                }
                _ => unreachable!("X and Z⁻¹ share the block structure"),
            }
        }
        schur
    }

    fn schur_full(
        &self,
        block: &CompiledBlock,
        x: &Mat<c64>,
        z_inv: &Mat<c64>,
        (xv, zv): (&Mat<c64>, &Mat<c64>),
        schur: &mut Mat<f64>,
        par: Par,
    ) {
        let lx = mul(block.low_rank_vectors.adjoint(), xv.as_ref(), par); // Vᴴ X V
        let lz = mul(block.low_rank_vectors.adjoint(), zv.as_ref(), par); // Vᴴ Z⁻¹ V
        // Buffers of the heavy route (not allocated for blocks without heavy parts).
        let heavy = block.parts.iter().any(|part| part.heavy);
        let dense_size = if heavy { block.size } else { 0 };
        let mut ax = Mat::<c64>::zeros(dense_size, dense_size);
        let mut g = Mat::<c64>::zeros(dense_size, dense_size);
        for (a, part) in block.parts.iter().enumerate() {
            let i = part.constraint;
            if part.heavy {
                // G = Z⁻¹ A_i X; M_ij = Re Tr(A_j G).
                let dense = self.dense_part(block, part);
                mul_into(&mut ax, dense.as_ref(), x.as_ref(), false, par);
                mul_into(&mut g, z_inv.as_ref(), ax.as_ref(), false, par);
                for other in &block.parts[a..] {
                    let mut total = re_trace_with_entries(&other.full_entries, &g);
                    for &(w, column) in &other.low_rank {
                        total +=
                            w * quadratic_form(block.low_rank_vectors.col_as_slice(column), &g).re;
                    }
                    add_symmetric(schur, i, other.constraint, total);
                }
                continue;
            }
            for other in &block.parts[a..] {
                let mut total = c64::new(0.0, 0.0);
                for &(p, q, alpha) in &part.full_entries {
                    for &(r, s, beta) in &other.full_entries {
                        total += alpha * beta * x[(q, r)] * z_inv[(s, p)];
                    }
                    for &(w, column) in &other.low_rank {
                        total += alpha * xv[(q, column)] * zv[(p, column)].conj() * w;
                    }
                }
                for &(w, u) in &part.low_rank {
                    for &(r, s, beta) in &other.full_entries {
                        total += beta * xv[(r, u)].conj() * zv[(s, u)] * w;
                    }
                    for &(w2, v) in &other.low_rank {
                        total += lx[(u, v)] * lz[(v, u)] * (w * w2);
                    }
                }
                add_symmetric(schur, i, other.constraint, total.re);
            }
        }
    }

    /// ⟨C, X⟩.
    pub(crate) fn objective_value(&self, x: &BlockDiagonal) -> f64 {
        self.blocks.iter().zip(x).map(|(block, xb)| dot(&block.objective, xb)).sum()
    }
}

fn add_symmetric(schur: &mut Mat<f64>, i: usize, j: usize, value: f64) {
    schur[(i, j)] += value;
    if i != j {
        schur[(j, i)] += value;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problem::{Block, ProblemBuilder};

    /// A problem with every kind of data the structured product handles: sparse entries (on and
    /// off the diagonal), low-rank terms, both in one constraint, and a diagonal block; with
    /// `dense`, one more constraint with every entry, which sends the block down the route of
    /// a dense S.
    fn mixed_problem(dense: bool) -> Problem {
        let mut p = ProblemBuilder::new(vec![Block::hermitian(4), Block::diagonal(2)]);
        let v = |k: f64| (0..4).map(|i| c64::new(1.0 + i as f64 * k, 0.5 - k)).collect::<Vec<_>>();
        let a = p.add_constraint(1.0);
        p.constraint_entry(a, 0, 0, 0, c64::new(1.0, 0.0));
        p.constraint_entry(a, 0, 2, 1, c64::new(0.3, -0.7));
        p.constraint_low_rank(a, 0, -0.4, v(0.2));
        p.constraint_entry(a, 1, 0, 0, c64::new(2.0, 0.0));
        let b = p.add_constraint(0.5);
        p.constraint_low_rank(b, 0, 1.5, v(-0.3));
        p.constraint_entry(b, 1, 1, 1, c64::new(-1.0, 0.0));
        let c = p.add_constraint(2.0);
        p.constraint_entry(c, 0, 3, 3, c64::new(1.0, 0.0));
        if dense {
            let d = p.add_constraint(-1.0);
            for i in 0..4 {
                for j in 0..=i {
                    let im = if i == j { 0.0 } else { 0.1 * (i + j) as f64 };
                    p.constraint_entry(d, 0, i, j, c64::new(1.0 / (1 + i + j) as f64, im));
                }
            }
        }
        p.build().expect("valid")
    }

    #[test]
    fn structured_x_adjoint_z_inv_equals_the_dense_product() {
        for dense in [false, true] {
            check_structured_product(dense);
        }
    }

    fn check_structured_product(dense: bool) {
        let data = Compiled::new(&mixed_problem(dense));
        let hermitian_positive = |seed: u64| {
            let g = crate::dense::random_matrix(4, seed);
            let mut m = &g * g.adjoint();
            for i in 0..4 {
                m[(i, i)] += c64::new(1.0, 0.0);
            }
            m
        };
        let x: BlockDiagonal =
            [Dense::Full(hermitian_positive(1)), Dense::Diagonal(vec![0.7, 1.3])]
                .into_iter()
                .collect();
        let z_inv: BlockDiagonal =
            [Dense::Full(hermitian_positive(2)), Dense::Diagonal(vec![2.0, 0.4])]
                .into_iter()
                .collect();
        let y = [0.9, -1.7, 0.25, 0.6];
        let y = &y[..data.constraints()];
        let low_rank = data.low_rank_products(&x, &z_inv, Par::Seq);
        let mut pool = Pool::default();
        let structured = data.x_adjoint_z_inv(&x, &z_inv, &low_rank, y, &mut pool, Par::Seq);
        let adjoint = data.adjoint(y, &mut pool);
        match (&structured[0], &x[0], &adjoint[0], &z_inv[0]) {
            (Dense::Full(s), Dense::Full(xm), Dense::Full(am), Dense::Full(zm)) => {
                let product = xm * am * zm;
                let error = (0..4)
                    .flat_map(|i| (0..4).map(move |j| (i, j)))
                    .map(|(i, j)| (s[(i, j)] - product[(i, j)]).norm())
                    .fold(0.0, f64::max);
                assert!(error <= 1e-12, "dense {dense}: full block differs by {error:e}");
            }
            _ => panic!("block kinds"),
        }
        match (&structured[1], &adjoint[1]) {
            (Dense::Diagonal(s), Dense::Diagonal(a)) => {
                let expected = [0.7 * a[0] * 2.0, 1.3 * a[1] * 0.4];
                assert!((s[0] - expected[0]).abs() <= 1e-14 && (s[1] - expected[1]).abs() <= 1e-14);
            }
            _ => panic!("block kinds"),
        }
    }
}
