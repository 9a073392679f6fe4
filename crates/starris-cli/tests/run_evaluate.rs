//! `starris run` and `starris evaluate` as a user calls them: results written and re-checked,
//! refusals with clear messages and non-zero exits, and no partial file from an interrupted run.

mod common;

use common::{folder, starris, text};

use std::path::Path;
use std::process::Command;
use std::time::Duration;

use starris_channel::Scenario;

fn write_scenario(dir: &Path, scenario: &Scenario) -> String {
    let path = dir.join("scenario.toml");
    std::fs::write(&path, scenario.to_toml()).unwrap();
    path.to_string_lossy().into_owned()
}

#[test]
fn run_writes_a_result_that_evaluate_accepts() {
    let dir = folder("run_evaluate");
    let scenario = write_scenario(&dir, &Scenario::small());
    let out = dir.join("es.json");
    let out_str = out.to_string_lossy().into_owned();
    let run = starris(&["run", &scenario, "--scheme", "energy-splitting", "--out", &out_str]);
    assert!(run.status.success(), "{}", text(&run.stderr));
    let summary = text(&run.stdout);
    assert!(
        summary.contains("scheme: energy-splitting") && summary.contains("Converged"),
        "{summary}"
    );
    assert!(run.stderr.is_empty(), "no progress display off a terminal: {}", text(&run.stderr));

    let evaluate = starris(&["evaluate", &scenario, &out_str, "--json"]);
    assert!(evaluate.status.success(), "{}", text(&evaluate.stdout));
    let report: serde_json::Value = serde_json::from_slice(&evaluate.stdout).unwrap();
    assert_eq!(report["passed"], true);
    let stored: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(stored["format"], "starris-result/1");
    assert_eq!(report["objective_bps_hz"].as_f64(), stored["objective_bps_hz"].as_f64());

    // A tampered power budget fails, with the failing check named and a non-zero exit.
    let mut tampered = stored.clone();
    tampered["slots"][0]["power_w"][0] = serde_json::json!(2.0);
    let bad = dir.join("tampered.json");
    std::fs::write(&bad, serde_json::to_string(&tampered).unwrap()).unwrap();
    let evaluate = starris(&["evaluate", &scenario, &bad.to_string_lossy()]);
    assert!(!evaluate.status.success());
    let table = text(&evaluate.stdout);
    assert!(table.lines().any(|l| l.starts_with("FAIL") && l.contains("power budget")), "{table}");

    // The same result against another scenario fails the scenario check.
    let mut other = Scenario::small();
    other.propagation.noise_dbm = -90.0;
    let other_dir = folder("run_evaluate_other");
    let other = write_scenario(&other_dir, &other);
    let evaluate = starris(&["evaluate", &other, &out_str]);
    assert!(!evaluate.status.success());
    assert!(text(&evaluate.stdout).contains("FAIL  scenario matches"));
}

#[test]
fn unknown_schemes_and_invalid_scenarios_are_refused_with_a_message() {
    let dir = folder("refusals");
    let scenario = write_scenario(&dir, &Scenario::small());
    let run = starris(&["run", &scenario, "--scheme", "energy-spliting", "--quiet"]);
    assert!(!run.status.success());
    let message = text(&run.stderr);
    assert!(message.contains("unknown scheme `energy-spliting`"), "{message}");
    assert!(message.contains("energy-splitting, mode-selection, conventional-ris"), "{message}");

    let mut invalid = Scenario::small();
    invalid.uav.max_step_m = 1.0;
    let bad = write_scenario(&folder("refusals_invalid"), &invalid);
    let run = starris(&["run", &bad, "--quiet"]);
    assert!(!run.status.success());
    assert!(text(&run.stderr).contains("max_step_m"), "{}", text(&run.stderr));

    let run = starris(&["run", &scenario, "--threads", "0", "--quiet"]);
    assert!(!run.status.success());
    assert!(text(&run.stderr).contains("threads"), "{}", text(&run.stderr));

    let missing = dir.join("absent.json");
    let evaluate = starris(&["evaluate", &scenario, &missing.to_string_lossy()]);
    assert!(!evaluate.status.success());
    assert!(text(&evaluate.stderr).contains("absent.json"));
    assert!(std::fs::read_dir(&dir).unwrap().count() == 1, "nothing but the scenario was written");
}

#[test]
fn an_interrupted_run_leaves_no_result_file() {
    let dir = folder("interrupted");
    // The default scenario takes seconds: long enough to be killed mid-run.
    let scenario = write_scenario(&dir, &Scenario::paper());
    let out = dir.join("result.json");
    let mut child = Command::new(env!("CARGO_BIN_EXE_starris"))
        .args(["run", &scenario, "--quiet", "--threads", "1", "--out", &out.to_string_lossy()])
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(1500));
    let finished = child.try_wait().unwrap();
    assert!(finished.is_none(), "the run ended before it could be interrupted");
    child.kill().unwrap();
    child.wait().unwrap();
    let left: Vec<_> = std::fs::read_dir(&dir).unwrap().flatten().map(|e| e.file_name()).collect();
    assert_eq!(left, ["scenario.toml"], "files left by the interrupted run: {left:?}");
}

#[test]
fn a_settings_file_sets_the_run_and_flags_override_it() {
    let dir = folder("settings");
    let scenario = write_scenario(&dir, &Scenario::small());
    let settings = dir.join("settings.toml");
    std::fs::write(&settings, "max_outer_iterations = 1\n[power]\nmax_iterations = 7\n").unwrap();
    let out = dir.join("one.json");
    let args = |extra: &[&str]| {
        // The same file each time: --force replaces it.
        let mut a = vec!["run", &scenario, "--quiet", "--force", "--settings"];
        a.push(settings.to_str().unwrap());
        a.push("--out");
        a.push(out.to_str().unwrap());
        a.extend_from_slice(extra);
        a.into_iter().map(str::to_owned).collect::<Vec<_>>()
    };
    let stored = |a: Vec<String>| {
        let run = Command::new(env!("CARGO_BIN_EXE_starris")).args(&a).output().unwrap();
        assert!(run.status.success(), "{}", text(&run.stderr));
        serde_json::from_str::<serde_json::Value>(&std::fs::read_to_string(&out).unwrap()).unwrap()
    };
    let result = stored(args(&[]));
    assert_eq!(result["outer_iterations"], 1);
    assert_eq!(result["status"], "iteration-limit");
    assert_eq!(result["settings"]["power"]["max_iterations"], 7);
    assert_eq!(result["settings"]["threads"], 1);
    let result = stored(args(&["--max-iterations", "5", "--threads", "2"]));
    assert_eq!(result["settings"]["max_outer_iterations"], 5);
    assert_eq!(result["settings"]["threads"], 2);

    std::fs::write(&settings, "max_outer_iteration = 1\n").unwrap();
    let run = Command::new(env!("CARGO_BIN_EXE_starris")).args(args(&[])).output().unwrap();
    assert!(!run.status.success());
    let message = text(&run.stderr);
    assert!(message.contains("settings") && message.contains("max_outer_iteration"), "{message}");
}

/// An `--out` that cannot be written is refused before the optimisation starts, and a device
/// node is never replaced by a regular file (as root it once was).
#[test]
fn unwritable_targets_are_refused_before_the_run() {
    let dir = folder("unwritable_out");
    let scenario = write_scenario(&dir, &Scenario::paper());
    let missing = dir.join("no-such-folder").join("r.json");
    let targets = [("/dev/null", "not a regular file"), (dir.to_str().unwrap(), "is a folder")];
    let missing_str = missing.to_string_lossy().into_owned();
    for (target, why) in targets.into_iter().chain([(missing_str.as_str(), "No such file")]) {
        if target == "/dev/null" && !Path::new(target).exists() {
            continue;
        }
        let run = starris(&["run", &scenario, "--quiet", "--out", target]);
        assert_eq!(run.status.code(), Some(1), "{target}");
        let stderr = text(&run.stderr);
        assert!(stderr.contains("cannot write") && stderr.contains(why), "{target}: {stderr}");
        assert!(run.stdout.is_empty(), "{target}: the run went ahead");
    }
    if Path::new("/dev/null").exists() {
        assert!(!std::fs::metadata("/dev/null").unwrap().is_file(), "/dev/null was replaced");
    }
}

/// SIGKILL at several moments of a run, the last at or after its end: the result file is absent
/// or complete (and evaluates), and the next run to the same file leaves no stray file behind
/// (a killed writer's temporary once stayed forever).
#[test]
fn runs_killed_at_any_moment_leave_nothing_partial_or_stray() {
    let dir = folder("killed_runs");
    let scenario = write_scenario(&dir, &Scenario::small());
    let out = dir.join("result.json");
    let out_str = out.to_string_lossy().into_owned();
    for delay_ms in [0u64, 5, 20, 60, 150, 400, 1000] {
        let _ = std::fs::remove_file(&out);
        let mut child = Command::new(env!("CARGO_BIN_EXE_starris"))
            .args(["run", &scenario, "--quiet", "--threads", "1", "--out", &out_str])
            .stdout(std::process::Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_millis(delay_ms));
        let _ = child.kill();
        child.wait().unwrap();
        if out.exists() {
            let evaluate = starris(&["evaluate", &scenario, &out_str]);
            assert!(evaluate.status.success(), "after {delay_ms} ms: {}", text(&evaluate.stdout));
        }
        let names: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        for name in &names {
            let expected = name == "scenario.toml" || name == "result.json";
            let temporary = name.starts_with(".result.json.") && name.ends_with(".tmp");
            assert!(expected || temporary, "after {delay_ms} ms: {name}");
        }
    }
    let run =
        starris(&["run", &scenario, "--quiet", "--threads", "1", "--force", "--out", &out_str]);
    assert!(run.status.success(), "{}", text(&run.stderr));
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["result.json", "scenario.toml"]);
}

/// Every beamformer's run passes `evaluate`, says which beamformer it used, and an unknown one is
/// refused by name.
#[test]
fn every_beamformer_runs_and_passes_evaluate() {
    let dir = folder("run_beamformers");
    let scenario = write_scenario(&dir, &Scenario::small());
    for beamformer in ["srocr", "aligned", "gradient"] {
        for scheme in ["energy-splitting", "mode-selection", "conventional-ris"] {
            let out =
                dir.join(format!("{beamformer}-{scheme}.json")).to_string_lossy().into_owned();
            let run = starris(&[
                "run",
                &scenario,
                "--scheme",
                scheme,
                "--beamformer",
                beamformer,
                "--out",
                &out,
            ]);
            assert!(run.status.success(), "{beamformer} {scheme}: {}", text(&run.stderr));
            let evaluate = starris(&["evaluate", &scenario, &out]);
            assert!(evaluate.status.success(), "{beamformer} {scheme}: {}", text(&evaluate.stdout));
            let stored: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
            assert_eq!(stored["settings"]["beamforming"]["method"], beamformer);
        }
    }
    let refused = starris(&["run", &scenario, "--beamformer", "newton"]);
    assert!(!refused.status.success());
    let message = text(&refused.stderr);
    assert!(
        message.contains("newton") && message.contains("expected srocr, aligned or gradient"),
        "{message}"
    );
}
