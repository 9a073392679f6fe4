//! Algorithm 1 for one slot (SCA on the Taylor point, SROCR on the rank, the rank-one polish),
//! the three surface kinds, and the choice of beamformer.

use std::time::Instant;

use starris_channel::{
    BlockControl, Complex64, PerSide, Side, SlotCoefficients, SlotDecision, SurfaceKind,
    Termination, sic_rates_bps_hz,
};
use starris_conic::c64;

use crate::error::SrocrError;
use crate::extract::{coefficients_from, principal};
use crate::gradient::{AscentLimits, Parametrisation, polish};
use crate::outcome::{
    AscentStep, BeamformingStatus, SlotBeamforming, SlotBeamformingInput, SrocrStep,
};
use crate::p3::{Diagonal, P3, P3Input, P3Shape, P3Solution, P3User, solve};
use crate::settings::{BeamformingMethod, BeamformingSettings};
use crate::slot::{Rounded, Run, best_rounding, exact};

/// Which elements each side's matrix covers, and its diagonal rule.
struct Layout {
    /// Active element indices per side (into the side's coefficient vector).
    active: PerSide<Vec<usize>>,
    diagonal: Diagonal,
    /// Element count per side.
    elements: usize,
}

impl Layout {
    /// The `gradient` ascent's variables over the same feasible set.
    fn parametrisation(&self) -> Parametrisation {
        match self.diagonal {
            Diagonal::Coupled => Parametrisation::Split,
            Diagonal::Unit => Parametrisation::Unit {
                active: PerSide::from_fn(|side| {
                    let mut on = vec![false; self.elements];
                    for &m in &self.active[side] {
                        on[m] = true;
                    }
                    on
                }),
            },
        }
    }
}

/// `rank_one_polish`: the `gradient` ascent over a layout's feasible set with the settings'
/// ascent limits, in the order of its start (re-sorted there) and again in the order of its end
/// while that differs (up to [`ORDER_ROUNDS`] ascents).
struct Polisher<'a> {
    parametrisation: Parametrisation,
    limits: AscentLimits,
    /// P3's order and powers.
    p3: &'a SlotDecision,
    /// What P3 maximises.
    shape: &'a P3Shape,
}

/// Ascents of one polish at most: each in the order its start's gains give.
const ORDER_ROUNDS: usize = 3;

/// A polished point: its coefficients, exact rate (order re-sorted) and gains, and P3's
/// objective with it as the Taylor point (the SIC rate in P3's order).
struct Polished {
    coefficients: SlotCoefficients,
    rate: f64,
    gains: Vec<f64>,
    at_taylor_bps_hz: f64,
    /// Whether its gains follow P3's order (7h).
    keeps_order: bool,
}

impl<'a> Polisher<'a> {
    fn new(
        in_force: &'a SlotDecision,
        shape: &'a P3Shape,
        layout: &Layout,
        s: &BeamformingSettings,
    ) -> Polisher<'a> {
        Polisher {
            shape,
            parametrisation: layout.parametrisation(),
            limits: AscentLimits {
                relative_tolerance: s.gradient_tolerance,
                max_iterations: s.gradient_max_iterations,
            },
            p3: in_force,
        }
    }

    /// The ascent from `from` (never below it), its iterations appended to `ascent`.
    fn run(
        &self,
        outer: &SlotBeamformingInput<'_>,
        from: &SlotCoefficients,
        ascent: &mut Vec<AscentStep>,
    ) -> Result<Polished, SrocrError> {
        let (mut rate, mut decision) = exact(outer, from)?;
        for _ in 0..ORDER_ROUNDS {
            let input = SlotBeamformingInput::from_decision(
                outer.channel,
                outer.kind,
                &decision,
                outer.noise,
            )
            .with_objective(outer.objective);
            let found =
                polish(&input, &self.parametrisation, &decision.coefficients, self.limits, ascent)?;
            let (found_rate, found_decision) = exact(outer, &found.coefficients)?;
            if found_rate <= rate {
                break;
            }
            let same_order = found_decision.order == decision.order;
            (rate, decision) = (found_rate, found_decision);
            if same_order {
                break;
            }
        }
        let gains = outer.channel.gains(&decision.coefficients)?;
        let p3 = self.p3;
        let at_taylor = sic_rates_bps_hz(&gains, &p3.powers_w, &p3.order, outer.noise)?;
        Ok(Polished {
            at_taylor_bps_hz: self.shape.value(&at_taylor),
            keeps_order: p3.order.gain_order_violation(&gains) <= 0.0,
            coefficients: decision.coefficients,
            rate,
            gains,
        })
    }
}

/// When P3's objective has settled: it changed by at most the slack since the previous solve,
/// or, after a polish, it found at most the slack more than the polished point.
struct Settling {
    previous_bps_hz: f64,
    floor_bps_hz: Option<f64>,
}

impl Settling {
    fn settled(&mut self, objective_bps_hz: f64, slack: f64) -> bool {
        let settled = match self.floor_bps_hz.take() {
            Some(floor) => objective_bps_hz <= floor + slack,
            None => (objective_bps_hz - self.previous_bps_hz).abs() <= slack,
        };
        self.previous_bps_hz = objective_bps_hz;
        settled
    }
}

/// The next Taylor point from these gains; users on a side without a matrix keep their start
/// gain (their direct link, constant in P3).
fn set_taylor(taylor: &mut [f64], gains: &[f64], sizes: PerSide<usize>, users: &[P3User]) {
    for (k, gain) in gains.iter().enumerate() {
        if sizes[users[k].side] > 0 {
            taylor[k] = gain.max(f64::MIN_POSITIVE);
        }
    }
}

/// The beamformer of `s` on one slot (`crate::Beamformer::optimise_slot`), the stop flag
/// checked before each SDP of Algorithm 1.
pub(crate) fn optimise_slot(
    s: &BeamformingSettings,
    input: &SlotBeamformingInput<'_>,
    control: &BlockControl<'_>,
) -> Result<SlotBeamforming, SrocrError> {
    let started = Instant::now();
    let users = input.order.len();
    for (field, got) in
        [("powers_w", input.powers_w.len()), ("channel", input.channel.direct.len())]
    {
        if got != users {
            return Err(SrocrError::Length { field, got, expected: users });
        }
    }
    let (before, start_decision) = exact(input, input.start)?;
    let run = match (input.kind, s.method) {
        (SurfaceKind::NoSurface, _) => None,
        (_, BeamformingMethod::Srocr) => Some(srocr(s, input, before, control)?),
        (_, BeamformingMethod::Aligned) => Some(crate::aligned::run(input, before)?),
        (_, BeamformingMethod::Gradient) => {
            let limits = AscentLimits {
                relative_tolerance: s.gradient_tolerance,
                max_iterations: s.gradient_max_iterations,
            };
            Some(crate::gradient::run(input, before, limits)?)
        }
    };
    let Some(run) = run else {
        return Ok(SlotBeamforming {
            coefficients: input.start.clone(),
            decision: start_decision,
            exact_before_bps_hz: before,
            exact_after_bps_hz: before,
            sdp_objective_bps_hz: f64::NAN,
            alpha: PerSide::both(f64::NAN),
            rank_ratio: PerSide::both(f64::NAN),
            iterations: 0,
            status: BeamformingStatus {
                beamformer: s.method,
                termination: Termination::NothingToOptimise,
                solver: None,
            },
            fell_back: false,
            time: started.elapsed(),
            trace: Vec::new(),
            ascent: Vec::new(),
        });
    };
    // `improved` means an extracted point beat a floor of at least the start's rate.
    let (coefficients, after, decision) = if run.improved {
        let (rate, decision) = exact(input, &run.best)?;
        (run.best, rate, decision)
    } else {
        (input.start.clone(), before, start_decision)
    };
    Ok(SlotBeamforming {
        fell_back: !run.improved,
        coefficients,
        decision,
        exact_before_bps_hz: before,
        exact_after_bps_hz: after,
        sdp_objective_bps_hz: run.sdp_objective,
        alpha: run.alpha,
        rank_ratio: run.rank_ratio,
        iterations: run.trace.len() + run.ascent.len(),
        status: BeamformingStatus {
            beamformer: s.method,
            termination: run.termination,
            solver: run.solver,
        },
        time: started.elapsed(),
        trace: run.trace,
        ascent: run.ascent,
    })
}

/// Algorithm 1 for the slot's surface kind (not `NoSurface`).
fn srocr(
    s: &BeamformingSettings,
    input: &SlotBeamformingInput<'_>,
    before: f64,
    control: &BlockControl<'_>,
) -> Result<Run, SrocrError> {
    let elements = input.start.reflection.len();
    let all: Vec<usize> = (0..elements).collect();
    let every_element =
        |diagonal| Layout { active: PerSide::both(all.clone()), diagonal, elements };
    match input.kind {
        SurfaceKind::NoSurface | SurfaceKind::EnergySplitting => {
            run(s, input, &every_element(Diagonal::Coupled), input.start, before, control)
        }
        SurfaceKind::ConventionalPair => {
            run(s, input, &every_element(Diagonal::Unit), input.start, before, control)
        }
        SurfaceKind::ModeSelection => {
            let split = every_element(Diagonal::Coupled);
            let relaxed = run(s, input, &split, input.start, f64::NEG_INFINITY, control)?;
            let Rounded { coefficients: rounded, rate: rounded_rate, to_reflection } =
                best_rounding(input, &relaxed.best)?;
            let active = PerSide {
                reflection: (0..elements).filter(|&m| to_reflection[m]).collect(),
                transmission: (0..elements).filter(|&m| !to_reflection[m]).collect(),
            };
            let layout = Layout { active, diagonal: Diagonal::Unit, elements };
            let mut phases = run(s, input, &layout, &rounded, rounded_rate.max(before), control)?;
            phases.trace.splice(0..0, relaxed.trace);
            phases.ascent.splice(0..0, relaxed.ascent);
            if !phases.improved && rounded_rate > before {
                (phases.best, phases.improved) = (rounded, true);
            }
            Ok(phases)
        }
    }
}

/// One SROCR run from `start` over `layout`, keeping the best extracted point whose exact
/// rate beats `floor`.
fn run(
    s: &BeamformingSettings,
    input: &SlotBeamformingInput<'_>,
    layout: &Layout,
    start: &SlotCoefficients,
    floor: f64,
    control: &BlockControl<'_>,
) -> Result<Run, SrocrError> {
    // The order and powers in force at the start (the caller's unless the start breaks it).
    let (_, in_force) = exact(input, start)?;
    let order = &in_force.order;
    let Lifting { auxiliary, sizes, users: p3_users } = lifting(input, layout, &in_force);
    let shape = shape_at(input, start, &in_force)?;
    // Users on a side without a matrix see only their direct link (constant in P3).
    let mut taylor: Vec<f64> = input.channel.gains(start)?;
    let mut best = start.clone();
    let mut best_rate = floor;
    let mut improved = false;
    let mut rule = SrocrRule::new(sizes, s);
    let mut sdp_objective = f64::NAN;
    let mut settling = Settling { previous_bps_hz: f64::NAN, floor_bps_hz: None };
    let mut trace = Vec::new();
    let mut ascent = Vec::new();
    let polisher = Polisher::new(&in_force, &shape, layout, s);
    let mut status = (Termination::IterationLimit, None);
    for iteration in 0..s.max_iterations {
        control.check()?;
        let outcome = solve(&P3Input {
            sizes,
            auxiliary,
            diagonal: layout.diagonal,
            users: &p3_users,
            order: order.as_slice(),
            taylor_gains: &taylor,
            srocr: rule.constraints(),
            tolerance: s.solver_tolerance,
            shape: &shape,
        })?;
        let used_alpha = rule.alpha_used();
        let solution = match outcome {
            P3::Solved(solution) => solution,
            P3::Unsolved(conic_status) => {
                trace.push(SrocrStep::unsolved(used_alpha, conic_status));
                match rule.after_unsolved(iteration == 0, s.delta_floor, conic_status) {
                    Some(end) => status = end,
                    None => continue,
                }
                break;
            }
        };
        let Some(candidate) = extract(&solution, (sizes, auxiliary), layout, &mut rule) else {
            status = (Termination::SolverTrouble, Some(starris_conic::Status::NumericalError));
            break;
        };
        let (rate, _) = exact(input, &candidate)?;
        if rate > best_rate {
            (best, best_rate, improved) = (candidate.clone(), rate, true);
        }
        trace.push(SrocrStep {
            alpha: used_alpha,
            status: solution.status,
            sdp_objective_bps_hz: solution.objective_bps_hz,
            rank_ratio: rule.ratio_used(),
            exact_bps_hz: rate,
        });
        sdp_objective = solution.objective_bps_hz;
        set_taylor(&mut taylor, &solution.gains, sizes, &p3_users);
        let rank_one = rule.tighten(s);
        let slack = s.objective_tolerance * sdp_objective.abs().max(1.0);
        if settling.settled(sdp_objective, slack) && rank_one {
            status = (Termination::Converged, None);
            break;
        }
        // The Taylor-point SCA converges linearly on a rank-one point; the ascent takes it to
        // a stationary point of the exact rate in a fraction of one SDP's time.
        if rank_one && s.rank_one_polish {
            let polished = polisher.run(input, &candidate, &mut ascent)?;
            // A gain within the settling slack is no new Taylor point (the SCA is at a fixed
            // point already); otherwise the next SDP has settled when it finds no more than
            // P3's objective at the polished point (the SCA step from there gains nothing).
            if polished.rate > rate + slack {
                set_taylor(&mut taylor, &polished.gains, sizes, &p3_users);
                settling.floor_bps_hz = Some(polished.at_taylor_bps_hz);
                // Centred on a point that breaks P3's order, the constraint would leave P3
                // without a feasible point.
                if polished.keeps_order {
                    rule.recentre(layout, auxiliary, &polished.coefficients);
                }
            }
            if polished.rate > best_rate {
                (best, best_rate, improved) = (polished.coefficients, polished.rate, true);
            }
        }
    }
    let SrocrRule { alpha, ratio, .. } = rule;
    let (termination, solver) = status;
    let plain = Run::without_sdp(best, improved, termination, ascent);
    Ok(Run { sdp_objective, alpha, rank_ratio: ratio, solver, trace, ..plain })
}

/// What P3 maximises from `start` (whose order and powers are `in_force`).
fn shape_at(
    input: &SlotBeamformingInput<'_>,
    start: &SlotCoefficients,
    in_force: &SlotDecision,
) -> Result<P3Shape, SrocrError> {
    Ok(match input.objective {
        None => P3Shape::sum_rate(in_force.powers_w.len()),
        Some(objective) => {
            let gains = input.channel.gains(start)?;
            let rates = sic_rates_bps_hz(&gains, &in_force.powers_w, &in_force.order, input.noise)?;
            P3Shape::of(objective, &rates)
        }
    })
}

/// P3's lifting of one slot: which sides have the auxiliary coordinate t, each side's matrix
/// size (0: no matrix), and the users' lifted rows over the active elements.
struct Lifting {
    auxiliary: PerSide<bool>,
    sizes: PerSide<usize>,
    users: Vec<P3User>,
}

fn lifting(input: &SlotBeamformingInput<'_>, layout: &Layout, in_force: &SlotDecision) -> Lifting {
    let (order, powers_w) = (&in_force.order, &in_force.powers_w[..]);
    let users = order.len();
    let sides = &input.channel.sides;
    // Without a direct link on a side, t would decouple from its elements and keep
    // λ_max/Tr ≤ M/(M + 1), so SROCR could never reach rank one: the side has no t.
    let auxiliary = PerSide::from_fn(|side| {
        (0..users).any(|k| sides[k] == side && input.channel.direct[k].norm_sqr() > 0.0)
    });
    let sizes = PerSide::from_fn(|side| {
        let active = &layout.active[side];
        if active.is_empty() && (layout.diagonal == Diagonal::Unit || !auxiliary[side]) {
            0
        } else {
            active.len() + usize::from(auxiliary[side])
        }
    });
    let mut position = vec![0; users];
    for (i, &k) in order.as_slice().iter().enumerate() {
        position[k] = i;
    }
    let users = (0..users)
        .map(|k| {
            let p = sides[k];
            let lifted = input.channel.lifted(k);
            let mut w: Vec<c64> = layout.active[p].iter().map(|&m| lifted[m].conj()).collect();
            w.push(lifted[lifted.len() - 1].conj());
            let interference_w =
                order.as_slice()[position[k] + 1..].iter().map(|&u| powers_w[u]).sum();
            P3User { side: p, w, power_w: powers_w[k], interference_w }
        })
        .collect();
    Lifting { auxiliary, sizes, users }
}

/// The SROCR constraint per side (MODEL.md §3): α, its step Δ, the last principal direction
/// and rank ratio.
struct SrocrRule {
    sizes: PerSide<usize>,
    alpha: PerSide<f64>,
    delta: PerSide<f64>,
    e_max: PerSide<Vec<c64>>,
    ratio: PerSide<f64>,
    /// The largest α: 1 as the letter writes it; 1 − υ/2 with `rank_one_polish`, which holds
    /// constraints on rank-one sides (at α = 1 P3 has no interior, and α ≥ 1 − υ is rank one).
    alpha_cap: f64,
}

impl SrocrRule {
    fn new(sizes: PerSide<usize>, s: &BeamformingSettings) -> SrocrRule {
        SrocrRule {
            alpha_cap: if s.rank_one_polish { 1.0 - 0.5 * s.rank_tolerance } else { 1.0 },
            sizes,
            alpha: PerSide::both(0.0),
            delta: PerSide::both(f64::NAN),
            e_max: PerSide::default(),
            ratio: PerSide::both(f64::NAN),
        }
    }

    /// The constraint of each side with a matrix and α > 0.
    fn constraints(&self) -> PerSide<Option<(f64, &[c64])>> {
        PerSide::from_fn(|side| {
            let on = self.sizes[side] > 0 && self.alpha[side] > 0.0;
            on.then(|| (self.alpha[side], &self.e_max[side][..]))
        })
    }

    /// λ_max/Tr as the trace records it (NaN for a side without a matrix).
    fn ratio_used(&self) -> PerSide<f64> {
        PerSide::from_fn(|side| if self.sizes[side] > 0 { self.ratio[side] } else { f64::NAN })
    }

    /// α as the trace records it (NaN for a side without a matrix).
    fn alpha_used(&self) -> PerSide<f64> {
        PerSide::from_fn(|side| if self.sizes[side] > 0 { self.alpha[side] } else { f64::NAN })
    }

    /// Centres each side's constraint on `point` (its lifted, normalised e = [u; 1]).
    fn recentre(&mut self, layout: &Layout, auxiliary: PerSide<bool>, point: &SlotCoefficients) {
        for p in Side::BOTH {
            if self.sizes[p] == 0 {
                continue;
            }
            let side = point.side(p);
            let mut e: Vec<c64> = layout.active[p].iter().map(|&m| side[m]).collect();
            if auxiliary[p] {
                e.push(c64::new(1.0, 0.0));
            }
            let norm = e.iter().map(|v| v.norm_sqr()).sum::<f64>().sqrt();
            if norm > 0.0 {
                self.e_max[p] = e.iter().map(|v| v / norm).collect();
            }
        }
    }

    /// After an unsolved P3: the status that ends the run, or `None` once α is loosened.
    fn after_unsolved(
        &mut self,
        first: bool,
        floor: f64,
        conic_status: starris_conic::Status,
    ) -> Option<(Termination, Option<starris_conic::Status>)> {
        // Without an SROCR constraint to loosen, a failed step is the solver's.
        if first || self.alpha.iter().all(|&a| a == 0.0) {
            return Some((Termination::SolverTrouble, Some(conic_status)));
        }
        self.loosen(floor).then_some((Termination::DeltaFloor, None))
    }

    /// After an infeasible step: keep the previous E, halve Δ; true when Δ fell below `floor`.
    fn loosen(&mut self, floor: f64) -> bool {
        let mut floor_hit = false;
        for p in Side::BOTH {
            if self.sizes[p] > 0 && self.alpha[p] > 0.0 {
                self.delta[p] *= 0.5;
                floor_hit |= self.delta[p] < floor;
                self.alpha[p] = (self.ratio[p] + self.delta[p]).min(self.alpha_cap);
            }
        }
        floor_hit
    }

    /// After a solved step: SROCR only where the solution is not yet rank one (a rank-one side
    /// gets α = 0: with α → 1 the constraint pins E to the previous e_max and the Taylor-point
    /// SCA only creeps), except, with `rank_one_polish`, a side whose rank one came under a
    /// constraint. Returns whether every side is rank one.
    fn tighten(&mut self, s: &BeamformingSettings) -> bool {
        for p in Side::BOTH {
            if self.sizes[p] == 0 {
                continue;
            }
            let rank_one = 1.0 - self.ratio[p] <= s.rank_tolerance;
            // With the polish, a side that SROCR brought to rank one keeps its constraint:
            // releasing it undoes that work and the steps cycle.
            if rank_one && !(s.rank_one_polish && self.alpha[p] > 0.0) {
                self.alpha[p] = 0.0;
                continue;
            }
            if self.delta[p].is_nan() {
                self.delta[p] =
                    s.initial_delta.unwrap_or(0.5 * (1.0 - self.ratio[p])).max(s.delta_floor);
            }
            self.alpha[p] = (self.ratio[p] + self.delta[p]).min(self.alpha_cap);
        }
        Side::BOTH
            .into_iter()
            .all(|p| self.sizes[p] == 0 || 1.0 - self.ratio[p] <= s.rank_tolerance)
    }
}

/// The point SROCR extracts from a solved P3: each side's principal eigenvector, scaled back by
/// the auxiliary coordinate where there is one ([`coefficients_from`]); its rank ratio and unit
/// vector go to `rule`. `None` if an eigendecomposition fails.
fn extract(
    solution: &P3Solution,
    (sizes, auxiliary): (PerSide<usize>, PerSide<bool>),
    layout: &Layout,
    rule: &mut SrocrRule,
) -> Option<SlotCoefficients> {
    let mut u_sides: PerSide<Vec<c64>> = PerSide::default();
    for p in Side::BOTH {
        if sizes[p] == 0 {
            continue;
        }
        let found = principal(&solution.matrices[p])?;
        rule.ratio[p] = found.rank_ratio;
        rule.e_max[p] = found.unit;
        u_sides[p] = if auxiliary[p] { coefficients_from(&found.vector) } else { found.vector };
    }
    Some(assemble(layout, &u_sides))
}

/// Coefficients from the extracted u per side: β clipped to [0, 1] and, for energy splitting,
/// renormalised so that β^r + β^t = 1; unit modulus on active elements and 0 elsewhere otherwise.
fn assemble(layout: &Layout, u_sides: &PerSide<Vec<c64>>) -> SlotCoefficients {
    let mut sides = PerSide::both(vec![Complex64::new(0.0, 0.0); layout.elements]);
    match layout.diagonal {
        Diagonal::Coupled => {
            for m in 0..layout.elements {
                let (ur, ut) = (u_sides.reflection[m], u_sides.transmission[m]);
                let (br, bt) = (ur.norm_sqr().min(1.0), ut.norm_sqr().min(1.0));
                let total = br + bt;
                let (br, bt) = if total > 0.0 { (br / total, bt / total) } else { (0.5, 0.5) };
                sides.reflection[m] = Complex64::from_polar(br.sqrt(), ur.arg());
                sides.transmission[m] = Complex64::from_polar(bt.sqrt(), ut.arg());
            }
        }
        Diagonal::Unit => {
            for p in Side::BOTH {
                for (i, &m) in layout.active[p].iter().enumerate() {
                    sides[p][m] = Complex64::from_polar(1.0, u_sides[p][i].arg());
                }
            }
        }
    }
    SlotCoefficients { reflection: sides.reflection, transmission: sides.transmission }
}
