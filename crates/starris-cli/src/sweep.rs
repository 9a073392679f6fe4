//! `starris sweep` and `starris merge`: run one shard of a grid of cases, one result file per
//! case written atomically and finished cases skipped; gather a folder of results into a table.

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde::Serialize;
use starris::{
    CaseLabel, RunResult, SWEEP_FORMAT, Scenario, SweepManifest, SweepSpec, result_is_case,
};

use crate::output;

/// The case files' folder inside a sweep's output folder.
fn case_path(out: &Path, id: &str) -> PathBuf {
    out.join("cases").join(format!("{id}.json"))
}

/// What a case file holds.
enum CaseFile {
    /// No file yet.
    Absent,
    /// The finished run of the case, passing its evaluation.
    Finished,
    /// A file that is not the case's finished run (unreadable, not a result, another case's
    /// inputs, or failing evaluation): the reason.
    Damaged(String),
}

/// Reads and checks the case file `path` of case `id`, evaluation included.
fn case_file(path: &Path, id: &str) -> CaseFile {
    let bytes = match std::fs::read(path) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return CaseFile::Absent,
        Err(e) => return CaseFile::Damaged(format!("unreadable: {e}")),
        Ok(bytes) => bytes,
    };
    let damaged = |why: String| CaseFile::Damaged(why);
    let Ok(text) = String::from_utf8(bytes) else {
        return damaged("not UTF-8 text".into());
    };
    let result = match RunResult::from_json(&text) {
        Ok(result) => result,
        Err(e) => return damaged(format!("not a result: {e}")),
    };
    if !result_is_case(&result, id) {
        return damaged("its inputs hash differently (another case's result)".into());
    }
    let scenario = match Scenario::validate(result.scenario.clone()) {
        Ok(scenario) => scenario,
        Err(e) => return damaged(format!("its scenario is not valid: {e}")),
    };
    match starris::evaluate(&scenario, &result) {
        Ok(evaluation) if evaluation.passed => CaseFile::Finished,
        Ok(evaluation) => damaged(format!("failed checks: {}", failed_checks(&evaluation))),
        Err(e) => damaged(format!("cannot be evaluated: {e}")),
    }
}

/// The names of an evaluation's failed checks, comma-separated.
fn failed_checks(evaluation: &starris::Evaluation) -> String {
    let names: Vec<&str> =
        evaluation.checks.iter().filter(|c| !c.passed).map(|c| c.name.as_str()).collect();
    names.join(", ")
}

/// What `starris sweep` was asked to do.
pub(crate) struct SweepRequest {
    pub(crate) spec_path: PathBuf,
    pub(crate) out: PathBuf,
    pub(crate) shard: (usize, usize),
    pub(crate) threads: Option<usize>,
    pub(crate) quiet: bool,
}

/// Parses `I/N`.
pub(crate) fn parse_shard(text: &str) -> anyhow::Result<(usize, usize)> {
    let (i, n) = text.split_once('/').context("--shard takes I/N, e.g. 0/4")?;
    Ok((i.trim().parse().context("--shard I")?, n.trim().parse().context("--shard N")?))
}

/// What a sweep did: the summary as data and as the text `starris sweep` prints.
pub(crate) struct SweepDone {
    pub(crate) summary: starris::SweepSummary,
    pub(crate) text: String,
}

/// The sweep's progress bar on standard error over `cases` (hidden when `quiet`).
fn progress_bar(quiet: bool, cases: usize) -> ProgressBar {
    if quiet {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(cases as u64), ProgressDrawTarget::stderr());
    bar.set_style(
        ProgressStyle::with_template("[{elapsed_precise}] {bar:30} {pos}/{len} cases  {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.enable_steady_tick(std::time::Duration::from_millis(200));
    bar
}

/// Runs this shard's unfinished cases; returns the summary.
pub(crate) fn sweep(request: SweepRequest) -> anyhow::Result<SweepDone> {
    let text = output::read_text(&request.spec_path, "sweep")?;
    let folder = request.spec_path.parent().unwrap_or(Path::new("."));
    let mut spec = SweepSpec::from_toml(&text, folder)
        .with_context(|| format!("sweep {}", request.spec_path.display()))?;
    if let Some(threads) = request.threads {
        spec.settings.threads = threads;
    }
    let optimiser = spec.settings.validate()?;
    let cases = spec.cases()?;
    let manifest = spec.manifest(&cases);
    let total = cases.len();
    let mine = starris::shard(cases, request.shard.0, request.shard.1)?;
    std::fs::create_dir_all(request.out.join("cases"))
        .with_context(|| format!("creating {}", request.out.display()))?;
    let manifest_json = serde_json::to_string_pretty(&manifest)? + "\n";
    output::write_atomically(&request.out.join("sweep.json"), manifest_json.as_bytes())?;

    let bar = progress_bar(request.quiet, mine.len());
    let (mut skipped, mut ran, mut reused) = (0, 0, 0);
    let mut recomputed = Vec::new();
    // Finished case files by computation key: a case whose run another case already is (no
    // direct links: the seed and coherence do not enter) is that run relabelled, not recomputed.
    let mut finished: std::collections::HashMap<String, PathBuf> = Default::default();
    let key = |case: &starris::Case| {
        starris::computation_key(case.scenario.scenario(), case.scheme, &spec.settings)
    };
    for case in &mine {
        let path = case_path(&request.out, &case.id);
        match case_file(&path, &case.id) {
            CaseFile::Finished => {
                finished.entry(key(case)).or_insert(path);
                skipped += 1;
                bar.inc(1);
                continue;
            }
            CaseFile::Damaged(why) => recomputed.push(format!("{} ({why})", path.display())),
            CaseFile::Absent => {}
        }
        let label = case.describe();
        bar.set_message(label.clone());
        let same_run = match finished.get(&key(case)) {
            Some(other) => {
                let text = output::read_text(other, "case file")?;
                let run = RunResult::from_json(&text)
                    .with_context(|| format!("reading {}", other.display()))?;
                Some(run.for_equivalent_case(&case.scenario)?)
            }
            None => None,
        };
        let result = match same_run {
            Some(result) => {
                reused += 1;
                result
            }
            None => {
                ran += 1;
                optimiser
                    .run_with_progress(&case.scenario, case.scheme, &|p: &starris::Progress| {
                        bar.set_message(format!("{label}: {}", crate::run::progress_text(p)));
                    })
                    .with_context(|| format!("case {} ({label})", case.id))?
            }
        };
        output::write_atomically(&path, result.to_json()?.as_bytes())?;
        finished.entry(key(case)).or_insert(path);
        bar.inc(1);
    }
    bar.finish_and_clear();
    let mut summary = format!(
        "sweep: {total} cases, shard {}/{} has {}: {ran} run, {skipped} already finished, \
         {reused} the run of an identical computation\nresults in {}\n",
        request.shard.0,
        request.shard.1,
        mine.len(),
        request.out.join("cases").display()
    );
    for file in &recomputed {
        summary += &format!("recomputed a damaged case file: {file}\n");
    }
    let data = starris::SweepSummary {
        format: starris::SWEEP_SUMMARY_FORMAT.to_owned(),
        cases: total,
        shard: [request.shard.0, request.shard.1],
        in_shard: mine.len(),
        run: ran,
        already_finished: skipped,
        relabelled: reused,
        recomputed_damaged: recomputed,
    };
    Ok(SweepDone { summary: data, text: summary })
}

/// One row of the merged table.
#[derive(Debug, Serialize)]
struct Row {
    id: String,
    scheme: String,
    seed: u64,
    overrides: std::collections::BTreeMap<String, serde_json::Value>,
    elements: usize,
    status: String,
    outer_iterations: usize,
    initial_objective_bps_hz: f64,
    objective_bps_hz: f64,
    average_sum_rate_bps_hz: f64,
    total_s: f64,
    evaluation_passed: bool,
}

/// The merged table, as `merge` writes it to `merged.json`.
#[derive(Debug, Serialize)]
struct Merged {
    format: &'static str,
    grid: Vec<String>,
    missing: Vec<String>,
    rows: Vec<Row>,
}

/// A CSV field (quoted when it holds a comma, quote or newline).
fn csv_field(text: &str) -> String {
    if text.contains([',', '"', '\n']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_owned()
    }
}

/// The merged row of the case `label` from its file at `path`, re-evaluated, with the failed
/// checks if it fails evaluation; `None` if the file is missing.
fn merged_row(path: &Path, label: &CaseLabel) -> anyhow::Result<Option<(Row, Option<String>)>> {
    let text = match std::fs::read(path) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => bail!("case file {}: {e}", path.display()),
        Ok(bytes) => String::from_utf8(bytes)
            .map_err(|e| anyhow::anyhow!("case file {} is not UTF-8 text: {e}", path.display()))?,
    };
    let result =
        RunResult::from_json(&text).with_context(|| format!("case file {}", path.display()))?;
    if !result_is_case(&result, &label.id) {
        bail!("{} does not hold case {} (its inputs hash differently)", path.display(), label.id);
    }
    let scenario = Scenario::validate(result.scenario.clone())
        .with_context(|| format!("the scenario stored in {}", path.display()))?;
    let evaluation = starris::evaluate(&scenario, &result)?;
    let failure = (!evaluation.passed).then(|| {
        format!("case file {} fails evaluation: {}", path.display(), failed_checks(&evaluation))
    });
    let row = Row {
        id: label.id.clone(),
        scheme: label.scheme.to_string(),
        seed: label.seed,
        overrides: label.overrides.clone(),
        elements: scenario.elements(),
        status: serde_json::to_value(result.status)?.as_str().unwrap_or_default().to_owned(),
        outer_iterations: result.outer_iterations,
        initial_objective_bps_hz: result.initial_objective_bps_hz,
        objective_bps_hz: result.objective_bps_hz,
        average_sum_rate_bps_hz: result.average_sum_rate_bps_hz,
        total_s: result.timings.total_s,
        evaluation_passed: evaluation.passed,
    };
    Ok(Some((row, failure)))
}

/// The merged table as CSV, a column per `grid` path after the id, scheme and seed.
fn merged_csv(grid: &[String], rows: &[Row]) -> String {
    let mut csv = String::from("id,scheme,seed");
    for path in grid {
        csv += &format!(",{}", csv_field(path));
    }
    csv += ",elements,status,outer_iterations,initial_objective_bps_hz,objective_bps_hz,\
        average_sum_rate_bps_hz,total_s,evaluation_passed\n";
    for r in rows {
        csv += &format!("{},{},{}", r.id, r.scheme, r.seed);
        for path in grid {
            csv += &format!(
                ",{}",
                csv_field(&r.overrides.get(path).map_or(String::new(), |v| v.to_string()))
            );
        }
        csv += &format!(
            ",{},{},{},{},{},{},{},{}\n",
            r.elements,
            r.status,
            r.outer_iterations,
            r.initial_objective_bps_hz,
            r.objective_bps_hz,
            r.average_sum_rate_bps_hz,
            r.total_s,
            r.evaluation_passed
        );
    }
    csv
}

/// Gathers every finished case of the manifest in `dir`, re-evaluates each, and writes
/// `merged.csv` and `merged.json`; fails on missing cases unless `allow_missing`, and on any
/// failed evaluation.
pub(crate) fn merge(dir: &Path, allow_missing: bool) -> anyhow::Result<String> {
    let manifest_path = dir.join("sweep.json");
    let text = output::read_text(&manifest_path, "sweep manifest")?;
    let manifest: SweepManifest = serde_json::from_str(&text)
        .with_context(|| format!("{} is not a sweep manifest", manifest_path.display()))?;
    if manifest.format != SWEEP_FORMAT {
        bail!("{} has format `{}`, not `{SWEEP_FORMAT}`", manifest_path.display(), manifest.format);
    }
    let mut rows = Vec::new();
    let mut missing = Vec::new();
    let mut failures = Vec::new();
    for label in &manifest.cases {
        let path = case_path(dir, &label.id);
        let Some((row, failure)) = merged_row(&path, label)? else {
            missing.push(label.clone());
            continue;
        };
        failures.extend(failure);
        rows.push(row);
    }
    let csv = merged_csv(&manifest.grid, &rows);
    let failed = rows.iter().filter(|r| !r.evaluation_passed).count();
    let missing_text: String = missing
        .iter()
        .map(|label| format!("missing: {} ({})\n", label.id, label.describe()))
        .collect();
    let missing = missing.into_iter().map(|label| label.id).collect();
    let merged = Merged { format: "starris-merged/1", grid: manifest.grid.clone(), missing, rows };
    output::write_atomically(&dir.join("merged.csv"), csv.as_bytes())?;
    output::write_atomically(
        &dir.join("merged.json"),
        (serde_json::to_string_pretty(&merged)? + "\n").as_bytes(),
    )?;
    let summary = format!(
        "merged {} of {} cases into {} and merged.json; {} missing, {failed} failed evaluation\n",
        merged.rows.len(),
        manifest.cases.len(),
        dir.join("merged.csv").display(),
        merged.missing.len()
    );
    if failed > 0 {
        bail!("{summary}{}\n(rerun the sweep to recompute them)", failures.join("\n"));
    }
    if !merged.missing.is_empty() && !allow_missing {
        bail!(
            "{summary}{missing_text}(rerun the sweep to compute them, or pass --allow-missing to merge a partial sweep)"
        );
    }
    Ok(summary + &missing_text)
}
