//! Algorithm 2: the SCA loop on P6 with a trust region, every step judged by the exact sum rate.

use starris_channel::{
    Block, BlockControl, BlockEvent, BlockInput, BlockOutcome, BlockStep, ChannelModel, Objective,
    SlotDecision, Standing, Termination, ValidScenario, evaluate_rates, trajectory_violation,
};
use starris_conic::{Affine, Constraint, Domain, Model, Settings, Status, Var, compose_objective};

use crate::bounds::{Exponents, GainModel, GainSlopes};
use crate::error::TrajectoryError;
use crate::outcome::{StepOutcome, TrajectoryReport, TrajectoryStep};
use crate::settings::TrajectorySettings;

/// Where a trajectory stands on `objective` (for the letter's, its value is Σ_n Σ_k R_kn), and
/// its rates `[slot][user]`.
fn exact_standing(
    model: &ChannelModel,
    objective: &Objective,
    decisions: &[SlotDecision],
    trajectory_m: &[[f64; 2]],
) -> Result<(Standing, Vec<Vec<f64>>), TrajectoryError> {
    let rates = evaluate_rates(model, trajectory_m, decisions)?.rate_bps_hz;
    Ok((objective.standing(&rates), rates))
}

/// The decisions with every slot's coefficients following the UAV from `from_m` to `to_m`.
fn following(
    s: &ValidScenario,
    decisions: &[SlotDecision],
    from_m: &[[f64; 2]],
    to_m: &[[f64; 2]],
) -> Vec<SlotDecision> {
    decisions
        .iter()
        .enumerate()
        .map(|(n, d)| SlotDecision {
            coefficients: d.coefficients.following_uav(s, from_m[n], to_m[n]),
            ..d.clone()
        })
        .collect()
}

/// The decisions re-sorted for a candidate trajectory: every slot whose exact gains break its
/// decoding order gets the order of its gains, and its powers (the same values) re-assigned
/// non-increasing along the new order so that (7i) still holds. Returns them and how many
/// slots changed.
fn resorted(
    model: &ChannelModel,
    decisions: &[SlotDecision],
    trajectory_m: &[[f64; 2]],
) -> Result<(Vec<SlotDecision>, usize), TrajectoryError> {
    let mut out = decisions.to_vec();
    let mut changed = 0;
    for (n, decision) in out.iter_mut().enumerate() {
        let gains = model.slot(n, trajectory_m[n])?.gains(&decision.coefficients)?;
        changed += usize::from(decision.resort_to_gains(&gains));
    }
    Ok((out, changed))
}

/// Checks the start of Algorithm 2 (its lengths are the input's own check) and returns where it
/// stands, and its rates.
fn check_start(
    model: &ChannelModel,
    objective: &Objective,
    decisions: &[SlotDecision],
    start_m: &[[f64; 2]],
) -> Result<(Standing, Vec<Vec<f64>>), TrajectoryError> {
    let s = model.scenario();
    for (index, value) in start_m.iter().flatten().enumerate() {
        if !value.is_finite() {
            return Err(TrajectoryError::NotFinite { field: "trajectory_m", index, value: *value });
        }
    }
    let v = trajectory_violation(s, start_m);
    for (what, violation_m) in
        [("endpoints (7b)", v.endpoints_m), ("step length (7c)", v.step_m), ("side", v.side_m)]
    {
        if violation_m > 1e-9 {
            return Err(TrajectoryError::InfeasibleStart { what, violation_m });
        }
    }
    // The rates first, so that bad powers, orders or coefficients get the channel model's error.
    let initial = exact_standing(model, objective, decisions, start_m)?;
    for (slot, decision) in decisions.iter().enumerate() {
        let gains = model.slot(slot, start_m[slot])?.gains(&decision.coefficients)?;
        let violation = decision.order.gain_order_violation(&gains);
        if violation > 0.0 {
            return Err(TrajectoryError::GainOrder { slot, violation });
        }
    }
    Ok(initial)
}

/// The data P6 needs for one free slot, evaluated at the expansion point.
struct SlotExpansion {
    /// l⁰, the UAV–surface distance.
    l0_m: f64,
    /// j⁰_k, the UAV–user distances.
    j0_m: Vec<f64>,
    /// Per user: (W, L, J, S⁰).
    terms: Vec<(f64, f64, f64, f64)>,
}

fn expand_slot(
    model: &ChannelModel,
    decision: &SlotDecision,
    slot: usize,
    q_m: [f64; 2],
) -> Result<SlotExpansion, TrajectoryError> {
    let s = model.scenario();
    let (o1, o2) = (s.exponents().uav_user, s.exponents().uav_surface);
    let e = Exponents { uav_user: o1, uav_surface: o2 };
    let channel = model.slot(slot, q_m)?;
    let combined = channel.combined(&decision.coefficients)?;
    let l0_m = starris_channel::geometry::uav_surface_distance_m(s, q_m);
    let j0_m: Vec<f64> =
        (0..s.users()).map(|k| starris_channel::geometry::uav_user_distance_m(s, q_m, k)).collect();
    let noise = model.noise_power();
    let pi = decision.order.as_slice();
    let mut after = vec![0.0; s.users()]; // Σ of the powers decoded after each user.
    let mut running = 0.0;
    for &k in pi.iter().rev() {
        after[k] = running;
        running += decision.powers_w[k];
    }
    let terms = (0..s.users())
        .map(|k| {
            let a = (combined[k] - channel.direct[k]) * l0_m.powf(o2 / 2.0);
            let b = channel.direct[k] * j0_m[k].powf(o1 / 2.0);
            let gain_model = GainModel {
                cascade: a.norm_sqr(),
                cross: 2.0 * (a * b.conj()).re,
                direct: b.norm_sqr(),
            };
            let s0 = combined[k].norm_sqr() / noise;
            let GainSlopes { l: l_slope, j: j_slope } = gain_model.slopes(e, l0_m, j0_m[k]);
            // ∂R/∂S for R = log2(1 + p / (a + σ²/S)), in the noise-normalised S (letter's W).
            // A user with no channel at all (no direct link, no surface) has rate 0 wherever the
            // UAV is: its term is constant, with no slope.
            let w = if s0 > 0.0 {
                let (p, x) = (decision.powers_w[k], 1.0 / s0);
                p / std::f64::consts::LN_2 / ((after[k] + x) * (after[k] + p + x) * s0 * s0)
            } else {
                0.0
            };
            (w, l_slope / noise, j_slope / noise, s0)
        })
        .collect();
    Ok(SlotExpansion { l0_m, j0_m, terms })
}

/// A P6 outcome: the candidate trajectory and the surrogate's predicted gain, or the status of
/// a solve that failed.
enum P6 {
    Solved { candidate_m: Vec<[f64; 2]>, predicted_bps_hz: f64 },
    Unsolved(Status),
}

/// P6 at the search's point with trust radius `radius_m`; on an objective other than the
/// letter's, P6's linear gains of the rates composed with it ([`compose`]).
fn solve_p6(
    model: &ChannelModel,
    objective: &Objective,
    search: &Search,
    radius_m: f64,
    settings: &TrajectorySettings,
) -> Result<P6, TrajectoryError> {
    let (decisions, current_m) = (&search.held[..], &search.current[..]);
    let composing = !objective.is_letters();
    let mut gains: Vec<Option<Vec<Affine>>> = vec![None; current_m.len() - 1];
    let s: &ValidScenario = model.scenario();
    let slots = s.slots();
    let (omega_r, z_r, altitude) = (s.surface_position_m(), s.surface_height_m(), s.altitude_m());
    let mut m = Model::new();
    // q_n for the free points 1…N−1; q_0 and q_N are the fixed endpoints.
    let free: Vec<[Var; 2]> = (1..slots)
        .map(|n| {
            [m.variable(&format!("x{n}"), Domain::Free), m.variable(&format!("y{n}"), Domain::Free)]
        })
        .collect();
    let point = |n: usize| -> [Affine; 2] {
        if n == 0 || n == slots {
            [Affine::constant(current_m[n][0]), Affine::constant(current_m[n][1])]
        } else {
            [free[n - 1][0].into(), free[n - 1][1].into()]
        }
    };
    for n in 0..slots {
        let ([x0, y0], [x1, y1]) = (point(n), point(n + 1));
        m.add(
            &format!("step {n} (7c)"),
            Constraint::norm_at_most(vec![x1 - x0, y1 - y0], s.max_step_m() - settings.margin_m),
        )?;
    }
    let mut target = Affine::constant(0.0);
    for n in 1..slots {
        let q0 = current_m[n];
        let [x, y] = [free[n - 1][0], free[n - 1][1]];
        let expansion = expand_slot(model, &decisions[n], n, q0)?;
        m.add(
            &format!("trust {n}"),
            Constraint::norm_at_most(vec![x - q0[0], y - q0[1]], radius_m),
        )?;
        if s.stay_on_reflection_side() {
            m.add(&format!("side {n}"), x.at_least(omega_r[0] + settings.margin_m))?;
        }
        // l_n ≥ ‖(q_n − ω_R, H − z_R)‖ through ‖v‖² ≤ 2 l⁰ l − (l⁰)² (letter eq. 20d), capped
        // by the farthest point of the trust region so that P6 stays bounded when L < 0.
        let l = m.variable(&format!("l{n}"), Domain::Free);
        let l0 = expansion.l0_m;
        m.add(
            &format!("l {n}"),
            Constraint::hyperbolic(
                2.0 * l0,
                l - l0 / 2.0,
                vec![x - omega_r[0], y - omega_r[1], Affine::constant(altitude - z_r)],
            ),
        )?;
        let far = starris_channel::distance(q0, omega_r) + radius_m;
        m.add(&format!("l cap {n}"), l.at_most((far * far + (altitude - z_r).powi(2)).sqrt()))?;
        let mut tangents = Vec::with_capacity(s.users());
        for k in 0..s.users() {
            let j = m.variable(&format!("j{n},{k}"), Domain::Free);
            let j0 = expansion.j0_m[k];
            let omega_k = s.user_position_m(k);
            m.add(
                &format!("j {n},{k}"),
                Constraint::hyperbolic(
                    2.0 * j0,
                    j - j0 / 2.0,
                    vec![x - omega_k[0], y - omega_k[1], Affine::constant(altitude)],
                ),
            )?;
            let far = starris_channel::distance(q0, omega_k) + radius_m;
            m.add(&format!("j cap {n},{k}"), j.at_most((far * far + altitude * altitude).sqrt()))?;
            let (w, l_slope, j_slope, s0) = expansion.terms[k];
            // The rate's tangent (letter eq. 16, with the factor W the printed P6 drops).
            target = target + (l - l0) * (-w * l_slope) + (j - j0) * (-w * j_slope);
            if composing {
                let row = gains[n].get_or_insert_with(Vec::new);
                row.push((l - l0) * (-w * l_slope) + (j - j0) * (-w * j_slope));
            }
            // O_kn, the linearised gain (eq. 17), for the order constraints (20c).
            tangents.push(Affine::constant(s0) - (l - l0) * l_slope - (j - j0) * j_slope);
        }
        let pi = decisions[n].order.as_slice();
        for pair in pi.windows(2) {
            m.add(
                &format!("order {n},{}", pair[0]),
                (tangents[pair[1]].clone() - tangents[pair[0]].clone()).at_least(0.0),
            )?;
        }
    }
    solve_composed(m, target, (objective, search, &gains), &free, settings)
}

/// Maximises P6's `target` (the letter's objective), or on another objective the objective
/// composed with the rates R⁰_kn + ΔR_kn (`gains` the ΔR_kn of the free slots; slot 0, at the
/// fixed start, is held), and reads the candidate trajectory.
fn solve_composed(
    mut m: Model,
    mut target: Affine,
    (objective, search, gains): (&Objective, &Search, &[Option<Vec<Affine>>]),
    free: &[[Var; 2]],
    settings: &TrajectorySettings,
) -> Result<P6, TrajectoryError> {
    let current_m = &search.current;
    let slots = current_m.len() - 1;
    let at_expansion = if !objective.is_letters() {
        let rates: Vec<Vec<Affine>> = search
            .rates
            .iter()
            .zip(gains)
            .map(|(held, delta)| match delta {
                Some(delta) => held.iter().zip(delta).map(|(&r, d)| d.clone() + r).collect(),
                None => held.iter().map(|&r| Affine::constant(r)).collect(),
            })
            .collect();
        let composed = compose_objective(&mut m, objective, &search.standing, &rates)?;
        target = composed.target;
        composed.at_expansion
    } else {
        0.0
    };
    m.maximise(target)?;
    let solution = m.solve(&Settings::with_tolerance(settings.solver_tolerance))?;
    if !solution.status.is_solved() {
        return Ok(P6::Unsolved(solution.status));
    }
    let mut candidate = current_m.to_vec();
    for n in 1..slots {
        candidate[n] = [solution.value(free[n - 1][0])?, solution.value(free[n - 1][1])?];
    }
    // The letter's objective is the linear gain Σ −W (L (l − l⁰) + J (j − j⁰)) itself.
    Ok(P6::Solved { candidate_m: candidate, predicted_bps_hz: solution.objective - at_expansion })
}

/// Pulls a candidate back along the segment to the (feasible) current trajectory until it
/// meets P4's convex constraints exactly; the feasible part of the segment is an interval
/// containing the current point, found by bisection.
fn repair(s: &ValidScenario, current_m: &[[f64; 2]], candidate_m: Vec<[f64; 2]>) -> Vec<[f64; 2]> {
    let at = |t: f64| -> Vec<[f64; 2]> {
        current_m
            .iter()
            .zip(&candidate_m)
            .map(|(a, b)| [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])])
            .collect()
    };
    let ok = |q: &[[f64; 2]]| {
        let v = trajectory_violation(s, q);
        v.step_m == 0.0 && v.side_m == 0.0
    };
    if ok(&candidate_m) {
        return candidate_m;
    }
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if ok(&at(mid)) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    at(lo)
}

/// Where Algorithm 2 is: the current trajectory, its decisions, where it stands on the
/// objective and its rates, the trust radius, and the steps so far.
struct Search {
    current: Vec<[f64; 2]>,
    held: Vec<SlotDecision>,
    standing: Standing,
    rates: Vec<Vec<f64>>,
    radius_m: f64,
    trace: Vec<TrajectoryStep>,
}

impl Search {
    /// After a rejected or failed step: the radius halves; true when it fell below its floor.
    fn shrink(&mut self, settings: &TrajectorySettings) -> bool {
        self.radius_m *= 0.5;
        self.radius_m < settings.min_trust_radius_m
    }
}

/// Algorithm 2 from the input (`crate::TrajectoryOptimiser`'s block), the stop flag checked
/// before each P6 and each step reported.
pub(crate) fn algorithm_2(
    settings: &TrajectorySettings,
    input: &BlockInput<'_>,
    control: &BlockControl<'_>,
) -> Result<BlockOutcome<TrajectoryReport>, TrajectoryError> {
    let model = input.model;
    let (standing, rates) =
        check_start(model, input.objective, input.decisions, input.trajectory_m)?;
    let initial = standing.merit();
    let mut search = Search {
        current: input.trajectory_m.to_vec(),
        held: input.decisions.to_vec(),
        standing,
        rates,
        radius_m: settings.initial_trust_radius_m,
        trace: Vec::new(),
    };
    let mut termination = Termination::IterationLimit;
    for step in 1..=settings.max_iterations {
        control.check()?;
        let end = one_step(model, input.objective, settings, &mut search)?;
        control.report(BlockEvent {
            block: Block::Trajectory,
            step: BlockStep::Step { step, max_steps: settings.max_iterations },
        });
        if let Some(end) = end {
            termination = end;
            break;
        }
    }
    let Search { current, held, standing, trace, .. } = search;
    Ok(BlockOutcome {
        trajectory_m: current,
        decisions: held,
        report: TrajectoryReport {
            initial_objective_bps_hz: initial,
            objective_bps_hz: standing.merit(),
            termination,
            trace,
        },
    })
}

/// One P6 step of Algorithm 2: the candidate repaired, its coefficients following the UAV (or
/// held), its orders re-sorted, then accepted only if the exact standing does not fall (for the
/// letter's objective: the sum rate does not decrease). On acceptance the radius doubles when
/// the step realised at least half its predicted gain; on rejection it halves. Returns how the
/// algorithm ends, if it does at this step.
fn one_step(
    model: &ChannelModel,
    objective: &Objective,
    settings: &TrajectorySettings,
    search: &mut Search,
) -> Result<Option<Termination>, TrajectoryError> {
    let radius = search.radius_m;
    let (candidate, predicted) = match solve_p6(model, objective, search, radius, settings)? {
        P6::Solved { candidate_m, predicted_bps_hz } => (candidate_m, predicted_bps_hz),
        P6::Unsolved(solver_status) => {
            search.trace.push(TrajectoryStep {
                trust_radius_m: radius,
                surrogate_bps_hz: f64::NAN,
                exact_bps_hz: f64::NAN,
                resorted_slots: 0,
                outcome: StepOutcome::SolverFailed(solver_status),
            });
            return Ok(search.shrink(settings).then_some(Termination::TrustRegionFloor));
        }
    };
    let candidate = repair(model.scenario(), &search.current, candidate);
    let moved = if settings.coefficients_follow_uav {
        following(model.scenario(), &search.held, &search.current, &candidate)
    } else {
        search.held.clone()
    };
    let (candidate_decisions, resorted_slots) = resorted(model, &moved, &candidate)?;
    let (standing, rates) = exact_standing(model, objective, &candidate_decisions, &candidate)?;
    let outcome = if standing.at_least(&search.standing) {
        StepOutcome::Accepted
    } else {
        StepOutcome::ObjectiveDecreased
    };
    let (before, exact) = (search.standing.merit(), standing.merit());
    search.trace.push(TrajectoryStep {
        trust_radius_m: radius,
        surrogate_bps_hz: before + predicted,
        exact_bps_hz: exact,
        resorted_slots,
        outcome,
    });
    if outcome != StepOutcome::Accepted {
        return Ok(search.shrink(settings).then_some(Termination::TrustRegionFloor));
    }
    let improvement = exact - before;
    (search.current, search.standing, search.rates, search.held) =
        (candidate, standing, rates, candidate_decisions);
    let scale = objective.convergence_scale(exact).max(1.0);
    if improvement <= settings.relative_tolerance * scale {
        return Ok(Some(Termination::Converged));
    }
    if improvement >= 0.5 * predicted {
        search.radius_m = (2.0 * radius).min(settings.max_trust_radius_m);
    }
    Ok(None)
}
