//! The smallest eigenvalue of a real symmetric tridiagonal matrix, bounded from below: Laguerre's
//! iteration safeguarded by Sturm counts.

/// The bracket is settled at this fraction of the spectral scale (steps can be decided by tiny
/// eigenvalues).
const RELATIVE_WIDTH: f64 = 1e-12;

/// A lower bound, tight to 1e-12 of the spectral range, on the smallest eigenvalue λ₁ of the real
/// symmetric tridiagonal matrix T with `diagonal` and squared off-diagonal `off_squared`.
///
/// The bracket [lo, hi] starts as the Gershgorin interval; a point joins it as lo when all
/// pivots of the LDLᵀ of T − x I are positive (no eigenvalue below x, the Sturm count), as hi
/// otherwise. Candidates come from Laguerre's iteration on det(T − x I) from lo, which for a
/// polynomial with real roots increases monotonically to λ₁ from below and converges cubically
/// at a simple root; the pivot recurrence gives g = Σ 1/(x − λ_j) and h = Σ 1/(x − λ_j)² on
/// the way. A candidate outside the bracket, or any non-finite value, falls back to bisection,
/// and a step shorter than the tolerance is lengthened to it, so that the stop is a bracket
/// narrower than the tolerance.
#[inline(always)]
pub(crate) fn tridiagonal_min_eigenvalue_bound(
    diagonal: &[f64],
    off_squared: &[f64],
) -> Option<f64> {
    let n = diagonal.len();
    if diagonal.iter().chain(off_squared).any(|v| !v.is_finite()) {
        return None;
    }
    if n == 0 {
        return Some(f64::INFINITY);
    }
    let off = |i: usize| off_squared.get(i).map_or(0.0, |v| v.sqrt());
    let radius = |i: usize| off(i) + if i > 0 { off(i - 1) } else { 0.0 };
    let mut lo = (0..n).map(|i| diagonal[i] - radius(i)).fold(f64::INFINITY, f64::min);
    let mut hi = (0..n).map(|i| diagonal[i] + radius(i)).fold(f64::NEG_INFINITY, f64::max);
    let scale = lo.abs().max(hi.abs()).max(f64::MIN_POSITIVE);
    let pivot_floor = -f64::EPSILON * scale;
    lo -= f64::EPSILON * scale;
    let width = |lo: f64| RELATIVE_WIDTH * scale.max(lo.abs()) + f64::MIN_POSITIVE;
    // The Laguerre candidate from lo, if lo's pivots are all positive.
    let mut from_lo = laguerre_candidate(diagonal, off_squared, lo, pivot_floor);
    // Whether hi was just lowered to a rejected Laguerre point.
    let mut rejected = false;
    for _ in 0..MAX_EVALUATIONS {
        let tolerance = width(lo);
        if hi - lo <= tolerance {
            break;
        }
        // A converged Laguerre step (shorter than the tolerance) tests lo + tolerance, which
        // closes the bracket when λ₁ is that close. A Laguerre point from below lies below λ₁
        // but for rounding, so one that was rejected (or a candidate at or above hi) puts λ₁
        // just below hi: hi − tolerance is tested once, which closes the bracket then; any
        // other case bisects.
        let x = match from_lo {
            Some(candidate) if candidate < hi && !rejected => candidate.max(lo + tolerance),
            Some(_) if !rejected => hi - tolerance,
            _ if rejected => hi - tolerance,
            _ => 0.5 * (lo + hi),
        };
        let x = if x > lo && x < hi { x } else { 0.5 * (lo + hi) };
        if !(x > lo && x < hi) {
            break; // The bracket cannot be split in floating point.
        }
        let tested_below_hi = x == hi - tolerance;
        match laguerre_candidate(diagonal, off_squared, x, pivot_floor) {
            Some(next) => {
                lo = x;
                from_lo = Some(next);
                rejected = false;
            }
            None => {
                hi = x;
                // A rejected Laguerre point is followed by one test just below it; a rejected
                // test just below hi by bisection.
                rejected = !tested_below_hi && from_lo.is_some();
                from_lo = None;
            }
        }
    }
    Some(lo)
}

/// Candidate evaluations at most (Laguerre needs a handful; bisection alone about 45).
const MAX_EVALUATIONS: usize = 200;

/// `None` when T − x I has a non-positive pivot (an eigenvalue at or below x); otherwise
/// Laguerre's next point from x, or NaN where its formula is not finite.
#[inline(always)]
fn laguerre_candidate(
    diagonal: &[f64],
    off_squared: &[f64],
    x: f64,
    pivot_floor: f64,
) -> Option<f64> {
    // Pivots d_i = a_i − x − e_i / d_{i−1} with derivatives in x, d_i' and d_i''.
    let (mut d, mut d1, mut d2) = (1.0f64, 0.0f64, 0.0f64);
    let (mut g, mut h) = (0.0, 0.0);
    for (i, a) in diagonal.iter().enumerate() {
        let e = if i == 0 { 0.0 } else { off_squared[i - 1] };
        let inverse = 1.0 / d;
        let ratio = d1 * inverse;
        let next_d = a - x - e * inverse;
        let next_d1 = -1.0 + e * ratio * inverse;
        let next_d2 = e * inverse * inverse * (d2 - 2.0 * d1 * ratio);
        d = if next_d == 0.0 { pivot_floor } else { next_d };
        if d <= 0.0 {
            return None;
        }
        d1 = next_d1;
        d2 = next_d2;
        // (log det)' = Σ d_i'/d_i = Σ 1/(x − λ_j) and −(log det)'' = Σ ((d_i'/d_i)² − d_i''/d_i).
        let q = d1 / d;
        g += q;
        h += q * q - d2 / d;
    }
    let count = diagonal.len() as f64;
    // g < 0 below λ₁; the root's sign is chosen so that the step is positive and the smaller.
    let root = ((count - 1.0) * (count * h - g * g)).max(0.0).sqrt();
    Some(x + count / (root - g))
}
