//! The `aligned` beamformer (MODEL.md §3): each side's phases co-phase the cascade with one of
//! that side's users' direct link; the energy split (one β for every element) or the element
//! assignment is then searched on the exact sum rate. No solver; O(K_r·K_t·K·M) per slot.

use starris_channel::{Complex64, PerSide, Side, SlotCoefficients, SurfaceKind, Termination};

use crate::error::SrocrError;
use crate::outcome::SlotBeamformingInput;
use crate::slot::{Run, exact, exact_rate};

/// Points of the grid on the common β^r before its golden-section refinement.
const SPLIT_GRID: usize = 20;
/// Golden-section steps around the best grid point (the bracket shrinks by 0.618 per step).
const SPLIT_REFINE: usize = 40;
/// Cap on the greedy passes over the elements (mode selection); each pass is O(K·M).
pub(crate) const FLIP_PASSES: usize = 10;

/// A candidate and its exact sum rate.
pub(crate) struct Candidate {
    pub(crate) coefficients: SlotCoefficients,
    pub(crate) rate: f64,
}

/// `aligned` on one slot for its surface kind (not `NoSurface`).
pub(crate) fn run(input: &SlotBeamformingInput<'_>, before: f64) -> Result<Run, SrocrError> {
    let found = best(input, input.kind)?;
    Ok(Run::without_sdp(
        found.coefficients,
        found.rate > before,
        Termination::ClosedForm,
        Vec::new(),
    ))
}

/// The best aligned candidate of `kind` (energy splitting, mode selection or the pair) on the
/// slot's channel, by exact sum rate. The first best is kept on ties.
pub(crate) fn best(
    input: &SlotBeamformingInput<'_>,
    kind: SurfaceKind,
) -> Result<Candidate, SrocrError> {
    let candidates = PerSide::from_fn(|side| phase_candidates(input, side));
    let mut found: Option<Candidate> = None;
    for theta_r in &candidates.reflection {
        for theta_t in &candidates.transmission {
            let theta = PerSide { reflection: theta_r.clone(), transmission: theta_t.clone() };
            let candidate = match kind {
                SurfaceKind::EnergySplitting | SurfaceKind::NoSurface => {
                    split_search(input, &theta)?
                }
                SurfaceKind::ConventionalPair => {
                    let coefficients = unit(&theta, &PerSide::both(None));
                    let (rate, _) = exact(input, &coefficients)?;
                    Candidate { coefficients, rate }
                }
                SurfaceKind::ModeSelection => {
                    let elements = theta.reflection.len();
                    let all_r = assignment(&theta, &vec![true; elements]);
                    let all_t = assignment(&theta, &vec![false; elements]);
                    let mut to_reflection =
                        vec![exact(input, &all_r)?.0 >= exact(input, &all_t)?.0; elements];
                    flip_search(input, &theta, &mut to_reflection, FLIP_PASSES)?;
                    let coefficients = assignment(&theta, &to_reflection);
                    let (rate, _) = exact(input, &coefficients)?;
                    Candidate { coefficients, rate }
                }
            };
            if found.as_ref().is_none_or(|f| candidate.rate > f.rate) {
                found = Some(candidate);
            }
        }
    }
    // Both sides have at least one candidate (zero phases when a side has no user).
    found.ok_or(SrocrError::Length { field: "users", got: 0, expected: 1 })
}

/// The phase vectors of one side: per user on the side θ_m = arg h_k − arg c_km (the cascade
/// co-phased with the direct link, or with itself when h_k = 0); zero phases when no user is
/// there.
fn phase_candidates(input: &SlotBeamformingInput<'_>, side: Side) -> Vec<Vec<f64>> {
    let length = input.start.side(side).len();
    let channel = input.channel;
    let users: Vec<Vec<f64>> = (0..channel.sides.len())
        .filter(|&k| channel.sides[k] == side)
        .map(|k| channel.cascade[k].iter().map(|c| channel.direct[k].arg() - c.arg()).collect())
        .collect();
    if users.is_empty() { vec![vec![0.0; length]] } else { users }
}

/// Energy splitting with one β^r for every element: the best of a grid on [0, 1], refined by a
/// golden-section search in the grid cells beside it (kept only if strictly better). With the
/// phases fixed, g_k = h_k + √β^p · Σ_m c_km e^{jθ^p_m}, so each β costs O(K).
fn split_search(
    input: &SlotBeamformingInput<'_>,
    theta: &PerSide<Vec<f64>>,
) -> Result<Candidate, SrocrError> {
    let channel = input.channel;
    let sums: Vec<Complex64> = (0..channel.direct.len())
        .map(|k| {
            let phases = &theta[channel.sides[k]];
            channel.cascade[k]
                .iter()
                .zip(phases)
                .map(|(c, &t)| c * Complex64::from_polar(1.0, t))
                .sum()
        })
        .collect();
    let rate_at = |beta_r: f64| -> Result<f64, SrocrError> {
        let amplitude = PerSide { reflection: beta_r.sqrt(), transmission: (1.0 - beta_r).sqrt() };
        let gains: Vec<f64> = (0..sums.len())
            .map(|k| (channel.direct[k] + sums[k] * amplitude[channel.sides[k]]).norm_sqr())
            .collect();
        exact_rate(input, &gains)
    };
    let (mut best_beta, mut best_rate) = (0.0, rate_at(0.0)?);
    for i in 1..=SPLIT_GRID {
        let beta = i as f64 / SPLIT_GRID as f64;
        let rate = rate_at(beta)?;
        if rate > best_rate {
            (best_beta, best_rate) = (beta, rate);
        }
    }
    let cell = 1.0 / SPLIT_GRID as f64;
    let (mut low, mut high) = ((best_beta - cell).max(0.0), (best_beta + cell).min(1.0));
    let ratio = (5f64.sqrt() - 1.0) / 2.0;
    let mut refined = (best_beta, best_rate);
    for _ in 0..SPLIT_REFINE {
        let (left, right) = (high - ratio * (high - low), low + ratio * (high - low));
        let (l, r) = (rate_at(left)?, rate_at(right)?);
        let (beta, rate) = if l >= r {
            high = right;
            (left, l)
        } else {
            low = left;
            (right, r)
        };
        if rate > refined.1 {
            refined = (beta, rate);
        }
    }
    let coefficients = split(theta, refined.0);
    let (rate, _) = exact(input, &coefficients)?;
    Ok(Candidate { coefficients, rate })
}

/// Energy-splitting coefficients with β^r on every element and the given phases.
fn split(theta: &PerSide<Vec<f64>>, beta_r: f64) -> SlotCoefficients {
    let polar = |amplitude: f64, phases: &[f64]| -> Vec<Complex64> {
        phases.iter().map(|&t| Complex64::from_polar(amplitude, t)).collect()
    };
    SlotCoefficients {
        reflection: polar(beta_r.sqrt(), &theta.reflection),
        transmission: polar((1.0 - beta_r).sqrt(), &theta.transmission),
    }
}

/// Unit-modulus coefficients; `active` (if given) masks each side's elements (0 elsewhere).
fn unit(theta: &PerSide<Vec<f64>>, active: &PerSide<Option<Vec<bool>>>) -> SlotCoefficients {
    let side = |p: Side| -> Vec<Complex64> {
        theta[p]
            .iter()
            .enumerate()
            .map(|(m, &t)| {
                let on = active[p].as_ref().is_none_or(|mask| mask[m]);
                if on { Complex64::from_polar(1.0, t) } else { Complex64::new(0.0, 0.0) }
            })
            .collect()
    };
    SlotCoefficients { reflection: side(Side::Reflection), transmission: side(Side::Transmission) }
}

/// Mode-selection coefficients: element m reflects with phase θ^r_m or transmits with θ^t_m.
pub(crate) fn assignment(theta: &PerSide<Vec<f64>>, to_reflection: &[bool]) -> SlotCoefficients {
    let transmit: Vec<bool> = to_reflection.iter().map(|&r| !r).collect();
    unit(theta, &PerSide { reflection: Some(to_reflection.to_vec()), transmission: Some(transmit) })
}

/// Greedy single-element moves (mode selection): each element in turn goes to the other side if
/// that raises the exact sum rate, pass after pass until a pass moves nothing (at most
/// `max_passes`). The gains are updated in O(K) per move. Returns the rate reached.
pub(crate) fn flip_search(
    input: &SlotBeamformingInput<'_>,
    theta: &PerSide<Vec<f64>>,
    to_reflection: &mut [bool],
    max_passes: usize,
) -> Result<f64, SrocrError> {
    let channel = input.channel;
    let mut combined = channel.combined(&assignment(theta, to_reflection))?;
    let squares = |g: &[Complex64]| -> Vec<f64> { g.iter().map(|g| g.norm_sqr()).collect() };
    let mut rate = exact_rate(input, &squares(&combined))?;
    let mut trial = combined.clone();
    for _ in 0..max_passes {
        let mut moved = false;
        for m in 0..to_reflection.len() {
            let (from, to) = if to_reflection[m] {
                (Side::Reflection, Side::Transmission)
            } else {
                (Side::Transmission, Side::Reflection)
            };
            for (k, g) in trial.iter_mut().enumerate() {
                let c = channel.cascade[k][m];
                *g = combined[k];
                if channel.sides[k] == from {
                    *g -= c * Complex64::from_polar(1.0, theta[from][m]);
                } else if channel.sides[k] == to {
                    *g += c * Complex64::from_polar(1.0, theta[to][m]);
                }
            }
            let moved_rate = exact_rate(input, &squares(&trial))?;
            if moved_rate > rate {
                rate = moved_rate;
                to_reflection[m] = !to_reflection[m];
                combined.clone_from(&trial);
                moved = true;
            }
        }
        if !moved {
            break;
        }
    }
    Ok(rate)
}
