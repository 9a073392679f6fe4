//! The data in the forms the iteration uses, and the operators 𝒜, 𝒜* and the Schur complement.
//!
//! Complex Hermitian blocks hold complex matrices, real symmetric blocks real ones (their data
//! are validated real), diagonal blocks vectors; each operator is written once over the scalar
//! type ([`Stored`]) and dispatched per block.

use faer::{Mat, Par, c64};

use crate::block_diagonal::{BlockDiagonal, Dense, Stored, dot};
use crate::dense::{Pool, mul, mul_into};
use crate::problem::{BlockData, BlockKind, Problem};

/// Per block, X V and Z⁻¹ V for the block's low-rank vectors V (`None` for diagonal
/// blocks); see [`Compiled::low_rank_products`].
pub(crate) type LowRankProducts = Vec<Option<(Dense, Dense)>>;

/// One constraint's data in one block, in the forms the Schur complement uses.
#[derive(Debug, Clone)]
pub(crate) struct Part {
    pub(crate) constraint: usize,
    /// Entries of both triangles: (row, col, value) with A[row, col] = value.
    pub(crate) full_entries: Vec<(usize, usize, c64)>,
    /// (weight, column of the block's low-rank vectors).
    pub(crate) low_rank: Vec<(f64, usize)>,
    /// How the Schur complement's entries of this part are formed.
    pub(crate) route: SchurRoute,
}

/// How the Schur complement entries M_ij (j from i on) of one constraint's part are formed.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum SchurRoute {
    /// Sums over pairs of entries and low-rank terms: cheapest for parts with few entries
    /// meeting few entries.
    Pairwise,
    /// G = Z⁻¹ A_i X from the k distinct rows of A_i that hold entries (these rows), one
    /// n × k × n product, then M_ij = Re Tr(A_j G): for a sparse part without low-rank terms
    /// whose pairs with the later parts would cost more (SDPA's F2 formula).
    Rows(Vec<usize>),
    /// G from the dense A_i and two dense products: for parts with more entries than rows.
    Dense,
}

/// Pairwise terms cost about this many times a multiply–add of a dense product (two gathered
/// loads and three multiplications each, against a vectorised kernel); measured on SDPLIB
/// (docs/performance.md).
const PAIR_TO_PRODUCT_COST: usize = 10;

/// Blocks below this size keep the pairwise sums: their products are too small to run at a
/// dense kernel's speed.
const ROWS_FROM_SIZE: usize = 16;

/// The route of each part of a block, parts in constraint order.
fn routes(kind: BlockKind, size: usize, parts: &[Part]) -> Vec<SchurRoute> {
    let mut later_entries: usize = parts.iter().map(|part| part.full_entries.len()).sum();
    parts
        .iter()
        .map(|part| {
            let full = &part.full_entries;
            let route = if kind == BlockKind::Diagonal {
                SchurRoute::Pairwise
            } else if full.len() > size.max(4) {
                // Pairwise sums cost nnz_i · nnz_j; past about n entries a dense G is cheaper.
                SchurRoute::Dense
            } else {
                let mut rows: Vec<usize> = full.iter().map(|&(r, _, _)| r).collect();
                rows.sort_unstable();
                rows.dedup();
                let product = 2 * size * size * rows.len() + full.len() * size;
                let pairs = full.len() * later_entries;
                if size >= ROWS_FROM_SIZE
                    && part.low_rank.is_empty()
                    && product < PAIR_TO_PRODUCT_COST * pairs
                {
                    SchurRoute::Rows(rows)
                } else {
                    SchurRoute::Pairwise
                }
            };
            later_entries -= full.len();
            route
        })
        .collect()
}

/// One block with the parts of every constraint touching it.
#[derive(Debug, Clone)]
pub(crate) struct CompiledBlock {
    pub(crate) kind: BlockKind,
    pub(crate) size: usize,
    /// The objective C in this block.
    pub(crate) objective: Dense,
    /// All low-rank vectors of this block's constraints, as the columns of a matrix of the
    /// block's scalar type (complex for diagonal blocks, which have none).
    pub(crate) low_rank_vectors: Dense,
    /// Constraint parts, sorted by constraint.
    pub(crate) parts: Vec<Part>,
}

impl CompiledBlock {
    /// The low-rank vectors as a matrix of `T`, the block's scalar type.
    fn vectors<T: Stored>(&self) -> &Mat<T> {
        T::of(&self.low_rank_vectors).expect("vectors in the block's scalar type")
    }

    /// How many low-rank vectors the block's constraints have.
    fn low_rank_vectors_count(&self) -> usize {
        match &self.low_rank_vectors {
            Dense::Full(m) => m.ncols(),
            Dense::Real(m) => m.ncols(),
            Dense::Diagonal(_) => 0,
        }
    }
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
fn add_rank_one<T: Stored>(m: &mut Mat<T>, v: &[T], scale: f64) {
    for (j, vj) in v.iter().enumerate() {
        let vj = vj.conjugate() * scale;
        for (mij, vi) in m.col_as_slice_mut(j).iter_mut().zip(v) {
            *mij += *vi * vj;
        }
    }
}

/// c with 𝒜*(y)'s low-rank part in `block` = V diag(c) Vᴴ: each low-rank vector's weight times its
/// constraint's y, summed.
fn low_rank_weights(block: &CompiledBlock, y: &[f64]) -> Vec<f64> {
    let mut weights = vec![0.0; block.low_rank_vectors_count()];
    for part in &block.parts {
        for &(w, column) in &part.low_rank {
            weights[column] += w * y[part.constraint];
        }
    }
    weights
}

/// Re Tr(A W) = Σ Re(A_rc W_cr) over the full entries of A.
fn re_trace_with_entries<T: Stored>(entries: &[(usize, usize, c64)], w: &Mat<T>) -> f64 {
    entries.iter().map(|&(r, c, v)| (T::from_c64(v) * w[(c, r)]).real_part()).sum()
}

/// vᴴ W v.
fn quadratic_form<T: Stored>(v: &[T], w: &Mat<T>) -> T {
    (0..v.len())
        .map(|j| {
            w.col_as_slice(j).iter().zip(v).map(|(wij, vi)| vi.conjugate() * *wij).sum::<T>() * v[j]
        })
        .sum()
}

/// Adds `scale · data` to a dense matrix.
fn add_data<T: Stored>(m: &mut Mat<T>, data: &BlockData, scale: f64) {
    for (r, c, v) in full_entries(data) {
        m[(r, c)] += T::from_c64(v) * scale;
    }
    for (w, v) in &data.low_rank {
        let v: Vec<T> = v.iter().map(|x| T::from_c64(*x)).collect();
        add_rank_one(m, &v, w * scale);
    }
}

/// Adds `scale · data` to a block.
fn add_scaled(dst: &mut Dense, data: &BlockData, scale: f64) {
    match dst {
        Dense::Full(m) => add_data(m, data, scale),
        Dense::Real(m) => add_data(m, data, scale),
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
        BlockKind::Symmetric => Dense::Real(Mat::zeros(size, size)),
        BlockKind::Hermitian => Dense::Full(Mat::zeros(size, size)),
    }
}

/// 𝒜(W) of one dense block, added to `out`.
fn apply_dense<T: Stored>(block: &CompiledBlock, wm: &Mat<T>, out: &mut [f64]) {
    let vectors = block.vectors::<T>();
    // vᴴ W v for every low-rank vector.
    let wv: Mat<T> = mul(wm.as_ref(), vectors.as_ref(), Par::Seq);
    for part in &block.parts {
        let mut total = re_trace_with_entries(&part.full_entries, wm);
        for &(weight, column) in &part.low_rank {
            let v = vectors.col(column);
            let mut q = T::from_re(0.0);
            for i in 0..block.size {
                q += v[i].conjugate() * wv[(i, column)];
            }
            total += weight * q.real_part();
        }
        out[part.constraint] += total;
    }
}

/// 𝒜*(y) of one dense block, added to `m`.
fn adjoint_dense<T: Stored>(block: &CompiledBlock, y: &[f64], m: &mut Mat<T>) {
    for part in &block.parts {
        let yi = y[part.constraint];
        for &(r, c, v) in &part.full_entries {
            m[(r, c)] += T::from_c64(v) * yi;
        }
    }
    // The low-rank terms as one product V diag(weights) Vᴴ.
    let weights = low_rank_weights(block, y);
    if !weights.is_empty() {
        let vectors = block.vectors::<T>();
        let weighted = Mat::from_fn(block.size, weights.len(), |i, j| vectors[(i, j)] * weights[j]);
        mul_into(m, weighted.as_ref(), vectors.adjoint(), true, Par::Seq);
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
                low_rank_vectors: Dense::Full(Mat::zeros(b.size, 0)),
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
                blocks[*block].parts.push(Part {
                    constraint: i,
                    full_entries: full_entries(data),
                    low_rank,
                    route: SchurRoute::Pairwise,
                });
            }
        }
        for block in &mut blocks {
            let routes = routes(block.kind, block.size, &block.parts);
            for (part, route) in block.parts.iter_mut().zip(routes) {
                part.route = route;
            }
        }
        for (block, columns) in blocks.iter_mut().zip(vectors) {
            let complex = Mat::from_fn(block.size, columns.len(), |i, j| columns[j][i]);
            block.low_rank_vectors = match block.kind {
                BlockKind::Symmetric => {
                    Dense::Real(Mat::from_fn(block.size, columns.len(), |i, j| complex[(i, j)].re))
                }
                _ => Dense::Full(complex),
            };
        }
        Compiled { blocks, rhs: problem.rhs.clone() }
    }

    pub(crate) fn constraints(&self) -> usize {
        self.rhs.len()
    }

    /// Dense A_i restricted to one block (for norms and the heavy Schur route), in the block's
    /// scalar type.
    pub(crate) fn dense_part<T: Stored>(&self, block: &CompiledBlock, part: &Part) -> Mat<T> {
        let n = block.size;
        let mut m = Mat::zeros(n, n);
        for &(r, c, v) in &part.full_entries {
            m[(r, c)] += T::from_c64(v);
        }
        let vectors = block.vectors::<T>();
        for &(w, column) in &part.low_rank {
            add_rank_one(&mut m, vectors.col_as_slice(column), w);
        }
        m
    }

    /// [`Compiled::dense_part`] as a complex matrix, whatever the block's scalar type.
    pub(crate) fn dense_part_complex(&self, block: &CompiledBlock, part: &Part) -> Mat<c64> {
        match block.kind {
            BlockKind::Symmetric => Dense::Real(self.dense_part::<f64>(block, part)).to_complex(),
            _ => self.dense_part::<c64>(block, part),
        }
    }

    /// ‖A_i‖_F restricted to one block.
    pub(crate) fn part_norm(&self, block: &CompiledBlock, part: &Part) -> f64 {
        match block.kind {
            BlockKind::Diagonal => {
                part.full_entries.iter().map(|e| e.2.norm_sqr()).sum::<f64>().sqrt()
            }
            BlockKind::Symmetric => {
                crate::dense::frobenius(self.dense_part::<f64>(block, part).as_ref())
            }
            BlockKind::Hermitian => {
                crate::dense::frobenius(self.dense_part::<c64>(block, part).as_ref())
            }
        }
    }

    /// 𝒜(W)_i = Re Tr(A_i W) summed over blocks, for any (not necessarily Hermitian) W.
    pub(crate) fn apply(&self, w: &BlockDiagonal) -> Vec<f64> {
        let mut out = vec![0.0; self.constraints()];
        for (block, wb) in self.blocks.iter().zip(w) {
            match wb {
                Dense::Full(wm) => apply_dense(block, wm, &mut out),
                Dense::Real(wm) => apply_dense(block, wm, &mut out),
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
            .map(|block| match block.kind {
                BlockKind::Hermitian => {
                    let mut m = pool.take_zeroed(block.size);
                    adjoint_dense::<c64>(block, y, &mut m);
                    Dense::Full(m)
                }
                BlockKind::Symmetric => {
                    let mut m = pool.take_zeroed(block.size);
                    adjoint_dense::<f64>(block, y, &mut m);
                    Dense::Real(m)
                }
                BlockKind::Diagonal => {
                    let mut d = vec![0.0; block.size];
                    for part in &block.parts {
                        for &(r, _, v) in &part.full_entries {
                            d[r] += v.re * y[part.constraint];
                        }
                    }
                    Dense::Diagonal(d)
                }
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
        fn products<T: Stored>(v: &Mat<T>, x: &Mat<T>, z: &Mat<T>, par: Par) -> (Dense, Dense) {
            (T::wrap(mul(x.as_ref(), v.as_ref(), par)), T::wrap(mul(z.as_ref(), v.as_ref(), par)))
        }
        self.blocks
            .iter()
            .zip(x)
            .zip(z_inv)
            .map(|((block, xb), zb)| match (xb, zb) {
                (Dense::Full(xm), Dense::Full(zm)) => {
                    Some(products(block.vectors::<c64>(), xm, zm, par))
                }
                (Dense::Real(xm), Dense::Real(zm)) => {
                    Some(products(block.vectors::<f64>(), xm, zm, par))
                }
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
                    let (xv, zv) = (of::<c64>(xv), of::<c64>(zv));
                    Dense::Full(x_adjoint_z_inv_dense(block, (xm, zm), (xv, zv), y, pool, par))
                }
                (Dense::Real(xm), Dense::Real(zm), Some((xv, zv))) => {
                    let (xv, zv) = (of::<f64>(xv), of::<f64>(zv));
                    Dense::Real(x_adjoint_z_inv_dense(block, (xm, zm), (xv, zv), y, pool, par))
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
                    let (xv, zv) = (of::<c64>(xv), of::<c64>(zv));
                    self.schur_dense(block, (xm, zm), (xv, zv), &mut schur, par)
                }
                (Dense::Real(xm), Dense::Real(zm), Some((xv, zv))) => {
                    let (xv, zv) = (of::<f64>(xv), of::<f64>(zv));
                    self.schur_dense(block, (xm, zm), (xv, zv), &mut schur, par)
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

    fn schur_dense<T: Stored>(
        &self,
        block: &CompiledBlock,
        (x, z_inv): (&Mat<T>, &Mat<T>),
        (xv, zv): (&Mat<T>, &Mat<T>),
        schur: &mut Mat<f64>,
        par: Par,
    ) {
        let vectors = block.vectors::<T>();
        let lx: Mat<T> = mul(vectors.adjoint(), xv.as_ref(), par); // Vᴴ X V
        let lz: Mat<T> = mul(vectors.adjoint(), zv.as_ref(), par); // Vᴴ Z⁻¹ V
        // Buffers of the routes through G (not allocated for blocks without such parts).
        let through_g = block.parts.iter().any(|part| part.route != SchurRoute::Pairwise);
        let n = block.size;
        let dense_size = if through_g { n } else { 0 };
        let mut ax = Mat::<T>::zeros(dense_size, dense_size);
        let mut g = Mat::<T>::zeros(dense_size, dense_size);
        for (a, part) in block.parts.iter().enumerate() {
            let i = part.constraint;
            if part.route != SchurRoute::Pairwise {
                // G = Z⁻¹ A_i X; M_ij = Re Tr(A_j G).
                if let SchurRoute::Rows(rows) = &part.route {
                    // (A_i X)[rows, :] transposed (n × k), from X's columns (X is Hermitian:
                    // X[q, c] = conj(X[c, q])), and Z⁻¹'s columns at those rows.
                    let k = rows.len();
                    let mut ax_rows = Mat::<T>::zeros(n, k);
                    for &(p, q, alpha) in &part.full_entries {
                        let r = rows.binary_search(&p).expect("rows of the entries");
                        let alpha = T::from_c64(alpha);
                        let (column, source) = (ax_rows.col_as_slice_mut(r), x.col_as_slice(q));
                        for (dst, src) in column.iter_mut().zip(source) {
                            *dst += alpha * src.conjugate();
                        }
                    }
                    let z_columns = Mat::from_fn(n, k, |s, r| z_inv[(s, rows[r])]);
                    mul_into(&mut g, z_columns.as_ref(), ax_rows.transpose(), false, par);
                } else {
                    let dense = self.dense_part::<T>(block, part);
                    mul_into(&mut ax, dense.as_ref(), x.as_ref(), false, par);
                    mul_into(&mut g, z_inv.as_ref(), ax.as_ref(), false, par);
                }
                for other in &block.parts[a..] {
                    let mut total = re_trace_with_entries(&other.full_entries, &g);
                    for &(w, column) in &other.low_rank {
                        total += w * quadratic_form(vectors.col_as_slice(column), &g).real_part();
                    }
                    add_symmetric(schur, i, other.constraint, total);
                }
                continue;
            }
            for other in &block.parts[a..] {
                let mut total = T::from_re(0.0);
                for &(p, q, alpha) in &part.full_entries {
                    let alpha = T::from_c64(alpha);
                    for &(r, s, beta) in &other.full_entries {
                        total += alpha * T::from_c64(beta) * x[(q, r)] * z_inv[(s, p)];
                    }
                    for &(w, column) in &other.low_rank {
                        total += alpha * xv[(q, column)] * zv[(p, column)].conjugate() * w;
                    }
                }
                for &(w, u) in &part.low_rank {
                    for &(r, s, beta) in &other.full_entries {
                        total += T::from_c64(beta) * xv[(r, u)].conjugate() * zv[(s, u)] * w;
                    }
                    for &(w2, v) in &other.low_rank {
                        total += lx[(u, v)] * lz[(v, u)] * (w * w2);
                    }
                }
                add_symmetric(schur, i, other.constraint, total.real_part());
            }
        }
    }

    /// ⟨C, X⟩.
    pub(crate) fn objective_value(&self, x: &BlockDiagonal) -> f64 {
        self.blocks.iter().zip(x).map(|(block, xb)| dot(&block.objective, xb)).sum()
    }
}

/// The matrix of a low-rank product in the block's scalar type.
fn of<T: Stored>(d: &Dense) -> &Mat<T> {
    T::of(d).expect("products in the block's scalar type")
}

fn x_adjoint_z_inv_dense<T: Stored>(
    block: &CompiledBlock,
    (x, z_inv): (&Mat<T>, &Mat<T>),
    (xv, zv): (&Mat<T>, &Mat<T>),
    y: &[f64],
    pool: &mut Pool,
    par: Par,
) -> Mat<T> {
    let n = block.size;
    let entries: usize = block.parts.iter().map(|part| part.full_entries.len()).sum();
    // X S: a column of X per entry while that is cheaper than the dense product.
    let sparse_route = entries <= n * n / 2;
    let mut x_s: Mat<T> = if sparse_route { pool.take_zeroed(n) } else { pool.take(n) };
    if sparse_route {
        for part in &block.parts {
            let yi = y[part.constraint];
            for &(r, c, v) in &part.full_entries {
                let scale = T::from_c64(v) * yi;
                let source = x.col_as_slice(r);
                for (dst, src) in x_s.col_as_slice_mut(c).iter_mut().zip(source) {
                    *dst += *src * scale;
                }
            }
        }
    } else {
        let mut sparse: Mat<T> = pool.take_zeroed(n);
        for part in &block.parts {
            for &(r, c, v) in &part.full_entries {
                sparse[(r, c)] += T::from_c64(v) * y[part.constraint];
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

    /// A block of size 24 whose sparse constraints (a few entries each, in a few rows) meet
    /// many entries after them: the rows route is chosen for the early ones.
    fn sparse_problem(kind: BlockKind) -> Problem {
        let n = 24;
        let block =
            if kind == BlockKind::Symmetric { Block::symmetric(n) } else { Block::hermitian(n) };
        let mut p = ProblemBuilder::new(vec![block]);
        for k in 0..40 {
            let c = p.add_constraint(1.0 + k as f64);
            let mut used = std::collections::HashSet::new();
            for e in 0..6 {
                let (i, j) = ((k * 7 + e * 5) % n, (k * 3 + e) % n);
                if !used.insert((i.max(j), i.min(j))) {
                    continue;
                }
                let im = if kind == BlockKind::Symmetric || i == j { 0.0 } else { 0.1 * e as f64 };
                p.constraint_entry(
                    c,
                    0,
                    i.max(j),
                    i.min(j),
                    c64::new(1.0 + 0.01 * (k + e) as f64, im),
                );
            }
        }
        p.build().expect("valid")
    }

    #[test]
    fn the_rows_route_equals_the_pairwise_sums() {
        for kind in [BlockKind::Hermitian, BlockKind::Symmetric] {
            let mut data = Compiled::new(&sparse_problem(kind));
            let rows =
                data.blocks[0].parts.iter().filter(|p| matches!(p.route, SchurRoute::Rows(_)));
            assert!(rows.count() > 10, "{kind:?}: the rows route is taken");
            let positive = |seed: u64| {
                let g = crate::dense::random_matrix(24, seed);
                let mut m = &g * g.adjoint();
                for i in 0..24 {
                    m[(i, i)] += c64::new(1.0, 0.0);
                }
                Dense::of_kind(m, kind)
            };
            let x: BlockDiagonal = [positive(3)].into_iter().collect();
            let z_inv: BlockDiagonal = [positive(4)].into_iter().collect();
            let low_rank = data.low_rank_products(&x, &z_inv, Par::Seq);
            let routed = data.schur(&x, &z_inv, &low_rank, Par::Seq);
            for part in &mut data.blocks[0].parts {
                part.route = SchurRoute::Pairwise;
            }
            let pairwise = data.schur(&x, &z_inv, &low_rank, Par::Seq);
            let scale = (0..40).map(|i| pairwise[(i, i)].abs()).fold(0.0, f64::max);
            for i in 0..40 {
                for j in 0..40 {
                    let error = (routed[(i, j)] - pairwise[(i, j)]).abs();
                    assert!(error <= 1e-12 * scale, "{kind:?}: M[{i}, {j}] differs by {error:e}");
                }
            }
        }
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
