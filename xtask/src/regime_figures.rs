//! The regime study's figures and their data as CSV: the rate and the closest approach against
//! the direct-link loss, the energy split per slot, the trajectories without direct links.

use std::fmt::Write as _;

use starris::Scheme;
use starris_channel::{Coherence, Side, ValidScenario};

use crate::data::{
    FIG2A_SCHEMES, FIGURE_ELEMENTS, Fig2b, RunMap, Trajectory, closest_approach_m, csv_text,
    fig2b_data, label, mean_beta,
};
use crate::figures::{HeatPanels, LinePanels, Series, TrajectoryPanels};
use crate::regime_data::RegimeRuns;

/// The study's figures.
pub(crate) struct Figures {
    pub(crate) rate: LinePanels,
    pub(crate) approach: LinePanels,
    pub(crate) beta: HeatPanels,
    pub(crate) trajectories: TrajectoryPanels,
}

impl LinePanels {
    pub(crate) fn csv(&self) -> String {
        let mut csv = String::from("panel,series,x,mean,ci95_half_width\n");
        for (title, series) in &self.panels {
            for s in series {
                for p in &s.points {
                    let (title, label) = (csv_text(title), csv_text(&s.label));
                    let _ = writeln!(csv, "{title},{label},{},{},{}", p.0, p.1, p.2);
                }
            }
        }
        csv
    }
}

pub(crate) fn heat_csv(heat: &HeatPanels) -> String {
    let mut csv = String::from("panel,row,slot,mean_beta_reflection\n");
    for (title, rows) in &heat.panels {
        for (row, values) in rows {
            for (n, v) in values.iter().enumerate() {
                let _ = writeln!(csv, "{},{},{},{v}", csv_text(title), csv_text(row), n + 1);
            }
        }
    }
    csv
}

pub(crate) fn trajectories_csv(t: &TrajectoryPanels) -> String {
    let mut csv = String::from("panel,trajectory,point,x_m,y_m\n");
    for (title, data) in &t.panels {
        for tr in &data.trajectories {
            for (i, p) in tr.points_m.iter().enumerate() {
                let (title, label) = (csv_text(title), csv_text(&tr.label));
                let _ = writeln!(csv, "{title},{label},{},{},{}", i + 1, p[0], p[1]);
            }
        }
    }
    csv
}

/// The mean over `values` and the half-width of its 95% interval.
pub(crate) fn mean_interval(values: Vec<f64>) -> (f64, f64) {
    let p = crate::data::point(0, values);
    (p.mean, p.half_width)
}

impl Figures {
    pub(crate) fn new(measured: &[RegimeRuns], seeds: &[u64]) -> anyhow::Result<Figures> {
        let mut coherences: Vec<Coherence> = Vec::new();
        for m in measured {
            if !coherences.contains(&m.regime.coherence) {
                coherences.push(m.regime.coherence);
            }
        }
        let in_panel = |c: Coherence| measured.iter().filter(move |m| m.regime.coherence == c);
        let ticks = loss_ticks(measured);
        let title = |c: Coherence| match c {
            Coherence::Slot => "fading drawn per slot".to_owned(),
            Coherence::Flight => "fading held for the flight".to_owned(),
        };
        let mut rate_panels = Vec::new();
        let mut approach_panels = Vec::new();
        let mut heat_panels = Vec::new();
        let mut trajectory_panels = Vec::new();
        for &c in &coherences {
            let panel: Vec<&RegimeRuns> = in_panel(c).collect();
            rate_panels
                .push((format!("Average sum rate, M = 40, {}", title(c)), rate_series(&panel)));
            approach_panels.push((
                format!("Closest approach, M = 40, {}", title(c)),
                approach_series(&panel, seeds),
            ));
            let rows = in_panel(c)
                .map(|m| {
                    let r = m.runs.get(Scheme::EnergySplitting, FIGURE_ELEMENTS, seeds[0])?;
                    Ok((m.regime.direct_label(), mean_beta(r, Side::Reflection)))
                })
                .collect::<anyhow::Result<Vec<_>>>()?;
            heat_panels.push((
                format!("Mean β^r per slot (ES, M = 40, seed {}), {}", seeds[0], title(c)),
                rows,
            ));
            if let Some(m) = in_panel(c).find(|m| m.regime.loss_db.is_none()) {
                trajectory_panels.push((
                    format!("No direct link, {}, M = 40, seed {}", title(c), seeds[0]),
                    trajectories(&m.runs, seeds[0])?,
                ));
            }
        }
        Ok(Figures {
            rate: LinePanels {
                stem: "rate_vs_loss".into(),
                y_desc: "Average sum rate (bit/s/Hz per slot)".into(),
                x_desc: "Extra direct-link loss L (dB); none: no direct link".into(),
                x_ticks: ticks.clone(),
                panels: rate_panels,
            },
            approach: LinePanels {
                stem: "approach_vs_loss".into(),
                y_desc: "Closest approach to the surface (m), mean over seeds".into(),
                x_desc: "Extra direct-link loss L (dB); none: no direct link".into(),
                x_ticks: ticks,
                panels: approach_panels,
            },
            beta: HeatPanels { stem: "beta_heatmap".into(), panels: heat_panels },
            trajectories: TrajectoryPanels {
                stem: "trajectories_no_direct_link".into(),
                panels: trajectory_panels,
            },
        })
    }
}

/// The x ticks of the regime figures: each direct-link loss once, `none` without the link.
pub(crate) fn loss_ticks(measured: &[RegimeRuns]) -> Vec<(f64, String)> {
    let mut ticks: Vec<(f64, String)> = Vec::new();
    for m in measured {
        let label = match m.regime.loss_db {
            Some(l) => format!("{l}"),
            None => "none".to_owned(),
        };
        if !ticks.iter().any(|(x, _)| *x == m.regime.x()) {
            ticks.push((m.regime.x(), label));
        }
    }
    ticks
}

/// The average sum rate at M = 40 of each Fig. 2(a) scheme over a panel's regimes.
pub(crate) fn rate_series(panel: &[&RegimeRuns]) -> Vec<Series> {
    FIG2A_SCHEMES
        .iter()
        .map(|&scheme| Series {
            label: label(scheme).to_owned(),
            points: panel
                .iter()
                .filter_map(|m| {
                    let line = m.fig2a.lines.iter().find(|l| l.scheme == scheme)?;
                    let p = line.points.iter().find(|p| p.elements == FIGURE_ELEMENTS)?;
                    Some((m.regime.x(), p.mean, p.half_width))
                })
                .collect(),
        })
        .collect()
}

/// The closest approach at M = 40 of each surface scheme over a panel's regimes, mean and
/// interval over the seeds.
pub(crate) fn approach_series(panel: &[&RegimeRuns], seeds: &[u64]) -> Vec<Series> {
    [Scheme::EnergySplitting, Scheme::ModeSelection, Scheme::ConventionalRis]
        .iter()
        .map(|&scheme| Series {
            label: label(scheme).to_owned(),
            points: panel
                .iter()
                .map(|m| {
                    let values = seeds
                        .iter()
                        .filter_map(|&s| m.runs.find(scheme, FIGURE_ELEMENTS, s))
                        .map(|r| closest_approach_m(r, r.scenario.surface.position_m))
                        .collect();
                    let (mean, hw) = mean_interval(values);
                    (m.regime.x(), mean, hw)
                })
                .collect(),
        })
        .collect()
}

/// Fig. 2(b)'s data for one regime's runs, with the hand-made flight dashed.
pub(crate) fn trajectories(runs: &RunMap, seed: u64) -> anyhow::Result<Fig2b> {
    let es = runs.get(Scheme::EnergySplitting, FIGURE_ELEMENTS, seed)?;
    let scenario: ValidScenario = es.scenario.clone().validate()?;
    let hand_made = Trajectory {
        label: "hand-made fly–hover–leave".to_owned(),
        dashed: true,
        points_m: starris::hand_made(&scenario, Scheme::EnergySplitting)?.trajectory_m,
    };
    fig2b_data(runs, &scenario, seed, hand_made)
}
