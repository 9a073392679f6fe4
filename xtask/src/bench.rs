//! `cargo xtask bench`: runs the criterion benchmarks of every layer and writes their medians
//! into the summary table of docs/performance.md, with the machine and the commands.

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{Context, bail};
use serde::Deserialize;

use crate::files::write_atomically;
use crate::sweeps::workspace_root;

/// The benchmarks of the summary: package, bench target, criterion filter, what it measures.
const BENCHES: [(&str, &str, &str); 5] = [
    ("starris-sdp", "sdp", "p3/"),
    ("starris-srocr", "srocr", ""),
    ("starris-trajectory", "trajectory", ""),
    ("starris-power", "power", ""),
    ("starris", "joint", ""),
];

/// What each criterion group measures, for the table.
fn describe(group: &str) -> &'static str {
    match group {
        "p3" => "one P3-shaped SDP (native solver, 1 core), by M",
        "sdplib" => "one SDPLIB problem (native solver)",
        "srocr" => "beamforming (Algorithm 1): one slot by M, or the 30-slot block",
        "trajectory" => "trajectory block (Algorithm 2): one P6 step or the whole loop",
        "power" => "power block (Algorithm 3), 30 slots",
        "joint" => "one whole run of Algorithm 4, energy splitting",
        "objectives" => {
            "one whole run, energy splitting, by beamformer and objective (MODEL.md §9)"
        }
        _ => "",
    }
}

const BEGIN: &str = "<!-- xtask-bench:begin -->";
const END: &str = "<!-- xtask-bench:end -->";

#[derive(Deserialize)]
struct BenchmarkId {
    group_id: String,
    full_id: String,
}

#[derive(Deserialize)]
struct Estimate {
    point_estimate: f64,
}

#[derive(Deserialize)]
struct Estimates {
    median: Estimate,
}

/// Every `new/benchmark.json` under `dir`.
fn find(dir: &Path, found: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for entry in entries.flatten() {
        let path = entry.path();
        if path.is_dir() {
            find(&path, found);
        } else if path.ends_with("new/benchmark.json") {
            found.push(path);
        }
    }
}

fn human(ns: f64) -> String {
    if ns >= 1e9 {
        format!("{:.2} s", ns / 1e9)
    } else if ns >= 1e6 {
        format!("{:.1} ms", ns / 1e6)
    } else {
        format!("{:.1} µs", ns / 1e3)
    }
}

fn shell(program: &str, args: &[&str]) -> Option<String> {
    let out = Command::new(program).args(args).output().ok()?;
    out.status.success().then(|| String::from_utf8_lossy(&out.stdout).trim().to_owned())
}

/// Runs the benchmarks (criterion's `--quick` mode when `quick`) and rewrites the table.
pub(crate) fn bench(quick: bool, with_sdplib: bool) -> anyhow::Result<PathBuf> {
    let root = workspace_root();
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let mut commands = Vec::new();
    for (package, bench, filter) in BENCHES {
        let filter = if package == "starris-sdp" && with_sdplib { "" } else { filter };
        let mut args = vec!["bench", "-p", package, "--bench", bench, "--"];
        if !filter.is_empty() {
            args.push(filter);
        }
        if quick {
            args.push("--quick");
        }
        commands.push(format!("cargo {}", args.join(" ")));
        let status = Command::new(&cargo)
            .args(&args)
            .current_dir(&root)
            .status()
            .context("running cargo bench")?;
        if !status.success() {
            bail!("cargo {} failed", args.join(" "));
        }
    }
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map_or_else(|| root.join("target"), |d| root.join(PathBuf::from(d)));
    let mut files = Vec::new();
    find(&target.join("criterion"), &mut files);
    let mut rows = Vec::new();
    for file in files {
        let id: BenchmarkId = serde_json::from_str(&std::fs::read_to_string(&file)?)
            .with_context(|| format!("reading {}", file.display()))?;
        if describe(&id.group_id).is_empty() || (id.group_id == "sdplib" && !with_sdplib) {
            continue;
        }
        let estimates_path = file.with_file_name("estimates.json");
        let estimates: Estimates = serde_json::from_str(&std::fs::read_to_string(&estimates_path)?)
            .with_context(|| format!("reading {}", estimates_path.display()))?;
        rows.push((id.group_id, id.full_id, estimates.median.point_estimate));
    }
    rows.sort_by(|a, b| a.0.cmp(&b.0).then_with(|| natural(&a.1).cmp(&natural(&b.1))));
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|t| {
            t.lines()
                .find(|l| l.starts_with("model name"))
                .map(|l| l.split(':').nth(1).unwrap_or("").trim().to_owned())
        })
        .unwrap_or_else(|| "unknown CPU".to_owned());
    let cores = std::thread::available_parallelism().map_or(1, usize::from);
    let date = shell("date", &["-u", "+%Y-%m-%d"]).unwrap_or_else(|| "unknown date".to_owned());
    let mut table = format!(
        "{BEGIN}\n## Summary (written by `cargo xtask bench{}`)\n\nMachine: {cpu}, {cores} cores; \
         {date}; criterion medians{}. Commands:\n\n```sh\n{}\n```\n\n| benchmark | measures | median |\n|---|---|---:|\n",
        if quick { " --quick" } else { "" },
        if quick { " in criterion's --quick mode (fewer samples)" } else { "" },
        commands.join("\n")
    );
    for (group, id, ns) in &rows {
        table += &format!("| `{id}` | {} | {} |\n", describe(group), human(*ns));
    }
    table += &objective_ratios(&rows);
    table += END;
    let path = root.join("docs/performance.md");
    let text =
        std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    let updated = match (text.find(BEGIN), text.find(END)) {
        (Some(a), Some(b)) if a < b => format!("{}{table}{}", &text[..a], &text[b + END.len()..]),
        _ => {
            // First run: the summary goes right after the introduction (before the first `## `).
            let at = text.find("\n## ").map_or(text.len(), |i| i + 1);
            format!("{}{table}\n\n{}", &text[..at], &text[at..])
        }
    };
    write_atomically(&path, updated.as_bytes())?;
    Ok(path)
}

/// The whole runs per objective as multiples of the sum-rate run with the same beamformer.
fn objective_ratios(rows: &[(String, String, f64)]) -> String {
    let runs: Vec<(&str, &str, f64)> = rows
        .iter()
        .filter(|(group, ..)| group == "objectives")
        .filter_map(|(_, id, ns)| {
            let mut parts = id.rsplit('/');
            let kind = parts.next()?;
            Some((parts.next()?, kind, *ns))
        })
        .collect();
    let mut text = String::new();
    for &(beamformer, kind, ns) in &runs {
        let base = runs.iter().find(|r| r.0 == beamformer && r.1 == "sum-rate");
        if let (Some(&(_, _, base_ns)), true) = (base, kind != "sum-rate") {
            if text.is_empty() {
                text = "\nWhole runs per objective as multiples of the sum-rate run with the same \
                        beamformer (medians above):\n\n| beamformer | objective | time / sum-rate \
                        run's |\n|---|---|---:|\n"
                    .to_owned();
            }
            text += &format!("| {beamformer} | {kind} | {:.2} |\n", ns / base_ns);
        }
    }
    text
}

/// Sort key that orders `slot/10` before `slot/100`.
fn natural(id: &str) -> Vec<(String, u64)> {
    id.split('/')
        .map(|part| match part.parse::<u64>() {
            Ok(n) => (String::new(), n),
            Err(_) => (part.to_owned(), 0),
        })
        .collect()
}
