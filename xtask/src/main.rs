//! `cargo xtask`: project automation that needs no tool beyond cargo (reproduce-paper, regimes,
//! beamformers, objectives, bench, downstream).

mod beamformer_data;
mod beamformer_report;
mod beamformers;
mod bench;
mod claims;
mod data;
mod downstream;
mod figures;
mod files;
mod objectives;
mod paper;
mod regime_data;
mod regime_figures;
mod regime_report;
mod regimes;
mod report;
mod sdpa;
mod sweeps;

use std::path::PathBuf;

use anyhow::{Context, bail};
use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(about = "starris project automation", version)]
struct Cli {
    #[command(subcommand)]
    task: Task,
}

#[derive(Subcommand)]
enum Task {
    /// Regenerate the letter's Fig. 2(a), 2(b), 2(c) (data as CSV and JSON, figures as SVG and
    /// PNG) and REPORT.md. Builds the release binary and runs the experiments as a sweep: cases
    /// already finished (same inputs) are not recomputed, so a killed run resumes.
    ReproducePaper {
        /// Fewer M (10, 40) and two seeds: minutes instead of tens of minutes.
        #[arg(long)]
        quick: bool,
        /// Number of fading seeds (1…S) [default: 5 full, 2 quick].
        #[arg(long)]
        seeds: Option<u64>,
        /// Threads per case [default: the machine's cores].
        #[arg(long)]
        threads: Option<usize>,
        /// Output folder, relative to the workspace root [default: results/paper, or
        /// results/paper-quick with --quick].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Base scenario (TOML, or JSON when it ends in .json) instead of the paper's default
        /// (scenarios/paper.toml); every experiment varies it as it varies the default.
        #[arg(long)]
        scenario: Option<PathBuf>,
    },
    /// The regime study: MODEL.md §7's claims under weakened or removed direct links and per-slot
    /// or per-flight fading (a grid fixed in advance), every run checked against the hand-made
    /// solution; writes REPORT.md, CSV, JSON and figures. Cached and resumable as
    /// reproduce-paper.
    Regimes {
        /// L ∈ {0, none}, fading per slot, M ∈ {10, 40}, seeds 1–2: a few minutes.
        #[arg(long)]
        quick: bool,
        /// Threads per case [default: the machine's cores].
        #[arg(long)]
        threads: Option<usize>,
        /// Output folder, relative to the workspace root [default: results/regimes, or
        /// results/regimes-quick with --quick].
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// The fast beamformers (aligned, gradient) against SROCR: per slot on the straight line and
    /// on SROCR's converged trajectories, whole runs, and scaling to M = 1024; writes REPORT.md,
    /// CSV and figures (issue 21's grid, fixed in advance).
    Beamformers {
        /// M ∈ {10, 40}, seed 1, scaling M ∈ {16, 64, 256, 1024} (SROCR to M = 64): two minutes.
        #[arg(long)]
        quick: bool,
        /// Threads of each whole run and beamforming block (the scaling study uses one) [default:
        /// the machine's cores].
        #[arg(long)]
        threads: Option<usize>,
        /// Output folder, relative to the workspace root [default: results/beamformers, or
        /// results/beamformers-quick with --quick].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Only rewrite REPORT.md and the figures from the CSVs already in the output folder.
        #[arg(long)]
        report_only: bool,
    },
    /// Whole runs per objective (MODEL.md §9) on the default scenario and without direct links,
    /// with gradient and SROCR, each scored on its own objective against the sum-rate run and
    /// the hand-made solution; writes REPORT.md and runs.csv.
    Objectives {
        /// Threads per run [default: the machine's cores].
        #[arg(long)]
        threads: Option<usize>,
        /// Output folder, relative to the workspace root [default: results/objectives].
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Run the criterion benchmarks of every layer (per-slot SDP, beamforming, trajectory,
    /// power, whole runs) and write their medians into docs/performance.md's summary table.
    Bench {
        /// Criterion's quick mode: fewer samples, minutes instead of tens of minutes.
        #[arg(long)]
        quick: bool,
        /// Also the SDPLIB set (adds minutes).
        #[arg(long)]
        sdplib: bool,
    },
    /// starris-sdp against SDPA on the in-repository SDPLIB problems, interleaved in one run: a
    /// Markdown table (time, iterations, status, objective of each) and the time ratios. Needs
    /// python3 with `pip install sdpa-python`; says it skipped otherwise.
    Sdpa {
        /// Alternating solves per problem and side; the fastest of each counts.
        #[arg(long, default_value_t = 3)]
        repeats: usize,
    },
    /// Build and run a throwaway crate outside the workspace that depends on starris-channel and
    /// starris-sdp by path, so that both work as plain dependencies of someone else's crate.
    Downstream,
}

/// The machine's cores.
fn default_threads() -> usize {
    std::thread::available_parallelism().map_or(1, usize::from)
}

fn main() -> anyhow::Result<()> {
    match Cli::parse().task {
        Task::ReproducePaper { quick, seeds, threads, out, scenario } => {
            let seeds = seeds.unwrap_or(if quick { 2 } else { 5 });
            if seeds == 0 {
                bail!("--seeds must be at least 1");
            }
            let threads = threads.unwrap_or_else(default_threads);
            let plan = data::Plan {
                elements: if quick { vec![10, 40] } else { vec![10, 20, 30, 40, 50] },
                seeds: (1..=seeds).collect(),
                threads,
                out: out.unwrap_or_else(|| {
                    PathBuf::from(if quick { "results/paper-quick" } else { "results/paper" })
                }),
                quick,
                scenario: match scenario {
                    Some(path) => {
                        let read = paper::read_scenario(&path)?;
                        Some((path, read))
                    }
                    None => None,
                },
            };
            files::list("reproduce-paper", paper::reproduce(&plan)?)
        }
        Task::Regimes { quick, threads, out } => {
            let plan = regime_data::RegimePlan {
                quick,
                threads: threads.unwrap_or_else(default_threads),
                out: out.unwrap_or_else(|| {
                    PathBuf::from(if quick { "results/regimes-quick" } else { "results/regimes" })
                }),
            };
            files::list("regimes", regimes::regimes(&plan)?)
        }
        Task::Beamformers { quick, threads, out, report_only } => {
            let out = beamformers::out_dir(quick, out);
            if report_only {
                return beamformers::report_only(quick, &out);
            }
            beamformers::beamformers(quick, threads.unwrap_or_else(default_threads), &out)
        }
        Task::Objectives { threads, out } => {
            let plan = objectives::ObjectivesPlan {
                threads: threads.unwrap_or_else(default_threads),
                out: out.unwrap_or_else(|| PathBuf::from("results/objectives")),
            };
            files::list("objectives", objectives::objectives(&plan)?)
        }
        Task::Bench { quick, sdplib } => {
            let path = bench::bench(quick, sdplib)?;
            use std::io::Write;
            let line = format!("wrote the summary table of {}\n", path.display());
            std::io::stdout().write_all(line.as_bytes()).context("writing to standard output")
        }
        Task::Sdpa { repeats } => {
            let report = sdpa::compare(&sweeps::workspace_root(), repeats)?;
            use std::io::Write;
            std::io::stdout().write_all(report.as_bytes()).context("writing to standard output")
        }
        Task::Downstream => {
            let output = downstream::downstream()?;
            use std::io::Write;
            std::io::stdout().write_all(output.as_bytes()).context("writing to standard output")
        }
    }
}
