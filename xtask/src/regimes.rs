//! `cargo xtask regimes`: the pre-declared regime study (direct-link loss × fading coherence) on
//! the sweep machinery, deciding MODEL.md §7's claims in every regime with reproduce-paper's
//! decision code, checking every run against the hand-made solution, and writing
//! `results/regimes/` (REPORT.md, CSV, JSON, figures).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, bail};
use serde::Serialize;
use starris::{RunResult, Scheme, Termination};
use starris_channel::{Coherence, Side, ValidScenario};

use crate::claims::holds;
use crate::data::{
    Claims, FIG2A_SCHEMES, FIGURE_ELEMENTS, Fig2a, Fig2b, Regime, RegimeSummary, RunMap,
    Trajectory, Verdict, closest_approach_m, csv_text, fig2a_data, fig2b_data, label, mean_beta,
    threads_text,
};
use crate::figures::{HeatPanels, LinePanels, Series, TrajectoryPanels, draw};
use crate::files::write_atomically;
use crate::sweeps::{Sweep, Sweeper, workspace_root};

/// The direct-link losses of the grid, dB (fixed by the issue before any result was seen).
const LOSSES_DB: [f64; 4] = [0.0, 10.0, 20.0, 30.0];
/// The file the paper's REPORT reads the study's verdicts from.
const SUMMARY_FILE: &str = "results/regimes/regimes.json";

/// What to run.
pub(crate) struct RegimePlan {
    pub(crate) quick: bool,
    pub(crate) threads: usize,
    pub(crate) out: PathBuf,
}

/// The grid: every regime, the element counts and the seeds.
fn grid(quick: bool) -> (Vec<Regime>, Vec<usize>, Vec<u64>) {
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
struct HandMadeCheck {
    scheme: Scheme,
    elements: usize,
    seed: u64,
    optimiser_bps_hz: f64,
    hand_made_bps_hz: f64,
}

/// Everything measured in one regime.
struct RegimeRuns {
    regime: Regime,
    runs: RunMap,
    fig2a: Fig2a,
    checks: Vec<HandMadeCheck>,
    summary: RegimeSummary,
}

fn surface_share_pct(runs: &RunMap, seeds: &[u64]) -> f64 {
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

fn hand_made_checks(runs: &RunMap) -> anyhow::Result<Vec<HandMadeCheck>> {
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

/// Runs the study and writes every output; returns the files written.
pub(crate) fn regimes(plan: &RegimePlan) -> anyhow::Result<Vec<PathBuf>> {
    let started = Instant::now();
    let root = workspace_root();
    let out = if plan.out.is_absolute() { plan.out.clone() } else { root.join(&plan.out) };
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    let (regimes, elements, seeds) = grid(plan.quick);
    let mut sweeper = Sweeper::new(&root, plan.threads, "regimes")?;
    let build_s = started.elapsed().as_secs_f64();
    let computing = Instant::now();
    let mut measured = Vec::new();
    for regime in regimes {
        let mut runs = RunMap::default();
        for result in sweeper.run(&Sweep {
            dir: out.join(regime.slug()),
            scenario: None,
            schemes: &FIG2A_SCHEMES,
            seeds: &seeds,
            grid: regime.grid(&elements),
        })? {
            runs.insert(result);
        }
        let fig2a = fig2a_data(&elements, &seeds, &runs)?;
        let es = runs.get(Scheme::EnergySplitting, FIGURE_ELEMENTS, seeds[0])?;
        let scenario = es.scenario.clone().validate()?;
        let claims = crate::claims::decide(
            &fig2a,
            &runs,
            &seeds,
            scenario.surface_position_m(),
            scenario.scenario().uav.stay_on_reflection_side,
        );
        let checks = hand_made_checks(&runs)?;
        let passed = checks.iter().filter(|c| c.optimiser_bps_hz >= c.hand_made_bps_hz).count();
        let worst = checks
            .iter()
            .map(|c| c.optimiser_bps_hz / c.hand_made_bps_hz)
            .fold(f64::INFINITY, f64::min);
        let summary = RegimeSummary {
            regime,
            label: regime.label(),
            claims,
            surface_share_pct: surface_share_pct(&runs, &seeds),
            hand_made_passed: passed,
            hand_made_total: checks.len(),
            hand_made_worst_ratio: worst,
        };
        measured.push(RegimeRuns { regime, runs, fig2a, checks, summary });
    }
    let compute_s = computing.elapsed().as_secs_f64();

    crate::figures::register_font()?;
    let mut written = Vec::new();
    let mut write = |name: &str, bytes: &[u8]| -> anyhow::Result<()> {
        let path = out.join(name);
        write_atomically(&path, bytes)?;
        written.push(path);
        Ok(())
    };
    write("runs.csv", runs_csv(&measured).as_bytes())?;
    write("claims.csv", claims_csv(&measured).as_bytes())?;
    let summaries: Vec<&RegimeSummary> = measured.iter().map(|m| &m.summary).collect();
    write("regimes.json", (serde_json::to_string_pretty(&summaries)? + "\n").as_bytes())?;
    let figures = Figures::new(&measured, &seeds)?;
    write("rate_vs_loss.csv", figures.rate.csv().as_bytes())?;
    write("approach_vs_loss.csv", figures.approach.csv().as_bytes())?;
    write("beta_heatmap.csv", heat_csv(&figures.beta).as_bytes())?;
    write("trajectories_no_direct_link.csv", trajectories_csv(&figures.trajectories).as_bytes())?;
    draw(&out, &figures.rate, &mut written)?;
    draw(&out, &figures.approach, &mut written)?;
    draw(&out, &figures.beta, &mut written)?;
    draw(&out, &figures.trajectories, &mut written)?;
    let report = report(&ReportInput {
        plan,
        measured: &measured,
        elements: &elements,
        seeds: &seeds,
        build_s,
        compute_s,
        computed: sweeper.computed,
        total_s: started.elapsed().as_secs_f64(),
    });
    let path = out.join("REPORT.md");
    write_atomically(&path, report.as_bytes())?;
    written.push(path);
    for path in &written {
        if !path.is_file() {
            bail!("{} was not written", path.display());
        }
    }
    Ok(written)
}

/// The committed study's verdicts, for the paper's REPORT; `None` when it has not been run.
pub(crate) fn summary_for_paper(root: &Path) -> Option<Vec<RegimeSummary>> {
    let text = std::fs::read_to_string(root.join(SUMMARY_FILE)).ok()?;
    serde_json::from_str(&text).ok()
}

/// Every run, one row each.
fn runs_csv(measured: &[RegimeRuns]) -> String {
    let mut csv = String::from(
        "direct_link_loss_db,direct_link,coherence,scheme,elements,seed,objective_bps_hz,\
         average_sum_rate_bps_hz,hand_made_bps_hz,closest_approach_m,status,outer_iterations,\
         time_s\n",
    );
    for m in measured {
        for r in m.runs.runs() {
            let check = m.checks.iter().find(|c| {
                c.scheme == r.scheme
                    && c.elements == r.scenario.surface.elements
                    && c.seed == r.scenario.seed
            });
            let _ = writeln!(
                csv,
                "{},{},{},{},{},{},{},{},{},{},{:?},{},{}",
                m.regime.loss_db.unwrap_or(0.0),
                m.regime.loss_db.is_some(),
                m.regime.coherence_name(),
                r.scheme,
                r.scenario.surface.elements,
                r.scenario.seed,
                r.objective_bps_hz,
                r.average_sum_rate_bps_hz,
                check.map_or(String::new(), |c| c.hand_made_bps_hz.to_string()),
                closest_approach_m(r, r.scenario.surface.position_m),
                r.status,
                r.outer_iterations,
                r.timings.total_s
            );
        }
    }
    csv
}

/// One row per regime: each claim's verdict and deciding number.
fn claims_csv(measured: &[RegimeRuns]) -> String {
    let mut csv = String::from("regime,claim,holds,deciding\n");
    for m in measured {
        for (name, verdict) in claim_list(&m.summary.claims) {
            let _ = writeln!(
                csv,
                "{},{name},{},{}",
                csv_text(&m.summary.label),
                verdict.is_some_and(|v| v.holds),
                csv_text(verdict.map_or("not decided", |v| v.short.as_str()))
            );
        }
    }
    csv
}

/// The claims by column name, in MODEL.md §7's order.
fn claim_list(claims: &Claims) -> [(&'static str, Option<&Verdict>); 5] {
    [
        ("grows_with_m", claims.grows_with_m.as_ref()),
        ("es_ms_pair_ordered", Some(&claims.ordered)),
        ("stays_on_reflection_side", Some(&claims.stays_on_reflection_side)),
        ("closer_than_pair", Some(&claims.closer_than_pair)),
        ("beta_far_near", Some(&claims.beta_far_near)),
    ]
}

/// The study's figures.
struct Figures {
    rate: LinePanels,
    approach: LinePanels,
    beta: HeatPanels,
    trajectories: TrajectoryPanels,
}

impl LinePanels {
    fn csv(&self) -> String {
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

fn heat_csv(heat: &HeatPanels) -> String {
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

fn trajectories_csv(t: &TrajectoryPanels) -> String {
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
fn mean_interval(values: Vec<f64>) -> (f64, f64) {
    let p = crate::data::point(0, values);
    (p.mean, p.half_width)
}

impl Figures {
    fn new(measured: &[RegimeRuns], seeds: &[u64]) -> anyhow::Result<Figures> {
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
fn loss_ticks(measured: &[RegimeRuns]) -> Vec<(f64, String)> {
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
fn rate_series(panel: &[&RegimeRuns]) -> Vec<Series> {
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
fn approach_series(panel: &[&RegimeRuns], seeds: &[u64]) -> Vec<Series> {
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
fn trajectories(runs: &RunMap, seed: u64) -> anyhow::Result<Fig2b> {
    let es = runs.get(Scheme::EnergySplitting, FIGURE_ELEMENTS, seed)?;
    let scenario: ValidScenario = es.scenario.clone().validate()?;
    let hand_made = Trajectory {
        label: "hand-made fly–hover–leave".to_owned(),
        dashed: true,
        points_m: starris::hand_made(&scenario, Scheme::EnergySplitting)?.trajectory_m,
    };
    fig2b_data(runs, &scenario, seed, hand_made)
}

struct ReportInput<'a> {
    plan: &'a RegimePlan,
    measured: &'a [RegimeRuns],
    elements: &'a [usize],
    seeds: &'a [u64],
    build_s: f64,
    compute_s: f64,
    computed: usize,
    total_s: f64,
}

/// The claims' column titles, in [`claim_list`]'s order.
const CLAIM_TITLES: [&str; 5] = [
    "(a) rate grows with M",
    "(a) ES > MS > pair",
    "(b) stays on reflection side",
    "(b) closer than pair",
    "(c) β^r far, β^t near",
];

fn cell(verdict: Option<&Verdict>) -> String {
    match verdict {
        Some(v) => format!("{} ({})", if v.holds { "holds" } else { "does not hold" }, v.short),
        None => "not decided (one M)".to_owned(),
    }
}

fn report(input: &ReportInput<'_>) -> String {
    let mut out = String::new();
    header_section(&mut out, input);
    claims_section(&mut out, input);
    no_link_section(&mut out, input);
    hand_made_section(&mut out, input);
    rate_section(&mut out, input);
    approach_section(&mut out, input);
    figures_section(&mut out);
    full_section(&mut out, input);
    convergence_section(&mut out, input);
    out
}

/// The report's title and how it was made.
fn header_section(out: &mut String, input: &ReportInput<'_>) {
    let command =
        if input.plan.quick { "cargo xtask regimes --quick" } else { "cargo xtask regimes" };
    let _ = writeln!(
        out,
        "# Where the letter's effects appear: the regime study\n\nWritten by `{command}` ({} per \
         case). The grid was fixed before any of its results were seen (MODEL.md \
         §7): direct-link loss L and the fading's coherence as below, the schemes of Fig. 2(a), \
         M ∈ {:?}, fading seeds {:?}; everything else is the default scenario (MODEL.md §1). \
         Every point of the grid is reported. Each claim is decided by the same code as \
         `results/paper/REPORT.md`'s (xtask/src/claims.rs); Fig. 2(b) and 2(c) use M = 40 and \
         seed {} for the figures. Every result passed `starris evaluate` (`starris merge` \
         re-evaluates each and fails otherwise).\n",
        threads_text(input.plan.threads),
        input.elements,
        input.seeds,
        input.seeds[0]
    );
}

/// The verdict table by regime, and where each claim holds.
fn claims_section(out: &mut String, input: &ReportInput<'_>) {
    out.push_str("## Claims by regime\n\n| regime | surface's share at M = 40 |");
    for t in CLAIM_TITLES {
        let _ = write!(out, " {t} |");
    }
    out.push_str("\n|---|---|");
    out.push_str(&"---|".repeat(CLAIM_TITLES.len()));
    out.push('\n');
    for m in input.measured {
        let s = &m.summary;
        let _ = write!(out, "| {} | {:.1}% |", s.label, s.surface_share_pct);
        for (_, verdict) in claim_list(&s.claims) {
            let _ = write!(out, " {} |", cell(verdict));
        }
        out.push('\n');
    }
    out.push_str(
        "\nThe surface's share is (ES − no surface) / ES of the average sum rate, mean over the \
         seeds. \"(b) stays on reflection side\" holds by construction: the default scenario \
         constrains x_n ≥ x_R.\n",
    );
    out.push_str("\n## Where each claim appears\n\n");
    for (i, title) in CLAIM_TITLES.iter().enumerate() {
        let (holding, failing): (Vec<&RegimeRuns>, Vec<&RegimeRuns>) = input
            .measured
            .iter()
            .partition(|m| claim_list(&m.summary.claims)[i].1.is_some_and(|v| v.holds));
        let names = |list: &[&RegimeRuns]| {
            if list.is_empty() {
                "none".to_owned()
            } else {
                list.iter().map(|m| m.summary.label.clone()).collect::<Vec<_>>().join("; ")
            }
        };
        let _ = writeln!(
            out,
            "- **{title}** holds in {} of {} regimes: {}. It does not hold in: {}.",
            holding.len(),
            input.measured.len(),
            names(&holding),
            names(&failing)
        );
    }
}

/// Without direct links the fading does not enter the model (MODEL.md §7): the seeds and
/// the coherences must give identical runs.
fn no_link_section(out: &mut String, input: &ReportInput<'_>) {
    let no_link: Vec<&RegimeRuns> =
        input.measured.iter().filter(|m| m.regime.loss_db.is_none()).collect();
    if !no_link.is_empty() {
        let mut identical = true;
        let mut compared = 0;
        for scheme in FIG2A_SCHEMES {
            for &m in input.elements {
                let objectives: Vec<f64> = no_link
                    .iter()
                    .flat_map(|r| {
                        input.seeds.iter().filter_map(move |&s| r.runs.find(scheme, m, s))
                    })
                    .map(|r| r.objective_bps_hz)
                    .collect();
                compared += objectives.len();
                identical &= objectives.windows(2).all(|w| w[0].to_bits() == w[1].to_bits());
            }
        }
        let _ = writeln!(
            out,
            "\nWithout direct links the fading does not enter the model, so every seed and \
             coherence must give the same run: the {compared} runs without direct links have \
             bit-identical objectives per scheme and M: {}.",
            holds(identical)
        );
    }
}

/// The optimiser against the hand-made solution, regime by regime.
fn hand_made_section(out: &mut String, input: &ReportInput<'_>) {
    out.push_str("\n## The optimiser against the hand-made solution\n\n");
    let _ = writeln!(
        out,
        "Every run with a surface is compared with the hand-made solution of its scheme \
         (`starris::hand_made`: fly at full speed to 0.5 m beside the surface, hover, leave; per \
         slot each side co-phased to one of its users, the best of a few amplitude patterns; \
         equal powers):\n"
    );
    out.push_str(
        "| regime | runs at or above hand-made | worst optimiser / hand-made |\n|---|---|---|\n",
    );
    let mut all_pass = true;
    for m in input.measured {
        let s = &m.summary;
        all_pass &= s.hand_made_passed == s.hand_made_total;
        let _ = writeln!(
            out,
            "| {} | {} of {} | {:.4} |",
            s.label, s.hand_made_passed, s.hand_made_total, s.hand_made_worst_ratio
        );
    }
    let _ = writeln!(out, "\nEvery run at or above its hand-made solution: {}.", holds(all_pass));
    for m in input.measured {
        for c in m.checks.iter().filter(|c| c.optimiser_bps_hz < c.hand_made_bps_hz) {
            let _ = writeln!(
                out,
                "- below: {}, {}, M = {}, seed {}: {:.4} < {:.4} bit/s/Hz",
                m.summary.label,
                label(c.scheme),
                c.elements,
                c.seed,
                c.optimiser_bps_hz,
                c.hand_made_bps_hz
            );
        }
    }
}

/// The average sum rate at M = 40 by regime and scheme.
fn rate_section(out: &mut String, input: &ReportInput<'_>) {
    out.push_str("\n## Average sum rate at M = 40\n\n![rate against L](rate_vs_loss.png)\n\n");
    out.push_str("| regime |");
    for scheme in FIG2A_SCHEMES {
        let _ = write!(out, " {} |", label(scheme));
    }
    out.push_str("\n|---|");
    out.push_str(&"---|".repeat(FIG2A_SCHEMES.len()));
    out.push('\n');
    for m in input.measured {
        let _ = write!(out, "| {} |", m.summary.label);
        for scheme in FIG2A_SCHEMES {
            let p = m
                .fig2a
                .lines
                .iter()
                .find(|l| l.scheme == scheme)
                .and_then(|l| l.points.iter().find(|p| p.elements == FIGURE_ELEMENTS));
            match p {
                Some(p) => {
                    let _ = write!(out, " {:.4} ± {:.4} |", p.mean, p.half_width);
                }
                None => out.push_str(" – |"),
            }
        }
        out.push('\n');
    }
    out.push_str(
        "\nMean over the seeds ± the half-width of the 95% interval of the mean (Student t).\n",
    );
}

/// The closest approach to the surface by regime and scheme.
fn approach_section(out: &mut String, input: &ReportInput<'_>) {
    out.push_str(
        "\n## Closest approach to the surface\n\n![approach against L](approach_vs_loss.png)\n\n\
         Closest horizontal approach to ω_R at M = 40, metres, mean over the seeds (smallest, \
         largest):\n\n| regime | STAR-RIS, energy splitting | STAR-RIS, mode selection | \
         conventional RIS pair |\n|---|---|---|---|\n",
    );
    for m in input.measured {
        let _ = write!(out, "| {} |", m.summary.label);
        for scheme in [Scheme::EnergySplitting, Scheme::ModeSelection, Scheme::ConventionalRis] {
            let values: Vec<f64> = input
                .seeds
                .iter()
                .filter_map(|&s| m.runs.find(scheme, FIGURE_ELEMENTS, s))
                .map(|r| closest_approach_m(r, r.scenario.surface.position_m))
                .collect();
            let mean = values.iter().sum::<f64>() / values.len() as f64;
            let (lo, hi) = values
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
            let _ = write!(out, " {mean:.3} ({lo:.3}, {hi:.3}) |");
        }
        out.push('\n');
    }
}

/// The heat map and the trajectories, by reference.
fn figures_section(out: &mut String) {
    out.push_str("\n## The energy split per slot\n\n![β heat map](beta_heatmap.png)\n\n");
    out.push_str(
        "Mean β^r over the elements per slot (blue: the reflection side gets the energy, red: \
         the transmission side; energy splitting, M = 40, the figures' seed).\n",
    );
    out.push_str(
        "\n## Trajectories without direct links\n\n![trajectories](trajectories_no_direct_link.png)\n",
    );
}

/// Every claim's evidence and verdict, regime by regime.
fn full_section(out: &mut String, input: &ReportInput<'_>) {
    out.push_str("\n## Claims in full\n");
    for m in input.measured {
        let _ = writeln!(out, "\n### {}\n", m.summary.label);
        for (title, (_, verdict)) in CLAIM_TITLES.iter().zip(claim_list(&m.summary.claims)) {
            match verdict {
                Some(v) => {
                    let _ =
                        writeln!(out, "- {title}: {}. Verdict: {}.", v.evidence, holds(v.holds));
                }
                None => {
                    let _ = writeln!(out, "- {title}: only one M was run; not decided.");
                }
            }
        }
    }
}

/// Convergence and run time of the runs.
fn convergence_section(out: &mut String, input: &ReportInput<'_>) {
    let runs: Vec<&RunResult> = input.measured.iter().flat_map(|m| m.runs.runs()).collect();
    let converged = runs.iter().filter(|r| r.status == Termination::Converged).count();
    let case_s: f64 = runs.iter().map(|r| r.timings.total_s).sum();
    let _ = writeln!(
        out,
        "\n## Convergence and run time\n\n{converged} of {} runs converged (an outer iteration \
         gained less than the relative tolerance), the others stopped at the cap. Their own \
         optimisation times add up to {case_s:.1} s (release build, {} per case). This \
         invocation computed {} of them and read {} from the cache: release build {:.1} s, \
         sweeps and evaluation {:.1} s, {:.1} s in all (wall time), on the machine that ran it.",
        runs.len(),
        threads_text(input.plan.threads),
        input.computed,
        runs.len() - input.computed,
        input.build_s,
        input.compute_s,
        input.total_s
    );
}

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
