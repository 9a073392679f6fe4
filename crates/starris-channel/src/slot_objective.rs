//! One slot's share of an objective (MODEL.md §9): the function of this slot's rates that a
//! per-slot block maximises with every other slot held, its guarantees as floors, and the score
//! by which a slot's candidates are compared.

use crate::objective::{GuaranteeScope, Objective, ObjectiveKind};
use crate::rates::DecodingOrder;

/// The shape of a slot's objective in its own rates R_k (c_k the other slots' Σ R_kn').
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SlotForm {
    /// Σ_k w_k R_k (sum rate, weighted sum rate).
    Linear,
    /// Σ_k ln((c_k + R_k)/N) (proportional fairness).
    Log,
    /// min_k (c_k + R_k)/N (max–min).
    Min,
}

/// The objective restricted to one slot, all other slots held at the rates it was built from.
#[derive(Debug, Clone, PartialEq)]
pub struct SlotObjective {
    form: SlotForm,
    weights: Vec<f64>,
    offsets_bps_hz: Vec<f64>,
    slots: f64,
    floors_bps_hz: Vec<f64>,
    met_at_start: Vec<bool>,
    start_meets_all: bool,
    max_power_w: f64,
    soft_min_width: f64,
}

/// Relative width of the soft minimum the smooth form of max–min uses.
const SOFT_MIN_WIDTH: f64 = 1e-3;
/// Weight of the quadratic penalty on a broken floor in the smooth form, per (bit/s/Hz)².
const FLOOR_PENALTY: f64 = 1e3;

impl SlotObjective {
    /// Slot `slot`'s share of `objective` at rates `[slot][user]`, with the slot's power budget;
    /// `None` for the letter's sum rate, whose blocks keep their own exact path.
    pub fn for_slot(
        objective: &Objective,
        rates_bps_hz: &[Vec<f64>],
        slot: usize,
        max_power_w: f64,
    ) -> Option<SlotObjective> {
        if objective.is_letters() {
            return None;
        }
        let users = objective.weights().len();
        let own = &rates_bps_hz[slot];
        let mut offsets = vec![0.0; users];
        for (n, rates) in rates_bps_hz.iter().enumerate() {
            if n != slot {
                offsets.iter_mut().zip(rates).for_each(|(c, r)| *c += r);
            }
        }
        let slots = rates_bps_hz.len() as f64;
        let floors: Vec<f64> = match objective.guarantee() {
            None => vec![f64::NEG_INFINITY; users],
            Some(g) => g
                .rates_bps_hz
                .iter()
                .zip(&offsets)
                .map(|(&r, &c)| match (r > 0.0, g.scope) {
                    (false, _) => f64::NEG_INFINITY,
                    (true, GuaranteeScope::Slot) => r,
                    (true, GuaranteeScope::Flight) => slots * r - c,
                })
                .collect(),
        };
        let form = match objective.kind() {
            ObjectiveKind::SumRate | ObjectiveKind::WeightedSumRate => SlotForm::Linear,
            ObjectiveKind::ProportionalFairness => SlotForm::Log,
            ObjectiveKind::MaxMin => SlotForm::Min,
        };
        let met_at_start: Vec<bool> = floors.iter().zip(own).map(|(f, r)| r >= f).collect();
        // Fixed with the start, so that the smooth form is one smooth function.
        let least =
            offsets.iter().zip(own).map(|(c, r)| (c + r) / slots).fold(f64::INFINITY, f64::min);
        let soft_min_width = SOFT_MIN_WIDTH * least.abs().max(1e-6);
        Some(SlotObjective {
            form,
            weights: objective.weights().to_vec(),
            offsets_bps_hz: offsets,
            slots,
            start_meets_all: met_at_start.iter().all(|&m| m),
            floors_bps_hz: floors,
            met_at_start,
            max_power_w,
            soft_min_width,
        })
    }

    /// The shape of the objective.
    pub fn form(&self) -> SlotForm {
        self.form
    }

    /// w_k (the linear form's weights; all 1 otherwise).
    pub fn weights(&self) -> &[f64] {
        &self.weights
    }

    /// c_k = Σ_{n' ≠ n} R_kn', the other slots' rates.
    pub fn offsets_bps_hz(&self) -> &[f64] {
        &self.offsets_bps_hz
    }

    /// N.
    pub fn slots(&self) -> f64 {
        self.slots
    }

    /// The least R_k each user needs in this slot for its guarantee (−∞ for none).
    pub fn floors_bps_hz(&self) -> &[f64] {
        &self.floors_bps_hz
    }

    /// Whether the rates it was built from meet every floor (then only points that meet them
    /// all score above −∞).
    pub fn start_meets_floors(&self) -> bool {
        self.start_meets_all
    }

    /// Max–min only (None otherwise): the powers by user that maximise min_k (c_k + R_k) with
    /// every floor kept, for gains |g_k|² (in units of `noise`) in `order`, within the budget
    /// and the power order (7i). Bisection on t over the least powers meeting R_k ≥ max(t − c_k,
    /// f_k): from the user decoded last down, p_i = max(γ_i (Σ_{after i} p + σ²/g_i), p_{i+1})
    /// with γ_i = 2^target − 1, each bound growing with the powers after it, so they are the
    /// componentwise least; the budget left over goes to the user decoded first, whose power
    /// enters no other rate. None also when the floors alone do not fit the budget.
    pub fn max_min_powers(
        &self,
        gains: &[f64],
        order: &DecodingOrder,
        noise: f64,
    ) -> Option<Vec<f64>> {
        if self.form != SlotForm::Min {
            return None;
        }
        let least = |t: f64| -> Vec<f64> {
            let pi = order.as_slice();
            let mut p = vec![0.0; pi.len()];
            let mut after = 0.0;
            for i in (0..pi.len()).rev() {
                let k = pi[i];
                let target =
                    (t * self.slots - self.offsets_bps_hz[k]).max(self.floors_bps_hz[k]).max(0.0);
                let need = if target > 0.0 {
                    (target.exp2() - 1.0) * (after + noise / gains[k])
                } else {
                    0.0
                };
                p[i] = if i + 1 < pi.len() { need.max(p[i + 1]) } else { need };
                after += p[i];
            }
            p
        };
        let fits = |p: &[f64]| {
            p.iter().all(|v| v.is_finite()) && p.iter().sum::<f64>() <= self.max_power_w
        };
        let low_start =
            self.offsets_bps_hz.iter().copied().fold(f64::INFINITY, f64::min) / self.slots;
        if !fits(&least(low_start)) {
            return None;
        }
        let best_gain = gains.iter().copied().fold(0.0, f64::max);
        let high_start = self.offsets_bps_hz.iter().copied().fold(0.0, f64::max) / self.slots
            + (self.max_power_w * best_gain / noise).ln_1p() / std::f64::consts::LN_2 / self.slots
            + 1.0;
        let (mut low, mut high) = (low_start, high_start);
        for _ in 0..100 {
            let mid = 0.5 * (low + high);
            if fits(&least(mid)) { low = mid } else { high = mid }
        }
        let mut p = least(low);
        p[0] += (self.max_power_w - p.iter().sum::<f64>()).max(0.0);
        let mut by_user = vec![0.0; p.len()];
        for (position, &user) in order.as_slice().iter().enumerate() {
            by_user[user] = p[position];
        }
        Some(by_user)
    }

    /// The objective's value at this slot's rates (up to a constant for the linear form).
    pub fn value(&self, rates_bps_hz: &[f64]) -> f64 {
        let total = |k: usize| self.offsets_bps_hz[k] + rates_bps_hz[k];
        match self.form {
            SlotForm::Linear => rates_bps_hz.iter().zip(&self.weights).map(|(r, w)| w * r).sum(),
            SlotForm::Log => (0..rates_bps_hz.len()).map(|k| (total(k) / self.slots).ln()).sum(),
            SlotForm::Min => {
                (0..rates_bps_hz.len()).map(|k| total(k) / self.slots).fold(f64::INFINITY, f64::min)
            }
        }
    }

    /// The guarantees' shortfall at this slot's rates, as a flight average (MODEL.md §9).
    pub fn shortfall_bps_hz(&self, rates_bps_hz: &[f64]) -> f64 {
        let short: f64 =
            self.floors_bps_hz.iter().zip(rates_bps_hz).map(|(f, r)| (f - r).max(0.0)).sum();
        short / self.slots
    }

    /// The score candidates of this slot are compared by (larger is better), consistent with
    /// [`crate::Standing::at_least`] when only this slot changes: with every floor met at the
    /// start, the value where every floor holds and −∞ elsewhere; otherwise minus the shortfall
    /// where every floor met at the start still holds, and −∞ elsewhere.
    pub fn score(&self, rates_bps_hz: &[f64]) -> f64 {
        let keeps = self
            .floors_bps_hz
            .iter()
            .zip(rates_bps_hz)
            .zip(&self.met_at_start)
            .all(|((f, r), met)| !met || r >= f);
        match (keeps, self.start_meets_all) {
            (false, _) => f64::NEG_INFINITY,
            (true, true) => self.value(rates_bps_hz),
            (true, false) => -self.shortfall_bps_hz(rates_bps_hz),
        }
    }

    /// A smooth stand-in for [`SlotObjective::score`] for gradient ascent, and its partial
    /// derivatives in each R_k (written into `slopes`): the value (max–min as a soft minimum of
    /// width 1e-3 of the start's smallest flight rate, proportional fairness with the total
    /// kept above 1e-12) minus 1e3 (floor − R_k)² on every broken floor; without all floors met
    /// at the start, only the penalty.
    pub fn smooth(&self, rates_bps_hz: &[f64], slopes: &mut [f64]) -> f64 {
        let users = rates_bps_hz.len();
        slopes.fill(0.0);
        let mut value = 0.0;
        if self.start_meets_all {
            value = self.smooth_value(rates_bps_hz, slopes);
        }
        for k in 0..users {
            let broken = self.floors_bps_hz[k] - rates_bps_hz[k];
            if broken > 0.0 {
                value -= FLOOR_PENALTY * broken * broken;
                slopes[k] += 2.0 * FLOOR_PENALTY * broken;
            }
        }
        value
    }

    fn smooth_value(&self, rates_bps_hz: &[f64], slopes: &mut [f64]) -> f64 {
        let n = self.slots;
        let totals: Vec<f64> =
            self.offsets_bps_hz.iter().zip(rates_bps_hz).map(|(c, r)| (c + r) / n).collect();
        match self.form {
            SlotForm::Linear => {
                slopes.copy_from_slice(&self.weights);
                rates_bps_hz.iter().zip(&self.weights).map(|(r, w)| w * r).sum()
            }
            SlotForm::Log => {
                let mut value = 0.0;
                for (k, &t) in totals.iter().enumerate() {
                    let t = t.max(1e-12);
                    value += t.ln();
                    slopes[k] = 1.0 / (t * n);
                }
                value
            }
            SlotForm::Min => {
                let low = totals.iter().copied().fold(f64::INFINITY, f64::min);
                let width = self.soft_min_width;
                let mut sum = 0.0;
                for (k, &t) in totals.iter().enumerate() {
                    slopes[k] = (-(t - low) / width).exp();
                    sum += slopes[k];
                }
                slopes.iter_mut().for_each(|s| *s /= sum * n);
                low - width * sum.ln()
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::objective::{GuaranteeSpec, GuaranteedRates, ObjectiveSpec};

    fn rates() -> Vec<Vec<f64>> {
        vec![vec![1.0, 3.0], vec![2.0, 1.0], vec![0.5, 0.5]]
    }

    /// When only one slot changes, the slot's score orders candidates as the whole flight's
    /// standing does.
    #[test]
    fn the_score_agrees_with_the_flight_standing() {
        let guarantee = Some(GuaranteeSpec {
            rate_bps_hz: GuaranteedRates::PerUser(vec![1.3, 0.0]),
            over: GuaranteeScope::Flight,
        });
        for kind in ObjectiveKind::ALL {
            let weights = (kind == ObjectiveKind::WeightedSumRate).then(|| vec![2.0, 0.5]);
            for guarantee in [None, guarantee.clone()] {
                let objective = ObjectiveSpec { kind, weights: weights.clone(), guarantee }
                    .validate(2)
                    .unwrap();
                let Some(slot) = SlotObjective::for_slot(&objective, &rates(), 1, 1.0) else {
                    assert!(objective.is_letters());
                    continue;
                };
                let before = objective.standing(&rates());
                for candidate in [[2.5, 0.2], [1.0, 2.0], [3.0, 3.0], [0.1, 0.1], [2.0, 1.0]] {
                    let mut changed = rates();
                    changed[1] = candidate.to_vec();
                    let after = objective.standing(&changed);
                    let better = slot.score(&candidate) > slot.score(&rates()[1]);
                    let what = format!("{kind} {candidate:?}: {before:?} → {after:?}");
                    // Sound: a better score is a standing that may replace the start.
                    assert!(!better || after.at_least(&before), "{what}");
                    // Complete: a smaller shortfall, or with every floor met a larger value.
                    let gains = after.shortfall_bps_hz < before.shortfall_bps_hz
                        || (slot.start_meets_floors() && after.value > before.value + 1e-12);
                    assert_eq!(better, after.at_least(&before) && gains, "{what}");
                }
            }
        }
    }

    #[test]
    fn the_smooth_slopes_are_derivatives() {
        for kind in [ObjectiveKind::ProportionalFairness, ObjectiveKind::MaxMin] {
            let objective = ObjectiveSpec { kind, ..ObjectiveSpec::default() }.validate(2).unwrap();
            let slot = SlotObjective::for_slot(&objective, &rates(), 0, 1.0).unwrap();
            let at = [1.2, 0.9];
            let mut slopes = [0.0; 2];
            slot.smooth(&at, &mut slopes);
            for k in 0..2 {
                let h = 1e-6;
                let (mut plus, mut minus) = (at, at);
                plus[k] += h;
                minus[k] -= h;
                let mut ignore = [0.0; 2];
                let fd = (slot.smooth(&plus, &mut ignore) - slot.smooth(&minus, &mut ignore))
                    / (2.0 * h);
                assert!((fd - slopes[k]).abs() < 1e-6, "{kind} {k}: {fd} against {}", slopes[k]);
            }
        }
    }
}
