//! The `starris` command line: write and check scenarios, run the joint optimiser, evaluate
//! results, solve SDPs.

mod beamform;
mod check;
mod claim;
mod objective;
mod output;
mod report;
mod run;
mod sdp;
mod signals;
mod slurm;
mod status;
mod summary;
mod sweep;

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;
use clap::{Parser, Subcommand};
use starris_channel::{PAPER_SCENARIO_TOML, Scenario, ValidScenario};

#[derive(Parser)]
#[command(
    name = "starris",
    version,
    about = "STAR-RIS assisted UAV communication: scenarios and optimisation"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Write the default scenario (the letter's setup plus the project's documented choices) as
    /// commented TOML, to FILE or to standard output.
    Init {
        /// Where to write (atomically); standard output when absent. An existing file is
        /// refused unless --force.
        file: Option<PathBuf>,
        /// The same as FILE.
        #[arg(long, value_name = "FILE", conflicts_with = "file")]
        out: Option<PathBuf>,
        /// Replace FILE if it exists.
        #[arg(long)]
        force: bool,
    },
    /// Validate a scenario and print what a long run depends on: counts, the straight line's
    /// speed against max_step_m, per-user link budgets, and a warning when the beamformer chosen
    /// (srocr by default) would take more than an hour per run. Exits non-zero on an invalid
    /// scenario.
    Check {
        /// Scenario file (TOML, or JSON when it ends in .json); `-` reads standard input.
        scenario: PathBuf,
        /// Print the summary as JSON.
        #[arg(long)]
        json: bool,
        /// The beamformer to be used: srocr warns when a run would take more than an hour.
        #[arg(long, default_value = "srocr")]
        beamformer: starris::BeamformingMethod,
        #[command(flatten)]
        objective: objective::ObjectiveArgs,
    },
    /// Solve an SDP with the native interior-point solver and print status, objectives, gap,
    /// iterations and time. SDPA sparse files (`.dat-s`) report SDPA's objectives and
    /// statuses; `starris-sdp-problem/1` JSON files (`.json`) this crate's. Exit codes: 0
    /// optimal or near optimal, 1 an error (unreadable or invalid file), 3 primal infeasible,
    /// 4 dual infeasible (both in the file's convention), 5 iteration limit, 6 numerical
    /// failure; the report (`--json` too) goes to standard output either way.
    Sdp {
        /// The problem file (`.dat-s` or `.json`).
        file: PathBuf,
        /// Print the report as JSON.
        #[arg(long)]
        json: bool,
        /// Relative gap and feasibility tolerance.
        #[arg(long, default_value = "1e-8", allow_negative_numbers = true)]
        tolerance: f64,
        /// Iteration cap.
        #[arg(long, default_value_t = 100)]
        max_iterations: usize,
        /// Also print the per-iteration trace (objectives, gap, residuals, μ, σ, step).
        #[arg(long)]
        trace: bool,
        /// Solve the problem as given, without removing constraints ⟨A, X⟩ = 0 with A ⪰ 0 by
        /// facial reduction first.
        #[arg(long)]
        no_facial_reduction: bool,
        /// Refuse problems whose estimated solver memory exceeds this many GiB.
        #[arg(long, default_value_t = 8.0)]
        memory_limit_gib: f64,
    },
    /// Run one joint optimisation (Algorithm 4), print a short summary and write the result
    /// (`starris-result/1` JSON) atomically: an interrupted run leaves no partial file.
    Run(run::RunArgs),
    /// Run one beamforming block (no trajectory or power block) on the scheme's initial point
    /// along the straight line, or on a result's trajectory and decisions, and report every
    /// slot's exact sum rate before and after, its time, status and iterations: to compare the
    /// beamformers (srocr, aligned, gradient) slot by slot.
    Beamform(beamform::BeamformArgs),
    /// Run one shard of a sweep (a grid of schemes × seeds × scenario fields, see
    /// docs/sweeps.md): one result file per case in OUT/cases, written atomically; cases whose
    /// file already holds their result are skipped, so a killed sweep resumes where it stopped.
    Sweep {
        /// The sweep file (TOML).
        sweep: PathBuf,
        /// Output folder (`sweep.json`, `cases/<id>.json`).
        #[arg(long)]
        out: PathBuf,
        /// Run only shard I of N (0 ≤ I < N): cases whose position modulo N is I.
        #[arg(long, default_value = "0/1")]
        shard: String,
        /// Threads of the beamforming and power blocks [default: the sweep's settings, else 1].
        #[arg(long)]
        threads: Option<usize>,
        /// With a study file (format = "starris-study/1", MODEL.md §7): its `[quick]` subset.
        #[arg(long)]
        quick: bool,
        /// No progress display.
        #[arg(long)]
        quiet: bool,
        /// Also write what this invocation did as JSON (`starris-sweep-summary/1`) to FILE.
        #[arg(long, value_name = "FILE")]
        summary: Option<PathBuf>,
        /// Replace the --summary FILE if it exists (the sweep folder itself always resumes).
        #[arg(long)]
        force: bool,
        #[command(flatten)]
        slurm: SlurmArgs,
    },
    /// Where a sweep folder stands: finished, running (by whom), failed (why), damaged and
    /// missing cases. Exits 0 when every case is finished, 1 otherwise.
    Status {
        /// The sweep's output folder.
        dir: PathBuf,
        /// Print the standing as JSON (`starris-sweep-status/1`).
        #[arg(long)]
        json: bool,
    },
    /// Gather a sweep's results into DIR/merged.csv and DIR/merged.json, re-evaluating each.
    /// Exits non-zero when a case is missing (unless --allow-missing) or fails evaluation.
    Merge {
        /// The sweep's output folder.
        dir: PathBuf,
        /// Merge what is there even if cases are missing.
        #[arg(long)]
        allow_missing: bool,
        /// Also write DIR/summary.csv and DIR/summary.md: per scheme and grid point over the
        /// seeds, n, mean, 95% interval, least and greatest of the average sum rate and the
        /// objective.
        #[arg(long)]
        summary: bool,
    },
    /// Decide a study's claims from its finished cases (MODEL.md §7): REPORT.md and the
    /// verdicts, quantities, β, starts and cross-check as CSV, in OUT (default DIR/report).
    /// Exits non-zero when a case is missing (unless --allow-missing), fails evaluation, or
    /// ends below its hand-made solution.
    Report(report::ReportArgs),
    /// Recompute every gain and rate of a result from its decision variables and fading, check
    /// every constraint, and report the largest violation. Exits non-zero when any check fails.
    Evaluate {
        /// The scenario the result claims to solve.
        scenario: PathBuf,
        /// The result file.
        result: PathBuf,
        /// Print the report as JSON.
        #[arg(long)]
        json: bool,
        /// The objective the result claims, when the run was given objective flags.
        #[command(flatten)]
        objective: objective::ObjectiveArgs,
    },
}

/// `starris sweep --slurm`: the sweep as a Slurm job array (docs/sweeps.md, "On a cluster").
#[derive(clap::Args)]
struct SlurmArgs {
    /// Submit the sweep to Slurm as a job array plus a merge job that runs once every task
    /// succeeded, instead of running a shard here. The scripts go to OUT/slurm/.
    #[arg(long)]
    slurm: bool,
    /// With --slurm: print the scripts and the sbatch commands; write and submit nothing.
    #[arg(long, requires = "slurm")]
    dry_run: bool,
    /// With --slurm: the number of shards [default: one per case]. Choose it so that each
    /// takes minutes, not seconds.
    #[arg(long, requires = "slurm", value_name = "N")]
    tasks: Option<usize>,
    /// With --slurm: the site's MaxArraySize; more shards than this run several per task
    /// [default: scontrol show config's; 1001, Slurm's default, on a dry run].
    #[arg(long, requires = "slurm", value_name = "N")]
    max_array_size: Option<usize>,
    /// With --slurm: at most K tasks at once (the array's %K).
    #[arg(long, requires = "slurm", value_name = "K")]
    throttle: Option<usize>,
    /// With --slurm: each task's time limit, as sbatch takes it (e.g. 02:00:00).
    #[arg(long, requires = "slurm", value_name = "LIMIT")]
    time: Option<String>,
    /// With --slurm: further sbatch options for both jobs, after `--` (e.g. -- --partition=short
    /// --account=lab).
    #[arg(last = true, requires = "slurm", value_name = "SBATCH OPTIONS")]
    sbatch: Vec<String>,
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(Outcome::Passed) => ExitCode::SUCCESS,
        Ok(Outcome::Failed) => ExitCode::FAILURE,
        Ok(Outcome::Code(code)) => ExitCode::from(code),
        Err(error) => {
            output::error(&format!("{error:#}"));
            ExitCode::FAILURE
        }
    }
}

/// How a command that ran ends (an error ends it with exit code 1).
enum Outcome {
    /// Exit code 0.
    Passed,
    /// Exit code 1: it ran and found a failure (an evaluation check).
    Failed,
    /// A documented code of its own (`starris sdp`: one per status).
    Code(u8),
}

impl From<bool> for Outcome {
    fn from(passed: bool) -> Outcome {
        if passed { Outcome::Passed } else { Outcome::Failed }
    }
}

/// Runs a command.
fn run(cli: Cli) -> anyhow::Result<Outcome> {
    match cli.command {
        Command::Run(args) => {
            let scheme: starris::Scheme = args.scheme.parse()?;
            let scenario = read_scenario(&args.scenario, &args.objective)?;
            match run::run(&args, &scenario, scheme)? {
                run::RunEnd::Finished(summary) => {
                    output::stdout(&summary).map(|()| Outcome::Passed)
                }
                run::RunEnd::Stopped(message) => {
                    output::progress_line(&message);
                    Ok(Outcome::Code(signals::STOPPED_EXIT_CODE))
                }
                run::RunEnd::GuaranteesUnmet(message) => {
                    output::progress_line(&message);
                    Ok(Outcome::Code(run::GUARANTEES_UNMET_EXIT_CODE))
                }
            }
        }
        Command::Beamform(args) => {
            let scenario = read_scenario(&args.scenario, &objective::ObjectiveArgs::default())?;
            output::stdout(&beamform::beamform(&args, &scenario)?)?;
            Ok(Outcome::Passed)
        }
        Command::Sweep { sweep, out, shard, threads, quick, quiet, summary, force, slurm } => {
            if slurm.slurm {
                return submit_to_slurm(sweep, out, (threads, quick), slurm);
            }
            let request = sweep::SweepRequest {
                spec_path: sweep,
                out,
                shard: sweep::parse_shard(&shard)?,
                threads,
                quick,
                quiet,
            };
            run_shard(request, summary, force)
        }
        Command::Status { dir, json } => {
            let status = status::status(&dir)?;
            if json {
                output::stdout(&(serde_json::to_string_pretty(&status)? + "\n"))?;
            } else {
                output::stdout(&status.to_text())?;
            }
            Ok(status.complete().into())
        }
        Command::Merge { dir, allow_missing, summary } => {
            output::stdout(&sweep::merge(&dir, allow_missing, summary)?)?;
            Ok(Outcome::Passed)
        }
        Command::Report(args) => Ok(report::report(&args)?.into()),
        Command::Evaluate { scenario, result, json, objective } => {
            let scenario = read_scenario(&scenario, &objective)?;
            let evaluation = run::evaluate(&scenario, &result)?;
            if json {
                output::stdout(&(serde_json::to_string_pretty(&evaluation)? + "\n"))?;
            } else {
                output::stdout(&run::evaluation_text(&evaluation))?;
            }
            Ok(evaluation.passed.into())
        }
        Command::Init { file, out, force } => match file.or(out) {
            None => output::stdout(PAPER_SCENARIO_TOML).map(|()| Outcome::Passed),
            Some(path) => {
                output::refuse_existing(&path, force)?;
                output::write_atomically(&path, PAPER_SCENARIO_TOML.as_bytes())
                    .map(|()| Outcome::Passed)
            }
        },
        Command::Check { scenario, json, beamformer, objective } => {
            let scenario = read_scenario(&scenario, &objective)?;
            let summary = check::Summary::of(&scenario, beamformer);
            if json {
                output::stdout(&(serde_json::to_string_pretty(&summary)? + "\n"))?;
            } else {
                output::stdout(&summary.to_text())?;
            }
            Ok(Outcome::Passed)
        }
        Command::Sdp {
            file,
            json,
            tolerance,
            max_iterations,
            trace,
            no_facial_reduction,
            memory_limit_gib,
        } => {
            let settings = starris_sdp::Settings::default().with(|d| {
                d.tolerance_gap = tolerance;
                d.tolerance_feasibility = tolerance;
                d.max_iterations = max_iterations;
                d.facial_reduction = !no_facial_reduction;
            });
            solve_sdp(&file, settings, trace, memory_limit_gib, json)
        }
    }
}

/// `starris sdp`: solves the file and prints the report; the exit code is its status's.
fn solve_sdp(
    file: &Path,
    settings: starris_sdp::Settings,
    trace: bool,
    memory_limit_gib: f64,
    json: bool,
) -> anyhow::Result<Outcome> {
    let report = sdp::solve(file, settings, trace, memory_limit_gib)?;
    if json {
        output::stdout(&(serde_json::to_string_pretty(&report)? + "\n"))?;
    } else {
        output::stdout(&report.to_text())?;
    }
    Ok(Outcome::Code(report.exit_code))
}

/// `starris sweep` without `--slurm`: one shard here, its summary to `summary` if asked.
fn run_shard(
    request: sweep::SweepRequest,
    summary: Option<PathBuf>,
    force: bool,
) -> anyhow::Result<Outcome> {
    if let Some(path) = &summary {
        output::refuse_existing(path, force)?;
    }
    let done = match sweep::sweep(request)? {
        sweep::SweepEnd::Finished(done) => done,
        sweep::SweepEnd::Stopped(message) => {
            output::progress_line(&message);
            return Ok(Outcome::Code(signals::STOPPED_EXIT_CODE));
        }
    };
    if let Some(path) = summary {
        let json = serde_json::to_string_pretty(&done.summary)? + "\n";
        output::write_atomically(&path, json.as_bytes())?;
    }
    output::stdout(&done.text)?;
    Ok(Outcome::Passed)
}

/// `starris sweep --slurm`: expands the sweep (refusing an invalid one before anything is
/// submitted), then writes and submits the scripts, or prints them.
fn submit_to_slurm(
    spec_path: PathBuf,
    out: PathBuf,
    (threads, quick): (Option<usize>, bool),
    args: SlurmArgs,
) -> anyhow::Result<Outcome> {
    let expanded = sweep::expand(&spec_path, threads, quick)?;
    let request = slurm::SlurmRequest {
        spec_path,
        out,
        threads: expanded.threads,
        quick,
        shards: args.tasks,
        max_array_size: args.max_array_size,
        throttle: args.throttle,
        time: args.time,
        sbatch_args: args.sbatch,
        dry_run: args.dry_run,
    };
    let record = || sweep::prepare_folder(&request.out, &expanded.manifest);
    output::stdout(&slurm::submit(&request, expanded.cases.len(), record)?)?;
    Ok(Outcome::Passed)
}

/// Reads a scenario from a file or standard input (`-`), applies the objective flags and
/// validates it.
fn read_scenario(
    path: &Path,
    objective: &objective::ObjectiveArgs,
) -> anyhow::Result<ValidScenario> {
    let (text, is_json) = if path == Path::new("-") {
        let mut bytes = Vec::new();
        std::io::stdin()
            .read_to_end(&mut bytes)
            .context("reading the scenario from standard input")?;
        let text = output::utf8_text(bytes).context("reading the scenario from standard input")?;
        let is_json = text.trim_start().starts_with('{');
        (text, is_json)
    } else {
        let text = output::read_text(path, "scenario")?;
        (text, path.extension().is_some_and(|e| e == "json"))
    };
    let scenario = if is_json { Scenario::from_json(&text) } else { Scenario::from_toml(&text) };
    let scenario = scenario.with_context(|| format!("scenario {} is not valid", path.display()))?;
    let scenario = objective.apply(scenario)?;
    scenario.validate().with_context(|| format!("scenario {} is not valid", path.display()))
}
