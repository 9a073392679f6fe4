//! Plain data of the experiments (the figures' data, the runs keyed by scheme, M and seed) and
//! the measurements taken on a run; depends on nothing else in xtask.

use std::collections::BTreeMap;

use anyhow::Context;
use serde::{Deserialize, Serialize};
use starris::{RunResult, Scheme};
use starris_channel::Coherence;
use starris_channel::Side;

/// The schemes of Fig. 2(a), in legend order.
pub(crate) const FIG2A_SCHEMES: [Scheme; 4] =
    [Scheme::EnergySplitting, Scheme::ModeSelection, Scheme::ConventionalRis, Scheme::NoSurface];
/// The surface size of Fig. 2(b) and 2(c).
pub(crate) const FIGURE_ELEMENTS: usize = 40;

/// What reproduce-paper runs.
pub(crate) struct Plan {
    pub(crate) elements: Vec<usize>,
    pub(crate) seeds: Vec<u64>,
    pub(crate) threads: usize,
    pub(crate) out: std::path::PathBuf,
    pub(crate) quick: bool,
    /// The base scenario and the file it came from; `None` for the paper's default.
    pub(crate) scenario: Option<(std::path::PathBuf, starris::Scenario)>,
}

/// Runs of one base scenario: (scheme, M, seed) → result.
#[derive(Debug, Default)]
pub(crate) struct RunMap(pub(crate) BTreeMap<(String, usize, u64), RunResult>);

impl RunMap {
    /// Adds a run under its scheme, M and seed.
    pub(crate) fn insert(&mut self, result: RunResult) {
        let key =
            (result.scheme.to_string(), result.scenario.surface.elements, result.scenario.seed);
        self.0.insert(key, result);
    }

    /// The run of `scheme` at `elements` and `seed`, if there is one.
    pub(crate) fn find(&self, scheme: Scheme, elements: usize, seed: u64) -> Option<&RunResult> {
        self.0.get(&(scheme.to_string(), elements, seed))
    }

    /// The run of `scheme` at `elements` and `seed`, or an error naming it.
    pub(crate) fn get(
        &self,
        scheme: Scheme,
        elements: usize,
        seed: u64,
    ) -> anyhow::Result<&RunResult> {
        self.find(scheme, elements, seed)
            .with_context(|| format!("no result for {scheme}, M = {elements}, seed {seed}"))
    }

    /// Every run.
    pub(crate) fn runs(&self) -> impl Iterator<Item = &RunResult> {
        self.0.values()
    }

    pub(crate) fn len(&self) -> usize {
        self.0.len()
    }
}

/// Fig. 2(a)'s data for `elements` × `seeds` from `runs`: per scheme and M, the mean over the
/// seeds of the average sum rate and its 95% interval.
pub(crate) fn fig2a_data(
    elements: &[usize],
    seeds: &[u64],
    runs: &RunMap,
) -> anyhow::Result<Fig2a> {
    let mut lines = Vec::new();
    for scheme in FIG2A_SCHEMES {
        let mut points = Vec::new();
        for &m in elements {
            let values = seeds
                .iter()
                .map(|&seed| Ok(runs.get(scheme, m, seed)?.average_sum_rate_bps_hz))
                .collect::<anyhow::Result<Vec<f64>>>()?;
            points.push(point(m, values));
        }
        lines.push(RateLine { scheme, label: label(scheme).to_owned(), points });
    }
    Ok(Fig2a { elements: elements.to_vec(), seeds: seeds.len(), lines })
}

/// One point of a Fig. 2(a) line.
#[derive(Debug, Serialize)]
pub(crate) struct RatePoint {
    pub(crate) elements: usize,
    pub(crate) mean: f64,
    pub(crate) std_dev: f64,
    /// Half-width of the 95% interval of the mean (Student t, S − 1 degrees of freedom).
    pub(crate) half_width: f64,
    /// Average sum rate of each seed, in seed order.
    pub(crate) values: Vec<f64>,
}

/// One line of Fig. 2(a).
#[derive(Debug, Serialize)]
pub(crate) struct RateLine {
    pub(crate) scheme: Scheme,
    pub(crate) label: String,
    pub(crate) points: Vec<RatePoint>,
}

/// Fig. 2(a)'s data.
#[derive(Debug, Serialize)]
pub(crate) struct Fig2a {
    pub(crate) elements: Vec<usize>,
    pub(crate) seeds: usize,
    pub(crate) lines: Vec<RateLine>,
}

/// One trajectory of Fig. 2(b).
#[derive(Debug, Serialize)]
pub(crate) struct Trajectory {
    pub(crate) label: String,
    pub(crate) dashed: bool,
    pub(crate) points_m: Vec<[f64; 2]>,
}

/// A user marker of Fig. 2(b).
#[derive(Debug, Serialize)]
pub(crate) struct UserMark {
    pub(crate) name: String,
    pub(crate) reflection: bool,
    pub(crate) position_m: [f64; 2],
}

/// Fig. 2(b)'s data.
#[derive(Debug, Serialize)]
pub(crate) struct Fig2b {
    pub(crate) seed: u64,
    pub(crate) surface_m: [f64; 2],
    pub(crate) users: Vec<UserMark>,
    pub(crate) trajectories: Vec<Trajectory>,
}

/// Fig. 2(c)'s data.
#[derive(Debug, Serialize)]
pub(crate) struct Fig2c {
    pub(crate) seed: u64,
    pub(crate) mean_beta_reflection: Vec<f64>,
    pub(crate) mean_beta_transmission: Vec<f64>,
}

/// A text field of a CSV row, quoted (RFC 4180: labels such as "STAR-RIS, energy splitting" hold
/// commas).
pub(crate) fn csv_text(text: &str) -> String {
    format!("\"{}\"", text.replace('"', "\"\""))
}

/// "1 thread", "2 threads": a thread count for the reports' prose.
pub(crate) fn threads_text(threads: usize) -> String {
    if threads == 1 { "1 thread".to_owned() } else { format!("{threads} threads") }
}

pub(crate) fn label(scheme: Scheme) -> &'static str {
    match scheme {
        Scheme::EnergySplitting => "STAR-RIS, energy splitting",
        Scheme::ModeSelection => "STAR-RIS, mode selection",
        Scheme::ConventionalRis => "conventional RIS pair",
        Scheme::NoSurface => "no surface",
        Scheme::RandomPhase => "STAR-RIS, random phases",
        Scheme::StraightLine => "STAR-RIS, straight line",
    }
}

/// The 0.975 quantile of Student's t with `df` degrees of freedom.
pub(crate) fn t_975(df: usize) -> f64 {
    const TABLE: [f64; 30] = [
        12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160,
        2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056,
        2.052, 2.048, 2.045, 2.042,
    ];
    if df == 0 { f64::NAN } else { TABLE.get(df - 1).copied().unwrap_or(1.96) }
}

pub(crate) fn point(elements: usize, values: Vec<f64>) -> RatePoint {
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let var = if values.len() > 1 {
        values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)
    } else {
        0.0
    };
    let std_dev = var.sqrt();
    let half_width =
        if values.len() > 1 { t_975(values.len() - 1) * std_dev / n.sqrt() } else { 0.0 };
    RatePoint { elements, mean, std_dev, half_width, values }
}

/// Mean β of one side over the elements, per slot.
pub(crate) fn mean_beta(result: &RunResult, side: Side) -> Vec<f64> {
    result
        .slots
        .iter()
        .map(|s| {
            let coefficients = match side {
                Side::Reflection => s.reflection.as_ref(),
                Side::Transmission => s.transmission.as_ref(),
            };
            coefficients.map_or(f64::NAN, |c| c.beta.iter().sum::<f64>() / c.beta.len() as f64)
        })
        .collect()
}

/// Closest horizontal approach of a trajectory to the surface, metres.
pub(crate) fn closest_approach_m(result: &RunResult, surface: [f64; 2]) -> f64 {
    result
        .trajectory_m
        .iter()
        .map(|&q| starris_channel::distance(q, surface))
        .fold(f64::INFINITY, f64::min)
}

/// Largest distance of a trajectory into the transmission side (x_R − x), metres (≤ 0: never).
pub(crate) fn deepest_crossing_m(result: &RunResult, surface: [f64; 2]) -> f64 {
    result.trajectory_m.iter().map(|q| surface[0] - q[0]).fold(f64::NEG_INFINITY, f64::max)
}

/// A claim decided: whether it holds, the numbers that decide it in a sentence, and the deciding
/// number in a few characters (for a table cell).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub(crate) struct Verdict {
    pub(crate) holds: bool,
    pub(crate) evidence: String,
    pub(crate) short: String,
}

/// The claims, in MODEL.md §7's order; `None` where the runs cannot decide one (one M only).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub(crate) struct Claims {
    /// Fig. 2(a): the average sum rate grows with M (ES, MS, the conventional pair).
    pub(crate) grows_with_m: Option<Verdict>,
    /// Fig. 2(a): ES > MS > the conventional pair at every M (means over the seeds).
    pub(crate) ordered: Verdict,
    /// Fig. 2(b): with the STAR-RIS the trajectory stays on the reflection side.
    pub(crate) stays_on_reflection_side: Verdict,
    /// Fig. 2(b): both STAR-RIS schemes come closer to the surface than the conventional pair.
    pub(crate) closer_than_pair: Verdict,
    /// Fig. 2(c): β^r > β^t in the first and last slots, β^t > β^r in the middle third.
    pub(crate) beta_far_near: Verdict,
}

/// Fig. 2(b)'s data: the three surface schemes' trajectories at M = 40 and `seed`, then
/// `reference` (the straight line, the hand-made flight), the users and the surface.
pub(crate) fn fig2b_data(
    runs: &RunMap,
    scenario: &starris::ValidScenario,
    seed: u64,
    reference: Trajectory,
) -> anyhow::Result<Fig2b> {
    let mut trajectories = Vec::new();
    for scheme in [Scheme::EnergySplitting, Scheme::ModeSelection, Scheme::ConventionalRis] {
        let r = runs.get(scheme, FIGURE_ELEMENTS, seed)?;
        trajectories.push(Trajectory {
            label: label(scheme).to_owned(),
            dashed: false,
            points_m: r.trajectory_m.clone(),
        });
    }
    trajectories.push(reference);
    let users = scenario
        .scenario()
        .users
        .iter()
        .map(|u| UserMark {
            name: u.name.clone(),
            reflection: u.side == Side::Reflection,
            position_m: u.position_m,
        })
        .collect();
    Ok(Fig2b { seed, surface_m: scenario.surface_position_m(), users, trajectories })
}

/// Where "no direct link" sits on the regime figures' loss axis, dB.
const NO_LINK_X: f64 = 40.0;

/// One regime: the direct links (an extra loss, or none at all) and the fading's coherence.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub(crate) struct Regime {
    /// The extra loss L on every direct link, dB; `None`: no direct link.
    pub(crate) loss_db: Option<f64>,
    pub(crate) coherence: Coherence,
}

impl Regime {
    pub(crate) fn direct_label(&self) -> String {
        match self.loss_db {
            Some(l) => format!("L = {l} dB"),
            None => "no direct link".to_owned(),
        }
    }

    pub(crate) fn coherence_name(&self) -> &'static str {
        match self.coherence {
            Coherence::Slot => "slot",
            Coherence::Flight => "flight",
        }
    }

    pub(crate) fn label(&self) -> String {
        format!("{}, {} fading", self.direct_label(), self.coherence_name())
    }

    pub(crate) fn slug(&self) -> String {
        let direct = match self.loss_db {
            Some(l) => format!("loss-{l}db"),
            None => "no-direct-link".to_owned(),
        };
        format!("{direct}-{}", self.coherence_name())
    }

    /// Position on the figures' loss axis.
    pub(crate) fn x(&self) -> f64 {
        self.loss_db.unwrap_or(NO_LINK_X)
    }

    pub(crate) fn grid(&self, elements: &[usize]) -> BTreeMap<String, Vec<serde_json::Value>> {
        let mut grid = BTreeMap::from([
            (
                "surface.elements".to_owned(),
                elements.iter().map(|&m| serde_json::json!(m)).collect(),
            ),
            ("fading.coherence".to_owned(), vec![serde_json::json!(self.coherence)]),
        ]);
        match self.loss_db {
            Some(l) => grid
                .insert("propagation.direct_link_loss_db".to_owned(), vec![serde_json::json!(l)]),
            None => {
                grid.insert("propagation.direct_link".to_owned(), vec![serde_json::json!(false)])
            }
        };
        grid
    }
}

/// What the study measured in one regime.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub(crate) struct RegimeSummary {
    pub(crate) regime: Regime,
    pub(crate) label: String,
    pub(crate) claims: Claims,
    /// (ES − no surface) / ES of the average sum rate at M = 40, mean over the seeds, %.
    pub(crate) surface_share_pct: f64,
    /// Runs at or above their hand-made solution, of all runs with a surface.
    pub(crate) hand_made_passed: usize,
    pub(crate) hand_made_total: usize,
    /// The smallest optimiser / hand-made objective ratio.
    pub(crate) hand_made_worst_ratio: f64,
}

#[cfg(test)]
mod tests {
    use super::{point, t_975};

    #[test]
    fn the_95_percent_interval_is_students() {
        // Two values 1 and 3: mean 2, s = √2, half-width t(1) · s / √2 = 12.706.
        let p = point(40, vec![1.0, 3.0]);
        assert_eq!(p.mean, 2.0);
        assert!((p.std_dev - 2f64.sqrt()).abs() < 1e-15);
        assert!((p.half_width - 12.706).abs() < 1e-12);
        // Five values: t(4) = 2.776.
        let p = point(10, vec![1.0, 2.0, 3.0, 4.0, 5.0]);
        assert!((p.half_width - 2.776 * 2.5f64.sqrt() / 5f64.sqrt()).abs() < 1e-12);
        // One value has no interval.
        assert_eq!(point(10, vec![7.0]).half_width, 0.0);
        assert!(t_975(0).is_nan());
        assert_eq!(t_975(100), 1.96);
    }
}
