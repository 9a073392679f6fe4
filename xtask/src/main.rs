//! `cargo xtask`: project automation that needs no tool beyond cargo.
//!
//! Tasks land here as the workspace grows; each one that is not built yet says so and fails.

use anyhow::bail;
use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(about = "starris project automation", version)]
struct Cli {
    #[command(subcommand)]
    task: Task,
}

#[derive(Subcommand)]
enum Task {
    /// Regenerate the letter's figures and REPORT.md under results/paper/ (issue 7).
    ReproducePaper,
    /// Run the criterion benchmarks and write docs/performance.md (issue 7).
    Bench,
}

fn main() -> anyhow::Result<()> {
    match Cli::parse().task {
        Task::ReproducePaper => bail!(
            "reproduce-paper is not available yet: it needs the joint optimiser (issues 6 and 7); \
             see README.md for what works today"
        ),
        Task::Bench => {
            bail!("bench is not available yet: the benchmarks arrive with issues 3 and 7")
        }
    }
}
