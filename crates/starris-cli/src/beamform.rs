//! `starris beamform`: one beamforming block on the straight line or on a result's trajectory,
//! per slot, to compare beamformers.

use std::path::PathBuf;

use anyhow::Context;
use serde::Serialize;
use starris::{BeamformingMethod, BeamformingSettings, RunResult, Scheme, ValidScenario};

use crate::output;

/// What `starris beamform` was asked to do.
#[derive(Debug, clap::Args)]
pub(crate) struct BeamformArgs {
    /// Scenario file (TOML, or JSON when it ends in .json); `-` reads standard input.
    pub(crate) scenario: PathBuf,
    /// energy-splitting, mode-selection or conventional-ris.
    #[arg(long, default_value = "energy-splitting")]
    pub(crate) scheme: String,
    /// srocr, aligned or gradient.
    #[arg(long, default_value = "srocr")]
    pub(crate) beamformer: BeamformingMethod,
    /// Start from this result's trajectory and decisions (of the same scheme) instead of the
    /// scheme's initial point on the straight line.
    #[arg(long)]
    pub(crate) result: Option<PathBuf>,
    /// Threads over the slots (with one, the per-slot times are one core's).
    #[arg(long, default_value_t = 1)]
    pub(crate) threads: usize,
    /// Only this slot (repeatable; counted from 0), each from its own start.
    #[arg(long = "slot")]
    pub(crate) slots: Vec<usize>,
    /// Print the report as JSON (`starris-beamform/1`).
    #[arg(long)]
    pub(crate) json: bool,
    /// Also report every P3 solve of `srocr` (α and λ_max/Tr per side, the solver's status, the
    /// SDP objective and the extracted point's exact sum rate), in order, and the best exact sum
    /// rate of the slot's ascents (the rank-one polish, or `gradient`).
    #[arg(long)]
    pub(crate) trace: bool,
}

/// One slot of the report.
#[derive(Debug, Serialize)]
struct SlotReport {
    before_bps_hz: f64,
    after_bps_hz: f64,
    time_s: f64,
    status: &'static str,
    iterations: usize,
    /// P3 solves (`srocr`).
    solves: usize,
    /// Iterations of `gradient` ascents (the `gradient` method, `srocr`'s rank-one polish).
    ascent_iterations: usize,
    fell_back: bool,
    /// Every P3 solve, with `--trace` (left out otherwise).
    #[serde(skip_serializing_if = "Option::is_none")]
    trace: Option<Vec<StepReport>>,
    /// The best exact sum rate an ascent reached, with `--trace` (null without an ascent).
    #[serde(skip_serializing_if = "Option::is_none")]
    ascent_best_bps_hz: Option<f64>,
}

/// One P3 solve of a slot; NaN (null in JSON) where the solve failed or the side has no matrix.
#[derive(Debug, Serialize)]
struct StepReport {
    /// `[reflection, transmission]`, as everywhere in the result formats.
    alpha: [f64; 2],
    rank_ratio: [f64; 2],
    status: &'static str,
    sdp_objective_bps_hz: f64,
    exact_bps_hz: f64,
}

impl From<&starris::SrocrStep> for StepReport {
    fn from(step: &starris::SrocrStep) -> Self {
        let pair = |p: starris_channel::PerSide<f64>| [p.reflection, p.transmission];
        StepReport {
            alpha: pair(step.alpha),
            rank_ratio: pair(step.rank_ratio),
            status: step.status.name(),
            sdp_objective_bps_hz: step.sdp_objective_bps_hz,
            exact_bps_hz: step.exact_bps_hz,
        }
    }
}

/// The report.
#[derive(Debug, Serialize)]
struct Report {
    format: &'static str,
    scheme: Scheme,
    beamformer: BeamformingMethod,
    elements: usize,
    start: &'static str,
    threads: usize,
    total_before_bps_hz: f64,
    total_after_bps_hz: f64,
    time_s: f64,
    /// The slots run (all when empty).
    slot_numbers: Vec<usize>,
    slots: Vec<SlotReport>,
}

/// Runs the block and returns the report as text or JSON.
pub(crate) fn beamform(args: &BeamformArgs, scenario: &ValidScenario) -> anyhow::Result<String> {
    let scheme: Scheme = args.scheme.parse()?;
    if !scheme.optimises_coefficients() {
        anyhow::bail!("scheme {scheme} has no beamforming block to run");
    }
    // Its report is in bit/s/Hz of sum rate per slot; another objective's slot scores are not.
    if !scenario.objective().is_letters() {
        anyhow::bail!(
            "starris beamform compares beamformers on the sum rate, and the scenario's objective \
             is {} (MODEL.md §9): remove its [objective] section, or compare whole runs with \
             starris run --objective",
            scenario.objective().kind()
        );
    }
    let result = match &args.result {
        Some(path) => {
            let text = output::read_text(path, "result")?;
            Some(
                RunResult::from_json(&text)
                    .with_context(|| format!("result {} cannot be read", path.display()))?,
            )
        }
        None => None,
    };
    let settings = BeamformingSettings::default().with(|d| d.method = args.beamformer);
    let chosen = (!args.slots.is_empty()).then_some(args.slots.as_slice());
    let started = std::time::Instant::now();
    let (block, _) = starris::beamform_block(
        scenario,
        scheme,
        settings,
        result.as_ref(),
        (args.threads, chosen),
    )?;
    let time_s = started.elapsed().as_secs_f64();
    let slots: Vec<SlotReport> = block
        .slots
        .iter()
        .map(|s| SlotReport {
            before_bps_hz: s.exact_before_bps_hz,
            after_bps_hz: s.exact_after_bps_hz,
            time_s: s.time.as_secs_f64(),
            status: s.status.termination.name(),
            iterations: s.iterations,
            solves: s.trace.len(),
            ascent_iterations: s.ascent.len(),
            fell_back: s.fell_back,
            trace: args.trace.then(|| s.trace.iter().map(StepReport::from).collect()),
            ascent_best_bps_hz: args
                .trace
                .then(|| s.ascent.iter().map(|a| a.exact_bps_hz).fold(f64::NAN, f64::max)),
        })
        .collect();
    let report = Report {
        format: "starris-beamform/1",
        scheme,
        beamformer: args.beamformer,
        elements: scenario.elements(),
        start: if result.is_some() { "result" } else { "straight-line" },
        threads: args.threads,
        total_before_bps_hz: slots.iter().map(|s| s.before_bps_hz).sum(),
        total_after_bps_hz: slots.iter().map(|s| s.after_bps_hz).sum(),
        time_s,
        slot_numbers: args.slots.clone(),
        slots,
    };
    if args.json {
        return Ok(serde_json::to_string_pretty(&report)? + "\n");
    }
    Ok(text_report(&report))
}

/// The report as text: a line per slot, with `--trace` a line per solve below it.
fn text_report(report: &Report) -> String {
    let mut text = format!(
        "{} with {} on {} (M = {}): {:.6} -> {:.6} bit/s/Hz over {} slots in {:.3} s on {} thread(s)\n",
        report.scheme,
        report.beamformer,
        report.start,
        report.elements,
        report.total_before_bps_hz,
        report.total_after_bps_hz,
        report.slots.len(),
        report.time_s,
        report.threads
    );
    for (i, s) in report.slots.iter().enumerate() {
        let n = report.slot_numbers.get(i).copied().unwrap_or(i);
        text += &format!(
            "slot {n:3}: {:10.6} -> {:10.6}  {:8.2} ms  {} after {} iterations{}\n",
            s.before_bps_hz,
            s.after_bps_hz,
            s.time_s * 1e3,
            s.status,
            s.iterations,
            if s.fell_back { " (kept its start)" } else { "" }
        );
        for (k, step) in s.trace.iter().flatten().enumerate() {
            text += &format!(
                "  P3 {k:3}: alpha {:.6} {:.6}  rank ratio {:.6} {:.6}  {}  SDP {:.6}  exact {:.6}\n",
                step.alpha[0],
                step.alpha[1],
                step.rank_ratio[0],
                step.rank_ratio[1],
                step.status,
                step.sdp_objective_bps_hz,
                step.exact_bps_hz
            );
        }
        if let Some(best) = s.ascent_best_bps_hz.filter(|b| !b.is_nan()) {
            text +=
                &format!("  ascent: {} iterations, best exact {best:.6}\n", s.ascent_iterations);
        }
    }
    text
}
