//! Algorithm 3 for one slot: P8 in ψ built with starris-conic (exponential cones), iterated,
//! accelerated by a projected extrapolation and finished by a certified active-set crossover.

use starris_channel::{BlockControl, Termination, sic_rates_bps_hz};
use starris_conic::{Affine, Constraint, Domain, Model, Settings};

use crate::error::PowerError;
use crate::kkt::{
    KktCertificate, certify, crossover_candidates, gain_in_rate_bps_hz, gradient_bps_hz_per_w,
    psi_of,
};
use crate::outcome::{PowerStep, SlotPower, SlotPowerInput, StepKind};
use crate::settings::PowerSettings;

/// The closed-form optimum of P7 under the orders (7h) and (7i): p_k = P_max / K
/// (MODEL.md §5: every ψ_k reaches its bound (K − k + 1) P_max / K at once).
pub fn equal_split(users: usize, max_power_w: f64) -> Vec<f64> {
    vec![max_power_w / users as f64; users]
}

/// Σ_i R̄_i: the first-order lower bound of the sum rate in ψ (positions of the decoding order,
/// ψ_{K+1} = 0) expanded at ψ⁰ (letter eq. 21), with `gains` in order, weakest first.
pub fn surrogate_bps_hz(gains: &[f64], psi: &[f64], psi0: &[f64], noise: f64) -> f64 {
    let k = gains.len();
    let next = |v: &[f64], i: usize| if i + 1 < k { v[i + 1] } else { 0.0 };
    (0..k)
        .map(|i| {
            let g = gains[i];
            let at0 = g * next(psi0, i) + noise;
            (g * psi[i] + noise).log2()
                - at0.log2()
                - std::f64::consts::LOG2_E * g / at0 * (next(psi, i) - next(psi0, i))
        })
        .sum()
}

/// A feasible point near `p` (powers in order): pooled where they increase (the pool-adjacent-
/// violators step of isotonic regression), clipped at 0 and scaled into the budget. Used only to
/// propose extrapolated points; every proposal is judged by the exact sum rate.
pub(crate) fn feasible_map(p: &[f64], budget: f64) -> Vec<f64> {
    // Blocks of (sum, count), merged while a later block's mean exceeds an earlier one's.
    let mut blocks: Vec<(f64, usize)> = Vec::with_capacity(p.len());
    for &value in p {
        blocks.push((value, 1));
        while blocks.len() >= 2 {
            let (s2, c2) = blocks[blocks.len() - 1];
            let (s1, c1) = blocks[blocks.len() - 2];
            if s2 / c2 as f64 > s1 / c1 as f64 {
                blocks.pop();
                let last = blocks.len() - 1;
                blocks[last] = (s1 + s2, c1 + c2);
            } else {
                break;
            }
        }
    }
    let mut out: Vec<f64> = blocks
        .iter()
        .flat_map(|&(sum, count)| std::iter::repeat_n((sum / count as f64).max(0.0), count))
        .collect();
    let total: f64 = out.iter().sum();
    if total > budget {
        out.iter_mut().for_each(|v| *v *= budget / total);
    }
    out
}

/// Checks a slot's input and returns the gains in decoding order.
pub(crate) fn checked_gains_in_order(input: &SlotPowerInput<'_>) -> Result<Vec<f64>, PowerError> {
    let SlotPowerInput { gains, order, start_w, max_power_w, noise } = *input;
    let users = order.len();
    check_values("gains", gains, users)?;
    check_values("start_w", start_w, users)?;
    if !(max_power_w.is_finite() && max_power_w > 0.0) {
        return Err(PowerError::Budget { value: max_power_w });
    }
    if !(noise.is_finite() && noise > 0.0) {
        return Err(PowerError::NotFinite { field: "noise", index: 0, value: noise });
    }
    let g: Vec<f64> = order.as_slice().iter().map(|&u| gains[u]).collect();
    for position in 0..users.saturating_sub(1) {
        if g[position] > g[position + 1] {
            return Err(PowerError::GainsAgainstOrder {
                position,
                weaker: g[position],
                stronger: g[position + 1],
            });
        }
    }
    let slack = 1e-12 * max_power_w;
    let p0: Vec<f64> = order.as_slice().iter().map(|&u| start_w[u]).collect();
    if p0.iter().sum::<f64>() > max_power_w + slack {
        return Err(PowerError::InfeasibleStart { reason: "the powers exceed the budget" });
    }
    if p0.windows(2).any(|w| w[0] + slack < w[1]) {
        return Err(PowerError::InfeasibleStart {
            reason: "the powers increase along the decoding order",
        });
    }
    Ok(g)
}

fn check_values(field: &'static str, values: &[f64], expected: usize) -> Result<(), PowerError> {
    if values.len() != expected {
        return Err(PowerError::Length { field, got: values.len(), expected });
    }
    for (index, &value) in values.iter().enumerate() {
        if !(value.is_finite() && value >= 0.0) {
            return Err(PowerError::NotFinite { field, index, value });
        }
    }
    Ok(())
}

/// One P8's outcome: ψ, or the status of a solve that did not succeed.
enum P8 {
    Solved(Vec<f64>),
    Unsolved(starris_conic::Status),
}

/// One P8 (letter eq. 22) expanded at ψ⁰, solved.
fn solve_p8(
    g: &[f64],
    psi0: &[f64],
    max_power_w: f64,
    noise: f64,
    settings: &PowerSettings,
) -> Result<P8, PowerError> {
    let users = g.len();
    let mut model = Model::new();
    let psi = model.vector("psi", users, Domain::Free);
    let t = model.vector("t", users, Domain::Free);
    model.add("budget (8b)", psi[0].at_most(max_power_w))?;
    let at = |j: usize| if j < users { Affine::from(psi[j]) } else { Affine::constant(0.0) };
    for i in 0..users {
        // (8c): ψ_i − ψ_{i+1} ≥ ψ_{i+1} − ψ_{i+2} (ψ_{K+1} = ψ_{K+2} = 0), and ψ_K ≥ 0.
        let order_row = at(i) - at(i + 1) * 2.0 + at(i + 2);
        model.add(&format!("order {i}"), order_row.at_least(0.0))?;
        model.add(&format!("log {i}"), Constraint::below_log(t[i], psi[i] * g[i] + noise))?;
    }
    let mut objective = Affine::constant(0.0);
    for i in 0..users {
        objective = objective + t[i] * std::f64::consts::LOG2_E;
        if i + 1 < users {
            let slope = std::f64::consts::LOG2_E * g[i] / (g[i] * psi0[i + 1] + noise);
            objective = objective - psi[i + 1] * slope;
        }
    }
    model.maximise(objective)?;
    let solution = model.solve(&Settings::with_tolerance(settings.solver_tolerance))?;
    if !solution.status.is_solved() {
        return Ok(P8::Unsolved(solution.status));
    }
    Ok(P8::Solved(psi.iter().map(|&v| solution.value(v)).collect::<Result<_, _>>()?))
}

/// [`crate::PowerOptimiser::optimise_slot`] with its settings, the stop flag checked before each
/// P8.
pub(crate) fn algorithm_3(
    input: &SlotPowerInput<'_>,
    settings: &PowerSettings,
    control: &BlockControl<'_>,
) -> Result<SlotPower, PowerError> {
    let g = checked_gains_in_order(input)?;
    let SlotPowerInput { gains, order, start_w, max_power_w, noise } = *input;
    let pi = order.as_slice();
    let users = pi.len();
    let exact = |p_in_order: &[f64]| -> Result<f64, PowerError> {
        let mut by_user = vec![0.0; users];
        for (i, &u) in pi.iter().enumerate() {
            by_user[u] = p_in_order[i];
        }
        Ok(sic_rates_bps_hz(gains, &by_user, order, noise)?.iter().sum())
    };
    let mut best_p: Vec<f64> = pi.iter().map(|&u| start_w[u]).collect();
    let mut best_rate = exact(&best_p)?;
    let mut trace = Vec::new();
    let mut status = (Termination::IterationLimit, None);
    let mut certificate = None;
    for _ in 0..settings.max_iterations {
        // A certified point is the global optimum of the concave P7, so it is taken as is
        // (its exact rate can differ from the iterate's only by rounding).
        if let Some((p, found)) = certified_crossover(&g, &best_p, max_power_w, noise) {
            (certificate, best_rate, best_p) = (Some(found), exact(&p)?, p);
            status = (Termination::Optimal, None);
            break;
        }
        control.check()?;
        let psi0 = psi_of(&best_p);
        // A P8 the solver could not solve contributes no step; the safeguard below still runs.
        let p8 = solve_p8(&g, &psi0, max_power_w, noise, settings)?;
        let (mut kept, mut kept_gain, mut kept_t, surrogate) = match &p8 {
            P8::Solved(new_psi) => {
                let direction: Vec<f64> = (0..users)
                    .map(|i| new_psi[i] - new_psi.get(i + 1).copied().unwrap_or(0.0) - best_p[i])
                    .collect();
                let (kept, gain, t) =
                    search_along(&g, &best_p, &direction, 1.0, max_power_w, noise);
                (kept, gain, t, surrogate_bps_hz(&g, new_psi, &psi0, noise))
            }
            P8::Unsolved(_) => (None, 0.0, 0.0, f64::NAN),
        };
        let mut step = StepKind::Sca;
        // Safeguard: when P8's step is lost in the solver's accuracy (close gains: the true step
        // is σ²(1/g_k − 1/g_{k+1}), about 2e-6 W at g ≈ 6500, and the slope towards it about
        // 1e-4 bit/s/Hz per W), the exact gradient, computed from gain differences, still
        // points uphill; the same search runs along it, from a step of 1e-6 of the budget.
        if kept_gain <= settings.relative_tolerance * best_rate.abs().max(1.0) {
            let gradient = gradient_bps_hz_per_w(&g, &best_p, noise);
            let largest = gradient.iter().fold(0.0, |m: f64, v| m.max(v.abs()));
            if largest > 0.0 {
                let first = 1e-6 * max_power_w / largest;
                let found = search_along(&g, &best_p, &gradient, first, max_power_w, noise);
                if found.1 > kept_gain {
                    (kept, kept_gain, kept_t) = found;
                    step = StepKind::Gradient;
                }
            }
        }
        let accepted = kept.is_some();
        if let Some(p) = kept {
            best_rate = exact(&p)?;
            best_p = p;
        }
        trace.push(PowerStep {
            surrogate_bps_hz: surrogate,
            exact_bps_hz: best_rate,
            step,
            extrapolation: kept_t,
            accepted,
        });
        if kept_gain <= settings.relative_tolerance * best_rate.abs().max(1.0) {
            status = match p8 {
                P8::Solved(_) => (Termination::Converged, None),
                P8::Unsolved(solver_status) => (Termination::SolverTrouble, Some(solver_status)),
            };
            if let Some((p, found)) = certified_crossover(&g, &best_p, max_power_w, noise) {
                (certificate, best_rate, best_p) = (Some(found), exact(&p)?, p);
                status = (Termination::Optimal, None);
            }
            break;
        }
    }
    let mut powers_w = vec![0.0; users];
    for (i, &u) in pi.iter().enumerate() {
        powers_w[u] = best_p[i];
    }
    let (termination, solver) = status;
    Ok(SlotPower { powers_w, sum_rate_bps_hz: best_rate, termination, solver, certificate, trace })
}

/// The best of map(p + t d), t = first, 2 first, 4 first, … (`map` pools, clips and scales into
/// the feasible set), by the exact gain in its accurate difference form
/// ([`gain_in_rate_bps_hz`]), not as a difference of two nearly equal sum rates. Returns the
/// point (if any gained), its gain and its t.
fn search_along(
    g: &[f64],
    p: &[f64],
    direction: &[f64],
    first: f64,
    budget: f64,
    noise: f64,
) -> (Option<Vec<f64>>, f64, f64) {
    let (mut kept, mut kept_gain, mut kept_t) = (None, 0.0, 0.0);
    let mut t = first;
    while t <= first * 2f64.powi(80) {
        let moved: Vec<f64> = p.iter().zip(direction).map(|(b, d)| b + t * d).collect();
        let candidate = feasible_map(&moved, budget);
        let gain = gain_in_rate_bps_hz(g, &candidate, p, noise);
        if gain <= kept_gain {
            break;
        }
        let saturated = kept.as_ref() == Some(&candidate);
        (kept, kept_gain, kept_t) = (Some(candidate), gain, t);
        if saturated {
            break;
        }
        t *= 2.0;
    }
    (kept, kept_gain, kept_t)
}

/// The first crossover candidate of `p` that carries a KKT certificate.
fn certified_crossover(
    g: &[f64],
    p: &[f64],
    budget: f64,
    noise: f64,
) -> Option<(Vec<f64>, KktCertificate)> {
    crossover_candidates(p, budget)
        .into_iter()
        .find_map(|candidate| certify(g, &candidate, budget, noise).map(|c| (candidate, c)))
}
