//! Optimality certificates for P7 in one slot: the gradient of the exact sum rate, accurate rate
//! differences, and the KKT test at a candidate with exactly merged powers.
//!
//! In ψ_i = Σ_{j ≥ i} p_j the exact sum rate is
//! f = log2(σ² + g_1ψ_1) + Σ_{i≥2} [log2(σ² + g_iψ_i) − log2(σ² + g_{i−1}ψ_i)] − log2 σ²,
//! each term concave (its derivative σ²(g_i − g_{i−1}) / ((σ² + g_iψ)(σ² + g_{i−1}ψ)) falls in
//! ψ), so P7 (budget Σp ≤ P, p_1 ≥ … ≥ p_K ≥ 0 in decoding order) is a concave maximisation over
//! a polyhedron and the KKT conditions are sufficient for global optimality.

/// ψ_i = Σ_{j ≥ i} p_j for powers in decoding order.
pub(crate) fn psi_of(p: &[f64]) -> Vec<f64> {
    let mut psi = vec![0.0; p.len()];
    for i in (0..p.len()).rev() {
        psi[i] = p[i] + psi.get(i + 1).copied().unwrap_or(0.0);
    }
    psi
}

/// The KKT test of a candidate allocation of P7, in units of the largest partial derivative.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KktCertificate {
    /// Largest |multiplier| a constraint that is not active would need (0 at a KKT point).
    pub stationarity_residual: f64,
    /// The smallest multiplier of an active constraint (must be ≥ 0).
    pub smallest_multiplier: f64,
    /// The budget's multiplier λ₀ in bit/s/Hz per W (the marginal value of power).
    pub budget_multiplier: f64,
}

/// Relative stationarity residual accepted by [`certify`].
const STATIONARITY_TOLERANCE: f64 = 1e-9;
/// Relative sign tolerance on the multipliers accepted by [`certify`].
const SIGN_TOLERANCE: f64 = 1e-12;
/// The merge thresholds (relative) the crossover tries, smallest first.
const MERGE_THRESHOLDS: [f64; 6] = [0.0, 1e-12, 1e-9, 1e-7, 1e-6, 1e-4];

/// ∂f/∂p_i in bit/s/Hz per W, powers and gains in decoding order.
pub(crate) fn gradient_bps_hz_per_w(g: &[f64], p: &[f64], noise: f64) -> Vec<f64> {
    let psi = psi_of(p);
    let mut running = 0.0;
    (0..g.len())
        .map(|i| {
            let along_psi = if i == 0 {
                g[0] / (noise + g[0] * psi[0])
            } else {
                noise * (g[i] - g[i - 1]) / ((noise + g[i] * psi[i]) * (noise + g[i - 1] * psi[i]))
            };
            running += std::f64::consts::LOG2_E * along_psi;
            running
        })
        .collect()
}

/// f(p_new) − f(p_old) computed term by term in a form that keeps its relative accuracy when
/// the two sum rates agree to many digits (powers and gains in decoding order).
pub(crate) fn gain_in_rate_bps_hz(g: &[f64], p_new: &[f64], p_old: &[f64], noise: f64) -> f64 {
    let (psi_new, psi_old) = (psi_of(p_new), psi_of(p_old));
    let mut total = 0.0;
    for i in 0..g.len() {
        let (psi, delta) = (psi_old[i], psi_new[i] - psi_old[i]);
        let x_minus_y_over_1_plus_y = if i == 0 {
            g[0] * delta / (noise + g[0] * psi)
        } else {
            // log1p(x) − log1p(y) = log1p((x − y)/(1 + y)), x = g_iΔ/(σ² + g_iψ),
            // y = g_{i−1}Δ/(σ² + g_{i−1}ψ), x − y from the gain difference.
            let (a, b) = (noise + g[i] * psi, noise + g[i - 1] * psi);
            let x_minus_y = delta * noise * (g[i] - g[i - 1]) / (a * b);
            let y = g[i - 1] * delta / b;
            x_minus_y / (1.0 + y)
        };
        total += x_minus_y_over_1_plus_y.ln_1p() * std::f64::consts::LOG2_E;
    }
    total
}

/// Candidates near `p` (in decoding order) with nearly equal neighbours merged to their mean, a
/// nearly empty tail set to 0 and a nearly used budget used exactly, one per threshold.
pub(crate) fn crossover_candidates(p: &[f64], budget: f64) -> Vec<Vec<f64>> {
    let largest = p.iter().copied().fold(0.0, f64::max);
    let mut out: Vec<Vec<f64>> = Vec::new();
    for threshold in MERGE_THRESHOLDS {
        let mut merged = Vec::with_capacity(p.len());
        let mut start = 0;
        for i in 0..p.len() {
            let ends = i + 1 == p.len() || p[i] - p[i + 1] > threshold * p[i];
            if ends {
                let mean = p[start..=i].iter().sum::<f64>() / (i + 1 - start) as f64;
                let mean = if mean <= threshold * largest { 0.0 } else { mean };
                merged.extend(std::iter::repeat_n(mean, i + 1 - start));
                start = i + 1;
            }
        }
        let total: f64 = merged.iter().sum();
        if total > 0.0 && (budget - total).abs() <= threshold.max(1e-15) * budget {
            merged.iter_mut().for_each(|v| *v *= budget / total);
        }
        if !out.contains(&merged) {
            out.push(merged);
        }
    }
    out
}

/// The KKT test of P7 at `p` (decoding order): `Some` when a constraint set read off `p` exactly
/// (equal neighbours, a zero tail, the budget used to 1e-12) has multipliers that make the
/// gradient stationary to [`STATIONARITY_TOLERANCE`] and are non-negative.
///
/// With multipliers λ₀ (budget), μ_i (p_{i+1} ≤ p_i) and ν (p_K ≥ 0), stationarity reads
/// ∂_i f = λ₀ + μ_{i−1} − μ_i (μ₀ = 0, μ_K = ν), hence μ_i = iλ₀ − Σ_{j≤i} ∂_j f.
pub(crate) fn certify(g: &[f64], p: &[f64], budget: f64, noise: f64) -> Option<KktCertificate> {
    let k = p.len();
    let feasible = p.iter().all(|&v| v >= 0.0)
        && p.windows(2).all(|w| w[0] >= w[1])
        && p.iter().sum::<f64>() <= budget * (1.0 + 1e-12);
    if !feasible {
        return None;
    }
    let partials = gradient_bps_hz_per_w(g, p, noise);
    let scale = partials.iter().fold(0.0, |m: f64, v| m.max(v.abs()));
    if scale == 0.0 {
        return None;
    }
    let prefix: Vec<f64> = partials
        .iter()
        .scan(0.0, |s, v| {
            *s += v;
            Some(*s)
        })
        .collect();
    let budget_active = budget - p.iter().sum::<f64>() <= 1e-12 * budget;
    let zero_active = p[k - 1] == 0.0;
    // The first boundary between unequal neighbours, where μ must vanish.
    let first_boundary = (0..k - 1).find(|&i| p[i] != p[i + 1]);
    let lambda = if !budget_active {
        0.0
    } else if !zero_active {
        prefix[k - 1] / k as f64
    } else if let Some(b) = first_boundary {
        prefix[b] / (b + 1) as f64
    } else {
        return None; // everything zero with the budget used: impossible for a positive budget
    };
    let mut residual: f64 = 0.0;
    let mut smallest = if budget_active { lambda } else { f64::INFINITY };
    for i in 0..k {
        // μ_{i+1} in the 1-based notation above (for i = k − 1 it is ν).
        let multiplier = (i + 1) as f64 * lambda - prefix[i];
        let active = if i + 1 < k { p[i] == p[i + 1] } else { zero_active };
        if active {
            smallest = smallest.min(multiplier);
        } else {
            residual = residual.max(multiplier.abs());
        }
    }
    let certificate = KktCertificate {
        stationarity_residual: residual / scale,
        smallest_multiplier: smallest / scale,
        budget_multiplier: lambda,
    };
    (certificate.stationarity_residual <= STATIONARITY_TOLERANCE
        && certificate.smallest_multiplier >= -SIGN_TOLERANCE)
        .then_some(certificate)
}

#[cfg(test)]
mod tests {
    use super::*;

    const G: [f64; 3] = [0.5, 40.0, 41.0];

    fn rate(p: &[f64]) -> f64 {
        let psi = psi_of(p);
        let mut f = (1.0 + G[0] * psi[0]).log2();
        for i in 1..3 {
            f += (1.0 + G[i] * psi[i]).log2() - (1.0 + G[i - 1] * psi[i]).log2();
        }
        f
    }

    #[test]
    fn gradient_matches_central_differences() {
        let p = [0.5, 0.3, 0.2];
        let partials = gradient_bps_hz_per_w(&G, &p, 1.0);
        for i in 0..3 {
            let (mut up, mut down) = (p, p);
            up[i] += 1e-6;
            down[i] -= 1e-6;
            let numeric = (rate(&up) - rate(&down)) / 2e-6;
            assert!((numeric - partials[i]).abs() <= 1e-7 * partials[i].abs().max(1.0));
        }
    }

    #[test]
    fn accurate_gain_agrees_with_the_plain_difference() {
        let (a, b) = ([0.5, 0.3, 0.2], [0.4, 0.35, 0.1]);
        let gain = gain_in_rate_bps_hz(&G, &a, &b, 1.0);
        assert!((gain - (rate(&a) - rate(&b))).abs() <= 1e-13);
    }

    #[test]
    fn certificate_holds_only_at_the_equal_split() {
        let third = 1.0 / 3.0;
        let found = certify(&G, &[third, third, third], 1.0, 1.0).expect("the optimum");
        assert!(found.budget_multiplier > 0.0 && found.smallest_multiplier >= 0.0);
        assert!(certify(&G, &[0.5, 0.3, 0.2], 1.0, 1.0).is_none());
        // Equal but not using the budget: the budget multiplier would have to be 0.
        assert!(certify(&G, &[0.3, 0.3, 0.3], 1.0, 1.0).is_none());
        // Infeasible (increasing powers) is never certified.
        assert!(certify(&G, &[0.2, 0.3, 0.5], 1.0, 1.0).is_none());
    }
}
