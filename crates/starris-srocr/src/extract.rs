//! Rank-one extraction: the principal eigenvector of a lifted E = e eᴴ, scaled so that its last
//! entry is 1, and the share of the trace it carries (λ_max / Tr, the SROCR rank measure).

use starris_conic::{Mat, c64};

/// The principal part of a lifted matrix.
#[derive(Debug, Clone, PartialEq)]
pub struct Principal {
    /// √λ_max · x with x the unit principal eigenvector, rotated so that its last entry is real
    /// and positive; for a rank-one E = e eᴴ with e_last = 1 this is e (the leading entries are
    /// u; dividing by the last entry, as MODEL.md §3 says, is the same up to its modulus).
    pub vector: Vec<c64>,
    /// The unit principal eigenvector (the SROCR constraint's e_max).
    pub unit: Vec<c64>,
    /// λ_max / Tr E (1 for rank one).
    pub rank_ratio: f64,
}

/// The principal part of the Hermitian `e_lifted`; `None` if its eigen-decomposition fails or
/// its trace is not positive.
pub fn principal(e_lifted: &Mat<c64>) -> Option<Principal> {
    let n = e_lifted.nrows();
    let starris_sdp::Eigen { values, vectors } =
        starris_sdp::hermitian_eigen(e_lifted.as_ref(), starris_sdp::Par::Seq)?;
    let trace: f64 = (0..n).map(|i| e_lifted[(i, i)].re).sum();
    let largest = *values.last()?;
    if !(trace > 0.0 && largest > 0.0) {
        return None;
    }
    let column: Vec<c64> = (0..n).map(|i| vectors[(i, n - 1)]).collect();
    let last = column[n - 1];
    // Rotate so that the last entry is real positive; divide by it (the normalisation by the
    // last entry) and scale so that the last entry equals 1 when E is exactly rank one.
    let (vector, unit) = if last.norm() > 1e-300 {
        let phase = last.conj() / last.norm();
        let unit: Vec<c64> = column.iter().map(|v| v * phase).collect();
        let scale = largest.sqrt();
        (unit.iter().map(|v| v * scale).collect(), unit)
    } else {
        (column.iter().map(|v| v * largest.sqrt()).collect(), column)
    };
    Some(Principal { vector, unit, rank_ratio: largest / trace })
}

/// u = e_{1…n−1} / e_n from a principal vector, or the leading entries as they are when the last
/// entry vanishes (the direct link then does not fix a phase reference).
pub fn coefficients_from(vector: &[c64]) -> Vec<c64> {
    let n = vector.len();
    let last = vector[n - 1];
    if last.norm() > 1e-12 * vector.iter().map(|v| v.norm()).fold(0.0, f64::max) {
        vector[..n - 1].iter().map(|v| v / last).collect()
    } else {
        vector[..n - 1].to_vec()
    }
}
