//! One P3 (MODEL.md §3, letter eq. 13 with the SROCR constraint) built with starris-conic in the
//! form of docs/sdp-solver.md §6, solved by the native SDP backend.

use starris_conic::{
    Affine, Backend, Constraint, Domain, MatVar, MatrixKind, Model, Settings, c64,
};

use starris_channel::{PerSide, Side};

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
}

/// A solved P3.
pub(crate) struct P3Solution {
    /// The lifted matrices (an empty matrix for a side without one).
    pub matrices: PerSide<starris_conic::Mat<c64>>,
    /// S_k = Tr(V_k E) at the solution.
    pub gains: Vec<f64>,
    /// Σ_k R̄_k, the surrogate sum rate at the solution (bit/s/Hz).
    pub objective_bps_hz: f64,
    /// Optimal, or almost optimal (the solver's reduced accuracy).
    pub status: starris_conic::Status,
}

/// One P3's outcome: its solution, or the status of a solve that did not succeed.
pub(crate) enum P3 {
    Solved(P3Solution),
    Unsolved(starris_conic::Status),
}

pub(crate) fn solve(input: &P3Input<'_>) -> Result<P3, SrocrError> {
    let mut m = Model::new();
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
    let mut objective = Affine::constant(0.0);
    let mut constant = 0.0;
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
        objective = objective + a * slope_a + gain(k) * (slope_b * user.interference_w);
        constant += rate_bound(a0, b0) + slope_a * a0 + slope_b * b0 - slope_b;
    }
    for pair in input.order.windows(2) {
        m.add(&format!("order {}", pair[0]), (gain(pair[1]) - gain(pair[0])).at_least(0.0))?;
    }
    m.minimise(objective)?;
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
        objective_bps_hz: constant - solution.objective,
        status: solution.status,
    }))
}
