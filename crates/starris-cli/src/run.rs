//! `starris run` and `starris evaluate`: one optimisation with a progress bar, and the
//! independent re-check of a result file.

use std::path::{Path, PathBuf};
use std::sync::Mutex;

use anyhow::Context;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use starris::{
    BeamformingMethod, BlockStep, Evaluation, JointSettings, Progress, RunResult, Scheme, Stage,
    StarrisError, ValidScenario,
};

use crate::objective::ObjectiveArgs;
use crate::output;

/// What `starris run` was asked to do.
#[derive(Debug, clap::Args)]
pub(crate) struct RunArgs {
    /// Scenario file (TOML, or JSON when it ends in .json); `-` reads standard input.
    pub(crate) scenario: PathBuf,
    /// energy-splitting, mode-selection, conventional-ris, no-surface, random-phase or
    /// straight-line.
    #[arg(long, default_value = "energy-splitting")]
    pub(crate) scheme: String,
    /// Where to write the result [default: SCENARIO-STEM.SCHEME.BEAMFORMER.result.json in the
    /// current folder, with .OBJECTIVE before .result.json on an objective other than the sum
    /// rate]. An existing file is refused unless --force.
    #[arg(long)]
    pub(crate) out: Option<PathBuf>,
    /// Replace the result file if it exists.
    #[arg(long)]
    pub(crate) force: bool,
    /// Settings file (TOML, the fields of starris::JointSettings with the blocks' settings as
    /// [beamforming], [trajectory], [power] tables; unknown fields refused) [default: the
    /// defaults of docs/results.md]. The flags below override it.
    #[arg(long)]
    pub(crate) settings: Option<PathBuf>,
    /// Threads of the beamforming and power blocks [default: the settings file's (1 when it has none),
    /// or the machine's cores without a file].
    #[arg(long)]
    pub(crate) threads: Option<usize>,
    /// Cap on outer iterations [default: the settings file's, else 20].
    #[arg(long)]
    pub(crate) max_iterations: Option<usize>,
    /// Stop when an outer iteration gains less than this fraction of the objective [default:
    /// the settings file's, else 1e-3].
    #[arg(long, allow_negative_numbers = true)]
    pub(crate) tolerance: Option<f64>,
    /// The beamformer: srocr (Algorithm 1, the letter's), aligned (closed form) or gradient
    /// (ascent on the exact rate; for large M) [default: the settings file's, else srocr].
    #[arg(long)]
    pub(crate) beamformer: Option<BeamformingMethod>,
    /// The initial trajectory: straight-line (the letter's), hover (fly to beside the surface,
    /// hover, leave) or dp-grid (a grid dynamic programme over the trajectory) [default: the
    /// settings file's, else straight-line].
    #[arg(long)]
    pub(crate) start: Option<starris::Start>,
    /// How progress is shown on standard error: `bar` (a status line, only on a terminal),
    /// `lines` (a line per block step, for logs and batch jobs) or `none`.
    #[arg(long, value_enum, default_value = "bar")]
    pub(crate) progress: ProgressMode,
    /// No progress display (the same as --progress none).
    #[arg(long)]
    pub(crate) quiet: bool,
    #[command(flatten)]
    pub(crate) objective: ObjectiveArgs,
}

/// How `starris run` shows its progress.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum ProgressMode {
    /// A status line on standard error when it is a terminal.
    Bar,
    /// One line per block step on standard error.
    Lines,
    /// Nothing.
    None,
}

/// How `starris run` ended.
pub(crate) enum RunEnd {
    /// The result was written; the summary.
    Finished(String),
    /// A signal stopped the run; what was stopped (nothing was written).
    Stopped(String),
    /// The run ended with a rate guarantee unmet; which users, how far (nothing was written).
    GuaranteesUnmet(String),
}

/// The exit code of a run whose rate guarantees do not hold (MODEL.md §9).
pub(crate) const GUARANTEES_UNMET_EXIT_CODE: u8 = 3;

/// A progress event in words: the iteration, the block and where it is.
pub(crate) fn progress_text(p: &Progress) -> String {
    let at = match p.stage {
        Stage::Step(BlockStep::Slot { slot, done, slots }) => {
            format!("slot {slot} done ({done}/{slots})")
        }
        Stage::Step(BlockStep::Step { step, max_steps }) => format!("step {step}/{max_steps} done"),
        Stage::Finished { accepted: true } => "finished, kept".to_owned(),
        Stage::Finished { accepted: false } => "finished, not kept".to_owned(),
    };
    let own = if p.objective == starris::ObjectiveKind::SumRate {
        String::new()
    } else {
        format!(", {} {:.6}", p.objective, p.objective_value)
    };
    format!(
        "iteration {}/{}, {} block: {at}, sum rate {:.4} bit/s/Hz{own}",
        p.iteration, p.max_iterations, p.block, p.objective_bps_hz
    )
}

/// The default result path: `<scenario stem>.<scheme>.<beamformer>.result.json` in the current
/// folder, with `.<start>` after the beamformer when the start is not the straight line and
/// `.<objective>` before `.result.json` when the objective is not the letter's sum rate (MODEL.md
/// §9), so that runs with different beamformers, starts or objectives do not replace each other.
fn default_out(
    scenario_path: &Path,
    scenario: &ValidScenario,
    scheme: Scheme,
    settings: &JointSettings,
) -> PathBuf {
    let beamformer = settings.beamforming.method;
    let start = if settings.start.is_straight_line() {
        String::new()
    } else {
        format!(".{}", settings.start)
    };
    let stem = scenario_path
        .file_stem()
        .filter(|_| scenario_path != Path::new("-"))
        .map_or_else(|| "scenario".to_owned(), |s| s.to_string_lossy().into_owned());
    let objective = scenario.objective();
    let own = if objective.is_letters() { String::new() } else { format!(".{}", objective.kind()) };
    PathBuf::from(format!("{stem}.{scheme}.{beamformer}{start}{own}.result.json"))
}

/// Runs the optimisation and writes the result atomically; returns the summary text, or what a
/// signal stopped.
pub(crate) fn run(
    request: &RunArgs,
    scenario: &ValidScenario,
    scheme: Scheme,
) -> anyhow::Result<RunEnd> {
    let mut settings = match &request.settings {
        Some(path) => {
            let text = output::read_text(path, "settings")?;
            toml::from_str::<JointSettings>(&text)
                .with_context(|| format!("settings {} are not valid", path.display()))?
        }
        None => JointSettings::default()
            .with(|d| d.threads = std::thread::available_parallelism().map_or(1, usize::from)),
    };
    settings.threads = request.threads.unwrap_or(settings.threads);
    settings.max_outer_iterations = request.max_iterations.unwrap_or(settings.max_outer_iterations);
    settings.relative_tolerance = request.tolerance.unwrap_or(settings.relative_tolerance);
    settings.beamforming.method = request.beamformer.unwrap_or(settings.beamforming.method);
    settings.start = request.start.unwrap_or(settings.start);
    let optimiser = settings.validate()?;
    let out = request
        .out
        .clone()
        .unwrap_or_else(|| default_out(&request.scenario, scenario, scheme, &settings));
    // Before the optimisation, not after it: a target that exists or cannot be written fails
    // at once.
    starris::check_writable(&out).with_context(|| format!("cannot write {}", out.display()))?;
    output::refuse_existing(&out, request.force)?;
    let mode = if request.quiet { ProgressMode::None } else { request.progress };
    let bar = progress_bar(mode, scheme);
    // The last progress event, to say where a stopped run was.
    let last = Mutex::new(None::<Progress>);
    let observe = |p: &Progress| {
        if let Ok(mut last) = last.lock() {
            *last = Some(*p);
        }
        match mode {
            ProgressMode::Bar => bar.set_message(format!("{scheme}: {}", progress_text(p))),
            ProgressMode::Lines => {
                output::progress_line(&format!("{scheme}: {}", progress_text(p)))
            }
            ProgressMode::None => {}
        }
    };
    let result = optimiser.run_until(scenario, scheme, &observe, crate::signals::stop_flag());
    bar.finish_and_clear();
    let result = match result {
        Err(StarrisError::Stopped) => {
            let last = last.lock().ok().and_then(|last| *last);
            return Ok(RunEnd::Stopped(stopped_text(scheme, last.as_ref(), &out)));
        }
        other => other.context("the optimisation failed")?,
    };
    if result.status == starris::Termination::GuaranteesUnmet {
        return Ok(RunEnd::GuaranteesUnmet(unmet_text(scenario, &result, &out)));
    }
    output::write_atomically(&out, result.to_json()?.as_bytes())?;
    Ok(RunEnd::Finished(summary(&result, &out)))
}

/// The spinner of `--progress bar` (hidden for the other modes and off a terminal).
fn progress_bar(mode: ProgressMode, scheme: Scheme) -> ProgressBar {
    if mode != ProgressMode::Bar {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr());
    bar.set_style(
        ProgressStyle::with_template("{spinner} [{elapsed_precise}] {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_spinner()),
    );
    bar.set_message(format!("{scheme}: initial point"));
    bar.enable_steady_tick(std::time::Duration::from_millis(200));
    bar
}

/// What a signal stopped: the block and the last step it finished, and that nothing was
/// written.
fn stopped_text(scheme: Scheme, last: Option<&Progress>, out: &Path) -> String {
    let at = match last {
        None => "before its first block step".to_owned(),
        Some(p) => {
            let (block, iteration) = (p.block, p.iteration);
            match p.stage {
                Stage::Finished { .. } => {
                    format!("after the {block} block of iteration {iteration}")
                }
                Stage::Step(BlockStep::Slot { slot, done, slots }) => format!(
                    "in the {block} block of iteration {iteration}, after slot {slot} \
                     ({done} of {slots} slots done)"
                ),
                Stage::Step(BlockStep::Step { step, max_steps }) => format!(
                    "in the {block} block of iteration {iteration}, after step {step} of at most \
                     {max_steps}"
                ),
            }
        }
    };
    format!(
        "stopped: the {scheme} run was interrupted {at}; nothing written ({} not created)",
        out.display()
    )
}

/// Which guarantees a run did not meet: per user its guarantee and best flight rate.
pub(crate) fn unmet_text(scenario: &ValidScenario, r: &RunResult, out: &Path) -> String {
    let outcome = r.objective.as_ref();
    let guarantee = scenario.objective().guarantee();
    let users: Vec<String> = outcome
        .map(|o| &o.unmet_users[..])
        .unwrap_or_default()
        .iter()
        .map(|&k| {
            let name = &scenario.scenario().users[k].name;
            let wanted = guarantee.map_or(f64::NAN, |g| g.rates_bps_hz[k]);
            let reached = outcome.map_or(f64::NAN, |o| o.flight_rates_bps_hz[k]);
            format!("{name} (guaranteed {wanted} bit/s/Hz, flight average reached {reached:.6})")
        })
        .collect();
    let over = guarantee.map_or("", |g| match g.scope {
        starris::GuaranteeScope::Flight => "on the flight average",
        starris::GuaranteeScope::Slot => "in some slot",
    });
    format!(
        "guarantees unmet: the {} run ended after {} outer iterations with {} short {over}: {}; \
         total shortfall {:.6} bit/s/Hz; nothing written ({} not created)",
        r.scheme,
        r.outer_iterations,
        if users.len() == 1 { "one user" } else { "users" },
        users.join(", "),
        outcome.map_or(f64::NAN, |o| o.shortfall_bps_hz),
        out.display()
    )
}

/// The run's own objective in words, when it is not the letter's sum rate.
fn objective_text(r: &RunResult) -> String {
    let Some(o) = &r.objective else { return String::new() };
    let users: Vec<String> = r
        .scenario
        .users
        .iter()
        .zip(&o.flight_rates_bps_hz)
        .map(|(u, rate)| format!("{} {rate:.4}", u.name))
        .collect();
    format!(
        "{}: {:.6} {} (initial {:.6})
flight-average rates, bit/s/Hz: {}
",
        o.kind,
        o.value,
        o.kind.unit(),
        o.initial_value,
        users.join(", ")
    )
}

/// The short summary printed after a run.
fn summary(r: &RunResult, out: &Path) -> String {
    let slots = r.slots.len().max(1) as f64;
    // A run with no channel at all starts (and ends) at 0: no relative gain to show.
    let gain = if r.initial_objective_bps_hz > 0.0 {
        format!("{:+.2}%", 100.0 * (r.objective_bps_hz / r.initial_objective_bps_hz - 1.0))
    } else {
        "no relative gain from 0".to_owned()
    };
    format!(
        "scheme: {}\nbeamformer: {}\nstart: {}\nstatus: {:?} after {} outer iterations\nobjective: {:.6} bit/s/Hz \
         (initial {:.6}, {gain})\naverage sum rate: {:.6} bit/s/Hz per slot (initial {:.6})\n\
         {}time: {:.2} s (beamforming {:.2} s, trajectory {:.2} s, power {:.2} s)\nwritten: {}\n",
        r.scheme,
        r.settings.beamforming.method,
        r.settings.start,
        r.status,
        r.outer_iterations,
        r.objective_bps_hz,
        r.initial_objective_bps_hz,
        r.average_sum_rate_bps_hz,
        r.initial_objective_bps_hz / slots,
        objective_text(r),
        r.timings.total_s,
        r.timings.beamforming_s,
        r.timings.trajectory_s,
        r.timings.power_s,
        out.display()
    )
}

/// Reads a result file and evaluates it against the scenario.
pub(crate) fn evaluate(scenario: &ValidScenario, result_path: &Path) -> anyhow::Result<Evaluation> {
    let text = output::read_text(result_path, "result")?;
    let result = RunResult::from_json(&text)
        .with_context(|| format!("result {} cannot be read", result_path.display()))?;
    starris::evaluate(scenario, &result)
        .with_context(|| format!("result {} cannot be evaluated", result_path.display()))
}

/// The evaluation as a table.
pub(crate) fn evaluation_text(e: &Evaluation) -> String {
    let mut text = String::new();
    for c in &e.checks {
        text += &format!(
            "{:<5} {:<28} {:>12.3e}  (tolerance {:.0e}){}\n",
            if c.passed { "ok" } else { "FAIL" },
            c.name,
            c.value,
            c.tolerance,
            c.detail.as_ref().map_or_else(String::new, |d| format!("  at {d}"))
        );
    }
    text += &format!(
        "recomputed objective: {:.9} bit/s/Hz, average {:.9} bit/s/Hz per slot\n{}\n",
        e.objective_bps_hz,
        e.average_sum_rate_bps_hz,
        if e.passed { "all checks passed" } else { "some checks FAILED" }
    );
    text
}
