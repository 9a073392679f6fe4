//! The native backend: a model compiled to starris-sdp's standard form (one LP block for the
//! scalars and slacks, one block per matrix variable, one per cone written as a matrix).
//!
//! Free scalars are split, x = x⁺ − x⁻; inequalities get slacks; ‖x‖ ≤ t and x·y ≥ ‖z‖² become
//! the arrow matrices [[t, xᵀ], [x, t I]] ⪰ 0 and [[x, zᵀ], [z, y I]] ⪰ 0 (a 2 × 2 diagonal
//! [[x, 0], [0, y]] when z is empty); a linear matrix inequality gets its own block with one
//! equality per entry. Exponential cones are refused: the SDP solver has no such cone.

use std::collections::BTreeMap;

use starris_sdp::{Block, BlockValue, ConstraintId, Mat, ProblemBuilder, Trouble, c64};

use crate::error::ConicError;
use crate::model::{Affine, Constraint, Domain, MatrixKind, MatrixTerm, Model, Sense};
use crate::settings::{Backend, Settings};
use crate::solution::{Solution, Status};

/// Where a scalar variable sits in the LP block: x = x⁺ − x⁻ at two positions, or one.
#[derive(Clone, Copy)]
enum LpPosition {
    Free(usize, usize),
    NonNegative(usize),
}

/// Where a term of an expression goes in the SDP: (block, row, col) entries and low-rank terms.
#[derive(Default)]
struct Row {
    entries: BTreeMap<(usize, usize, usize), c64>,
    low_rank: Vec<(usize, f64, Vec<c64>)>,
}

impl Row {
    fn entry(&mut self, block: usize, row: usize, col: usize, value: c64) {
        *self.entries.entry((block, row, col)).or_default() += value;
    }

    /// Adds `scale · (the expression without its constant)`.
    fn expression(
        &mut self,
        e: &Affine,
        scale: f64,
        positions: &[LpPosition],
        matrix_block: &[usize],
    ) {
        for &(j, a) in &e.terms {
            match positions[j] {
                LpPosition::Free(plus, minus) => {
                    self.entry(0, plus, plus, c64::new(scale * a, 0.0));
                    self.entry(0, minus, minus, c64::new(-scale * a, 0.0));
                }
                LpPosition::NonNegative(p) => self.entry(0, p, p, c64::new(scale * a, 0.0)),
            }
        }
        for term in &e.matrix_terms {
            match term {
                MatrixTerm::Entry { matrix, row, col, value } => {
                    self.entry(matrix_block[*matrix], *row, *col, value * scale)
                }
                MatrixTerm::LowRank { matrix, weight, vector } => {
                    self.low_rank.push((matrix_block[*matrix], weight * scale, vector.clone()))
                }
            }
        }
    }

    fn add_to(self, builder: &mut ProblemBuilder, id: ConstraintId) {
        for ((block, row, col), value) in self.entries {
            if value != c64::new(0.0, 0.0) {
                builder.constraint_entry(id, block, row, col, value);
            }
        }
        for (block, weight, vector) in self.low_rank {
            builder.constraint_low_rank(id, block, weight, vector);
        }
    }
}

fn map_status(status: starris_sdp::Status) -> Status {
    match status {
        starris_sdp::Status::Optimal => Status::Optimal,
        starris_sdp::Status::NearOptimal { .. } => Status::AlmostOptimal,
        starris_sdp::Status::PrimalInfeasible { .. } => Status::Infeasible,
        starris_sdp::Status::DualInfeasible { .. } => Status::Unbounded,
        starris_sdp::Status::IterationLimit { .. } => Status::IterationLimit,
        starris_sdp::Status::NumericalFailure {
            trouble: Trouble::Stalled | Trouble::NoInterior,
            ..
        } => Status::InsufficientProgress,
        starris_sdp::Status::NumericalFailure { .. } => Status::NumericalError,
    }
}

pub(crate) fn solve(model: &Model, settings: &Settings) -> Result<Solution, ConicError> {
    for (name, constraint) in &model.constraints {
        if matches!(constraint, Constraint::BelowLog(..)) {
            return Err(ConicError::Unsupported {
                backend: "starris-sdp",
                cone: "exponential",
                name: name.clone(),
            });
        }
    }
    let compiled = compile(model)?;
    let sdp_settings = starris_sdp::Settings::default().with(|d| {
        d.tolerance_gap = settings.tolerance_gap;
        d.tolerance_feasibility = settings.tolerance_feasibility;
        d.max_iterations = settings.max_iterations as usize;
    });
    let solver = sdp_settings.validate().map_err(backend_error)?;
    let result = solver.solve(&compiled.problem);
    read_solution(model, &compiled, &result)
}

fn backend_error(e: starris_sdp::SdpError) -> ConicError {
    ConicError::Backend { backend: "starris-sdp", message: e.to_string() }
}

/// A model in starris-sdp's standard form, and where its variables are.
struct Compiled {
    problem: starris_sdp::Problem,
    /// Each scalar variable's place in the LP block.
    positions: Vec<LpPosition>,
    /// Each matrix variable's block.
    matrix_block: Vec<usize>,
    /// −1 for a maximised objective (the SDP minimises), 1 otherwise.
    sign: f64,
}

/// The LP block's positions of the scalar variables (free scalars split); position 0 is a
/// scalar fixed to 1 (its own equality) so that the block is never empty. Returns the positions
/// and the block's size so far.
fn lp_positions(model: &Model) -> (Vec<LpPosition>, usize) {
    let mut lp = 1;
    let positions = model
        .variables
        .iter()
        .map(|(_, domain)| match domain {
            Domain::Free => {
                lp += 2;
                LpPosition::Free(lp - 2, lp - 1)
            }
            Domain::NonNegative => {
                lp += 1;
                LpPosition::NonNegative(lp - 1)
            }
        })
        .collect();
    (positions, lp)
}

/// The matrix of expressions a cone's block must equal.
fn cone_matrix<'a>(constraint: &'a Constraint, zero: &'a Affine) -> Vec<Vec<&'a Affine>> {
    match constraint {
        Constraint::SecondOrder(es) => {
            arrow(&es[0], &es[0], &es[1..].iter().collect::<Vec<_>>(), zero)
        }
        Constraint::Hyperbolic(x, y, z) if z.is_empty() => vec![vec![x, zero], vec![zero, y]],
        Constraint::Hyperbolic(x, y, z) => arrow(x, y, &z.iter().collect::<Vec<_>>(), zero),
        Constraint::Psd(m) => m.iter().map(|row| row.iter().collect()).collect(),
        Constraint::Zero(_) | Constraint::NonNegative(_) | Constraint::BelowLog(..) => {
            unreachable!("not a cone written as a matrix")
        }
    }
}

/// The blocks and the equality rows (rhs, row) of the model's constraints: one LP block (its
/// size known only at the end: a slack per inequality), a block per matrix variable, then a
/// block per cone in the order met.
fn constraint_rows(
    model: &Model,
    positions: &[LpPosition],
    lp_start: usize,
) -> (Vec<Block>, Vec<usize>, Vec<(f64, Row)>) {
    let mut lp = lp_start;
    let mut blocks = vec![Block::diagonal(0)];
    let matrix_block: Vec<usize> = model
        .matrices
        .iter()
        .map(|&(_, kind, size)| {
            blocks.push(match kind {
                MatrixKind::Hermitian => Block::hermitian(size),
                MatrixKind::Symmetric => Block::symmetric(size),
            });
            blocks.len() - 1
        })
        .collect();
    let mut rows: Vec<(f64, Row)> = Vec::new();
    let mut fixed = Row::default();
    fixed.entry(0, 0, 0, c64::new(1.0, 0.0));
    rows.push((1.0, fixed));
    let equal =
        |rows: &mut Vec<(f64, Row)>, e: &Affine, extra: Option<(usize, usize, usize, f64)>| {
            let mut row = Row::default();
            row.expression(e, 1.0, positions, &matrix_block);
            if let Some((block, r, c, v)) = extra {
                row.entry(block, r, c, c64::new(v, 0.0));
            }
            rows.push((-e.constant, row));
        };
    // S_{r,c} = e for a symmetric cone block S: ⟨A, S⟩ − (e without constant) = constant.
    let matrix_entry =
        |rows: &mut Vec<(f64, Row)>, block: usize, r: usize, c: usize, e: &Affine| {
            let mut row = Row::default();
            row.expression(e, -1.0, positions, &matrix_block);
            row.entry(block, r, c, c64::new(if r == c { 1.0 } else { 0.5 }, 0.0));
            rows.push((e.constant, row));
        };
    let zero = Affine::default();
    for (_, constraint) in &model.constraints {
        match constraint {
            Constraint::Zero(es) => es.iter().for_each(|e| equal(&mut rows, e, None)),
            Constraint::NonNegative(es) => {
                for e in es {
                    lp += 1;
                    equal(&mut rows, e, Some((0, lp - 1, lp - 1, -1.0)));
                }
            }
            Constraint::SecondOrder(_) | Constraint::Hyperbolic(..) | Constraint::Psd(..) => {
                let matrix = cone_matrix(constraint, &zero);
                blocks.push(Block::symmetric(matrix.len()));
                let block = blocks.len() - 1;
                for c in 0..matrix.len() {
                    for r in 0..=c {
                        matrix_entry(&mut rows, block, r, c, matrix[r][c]);
                    }
                }
            }
            Constraint::BelowLog(..) => unreachable!("refused by solve"),
        }
    }
    blocks[0] = Block::diagonal(lp);
    (blocks, matrix_block, rows)
}

/// The model in standard form: the constraints' rows and the objective (negated when it is
/// maximised).
fn compile(model: &Model) -> Result<Compiled, ConicError> {
    let (positions, lp) = lp_positions(model);
    let (blocks, matrix_block, rows) = constraint_rows(model, &positions, lp);
    let (sense, objective) = &model.objective;
    let sign = if *sense == Sense::Maximise { -1.0 } else { 1.0 };
    let mut builder = ProblemBuilder::new(blocks);
    let mut c = Row::default();
    c.expression(objective, sign, &positions, &matrix_block);
    for ((block, r, col), v) in c.entries {
        if v != c64::new(0.0, 0.0) {
            builder.objective_entry(block, r, col, v);
        }
    }
    for (block, w, v) in c.low_rank {
        builder.objective_low_rank(block, w, v);
    }
    for (rhs, row) in rows {
        let id = builder.add_constraint(rhs);
        row.add_to(&mut builder, id);
    }
    let problem = builder.build().map_err(backend_error)?;
    Ok(Compiled { problem, positions, matrix_block, sign })
}

/// The model's values and objectives from the SDP's solution.
fn read_solution(
    model: &Model,
    compiled: &Compiled,
    result: &starris_sdp::Solution,
) -> Result<Solution, ConicError> {
    let status = map_status(result.status);
    let lp_values = match &result.x[0] {
        BlockValue::Diagonal(d) => d.clone(),
        BlockValue::Matrix(_) => unreachable!("block 0 is diagonal"),
    };
    let values = compiled
        .positions
        .iter()
        .map(|position| match *position {
            LpPosition::Free(plus, minus) => lp_values[plus] - lp_values[minus],
            LpPosition::NonNegative(p) => lp_values[p],
        })
        .collect();
    let matrix_values: Vec<Mat<c64>> = compiled
        .matrix_block
        .iter()
        .map(|&b| match &result.x[b] {
            BlockValue::Matrix(m) => m.clone(),
            BlockValue::Diagonal(_) => unreachable!("matrix blocks are full"),
        })
        .collect();
    let mut solution = Solution {
        model: model.id,
        status,
        objective: f64::NAN,
        dual_objective: f64::NAN,
        values,
        matrix_values,
        backend: Backend::NativeSdp,
        iterations: result.iterations as u32,
        solve_time: result.solve_time,
    };
    if !matches!(status, Status::Infeasible | Status::Unbounded) {
        let objective = &model.objective.1;
        solution.objective = solution.evaluate(objective)?;
        solution.dual_objective = compiled.sign * result.dual_objective + objective.constant;
    }
    Ok(solution)
}

/// [[a, zᵀ], [z, b I]] as a matrix of expression references.
fn arrow<'a>(
    a: &'a Affine,
    b: &'a Affine,
    z: &[&'a Affine],
    zero: &'a Affine,
) -> Vec<Vec<&'a Affine>> {
    let n = z.len() + 1;
    (0..n)
        .map(|r| {
            (0..n)
                .map(|c| match (r, c) {
                    (0, 0) => a,
                    (0, c) => z[c - 1],
                    (r, 0) => z[r - 1],
                    (r, c) if r == c => b,
                    _ => zero,
                })
                .collect()
        })
        .collect()
}
