//! Reading and writing the SDPA sparse format (`.dat-s`), the format of SDPLIB.
//!
//! SDPA's pair is (P) minimise cᵀx s.t. Σ_i F_i x_i − F_0 = X ⪰ 0 and (D) maximise ⟨F_0, Y⟩
//! s.t. ⟨F_i, Y⟩ = c_i, Y ⪰ 0. Read into this crate's form, SDPA's (D) is our primal with
//! C = −F_0, A_i = F_i, b = c (our X is SDPA's Y), and SDPA's (P) is our dual with y = −x (our
//! Z is SDPA's X). Hence SDPA's objectives are cᵀx = −bᵀy and ⟨F_0, Y⟩ = −⟨C, X⟩
//! ([`sdpa_objectives`]), SDPA's "primal infeasible" is our [`Status::DualInfeasible`] and its
//! "dual infeasible" our [`Status::PrimalInfeasible`].
//!
//! [`Status::DualInfeasible`]: crate::Status::DualInfeasible
//! [`Status::PrimalInfeasible`]: crate::Status::PrimalInfeasible

use std::collections::HashMap;
use std::fmt::Write;

use faer::c64;

use crate::error::{Location, SdpError, SdpaReason};
use crate::problem::{Block, BlockData, BlockKind, Problem, ProblemBuilder};
use crate::solution::Solution;

/// A solution's objectives in SDPA's convention.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SdpaObjectives {
    /// cᵀx, SDPA's primal objective (its (P) is this crate's dual).
    pub primal: f64,
    /// ⟨F_0, Y⟩, SDPA's dual objective.
    pub dual: f64,
}

/// SDPA's objectives of a solution of a problem read with [`read`].
pub fn sdpa_objectives(solution: &Solution) -> SdpaObjectives {
    SdpaObjectives { primal: -solution.dual_objective, dual: -solution.primal_objective }
}

fn fail(line: usize, reason: SdpaReason) -> SdpError {
    SdpError::Sdpa { line, reason }
}

fn tokens(line: &str) -> impl Iterator<Item = &str> {
    line.split(|c: char| c.is_whitespace() || matches!(c, ',' | '{' | '}' | '(' | ')'))
        .filter(|t| !t.is_empty())
}

fn number(token: &str, line: usize) -> Result<f64, SdpError> {
    let value: f64 =
        token.replace(['D', 'd'], "e").parse().map_err(|_| fail(line, SdpaReason::NotANumber))?;
    if value.is_finite() { Ok(value) } else { Err(fail(line, SdpaReason::NotFinite)) }
}

fn integer(token: &str, line: usize) -> Result<i64, SdpError> {
    let value = number(token, line)?;
    if value.fract() == 0.0 && value.abs() < 1e15 {
        Ok(value as i64)
    } else {
        Err(fail(line, SdpaReason::NotANumber))
    }
}

/// Reads an SDPA sparse file into this crate's form (see the module docs for the signs), with
/// the default memory limit ([`crate::DEFAULT_MEMORY_LIMIT_BYTES`]).
///
/// Counts and sizes are checked against the data actually present: each section must end
/// with its line, nothing is allocated for a declared count before its data is read, and a
/// problem the solver could not hold is refused ([`SdpError::TooLarge`]).
pub fn read(text: &str) -> Result<Problem, SdpError> {
    read_limited(text, crate::DEFAULT_MEMORY_LIMIT_BYTES)
}

/// [`read`] with another limit on the solver's estimated memory, in bytes.
pub fn read_limited(text: &str, memory_limit_bytes: u64) -> Result<Problem, SdpError> {
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l)).peekable();
    // Leading comment lines start with `"` or `*`.
    while let Some((_, l)) = lines.peek() {
        let t = l.trim_start();
        if t.is_empty() || t.starts_with('"') || t.starts_with('*') {
            lines.next();
        } else {
            break;
        }
    }
    // m and nblocks: the first token of their lines (SDPA allows trailing text such as "=mdim").
    let mut header = |section: &'static str| -> Result<(usize, i64), SdpError> {
        for (number_of_line, l) in lines.by_ref() {
            if let Some(token) = tokens(l).next() {
                return Ok((number_of_line, integer(token, number_of_line)?));
            }
        }
        Err(fail(text.lines().count(), SdpaReason::Truncated(section)))
    };
    let (m_line, m) = header("m")?;
    if m < 0 {
        return Err(fail(m_line, SdpaReason::BadCount));
    }
    let (nb_line, nblocks) = header("nblocks")?;
    if nblocks <= 0 {
        return Err(fail(nb_line, SdpaReason::BadCount));
    }
    let (m, nblocks) = (m as usize, nblocks as usize);

    // Block sizes, then the m entries of c, each section on its own line (as SDPA writes
    // them and every SDPLIB file has them). A line holding another number of values means the
    // header's count disagrees with the data; read on, it would silently turn the next lines
    // into data of the wrong section.
    let mut section = |count: usize, name: &'static str| -> Result<Vec<(usize, &str)>, SdpError> {
        let Some((n, l)) = lines.next() else {
            return Err(fail(text.lines().count(), SdpaReason::Truncated(name)));
        };
        let taken: Vec<(usize, &str)> = tokens(l).map(|t| (n, t)).collect();
        if taken.len() != count {
            let found = taken.len();
            return Err(fail(
                n,
                SdpaReason::SectionLength { section: name, expected: count, found },
            ));
        }
        Ok(taken)
    };
    let mut blocks = Vec::new();
    for (n, token) in section(nblocks, "block structure")? {
        let size = integer(token, n)?;
        blocks.push(match size {
            0 => return Err(fail(n, SdpaReason::ZeroBlockSize)),
            s if s > 0 => Block::symmetric(s as usize),
            s => Block::diagonal(s.unsigned_abs() as usize),
        });
    }
    let c =
        section(m, "c")?.into_iter().map(|(n, t)| number(t, n)).collect::<Result<Vec<_>, _>>()?;

    let mut builder = ProblemBuilder::new(blocks.clone());
    builder.memory_limit_bytes(memory_limit_bytes);
    let ids: Vec<_> = c.iter().map(|&ci| builder.add_constraint(ci)).collect();
    let mut seen: HashMap<(usize, usize, usize, usize), f64> = HashMap::new();
    for (n, l) in lines {
        let fields: Vec<&str> = tokens(l).collect();
        if fields.is_empty() || l.trim_start().starts_with('"') || l.trim_start().starts_with('*') {
            continue;
        }
        let Entry { matrix, block, r, c, value } = entry(&fields, n, m, &blocks)?;
        if let Some(previous) = seen.insert((matrix, block, r, c), value) {
            if previous != value {
                return Err(fail(n, SdpaReason::Duplicate));
            }
            continue;
        }
        let v = c64::new(value, 0.0);
        if matrix == 0 {
            builder.objective_entry(block, r, c, -v);
        } else {
            builder.constraint_entry(ids[matrix - 1], block, r, c, v);
        }
    }
    // The checks above carry line numbers; the builder's own (none expected to fire after
    // them) keep their typed reason.
    builder.build()
}

/// One entry line: matrix (0 for C), block, upper-triangle position (0-based) and value.
struct Entry {
    matrix: usize,
    block: usize,
    r: usize,
    c: usize,
    value: f64,
}

/// Reads the five `fields` of entry line `n` against m constraints and the `blocks`.
fn entry(fields: &[&str], n: usize, m: usize, blocks: &[Block]) -> Result<Entry, SdpError> {
    if fields.len() != 5 {
        return Err(fail(n, SdpaReason::EntryFields(fields.len())));
    }
    let matrix = integer(fields[0], n)?;
    let block = integer(fields[1], n)?;
    let (row, col) = (integer(fields[2], n)?, integer(fields[3], n)?);
    let value = number(fields[4], n)?;
    if matrix < 0 || matrix as usize > m {
        return Err(fail(n, SdpaReason::MatrixOutOfRange));
    }
    if block < 1 || block as usize > blocks.len() {
        return Err(fail(n, SdpaReason::BlockOutOfRange));
    }
    let spec = blocks[block as usize - 1];
    if row < 1 || col < 1 || row as usize > spec.size || col as usize > spec.size {
        return Err(fail(n, SdpaReason::IndexOutOfRange));
    }
    if spec.kind == BlockKind::Diagonal && row != col {
        return Err(fail(n, SdpaReason::OffDiagonalInDiagonalBlock));
    }
    Ok(Entry {
        matrix: matrix as usize,
        block: block as usize - 1,
        r: row.min(col) as usize - 1,
        c: row.max(col) as usize - 1,
        value,
    })
}

/// Dense upper-triangle entries of one block's data, low-rank terms expanded.
fn upper_entries(
    data: &BlockData,
    size: usize,
    location: Location,
) -> Result<Vec<(usize, usize, f64)>, SdpError> {
    let mut values: HashMap<(usize, usize), c64> = HashMap::new();
    for &(r, c, v) in &data.entries {
        *values.entry((r, c)).or_default() += v;
    }
    for (w, v) in &data.low_rank {
        for j in 0..size {
            for i in 0..=j {
                let term = v[i] * v[j].conj() * *w;
                if term != c64::new(0.0, 0.0) {
                    *values.entry((i, j)).or_default() += term;
                }
            }
        }
    }
    let mut entries: Vec<(usize, usize, f64)> = Vec::with_capacity(values.len());
    for ((r, c), v) in values {
        if v.im != 0.0 {
            return Err(SdpError::NotRealForSdpa { location });
        }
        if v.re != 0.0 {
            entries.push((r, c, v.re));
        }
    }
    entries.sort_by_key(|&(r, c, _)| (r, c));
    Ok(entries)
}

/// Writes a real problem in SDPA sparse format (F_0 = −C, F_i = A_i, c = b). Complex data is
/// refused; Hermitian blocks with real data are written as symmetric blocks.
pub fn write(problem: &Problem) -> Result<String, SdpError> {
    let mut out = String::new();
    let _ = writeln!(out, "\"written by starris-sdp");
    let _ = writeln!(out, "{}", problem.constraints());
    let _ = writeln!(out, "{}", problem.blocks.len());
    let sizes: Vec<String> = problem
        .blocks
        .iter()
        .map(|b| {
            if b.kind == BlockKind::Diagonal { format!("-{}", b.size) } else { b.size.to_string() }
        })
        .collect();
    let _ = writeln!(out, "{}", sizes.join(" "));
    let c: Vec<String> = problem.rhs.iter().map(|v| format!("{v:e}")).collect();
    let _ = writeln!(out, "{}", c.join(" "));
    let matrices = std::iter::once((0, Location::Objective, &problem.objective, -1.0)).chain(
        problem
            .constraints
            .iter()
            .enumerate()
            .map(|(i, a)| (i + 1, Location::Constraint(i), a, 1.0)),
    );
    for (index, location, matrix, sign) in matrices {
        for (block, data) in matrix {
            for (r, c, v) in upper_entries(data, problem.blocks[*block].size, location)? {
                let _ = writeln!(out, "{index} {} {} {} {:e}", block + 1, r + 1, c + 1, sign * v);
            }
        }
    }
    Ok(out)
}
