//! `cargo xtask regimes`: the pre-declared regime study (direct-link loss × fading coherence) on
//! the sweep machinery, deciding MODEL.md §7's claims in every regime with reproduce-paper's
//! decision code, checking every run against the hand-made solution, and writing
//! `results/regimes/` (REPORT.md, CSV, JSON, figures). The grid and what is measured are in
//! `regime_data.rs`, the figures in `regime_figures.rs`, the report in `regime_report.rs`.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, bail};
use starris::Scheme;

use crate::data::{FIG2A_SCHEMES, FIGURE_ELEMENTS, Regime, RegimeSummary, RunMap, fig2a_data};
use crate::figures::draw;
use crate::files::write_atomically;
use crate::regime_data::{RegimePlan, RegimeRuns, grid, hand_made_checks, surface_share_pct};
use crate::regime_figures::{Figures, heat_csv, trajectories_csv};
use crate::regime_report::{ReportInput, claims_csv, report, runs_csv};
use crate::sweeps::{Sweep, Sweeper, workspace_root};

/// The file the paper's REPORT reads the study's verdicts from.
const SUMMARY_FILE: &str = "results/regimes/regimes.json";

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
            beamformer: None,
        })? {
            runs.insert(result);
        }
        measured.push(measure(regime, runs, &elements, &seeds)?);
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

/// One regime's runs measured: Fig. 2(a)'s data, the claims decided by the paper's code, every
/// run against its hand-made solution, and the regime's summary.
fn measure(
    regime: Regime,
    runs: RunMap,
    elements: &[usize],
    seeds: &[u64],
) -> anyhow::Result<RegimeRuns> {
    let fig2a = fig2a_data(elements, seeds, &runs)?;
    let es = runs.get(Scheme::EnergySplitting, FIGURE_ELEMENTS, seeds[0])?;
    let scenario = es.scenario.clone().validate()?;
    let claims = crate::claims::decide(
        &fig2a,
        &runs,
        seeds,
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
        surface_share_pct: surface_share_pct(&runs, seeds),
        hand_made_passed: passed,
        hand_made_total: checks.len(),
        hand_made_worst_ratio: worst,
    };
    Ok(RegimeRuns { regime, runs, fig2a, checks, summary })
}
