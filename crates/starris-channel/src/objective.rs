//! The objective of a run (MODEL.md §9): which function of the users' rates is maximised, the
//! per-user rate guarantees, and how a point stands on both.

use serde::{Deserialize, Serialize};

use crate::error::{ChannelError, Reason};

/// Largest rate guarantee accepted, bit/s/Hz (a guard against a typo in the exponent).
pub const MAX_GUARANTEE_BPS_HZ: f64 = 1e3;
/// Largest user weight accepted.
pub const MAX_WEIGHT: f64 = 1e6;

/// Which function of the rates is maximised.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ObjectiveKind {
    /// Σ_n Σ_k R_kn, the letter's objective.
    #[default]
    SumRate,
    /// Σ_k w_k Σ_n R_kn.
    WeightedSumRate,
    /// Σ_k ln R̄_k, R̄_k = (1/N) Σ_n R_kn the user's flight-average rate.
    ProportionalFairness,
    /// min_k R̄_k.
    MaxMin,
}

impl ObjectiveKind {
    /// Every kind, in the order of MODEL.md §9.
    pub const ALL: [ObjectiveKind; 4] = [
        ObjectiveKind::SumRate,
        ObjectiveKind::WeightedSumRate,
        ObjectiveKind::ProportionalFairness,
        ObjectiveKind::MaxMin,
    ];

    /// The name used in scenario files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            ObjectiveKind::SumRate => "sum-rate",
            ObjectiveKind::WeightedSumRate => "weighted-sum-rate",
            ObjectiveKind::ProportionalFairness => "proportional-fairness",
            ObjectiveKind::MaxMin => "max-min",
        }
    }

    /// The kind of a name, if it is one.
    pub fn from_name(name: &str) -> Option<ObjectiveKind> {
        ObjectiveKind::ALL.into_iter().find(|k| k.name() == name)
    }

    /// The unit of the objective's value.
    pub fn unit(self) -> &'static str {
        match self {
            ObjectiveKind::SumRate | ObjectiveKind::WeightedSumRate => "bit/s/Hz over the flight",
            ObjectiveKind::ProportionalFairness => "Σ ln(bit/s/Hz)",
            ObjectiveKind::MaxMin => "bit/s/Hz per slot",
        }
    }
}

impl std::str::FromStr for ObjectiveKind {
    type Err = String;
    fn from_str(name: &str) -> Result<ObjectiveKind, String> {
        ObjectiveKind::from_name(name).ok_or_else(|| {
            let names: Vec<&str> = ObjectiveKind::ALL.iter().map(|k| k.name()).collect();
            format!("`{name}` is not an objective; one of {}", names.join(", "))
        })
    }
}

impl std::fmt::Display for ObjectiveKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Over what a rate guarantee holds.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum GuaranteeScope {
    /// R̄_k ≥ r_k: the flight-average rate.
    #[default]
    Flight,
    /// R_kn ≥ r_k in every slot n.
    Slot,
}

/// A guaranteed rate: one value for every user or one per user (in user order).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum GuaranteedRates {
    /// The same r for every user.
    All(f64),
    /// r_k per user.
    PerUser(Vec<f64>),
}

/// The `[objective.guarantee]` section of a scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GuaranteeSpec {
    /// r_k in bit/s/Hz (0 leaves a user unguaranteed).
    pub rate_bps_hz: GuaranteedRates,
    /// `flight` (R̄_k ≥ r_k, the default) or `slot` (R_kn ≥ r_k for every n).
    #[serde(default)]
    pub over: GuaranteeScope,
}

/// The `[objective]` section of a scenario, as written; absent means the letter's sum rate.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectiveSpec {
    /// What is maximised.
    #[serde(default)]
    pub kind: ObjectiveKind,
    /// w_k per user, in user order; read only by `weighted-sum-rate`, which needs it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub weights: Option<Vec<f64>>,
    /// Rate guarantees, with any kind.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub guarantee: Option<GuaranteeSpec>,
}

impl ObjectiveSpec {
    /// Whether this is the letter's objective with nothing added (then it is not written).
    pub fn is_default(&self) -> bool {
        *self == ObjectiveSpec::default()
    }

    /// Checks the section for `users` users and returns the objective the blocks use.
    pub fn validate(&self, users: usize) -> Result<Objective, ChannelError> {
        let weights = match (self.kind, &self.weights) {
            (ObjectiveKind::WeightedSumRate, Some(weights)) => check_weights(weights, users)?,
            (ObjectiveKind::WeightedSumRate, None) => {
                return Err(ChannelError::invalid(
                    "objective.weights",
                    Reason::Required { by: "kind = \"weighted-sum-rate\"" },
                ));
            }
            (_, Some(_)) => {
                return Err(ChannelError::invalid(
                    "objective.weights",
                    Reason::Unused { read_by: "kind = \"weighted-sum-rate\"" },
                ));
            }
            (_, None) => vec![1.0; users],
        };
        let guarantee = match &self.guarantee {
            None => None,
            Some(spec) => {
                let field = "objective.guarantee.rate_bps_hz";
                let rates = match &spec.rate_bps_hz {
                    GuaranteedRates::All(r) => vec![*r; users],
                    GuaranteedRates::PerUser(rates) if rates.len() != users => {
                        return Err(ChannelError::invalid(
                            field,
                            Reason::Length { got: rates.len(), expected: users },
                        ));
                    }
                    GuaranteedRates::PerUser(rates) => rates.clone(),
                };
                for (k, &r) in rates.iter().enumerate() {
                    let field = match spec.rate_bps_hz {
                        GuaranteedRates::All(_) => field.to_owned(),
                        GuaranteedRates::PerUser(_) => format!("{field}[{k}]"),
                    };
                    in_range(&field, r, (0.0, MAX_GUARANTEE_BPS_HZ))?;
                }
                Some(Guarantee { rates_bps_hz: rates, scope: spec.over })
            }
        };
        Ok(Objective { kind: self.kind, weights, guarantee })
    }
}

fn in_range(field: &str, value: f64, (min, max): (f64, f64)) -> Result<(), ChannelError> {
    if !value.is_finite() {
        return Err(ChannelError::invalid(field, Reason::NotFinite { value }));
    }
    if !(min..=max).contains(&value) {
        return Err(ChannelError::invalid(field, Reason::OutsideRange { value, min, max }));
    }
    Ok(())
}

fn check_weights(weights: &[f64], users: usize) -> Result<Vec<f64>, ChannelError> {
    if weights.len() != users {
        return Err(ChannelError::invalid(
            "objective.weights",
            Reason::Length { got: weights.len(), expected: users },
        ));
    }
    for (k, &w) in weights.iter().enumerate() {
        in_range(&format!("objective.weights[{k}]"), w, (0.0, MAX_WEIGHT))?;
    }
    if weights.iter().all(|&w| w == 0.0) {
        return Err(ChannelError::invalid("objective.weights", Reason::AllZero));
    }
    Ok(weights.to_vec())
}

/// Checked rate guarantees.
#[derive(Debug, Clone, PartialEq)]
pub struct Guarantee {
    /// r_k per user, bit/s/Hz (0 = none).
    pub rates_bps_hz: Vec<f64>,
    /// Flight average or every slot.
    pub scope: GuaranteeScope,
}

/// A checked objective: what the blocks maximise and the joint loop judges by.
#[derive(Debug, Clone, PartialEq)]
pub struct Objective {
    kind: ObjectiveKind,
    weights: Vec<f64>,
    guarantee: Option<Guarantee>,
}

impl Objective {
    /// The letter's Σ_n Σ_k R_kn for `users` users, without guarantees.
    pub fn sum_rate(users: usize) -> Objective {
        Objective { kind: ObjectiveKind::SumRate, weights: vec![1.0; users], guarantee: None }
    }

    /// What is maximised.
    pub fn kind(&self) -> ObjectiveKind {
        self.kind
    }

    /// w_k (all 1 unless weighted).
    pub fn weights(&self) -> &[f64] {
        &self.weights
    }

    /// The rate guarantees, if any.
    pub fn guarantee(&self) -> Option<&Guarantee> {
        self.guarantee.as_ref()
    }

    /// Whether this is the letter's problem: the sum rate without guarantees. Every block then
    /// runs the letter's algorithm exactly as before objectives existed.
    pub fn is_letters(&self) -> bool {
        self.kind == ObjectiveKind::SumRate && self.guarantee.is_none()
    }

    /// Whether the objective couples the slots (a slot's best choice depends on the others').
    pub fn couples_slots(&self) -> bool {
        matches!(self.kind, ObjectiveKind::ProportionalFairness | ObjectiveKind::MaxMin)
            || self.guarantee.as_ref().is_some_and(|g| g.scope == GuaranteeScope::Flight)
    }

    /// The objective's value for rates `[slot][user]` (bit/s/Hz); −∞ for proportional
    /// fairness when a user's flight-average rate is 0.
    pub fn value(&self, rates_bps_hz: &[Vec<f64>]) -> f64 {
        match self.kind {
            // Summed slot by slot, user by user: the same floating-point order as
            // `evaluate_rates`' objective.
            ObjectiveKind::SumRate => rates_bps_hz.iter().flatten().sum(),
            ObjectiveKind::WeightedSumRate => {
                let totals = flight_totals_bps_hz(rates_bps_hz, self.weights.len());
                totals.iter().zip(&self.weights).map(|(t, w)| w * t).sum()
            }
            ObjectiveKind::ProportionalFairness => {
                flight_rates_bps_hz(rates_bps_hz, self.weights.len()).iter().map(|r| r.ln()).sum()
            }
            ObjectiveKind::MaxMin => flight_rates_bps_hz(rates_bps_hz, self.weights.len())
                .into_iter()
                .fold(f64::INFINITY, f64::min),
        }
    }

    /// Where rates `[slot][user]` stand: the objective's value and every guarantee's
    /// shortfall.
    pub fn standing(&self, rates_bps_hz: &[Vec<f64>]) -> Standing {
        let value = self.value(rates_bps_hz);
        let users = self.weights.len();
        let Some(g) = &self.guarantee else {
            return Standing { value, shortfalls_bps_hz: Vec::new(), shortfall_bps_hz: 0.0 };
        };
        let short = |r: f64, rate: f64| if r > 0.0 { (r - rate).max(0.0) } else { 0.0 };
        let (shortfalls, scale): (Vec<f64>, f64) = match g.scope {
            GuaranteeScope::Flight => (
                flight_rates_bps_hz(rates_bps_hz, users)
                    .iter()
                    .zip(&g.rates_bps_hz)
                    .map(|(&rate, &r)| short(r, rate))
                    .collect(),
                1.0,
            ),
            GuaranteeScope::Slot => (
                rates_bps_hz
                    .iter()
                    .flat_map(|slot| slot.iter().zip(&g.rates_bps_hz).map(|(&x, &r)| short(r, x)))
                    .collect(),
                1.0 / rates_bps_hz.len().max(1) as f64,
            ),
        };
        let shortfall_bps_hz = shortfalls.iter().sum::<f64>() * scale;
        Standing { value, shortfalls_bps_hz: shortfalls, shortfall_bps_hz }
    }

    /// Whether a step from `start` to `end`, each (value, total shortfall), gained less than
    /// `tolerance` (relative) in both (MODEL.md §6, §9): for the letter's objective, the value
    /// gained at most `tolerance` |start value|.
    pub fn converged(&self, start: (f64, f64), end: (f64, f64), tolerance: f64) -> bool {
        let gained = end.0 - start.0;
        // Two equal infinite values (a user without any rate under proportional fairness) gain 0.
        let gained = if gained.is_nan() { 0.0 } else { gained };
        gained <= tolerance * self.convergence_scale(start.0)
            && start.1 - end.1 <= tolerance * start.1
    }

    /// The scale a gain in value is measured against for convergence: |value| for the rates,
    /// 1 for proportional fairness (a gain in Σ ln R̄_k is already relative).
    pub fn convergence_scale(&self, value: f64) -> f64 {
        match self.kind {
            ObjectiveKind::ProportionalFairness => 1.0,
            _ => value.abs(),
        }
    }
}

/// Σ_n R_kn per user for rates `[slot][user]`.
pub fn flight_totals_bps_hz(rates_bps_hz: &[Vec<f64>], users: usize) -> Vec<f64> {
    let mut totals = vec![0.0; users];
    for slot in rates_bps_hz {
        for (total, rate) in totals.iter_mut().zip(slot) {
            *total += rate;
        }
    }
    totals
}

/// R̄_k = (1/N) Σ_n R_kn per user for rates `[slot][user]`.
pub fn flight_rates_bps_hz(rates_bps_hz: &[Vec<f64>], users: usize) -> Vec<f64> {
    let slots = rates_bps_hz.len().max(1) as f64;
    flight_totals_bps_hz(rates_bps_hz, users).into_iter().map(|t| t / slots).collect()
}

/// How a point stands on an objective: its value and how far it is from its guarantees.
#[derive(Debug, Clone, PartialEq)]
pub struct Standing {
    /// The objective's value.
    pub value: f64,
    /// Each guarantee's shortfall max(0, r − rate) in bit/s/Hz: one per user (flight
    /// guarantees) or per slot and user, slot-major (every-slot guarantees); empty without.
    pub shortfalls_bps_hz: Vec<f64>,
    /// Their total, as a flight average (per-slot shortfalls divided by N).
    pub shortfall_bps_hz: f64,
}

impl Standing {
    /// Whether every guarantee holds.
    pub fn meets_guarantees(&self) -> bool {
        self.shortfall_bps_hz == 0.0
    }

    /// One number a step raises: the value once every guarantee holds, minus the total
    /// shortfall before (a point that meets them all is better than one that does not).
    pub fn merit(&self) -> f64 {
        if self.meets_guarantees() { self.value } else { -self.shortfall_bps_hz }
    }

    /// Whether this point may replace `before` (MODEL.md §9): its total shortfall is not
    /// larger, no guarantee met at `before` is unmet, and either the shortfall fell or the
    /// value did not decrease.
    pub fn at_least(&self, before: &Standing) -> bool {
        // A NaN shortfall is never a replacement.
        if self.shortfall_bps_hz > before.shortfall_bps_hz || self.shortfall_bps_hz.is_nan() {
            return false;
        }
        let keeps_met = self
            .shortfalls_bps_hz
            .iter()
            .zip(&before.shortfalls_bps_hz)
            .all(|(a, b)| *b > 0.0 || *a == 0.0);
        keeps_met && (self.shortfall_bps_hz < before.shortfall_bps_hz || self.value >= before.value)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rates() -> Vec<Vec<f64>> {
        vec![vec![1.0, 3.0], vec![2.0, 1.0]]
    }

    #[test]
    fn values_follow_the_formulas() {
        let spec = |kind| ObjectiveSpec { kind, ..ObjectiveSpec::default() };
        let sum = spec(ObjectiveKind::SumRate).validate(2).unwrap();
        assert_eq!(sum.value(&rates()), 7.0);
        let weighted = ObjectiveSpec {
            kind: ObjectiveKind::WeightedSumRate,
            weights: Some(vec![2.0, 0.5]),
            guarantee: None,
        }
        .validate(2)
        .unwrap();
        assert_eq!(weighted.value(&rates()), 2.0 * 3.0 + 0.5 * 4.0);
        let pf = spec(ObjectiveKind::ProportionalFairness).validate(2).unwrap();
        assert!((pf.value(&rates()) - (1.5f64.ln() + 2.0f64.ln())).abs() < 1e-15);
        let max_min = spec(ObjectiveKind::MaxMin).validate(2).unwrap();
        assert_eq!(max_min.value(&rates()), 1.5);
        assert!(sum.is_letters() && !sum.couples_slots());
        assert!(pf.couples_slots() && max_min.couples_slots() && !weighted.couples_slots());
    }

    #[test]
    fn shortfalls_and_acceptance() {
        let spec = ObjectiveSpec {
            guarantee: Some(GuaranteeSpec {
                rate_bps_hz: GuaranteedRates::PerUser(vec![1.75, 0.0]),
                over: GuaranteeScope::Flight,
            }),
            ..ObjectiveSpec::default()
        };
        let objective = spec.validate(2).unwrap();
        let before = objective.standing(&rates());
        assert_eq!(before.shortfalls_bps_hz, vec![0.25, 0.0]);
        let better = objective.standing(&[vec![1.5, 0.0], vec![2.0, 0.0]]);
        assert!(better.at_least(&before), "a smaller shortfall wins over the value");
        assert!(!before.at_least(&better));
        let met = objective.standing(&[vec![2.0, 3.0], vec![2.0, 3.0]]);
        let unmet = objective.standing(&[vec![1.0, 9.0], vec![2.0, 9.0]]);
        assert!(!unmet.at_least(&met), "a met guarantee must stay met");
        let slot = ObjectiveSpec {
            guarantee: Some(GuaranteeSpec {
                rate_bps_hz: GuaranteedRates::All(1.5),
                over: GuaranteeScope::Slot,
            }),
            ..ObjectiveSpec::default()
        }
        .validate(2)
        .unwrap();
        let s = slot.standing(&rates());
        assert_eq!(s.shortfalls_bps_hz, vec![0.5, 0.0, 0.0, 0.5]);
        assert_eq!(s.shortfall_bps_hz, 0.5);
    }

    #[test]
    fn bad_sections_name_their_field() {
        let field = |spec: ObjectiveSpec| spec.validate(2).unwrap_err().field().map(str::to_owned);
        let weighted = |weights| ObjectiveSpec {
            kind: ObjectiveKind::WeightedSumRate,
            weights,
            guarantee: None,
        };
        assert_eq!(field(weighted(None)).as_deref(), Some("objective.weights"));
        assert_eq!(field(weighted(Some(vec![1.0]))).as_deref(), Some("objective.weights"));
        assert_eq!(field(weighted(Some(vec![0.0, 0.0]))).as_deref(), Some("objective.weights"));
        assert_eq!(
            field(weighted(Some(vec![1.0, f64::NAN]))).as_deref(),
            Some("objective.weights[1]")
        );
        let unused = ObjectiveSpec { weights: Some(vec![1.0, 1.0]), ..ObjectiveSpec::default() };
        assert_eq!(field(unused).as_deref(), Some("objective.weights"));
        let guarantee = |rate_bps_hz| ObjectiveSpec {
            guarantee: Some(GuaranteeSpec { rate_bps_hz, over: GuaranteeScope::Slot }),
            ..ObjectiveSpec::default()
        };
        assert_eq!(
            field(guarantee(GuaranteedRates::All(-1.0))).as_deref(),
            Some("objective.guarantee.rate_bps_hz")
        );
        assert_eq!(
            field(guarantee(GuaranteedRates::PerUser(vec![0.0, 2e3]))).as_deref(),
            Some("objective.guarantee.rate_bps_hz[1]")
        );
    }
}
