//! `starris sweep` and `starris merge`: run one shard of a grid of cases, one result file per
//! case written atomically and finished cases skipped; gather a folder of results into a table.

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde::Serialize;
use starris::{
    CaseLabel, RunResult, SWEEP_FORMAT, Scenario, SweepManifest, SweepSpec, result_is_case,
};

use crate::{claim, output};

/// The case files' folder inside a sweep's output folder.
pub(crate) fn case_path(out: &Path, id: &str) -> PathBuf {
    out.join("cases").join(format!("{id}.json"))
}

/// What a case file holds.
pub(crate) enum CaseFile {
    /// No file yet.
    Absent,
    /// The finished run of the case, passing its evaluation.
    Finished,
    /// A file that is not the case's finished run (unreadable, not a result, another case's
    /// inputs, or failing evaluation): the reason.
    Damaged(String),
}

/// Reads and checks the case file `path` of case `id`, evaluation included.
pub(crate) fn case_file(path: &Path, id: &str) -> CaseFile {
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
    /// A study's `--quick` subset.
    pub(crate) quick: bool,
    pub(crate) quiet: bool,
}

/// Parses `I/N`.
pub(crate) fn parse_shard(text: &str) -> anyhow::Result<(usize, usize)> {
    let (i, n) = text.split_once('/').context("--shard takes I/N, e.g. 0/4")?;
    Ok((i.trim().parse().context("--shard I")?, n.trim().parse().context("--shard N")?))
}

/// How a sweep ended.
pub(crate) enum SweepEnd {
    /// Every case of the shard is finished: the summary as data and as text.
    Finished(SweepDone),
    /// A signal stopped it; what was stopped (the case in flight was not written).
    Stopped(String),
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

/// A sweep or study file read: every case (with `threads` applied to its settings), the
/// manifest and the threads of each case.
pub(crate) struct Expanded {
    pub(crate) cases: Vec<starris::Case>,
    pub(crate) manifest: SweepManifest,
    pub(crate) threads: usize,
}

/// Whether a file's text is a study (`format = "starris-study/…"`) rather than a sweep.
fn is_study(text: &str) -> bool {
    let table = text.parse::<toml::Table>().ok();
    let format = table.as_ref().and_then(|t| t.get("format")).and_then(|f| f.as_str());
    format.is_some_and(|f| f.starts_with("starris-study/"))
}

/// Reads the sweep file, or the study file (MODEL.md §7; `quick`: its `--quick` subset), and
/// expands its cases (every case validated, every case's settings too).
pub(crate) fn expand(
    spec_path: &Path,
    threads: Option<usize>,
    quick: bool,
) -> anyhow::Result<Expanded> {
    let text = output::read_text(spec_path, "sweep")?;
    let (cases, manifest, threads) = if is_study(&text) {
        let study = starris_study::Study::from_toml(&text)
            .with_context(|| format!("study {}", spec_path.display()))?;
        let threads = threads.unwrap_or(1);
        let base = starris::JointSettings::default().with(|s| s.threads = threads);
        let (cases, manifest) = study.sweep(quick, &base)?;
        (cases, manifest, threads)
    } else {
        if quick {
            bail!(
                "--quick takes a study file (format = \"{}\"); {} is a sweep file",
                starris_study::STUDY_FORMAT,
                spec_path.display()
            );
        }
        let folder = spec_path.parent().unwrap_or(Path::new("."));
        let mut spec = SweepSpec::from_toml(&text, folder)
            .with_context(|| format!("sweep {}", spec_path.display()))?;
        if let Some(threads) = threads {
            spec.settings.threads = threads;
        }
        let cases = spec.cases()?;
        let manifest = spec.manifest(&cases);
        (cases, manifest, spec.settings.threads)
    };
    for case in &cases {
        case.settings.validate().with_context(|| format!("the settings of {}", case.describe()))?;
    }
    Ok(Expanded { cases, manifest, threads })
}

/// The claim that guards `sweep.json`.
const MANIFEST_CLAIM: &str = "sweep.json";

/// Writes the manifest into `out`, or checks that the one there is this sweep's: a folder holds
/// one sweep of one starris version (every shard, on any host, writes the same manifest).
fn record_manifest(out: &Path, manifest: &SweepManifest) -> anyhow::Result<()> {
    let _claim = claim::wait_claim(out, MANIFEST_CLAIM)?;
    let path = out.join("sweep.json");
    match std::fs::read(&path) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
        Err(e) => bail!("reading {}: {e}", path.display()),
        Ok(bytes) => {
            let there: SweepManifest = serde_json::from_slice(&bytes).with_context(|| {
                format!("{} is not a sweep manifest; give another --out", path.display())
            })?;
            return match there.differs_from(manifest) {
                None => Ok(()),
                Some(why) => bail!(
                    "{} holds another sweep: {why}; give another --out (or remove the folder)",
                    out.display()
                ),
            };
        }
    }
    let json = serde_json::to_string_pretty(manifest)? + "\n";
    output::write_atomically(&path, json.as_bytes())
}

/// Creates the sweep folder `out` (or checks the one there) for the sweep of `manifest`.
pub(crate) fn prepare_folder(out: &Path, manifest: &SweepManifest) -> anyhow::Result<()> {
    for folder in ["cases", "failed"] {
        std::fs::create_dir_all(out.join(folder))
            .with_context(|| format!("creating {}", out.join(folder).display()))?;
    }
    record_manifest(out, manifest)
}

/// Where a failed case's reason is kept until the case succeeds.
pub(crate) fn failure_path(out: &Path, id: &str) -> PathBuf {
    out.join("failed").join(format!("{id}.txt"))
}

/// Removes every temporary file of case `id`'s writers: under the case's claim no other
/// writer of it runs, on any host, so each is a killed writer's.
fn remove_case_temporaries(out: &Path, id: &str) {
    let Ok(entries) = std::fs::read_dir(out.join("cases")) else { return };
    let prefix = format!(".{id}.json.");
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        if name.starts_with(&prefix) && name.ends_with(".tmp") {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

/// What one case came to.
enum CaseEnd {
    /// Its finished file was there (or another process finished it first).
    AlreadyFinished,
    /// Optimised here and written.
    Ran,
    /// Written as the run of an identical computation.
    Relabelled,
    /// Another process holds its claim: the holder.
    Elsewhere(String),
    /// The run failed: the reason (kept in `failed/<id>.txt`).
    Failed(String),
    /// A signal stopped the run.
    Stopped,
}

/// One shard's run: the folder, the optimiser and what is known to be finished.
struct ShardRun<'a> {
    out: &'a Path,
    bar: ProgressBar,
    /// Finished case files by computation key: a case whose run another case already is (no
    /// direct links: the seed and coherence do not enter) is that run relabelled.
    finished: std::collections::HashMap<String, PathBuf>,
    recomputed: Vec<String>,
}

impl ShardRun<'_> {
    fn key(&self, case: &starris::Case) -> String {
        starris::computation_key(case.scenario.scenario(), case.scheme, &case.settings)
    }

    /// The case unless it is finished; claims it first unless `wait`ing for its claim.
    fn case(&mut self, case: &starris::Case, wait: bool) -> anyhow::Result<CaseEnd> {
        let path = case_path(self.out, &case.id);
        if let CaseFile::Finished = case_file(&path, &case.id) {
            self.finished.entry(self.key(case)).or_insert(path);
            return Ok(CaseEnd::AlreadyFinished);
        }
        let _claim = if wait {
            claim::wait_claim(self.out, &case.id)?
        } else {
            match claim::try_claim(self.out, &case.id)? {
                claim::Claimed::Held(claim) => claim,
                claim::Claimed::Elsewhere(holder) => return Ok(CaseEnd::Elsewhere(holder)),
            }
        };
        // Another process may have finished it between the look and the claim.
        match case_file(&path, &case.id) {
            CaseFile::Finished => {
                self.finished.entry(self.key(case)).or_insert(path);
                return Ok(CaseEnd::AlreadyFinished);
            }
            CaseFile::Damaged(why) => self.recomputed.push(format!("{} ({why})", path.display())),
            CaseFile::Absent => {}
        }
        remove_case_temporaries(self.out, &case.id);
        let (result, end) = match self.finished.get(&self.key(case)) {
            Some(other) => {
                let text = output::read_text(other, "case file")?;
                let run = RunResult::from_json(&text)
                    .with_context(|| format!("reading {}", other.display()))?;
                (run.for_equivalent_case(&case.scenario)?, CaseEnd::Relabelled)
            }
            None => match self.optimise(case) {
                Ok(result) => (result, CaseEnd::Ran),
                Err(end) => {
                    if let CaseEnd::Failed(why) = &end {
                        let text = format!("case {} ({}): {why}\n", case.id, case.describe());
                        output::write_atomically(
                            &failure_path(self.out, &case.id),
                            text.as_bytes(),
                        )?;
                    }
                    return Ok(end);
                }
            },
        };
        output::write_atomically(&path, result.to_json()?.as_bytes())?;
        let _ = std::fs::remove_file(failure_path(self.out, &case.id));
        self.finished.entry(self.key(case)).or_insert(path);
        Ok(end)
    }

    /// Optimises one case; a failure or a signal is the case's end, not the sweep's.
    fn optimise(&self, case: &starris::Case) -> Result<RunResult, CaseEnd> {
        let label = case.describe();
        self.bar.set_message(label.clone());
        let observe = |p: &starris::Progress| {
            self.bar.set_message(format!("{label}: {}", crate::run::progress_text(p)));
        };
        let stop = crate::signals::stop_flag();
        let optimiser = case.settings.validate().map_err(|e| CaseEnd::Failed(format!("{e:#}")))?;
        match optimiser.run_until(&case.scenario, case.scheme, &observe, stop) {
            Err(starris::StarrisError::Stopped) => Err(CaseEnd::Stopped),
            Err(e) => Err(CaseEnd::Failed(format!("{e:#}"))),
            Ok(result) if result.status == starris::Termination::GuaranteesUnmet => {
                let path = case_path(self.out, &case.id);
                Err(CaseEnd::Failed(crate::run::unmet_text(&case.scenario, &result, &path)))
            }
            Ok(result) => Ok(result),
        }
    }
}

/// Runs this shard's unfinished cases; returns the summary, or what a signal stopped. Each case
/// is claimed first (`claims/<id>.lock`), so shards run twice or at once never compute a case
/// twice; cases another process holds are waited for at the end, so the shard ends with every
/// case finished or failed. Failed cases are kept in `failed/<id>.txt` and end the sweep with
/// an error naming them, after every other case ran.
pub(crate) fn sweep(request: SweepRequest) -> anyhow::Result<SweepEnd> {
    // Installed first: a signal at any point stops the sweep at its next block step.
    crate::signals::stop_flag();
    let Expanded { cases, manifest, .. } =
        expand(&request.spec_path, request.threads, request.quick)?;
    let total = cases.len();
    let mine = starris::shard(cases, request.shard.0, request.shard.1)?;
    prepare_folder(&request.out, &manifest)?;
    let mut shard = ShardRun {
        out: &request.out,
        bar: progress_bar(request.quiet, mine.len()),
        finished: Default::default(),
        recomputed: Vec::new(),
    };
    let mut counts = Counts::default();
    let mut elsewhere = Vec::new();
    for case in &mine {
        match shard.case(case, false)? {
            CaseEnd::Elsewhere(holder) => elsewhere.push((case, holder)),
            CaseEnd::Stopped => return Ok(SweepEnd::Stopped(stopped_text(case, &counts))),
            end => {
                counts.add(case, end);
                shard.bar.inc(1);
            }
        }
    }
    // Cases another process held: wait for it, then take them if it did not finish them.
    for (case, holder) in elsewhere {
        shard.bar.set_message(format!("{}: waiting for {holder}", case.describe()));
        counts.waited += 1;
        match shard.case(case, true)? {
            CaseEnd::Stopped => return Ok(SweepEnd::Stopped(stopped_text(case, &counts))),
            end => counts.add(case, end),
        }
        shard.bar.inc(1);
    }
    shard.bar.finish_and_clear();
    let recomputed = std::mem::take(&mut shard.recomputed);
    if !counts.failed.is_empty() {
        bail!(
            "{} of the shard's {} cases failed (kept in {}; the others are finished):\n{}",
            counts.failed.len(),
            mine.len(),
            request.out.join("failed").display(),
            counts.failed.join("\n")
        );
    }
    let mut text = format!(
        "sweep: {total} cases, shard {}/{} has {}: {} run, {} already finished, \
         {} the run of an identical computation\nresults in {}\n",
        request.shard.0,
        request.shard.1,
        mine.len(),
        counts.ran,
        counts.already_finished,
        counts.relabelled,
        request.out.join("cases").display()
    );
    if counts.waited > 0 {
        text += &format!("waited for {} cases another process held\n", counts.waited);
    }
    for file in &recomputed {
        text += &format!("recomputed a damaged case file: {file}\n");
    }
    let summary = starris::SweepSummary {
        format: starris::SWEEP_SUMMARY_FORMAT.to_owned(),
        cases: total,
        shard: [request.shard.0, request.shard.1],
        in_shard: mine.len(),
        run: counts.ran,
        already_finished: counts.already_finished,
        relabelled: counts.relabelled,
        recomputed_damaged: recomputed,
    };
    Ok(SweepEnd::Finished(SweepDone { summary, text }))
}

/// What the shard's cases came to, so far.
#[derive(Default)]
struct Counts {
    ran: usize,
    already_finished: usize,
    relabelled: usize,
    waited: usize,
    failed: Vec<String>,
}

impl Counts {
    fn add(&mut self, case: &starris::Case, end: CaseEnd) {
        match end {
            CaseEnd::Ran => self.ran += 1,
            CaseEnd::AlreadyFinished => self.already_finished += 1,
            CaseEnd::Relabelled => self.relabelled += 1,
            CaseEnd::Failed(why) => {
                self.failed.push(format!("{} ({}): {why}", case.id, case.describe()));
            }
            CaseEnd::Elsewhere(_) | CaseEnd::Stopped => {}
        }
    }
}

/// What a signal stopped, in one line.
fn stopped_text(case: &starris::Case, counts: &Counts) -> String {
    format!(
        "stopped: case {} ({}) was interrupted and not written; this invocation finished {} \
         cases before it; run the same command again to resume",
        case.id,
        case.describe(),
        counts.ran + counts.relabelled
    )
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
    evaluation_passed: bool,
    /// The run's timings: written to `timings.csv`, not to the merged table, so that the same
    /// sweep merges to the same bytes wherever and whenever it ran.
    #[serde(skip)]
    timings: starris::Timings,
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
        evaluation_passed: evaluation.passed,
        timings: result.timings,
    };
    Ok(Some((row, failure)))
}

/// A grid value as a CSV cell: strings as they are, other values as JSON.
fn cell_text(value: &serde_json::Value) -> String {
    match value {
        serde_json::Value::String(text) => text.clone(),
        other => other.to_string(),
    }
}

/// `summary.csv` and `summary.md`: the merged runs per scheme and grid point over the seeds.
fn write_summary(dir: &Path, merged: &Merged) -> anyhow::Result<()> {
    let runs: Vec<crate::summary::SummaryInput> = merged
        .rows
        .iter()
        .map(|r| crate::summary::SummaryInput {
            scheme: r.scheme.clone(),
            point: merged
                .grid
                .iter()
                .map(|path| r.overrides.get(path).map_or(String::new(), cell_text))
                .collect(),
            average_sum_rate_bps_hz: r.average_sum_rate_bps_hz,
            objective_bps_hz: r.objective_bps_hz,
        })
        .collect();
    let (csv, md) = crate::summary::tables(&merged.grid, &runs);
    output::write_atomically(&dir.join("summary.csv"), csv.as_bytes())?;
    output::write_atomically(&dir.join("summary.md"), md.as_bytes())
}

/// The merged table as CSV, a column per `grid` path after the id, scheme and seed.
fn merged_csv(grid: &[String], rows: &[Row]) -> String {
    let mut csv = String::from("id,scheme,seed");
    for path in grid {
        csv += &format!(",{}", csv_field(path));
    }
    csv += ",elements,status,outer_iterations,initial_objective_bps_hz,objective_bps_hz,\
        average_sum_rate_bps_hz,evaluation_passed\n";
    for r in rows {
        csv += &format!("{},{},{}", r.id, r.scheme, r.seed);
        for path in grid {
            csv +=
                &format!(",{}", csv_field(&r.overrides.get(path).map_or(String::new(), cell_text)));
        }
        csv += &format!(
            ",{},{},{},{},{},{},{}\n",
            r.elements,
            r.status,
            r.outer_iterations,
            r.initial_objective_bps_hz,
            r.objective_bps_hz,
            r.average_sum_rate_bps_hz,
            r.evaluation_passed
        );
    }
    csv
}

/// Each merged case's timings as CSV (`id`, then the run's and each block's seconds).
fn timings_csv(rows: &[Row]) -> String {
    let mut csv = String::from("id,total_s,beamforming_s,trajectory_s,power_s\n");
    for r in rows {
        let t = &r.timings;
        csv += &format!(
            "{},{},{},{},{}\n",
            r.id, t.total_s, t.beamforming_s, t.trajectory_s, t.power_s
        );
    }
    csv
}

/// Case files in `dir/cases` that are no case of `manifest`, each named with the version and
/// scheme it says it is of: results of another sweep or another starris version.
fn foreign_case_files(dir: &Path, manifest: &SweepManifest) -> anyhow::Result<Vec<String>> {
    let ids: std::collections::HashSet<&str> =
        manifest.cases.iter().map(|c| c.id.as_str()).collect();
    let folder = dir.join("cases");
    let entries = match std::fs::read_dir(&folder) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        other => other.with_context(|| format!("listing {}", folder.display()))?,
    };
    let mut foreign = Vec::new();
    for entry in entries {
        let name = entry?.file_name().to_string_lossy().into_owned();
        let Some(id) = name.strip_suffix(".json").filter(|_| !name.starts_with('.')) else {
            continue;
        };
        if ids.contains(id) {
            continue;
        }
        let path = folder.join(&name);
        let what = match std::fs::read_to_string(&path).map(|t| RunResult::from_json(&t)) {
            Ok(Ok(result)) => {
                format!("a {} run written by starris {}", result.scheme, result.version)
            }
            _ => "not a readable result".to_owned(),
        };
        foreign.push(format!("{} ({what})", path.display()));
    }
    foreign.sort();
    Ok(foreign)
}

/// The manifest of the sweep folder `dir`.
pub(crate) fn read_manifest(dir: &Path) -> anyhow::Result<SweepManifest> {
    let manifest_path = dir.join("sweep.json");
    let text = output::read_text(&manifest_path, "sweep manifest")?;
    let manifest: SweepManifest = serde_json::from_str(&text)
        .with_context(|| format!("{} is not a sweep manifest", manifest_path.display()))?;
    if manifest.format != SWEEP_FORMAT {
        bail!("{} has format `{}`, not `{SWEEP_FORMAT}`", manifest_path.display(), manifest.format);
    }
    Ok(manifest)
}

/// Gathers every finished case of the manifest in `dir`, re-evaluates each, and writes
/// `merged.csv` and `merged.json`; fails on missing cases unless `allow_missing`, and on any
/// failed evaluation.
pub(crate) fn merge(dir: &Path, allow_missing: bool, summary: bool) -> anyhow::Result<String> {
    let manifest = read_manifest(dir)?;
    let foreign = foreign_case_files(dir, &manifest)?;
    if !foreign.is_empty() {
        bail!(
            "{} holds {} case files that are no case of its sweep (another sweep's, or another \
             starris version's; this sweep is of starris {}):\n{}\n(move them away, or merge each \
             sweep from its own folder)",
            dir.display(),
            foreign.len(),
            if manifest.version.is_empty() { "(unknown)" } else { &manifest.version },
            foreign.join("\n")
        );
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
    output::write_atomically(&dir.join("timings.csv"), timings_csv(&merged.rows).as_bytes())?;
    output::write_atomically(
        &dir.join("merged.json"),
        (serde_json::to_string_pretty(&merged)? + "\n").as_bytes(),
    )?;
    if summary {
        write_summary(dir, &merged)?;
    }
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
