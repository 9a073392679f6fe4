//! `cargo xtask beamformers`: the fast beamformers (`aligned`, `gradient`) against SROCR slot by
//! slot, in whole runs of Algorithm 4 and in their scaling with M, with the release binary. The
//! whole runs are sweeps, one per beamformer (cached, and every result re-evaluated by `starris
//! merge`); each beamforming block is one `starris beamform` on the machine's threads, one at a
//! time. The grid and statistics are in `beamformer_data.rs`, the outputs in
//! `beamformer_report.rs`; writes results/beamformers/.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{Context, bail};
use starris::{RunResult, Scenario, Scheme};

use crate::beamformer_data::{
    Beamformed, METHODS, PerSlot, Plan, Runs, SCALING_SLOTS, SCHEMES, ScalingRow, WholeRun, median,
    read_outputs,
};
use crate::beamformer_report::write_outputs;
use crate::files::write_atomically;
use crate::sweeps::{Sweep, Sweeper, workspace_root};

/// Progress on standard error (standard output lists the files written).
fn say(line: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stderr(), "{line}");
}

/// Runs the binary once and returns its standard output; fails on a non-zero exit.
fn starris(binary: &Path, args: &[String]) -> anyhow::Result<String> {
    let output = Command::new(binary)
        .args(args)
        .output()
        .with_context(|| format!("running {}", binary.display()))?;
    if !output.status.success() {
        bail!("starris {} failed: {}", args.join(" "), String::from_utf8_lossy(&output.stderr));
    }
    Ok(String::from_utf8_lossy(&output.stdout).into_owned())
}

fn args(parts: &[&str]) -> Vec<String> {
    parts.iter().map(|p| (*p).to_owned()).collect()
}

fn text(path: &Path) -> String {
    path.to_string_lossy().into_owned()
}

/// The task: writes `out` (REPORT.md, CSV, figures); its work files go to `out/work`.
pub(crate) fn beamformers(quick: bool, threads: usize, out: &Path) -> anyhow::Result<()> {
    let plan = Plan::new(quick);
    let root = workspace_root();
    let work = Work::create(out.join("work"))?;
    work.write_scenarios(&plan)?;
    let mut sweeper = Sweeper::new(&root, threads, "beamformers")?;
    let (runs, srocr_files) = whole_runs(&mut sweeper, &plan, &work)?;
    let binary = sweeper.binary().to_path_buf();
    let per_slot = per_slot_blocks(&binary, &plan, &work, &srocr_files, threads)?;
    let mut one_core = Sweeper::new(&root, 1, "beamformers")?;
    let scaling = scaling(&mut one_core, &plan, &work)?;
    write_outputs(out, &plan, &per_slot, &runs, &scaling, quick)
}

/// Rewrites REPORT.md and the figures, and the CSVs unchanged, from the CSVs a run of the same
/// mode left in `out`: no computation.
pub(crate) fn report_only(quick: bool, out: &Path) -> anyhow::Result<()> {
    let (per_slot, runs, scaling) = read_outputs(out)?;
    write_outputs(out, &Plan::new(quick), &per_slot, &runs, &scaling, quick)
}

/// The comparison's working folder: a scenario per M and seed (what `starris beamform` reads),
/// a sweep folder per beamformer.
struct Work {
    dir: PathBuf,
}

impl Work {
    fn create(dir: PathBuf) -> anyhow::Result<Work> {
        let scenarios = dir.join("scenarios");
        std::fs::create_dir_all(&scenarios)
            .with_context(|| format!("creating {}", scenarios.display()))?;
        Ok(Work { dir })
    }

    fn scenario(&self, m: usize, seed: u64) -> PathBuf {
        self.dir.join(format!("scenarios/m{m}-s{seed}.toml"))
    }

    /// The folder of the sweep `name` (a beamformer's whole runs, or a scaling run).
    fn sweep(&self, name: &str) -> PathBuf {
        self.dir.join(name)
    }

    /// The default scenario at every M of the plan and every seed.
    fn write_scenarios(&self, plan: &Plan) -> anyhow::Result<()> {
        let mut all_elements: Vec<usize> = plan
            .per_slot_elements
            .iter()
            .chain(&plan.whole_elements)
            .chain(&plan.scaling_elements)
            .copied()
            .collect();
        all_elements.sort_unstable();
        all_elements.dedup();
        for &m in &all_elements {
            for &seed in &plan.seeds {
                let mut scenario = Scenario::paper();
                scenario.surface.elements = m;
                scenario.seed = seed;
                write_atomically(&self.scenario(m, seed), scenario.to_toml().as_bytes())?;
            }
        }
        Ok(())
    }
}

/// The grid of a sweep over the element counts `elements`.
fn elements_grid(elements: &[usize]) -> BTreeMap<String, Vec<serde_json::Value>> {
    BTreeMap::from([(
        "surface.elements".to_owned(),
        elements.iter().map(|&m| serde_json::json!(m)).collect(),
    )])
}

/// SROCR's converged results by (scheme, M, seed): the start of the per-slot study.
type SrocrFiles = BTreeMap<(Scheme, usize, u64), PathBuf>;

/// The whole runs, a sweep per beamformer on the default scenario: SROCR's on every per-slot
/// and whole-run grid point (its converged trajectory is a start of the per-slot study), the
/// fast methods' on the whole-run grid. `starris merge` re-evaluates every result.
fn whole_runs(
    sweeper: &mut Sweeper,
    plan: &Plan,
    work: &Work,
) -> anyhow::Result<(Runs, SrocrFiles)> {
    let mut srocr_elements = plan.per_slot_elements.clone();
    srocr_elements.extend(&plan.whole_elements);
    srocr_elements.sort_unstable();
    srocr_elements.dedup();
    let (mut runs, mut srocr_files): (Runs, SrocrFiles) = (BTreeMap::new(), BTreeMap::new());
    for method in METHODS {
        let elements = if method == "srocr" { &srocr_elements } else { &plan.whole_elements };
        say(&format!("beamformers: whole runs with {method}"));
        let results = sweeper.run_files(&Sweep {
            dir: work.sweep(&format!("whole-{method}")),
            scenario: None,
            schemes: &SCHEMES,
            seeds: &plan.seeds,
            grid: elements_grid(elements),
            beamformer: Some(method),
        })?;
        for (path, result) in results {
            let key = (result.scheme, result.scenario.surface.elements, result.scenario.seed);
            let run = WholeRun {
                objective_bps_hz: result.objective_bps_hz,
                time_s: result.timings.total_s,
            };
            runs.insert((method.to_owned(), key.0, key.1, key.2), run);
            if method == "srocr" {
                srocr_files.insert(key, path);
            }
        }
    }
    Ok((runs, srocr_files))
}

/// Per slot: every method's beamforming block from the straight line and from SROCR's
/// converged trajectory, one `starris beamform` at a time on `threads` threads.
fn per_slot_blocks(
    binary: &Path,
    plan: &Plan,
    work: &Work,
    srocr_files: &SrocrFiles,
    threads: usize,
) -> anyhow::Result<PerSlot<'static>> {
    let mut blocks: PerSlot<'static> = BTreeMap::new();
    for start in ["straight-line", "converged"] {
        for &m in &plan.per_slot_elements {
            for &seed in &plan.seeds {
                for scheme in SCHEMES {
                    for method in METHODS {
                        let mut job = args(&[
                            "beamform",
                            &text(&work.scenario(m, seed)),
                            "--scheme",
                            scheme.name(),
                            "--beamformer",
                            method,
                            "--threads",
                            &threads.to_string(),
                            "--json",
                        ]);
                        if start == "converged" {
                            let result = srocr_files
                                .get(&(scheme, m, seed))
                                .context("no SROCR run to start from")?;
                            job.extend(args(&["--result", &text(result)]));
                        }
                        let output = starris(binary, &job)?;
                        let block = serde_json::from_str::<Beamformed>(&output)
                            .context("reading starris beamform --json")?;
                        blocks.insert((start, scheme, m, seed, method), block);
                    }
                }
            }
        }
        say(&format!("beamformers: beamforming blocks from the {start} done"));
    }
    Ok(blocks)
}

/// The scaling study on one thread, one process at a time (so that timings do not share the
/// cores): slots 14 and 15 of the straight line, and a whole run as a one-case sweep.
fn scaling(one_core: &mut Sweeper, plan: &Plan, work: &Work) -> anyhow::Result<Vec<ScalingRow>> {
    let binary = one_core.binary().to_path_buf();
    let mut rows = Vec::new();
    for method in METHODS {
        for &m in &plan.scaling_elements {
            let scenario = text(&work.scenario(m, 1));
            let mut job = args(&["beamform", &scenario, "--beamformer", method, "--json"]);
            for slot in SCALING_SLOTS {
                job.extend(args(&["--slot", slot]));
            }
            let block: Beamformed = serde_json::from_str(&starris(&binary, &job)?)?;
            let slot_s = median(block.slots.iter().map(|s| s.time_s).collect());
            let whole_s = if method != "srocr" || m <= plan.srocr_whole_max {
                let results: Vec<RunResult> = one_core.run(&Sweep {
                    dir: work.sweep(&format!("scaling-{method}-m{m}")),
                    scenario: None,
                    schemes: &[Scheme::EnergySplitting],
                    seeds: &[1],
                    grid: elements_grid(&[m]),
                    beamformer: Some(method),
                })?;
                results.first().map(|run| run.timings.total_s)
            } else {
                None
            };
            say(&format!("beamformers: scaling {method} M = {m}: {slot_s:.4} s per slot"));
            rows.push(ScalingRow { method, elements: m, slot_s, whole_s });
            if method == "srocr"
                && (slot_s > plan.srocr_slot_limit_s || m >= plan.srocr_scaling_max)
            {
                break;
            }
        }
    }
    Ok(rows)
}

/// The task's output folder.
pub(crate) fn out_dir(quick: bool, out: Option<PathBuf>) -> PathBuf {
    let root = crate::sweeps::workspace_root();
    out.map_or_else(
        || root.join(if quick { "results/beamformers-quick" } else { "results/beamformers" }),
        |o| root.join(o),
    )
}
