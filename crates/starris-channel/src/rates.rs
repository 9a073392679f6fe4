//! NOMA decoding orders, SIC rates (letter eq. 5), the telescoped sum rate and the objective of P.

use serde::{Deserialize, Serialize};

use crate::channel::ChannelModel;
use crate::error::{ChannelError, Reason};
use crate::surface::SlotCoefficients;

/// A SIC decoding order: user indices, weakest first (π(1) is decoded last, by everyone).
#[derive(Debug, Clone, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(try_from = "Vec<usize>", into = "Vec<usize>")]
pub struct DecodingOrder(Vec<usize>);

impl DecodingOrder {
    /// Users sorted by gain, weakest first; ties keep the lower index first.
    pub fn by_gain(gains: &[f64]) -> DecodingOrder {
        let mut order: Vec<usize> = (0..gains.len()).collect();
        order.sort_by(|&a, &b| gains[a].total_cmp(&gains[b]).then(a.cmp(&b)));
        DecodingOrder(order)
    }

    /// The order from explicit indices; they must be a permutation of 0…`users`−1.
    pub fn from_indices(order: Vec<usize>, users: usize) -> Result<DecodingOrder, ChannelError> {
        if order.len() != users {
            return Err(ChannelError::invalid(
                "order",
                Reason::Length { got: order.len(), expected: users },
            ));
        }
        let mut seen = vec![false; users];
        for &index in &order {
            if index >= users {
                return Err(ChannelError::invalid(
                    "order",
                    Reason::OutOfRange { index, len: users },
                ));
            }
            if std::mem::replace(&mut seen[index], true) {
                return Err(ChannelError::invalid("order", Reason::Repeated { index }));
            }
        }
        Ok(DecodingOrder(order))
    }

    /// The user indices, weakest first.
    pub fn as_slice(&self) -> &[usize] {
        &self.0
    }

    /// Number of users.
    pub fn len(&self) -> usize {
        self.0.len()
    }

    /// Whether there are no users.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// The largest violation of the gain ordering |g_π(1)|² ≤ … ≤ |g_π(K)|² (letter 7h), 0 if
    /// it holds; in the units of `gains`.
    pub fn gain_order_violation(&self, gains: &[f64]) -> f64 {
        self.0.windows(2).map(|w| (gains[w[0]] - gains[w[1]]).max(0.0)).fold(0.0, f64::max)
    }
}

impl TryFrom<Vec<usize>> for DecodingOrder {
    type Error = ChannelError;
    fn try_from(order: Vec<usize>) -> Result<Self, Self::Error> {
        let users = order.len();
        DecodingOrder::from_indices(order, users)
    }
}

impl From<DecodingOrder> for Vec<usize> {
    fn from(order: DecodingOrder) -> Self {
        order.0
    }
}

fn check_slot_inputs(
    gains: &[f64],
    powers_w: &[f64],
    order: &DecodingOrder,
    noise: f64,
) -> Result<(), ChannelError> {
    let users = order.len();
    for (name, values) in [("gains", gains), ("powers_w", powers_w)] {
        if values.len() != users {
            return Err(ChannelError::invalid(
                name,
                Reason::Length { got: values.len(), expected: users },
            ));
        }
        for (k, &value) in values.iter().enumerate() {
            if !value.is_finite() {
                return Err(ChannelError::invalid(
                    format!("{name}[{k}]"),
                    Reason::NotFinite { value },
                ));
            }
            if value < 0.0 {
                return Err(ChannelError::invalid(
                    format!("{name}[{k}]"),
                    Reason::Negative { value },
                ));
            }
        }
    }
    if !(noise.is_finite() && noise > 0.0) {
        return Err(ChannelError::invalid("noise", Reason::NotPositive { value: noise }));
    }
    Ok(())
}

/// SIC rates R_k = log2(1 + p_k g_k / (g_k Σ_{after k} p_i + σ²)) in bit/s/Hz, indexed by user.
///
/// `gains` are |g_k|² and `noise` σ² in the same units (1 when noise-normalised).
pub fn sic_rates_bps_hz(
    gains: &[f64],
    powers_w: &[f64],
    order: &DecodingOrder,
    noise: f64,
) -> Result<Vec<f64>, ChannelError> {
    check_slot_inputs(gains, powers_w, order, noise)?;
    let mut rates = vec![0.0; order.len()];
    let mut after = 0.0; // Σ of the powers of the users decoded after the current one.
    for &k in order.as_slice().iter().rev() {
        let sinr = powers_w[k] * gains[k] / (gains[k] * after + noise);
        rates[k] = sinr.ln_1p() / std::f64::consts::LN_2;
        after += powers_w[k];
    }
    Ok(rates)
}

/// The sum of the SIC rates in telescoped form (MODEL.md §5), with ψ_i = Σ_{j ≥ i} p_π(j):
/// log2(g_1ψ_1 + σ²) + Σ_{i≥2} [log2(g_iψ_i + σ²) − log2(g_{i−1}ψ_i + σ²)] − log2 σ².
pub fn telescoped_sum_rate_bps_hz(
    gains: &[f64],
    powers_w: &[f64],
    order: &DecodingOrder,
    noise: f64,
) -> Result<f64, ChannelError> {
    check_slot_inputs(gains, powers_w, order, noise)?;
    let pi = order.as_slice();
    let mut psi = vec![0.0; pi.len() + 1];
    for i in (0..pi.len()).rev() {
        psi[i] = psi[i + 1] + powers_w[pi[i]];
    }
    let mut total = 0.0;
    for i in 0..pi.len() {
        total += (gains[pi[i]] * psi[i] + noise).log2();
        if i > 0 {
            total -= (gains[pi[i - 1]] * psi[i] + noise).log2();
        }
    }
    Ok(total - noise.log2())
}

/// Rates of every slot and user for a whole configuration, and the objective of problem P.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RateReport {
    /// R_kn as `[slot][user]` in bit/s/Hz.
    pub rate_bps_hz: Vec<Vec<f64>>,
    /// Σ_n Σ_k R_kn.
    pub objective_bps_hz: f64,
    /// The objective divided by N: what Fig. 2(a) plots.
    pub average_sum_rate_bps_hz: f64,
}

/// One slot's decisions: coefficients, powers per user and the decoding order.
#[derive(Debug, Clone, PartialEq)]
pub struct SlotDecision {
    /// The surface coefficients.
    pub coefficients: SlotCoefficients,
    /// p_kn per user in watts.
    pub powers_w: Vec<f64>,
    /// The decoding order, weakest first.
    pub order: DecodingOrder,
}

impl SlotDecision {
    /// Re-sorts the decoding order to `gains` (this slot's |g_k|² under these coefficients) when
    /// they break it (7h), re-assigning the same power values non-increasing along the new order
    /// so that (7i) still holds. Returns whether anything changed.
    pub fn resort_to_gains(&mut self, gains: &[f64]) -> bool {
        if self.order.gain_order_violation(gains) == 0.0 {
            return false;
        }
        let order = DecodingOrder::by_gain(gains);
        let mut powers = self.powers_w.clone();
        powers.sort_by(|a, b| b.total_cmp(a));
        for (position, &user) in order.as_slice().iter().enumerate() {
            self.powers_w[user] = powers[position];
        }
        self.order = order;
        true
    }
}

/// One decision per slot along `trajectory_m` (N + 1 points) with the same coefficients and
/// powers everywhere and each slot's decoding order sorted by its gains there: the usual start
/// of the optimisation blocks (and of Algorithm 4 on the straight line).
pub fn decisions_along(
    model: &ChannelModel,
    trajectory_m: &[[f64; 2]],
    coefficients: &SlotCoefficients,
    powers_w: &[f64],
) -> Result<Vec<SlotDecision>, ChannelError> {
    let slots = model.scenario().slots();
    if trajectory_m.len() != slots + 1 {
        return Err(ChannelError::invalid(
            "trajectory_m",
            Reason::Length { got: trajectory_m.len(), expected: slots + 1 },
        ));
    }
    (0..slots)
        .map(|n| {
            let gains = model.slot(n, trajectory_m[n])?.gains(coefficients)?;
            Ok(SlotDecision {
                coefficients: coefficients.clone(),
                powers_w: powers_w.to_vec(),
                order: DecodingOrder::by_gain(&gains),
            })
        })
        .collect()
}

/// Evaluates every rate of a configuration: `trajectory_m` holds the N + 1 points q_n (rates use
/// q_1…q_N) and `slots` the N per-slot decisions.
pub fn evaluate_rates(
    model: &ChannelModel,
    trajectory_m: &[[f64; 2]],
    slots: &[SlotDecision],
) -> Result<RateReport, ChannelError> {
    let n_slots = model.scenario().slots();
    if trajectory_m.len() != n_slots + 1 {
        return Err(ChannelError::invalid(
            "trajectory_m",
            Reason::Length { got: trajectory_m.len(), expected: n_slots + 1 },
        ));
    }
    if slots.len() != n_slots {
        return Err(ChannelError::invalid(
            "slots",
            Reason::Length { got: slots.len(), expected: n_slots },
        ));
    }
    let rate_bps_hz = slots
        .iter()
        .enumerate()
        .map(|(n, decision)| {
            let gains = model.slot(n, trajectory_m[n])?.gains(&decision.coefficients)?;
            sic_rates_bps_hz(&gains, &decision.powers_w, &decision.order, model.noise_power())
        })
        .collect::<Result<Vec<_>, _>>()?;
    let objective_bps_hz: f64 = rate_bps_hz.iter().flatten().sum();
    Ok(RateReport {
        rate_bps_hz,
        objective_bps_hz,
        average_sum_rate_bps_hz: objective_bps_hz / n_slots as f64,
    })
}
