//! The power block on an objective other than the letter's sum rate (MODEL.md §9): a
//! minorise–maximise loop on P8's lower bound of every rate, all slots in one conic problem.

use starris_channel::{
    Block, BlockControl, BlockEvent, BlockStep, Objective, Standing, Termination, sic_rates_bps_hz,
};
use starris_conic::{Affine, Constraint, Domain, Model, Settings, compose_objective};

use crate::algorithm::{checked_gains_in_order, feasible_map};
use crate::error::PowerError;
use crate::kkt::psi_of;
use crate::outcome::{ObjectivePower, ObjectivePowerStep, SlotPowerInput};
use crate::settings::PowerSettings;

/// The slots' powers in decoding-order positions, with their gains in the same positions.
struct Flight<'a> {
    inputs: &'a [SlotPowerInput<'a>],
    gains: Vec<Vec<f64>>,
}

impl Flight<'_> {
    /// R_kn `[slot][user]` at powers `[slot][position]`.
    fn rates(&self, powers: &[Vec<f64>]) -> Result<Vec<Vec<f64>>, PowerError> {
        self.inputs
            .iter()
            .zip(powers)
            .map(|(input, p)| {
                Ok(sic_rates_bps_hz(input.gains, &by_user(input, p), input.order, input.noise)?)
            })
            .collect()
    }
}

/// Powers in decoding-order positions back to user indices.
fn by_user(input: &SlotPowerInput<'_>, in_order: &[f64]) -> Vec<f64> {
    let mut powers = vec![0.0; in_order.len()];
    for (position, &user) in input.order.as_slice().iter().enumerate() {
        powers[user] = in_order[position];
    }
    powers
}

/// Maximises `objective` over the powers of every slot (each slot's budget and power order
/// 7g, 7i held; gains and orders fixed) from the inputs' starts. Each step solves P8's lower
/// bound of every rate (letter eq. 21, which is tight at the current powers) composed with the
/// objective, so the exact standing cannot fall below the bound's; the step's direction is then
/// followed further while that gains, and a step is kept only when the exact standing improves
/// ([`Standing::at_least`]). The stop flag is checked before each step, and each step is
/// reported.
pub(crate) fn optimise_objective(
    inputs: &[SlotPowerInput<'_>],
    objective: &Objective,
    settings: &PowerSettings,
    control: &BlockControl<'_>,
) -> Result<ObjectivePower, PowerError> {
    let gains = inputs.iter().map(checked_gains_in_order).collect::<Result<Vec<_>, _>>()?;
    let flight = Flight { inputs, gains };
    let mut powers: Vec<Vec<f64>> = inputs
        .iter()
        .map(|input| input.order.as_slice().iter().map(|&u| input.start_w[u]).collect())
        .collect();
    let mut standing = objective.standing(&flight.rates(&powers)?);
    let mut trace = Vec::new();
    let (mut termination, mut solver) = (Termination::IterationLimit, None);
    for step in 1..=settings.max_iterations {
        control.check()?;
        let solved = solve_bound(&flight, &powers, objective, &standing, settings)?;
        let max_steps = settings.max_iterations;
        control
            .report(BlockEvent { block: Block::Power, step: BlockStep::Step { step, max_steps } });
        let (candidate, status) = match solved {
            Ok(found) => found,
            Err(status) => {
                trace.push(ObjectivePowerStep {
                    value: f64::NAN,
                    shortfall_bps_hz: f64::NAN,
                    status,
                    accepted: false,
                });
                (termination, solver) = (Termination::SolverTrouble, Some(status));
                break;
            }
        };
        let (candidate, next) = extrapolated(&flight, objective, &powers, candidate)?;
        let accepted = next.at_least(&standing) && candidate != powers;
        let gained = accepted && gains_enough(objective, &standing, &next, settings);
        trace.push(ObjectivePowerStep {
            value: next.value,
            shortfall_bps_hz: next.shortfall_bps_hz,
            status,
            accepted,
        });
        if accepted {
            (powers, standing) = (candidate, next);
        }
        if !gained {
            termination = Termination::Converged;
            break;
        }
    }
    let powers_w = inputs.iter().zip(&powers).map(|(input, p)| by_user(input, p)).collect();
    Ok(ObjectivePower { powers_w, standing, termination, solver, trace })
}

/// The best of `from` + t (`step` − `from`), t = 1, 2, 4, …, each slot mapped into its feasible
/// set, by the exact standing: an MM step moves little where its bound is tight and curved, so
/// its direction is followed further while that gains.
fn extrapolated(
    flight: &Flight<'_>,
    objective: &Objective,
    from: &[Vec<f64>],
    step: Vec<Vec<f64>>,
) -> Result<(Vec<Vec<f64>>, Standing), PowerError> {
    let mut best_standing = objective.standing(&flight.rates(&step)?);
    let mut best = step;
    let direction: Vec<Vec<f64>> = best
        .iter()
        .zip(from)
        .map(|(to, at)| to.iter().zip(at).map(|(b, a)| b - a).collect())
        .collect();
    let mut t = 2.0;
    while t <= 1024.0 {
        let moved: Vec<Vec<f64>> = from
            .iter()
            .zip(&direction)
            .zip(flight.inputs)
            .map(|((at, d), input)| {
                let p: Vec<f64> = at.iter().zip(d).map(|(a, d)| a + t * d).collect();
                feasible_map(&p, input.max_power_w)
            })
            .collect();
        let standing = objective.standing(&flight.rates(&moved)?);
        let better = standing.at_least(&best_standing)
            && (standing.shortfall_bps_hz < best_standing.shortfall_bps_hz
                || standing.value > best_standing.value);
        if !better || moved == best {
            break;
        }
        (best, best_standing) = (moved, standing);
        t *= 2.0;
    }
    Ok((best, best_standing))
}

/// Whether `next` gained more than the relative tolerance over `before`.
fn gains_enough(
    objective: &Objective,
    before: &Standing,
    next: &Standing,
    settings: &PowerSettings,
) -> bool {
    let tolerance = settings.objective_relative_tolerance;
    before.shortfall_bps_hz - next.shortfall_bps_hz > tolerance * before.shortfall_bps_hz
        || next.value - before.value
            > tolerance * objective.convergence_scale(before.value).max(1e-300)
}

/// Each slot's ψ variables (in order positions) and P8's lower bound of every rate,
/// `[slot][user]`, affine in the slot's ψ and log variables (letter eq. 21).
type BoundRates = (Vec<Vec<starris_conic::Var>>, Vec<Vec<Affine>>);

fn bound_rates(
    model: &mut Model,
    flight: &Flight<'_>,
    powers: &[Vec<f64>],
) -> Result<BoundRates, PowerError> {
    let slots = flight.inputs.len();
    let users = flight.gains.first().map_or(0, Vec::len);
    let mut psi_vars = Vec::with_capacity(slots);
    // rate[n][k]: the lower bound of R_kn, affine in this slot's ψ and log variables.
    let mut rate: Vec<Vec<Affine>> = vec![vec![Affine::constant(0.0); users]; slots];
    for (n, input) in flight.inputs.iter().enumerate() {
        let g = &flight.gains[n];
        let psi0 = psi_of(&powers[n]);
        let psi = model.vector(&format!("psi {n}"), users, Domain::Free);
        let t = model.vector(&format!("t {n}"), users, Domain::Free);
        model.add(&format!("budget {n}"), psi[0].at_most(input.max_power_w))?;
        let at = |j: usize| if j < users { Affine::from(psi[j]) } else { Affine::constant(0.0) };
        for i in 0..users {
            let order_row = at(i) - at(i + 1) * 2.0 + at(i + 2);
            model.add(&format!("order {n} {i}"), order_row.at_least(0.0))?;
            let inside = psi[i] * g[i] + input.noise;
            model.add(&format!("log {n} {i}"), Constraint::below_log(t[i], inside))?;
            // log2(g ψ_{i+1} + σ²) is concave: its tangent at ψ⁰ bounds it from above.
            let next0 = psi0.get(i + 1).copied().unwrap_or(0.0);
            let at0 = g[i] * next0 + input.noise;
            let slope = std::f64::consts::LOG2_E * g[i] / at0;
            let bound = Affine::from(t[i]) * std::f64::consts::LOG2_E
                - (at(i + 1) - next0) * slope
                - at0.log2();
            rate[n][input.order.as_slice()[i]] = bound;
        }
        psi_vars.push(psi);
    }
    Ok((psi_vars, rate))
}

/// A step's new powers (made exactly feasible) with the conic status, or the status of a
/// problem not solved.
type Step = Result<(Vec<Vec<f64>>, starris_conic::Status), starris_conic::Status>;

/// One step: the objective over P8's lower bounds of the rates, expanded at `powers`.
fn solve_bound(
    flight: &Flight<'_>,
    powers: &[Vec<f64>],
    objective: &Objective,
    standing: &Standing,
    settings: &PowerSettings,
) -> Result<Step, PowerError> {
    let slots = flight.inputs.len();
    let users = objective.weights().len();
    let mut model = Model::new();
    let (psi_vars, rate) = bound_rates(&mut model, flight, powers)?;
    let composed = compose_objective(&mut model, objective, standing, &rate)?;
    model.maximise(composed.target)?;
    let solution = model.solve(&Settings::with_tolerance(settings.solver_tolerance))?;
    if !solution.status.is_solved() {
        return Ok(Err(solution.status));
    }
    let mut next = Vec::with_capacity(slots);
    for (n, psi) in psi_vars.iter().enumerate() {
        let psi: Vec<f64> = psi.iter().map(|&v| solution.value(v)).collect::<Result<_, _>>()?;
        let p: Vec<f64> =
            (0..users).map(|i| psi[i] - psi.get(i + 1).copied().unwrap_or(0.0)).collect();
        next.push(feasible_map(&p, flight.inputs[n].max_power_w));
    }
    Ok(Ok((next, solution.status)))
}
