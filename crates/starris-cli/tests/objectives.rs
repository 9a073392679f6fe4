//! The objective flags of `starris run`, `evaluate` and `check` (MODEL.md §9): a run on another
//! objective says so and is re-checked with the same flags; an edited objective fails a named
//! check; a guarantee no point meets ends with exit code 3 and no file; `check` warns first.

mod common;

use std::path::Path;
use std::process::{Command, Output};

use common::{folder, text};
use starris_channel::Scenario;

fn starris_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_starris")).args(args).current_dir(dir).output().unwrap()
}

fn failed_checks(evaluation: &Output) -> Vec<String> {
    text(&evaluation.stdout)
        .lines()
        .filter(|l| l.starts_with("FAIL"))
        .map(|l| l.trim_start_matches("FAIL").trim().to_owned())
        .collect()
}

#[test]
fn a_run_on_another_objective_is_checked_with_the_same_flags() {
    let dir = folder("objective_run");
    std::fs::write(dir.join("s.toml"), Scenario::small().to_toml()).unwrap();
    let flags = ["--objective", "max-min", "--guarantee", "0.5", "--guarantee-over", "slot"];
    let run = starris_in(
        &dir,
        &[
            &["run", "s.toml", "--progress", "lines", "--threads", "1", "--beamformer", "gradient"],
            &flags[..],
        ]
        .concat(),
    );
    assert!(run.status.success(), "{}", text(&run.stderr));
    // Progress shows the run's own objective beside the sum rate, and the power block's steps.
    let progress = text(&run.stderr);
    assert!(progress.contains("power block: step 1/50 done"), "{progress}");
    assert!(progress.lines().all(|l| !l.contains("block:") || l.contains(", max-min ")));
    let summary = text(&run.stdout);
    assert!(summary.contains("max-min: ") && summary.contains("flight-average rates"), "{summary}");
    // The default name says the objective.
    let out = "s.energy-splitting.gradient.max-min.result.json";
    assert!(summary.contains(&format!("written: {out}")), "{summary}");
    let same = starris_in(&dir, &[&["evaluate", "s.toml", out], &flags[..]].concat());
    assert!(same.status.success(), "{}", text(&same.stdout));
    let checks = text(&same.stdout);
    assert!(
        checks.contains("guarantees, bit/s/Hz") && checks.contains("objective kind"),
        "{checks}"
    );

    // Against the scenario as written (the letter's objective): named failures.
    let plain = starris_in(&dir, &["evaluate", "s.toml", out]);
    assert_eq!(plain.status.code(), Some(1));
    let failed = failed_checks(&plain);
    assert!(
        failed.iter().any(|c| c.starts_with("scenario matches") && c.ends_with("at objective"))
    );
    assert!(failed.iter().any(|c| c.starts_with("objective kind")), "{failed:?}");

    // The result's objective section edited: its own check fails.
    let edited = std::fs::read_to_string(dir.join(out))
        .unwrap()
        .replace("\"kind\": \"max-min\"", "\"kind\": \"proportional-fairness\"");
    std::fs::write(dir.join("edited.json"), edited).unwrap();
    let tampered = starris_in(&dir, &[&["evaluate", "s.toml", "edited.json"], &flags[..]].concat());
    assert_eq!(tampered.status.code(), Some(1));
    assert!(failed_checks(&tampered).iter().any(|c| c.starts_with("objective kind")));
    // A guarantee edited in the result's scenario: the scenario no longer matches.
    let edited = std::fs::read_to_string(dir.join(out))
        .unwrap()
        .replace("\"over\": \"slot\"", "\"over\": \"flight\"");
    std::fs::write(dir.join("edited.json"), edited).unwrap();
    let tampered = starris_in(&dir, &[&["evaluate", "s.toml", "edited.json"], &flags[..]].concat());
    assert!(
        failed_checks(&tampered).iter().any(|c| c.contains("at objective.guarantee.over")),
        "{}",
        text(&tampered.stdout)
    );
}

#[test]
fn a_guarantee_no_point_meets_is_warned_and_ends_without_a_file() {
    let dir = folder("objective_unmet");
    std::fs::write(dir.join("s.toml"), Scenario::small().to_toml()).unwrap();
    let check = starris_in(&dir, &["check", "s.toml", "--guarantee", "40"]);
    assert!(check.status.success(), "{}", text(&check.stderr));
    let report = text(&check.stdout);
    assert!(
        report.contains("warning: guarantee of R1 (40 bit/s/Hz) is above what any point"),
        "{report}"
    );
    // Below the bound but above what the users can share: only the run finds it.
    let run = starris_in(
        &dir,
        &[
            "run",
            "s.toml",
            "--quiet",
            "--beamformer",
            "gradient",
            "--guarantee",
            "6",
            "--out",
            "r.json",
        ],
    );
    assert_eq!(run.status.code(), Some(3), "{}", text(&run.stderr));
    let message = text(&run.stderr);
    assert!(
        message.contains("guarantees unmet") && message.contains("R1 (guaranteed 6"),
        "{message}"
    );
    assert!(message.contains("nothing written (r.json not created)"), "{message}");
    assert!(!dir.join("r.json").exists());
    // `beamform` reports sum rates per slot: a scenario with another objective is refused.
    let mut fair = Scenario::small();
    fair.objective.kind = starris_channel::ObjectiveKind::MaxMin;
    std::fs::write(dir.join("fair.toml"), fair.to_toml()).unwrap();
    let refused = starris_in(&dir, &["beamform", "fair.toml", "--beamformer", "aligned"]);
    assert_eq!(refused.status.code(), Some(1));
    assert!(text(&refused.stderr).contains("compares beamformers on the sum rate"));
    // Flags that make no sense are refused naming the field or the flag.
    let bad = starris_in(&dir, &["check", "s.toml", "--weights", "1,2"]);
    assert!(text(&bad.stderr).contains("objective.weights"), "{}", text(&bad.stderr));
    let bad = starris_in(&dir, &["check", "s.toml", "--guarantee-over", "slot"]);
    assert!(
        text(&bad.stderr).contains("--guarantee-over needs a guarantee"),
        "{}",
        text(&bad.stderr)
    );
}
