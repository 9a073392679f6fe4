//! What a study reads of each finished case (MODEL.md §7, "Quantities"): its coordinates, its
//! objective as a rate, where its UAV went relative to the surface, and its mean β per slot.

use starris::{ObjectiveKind, RunResult, Scheme, Start};

use crate::cases::{Part, StudyCase};
use crate::study::DirectLink;

/// One finished case, reduced to what the claims need.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct CaseQuantities {
    /// The grid or the cross-check.
    pub part: Part,
    /// What was maximised.
    pub objective: ObjectiveKind,
    /// The direct-link regime.
    pub direct_link: DirectLink,
    /// The layout family.
    pub layout: String,
    /// The replication.
    pub replication: u64,
    /// The scheme.
    pub scheme: Scheme,
    /// M.
    pub elements: u32,
    /// Whether the side constraint held.
    pub side_constraint: bool,
    /// The start.
    pub start: Start,
    /// The objective as a rate, E (bit/s/Hz per slot): the average sum rate, the geometric mean
    /// of the flight-average user rates, or the least of them.
    pub rate_equivalent_bps_hz: f64,
    /// The least horizontal distance of q_1 … q_{N+1} from the surface's position ω_R, m.
    pub closest_approach_m: f64,
    /// max_n max(0, x_R − x_n) over q_1 … q_{N+1}: how deep the UAV went into the
    /// transmission side, m.
    pub excursion_m: f64,
    /// Per slot, the mean β over the elements serving the reflection side (NaN without a
    /// surface).
    pub mean_beta_reflection: Vec<f64>,
    /// Per slot, the same for the transmission side.
    pub mean_beta_transmission: Vec<f64>,
}

/// E of `objective` from per-slot rates `[slot][user]`.
pub fn rate_equivalent_bps_hz(objective: ObjectiveKind, rates_bps_hz: &[Vec<f64>]) -> f64 {
    let users = rates_bps_hz.first().map_or(0, Vec::len);
    let slots = rates_bps_hz.len().max(1) as f64;
    let flight: Vec<f64> =
        (0..users).map(|k| rates_bps_hz.iter().map(|r| r[k]).sum::<f64>() / slots).collect();
    match objective {
        ObjectiveKind::ProportionalFairness => {
            (flight.iter().map(|r| r.ln()).sum::<f64>() / users.max(1) as f64).exp()
        }
        ObjectiveKind::MaxMin => flight.iter().copied().fold(f64::INFINITY, f64::min),
        ObjectiveKind::SumRate | ObjectiveKind::WeightedSumRate => flight.iter().sum(),
    }
}

impl CaseQuantities {
    /// The quantities of `case`, finished as `result`.
    pub fn of(case: &StudyCase, result: &RunResult) -> CaseQuantities {
        let surface = result.scenario.surface.position_m;
        let slots = &result.slots;
        let q = &result.trajectory_m;
        let closest_approach_m =
            q.iter().map(|&p| starris_channel::distance(p, surface)).fold(f64::INFINITY, f64::min);
        let excursion_m = q.iter().map(|p| (surface[0] - p[0]).max(0.0)).fold(0.0, f64::max);
        let mean = |side: Option<&starris::SideCoefficients>| {
            side.filter(|c| !c.beta.is_empty())
                .map_or(f64::NAN, |c| c.beta.iter().sum::<f64>() / c.beta.len() as f64)
        };
        let rates: Vec<Vec<f64>> = slots.iter().map(|s| s.rate_bps_hz.clone()).collect();
        CaseQuantities {
            part: case.part,
            objective: case.objective,
            direct_link: case.direct_link,
            layout: case.layout.clone(),
            replication: case.replication,
            scheme: case.scheme,
            elements: case.elements,
            side_constraint: case.side_constraint,
            start: case.start,
            rate_equivalent_bps_hz: rate_equivalent_bps_hz(case.objective, &rates),
            closest_approach_m,
            excursion_m,
            mean_beta_reflection: slots.iter().map(|s| mean(s.reflection.as_ref())).collect(),
            mean_beta_transmission: slots.iter().map(|s| mean(s.transmission.as_ref())).collect(),
        }
    }
}
