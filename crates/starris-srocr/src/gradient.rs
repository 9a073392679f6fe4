//! The `gradient` beamformer (MODEL.md §3): L-BFGS ascent on one slot's NOMA sum rate in the
//! start's decoding order, over an unconstrained parametrisation of the feasible coefficients,
//! from `aligned` and from the slot's start; mode selection rounds the energy-splitting ascent,
//! moves single elements and re-ascends the phases. O(K·M) per iteration.

use std::collections::VecDeque;

use starris_channel::{Complex64, PerSide, Side, SlotCoefficients, SurfaceKind, Termination};

use crate::aligned::{self, FLIP_PASSES, flip_search};
use crate::error::SrocrError;
use crate::outcome::{AscentStart, AscentStep, SlotBeamformingInput};
use crate::slot::{Run, best_rounding, exact};

/// Curvature pairs L-BFGS keeps.
const MEMORY: usize = 7;
/// Armijo's sufficient-increase constant.
const ARMIJO: f64 = 1e-4;
/// Halvings of the step before the line search gives up (the ascent has converged).
const HALVINGS: usize = 50;
/// The first step (no curvature yet) moves no variable by more than this (radians).
const FIRST_STEP_RAD: f64 = 0.1;

/// When an ascent stops (the `gradient_*` fields of the settings).
#[derive(Debug, Clone, Copy)]
pub(crate) struct AscentLimits {
    /// Stop when an iteration gains less than this fraction of the objective.
    pub(crate) relative_tolerance: f64,
    /// Cap on iterations per start.
    pub(crate) max_iterations: usize,
}

/// `gradient` on one slot for its surface kind (not `NoSurface`).
pub(crate) fn run(
    input: &SlotBeamformingInput<'_>,
    before: f64,
    settings: AscentLimits,
) -> Result<Run, SrocrError> {
    let mut ascent = Vec::new();
    let mut converged = true;
    let mut best = aligned::Candidate { coefficients: input.start.clone(), rate: before };
    let mut consider = |candidate: aligned::Candidate| {
        if candidate.rate > best.rate {
            best = candidate;
        }
    };
    let lengths = PerSide::from_fn(|side| input.start.side(side).len());
    match input.kind {
        SurfaceKind::EnergySplitting | SurfaceKind::NoSurface => {
            for (start, from) in [
                (
                    AscentStart::Aligned,
                    aligned::best(input, SurfaceKind::EnergySplitting)?.coefficients,
                ),
                (AscentStart::SlotStart, input.start.clone()),
            ] {
                let found =
                    ascend(input, &Parametrisation::Split, &from, start, settings, &mut ascent)?;
                converged &= found.converged;
                consider(found.candidate);
            }
        }
        SurfaceKind::ConventionalPair => {
            let every =
                Parametrisation::Unit { active: PerSide::from_fn(|p| vec![true; lengths[p]]) };
            for (start, from) in [
                (
                    AscentStart::Aligned,
                    aligned::best(input, SurfaceKind::ConventionalPair)?.coefficients,
                ),
                (AscentStart::SlotStart, input.start.clone()),
            ] {
                let found = ascend(input, &every, &from, start, settings, &mut ascent)?;
                converged &= found.converged;
                consider(found.candidate);
            }
        }
        SurfaceKind::ModeSelection => {
            consider(aligned::best(input, SurfaceKind::ModeSelection)?);
            let mut split: Option<aligned::Candidate> = None;
            for (start, from) in [
                (
                    AscentStart::Aligned,
                    aligned::best(input, SurfaceKind::EnergySplitting)?.coefficients,
                ),
                (AscentStart::SlotStart, input.start.clone()),
            ] {
                let found =
                    ascend(input, &Parametrisation::Split, &from, start, settings, &mut ascent)?;
                converged &= found.converged;
                if split.as_ref().is_none_or(|s| found.candidate.rate > s.rate) {
                    split = Some(found.candidate);
                }
            }
            let split = split.map_or_else(|| input.start.clone(), |s| s.coefficients);
            let mut to_reflection = best_rounding(input, &split)?.to_reflection;
            let theta = PerSide::from_fn(|side| split.side(side).iter().map(|u| u.arg()).collect());
            flip_search(input, &theta, &mut to_reflection, FLIP_PASSES)?;
            let rounded = aligned::assignment(&theta, &to_reflection);
            let transmit = to_reflection.iter().map(|&r| !r).collect();
            let modes = Parametrisation::Unit {
                active: PerSide { reflection: to_reflection, transmission: transmit },
            };
            let found =
                ascend(input, &modes, &rounded, AscentStart::Rounded, settings, &mut ascent)?;
            converged &= found.converged;
            consider(found.candidate);
        }
    }
    let status = if converged { Termination::Converged } else { Termination::IterationLimit };
    Ok(Run::without_sdp(best.coefficients, best.rate > before, status, ascent))
}

/// The ascent of `srocr`'s `rank_one_polish` from a rank-one point of Algorithm 1 over the
/// same feasible set; never below `from` by the exact sum rate.
pub(crate) fn polish(
    input: &SlotBeamformingInput<'_>,
    parametrisation: &Parametrisation,
    from: &SlotCoefficients,
    settings: AscentLimits,
    trace: &mut Vec<AscentStep>,
) -> Result<aligned::Candidate, SrocrError> {
    let found = ascend(input, parametrisation, from, AscentStart::RankOnePoint, settings, trace)?;
    Ok(found.candidate)
}

/// How the coefficients follow from the ascent's variables x; every x is feasible.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Parametrisation {
    /// Energy splitting: x = (φ, θ^r, θ^t) with u^r_m = cos φ_m e^{jθ^r_m} and
    /// u^t_m = sin φ_m e^{jθ^t_m}, so β^r + β^t = 1 for any φ (a negative cosine is a phase of π).
    Split,
    /// Unit modulus on each side's active elements, 0 elsewhere: x = the active phases, the
    /// reflection side's first.
    Unit {
        /// Per side and element: whether it has a variable.
        active: PerSide<Vec<bool>>,
    },
}

impl Parametrisation {
    /// The variables of `coefficients` (which must be feasible for this parametrisation).
    pub(crate) fn variables(&self, coefficients: &SlotCoefficients) -> Vec<f64> {
        match self {
            Parametrisation::Split => {
                let (r, t) = (&coefficients.reflection, &coefficients.transmission);
                let phi = r.iter().zip(t).map(|(r, t)| t.norm().atan2(r.norm()));
                let theta = r.iter().chain(t).map(|u| u.arg());
                phi.chain(theta).collect()
            }
            Parametrisation::Unit { active } => Side::BOTH
                .into_iter()
                .flat_map(|p| {
                    coefficients
                        .side(p)
                        .iter()
                        .zip(&active[p])
                        .filter(|(_, on)| **on)
                        .map(|(u, _)| u.arg())
                })
                .collect(),
        }
    }

    /// The coefficients at `x`, for a slot whose sides have `lengths` elements.
    pub(crate) fn coefficients(&self, x: &[f64], lengths: PerSide<usize>) -> SlotCoefficients {
        match self {
            Parametrisation::Split => {
                let m = lengths.reflection;
                let (phi, theta) = x.split_at(m);
                let (theta_r, theta_t) = theta.split_at(m);
                SlotCoefficients {
                    reflection: phi
                        .iter()
                        .zip(theta_r)
                        .map(|(f, t)| Complex64::from_polar(f.cos(), *t))
                        .collect(),
                    transmission: phi
                        .iter()
                        .zip(theta_t)
                        .map(|(f, t)| Complex64::from_polar(f.sin(), *t))
                        .collect(),
                }
            }
            Parametrisation::Unit { active } => {
                let mut next = x.iter();
                let mut side = |p: Side| -> Vec<Complex64> {
                    active[p]
                        .iter()
                        .map(|&on| match on.then(|| next.next()).flatten() {
                            Some(&t) => Complex64::from_polar(1.0, t),
                            None => Complex64::new(0.0, 0.0),
                        })
                        .collect()
                };
                let reflection = side(Side::Reflection);
                SlotCoefficients { reflection, transmission: side(Side::Transmission) }
            }
        }
    }
}

/// One slot's sum rate in a fixed decoding order as a function of the variables:
/// Σ_k log2(P_k S_k + σ²) − log2(I_k S_k + σ²), with S_k = |g_k|², I_k the power decoded after k
/// and P_k = p_k + I_k (MODEL.md §2); under another objective, its smooth form
/// ([`starris_channel::SlotObjective::smooth`]) of the same rates.
pub(crate) struct SlotRate<'a> {
    input: &'a SlotBeamformingInput<'a>,
    parametrisation: &'a Parametrisation,
    lengths: PerSide<usize>,
    after_w: Vec<f64>,
}

impl<'a> SlotRate<'a> {
    pub(crate) fn new(
        input: &'a SlotBeamformingInput<'a>,
        parametrisation: &'a Parametrisation,
    ) -> SlotRate<'a> {
        let mut after_w = vec![0.0; input.powers_w.len()];
        let mut after = 0.0;
        for &k in input.order.as_slice().iter().rev() {
            after_w[k] = after;
            after += input.powers_w[k];
        }
        let lengths = PerSide::from_fn(|side| input.start.side(side).len());
        SlotRate { input, parametrisation, lengths, after_w }
    }

    /// The objective at `x`; with `gradient`, also its gradient there (written into it).
    pub(crate) fn evaluate(&self, x: &[f64], gradient: Option<&mut [f64]>) -> f64 {
        let u = self.parametrisation.coefficients(x, self.lengths);
        let channel = self.input.channel;
        let noise = self.input.noise;
        let mut value = 0.0;
        let users = channel.direct.len();
        let mut rates = Vec::with_capacity(users);
        let mut weights = Vec::with_capacity(users);
        let mut combined = Vec::with_capacity(users);
        for k in 0..users {
            let side = u.side(channel.sides[k]);
            let g = channel.direct[k]
                + channel.cascade[k].iter().zip(side).map(|(c, u)| c * u).sum::<Complex64>();
            let s = g.norm_sqr();
            let (interference, total) = (self.after_w[k], self.after_w[k] + self.input.powers_w[k]);
            let rate = ((total * s + noise) / (interference * s + noise)).log2();
            value += rate;
            rates.push(rate);
            // dR_k/dS_k, in bit/s/Hz per unit gain.
            weights.push(
                (total / (total * s + noise) - interference / (interference * s + noise))
                    / std::f64::consts::LN_2,
            );
            combined.push(g);
        }
        // Another objective: its smooth form in the rates, chained through dR_k/dS_k.
        if let Some(objective) = self.input.objective {
            let mut slopes = vec![0.0; users];
            value = objective.smooth(&rates, &mut slopes);
            weights.iter_mut().zip(&slopes).for_each(|(w, s)| *w *= s);
        }
        let Some(gradient) = gradient else { return value };
        gradient.fill(0.0);
        let m_split = self.lengths.reflection;
        let mut offsets = PerSide::both(0);
        if let Parametrisation::Unit { active } = self.parametrisation {
            offsets.transmission = active.reflection.iter().filter(|on| **on).count();
        }
        for k in 0..channel.direct.len() {
            let p = channel.sides[k];
            let side = u.side(p);
            // dS_k/dv = 2 Re(conj(g_k) c_km du_m/dv).
            let scale = 2.0 * weights[k];
            match self.parametrisation {
                Parametrisation::Split => {
                    let theta_offset = if p == Side::Reflection { m_split } else { 2 * m_split };
                    for (m, (c, u_m)) in channel.cascade[k].iter().zip(side).enumerate() {
                        let t = combined[k].conj() * c;
                        gradient[theta_offset + m] -= scale * (t * u_m).im;
                        let phi = x[m];
                        let du = if p == Side::Reflection {
                            Complex64::from_polar(-phi.sin(), x[m_split + m])
                        } else {
                            Complex64::from_polar(phi.cos(), x[2 * m_split + m])
                        };
                        gradient[m] += scale * (t * du).re;
                    }
                }
                Parametrisation::Unit { active } => {
                    let mut i = offsets[p];
                    for ((c, u_m), &on) in channel.cascade[k].iter().zip(side).zip(&active[p]) {
                        if on {
                            gradient[i] -= scale * (combined[k].conj() * c * u_m).im;
                            i += 1;
                        }
                    }
                }
            }
        }
        value
    }
}

/// An ascent's end: the best iterate by exact sum rate, and whether the ascent converged.
struct Ascended {
    candidate: aligned::Candidate,
    converged: bool,
}

/// L-BFGS with Armijo backtracking on [`SlotRate`] from `from`; stops when an iteration gains
/// less than the relative tolerance, when no step increases the objective, or at the
/// cap. Each iteration is recorded in `trace`.
fn ascend(
    input: &SlotBeamformingInput<'_>,
    parametrisation: &Parametrisation,
    from: &SlotCoefficients,
    start: AscentStart,
    settings: AscentLimits,
    trace: &mut Vec<AscentStep>,
) -> Result<Ascended, SrocrError> {
    let rate = SlotRate::new(input, parametrisation);
    let mut x = parametrisation.variables(from);
    let n = x.len();
    let (from_rate, _) = exact(input, from)?;
    let mut best = aligned::Candidate { coefficients: from.clone(), rate: from_rate };
    if n == 0 {
        return Ok(Ascended { candidate: best, converged: true });
    }
    let mut gradient = vec![0.0; n];
    let mut value = rate.evaluate(&x, Some(&mut gradient));
    let mut memory: VecDeque<(Vec<f64>, Vec<f64>, f64)> = VecDeque::with_capacity(MEMORY);
    let (mut trial, mut trial_gradient) = (vec![0.0; n], vec![0.0; n]);
    for _ in 0..settings.max_iterations {
        let gradient_norm = norm(&gradient);
        if gradient_norm == 0.0 || !value.is_finite() {
            return Ok(Ascended { candidate: best, converged: true });
        }
        let mut direction = two_loop(&gradient, &memory);
        let mut slope = dot(&gradient, &direction);
        if memory.is_empty() || slope.is_nan() || slope <= 0.0 {
            memory.clear();
            direction.clone_from(&gradient);
            slope = gradient_norm * gradient_norm;
        }
        let mut step = if memory.is_empty() {
            FIRST_STEP_RAD / direction.iter().fold(0.0f64, |a, d| a.max(d.abs()))
        } else {
            1.0
        };
        let mut accepted = None;
        for _ in 0..HALVINGS {
            for i in 0..n {
                trial[i] = x[i] + step * direction[i];
            }
            let trial_value = rate.evaluate(&trial, Some(&mut trial_gradient));
            if trial_value >= value + ARMIJO * step * slope {
                accepted = Some(trial_value);
                break;
            }
            step *= 0.5;
        }
        let Some(new_value) = accepted else {
            return Ok(Ascended { candidate: best, converged: true });
        };
        let s: Vec<f64> = trial.iter().zip(&x).map(|(a, b)| a - b).collect();
        let y: Vec<f64> = gradient.iter().zip(&trial_gradient).map(|(a, b)| a - b).collect();
        let sy = dot(&s, &y);
        if sy > 1e-12 * norm(&s) * norm(&y) {
            if memory.len() == MEMORY {
                memory.pop_front();
            }
            memory.push_back((s, y, 1.0 / sy));
        }
        let gained = new_value - value;
        x.clone_from(&trial);
        gradient.clone_from(&trial_gradient);
        value = new_value;
        let coefficients = parametrisation.coefficients(&x, rate.lengths);
        let (exact_bps_hz, _) = exact(input, &coefficients)?;
        trace.push(AscentStep {
            start,
            objective_bps_hz: value,
            exact_bps_hz,
            gradient_norm,
            step,
        });
        if exact_bps_hz > best.rate {
            best = aligned::Candidate { coefficients, rate: exact_bps_hz };
        }
        if gained <= settings.relative_tolerance * value.abs().max(f64::MIN_POSITIVE) {
            return Ok(Ascended { candidate: best, converged: true });
        }
    }
    Ok(Ascended { candidate: best, converged: false })
}

/// L-BFGS's two-loop recursion: H·g for the inverse-Hessian estimate of the negated objective
/// (so an ascent direction), scaled by sᵀy/yᵀy of the newest pair.
fn two_loop(gradient: &[f64], memory: &VecDeque<(Vec<f64>, Vec<f64>, f64)>) -> Vec<f64> {
    let mut q = gradient.to_vec();
    let mut alphas = Vec::with_capacity(memory.len());
    for (s, y, rho) in memory.iter().rev() {
        let alpha = rho * dot(s, &q);
        for (q, y) in q.iter_mut().zip(y) {
            *q -= alpha * y;
        }
        alphas.push(alpha);
    }
    if let Some((s, y, _)) = memory.back() {
        let gamma = dot(s, y) / dot(y, y);
        q.iter_mut().for_each(|q| *q *= gamma);
    }
    for ((s, y, rho), alpha) in memory.iter().zip(alphas.iter().rev()) {
        let beta = rho * dot(y, &q);
        for (q, s) in q.iter_mut().zip(s) {
            *q += (alpha - beta) * s;
        }
    }
    q
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(a, b)| a * b).sum()
}

fn norm(a: &[f64]) -> f64 {
    dot(a, a).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use starris_channel::{DecodingOrder, SlotChannel};

    /// A random-looking but fixed slot: K users, M elements per side, sides alternating.
    fn slot(
        users: usize,
        elements: usize,
    ) -> (SlotChannel, Vec<f64>, DecodingOrder, SlotCoefficients) {
        let c = |a: usize, b: usize| {
            let t = (a * 31 + b * 17) as f64;
            Complex64::new((t * 0.37).sin(), (t * 0.91).cos()) * 0.3
        };
        let channel = SlotChannel {
            direct: (0..users).map(|k| c(k, 99) * 0.5).collect(),
            cascade: (0..users).map(|k| (0..elements).map(|m| c(k, m)).collect()).collect(),
            sides: (0..users)
                .map(|k| if k % 2 == 0 { Side::Reflection } else { Side::Transmission })
                .collect(),
        };
        let powers = (0..users).map(|k| 1.0 + k as f64).collect();
        let order = DecodingOrder::from_indices((0..users).collect(), users).unwrap();
        let start = SlotCoefficients::from_polar(
            (&vec![0.3; elements], &(0..elements).map(|m| m as f64).collect::<Vec<_>>()),
            (&vec![0.7; elements], &(0..elements).map(|m| -(m as f64)).collect::<Vec<_>>()),
        );
        (channel, powers, order, start)
    }

    #[test]
    fn the_gradient_matches_central_differences() {
        let (channel, powers, order, start) = slot(5, 6);
        let input = SlotBeamformingInput {
            channel: &channel,
            kind: SurfaceKind::EnergySplitting,
            start: &start,
            powers_w: &powers,
            order: &order,
            noise: 0.5,
            objective: None,
        };
        let mask = PerSide {
            reflection: vec![true, false, true, true, false, true],
            transmission: vec![false, true, true, false, true, true],
        };
        for parametrisation in [Parametrisation::Split, Parametrisation::Unit { active: mask }] {
            let rate = SlotRate::new(&input, &parametrisation);
            let x: Vec<f64> = (0..parametrisation.variables(&start).len())
                .map(|i| 0.4 + 0.7 * i as f64)
                .collect();
            let mut gradient = vec![0.0; x.len()];
            rate.evaluate(&x, Some(&mut gradient));
            let h = 1e-6;
            for i in 0..x.len() {
                let (mut plus, mut minus) = (x.clone(), x.clone());
                plus[i] += h;
                minus[i] -= h;
                let fd = (rate.evaluate(&plus, None) - rate.evaluate(&minus, None)) / (2.0 * h);
                assert!(
                    (fd - gradient[i]).abs() <= 1e-7 * (1.0 + fd.abs()),
                    "{parametrisation:?} variable {i}: analytic {} against {fd}",
                    gradient[i]
                );
            }
        }
    }

    #[test]
    fn the_objective_is_the_exact_rate_in_a_feasible_order() {
        let (channel, powers, order, start) = slot(4, 5);
        let input = SlotBeamformingInput {
            channel: &channel,
            kind: SurfaceKind::EnergySplitting,
            start: &start,
            powers_w: &powers,
            order: &order,
            noise: 0.5,
            objective: None,
        };
        let rate = SlotRate::new(&input, &Parametrisation::Split);
        let x = Parametrisation::Split.variables(&start);
        let gains = channel.gains(&start).unwrap();
        let direct: f64 =
            starris_channel::sic_rates_bps_hz(&gains, &powers, &order, 0.5).unwrap().iter().sum();
        assert!((rate.evaluate(&x, None) - direct).abs() <= 1e-12 * direct.abs().max(1.0));
        let back = Parametrisation::Split.coefficients(&x, PerSide::both(5));
        for (a, b) in back
            .reflection
            .iter()
            .chain(&back.transmission)
            .zip(start.reflection.iter().chain(&start.transmission))
        {
            assert!((a - b).norm() <= 1e-14);
        }
    }
}
