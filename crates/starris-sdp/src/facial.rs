//! Facial reduction: constraints ⟨A, X⟩ = 0 with A ⪰ 0 (or ⪯ 0) confine X to a face of the cone,
//! where the problem is solved with an interior and from where its solution is lifted back.
//!
//! With P = sA ⪰ 0 (s = ±1) split by its eigenvectors into a null-space basis V (n × r, the
//! eigenvalues at zero) and a range basis U with eigenvalues Λ ≻ 0, ⟨P, X⟩ = 0 and X ⪰ 0 give
//! P X = 0, so X = V Y Vᴴ with Y ⪰ 0 of size r. Every other data matrix becomes Vᴴ A V and the
//! constraint is gone. SDPLIB's gpp100 (⟨J, X⟩ = 0 with J = eeᵀ next to diag X = 1) has no
//! strictly feasible X; reduced, it has one, and the method no longer ends with X singular and
//! ‖Z⁻¹‖ ~ 1e9, where its outcome depended on rounding. This is one step of Borwein and
//! Wolkowicz's facial reduction, for the certificates that the constraints themselves are
//! (Permenter and Parrilo's "partial" reductions find more; they are not done here).
//!
//! Lifting one stage back (several are undone in reverse): X = V Y Vᴴ; the kept multipliers
//! stay, the dropped one is y_J = s t, and with S = C − Σ_{i≠J} y_i A_i,
//! Z = S − t P − V (Vᴴ S V − Z_Y) Vᴴ, which keeps the reduced problem's dual residual and reads
//! [[Z_Y, Vᴴ S U], [Uᴴ S V, Uᴴ S U − t Λ]] in the basis [V U]: positive semidefinite exactly
//! when t ≤ τ = λ_min(Λ^{-1/2} (Uᴴ S U − Uᴴ S V Z_Y⁻¹ Vᴴ S U) Λ^{-1/2}) (a Schur complement,
//! with Z_Y ≻ 0 the reduced iterate). The lift takes t = τ − ‖S‖_F / λ_max(Λ): Z's new
//! directions get eigenvalues of about ‖S‖ rather than about zero, so that an earlier stage's
//! lift, which inverts this Z, meets a well-conditioned matrix (a more negative t only adds to Z
//! along P's range, which X does not see). The objective values are unchanged
//! (the dropped right-hand side is zero), the primal residual is the reduced one, and Z ⪰ 0 by
//! construction: a certified solution of the reduced problem is one of the original.
//!
//! Detection is cheap where it fails, as on P3: a constraint qualifies only with b = 0, every
//! part in a full block, one sign over its diagonal entries and low-rank weights, and diagonal
//! support for every off-diagonal entry (a positive semidefinite matrix with a zero diagonal
//! entry has a zero row); only then is an eigendecomposition computed. Parts in diagonal blocks
//! (which would fix LP variables at zero) are not reduced.

use faer::{Mat, MatRef, Par, c64};

use crate::block_diagonal::{BlockDiagonal, Dense, Iterate};
use crate::dense::{
    Eigen, frobenius, hermitian_eigen, hermitian_part_in_place, mul, self_adjoint_eigen,
};
use crate::operators::Compiled;
use crate::problem::{Block, BlockData, BlockKind, BlockMatrix, Problem, ProblemBuilder, Term};

/// A chain of reductions and the innermost problem, the one solved.
#[derive(Debug)]
pub(crate) struct Reduction {
    stages: Vec<Stage>,
    /// The problem on the face.
    pub(crate) problem: Problem,
}

/// One constraint removed: the problem before, and how its blocks map to the face.
#[derive(Debug)]
struct Stage {
    outer: Problem,
    /// The constraint of `outer` whose matrix defines the face.
    dropped: usize,
    /// s with s A_dropped ⪰ 0.
    sign: f64,
    /// Constraints of `outer` kept, by index in the inner problem (the others are `dropped`
    /// and constraints that vanish on the face with b = 0, whose multipliers are zero).
    kept: Vec<usize>,
    /// Per block of `outer`, the face where the dropped constraint has a part.
    faces: Vec<Option<Face>>,
}

/// A block's face: bases of P's null space and range, and P's eigenvalues on the range.
#[derive(Debug)]
struct Face {
    null: Mat<c64>,
    range: Mat<c64>,
    range_values: Vec<f64>,
}

impl Reduction {
    /// Constraints of the original problem that the reduced one no longer has, increasing.
    pub(crate) fn removed_constraints(&self) -> Vec<usize> {
        // Map each stage's removed indices back to the original numbering.
        let mut removed: Vec<usize> = Vec::new();
        for (depth, stage) in self.stages.iter().enumerate() {
            let outer_to_original = |mut index: usize| {
                for earlier in self.stages[..depth].iter().rev() {
                    index = earlier.kept[index];
                }
                index
            };
            let mut kept = stage.kept.iter().peekable();
            for index in 0..stage.outer.constraints() {
                if kept.peek() == Some(&&index) {
                    kept.next();
                } else {
                    removed.push(outer_to_original(index));
                }
            }
        }
        removed.sort_unstable();
        removed
    }

    /// The reduced problem's (X, y, Z) as the original's; `mu` is the final ⟨X, Z⟩ / ν.
    pub(crate) fn lift(&self, mut point: Iterate, mu: f64) -> Iterate {
        for stage in self.stages.iter().rev() {
            point = stage.lift(point, mu);
        }
        point
    }
}

impl Stage {
    fn lift(&self, point: Iterate, mu: f64) -> Iterate {
        let Iterate { x, y: y_inner, z } = point;
        let data = Compiled::new(&self.outer);
        let mut y = vec![0.0; self.outer.constraints()];
        for (inner, &outer) in self.kept.iter().enumerate() {
            y[outer] = y_inner[inner];
        }
        // S = C − Σ_{i≠J} y_i A_i, blockwise (y_J is still zero).
        let mut scratch = crate::dense::Pool::default();
        let adjoint = data.adjoint(&y, &mut scratch);
        // The largest t keeping every faced block of Z positive semidefinite, and the gap left.
        let mut tau = f64::INFINITY;
        let mut lambda_max: f64 = 0.0;
        let mut margin: f64 = 0.0;
        let mut slacks: Vec<Option<Mat<c64>>> = Vec::with_capacity(self.faces.len());
        for ((block, face), (adjoint_b, z_b)) in
            data.blocks.iter().zip(&self.faces).zip(adjoint.iter().zip(&z))
        {
            let (Some(face), Some(c), Some(a), Some(z_y)) = (
                face.as_ref(),
                dense_complex(&block.objective),
                dense_complex(adjoint_b),
                dense_complex(z_b),
            ) else {
                slacks.push(None);
                continue;
            };
            let s = Mat::from_fn(c.nrows(), c.ncols(), |i, j| c[(i, j)] - a[(i, j)]);
            let su = mul(s.as_ref(), face.range.as_ref(), Par::Seq);
            let usu = mul(face.range.adjoint(), su.as_ref(), Par::Seq);
            let vsu = mul(face.null.adjoint(), su.as_ref(), Par::Seq);
            let z_inv_vsu = pseudo_inverse_times(z_y.as_ref(), vsu.as_ref());
            let correction = mul(vsu.adjoint(), z_inv_vsu.as_ref(), Par::Seq);
            let complement = Mat::from_fn(usu.nrows(), usu.ncols(), |i, j| {
                (usu[(i, j)] - correction[(i, j)])
                    * (face.range_values[i] * face.range_values[j]).sqrt().recip()
            });
            if let Some(Eigen { values, .. }) = hermitian_eigen(complement.as_ref(), Par::Seq) {
                tau = tau.min(values[0]);
            } else {
                tau = f64::NAN;
            }
            lambda_max = face.range_values.iter().copied().fold(lambda_max, f64::max);
            margin = margin.max(s.norm_l2());
            slacks.push(Some(s));
        }
        let t = tau - margin.max(mu) / lambda_max.max(f64::MIN_POSITIVE);
        y[self.dropped] = self.sign * t;

        let mut x_outer = BlockDiagonal::with_capacity(x.len());
        let mut z_outer = BlockDiagonal::with_capacity(z.len());
        for (index, ((xb, zb), face)) in x.into_iter().zip(z).zip(&self.faces).enumerate() {
            let (Some(face), Some(y_block), Some(z_y), Some(s)) =
                (face, dense_complex(&xb), dense_complex(&zb), &slacks[index])
            else {
                x_outer.push(xb);
                z_outer.push(zb);
                continue;
            };
            let v = face.null.as_ref();
            let mut lifted_x =
                mul(mul(v, y_block.as_ref(), Par::Seq).as_ref(), v.adjoint(), Par::Seq);
            hermitian_part_in_place(&mut lifted_x);
            // Z = S − t P − V (Vᴴ S V − Z_Y) Vᴴ.
            let vsv = mul(mul(v.adjoint(), s.as_ref(), Par::Seq).as_ref(), v, Par::Seq);
            let residual = Mat::from_fn(vsv.nrows(), vsv.ncols(), |i, j| vsv[(i, j)] - z_y[(i, j)]);
            let spread = mul(mul(v, residual.as_ref(), Par::Seq).as_ref(), v.adjoint(), Par::Seq);
            let block = &data.blocks[index];
            let p = block
                .parts
                .iter()
                .find(|part| part.constraint == self.dropped)
                .map(|part| data.dense_part_complex(block, part));
            let mut lifted_z = Mat::from_fn(s.nrows(), s.ncols(), |i, j| {
                let p_ij = p.as_ref().map_or(c64::new(0.0, 0.0), |p| p[(i, j)] * self.sign);
                s[(i, j)] - p_ij * t - spread[(i, j)]
            });
            hermitian_part_in_place(&mut lifted_z);
            x_outer.push(Dense::of_kind(lifted_x, block.kind));
            z_outer.push(Dense::of_kind(lifted_z, block.kind));
        }
        Iterate { x: x_outer, y, z: z_outer }
    }
}

/// A dense block as a complex matrix (the lift's arithmetic is complex for real blocks too:
/// it runs once per solve); `None` for a diagonal block.
fn dense_complex(d: &Dense) -> Option<Mat<c64>> {
    match d {
        Dense::Diagonal(_) => None,
        d => Some(d.to_complex()),
    }
}

/// Z⁻¹ B for a Hermitian positive semidefinite Z, by its eigendecomposition with eigenvalues
/// floored at 1e-15 of the largest (the reduced iterate is positive definite; the floor only
/// guards against rounding).
fn pseudo_inverse_times(z: MatRef<'_, c64>, b: MatRef<'_, c64>) -> Mat<c64> {
    let Some(Eigen { values, vectors }) = hermitian_eigen(z, Par::Seq) else {
        return Mat::from_fn(b.nrows(), b.ncols(), |_, _| c64::new(f64::NAN, 0.0));
    };
    let largest = values.iter().copied().fold(0.0, f64::max);
    let floor = (1e-15 * largest).max(f64::MIN_POSITIVE);
    let mut projected = mul(vectors.adjoint(), b, Par::Seq);
    for (i, value) in values.iter().enumerate() {
        let scale = value.max(floor).recip();
        for j in 0..projected.ncols() {
            projected[(i, j)] *= scale;
        }
    }
    mul(vectors.as_ref(), projected.as_ref(), Par::Seq)
}

/// The problem after every reduction found in turn, or `None` if there is none.
pub(crate) fn reduce(problem: &Problem) -> Option<Reduction> {
    let mut stages = Vec::new();
    let mut current: Option<Problem> = None;
    loop {
        let outer = current.as_ref().unwrap_or(problem);
        let Some((dropped, sign, faces)) = find_face(outer) else { break };
        let Some((inner, kept)) = restrict(outer, dropped, &faces) else { break };
        let outer = current.take().unwrap_or_else(|| problem.clone());
        stages.push(Stage { outer, dropped, sign, kept, faces });
        current = Some(inner);
    }
    current.map(|problem| Reduction { stages, problem })
}

/// Relative size below which an eigenvalue counts as zero (of the largest, times the size).
const NULL_TOLERANCE: f64 = 64.0 * f64::EPSILON;

/// The first constraint defining a proper face: its index, its sign and its blocks' faces.
fn find_face(problem: &Problem) -> Option<(usize, f64, Vec<Option<Face>>)> {
    'constraints: for (index, matrix) in problem.constraints.iter().enumerate() {
        if problem.rhs[index] != 0.0 || matrix.is_empty() {
            continue;
        }
        let Some(sign) = semidefinite_sign(problem, matrix) else { continue };
        let mut faces: Vec<Option<Face>> = (0..problem.blocks.len()).map(|_| None).collect();
        for (block, data) in matrix {
            let spec = problem.blocks[*block];
            let p = dense(spec.size, data, sign);
            let real = spec.kind == BlockKind::Symmetric;
            let Some((values, vectors)) = self_adjoint_eigen(p.as_ref(), real, Par::Seq) else {
                continue 'constraints;
            };
            let largest = values.iter().map(|v| v.abs()).fold(0.0, f64::max);
            let tolerance = NULL_TOLERANCE * spec.size as f64 * largest;
            if values[0] < -tolerance || largest == 0.0 {
                continue 'constraints;
            }
            let null: Vec<usize> = (0..spec.size).filter(|&i| values[i] <= tolerance).collect();
            if null.is_empty() {
                // X's block would be zero: left to the method, which reports what it finds.
                continue 'constraints;
            }
            let range: Vec<usize> = (0..spec.size).filter(|&i| values[i] > tolerance).collect();
            let columns = |which: &[usize]| {
                Mat::from_fn(spec.size, which.len(), |i, j| vectors[(i, which[j])])
            };
            faces[*block] = Some(Face {
                null: columns(&null),
                range: columns(&range),
                range_values: range.iter().map(|&i| values[i]).collect(),
            });
        }
        return Some((index, sign, faces));
    }
    None
}

/// s = ±1 if the necessary conditions for s A ⪰ 0 hold: every part in a full block, one sign
/// over diagonal entries and low-rank weights, and, in parts without low-rank terms, nonzero
/// diagonal entries in the row and column of every off-diagonal entry.
fn semidefinite_sign(problem: &Problem, matrix: &BlockMatrix) -> Option<f64> {
    let mut sign = 0.0;
    let mut agrees = |value: f64| {
        if value == 0.0 {
            return true;
        }
        if sign == 0.0 {
            sign = value.signum();
        }
        value.signum() == sign
    };
    for (block, data) in matrix {
        if problem.blocks[*block].kind == BlockKind::Diagonal {
            return None;
        }
        let mut diagonal = vec![false; problem.blocks[*block].size];
        for &(r, c, v) in &data.entries {
            if r == c {
                if !agrees(v.re) {
                    return None;
                }
                diagonal[r] = true;
            }
        }
        for (w, _) in &data.low_rank {
            if !agrees(*w) {
                return None;
            }
        }
        if data.low_rank.is_empty()
            && data.entries.iter().any(|&(r, c, _)| r != c && !(diagonal[r] && diagonal[c]))
        {
            return None;
        }
    }
    (sign != 0.0).then_some(sign)
}

/// `scale` times one part as a dense Hermitian matrix of size `n`.
fn dense(n: usize, data: &BlockData, scale: f64) -> Mat<c64> {
    let mut m = Mat::<c64>::zeros(n, n);
    for &(r, c, v) in &data.entries {
        m[(r, c)] += v * scale;
        if r != c {
            m[(c, r)] += v.conj() * scale;
        }
    }
    for (w, v) in &data.low_rank {
        for j in 0..n {
            let vj = v[j].conj() * (w * scale);
            for i in 0..n {
                m[(i, j)] += v[i] * vj;
            }
        }
    }
    m
}

/// The problem on the faces: blocks with faces shrink, every matrix becomes Vᴴ A V there, the
/// dropped constraint and those vanishing on the face with b = 0 go. `None` if a constraint
/// vanishes with b ≠ 0 (the problem is infeasible; the method on the original reports it).
fn restrict(
    problem: &Problem,
    dropped: usize,
    faces: &[Option<Face>],
) -> Option<(Problem, Vec<usize>)> {
    let blocks: Vec<Block> = problem
        .blocks
        .iter()
        .zip(faces)
        .map(|(b, face)| match face {
            Some(face) => Block { kind: b.kind, size: face.null.ncols() },
            None => *b,
        })
        .collect();
    let mut builder = ProblemBuilder::new(blocks.clone());
    // The original problem passed its memory check; its restriction to a face is smaller.
    builder.memory_limit_bytes(u64::MAX);
    for (block, data) in &problem.objective {
        let part = restrict_part(data, faces[*block].as_ref(), blocks[*block].size);
        for term in part.terms {
            builder.objective_term(*block, term);
        }
    }
    let mut kept = Vec::new();
    for (index, matrix) in problem.constraints.iter().enumerate() {
        if index == dropped {
            continue;
        }
        let parts: Vec<(usize, Restricted)> = matrix
            .iter()
            .map(|(block, data)| {
                (*block, restrict_part(data, faces[*block].as_ref(), blocks[*block].size))
            })
            .filter(|(_, part)| !part.vanishes)
            .collect();
        if parts.is_empty() {
            if problem.rhs[index] == 0.0 {
                continue; // 0 = 0 on the face: its multiplier is zero.
            }
            return None;
        }
        let id = builder.add_constraint(problem.rhs[index]);
        for (block, part) in parts {
            for term in part.terms {
                builder.constraint_term(id, block, term);
            }
        }
        kept.push(index);
    }
    // The data come from a valid problem through orthonormal bases: building cannot fail but
    // for rounding to non-finite values, in which case the original problem is solved instead.
    builder.build().ok().map(|inner| (inner, kept))
}

/// One part on its face.
struct Restricted {
    terms: Vec<Term>,
    /// Whether Vᴴ A V is zero to rounding (relative to A).
    vanishes: bool,
}

/// Vᴴ A V for one part (A itself without a face): as rank-one terms w u uᴴ when there are at
/// most half as many as the face's size (Vᴴ e_r for a diagonal entry, ½ (a ± v̄ b) for an
/// off-diagonal one with a = Vᴴ e_r, b = Vᴴ e_c, (w, Vᴴ u) for a term w u uᴴ), as dense entries
/// from two products otherwise.
fn restrict_part(data: &BlockData, face: Option<&Face>, size: usize) -> Restricted {
    let Some(face) = face else {
        let mut terms: Vec<Term> =
            data.entries.iter().map(|&(r, c, v)| Term::Entry(r, c, v)).collect();
        terms.extend(data.low_rank.iter().map(|(w, v)| Term::LowRank(*w, v.clone())));
        return Restricted { terms, vanishes: false };
    };
    let v = face.null.as_ref();
    // ‖A‖_F is at most this (each term's norm, summed).
    let norm_bound: f64 = data
        .entries
        .iter()
        .map(|&(r, c, value)| if r == c { value.re.abs() } else { 2.0 * value.norm() })
        .sum::<f64>()
        + data
            .low_rank
            .iter()
            .map(|(w, u)| w.abs() * u.iter().map(|x| x.norm_sqr()).sum::<f64>())
            .sum::<f64>();
    let rank_one_count =
        data.entries.iter().map(|&(r, c, _)| if r == c { 1 } else { 2 }).sum::<usize>()
            + data.low_rank.len();
    let (norm, terms) = if 2 * rank_one_count <= size {
        let row = |r: usize| -> Vec<c64> { (0..size).map(|k| v[(r, k)].conj()).collect() };
        let mut rank_one: Vec<(f64, Vec<c64>)> = Vec::with_capacity(rank_one_count);
        for &(r, c, value) in &data.entries {
            if r == c {
                rank_one.push((value.re, row(r)));
            } else {
                let (a, b) = (row(r), row(c));
                let plus = a.iter().zip(&b).map(|(x, y)| x + value.conj() * y).collect();
                let minus = a.iter().zip(&b).map(|(x, y)| x - value.conj() * y).collect();
                rank_one.push((0.5, plus));
                rank_one.push((-0.5, minus));
            }
        }
        for (w, u) in &data.low_rank {
            let projected = (0..size)
                .map(|k| (0..u.len()).map(|i| v[(i, k)].conj() * u[i]).sum::<c64>())
                .collect();
            rank_one.push((*w, projected));
        }
        // ‖Σ w_i u_i u_iᴴ‖_F² = Σ_ij w_i w_j |u_iᴴ u_j|², without forming the sum.
        let mut norm_squared = 0.0;
        for (wi, ui) in &rank_one {
            for (wj, uj) in &rank_one {
                let inner: c64 = ui.iter().zip(uj).map(|(a, b)| a.conj() * b).sum();
                norm_squared += wi * wj * inner.norm_sqr();
            }
        }
        let terms = rank_one.into_iter().map(|(w, u)| Term::LowRank(w, u)).collect();
        (norm_squared.max(0.0).sqrt(), terms)
    } else {
        // Many terms: Vᴴ A V by two dense products.
        let a = dense(v.nrows(), data, 1.0);
        let restricted = mul(mul(v.adjoint(), a.as_ref(), Par::Seq).as_ref(), v, Par::Seq);
        let mut terms = Vec::new();
        for j in 0..size {
            for i in 0..=j {
                // The mean of the two mirrored entries: exactly Hermitian, as the builder wants.
                let value = (restricted[(i, j)] + restricted[(j, i)].conj()) * 0.5;
                let value = if i == j { c64::new(value.re, 0.0) } else { value };
                if value != c64::new(0.0, 0.0) {
                    terms.push(Term::Entry(i, j, value));
                }
            }
        }
        (frobenius(restricted.as_ref()), terms)
    };
    let vanishes = norm <= NULL_TOLERANCE * size as f64 * norm_bound;
    Restricted { terms, vanishes }
}
