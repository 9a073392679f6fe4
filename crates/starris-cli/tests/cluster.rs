//! What a cluster does to a sweep (docs/sweeps.md, "Shards, claims and a shared folder" and "On
//! a cluster"): shards started twice at once, SIGTERM and SIGKILL at random points inside a case,
//! resubmission, folders of another sweep, `starris status`, and the Slurm scripts, submitted
//! to a stand-in `sbatch` and run task by task.

mod common;

use common::{folder, starris, text};

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, SystemTime};

use rand_chacha::ChaCha8Rng;
use rand_core::{Rng, SeedableRng};
use starris_channel::Scenario;

/// A sweep of the small scenario: 2 schemes × 2 element counts × 2 seeds = 8 cases.
fn write_sweep(dir: &Path, seeds: &str) -> String {
    std::fs::write(dir.join("small.toml"), Scenario::small().to_toml()).unwrap();
    let sweep = format!(
        "schemes = [\"energy-splitting\", \"no-surface\"]\nseeds = {seeds}\n\
         scenario_file = \"small.toml\"\n\n[grid]\n\"surface.elements\" = [4, 8]\n\n\
         [settings]\nthreads = 1\n"
    );
    let path = dir.join("sweep.toml");
    std::fs::write(&path, sweep).unwrap();
    path.to_string_lossy().into_owned()
}

fn path_str(path: &Path) -> String {
    path.to_string_lossy().into_owned()
}

/// The merged table of a complete, clean run of the sweep: what every other way must give.
fn reference(dir: &Path, sweep: &str) -> String {
    let out = path_str(&dir.join("reference"));
    let run = starris(&["sweep", sweep, "--out", &out, "--quiet"]);
    assert!(run.status.success(), "{}", text(&run.stderr));
    let merge = starris(&["merge", &out]);
    assert!(merge.status.success(), "{}", text(&merge.stderr));
    std::fs::read_to_string(dir.join("reference/merged.csv")).unwrap()
}

/// Merges `out` and returns its table.
fn merged(out: &Path) -> String {
    let merge = starris(&["merge", &path_str(out)]);
    assert!(merge.status.success(), "{}{}", text(&merge.stdout), text(&merge.stderr));
    std::fs::read_to_string(out.join("merged.csv")).unwrap()
}

/// Every file under `dir` whose name ends in `.tmp`.
fn temporaries(dir: &Path) -> Vec<PathBuf> {
    let mut found = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(folder) = stack.pop() {
        for entry in std::fs::read_dir(&folder).into_iter().flatten().flatten() {
            let path = entry.path();
            if path.is_dir() {
                stack.push(path);
            } else if path.to_string_lossy().ends_with(".tmp") {
                found.push(path);
            }
        }
    }
    found
}

/// Finished case files (name → modification time).
fn case_files(out: &Path) -> Vec<(String, SystemTime)> {
    let Ok(entries) = std::fs::read_dir(out.join("cases")) else { return Vec::new() };
    let mut files: Vec<_> = entries
        .flatten()
        .filter_map(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            let modified = e.metadata().and_then(|m| m.modified()).ok()?;
            (!name.starts_with('.')).then_some((name, modified))
        })
        .collect();
    files.sort();
    files
}

/// A field of a JSON file.
fn json_field(path: &Path, field: &str) -> serde_json::Value {
    let value: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    value[field].clone()
}

/// `starris status DIR --json`.
fn status(out: &Path) -> (Output, serde_json::Value) {
    let output = starris(&["status", &path_str(out), "--json"]);
    let value = serde_json::from_slice(&output.stdout).unwrap_or_default();
    (output, value)
}

#[test]
fn two_processes_on_one_shard_compute_each_case_once() {
    let dir = folder("cluster_twice");
    let sweep = write_sweep(&dir, "[1, 2]");
    let expected = reference(&dir, &sweep);
    let out = dir.join("both");
    let spawn = |tag: &str| {
        let summary = path_str(&dir.join(format!("summary-{tag}.json")));
        Command::new(env!("CARGO_BIN_EXE_starris"))
            .args(["sweep", &sweep, "--out", &path_str(&out), "--quiet", "--summary", &summary])
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap()
    };
    let (a, b) = (spawn("a"), spawn("b"));
    for child in [a, b] {
        let output = child.wait_with_output().unwrap();
        assert!(output.status.success(), "{}", text(&output.stderr));
    }
    let ran: u64 = ["a", "b"]
        .iter()
        .map(|tag| json_field(&dir.join(format!("summary-{tag}.json")), "run").as_u64().unwrap())
        .sum();
    assert_eq!(ran, 8, "the two processes computed {ran} cases of 8");
    assert_eq!(merged(&out), expected);
    assert_eq!(temporaries(&out), Vec::<PathBuf>::new());
}

/// Sends SIGTERM to `pid` (the `kill` command: the test has no libc binding).
fn terminate(pid: u32) {
    let sent = Command::new("kill").args(["-TERM", &pid.to_string()]).status().unwrap();
    assert!(sent.success());
}

#[test]
fn signals_at_random_points_never_leave_a_partial_or_duplicate_result() {
    let dir = folder("cluster_signals");
    let sweep = write_sweep(&dir, "[1, 2]");
    let started = std::time::Instant::now();
    let expected = reference(&dir, &sweep);
    // Signals land at uniform points of the run (a whole one as long as the clean run took).
    let whole_ms = u64::try_from(started.elapsed().as_millis()).unwrap().max(50);
    let out = dir.join("killed");
    let mut rng = ChaCha8Rng::seed_from_u64(38);
    let mut interrupted = 0;
    for round in 0..8 {
        let before = case_files(&out);
        let mut child = Command::new(env!("CARGO_BIN_EXE_starris"))
            .args(["sweep", &sweep, "--out", &path_str(&out), "--quiet"])
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        // Within what is left of the work: the unfinished share of a whole run.
        let left = 8 - u64::try_from(before.len()).unwrap();
        std::thread::sleep(Duration::from_millis(rng.next_u64() % (whole_ms * left / 8 + 1)));
        let sigterm = round % 2 == 0;
        if sigterm {
            terminate(child.id());
        } else {
            let _ = child.kill();
        }
        let output = child.wait_with_output().unwrap();
        interrupted += usize::from(!output.status.success());
        // After SIGTERM the case in flight stops, says so and leaves nothing (unless the signal
        // came before the process had installed its handler, which ends it at once).
        if sigterm && output.status.code().is_some_and(|code| code != 0) {
            assert_eq!(output.status.code(), Some(130), "{}", text(&output.stderr));
            assert!(text(&output.stderr).contains("was interrupted and not written"));
            assert_eq!(temporaries(&out), Vec::<PathBuf>::new(), "after SIGTERM {round}");
        }
        let (_, standing) = status(&out);
        assert_eq!(standing["damaged"], 0, "round {round}: {standing}");
        assert_eq!(standing["running"], 0, "round {round}: a claim outlived its process");
        let after = case_files(&out);
        for (name, modified) in &before {
            let now = after.iter().find(|(n, _)| n == name).expect("a finished case vanished");
            assert_eq!(&now.1, modified, "{name} was rewritten in round {round}");
        }
    }
    assert!(interrupted >= 2, "only {interrupted} of 8 signals landed inside the sweep");
    // The resubmission computes exactly what was unfinished.
    let (_, standing) = status(&out);
    let unfinished = 8 - standing["finished"].as_u64().unwrap();
    let summary = dir.join("resumed.json");
    let resumed = starris(&[
        "sweep",
        &sweep,
        "--out",
        &path_str(&out),
        "--quiet",
        "--summary",
        &path_str(&summary),
    ]);
    assert!(resumed.status.success(), "{}", text(&resumed.stderr));
    assert_eq!(json_field(&summary, "run").as_u64(), Some(unfinished));
    assert_eq!(merged(&out), expected);
    assert_eq!(temporaries(&out), Vec::<PathBuf>::new());
}

#[test]
fn a_folder_holds_one_sweep_and_merge_names_foreign_case_files() {
    let dir = folder("cluster_foreign");
    let sweep = write_sweep(&dir, "[1]");
    let out = dir.join("out");
    let first = starris(&["sweep", &sweep, "--out", &path_str(&out), "--quiet"]);
    assert!(first.status.success(), "{}", text(&first.stderr));
    // Another sweep into the same folder is refused, naming the difference.
    let other = write_sweep(&dir, "[2]");
    let refused = starris(&["sweep", &other, "--out", &path_str(&out), "--quiet"]);
    assert_eq!(refused.status.code(), Some(1));
    let stderr = text(&refused.stderr);
    assert!(stderr.contains("holds another sweep: its cases differ"), "{stderr}");
    assert!(stderr.contains("seed 1") && stderr.contains("seed 2"), "{stderr}");
    // So is a folder written by another version.
    let manifest = out.join("sweep.json");
    let original = std::fs::read_to_string(&manifest).unwrap();
    let older = original.replace(
        &format!("\"version\": \"{}\"", env!("CARGO_PKG_VERSION")),
        "\"version\": \"0.0.1\"",
    );
    assert_ne!(older, original);
    std::fs::write(&manifest, older).unwrap();
    let refused = starris(&["sweep", &sweep, "--out", &path_str(&out), "--quiet"]);
    let stderr = text(&refused.stderr);
    assert!(stderr.contains("written by starris 0.0.1"), "{stderr}");
    std::fs::write(&manifest, original).unwrap();
    // A case file of the other sweep, copied in, stops the merge and is named.
    let elsewhere = dir.join("elsewhere");
    let run = starris(&["sweep", &other, "--out", &path_str(&elsewhere), "--quiet"]);
    assert!(run.status.success(), "{}", text(&run.stderr));
    let (name, _) = case_files(&elsewhere).remove(0);
    std::fs::copy(elsewhere.join("cases").join(&name), out.join("cases").join(&name)).unwrap();
    let merge = starris(&["merge", &path_str(&out)]);
    assert_eq!(merge.status.code(), Some(1));
    let stderr = text(&merge.stderr);
    assert!(stderr.contains("no case of its sweep") && stderr.contains(&name), "{stderr}");
    assert!(stderr.contains(&format!("written by starris {}", env!("CARGO_PKG_VERSION"))));
}

#[test]
fn status_tells_finished_failed_and_missing_cases() {
    let dir = folder("cluster_status");
    let sweep = write_sweep(&dir, "[1]");
    let out = dir.join("out");
    let shard = starris(&["sweep", &sweep, "--out", &path_str(&out), "--shard", "0/2", "--quiet"]);
    assert!(shard.status.success(), "{}", text(&shard.stderr));
    let (output, standing) = status(&out);
    assert_eq!(output.status.code(), Some(1), "an unfinished sweep exits 1");
    assert_eq!((standing["finished"].clone(), standing["missing"].clone()), (2.into(), 2.into()));
    // A guarantee no point can meet fails every case: kept with the reason, the others go on.
    let mut scenario = Scenario::small().to_toml();
    scenario +=
        "\n[objective]\nkind = \"sum-rate\"\n\n[objective.guarantee]\nrate_bps_hz = 1000.0\n";
    std::fs::write(dir.join("small.toml"), scenario).unwrap();
    let failing = dir.join("failing");
    let run = starris(&["sweep", &sweep, "--out", &path_str(&failing), "--quiet"]);
    assert_eq!(run.status.code(), Some(1));
    let stderr = text(&run.stderr);
    assert!(stderr.contains("4 of the shard's 4 cases failed"), "{stderr}");
    let (output, standing) = status(&failing);
    assert_eq!(output.status.code(), Some(1));
    assert_eq!(standing["failed"], 4, "{standing}");
    let reason = standing["open"][0]["detail"].as_str().unwrap_or_default();
    assert!(reason.contains("guarantees unmet") && reason.contains("nothing written"), "{reason}");
    let words = starris(&["status", &path_str(&failing)]);
    assert!(text(&words.stdout).starts_with("4 cases: 0 finished, 0 running, 4 failed"));
}

/// A folder of stand-in Slurm commands: `sbatch` records its arguments and prints job ids 41,
/// 42, …; `scontrol show config` reports `MaxArraySize = 3`.
fn fake_slurm(dir: &Path) -> PathBuf {
    let bin = dir.join("fake-slurm");
    std::fs::create_dir_all(&bin).unwrap();
    let log = bin.join("sbatch.log");
    let sbatch = format!(
        "#!/bin/sh\necho \"$@\" >> '{log}'\nn=$(wc -l < '{log}')\necho $((40 + n))\n",
        log = log.display()
    );
    let scontrol = "#!/bin/sh\necho 'MaxArraySize            = 3'\n";
    for (name, script) in [("sbatch", sbatch.as_str()), ("scontrol", scontrol)] {
        std::fs::write(bin.join(name), script).unwrap();
        let chmod = Command::new("chmod").arg("+x").arg(bin.join(name)).status().unwrap();
        assert!(chmod.success());
    }
    bin
}

/// `starris` with `args` and the stand-in Slurm first on the PATH.
fn starris_with_slurm(bin: &Path, args: &[&str]) -> Output {
    let path = format!("{}:{}", bin.display(), std::env::var("PATH").unwrap_or_default());
    Command::new(env!("CARGO_BIN_EXE_starris")).args(args).env("PATH", path).output().unwrap()
}

/// `starris sweep SWEEP --out OUT --slurm --dry-run EXTRA…`.
fn dry_run(sweep: &str, out: &Path, extra: &[&str]) -> Output {
    let out = path_str(out);
    let mut args = vec!["sweep", sweep, "--out", &out, "--slurm", "--dry-run"];
    args.extend_from_slice(extra);
    starris(&args)
}

#[test]
fn the_dry_run_prints_the_array_the_throttle_the_cpus_and_the_merge_job() {
    let dir = folder("cluster_dry_run");
    let sweep = write_sweep(&dir, "[1, 2]");
    let out = dir.join("out");
    let args = [
        "sweep",
        &sweep,
        "--out",
        &path_str(&out),
        "--threads",
        "3",
        "--slurm",
        "--dry-run",
        "--tasks",
        "4",
        "--throttle",
        "2",
        "--time",
        "01:00:00",
        "--",
        "--partition=short",
        "--account",
        "lab",
    ];
    let run = starris(&args);
    assert!(run.status.success(), "{}", text(&run.stderr));
    let plan = text(&run.stdout);
    for line in [
        "# 8 cases in 4 shards on 4 array tasks (MaxArraySize 1001), 3 CPUs each",
        "#SBATCH --array=0-3%2\n",
        "#SBATCH --cpus-per-task=3\n",
        "#SBATCH --time=01:00:00\n",
        "#SBATCH --partition=short\n",
        "#SBATCH --account lab\n",
        &format!("#SBATCH --output={}/slurm/%A_%a.out\n", out.display()),
        "shards=4\ntasks=4\n",
        "--shard \"$shard/$shards\" --threads 3",
        "#SBATCH --kill-on-invalid-dep=yes\n",
        &format!("merge '{}'\n", out.display()),
        "--dependency=afterok:<the array's job id>",
    ] {
        assert!(plan.contains(line), "{line:?} not in:\n{plan}");
    }
    assert!(!out.exists(), "a dry run wrote {}", out.display());
    // More shards than the array may hold: each task runs several.
    let split = dry_run(&sweep, &out, &["--tasks", "6", "--max-array-size", "4"]);
    let plan = text(&split.stdout);
    assert!(
        plan.contains("#SBATCH --array=0-3\n") && plan.contains("shards=6\ntasks=4\n"),
        "{plan}"
    );
    assert!(plan.contains("6 shards on 4 array tasks (MaxArraySize 4)"), "{plan}");
    // One shard per case by default; nonsense is refused before anything is written.
    let default = dry_run(&sweep, &out, &[]);
    assert!(text(&default.stdout).contains("#SBATCH --array=0-7\n"));
    for (flag, value, message) in [
        ("--tasks", "0", "--tasks must be at least 1"),
        ("--time", "1:00\n#SBATCH --x", "holds a line break"),
    ] {
        let bad = dry_run(&sweep, &out, &[flag, value]);
        assert_eq!(bad.status.code(), Some(1));
        assert!(text(&bad.stderr).contains(message), "{}", text(&bad.stderr));
    }
    let without = starris(&["sweep", &sweep, "--out", &path_str(&out), "--dry-run"]);
    assert_eq!(without.status.code(), Some(2), "--dry-run needs --slurm");
}

#[test]
fn submitted_scripts_run_task_by_task_give_the_same_table() {
    let dir = folder("cluster_submitted");
    let sweep = write_sweep(&dir, "[1, 2]");
    let expected = reference(&dir, &sweep);
    let bin = fake_slurm(&dir);
    let out = dir.join("out");
    let submit = starris_with_slurm(
        &bin,
        &["sweep", &sweep, "--out", &path_str(&out), "--slurm", "--tasks", "5"],
    );
    assert!(submit.status.success(), "{}", text(&submit.stderr));
    let said = text(&submit.stdout);
    assert!(
        said.starts_with(
            "submitted job array 41 (8 cases in 5 shards on 3 array tasks (MaxArraySize 3)"
        ),
        "{said}"
    );
    assert!(
        said.contains("merge job 42")
            && said.contains(&format!("starris status {}", out.display())),
        "{said}"
    );
    let log = std::fs::read_to_string(bin.join("sbatch.log")).unwrap();
    let (array, merge) = (out.join("slurm/array.sh"), out.join("slurm/merge.sh"));
    assert_eq!(
        log,
        format!(
            "--parsable {}\n--parsable --dependency=afterok:41 {}\n",
            array.display(),
            merge.display()
        )
    );
    // What Slurm would do: each task with its index, then the merge job.
    let path = format!("{}:{}", bin.display(), std::env::var("PATH").unwrap_or_default());
    for task in 0..3 {
        let ran = Command::new("bash")
            .arg(&array)
            .env("SLURM_ARRAY_TASK_ID", task.to_string())
            .env("SLURM_ARRAY_JOB_ID", "41")
            .env("PATH", &path)
            .output()
            .unwrap();
        assert!(ran.status.success(), "task {task}: {}", text(&ran.stderr));
    }
    let summaries = std::fs::read_dir(out.join("slurm"))
        .unwrap()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().starts_with("summary-41_"))
        .count();
    assert_eq!(summaries, 5, "one summary per shard");
    let merged = Command::new("bash").arg(&merge).output().unwrap();
    assert!(merged.status.success(), "{}", text(&merged.stderr));
    assert!(text(&merged.stdout).contains("8 cases: 8 finished"), "{}", text(&merged.stdout));
    assert_eq!(std::fs::read_to_string(out.join("merged.csv")).unwrap(), expected);
}
