//! Running experiments as sweeps of the release `starris` binary: cached (a finished case is not
//! recomputed), resumable and re-evaluated by `starris merge`.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{Context, bail};
use serde::Serialize;
use starris::{RunResult, Scenario, Scheme, SweepManifest, SweepSummary};

use crate::files::write_atomically;

/// The workspace root (xtask sits in it).
pub(crate) fn workspace_root() -> PathBuf {
    // `cargo run` sets the variable at run time; the compile-time value goes stale when a build
    // cache is shared by clones at other paths (cargo does not rebuild for a moved checkout).
    let manifest_dir = std::env::var_os("CARGO_MANIFEST_DIR")
        .map_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")), PathBuf::from);
    manifest_dir.parent().map_or_else(|| PathBuf::from("."), Path::to_path_buf)
}

/// Builds the release `starris` binary; returns its path and the target folder.
pub(crate) fn release_binary(root: &Path) -> anyhow::Result<(PathBuf, PathBuf)> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let status = Command::new(cargo)
        .args(["build", "--release", "-p", "starris-cli"])
        .current_dir(root)
        .status()
        .context("running cargo build --release")?;
    if !status.success() {
        bail!("cargo build --release -p starris-cli failed");
    }
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map_or_else(|| root.join("target"), |d| root.join(PathBuf::from(d)));
    let binary = target.join("release").join(format!("starris{}", std::env::consts::EXE_SUFFIX));
    Ok((binary, target))
}

/// One sweep: every scheme × grid point × seed on a base scenario.
pub(crate) struct Sweep<'a> {
    /// Its folder: `sweep.toml` and `runs/`.
    pub(crate) dir: PathBuf,
    /// The base scenario; `None` for the paper's default.
    pub(crate) scenario: Option<&'a Scenario>,
    pub(crate) schemes: &'a [Scheme],
    pub(crate) seeds: &'a [u64],
    /// Dotted scenario paths and their values.
    pub(crate) grid: BTreeMap<String, Vec<serde_json::Value>>,
    /// The beamformer of every run (`srocr`, `aligned`, `gradient`); `None` for the default.
    pub(crate) beamformer: Option<&'a str>,
}

/// The sweep file as `starris sweep` reads it.
#[derive(Serialize)]
struct SweepFile<'a> {
    schemes: &'a [Scheme],
    seeds: &'a [u64],
    #[serde(skip_serializing_if = "Option::is_none")]
    scenario: Option<&'a Scenario>,
    grid: &'a BTreeMap<String, Vec<serde_json::Value>>,
    settings: SettingsFile<'a>,
}

/// The settings a sweep file gives: the threads, and the beamformer when it is not the default.
#[derive(Serialize)]
struct SettingsFile<'a> {
    threads: usize,
    #[serde(skip_serializing_if = "Option::is_none")]
    beamforming: Option<MethodOnly<'a>>,
}

#[derive(Serialize)]
struct MethodOnly<'a> {
    method: &'a str,
}

/// Runs sweeps with the release binary, counting the cases it computed.
pub(crate) struct Sweeper {
    binary: PathBuf,
    threads: usize,
    /// The name of the task writing the sweep files (`reproduce-paper`).
    task: &'static str,
    /// Where `starris sweep --summary` writes what each sweep did (inside the target folder).
    summary_path: PathBuf,
    /// Cases computed so far (the others came from the cache).
    pub(crate) computed: usize,
}

impl Sweeper {
    /// Builds the release binary.
    pub(crate) fn new(root: &Path, threads: usize, task: &'static str) -> anyhow::Result<Sweeper> {
        let (binary, target) = release_binary(root)?;
        let summary_path = target.join(format!("xtask-{task}-sweep-summary.json"));
        Ok(Sweeper { binary, threads, task, summary_path, computed: 0 })
    }

    /// The release binary it runs.
    pub(crate) fn binary(&self) -> &Path {
        &self.binary
    }

    /// Runs the binary with inherited standard error (its progress display), passes its
    /// standard output on and fails on a non-zero exit.
    fn starris(&self, args: &[&str]) -> anyhow::Result<()> {
        let output = Command::new(&self.binary)
            .args(args)
            .stderr(std::process::Stdio::inherit())
            .output()
            .with_context(|| format!("running {}", self.binary.display()))?;
        use std::io::Write;
        std::io::stdout().write_all(&output.stdout).context("writing to standard output")?;
        if !output.status.success() {
            bail!("starris {} failed ({})", args.join(" "), output.status);
        }
        Ok(())
    }

    /// Writes the sweep file, runs and merges the sweep (every result re-evaluated), and
    /// returns the results in sweep order.
    pub(crate) fn run(&mut self, sweep: &Sweep<'_>) -> anyhow::Result<Vec<RunResult>> {
        Ok(self.run_files(sweep)?.into_iter().map(|(_, result)| result).collect())
    }

    /// [`Sweeper::run`] with each result's file.
    pub(crate) fn run_files(
        &mut self,
        sweep: &Sweep<'_>,
    ) -> anyhow::Result<Vec<(PathBuf, RunResult)>> {
        let dir = &sweep.dir;
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        let file = SweepFile {
            schemes: sweep.schemes,
            seeds: sweep.seeds,
            scenario: sweep.scenario,
            grid: &sweep.grid,
            settings: SettingsFile {
                threads: self.threads,
                beamforming: sweep.beamformer.map(|method| MethodOnly { method }),
            },
        };
        let base = if sweep.scenario.is_some() {
            "the scenario below is the base"
        } else {
            "the paper's default scenario is the base"
        };
        let text = format!(
            "# Written by cargo xtask {}; {base}.\n{}",
            self.task,
            toml::to_string(&file).context("writing the sweep file")?
        );
        let sweep_path = dir.join("sweep.toml");
        write_atomically(&sweep_path, text.as_bytes())?;
        let runs = dir.join("runs");
        let (sweep_arg, runs_arg) = (sweep_path.to_string_lossy(), runs.to_string_lossy());
        let summary_path = self.summary_path.to_string_lossy();
        // The summary file is this task's scratch, replaced by every sweep.
        let args = ["sweep", &sweep_arg, "--out", &runs_arg, "--summary", &summary_path, "--force"];
        self.starris(&args)?;
        let summary: SweepSummary = serde_json::from_str(
            &std::fs::read_to_string(&self.summary_path)
                .with_context(|| format!("reading {summary_path}"))?,
        )?;
        self.computed += summary.run;
        self.starris(&["merge", &runs_arg])?;
        let manifest: SweepManifest =
            serde_json::from_str(&std::fs::read_to_string(runs.join("sweep.json"))?)?;
        manifest
            .cases
            .into_iter()
            .map(|label| {
                let path = runs.join("cases").join(format!("{}.json", label.id));
                let text = std::fs::read_to_string(&path)
                    .with_context(|| format!("reading {}", path.display()))?;
                Ok((path, RunResult::from_json(&text)?))
            })
            .collect()
    }
}
