//! `starris sweep SPEC --out DIR --slurm`: the sweep as a Slurm job array (one or more shards
//! per task) and a merge job that runs when every task succeeded; written to `DIR/slurm/` and
//! submitted with `sbatch`, or printed with `--dry-run` (docs/sweeps.md, "On a cluster").

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{Context, bail};

use crate::output;

/// Slurm's own default `MaxArraySize`, used by `--dry-run` when none is given.
pub(crate) const SLURM_DEFAULT_MAX_ARRAY_SIZE: usize = 1001;

/// What `--slurm` was asked for.
pub(crate) struct SlurmRequest {
    pub(crate) spec_path: PathBuf,
    pub(crate) out: PathBuf,
    /// Threads per shard (the sweep's settings, or `--threads`): the tasks' `--cpus-per-task`.
    pub(crate) threads: usize,
    /// A study's `--quick` subset, passed to every shard.
    pub(crate) quick: bool,
    /// Shards (default: one per case).
    pub(crate) shards: Option<usize>,
    /// The site's `MaxArraySize` (default: `scontrol show config`'s, or Slurm's default on a
    /// dry run).
    pub(crate) max_array_size: Option<usize>,
    /// At most this many tasks at once (`%K`).
    pub(crate) throttle: Option<usize>,
    /// Each task's time limit (`--time`).
    pub(crate) time: Option<String>,
    /// Further sbatch options, for both jobs.
    pub(crate) sbatch_args: Vec<String>,
    pub(crate) dry_run: bool,
}

/// The job array and the merge job, as scripts.
#[derive(Debug)]
pub(crate) struct Plan {
    pub(crate) shards: usize,
    pub(crate) tasks: usize,
    pub(crate) array_script: String,
    pub(crate) merge_script: String,
}

/// `text` quoted for bash.
fn quoted(text: &str) -> String {
    format!("'{}'", text.replace('\'', r"'\''"))
}

/// The sbatch options as `#SBATCH` lines: an option with the words after it that are not
/// options (`--partition gpu` and `--partition=gpu` alike).
fn option_lines(args: &[String]) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    for arg in args {
        match lines.last_mut() {
            Some(line) if !arg.starts_with('-') => *line += &format!(" {arg}"),
            _ => lines.push(arg.clone()),
        }
    }
    lines.into_iter().map(|line| format!("#SBATCH {line}\n")).collect()
}

/// Refuses what would break a script line, and counts that are zero.
fn check(request: &SlurmRequest, cases: usize) -> anyhow::Result<()> {
    let texts = request.time.iter().chain(&request.sbatch_args);
    if let Some(bad) = texts.into_iter().find(|t| t.contains(['\n', '\r']) || t.trim().is_empty()) {
        bail!("sbatch option {bad:?} is empty or holds a line break");
    }
    if request.sbatch_args.first().is_some_and(|a| !a.starts_with('-')) {
        bail!(
            "the sbatch options after `--` must start with an option, got {:?}",
            request.sbatch_args[0]
        );
    }
    for (flag, value) in [
        ("--tasks", request.shards),
        ("--max-array-size", request.max_array_size),
        ("--throttle", request.throttle),
    ] {
        if value == Some(0) {
            bail!("{flag} must be at least 1");
        }
    }
    if cases == 0 {
        bail!("the sweep has no cases");
    }
    Ok(())
}

/// The scripts for a sweep of `cases` cases, run by `starris` (an absolute path), with the
/// site's `max_array_size`.
pub(crate) fn plan(
    request: &SlurmRequest,
    cases: usize,
    starris: &Path,
    max_array_size: usize,
) -> anyhow::Result<Plan> {
    check(request, cases)?;
    let shards = request.shards.unwrap_or(cases).min(cases);
    let tasks = shards.min(max_array_size);
    let out = std::path::absolute(&request.out)?;
    let spec = std::path::absolute(&request.spec_path)?;
    let logs = out.join("slurm");
    let name = request.spec_path.file_stem().map_or("sweep".into(), |s| s.to_string_lossy());
    let throttle = request.throttle.map_or(String::new(), |k| format!("%{k}"));
    let time = request.time.as_ref().map_or(String::new(), |t| format!("#SBATCH --time={t}\n"));
    let extra: String = option_lines(&request.sbatch_args).concat();
    let (exe, out_q) = (quoted(&starris.display().to_string()), quoted(&out.display().to_string()));
    let version = env!("CARGO_PKG_VERSION");
    let array_script = format!(
        "#!/bin/bash\n\
         # The sweep {spec} as a Slurm job array, written by starris {version} (starris sweep \
         --slurm).\n\
         # Task t of {tasks} runs shards t, t + {tasks}, ... of {shards}, one after the other. \
         Every case is\n\
         # claimed and written atomically in the output folder, so a task run twice, killed at \
         its time\n\
         # limit or resubmitted never leaves a partial or duplicate result: `sbatch` this \
         script again\n\
         # (or some of its tasks, --array=3,5) to compute what is unfinished.\n\
         #SBATCH --job-name=starris-{name}\n\
         #SBATCH --array=0-{last}{throttle}\n\
         #SBATCH --cpus-per-task={threads}\n\
         {time}\
         #SBATCH --output={logs}/%A_%a.out\n\
         {extra}\
         set -euo pipefail\n\
         shards={shards}\n\
         tasks={tasks}\n\
         task=${{SLURM_ARRAY_TASK_ID:?submit this script with sbatch: it is a job array}}\n\
         for ((shard = task; shard < shards; shard += tasks)); do\n  \
         {exe} sweep {spec_q} --out {out_q} --shard \"$shard/$shards\" --threads {threads}{quick} \
         --quiet \\\n    \
         --summary {summaries}\"/summary-${{SLURM_ARRAY_JOB_ID}}_${{task}}_${{shard}}.json\" \
         --force\n\
         done\n",
        spec = spec.display(),
        last = tasks - 1,
        threads = request.threads,
        quick = if request.quick { " --quick" } else { "" },
        logs = logs.display(),
        spec_q = quoted(&spec.display().to_string()),
        summaries = quoted(&logs.display().to_string()),
    );
    let merge_script = format!(
        "#!/bin/bash\n\
         # Merges the sweep {spec} once every task of its job array succeeded (starris {version}).\n\
         #SBATCH --job-name=starris-{name}-merge\n\
         #SBATCH --cpus-per-task=1\n\
         {time}\
         #SBATCH --output={logs}/merge_%j.out\n\
         #SBATCH --kill-on-invalid-dep=yes\n\
         {extra}\
         set -euo pipefail\n\
         {exe} merge {out_q}\n\
         {exe} status {out_q}\n",
        spec = spec.display(),
        logs = logs.display(),
    );
    Ok(Plan { shards, tasks, array_script, merge_script })
}

/// `MaxArraySize` as the running cluster's `scontrol show config` gives it.
fn site_max_array_size() -> anyhow::Result<usize> {
    let output = Command::new("scontrol").args(["show", "config"]).output().context(
        "running `scontrol show config` (is Slurm installed here? --max-array-size N skips it)",
    )?;
    if !output.status.success() {
        bail!(
            "`scontrol show config` failed: {} (--max-array-size N skips it)",
            String::from_utf8_lossy(&output.stderr).trim()
        );
    }
    let text = String::from_utf8_lossy(&output.stdout);
    let line = text
        .lines()
        .find(|l| l.split('=').next().is_some_and(|k| k.trim() == "MaxArraySize"))
        .context("`scontrol show config` names no MaxArraySize (--max-array-size N skips it)")?;
    let value = line.split('=').nth(1).unwrap_or_default().trim();
    value.parse().with_context(|| format!("MaxArraySize `{value}` is not a count"))
}

/// Runs `sbatch --parsable ARGS SCRIPT`; returns the job id.
fn sbatch(args: &[String], script: &Path) -> anyhow::Result<String> {
    let output = Command::new("sbatch")
        .arg("--parsable")
        .args(args)
        .arg(script)
        .output()
        .context("running sbatch (is Slurm installed here?)")?;
    if !output.status.success() {
        bail!(
            "sbatch {} refused: {}",
            script.display(),
            String::from_utf8_lossy(&output.stderr).trim()
        );
    }
    let text = String::from_utf8_lossy(&output.stdout);
    let id = text.trim().split(';').next().unwrap_or_default().to_owned();
    if id.is_empty() {
        bail!("sbatch {} printed no job id", script.display());
    }
    Ok(id)
}

/// Writes the scripts and submits them (or prints them on a dry run); returns what to print.
pub(crate) fn submit(
    request: &SlurmRequest,
    cases: usize,
    record_manifest: impl FnOnce() -> anyhow::Result<()>,
) -> anyhow::Result<String> {
    let starris = std::env::current_exe().context("finding the starris binary's path")?;
    let max_array_size = match (request.max_array_size, request.dry_run) {
        (Some(size), _) => size,
        (None, true) => SLURM_DEFAULT_MAX_ARRAY_SIZE,
        (None, false) => site_max_array_size()?,
    };
    let plan = plan(request, cases, &starris, max_array_size)?;
    let logs = std::path::absolute(&request.out)?.join("slurm");
    let (array_path, merge_path) = (logs.join("array.sh"), logs.join("merge.sh"));
    let layout = format!(
        "{cases} cases in {} shards on {} array tasks (MaxArraySize {max_array_size}), {} \
         CPUs each",
        plan.shards, plan.tasks, request.threads
    );
    if request.dry_run {
        return Ok(format!(
            "# {layout}\n# {}:\n{}\n# {}:\n{}\n# submitted as:\n# sbatch --parsable {}\n# sbatch \
             --parsable --dependency=afterok:<the array's job id> {}\n",
            array_path.display(),
            plan.array_script,
            merge_path.display(),
            plan.merge_script,
            array_path.display(),
            merge_path.display()
        ));
    }
    record_manifest()?;
    std::fs::create_dir_all(&logs).with_context(|| format!("creating {}", logs.display()))?;
    output::write_atomically(&array_path, plan.array_script.as_bytes())?;
    output::write_atomically(&merge_path, plan.merge_script.as_bytes())?;
    let array = sbatch(&[], &array_path)?;
    let merge = sbatch(&[format!("--dependency=afterok:{array}")], &merge_path)?;
    let out = request.out.display();
    Ok(format!(
        "submitted job array {array} ({layout}) and merge job {merge}, which runs once every \
         task succeeded\nprogress: starris status {out}    (Slurm's view: squeue -j \
         {array},{merge})\nlogs: {}/{array}_<task>.out; to resume after a failure or a time \
         limit, run this command again\n",
        logs.display()
    ))
}
