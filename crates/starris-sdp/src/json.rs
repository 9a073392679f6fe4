//! A JSON problem format (`starris-sdp-problem/1`) for complex problems SDPA cannot hold.
//!
//! ```json
//! { "format": "starris-sdp-problem/1",
//!   "blocks": [{ "kind": "hermitian", "size": 3 }, { "kind": "diagonal", "size": 2 }],
//!   "rhs": [1.0],
//!   "objective": { "entries": [[0, 0, 1, 0.5, -0.25]], "low_rank": [] },
//!   "constraints": [{ "entries": [[0, 0, 0, 1.0, 0.0]], "low_rank": [[0, 2.0, [[1, 0], [0, 1], [0, 0]]]] }] }
//! ```
//!
//! An entry is `[block, row, col, re, im]` (from 0; the mirrored entry is the conjugate), a
//! low-rank term `[block, weight, v]` for weight · v vᴴ with v as `[re, im]` pairs. Reading goes
//! through [`ProblemBuilder`], so a file is checked exactly like a built problem.

use faer::c64;
use serde::{Deserialize, Serialize};

use crate::error::{JsonReason, SdpError};
use crate::problem::{Block, BlockMatrix, Problem, ProblemBuilder};

/// The format tag.
pub const FORMAT: &str = "starris-sdp-problem/1";

#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    format: String,
    blocks: Vec<Block>,
    rhs: Vec<f64>,
    objective: Matrix,
    constraints: Vec<Matrix>,
}

#[derive(Debug, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Matrix {
    entries: Vec<(usize, usize, usize, f64, f64)>,
    low_rank: Vec<(usize, f64, Vec<[f64; 2]>)>,
}

fn to_matrix(parts: &BlockMatrix) -> Matrix {
    let mut m = Matrix::default();
    for (block, data) in parts {
        m.entries.extend(data.entries.iter().map(|&(r, c, v)| (*block, r, c, v.re, v.im)));
        m.low_rank.extend(
            data.low_rank
                .iter()
                .map(|(w, v)| (*block, *w, v.iter().map(|x| [x.re, x.im]).collect())),
        );
    }
    m
}

/// Writes a problem as `starris-sdp-problem/1` JSON.
pub fn write(problem: &Problem) -> String {
    let file = File {
        format: FORMAT.to_string(),
        blocks: problem.blocks.clone(),
        rhs: problem.rhs.clone(),
        objective: to_matrix(&problem.objective),
        constraints: problem.constraints.iter().map(to_matrix).collect(),
    };
    // Plain numbers, strings and arrays: serialisation cannot fail.
    serde_json::to_string(&file).expect("a problem always serialises")
}

/// Reads `starris-sdp-problem/1` JSON; the data is checked as by [`ProblemBuilder::build`].
/// Syntax errors are [`SdpError::Json`], another format tag [`SdpError::UnknownFormat`]; the
/// default memory limit applies ([`crate::DEFAULT_MEMORY_LIMIT_BYTES`]).
pub fn read(text: &str) -> Result<Problem, SdpError> {
    read_limited(text, crate::DEFAULT_MEMORY_LIMIT_BYTES)
}

/// [`read`] with another limit on the solver's estimated memory, in bytes.
pub fn read_limited(text: &str, memory_limit_bytes: u64) -> Result<Problem, SdpError> {
    let file: File = serde_json::from_str(text).map_err(|e| SdpError::Json {
        line: e.line(),
        column: e.column(),
        reason: JsonReason::of(&e),
    })?;
    if file.format != FORMAT {
        return Err(SdpError::UnknownFormat);
    }
    let mut builder = ProblemBuilder::new(file.blocks);
    builder.memory_limit_bytes(memory_limit_bytes);
    let add =
        |builder: &mut ProblemBuilder, m: Matrix, id: Option<crate::problem::ConstraintId>| {
            for (block, r, c, re, im) in m.entries {
                let v = c64::new(re, im);
                match id {
                    None => builder.objective_entry(block, r, c, v),
                    Some(id) => builder.constraint_entry(id, block, r, c, v),
                };
            }
            for (block, w, v) in m.low_rank {
                let v: Vec<c64> = v.into_iter().map(|[re, im]| c64::new(re, im)).collect();
                match id {
                    None => builder.objective_low_rank(block, w, v),
                    Some(id) => builder.constraint_low_rank(id, block, w, v),
                };
            }
        };
    add(&mut builder, file.objective, None);
    if file.constraints.len() != file.rhs.len() {
        return Err(SdpError::ConstraintOutOfRange {
            index: file.constraints.len(),
            constraints: file.rhs.len(),
        });
    }
    for (rhs, matrix) in file.rhs.into_iter().zip(file.constraints) {
        let id = builder.add_constraint(rhs);
        add(&mut builder, matrix, Some(id));
    }
    builder.build()
}
