//! `cargo xtask beamformers`: the fast beamformers (`aligned`, `gradient`) against SROCR slot by
//! slot, in whole runs of Algorithm 4 and in their scaling with M, with the release binary
//! (`starris beamform`, `starris run`, `starris evaluate`); writes results/beamformers/.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Mutex;

use anyhow::{Context, bail};
use serde::Deserialize;
use starris::{RunResult, Scenario, Scheme};

use crate::figures::{self, LinePanels, Series};
use crate::files::write_atomically;
use crate::sweeps::release_binary;

const METHODS: [&str; 3] = ["srocr", "aligned", "gradient"];
const FAST: [&str; 2] = ["aligned", "gradient"];
const SCHEMES: [Scheme; 3] =
    [Scheme::EnergySplitting, Scheme::ModeSelection, Scheme::ConventionalRis];
/// The slots timed in the scaling study (the middle of the flight, each from its own start).
const SCALING_SLOTS: [&str; 2] = ["14", "15"];
/// A method's per-slot rate counts as matching SROCR's from this fraction of it.
const MATCH: f64 = 0.999;

/// The grid, fixed before any result is seen (issue 21).
struct Plan {
    per_slot_elements: Vec<usize>,
    seeds: Vec<u64>,
    whole_elements: Vec<usize>,
    scaling_elements: Vec<usize>,
    /// SROCR's scaling stops after the first M whose slot takes longer than this…
    srocr_slot_limit_s: f64,
    /// … or at this M.
    srocr_scaling_max: usize,
    /// Whole SROCR runs in the scaling study up to this M.
    srocr_whole_max: usize,
}

impl Plan {
    fn new(quick: bool) -> Plan {
        if quick {
            Plan {
                per_slot_elements: vec![10, 40],
                seeds: vec![1],
                whole_elements: vec![10],
                scaling_elements: vec![16, 64, 256, 1024],
                srocr_slot_limit_s: 60.0,
                srocr_scaling_max: 64,
                srocr_whole_max: 16,
            }
        } else {
            Plan {
                per_slot_elements: vec![10, 20, 30, 40, 50],
                seeds: (1..=5).collect(),
                whole_elements: vec![10, 30, 50],
                scaling_elements: vec![16, 32, 64, 128, 256, 512, 1024],
                srocr_slot_limit_s: 60.0,
                srocr_scaling_max: 1024,
                srocr_whole_max: 64,
            }
        }
    }
}

/// `starris beamform --json` as this task reads it.
#[derive(Debug, Clone, Deserialize)]
struct Beamformed {
    slots: Vec<BeamformedSlot>,
}

#[derive(Debug, Clone, Deserialize)]
struct BeamformedSlot {
    after_bps_hz: f64,
    time_s: f64,
}

/// Runs the binary with each argument list, `workers` at a time; returns their standard outputs
/// in order and fails on the first non-zero exit.
fn run_all(binary: &Path, jobs: &[Vec<String>], workers: usize) -> anyhow::Result<Vec<String>> {
    let next = Mutex::new(0usize);
    let outputs: Mutex<Vec<Option<anyhow::Result<String>>>> =
        Mutex::new((0..jobs.len()).map(|_| None).collect());
    std::thread::scope(|scope| {
        for _ in 0..workers.max(1) {
            scope.spawn(|| {
                loop {
                    let i = {
                        let mut next = next.lock().unwrap_or_else(|e| e.into_inner());
                        let i = *next;
                        *next += 1;
                        i
                    };
                    let Some(args) = jobs.get(i) else { break };
                    let outcome = Command::new(binary)
                        .args(args)
                        .output()
                        .with_context(|| format!("running {}", binary.display()))
                        .and_then(|o| {
                            if o.status.success() {
                                Ok(String::from_utf8_lossy(&o.stdout).into_owned())
                            } else {
                                bail!(
                                    "starris {} failed: {}",
                                    args.join(" "),
                                    String::from_utf8_lossy(&o.stderr)
                                )
                            }
                        });
                    outputs.lock().unwrap_or_else(|e| e.into_inner())[i] = Some(outcome);
                }
            });
        }
    });
    outputs
        .into_inner()
        .unwrap_or_else(|e| e.into_inner())
        .into_iter()
        .map(|o| o.unwrap_or_else(|| bail!("a job did not run")))
        .collect()
}

/// Progress on standard error (standard output lists the files written).
fn say(line: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stderr(), "{line}");
}

fn args(parts: &[&str]) -> Vec<String> {
    parts.iter().map(|p| (*p).to_owned()).collect()
}

/// `starris run` of one scheme with one beamformer on one core, into `out`.
fn run_job(scenario: &Path, scheme: Scheme, method: &str, out: &Path) -> Vec<String> {
    let (scenario, out) = (text(scenario), text(out));
    args(&[
        "run",
        &scenario,
        "--scheme",
        scheme.name(),
        "--beamformer",
        method,
        "--threads",
        "1",
        "--quiet",
        "--out",
        &out,
    ])
}

fn text(path: &Path) -> String {
    path.to_string_lossy().into_owned()
}

/// The task: writes `out` (REPORT.md, CSV, figures); its work files go to `out/work`.
pub(crate) fn beamformers(quick: bool, workers: usize, out: &Path) -> anyhow::Result<()> {
    let plan = Plan::new(quick);
    let root = crate::sweeps::workspace_root();
    let (binary, _) = release_binary(&root)?;
    let work = Work::create(out.join("work"))?;
    work.write_scenarios(&plan)?;
    let scenario_path = |m: usize, seed: u64| work.scenario(m, seed);
    let run_path =
        |method: &str, scheme: Scheme, m: usize, seed: u64| work.run(method, scheme, m, seed);
    let runs = whole_runs(&binary, &plan, &work, workers)?;
    let per_slot = per_slot_blocks(&binary, &plan, &work, workers)?;
    let scaling = scaling(&binary, &plan, &scenario_path, &run_path)?;
    write_outputs(out, &plan, &per_slot, &runs, &scaling, quick)
}

/// The comparison's working folder: a scenario per M and seed, a result per whole run.
struct Work {
    dir: PathBuf,
}

impl Work {
    fn create(dir: PathBuf) -> anyhow::Result<Work> {
        for folder in ["scenarios", "runs"] {
            std::fs::create_dir_all(dir.join(folder))
                .with_context(|| format!("creating {}", dir.join(folder).display()))?;
        }
        Ok(Work { dir })
    }

    fn scenario(&self, m: usize, seed: u64) -> PathBuf {
        self.dir.join(format!("scenarios/m{m}-s{seed}.toml"))
    }

    fn run(&self, method: &str, scheme: Scheme, m: usize, seed: u64) -> PathBuf {
        self.dir.join(format!("runs/{method}-{scheme}-m{m}-s{seed}.json"))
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

/// The whole runs, each evaluated: SROCR's on every per-slot and whole-run grid point (its
/// converged trajectory is a start of the per-slot study), the fast methods' on the whole-run
/// grid.
fn whole_runs(binary: &Path, plan: &Plan, work: &Work, workers: usize) -> anyhow::Result<Runs> {
    let mut whole: Vec<(&str, Scheme, usize, u64)> = Vec::new();
    let mut run_elements = plan.per_slot_elements.clone();
    run_elements.extend(&plan.whole_elements);
    run_elements.sort_unstable();
    run_elements.dedup();
    for &m in &run_elements {
        for &seed in &plan.seeds {
            for scheme in SCHEMES {
                for method in METHODS {
                    if method == "srocr" || plan.whole_elements.contains(&m) {
                        whole.push((method, scheme, m, seed));
                    }
                }
            }
        }
    }
    let jobs: Vec<Vec<String>> = whole
        .iter()
        .map(|&(method, scheme, m, seed)| {
            run_job(&work.scenario(m, seed), scheme, method, &work.run(method, scheme, m, seed))
        })
        .collect();
    say(&format!("beamformers: {} whole runs", jobs.len()));
    run_all(binary, &jobs, workers)?;
    let evaluations: Vec<Vec<String>> = whole
        .iter()
        .map(|&(method, scheme, m, seed)| {
            args(&[
                "evaluate",
                &text(&work.scenario(m, seed)),
                &text(&work.run(method, scheme, m, seed)),
            ])
        })
        .collect();
    run_all(binary, &evaluations, workers).context("a whole run failed starris evaluate")?;
    let mut runs: Runs = BTreeMap::new();
    for &(method, scheme, m, seed) in &whole {
        let path = work.run(method, scheme, m, seed);
        let result = RunResult::from_json(
            &std::fs::read_to_string(&path)
                .with_context(|| format!("reading {}", path.display()))?,
        )?;
        let run =
            WholeRun { objective_bps_hz: result.objective_bps_hz, time_s: result.timings.total_s };
        runs.insert((method.to_owned(), scheme, m, seed), run);
    }
    Ok(runs)
}

/// A per-slot case: start, scheme, M, seed, method.
type SlotCase = (&'static str, Scheme, usize, u64, &'static str);

/// Per slot: every method's beamforming block from the straight line and from SROCR's
/// converged trajectory.
fn per_slot_blocks(
    binary: &Path,
    plan: &Plan,
    work: &Work,
    workers: usize,
) -> anyhow::Result<BTreeMap<SlotCase, Beamformed>> {
    let mut cases: Vec<SlotCase> = Vec::new();
    for start in ["straight-line", "converged"] {
        for &m in &plan.per_slot_elements {
            for &seed in &plan.seeds {
                for scheme in SCHEMES {
                    for method in METHODS {
                        cases.push((start, scheme, m, seed, method));
                    }
                }
            }
        }
    }
    let jobs: Vec<Vec<String>> = cases
        .iter()
        .map(|&(start, scheme, m, seed, method)| {
            let mut job = args(&[
                "beamform",
                &text(&work.scenario(m, seed)),
                "--scheme",
                scheme.name(),
                "--beamformer",
                method,
                "--json",
            ]);
            if start == "converged" {
                job.extend(args(&["--result", &text(&work.run("srocr", scheme, m, seed))]));
            }
            job
        })
        .collect();
    say(&format!("beamformers: {} beamforming blocks", jobs.len()));
    let blocks = run_all(binary, &jobs, workers)?
        .iter()
        .map(|o| serde_json::from_str::<Beamformed>(o).context("reading starris beamform --json"))
        .collect::<anyhow::Result<Vec<_>>>()?;
    Ok(cases.into_iter().zip(blocks).collect())
}

/// Rewrites REPORT.md and the figures, and the CSVs unchanged, from the CSVs a run of the same
/// mode left in `out`: no computation.
pub(crate) fn report_only(quick: bool, out: &Path) -> anyhow::Result<()> {
    let plan = Plan::new(quick);
    let read = |name: &str| -> anyhow::Result<Vec<Vec<String>>> {
        let path = out.join(name);
        let text = std::fs::read_to_string(&path)
            .with_context(|| format!("reading {}", path.display()))?;
        Ok(text.lines().skip(1).map(|l| l.split(',').map(str::to_owned).collect()).collect())
    };
    let known = |names: &[&'static str], name: &str| -> anyhow::Result<&'static str> {
        names.iter().copied().find(|n| *n == name).with_context(|| format!("unknown name {name}"))
    };
    let mut per_slot: PerSlot<'static> = BTreeMap::new();
    for row in read("per_slot.csv")? {
        let key = (
            known(&["straight-line", "converged"], &row[0])?,
            row[1].parse::<Scheme>()?,
            row[2].parse()?,
            row[3].parse()?,
            known(&METHODS, &row[5])?,
        );
        let slot = BeamformedSlot { after_bps_hz: row[6].parse()?, time_s: row[9].parse()? };
        per_slot.entry(key).or_insert_with(|| Beamformed { slots: Vec::new() }).slots.push(slot);
    }
    let mut runs: Runs = BTreeMap::new();
    for row in read("whole_runs.csv")? {
        let run = WholeRun { objective_bps_hz: row[4].parse()?, time_s: row[7].parse()? };
        runs.insert((row[0].clone(), row[1].parse()?, row[2].parse()?, row[3].parse()?), run);
    }
    let scaling = read("scaling.csv")?
        .iter()
        .map(|row| {
            Ok(ScalingRow {
                method: known(&METHODS, &row[0])?,
                elements: row[1].parse()?,
                slot_s: row[2].parse()?,
                whole_s: if row[3].is_empty() { None } else { Some(row[3].parse()?) },
            })
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    write_outputs(out, &plan, &per_slot, &runs, &scaling, quick)
}

/// One row of the scaling study: a method at M, per-slot median and whole-run times.
struct ScalingRow {
    method: &'static str,
    elements: usize,
    slot_s: f64,
    whole_s: Option<f64>,
}

/// The scaling study, one process at a time (so that timings do not share the cores).
fn scaling(
    binary: &Path,
    plan: &Plan,
    scenario_path: &dyn Fn(usize, u64) -> PathBuf,
    run_path: &dyn Fn(&str, Scheme, usize, u64) -> PathBuf,
) -> anyhow::Result<Vec<ScalingRow>> {
    let mut rows = Vec::new();
    for method in METHODS {
        for &m in &plan.scaling_elements {
            let scenario = text(&scenario_path(m, 1));
            let mut job = args(&["beamform", &scenario, "--beamformer", method, "--json"]);
            for slot in SCALING_SLOTS {
                job.extend(args(&["--slot", slot]));
            }
            let output = run_all(binary, &[job], 1)?;
            let block: Beamformed = serde_json::from_str(&output[0])?;
            let slot_s = median(block.slots.iter().map(|s| s.time_s).collect());
            let whole_s = if method != "srocr" || m <= plan.srocr_whole_max {
                let result = run_path(&format!("scaling-{method}"), Scheme::EnergySplitting, m, 1);
                let job = run_job(&scenario_path(m, 1), Scheme::EnergySplitting, method, &result);
                run_all(binary, &[job], 1)?;
                let run = RunResult::from_json(&std::fs::read_to_string(&result)?)?;
                Some(run.timings.total_s)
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

fn median(mut values: Vec<f64>) -> f64 {
    quantile(&mut values, 0.5)
}

/// The q-quantile by linear interpolation between order statistics (NaN when empty).
fn quantile(values: &mut [f64], q: f64) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    values.sort_by(f64::total_cmp);
    let position = q * (values.len() - 1) as f64;
    let (low, high) = (position.floor() as usize, position.ceil() as usize);
    values[low] + (values[high] - values[low]) * (position - low as f64)
}

/// The least-squares slope of log time against log M: the fitted exponent.
fn exponent(points: &[(usize, f64)]) -> f64 {
    let xy: Vec<(f64, f64)> = points.iter().map(|&(m, t)| ((m as f64).ln(), t.ln())).collect();
    let n = xy.len() as f64;
    let (mx, my) =
        (xy.iter().map(|p| p.0).sum::<f64>() / n, xy.iter().map(|p| p.1).sum::<f64>() / n);
    let sxy: f64 = xy.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = xy.iter().map(|p| (p.0 - mx).powi(2)).sum();
    sxy / sxx
}

type PerSlot<'a> = BTreeMap<(&'a str, Scheme, usize, u64, &'a str), Beamformed>;
type Runs = BTreeMap<(String, Scheme, usize, u64), WholeRun>;

/// What the report reads of a whole run.
struct WholeRun {
    objective_bps_hz: f64,
    time_s: f64,
}

/// Per (start, scheme, M) and fast method: the per-slot ratios to SROCR and times.
struct SlotSummary {
    ratios: Vec<f64>,
    times_s: Vec<f64>,
    srocr_times_s: Vec<f64>,
}

fn slot_summaries<'a>(
    per_slot: &PerSlot<'a>,
) -> BTreeMap<(&'a str, Scheme, usize, &'a str), SlotSummary> {
    let mut summaries = BTreeMap::new();
    for (&(start, scheme, m, seed, method), block) in per_slot {
        if method == "srocr" {
            continue;
        }
        let srocr = &per_slot[&(start, scheme, m, seed, "srocr")];
        let entry = summaries.entry((start, scheme, m, method)).or_insert_with(|| SlotSummary {
            ratios: Vec::new(),
            times_s: Vec::new(),
            srocr_times_s: Vec::new(),
        });
        for (fast, slow) in block.slots.iter().zip(&srocr.slots) {
            entry.ratios.push(fast.after_bps_hz / slow.after_bps_hz);
            entry.times_s.push(fast.time_s);
            entry.srocr_times_s.push(slow.time_s);
        }
    }
    summaries
}

fn write_outputs(
    out: &Path,
    plan: &Plan,
    per_slot: &PerSlot<'_>,
    runs: &Runs,
    scaling: &[ScalingRow],
    quick: bool,
) -> anyhow::Result<()> {
    let mut csv = String::from(
        "start,scheme,elements,seed,slot,method,after_bps_hz,srocr_after_bps_hz,ratio_to_srocr,time_s\n",
    );
    for (&(start, scheme, m, seed, method), block) in per_slot {
        let srocr = &per_slot[&(start, scheme, m, seed, "srocr")];
        for (n, (s, r)) in block.slots.iter().zip(&srocr.slots).enumerate() {
            writeln!(
                csv,
                "{start},{scheme},{m},{seed},{n},{method},{},{},{},{}",
                s.after_bps_hz,
                r.after_bps_hz,
                s.after_bps_hz / r.after_bps_hz,
                s.time_s
            )?;
        }
    }
    write_atomically(&out.join("per_slot.csv"), csv.as_bytes())?;
    let mut csv = String::from(
        "method,scheme,elements,seed,objective_bps_hz,srocr_objective_bps_hz,ratio_to_srocr,time_s\n",
    );
    for ((method, scheme, m, seed), run) in runs {
        if !plan.whole_elements.contains(m) {
            continue;
        }
        let srocr = &runs[&("srocr".to_owned(), *scheme, *m, *seed)];
        writeln!(
            csv,
            "{method},{scheme},{m},{seed},{},{},{},{}",
            run.objective_bps_hz,
            srocr.objective_bps_hz,
            run.objective_bps_hz / srocr.objective_bps_hz,
            run.time_s
        )?;
    }
    write_atomically(&out.join("whole_runs.csv"), csv.as_bytes())?;
    let mut csv = String::from("method,elements,slot_median_s,whole_run_s\n");
    for row in scaling {
        writeln!(
            csv,
            "{},{},{},{}",
            row.method,
            row.elements,
            row.slot_s,
            row.whole_s.map_or_else(String::new, |t| t.to_string())
        )?;
    }
    write_atomically(&out.join("scaling.csv"), csv.as_bytes())?;
    let summaries = slot_summaries(per_slot);
    figures::register_font()?;
    let mut written = Vec::new();
    figures::draw(out, &ratio_figure(&summaries, plan), &mut written)?;
    figures::draw(out, &scaling_figure(scaling), &mut written)?;
    let report = report(plan, &summaries, runs, scaling, quick)?;
    write_atomically(&out.join("REPORT.md"), report.as_bytes())?;
    let mut files: Vec<PathBuf> = ["REPORT.md", "per_slot.csv", "whole_runs.csv", "scaling.csv"]
        .iter()
        .map(|f| out.join(f))
        .collect();
    files.extend(written);
    crate::files::list("beamformers", files)
}

fn ratio_figure(
    summaries: &BTreeMap<(&str, Scheme, usize, &str), SlotSummary>,
    plan: &Plan,
) -> LinePanels {
    let panels = SCHEMES
        .iter()
        .map(|&scheme| {
            let mut series = Vec::new();
            for method in FAST {
                // The shortfall 100 (1 − ratio): its median, and its 95th percentile (the
                // ratio's 5th).
                for (label, q) in [("median", 0.5), ("95th percentile", 0.05)] {
                    let points = plan
                        .per_slot_elements
                        .iter()
                        .map(|&m| {
                            let mut ratios = summaries
                                .get(&("straight-line", scheme, m, method))
                                .map_or_else(Vec::new, |s| s.ratios.clone());
                            (m as f64, 100.0 * (1.0 - quantile(&mut ratios, q)), 0.0)
                        })
                        .collect();
                    series.push(Series { label: format!("{method}, {label}"), points });
                }
            }
            (crate::data::label(scheme).to_owned(), series)
        })
        .collect();
    LinePanels {
        stem: "per_slot_ratio".to_owned(),
        y_desc: "shortfall from SROCR's slot rate (%), straight-line start".to_owned(),
        x_desc: "elements M".to_owned(),
        x_ticks: plan.per_slot_elements.iter().map(|&m| (m as f64, m.to_string())).collect(),
        panels,
    }
}

fn scaling_figure(scaling: &[ScalingRow]) -> LinePanels {
    let mut elements: Vec<usize> = scaling.iter().map(|r| r.elements).collect();
    elements.sort_unstable();
    elements.dedup();
    let panel = |title: &str, value: &dyn Fn(&ScalingRow) -> Option<f64>| {
        let series = METHODS
            .iter()
            .map(|&method| Series {
                label: method.to_owned(),
                points: scaling
                    .iter()
                    .filter(|r| r.method == method)
                    .filter_map(|r| value(r).map(|t| ((r.elements as f64).log2(), t.log10(), 0.0)))
                    .collect(),
            })
            .collect();
        (title.to_owned(), series)
    };
    LinePanels {
        stem: "scaling".to_owned(),
        y_desc: "log10 time (s)".to_owned(),
        x_desc: "elements M (log scale)".to_owned(),
        x_ticks: elements.iter().map(|&m| ((m as f64).log2(), m.to_string())).collect(),
        panels: vec![
            panel("one slot (median of slots 14 and 15)", &|r| Some(r.slot_s)),
            panel("one run of Algorithm 4 (energy splitting)", &|r| r.whole_s),
        ],
    }
}

fn report(
    plan: &Plan,
    summaries: &BTreeMap<(&str, Scheme, usize, &str), SlotSummary>,
    runs: &Runs,
    scaling: &[ScalingRow],
    quick: bool,
) -> anyhow::Result<String> {
    let mut r = String::new();
    writeln!(r, "# Fast beamformers against SROCR{}\n", if quick { " (quick run)" } else { "" })?;
    writeln!(
        r,
        "Generated by `cargo xtask beamformers{}`; every number below is computed by it. The default scenario (`starris init`) with M ∈ {:?} and fading seeds {:?}; each slot's beamforming from two starts: the scheme's initial point on the straight line, and the trajectory and decisions SROCR's whole run converged to. Times are one core's (`--threads 1`, two processes at a time; the scaling study one at a time). Nothing is tuned per case; the methods are those of docs/MODEL.md §3. From the converged start every method begins at the coefficients SROCR converged to and none returns a slot below its start, so there the ratios are close to 1 by construction and the times say how fast each confirms a converged point; the straight line is the informative start.\n",
        if quick { " --quick" } else { "" },
        plan.per_slot_elements,
        plan.seeds
    )?;
    per_slot_section(&mut r, summaries)?;
    whole_runs_section(&mut r, plan, runs)?;
    scaling_section(&mut r, scaling)?;
    matches_section(&mut r, summaries)?;
    Ok(r)
}

/// The report's table of per-slot ratios to SROCR.
fn per_slot_section(
    r: &mut String,
    summaries: &BTreeMap<(&str, Scheme, usize, &str), SlotSummary>,
) -> std::fmt::Result {
    writeln!(r, "## Per slot: exact sum rate relative to SROCR's\n")?;
    writeln!(
        r,
        "| start | scheme | M | method | median | 5th pct | worst | slots ≥ {MATCH} | median time | SROCR's | speed-up |"
    )?;
    writeln!(r, "|---|---|---:|---|---:|---:|---:|---:|---:|---:|---:|")?;
    for ((start, scheme, m, method), s) in summaries {
        let mut ratios = s.ratios.clone();
        let share = ratios.iter().filter(|&&x| x >= MATCH).count() as f64 / ratios.len() as f64;
        let (time, srocr) = (median(s.times_s.clone()), median(s.srocr_times_s.clone()));
        writeln!(
            r,
            "| {start} | {scheme} | {m} | {method} | {:.5} | {:.5} | {:.5} | {:.1}% | {:.2} ms | {:.1} ms | {:.0}× |",
            quantile(&mut ratios, 0.5),
            quantile(&mut ratios, 0.05),
            quantile(&mut ratios, 0.0),
            100.0 * share,
            1e3 * time,
            1e3 * srocr,
            srocr / time
        )?;
    }
    writeln!(r, "\n![per-slot ratio](per_slot_ratio.svg)\n")?;
    Ok(())
}

/// The report's table of whole runs against SROCR's.
fn whole_runs_section(r: &mut String, plan: &Plan, runs: &Runs) -> std::fmt::Result {
    writeln!(r, "## Whole runs of Algorithm 4\n")?;
    writeln!(
        r,
        "| scheme | M | method | objective / SROCR's (mean) | worst | mean time | SROCR's |"
    )?;
    writeln!(r, "|---|---:|---|---:|---:|---:|---:|")?;
    for scheme in SCHEMES {
        for &m in &plan.whole_elements {
            for method in FAST {
                let pairs: Vec<(f64, f64, f64)> = plan
                    .seeds
                    .iter()
                    .map(|&seed| {
                        let (fast, slow) = (
                            &runs[&(method.to_owned(), scheme, m, seed)],
                            &runs[&("srocr".to_owned(), scheme, m, seed)],
                        );
                        (fast.objective_bps_hz / slow.objective_bps_hz, fast.time_s, slow.time_s)
                    })
                    .collect();
                let n = pairs.len() as f64;
                let mean =
                    |f: &dyn Fn(&(f64, f64, f64)) -> f64| pairs.iter().map(f).sum::<f64>() / n;
                let worst = pairs.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
                writeln!(
                    r,
                    "| {scheme} | {m} | {method} | {:.5} | {:.5} | {:.2} s | {:.2} s |",
                    mean(&|p| p.0),
                    worst,
                    mean(&|p| p.1),
                    mean(&|p| p.2)
                )?;
            }
        }
    }
    writeln!(r, "\nEvery whole run above passed `starris evaluate`.\n")?;
    Ok(())
}

/// The report's scaling table and fitted exponents.
fn scaling_section(r: &mut String, scaling: &[ScalingRow]) -> std::fmt::Result {
    writeln!(r, "## Scaling with M (energy splitting, seed 1)\n")?;
    writeln!(r, "| method | M | one slot | one run |")?;
    writeln!(r, "|---|---:|---:|---:|")?;
    for row in scaling {
        writeln!(
            r,
            "| {} | {} | {:.2} ms | {} |",
            row.method,
            row.elements,
            1e3 * row.slot_s,
            row.whole_s.map_or_else(|| "not run".to_owned(), |t| format!("{t:.2} s"))
        )?;
    }
    writeln!(r)?;
    for method in METHODS {
        let points: Vec<(usize, f64)> = scaling
            .iter()
            .filter(|row| row.method == method)
            .map(|row| (row.elements, row.slot_s))
            .collect();
        if points.len() >= 2 {
            writeln!(
                r,
                "- {method}: time per slot grows as M^{:.2} (least squares on log–log over M = {:?}).",
                exponent(&points),
                points.iter().map(|p| p.0).collect::<Vec<_>>()
            )?;
        }
    }
    writeln!(r, "\n![scaling](scaling.svg)\n")?;
    Ok(())
}

/// Where each fast method matches SROCR and where it loses, in words.
fn matches_section(
    r: &mut String,
    summaries: &BTreeMap<(&str, Scheme, usize, &str), SlotSummary>,
) -> std::fmt::Result {
    writeln!(r, "## Where the fast methods match SROCR and where they lose\n")?;
    for method in FAST {
        let (mut matched, mut lost) = (Vec::new(), Vec::new());
        for ((start, scheme, m, meth), s) in summaries {
            if meth != &method {
                continue;
            }
            let share =
                s.ratios.iter().filter(|&&x| x >= MATCH).count() as f64 / s.ratios.len() as f64;
            let label = format!("{scheme} M = {m} ({start})");
            if share >= 0.95 {
                matched.push(label)
            } else {
                lost.push(format!("{label}: {:.1}% of slots", 100.0 * share))
            }
        }
        writeln!(
            r,
            "- `{method}` reaches at least {MATCH} of SROCR's slot rate in at least 95% of the slots in: {}.",
            if matched.is_empty() { "none".to_owned() } else { matched.join("; ") }
        )?;
        writeln!(
            r,
            "- `{method}` does not in: {}.",
            if lost.is_empty() { "none".to_owned() } else { lost.join("; ") }
        )?;
    }
    Ok(())
}

/// The task's output folder.
pub(crate) fn out_dir(quick: bool, out: Option<PathBuf>) -> PathBuf {
    let root = crate::sweeps::workspace_root();
    out.map_or_else(
        || root.join(if quick { "results/beamformers-quick" } else { "results/beamformers" }),
        |o| root.join(o),
    )
}
