//! The regime study's data: its plan and grid (declared before any result was seen, MODEL.md
//! §7), what is measured in each regime, and the claims in the order the outputs list them.

use std::path::PathBuf;

use serde::Serialize;
use starris::Scheme;
use starris_channel::Coherence;

use crate::data::{Claims, FIGURE_ELEMENTS, Fig2a, Regime, RegimeSummary, RunMap, Verdict};

/// The direct-link losses of the grid, dB (fixed by the issue before any result was seen).
const LOSSES_DB: [f64; 4] = [0.0, 10.0, 20.0, 30.0];
/// What to run.
pub(crate) struct RegimePlan {
    pub(crate) quick: bool,
    pub(crate) threads: usize,
    pub(crate) out: PathBuf,
}

/// The grid: every regime, the element counts and the seeds.
pub(crate) fn grid(quick: bool) -> (Vec<Regime>, Vec<usize>, Vec<u64>) {
    let (losses, coherences, elements, seeds): (
        Vec<Option<f64>>,
        Vec<Coherence>,
        Vec<usize>,
        Vec<u64>,
    ) = if quick {
        (vec![Some(0.0), None], vec![Coherence::Slot], vec![10, 40], vec![1, 2])
    } else {
        (
            LOSSES_DB.iter().copied().map(Some).chain([None]).collect(),
            vec![Coherence::Slot, Coherence::Flight],
            vec![10, 20, 40],
            (1..=5).collect(),
        )
    };
    let regimes = coherences
        .iter()
        .flat_map(|&coherence| losses.iter().map(move |&loss_db| Regime { loss_db, coherence }))
        .collect();
    (regimes, elements, seeds)
}

/// A run against the hand-made solution of its scheme.
#[derive(Debug, Clone, Serialize)]
pub(crate) struct HandMadeCheck {
    pub(crate) scheme: Scheme,
    pub(crate) elements: usize,
    pub(crate) seed: u64,
    pub(crate) optimiser_bps_hz: f64,
    pub(crate) hand_made_bps_hz: f64,
}

/// Everything measured in one regime.
pub(crate) struct RegimeRuns {
    pub(crate) regime: Regime,
    pub(crate) runs: RunMap,
    pub(crate) fig2a: Fig2a,
    pub(crate) checks: Vec<HandMadeCheck>,
    pub(crate) summary: RegimeSummary,
}

pub(crate) fn surface_share_pct(runs: &RunMap, seeds: &[u64]) -> f64 {
    let shares: Vec<f64> = seeds
        .iter()
        .filter_map(|&seed| {
            let es = runs.find(Scheme::EnergySplitting, FIGURE_ELEMENTS, seed)?;
            let ns = runs.find(Scheme::NoSurface, FIGURE_ELEMENTS, seed)?;
            let es_rate = es.average_sum_rate_bps_hz;
            Some(100.0 * (es_rate - ns.average_sum_rate_bps_hz) / es_rate)
        })
        .collect();
    shares.iter().sum::<f64>() / shares.len() as f64
}

pub(crate) fn hand_made_checks(runs: &RunMap) -> anyhow::Result<Vec<HandMadeCheck>> {
    runs.runs()
        .filter(|r| r.scheme != Scheme::NoSurface)
        .map(|r| {
            let scenario = r.scenario.clone().validate()?;
            let made = starris::hand_made(&scenario, r.scheme)?;
            Ok(HandMadeCheck {
                scheme: r.scheme,
                elements: r.scenario.surface.elements,
                seed: r.scenario.seed,
                optimiser_bps_hz: r.objective_bps_hz,
                hand_made_bps_hz: made.objective_bps_hz,
            })
        })
        .collect()
}

/// The claims by column name, in MODEL.md §7's order.
pub(crate) fn claim_list(claims: &Claims) -> [(&'static str, Option<&Verdict>); 5] {
    [
        ("grows_with_m", claims.grows_with_m.as_ref()),
        ("es_ms_pair_ordered", Some(&claims.ordered)),
        ("stays_on_reflection_side", Some(&claims.stays_on_reflection_side)),
        ("closer_than_pair", Some(&claims.closer_than_pair)),
        ("beta_far_near", Some(&claims.beta_far_near)),
    ]
}

/// The claims' column titles, in [`claim_list`]'s order.
pub(crate) const CLAIM_TITLES: [&str; 5] = [
    "(a) rate grows with M",
    "(a) ES > MS > pair",
    "(b) stays on reflection side",
    "(b) closer than pair",
    "(c) β^r far, β^t near",
];

#[cfg(test)]
mod tests {
    use super::grid;
    use starris_channel::Coherence;

    /// The grid is the one declared before any result was seen (MODEL.md §7): 10 regimes ×
    /// 4 schemes × 3 M × 5 seeds = 600 cases; the quick grid 2 × 4 × 2 × 2 = 32.
    #[test]
    fn the_grid_is_the_declared_one() {
        let (regimes, elements, seeds) = grid(false);
        let losses: Vec<Option<f64>> = regimes.iter().map(|r| r.loss_db).collect();
        let expected_losses = [Some(0.0), Some(10.0), Some(20.0), Some(30.0), None];
        assert_eq!(losses[..5], expected_losses);
        assert_eq!(losses[5..], expected_losses);
        assert!(regimes[..5].iter().all(|r| r.coherence == Coherence::Slot));
        assert!(regimes[5..].iter().all(|r| r.coherence == Coherence::Flight));
        assert_eq!((elements, seeds), (vec![10, 20, 40], vec![1, 2, 3, 4, 5]));
        let (regimes, elements, seeds) = grid(true);
        let losses: Vec<Option<f64>> = regimes.iter().map(|r| r.loss_db).collect();
        assert_eq!(losses, [Some(0.0), None]);
        assert!(regimes.iter().all(|r| r.coherence == Coherence::Slot));
        assert_eq!((elements, seeds), (vec![10, 40], vec![1, 2]));
    }
}
