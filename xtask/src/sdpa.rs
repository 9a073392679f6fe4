//! `cargo xtask sdpa`: starris-sdp and SDPA side by side on the in-repository SDPLIB problems,
//! interleaved in one run, as a Markdown table with the time ratios and their geometric mean.

use std::path::Path;
use std::process::Command;

use anyhow::{Context, bail};
use serde::Deserialize;

use crate::sweeps::release_binary;

/// What `starris sdp --json` reports, the fields used here.
#[derive(Deserialize)]
struct Ours {
    status: String,
    iterations: u64,
    primal_objective: f64,
    time_s: f64,
}

/// What `benches/sdpa_baseline.py` prints.
#[derive(Deserialize)]
struct Theirs {
    time_s: f64,
    iterations: u64,
    phase: String,
    primal_objective: f64,
}

/// One problem's row: the fastest of the repeats on each side, and the last answers.
struct Row {
    problem: String,
    ours: Ours,
    theirs: Theirs,
}

/// Exit code of the baseline script when sdpa-python is missing.
const NOT_INSTALLED: i32 = 3;

/// Runs the comparison with `repeats` alternating solves per problem and side; returns the
/// report (or the reason it was skipped).
pub(crate) fn compare(root: &Path, repeats: usize) -> anyhow::Result<String> {
    if repeats == 0 {
        bail!("--repeats must be at least 1");
    }
    let script = root.join("crates/starris-sdp/benches/sdpa_baseline.py");
    let folder = root.join("crates/starris-sdp/tests/data/sdplib");
    let mut files: Vec<_> = std::fs::read_dir(&folder)
        .with_context(|| format!("reading {}", folder.display()))?
        .filter_map(|entry| entry.ok().map(|e| e.path()))
        .filter(|path| path.extension().is_some_and(|e| e == "dat-s"))
        .collect();
    files.sort();
    let (binary, _) = release_binary(root)?;
    let mut rows = Vec::with_capacity(files.len());
    for file in &files {
        let problem =
            file.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        let (mut ours, mut theirs): (Option<Ours>, Option<Theirs>) = (None, None);
        for _ in 0..repeats {
            let output = Command::new(&binary)
                .args(["sdp", "--json"])
                .arg(file)
                .output()
                .with_context(|| format!("running {}", binary.display()))?;
            let run: Ours = serde_json::from_slice(&output.stdout)
                .with_context(|| format!("reading starris sdp --json of {problem}"))?;
            if ours.as_ref().is_none_or(|o| run.time_s < o.time_s) {
                ours = Some(run);
            }
            let output = Command::new("python3")
                .arg(&script)
                .arg(file)
                .stderr(std::process::Stdio::null())
                .output()
                .context("running python3 (needed for the SDPA baseline)")?;
            if output.status.code() == Some(NOT_INSTALLED) {
                return Ok(
                    "skipped: sdpa-python is not installed (pip install sdpa-python)\n".into()
                );
            }
            if !output.status.success() {
                bail!("{} failed on {problem} ({})", script.display(), output.status);
            }
            // SDPA's C++ core prints its warnings to standard output too: the report is the
            // last line.
            let stdout = String::from_utf8_lossy(&output.stdout);
            let last = stdout.lines().rfind(|line| line.starts_with('{')).unwrap_or_default();
            let run: Theirs = serde_json::from_str(last)
                .with_context(|| format!("reading the SDPA baseline of {problem}"))?;
            if theirs.as_ref().is_none_or(|t| run.time_s < t.time_s) {
                theirs = Some(run);
            }
        }
        let (Some(ours), Some(theirs)) = (ours, theirs) else { unreachable!("repeats ≥ 1") };
        rows.push(Row { problem, ours, theirs });
    }
    Ok(report(&rows, repeats))
}

/// The Markdown table and the summary over the problems with a solution (the infeasible ones,
/// certified by both, excluded as the issue asks).
fn report(rows: &[Row], repeats: usize) -> String {
    let mut text = format!(
        "Fastest of {repeats} alternating solves per side; starris-sdp's `time_s` from \
         `starris sdp --json` (release, one thread), SDPA's own solve time from \
         `benches/sdpa_baseline.py` (sdpa-python, one thread, default parameters). Objectives in \
         the SDPA file's convention.\n\n\
         | problem | starris-sdp | iterations | status | objective | SDPA | iterations | phase | \
         objective | ratio |\n|---|---:|---:|---|---:|---:|---:|---|---:|---:|\n"
    );
    let mut logs = Vec::new();
    let mut worst: Option<(f64, &str)> = None;
    for row in rows {
        let ratio = row.ours.time_s / row.theirs.time_s;
        text += &format!(
            "| {} | {:.2} ms | {} | {} | {:.8e} | {:.2} ms | {} | {} | {:.8e} | {:.2} |\n",
            row.problem,
            1e3 * row.ours.time_s,
            row.ours.iterations,
            row.ours.status,
            row.ours.primal_objective,
            1e3 * row.theirs.time_s,
            row.theirs.iterations,
            row.theirs.phase,
            row.theirs.primal_objective,
            ratio
        );
        if !row.ours.status.contains("infeasible") {
            logs.push(ratio.ln());
            if worst.is_none_or(|(w, _)| ratio > w) {
                worst = Some((ratio, &row.problem));
            }
        }
    }
    if let Some((ratio, problem)) = worst {
        let mean = (logs.iter().sum::<f64>() / logs.len() as f64).exp();
        text += &format!(
            "\nOver the {} problems with a solution: geometric mean of the time ratio \
             starris-sdp / SDPA {mean:.2}, largest {ratio:.2} ({problem}).\n",
            logs.len()
        );
    }
    text
}
