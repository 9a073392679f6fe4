//! Algorithm 3 for one slot: P8 in ψ built with starris-conic (exponential cones), iterated,
//! accelerated by a projected extrapolation and finished by a certified active-set crossover.

use starris_channel::{ChannelModel, DecodingOrder, SlotDecision, sic_rates_bps_hz};
use starris_conic::{Affine, Constraint, Domain, Model, Settings};

use crate::error::PowerError;
use crate::kkt::{
    KktCertificate, certify, crossover_candidates, gain_in_rate_bps_hz, gradient_bps_hz_per_w,
    psi_of,
};

/// Settings of the SCA loop.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PowerSettings {
    /// Stop when the exact sum rate improves by less than this, relative (the letter's δ').
    pub relative_tolerance: f64,
    /// Iteration cap (P8 solves per slot).
    pub max_iterations: usize,
    /// Relative gap and feasibility tolerance handed to the conic solver for each P8.
    pub solver_tolerance: f64,
}

impl Default for PowerSettings {
    fn default() -> Self {
        PowerSettings { relative_tolerance: 1e-10, max_iterations: 50, solver_tolerance: 1e-10 }
    }
}

impl PowerSettings {
    /// Checks every field (the error names the first one out of range) and returns the
    /// optimiser that runs with them.
    pub fn validate(self) -> Result<PowerOptimiser, PowerError> {
        self.check()?;
        Ok(PowerOptimiser { settings: self })
    }

    fn check(&self) -> Result<(), PowerError> {
        let positive = |field, value: f64| {
            if value.is_finite() && value > 0.0 && value < 1.0 {
                Ok(())
            } else {
                Err(PowerError::InvalidSetting { field, value, reason: "must lie in (0, 1)" })
            }
        };
        positive("relative_tolerance", self.relative_tolerance)?;
        positive("solver_tolerance", self.solver_tolerance)?;
        if self.max_iterations == 0 {
            return Err(PowerError::InvalidSetting {
                field: "max_iterations",
                value: 0.0,
                reason: "must be at least 1",
            });
        }
        Ok(())
    }
}

/// How a slot's optimisation ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PowerStatus {
    /// The returned powers carry a KKT certificate of P7 (a concave problem in ψ, so they are
    /// globally optimal); see [`SlotPower::certificate`].
    Optimal,
    /// The SCA stopped improving by the relative tolerance, but no KKT certificate was found.
    Converged,
    /// The iteration cap was reached; the powers are the best found.
    IterationLimit,
    /// The conic solver did not solve the last P8 and the gradient safeguard gained nothing
    /// either; the powers are the best found.
    SolverTrouble(starris_conic::Status),
}

impl PowerStatus {
    /// The status as the trace counts it: `optimal`, `converged`, `iteration-limit`,
    /// `solver-trouble`.
    pub fn name(&self) -> &'static str {
        match self {
            PowerStatus::Optimal => "optimal",
            PowerStatus::Converged => "converged",
            PowerStatus::IterationLimit => "iteration-limit",
            PowerStatus::SolverTrouble(_) => "solver-trouble",
        }
    }
}

impl std::fmt::Display for PowerStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Which direction an iteration searched along.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepKind {
    /// d = p(P8) − p, the SCA step of Algorithm 3.
    Sca,
    /// The exact gradient of the sum rate, when the SCA step gained nothing (see
    /// [`PowerOptimiser::optimise_slot`]).
    Gradient,
}

/// One SCA iteration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PowerStep {
    /// Σ_k R̄_k of P8's solution (the surrogate of letter eq. 21, expanded at the iterate);
    /// NaN when the conic solver did not solve this P8.
    pub surrogate_bps_hz: f64,
    /// Σ_k R_k at the iterate after this step (exact SIC rates).
    pub exact_bps_hz: f64,
    /// The direction the kept point lies along.
    pub step: StepKind,
    /// The factor t of the kept point p + t d (for the SCA step, 1 is the plain step; 0: none
    /// kept).
    pub extrapolation: f64,
    /// Whether the step was accepted (it raised the exact sum rate).
    pub accepted: bool,
}

/// The powers of one slot and how they were found.
#[derive(Debug, Clone, PartialEq)]
pub struct SlotPower {
    /// p_k by user index, in watts (or the caller's power unit).
    pub powers_w: Vec<f64>,
    /// The exact sum rate at `powers_w`.
    pub sum_rate_bps_hz: f64,
    /// How it ended.
    pub status: PowerStatus,
    /// The KKT certificate of `powers_w` when the crossover found one.
    pub certificate: Option<KktCertificate>,
    /// One entry per solved P8.
    pub trace: Vec<PowerStep>,
}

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
fn feasible_map(p: &[f64], budget: f64) -> Vec<f64> {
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
fn checked_gains_in_order(input: &SlotInput<'_>) -> Result<Vec<f64>, PowerError> {
    let SlotInput { gains, order, start_w, max_power_w, noise } = *input;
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

/// [`PowerOptimiser::optimise_slot`] with its settings.
fn algorithm_3(input: &SlotInput<'_>, settings: &PowerSettings) -> Result<SlotPower, PowerError> {
    let g = checked_gains_in_order(input)?;
    let SlotInput { gains, order, start_w, max_power_w, noise } = *input;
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
    let mut status = PowerStatus::IterationLimit;
    let mut certificate = None;
    for _ in 0..settings.max_iterations {
        // A certified point is the global optimum of the concave P7, so it is taken as is
        // (its exact rate can differ from the iterate's only by rounding).
        if let Some((p, found)) = certified_crossover(&g, &best_p, max_power_w, noise) {
            (certificate, best_rate, best_p) = (Some(found), exact(&p)?, p);
            status = PowerStatus::Optimal;
            break;
        }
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
                P8::Solved(_) => PowerStatus::Converged,
                P8::Unsolved(solver_status) => PowerStatus::SolverTrouble(solver_status),
            };
            if let Some((p, found)) = certified_crossover(&g, &best_p, max_power_w, noise) {
                (certificate, best_rate, best_p) = (Some(found), exact(&p)?, p);
                status = PowerStatus::Optimal;
            }
            break;
        }
    }
    let mut powers_w = vec![0.0; users];
    for (i, &u) in pi.iter().enumerate() {
        powers_w[u] = best_p[i];
    }
    Ok(SlotPower { powers_w, sum_rate_bps_hz: best_rate, status, certificate, trace })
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

/// One slot's power problem: its gains by user, decoding order, feasible start, budget and noise.
#[derive(Debug, Clone, Copy)]
pub struct SlotInput<'a> {
    /// |g_k|² by user (noise-normalised with `noise` = 1, or in any consistent unit); they must
    /// follow `order` (7h).
    pub gains: &'a [f64],
    /// The slot's decoding order, weakest first.
    pub order: &'a DecodingOrder,
    /// A start by user within the budget and non-increasing along the order (7i).
    pub start_w: &'a [f64],
    /// The budget P_max.
    pub max_power_w: f64,
    /// σ² in the gains' unit.
    pub noise: f64,
}

/// The power block's outcome: one [`SlotPower`] per slot.
#[derive(Debug, Clone, PartialEq)]
pub struct PowerBlock {
    /// By slot.
    pub slots: Vec<SlotPower>,
}

/// Wraps a refusal of slot `slot`.
fn in_slot<E: Into<PowerError>>(slot: usize) -> impl Fn(E) -> PowerError {
    move |error| PowerError::Slot { slot, error: Box::new(error.into()) }
}

/// Runs Algorithm 3; built by [`PowerSettings::validate`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PowerOptimiser {
    settings: PowerSettings,
}

impl PowerOptimiser {
    /// The settings it runs with.
    pub fn settings(&self) -> &PowerSettings {
        &self.settings
    }

    /// Solves P7 for one slot by Algorithm 3 from the feasible `input.start_w`.
    ///
    /// Three additions to the letter, none of which changes the fixed point:
    /// - *Extrapolation.* The plain iteration advances ψ_{k+1} by at most σ²(1/g_k − 1/g_{k+1})
    ///   per step (the surrogate's maximiser along ψ_{k+1}), so close gains need millions of
    ///   steps. Points `map(p + t d)` along the SCA step d, t = 1, 2, 4, …, are tried (`map`
    ///   pools, clips and scales into the feasible set) and the best by the exact sum rate is
    ///   kept.
    /// - *Gradient safeguard.* When the SCA step gains nothing (it can be smaller than the
    ///   solver's accuracy), the same search runs along the exact gradient of the sum rate; the
    ///   trace says which direction each kept point came from ([`StepKind`]).
    /// - *Crossover.* An interior-point P8 stops inside the active order constraints by about
    ///   gap / slope, and near the optimum the slope is tiny for close gains. The iterate's
    ///   nearly equal powers are merged at a few relative thresholds (at most 1e-4) and a
    ///   candidate is kept only with a KKT certificate of P7 ([`KktCertificate`]), which proves
    ///   it globally optimal.
    pub fn optimise_slot(&self, input: &SlotInput<'_>) -> Result<SlotPower, PowerError> {
        algorithm_3(input, &self.settings)
    }

    /// The power block of Algorithm 4: [`PowerOptimiser::optimise_slot`] on every slot of a
    /// trajectory with its decision's coefficients, order and powers as the start (the slots
    /// separate; they run on a pool of `threads` threads). A refused slot is an
    /// [`PowerError::Slot`] naming it.
    pub fn optimise_block(
        &self,
        model: &ChannelModel,
        trajectory_m: &[[f64; 2]],
        decisions: &[SlotDecision],
        threads: usize,
    ) -> Result<PowerBlock, PowerError> {
        use rayon::prelude::*;
        let slots = model.scenario().slots();
        for (field, got, expected) in
            [("decisions", decisions.len(), slots), ("trajectory_m", trajectory_m.len(), slots + 1)]
        {
            if got != expected {
                return Err(PowerError::Length { field, got, expected });
            }
        }
        if threads == 0 {
            return Err(PowerError::Threads { threads, reason: "at least one thread is needed" });
        }
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().map_err(|_| {
            PowerError::Threads { threads, reason: "the thread pool could not be built" }
        })?;
        let slots = pool.install(|| {
            (0..slots)
                .into_par_iter()
                .map(|n| {
                    let decision = &decisions[n];
                    let channel = model.slot(n, trajectory_m[n]).map_err(in_slot(n))?;
                    let gains = channel.gains(&decision.coefficients).map_err(in_slot(n))?;
                    self.optimise_slot(&SlotInput {
                        gains: &gains,
                        order: &decision.order,
                        start_w: &decision.powers_w,
                        max_power_w: model.scenario().max_power_w(),
                        noise: model.noise_power(),
                    })
                    .map_err(in_slot(n))
                })
                .collect::<Result<Vec<_>, _>>()
        })?;
        Ok(PowerBlock { slots })
    }
}
