//! One P3 (MODEL.md §3, letter eq. 13 with the SROCR constraint) built with starris-conic in the
//! form of docs/sdp-solver.md §6, solved by the native SDP backend.

use starris_conic::{
    Affine, Backend, Constraint, Domain, MatVar, MatrixKind, Model, Settings, c64,
};

use starris_channel::{PerSide, Side, SlotForm, SlotObjective};

use crate::error::SrocrError;
use crate::taylor::{RateSlopes, rate_bound, rate_slopes};

/// How the diagonal of the lifted matrices is constrained.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Diagonal {
    /// Energy splitting: [E^r]_mm + [E^t]_mm = 1 over the shared elements.
    Coupled,
    /// Unit modulus on each side's own elements: [E^p]_mm = 1 (the conventional pair, and mode
    /// selection on the elements assigned to the side).
    Unit,
}

/// The users as P3 sees them: the lifted row restricted to the side's active elements.
#[derive(Debug, Clone)]
pub(crate) struct P3User {
    /// The side whose matrix the user's gain is read from.
    pub side: Side,
    /// w = conj(v) for S = wᴴ E w, v = [c_active, h].
    pub w: Vec<c64>,
    /// p_k.
    pub power_w: f64,
    /// Σ of the powers decoded after k.
    pub interference_w: f64,
}

/// What P3 maximises over the lower bounds R̄_k of the rates (MODEL.md §9): Σ_k ω_k R̄_k, or
/// with an epigraph min_k (c_k + R̄_k) − min_k c_k; and the floors R̄_k ≥ f_k it keeps.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct P3Shape {
    /// ω_k (all 1 for the letter's sum rate).
    pub weights: Vec<f64>,
    /// Max–min: c_k, the other slots' rates.
    pub epigraph: Option<Vec<f64>>,
    /// f_k (−∞: none).
    pub floors: Vec<f64>,
}

impl P3Shape {
    /// The letter's shape: every weight 1, no epigraph, no floor.
    pub(crate) fn sum_rate(users: usize) -> P3Shape {
        P3Shape {
            weights: vec![1.0; users],
            epigraph: None,
            floors: vec![f64::NEG_INFINITY; users],
        }
    }

    /// The shape for a slot's share of another objective at the run's start rates. A
    /// linear objective keeps its weights; proportional fairness is linearised at the start,
    /// ω_k ∝ 1/(c_k + R_k), scaled to sum to K; max–min is an epigraph. The floors are the
    /// objective's where the start meets them all; otherwise only the floors it meets are
    /// kept and the users short of theirs carry the weight.
    pub(crate) fn of(o: &SlotObjective, start_rates: &[f64]) -> P3Shape {
        let users = start_rates.len();
        let floors = o.floors_bps_hz();
        if !o.start_meets_floors() {
            let (weights, kept) = (0..users)
                .map(|k| {
                    let short = start_rates[k] < floors[k];
                    (f64::from(u8::from(short)), if short { f64::NEG_INFINITY } else { floors[k] })
                })
                .unzip();
            return P3Shape { weights, epigraph: None, floors: kept };
        }
        let (weights, epigraph) = match o.form() {
            SlotForm::Linear => (o.weights().to_vec(), None),
            SlotForm::Log => {
                let inverse: Vec<f64> = o
                    .offsets_bps_hz()
                    .iter()
                    .zip(start_rates)
                    .map(|(c, r)| 1.0 / (c + r).max(1e-12))
                    .collect();
                let total: f64 = inverse.iter().sum();
                (inverse.iter().map(|w| w * users as f64 / total).collect(), None)
            }
            SlotForm::Min => (vec![1.0; users], Some(o.offsets_bps_hz().to_vec())),
        };
        P3Shape { weights, epigraph, floors: floors.to_vec() }
    }

    /// P3's objective at exact rates R_k (how the settling test compares a point with P3).
    pub(crate) fn value(&self, rates_bps_hz: &[f64]) -> f64 {
        match &self.epigraph {
            None if self.weights.iter().all(|&w| w == 1.0) => rates_bps_hz.iter().sum(),
            None => rates_bps_hz.iter().zip(&self.weights).map(|(r, w)| w * r).sum(),
            Some(offsets) => {
                let low = offsets.iter().copied().fold(f64::INFINITY, f64::min);
                let total = offsets.iter().zip(rates_bps_hz).map(|(c, r)| c + r);
                let sum: f64 = rates_bps_hz.iter().sum();
                total.fold(f64::INFINITY, f64::min) - low + EPIGRAPH_TIE * sum
            }
        }
    }
}

/// One P3 to solve.
pub(crate) struct P3Input<'a> {
    /// The size (active elements, + 1 with the auxiliary coordinate) of each side's matrix; 0
    /// for a side without one.
    pub sizes: PerSide<usize>,
    /// Per side, whether its matrix has the auxiliary coordinate t (last row and column) that
    /// carries the direct links; a side none of whose users has a direct link has none.
    pub auxiliary: PerSide<bool>,
    pub diagonal: Diagonal,
    pub users: &'a [P3User],
    /// The decoding order, weakest first.
    pub order: &'a [usize],
    /// S⁰_k, the Taylor point's gains.
    pub taylor_gains: &'a [f64],
    /// Per side: (α, e_max) when the SROCR constraint is on.
    pub srocr: PerSide<Option<(f64, &'a [c64])>>,
    pub tolerance: f64,
    /// What it maximises and the floors it keeps.
    pub shape: &'a P3Shape,
}

/// A solved P3.
pub(crate) struct P3Solution {
    /// The lifted matrices (an empty matrix for a side without one).
    pub matrices: PerSide<starris_conic::Mat<c64>>,
    /// S_k = Tr(V_k E) at the solution.
    pub gains: Vec<f64>,
    /// Σ_k R̄_k, the surrogate sum rate at the solution (bit/s/Hz); under another objective,
    /// the shape's value of the bounds ([`P3Shape`]).
    pub objective_bps_hz: f64,
    /// Optimal, or almost optimal (the solver's reduced accuracy).
    pub status: starris_conic::Status,
}

/// The lifted matrices E^p of the sides that have one, with their diagonal, auxiliary and
/// SROCR constraints and, for energy splitting, β^r + β^t = 1 over the shared elements.
fn lifted_matrices(
    m: &mut Model,
    input: &P3Input<'_>,
) -> Result<PerSide<Option<MatVar>>, SrocrError> {
    let mut matrices: PerSide<Option<MatVar>> = PerSide::default();
    for side in Side::BOTH {
        if input.sizes[side] > 0 {
            let name = if side == Side::Reflection { "E_r" } else { "E_t" };
            matrices[side] = Some(m.matrix(name, input.sizes[side], MatrixKind::Hermitian)?);
        }
    }
    for (side, e) in matrices.by_side() {
        if let Some(e) = e {
            let elements = input.sizes[side] - usize::from(input.auxiliary[side]);
            if input.auxiliary[side] {
                m.add(&format!("last {side}"), e.re(elements, elements).equals(1.0))?;
            }
            if input.diagonal == Diagonal::Unit {
                for i in 0..elements {
                    m.add(&format!("unit {side},{i}"), e.re(i, i).equals(1.0))?;
                }
            }
            if let Some((alpha, e_max)) = input.srocr[side] {
                m.add(
                    &format!("srocr {side}"),
                    (e.quadratic(1.0, e_max.to_vec()) - e.trace() * alpha).at_least(0.0),
                )?;
            }
        }
    }
    if let (Diagonal::Coupled, Some(r), Some(t)) =
        (input.diagonal, matrices.reflection, matrices.transmission)
    {
        let shared = input.sizes[Side::Reflection] - usize::from(input.auxiliary[Side::Reflection]);
        for i in 0..shared {
            m.add(&format!("split {i}"), (r.re(i, i) + t.re(i, i)).equals(1.0))?;
        }
    }
    Ok(matrices)
}

/// Sets P3's objective: Σ_k ω_k R̄_k through `weighted` (the letter's form, minimised), or with
/// an epigraph τ ≤ c_k + R̄_k − min c for every user (a user without a rate: τ ≤ c_k − min c),
/// `bounds[k]` = (constant, affine) with R̄_k = constant − affine. Returns whether it is the
/// epigraph (then the objective is −τ).
fn set_objective(
    m: &mut Model,
    shape: &P3Shape,
    bounds: &[Option<(f64, Affine)>],
    weighted: Affine,
) -> Result<bool, SrocrError> {
    let Some(offsets) = &shape.epigraph else {
        m.minimise(weighted)?;
        return Ok(false);
    };
    let least = offsets.iter().copied().fold(f64::INFINITY, f64::min);
    let tau = m.variable("tau", Domain::Free);
    for (k, bound) in bounds.iter().enumerate() {
        let room = match bound {
            Some((c, b)) => Affine::constant(offsets[k] - least + c) - b.clone(),
            None => Affine::constant(offsets[k] - least),
        };
        m.add(&format!("epigraph {k}"), room.at_least(tau))?;
    }
    // A small share of the sum breaks the epigraph's ties: with only the least users' rates in
    // the objective, the others' coefficients are free, the SDP's solution is not unique and
    // its rank does not settle.
    m.minimise(weighted * EPIGRAPH_TIE - tau)?;
    Ok(true)
}

/// The weight of the sum rate beside max–min's epigraph variable in P3.
const EPIGRAPH_TIE: f64 = 1e-2;

/// One P3's outcome: its solution, or the status of a solve that did not succeed.
pub(crate) enum P3 {
    Solved(P3Solution),
    Unsolved(starris_conic::Status),
}

pub(crate) fn solve(input: &P3Input<'_>) -> Result<P3, SrocrError> {
    let mut m = Model::new();
    let matrices = lifted_matrices(&mut m, input)?;
    let gain = |k: usize| -> Affine {
        let user = &input.users[k];
        // A user on a side without a matrix (mode selection with no element there) keeps its
        // direct link only: S = |h|², the last entry of w.
        let direct = user.w.last().map_or(0.0, |h| h.norm_sqr());
        let w = if input.auxiliary[user.side] {
            &user.w[..]
        } else {
            user.w.split_last().map_or(&[][..], |(_, w)| w)
        };
        matrices[user.side].map_or(Affine::constant(direct), |e| e.quadratic(1.0, w.to_vec()))
    };
    let shape = input.shape;
    let mut objective = Affine::constant(0.0);
    let mut constant = 0.0;
    // R̄_k = bound_constant_k − bound_k: the rate's lower bound, affine in A_k and S_k.
    let mut bounds: Vec<Option<(f64, Affine)>> = vec![None; input.users.len()];
    for (k, user) in input.users.iter().enumerate() {
        if user.power_w <= 0.0 {
            continue; // no power, no rate, whatever the coefficients
        }
        if matrices[user.side].is_none() && user.w.last().is_none_or(|h| h.norm_sqr() == 0.0) {
            continue; // no element on its side and no direct link: no rate, a constant 0
        }
        let s0 = input.taylor_gains[k];
        let (a0, b0) = (1.0 / (user.power_w * s0), user.interference_w * s0 + 1.0);
        let RateSlopes { a: slope_a, b: slope_b } = rate_slopes(a0, b0);
        // A_k ≥ 1/(p_k S_k) as the 2 × 2 block [[A_k, 1], [1, p_k S_k]] ⪰ 0; B_k = I_k S_k + 1
        // at the optimum, so it is substituted.
        let a = m.variable(&format!("A{k}"), Domain::NonNegative);
        m.add(
            &format!("A {k}"),
            Constraint::hyperbolic(a, gain(k) * user.power_w, vec![Affine::constant(1.0)]),
        )?;
        let w = shape.weights[k];
        objective = objective + a * (w * slope_a) + gain(k) * (w * slope_b * user.interference_w);
        let bound_constant = rate_bound(a0, b0) + slope_a * a0 + slope_b * b0 - slope_b;
        constant += w * bound_constant;
        let bound = Affine::from(a) * slope_a + gain(k) * (slope_b * user.interference_w);
        if shape.floors[k] > f64::NEG_INFINITY {
            let floor = shape.floors[k] - bound_constant;
            m.add(&format!("floor {k}"), (Affine::constant(0.0) - bound.clone()).at_least(floor))?;
        }
        bounds[k] = Some((bound_constant, bound));
    }
    for pair in input.order.windows(2) {
        m.add(&format!("order {}", pair[0]), (gain(pair[1]) - gain(pair[0])).at_least(0.0))?;
    }
    let epigraph = set_objective(&mut m, shape, &bounds, objective)?;
    let settings =
        Settings::with_tolerance(input.tolerance).with(|s| s.backend = Backend::NativeSdp);
    let solution = m.solve(&settings)?;
    if !solution.status.is_solved() {
        return Ok(P3::Unsolved(solution.status));
    }
    let value = |side: Side| -> Result<starris_conic::Mat<c64>, SrocrError> {
        Ok(match matrices[side] {
            Some(e) => solution.matrix_value(e)?.clone(),
            None => starris_conic::Mat::zeros(0, 0),
        })
    };
    let gains = (0..input.users.len())
        .map(|k| solution.evaluate(&gain(k)))
        .collect::<Result<Vec<f64>, _>>()?;
    Ok(P3::Solved(P3Solution {
        matrices: PerSide {
            reflection: value(Side::Reflection)?,
            transmission: value(Side::Transmission)?,
        },
        gains,
        objective_bps_hz: if epigraph {
            EPIGRAPH_TIE * constant - solution.objective
        } else {
            constant - solution.objective
        },
        status: solution.status,
    }))
}
