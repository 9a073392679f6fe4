//! A run's objective and rate guarantees (MODEL.md §9) over affine expressions of the rates:
//! the step the power and trajectory blocks share on an objective other than the sum rate.

use starris_channel::{GuaranteeScope, Objective, ObjectiveKind, Standing};

use crate::error::ConicError;
use crate::model::{Affine, Constraint, Domain, Model};

/// What to maximise, and its value at the expansion point, where the rate expressions equal the
/// exact rates (so that the solver's objective minus it is the predicted gain).
#[derive(Debug, Clone, PartialEq)]
pub struct ComposedObjective {
    /// The expression to maximise.
    pub target: Affine,
    /// Its value at the expansion point ([`Standing::merit`]).
    pub at_expansion: f64,
}

/// Adds `objective` over the rates `rates[n][k]` (affine, tight at the point that stands at
/// `standing`) to `m`: the weighted sum of the flight totals; Σ_k ln R̄_k through exponential
/// cones; min_k R̄_k through an epigraph variable. Guarantees met at `standing` become
/// constraints on the expressions; while some are unmet, each unmet one gets a shortfall
/// variable and the target is minus their total (as [`Standing::shortfall_bps_hz`] weighs it).
pub fn compose_objective(
    m: &mut Model,
    objective: &Objective,
    standing: &Standing,
    rates: &[Vec<Affine>],
) -> Result<ComposedObjective, ConicError> {
    let slots = rates.len();
    let users = objective.weights().len();
    let total = |k: usize| rates.iter().fold(Affine::constant(0.0), |sum, r| sum + r[k].clone());
    let average = |k: usize| total(k) * (1.0 / slots as f64);
    let mut shortfall = Affine::constant(0.0);
    if let Some(g) = objective.guarantee() {
        let mut keep = |m: &mut Model, index: usize, got: Affine, r: f64, scale: f64| {
            let name = format!("guarantee {index}");
            if r <= 0.0 {
                return Ok::<_, ConicError>(());
            }
            if standing.shortfalls_bps_hz[index] == 0.0 {
                m.add(&name, got.at_least(r))?;
            } else {
                let s = m.variable(&format!("short {index}"), Domain::NonNegative);
                m.add(&name, (got + s).at_least(r))?;
                shortfall = shortfall.clone() + Affine::from(s) * scale;
            }
            Ok(())
        };
        match g.scope {
            GuaranteeScope::Flight => {
                for (k, &r) in g.rates_bps_hz.iter().enumerate() {
                    keep(m, k, average(k), r, 1.0)?;
                }
            }
            GuaranteeScope::Slot => {
                for (n, row) in rates.iter().enumerate() {
                    for (k, &r) in g.rates_bps_hz.iter().enumerate() {
                        keep(m, n * users + k, row[k].clone(), r, 1.0 / slots as f64)?;
                    }
                }
            }
        }
    }
    if !standing.meets_guarantees() {
        let target = Affine::constant(0.0) - shortfall;
        return Ok(ComposedObjective { target, at_expansion: standing.merit() });
    }
    let target = match objective.kind() {
        ObjectiveKind::SumRate | ObjectiveKind::WeightedSumRate => {
            (0..users).fold(Affine::constant(0.0), |sum, k| sum + total(k) * objective.weights()[k])
        }
        ObjectiveKind::ProportionalFairness => {
            let logs = m.vector("ln average", users, Domain::Free);
            for (k, &u) in logs.iter().enumerate() {
                m.add(&format!("ln average {k}"), Constraint::below_log(u, average(k)))?;
            }
            logs.iter().fold(Affine::constant(0.0), |sum, &u| sum + u)
        }
        ObjectiveKind::MaxMin => {
            let low = m.variable("least average", Domain::Free);
            for k in 0..users {
                m.add(&format!("least average {k}"), average(k).at_least(low))?;
            }
            Affine::from(low)
        }
    };
    Ok(ComposedObjective { target, at_expansion: standing.merit() })
}
