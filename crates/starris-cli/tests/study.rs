//! A study file (MODEL.md §7) runs through `starris sweep` like a sweep: expanded into its
//! cases (each with its own start and beamformer), resumed, merged with a column per label.

mod common;

use common::{folder, starris, text};

/// A study small enough for a test: M = 4, one objective and direct link, two replications.
const TINY_STUDY: &str = r#"
format = "starris-study/1"
title = "a tiny study"
confidence = 0.95
replications = 2
beamformer = "gradient"
starts = ["straight-line", "dp-grid"]

[grid]
objectives = ["sum-rate"]
direct_links = [20.0]
layouts = ["letter"]
schemes = ["energy-splitting", "no-surface"]
elements = [4]
claim_elements = 4
side_constraint_off = ["energy-splitting"]

[[layouts]]
name = "letter"
description = "two users"
users = [
  { name = "R1", side = "reflection", x_m = [25.0, 35.0], y_m = [-25.0, -15.0] },
  { name = "T1", side = "transmission", x_m = [-25.0, -15.0], y_m = [-40.0, -30.0] },
]

[claims]
es_over_ms = { threshold = 1.0 }
ms_over_pair = { threshold = 1.0 }
grows_with_m = { threshold = 1.0 }
closer_than_pair = { threshold = 1.0 }
stays_on_reflection_side = { threshold = 1.0 }
beta_pattern = { threshold = 0.1, end_slots = 5 }

[cross_check]
beamformer = "srocr"
replications = [1]
objectives = ["sum-rate"]
direct_links = [20.0]
layouts = ["letter"]
schemes = ["energy-splitting"]
starts = ["straight-line"]

[quick]
replications = 2
objectives = ["sum-rate"]
direct_links = [20.0]
layouts = ["letter"]
elements = [4]
starts = ["straight-line"]
cross_check_replications = [1]
cross_check_objectives = ["sum-rate"]

[budget]
full_minutes = 1.0
quick_minutes = 1.0
pilot_replications = [101]
min_replications = 2
"#;

#[test]
fn a_study_runs_resumes_and_merges_as_a_sweep() {
    let dir = folder("study");
    let study = dir.join("tiny.toml");
    std::fs::write(&study, TINY_STUDY).unwrap();
    let (study, out) = (study.to_string_lossy().into_owned(), dir.join("out"));
    let out_s = out.to_string_lossy().into_owned();
    // --quick: 2 replications × (ES, no-surface, ES without the side constraint) from the
    // straight line, and the SROCR cross-check of replication 1.
    let run = starris(&["sweep", &study, "--out", &out_s, "--quick", "--quiet"]);
    assert!(run.status.success(), "{}", text(&run.stderr));
    assert!(text(&run.stdout).contains("sweep: 7 cases"), "{}", text(&run.stdout));
    let again = starris(&["sweep", &study, "--out", &out_s, "--quick", "--quiet"]);
    assert!(text(&again.stdout).contains("0 run, 7 already finished"), "{}", text(&again.stdout));
    let merge = starris(&["merge", &out_s]);
    assert!(merge.status.success(), "{}{}", text(&merge.stdout), text(&merge.stderr));
    let table = std::fs::read_to_string(out.join("merged.csv")).unwrap();
    let header = table.lines().next().unwrap();
    assert!(
        header.starts_with("id,scheme,seed,beamformer,direct_link,layout,objective,part,side_constraint,start,elements"),
        "{header}"
    );
    assert_eq!(
        table.lines().filter(|l| l.contains(",srocr,") && l.contains(",cross-check,")).count(),
        1
    );
    assert_eq!(table.lines().filter(|l| l.contains(",false,straight-line,")).count(), 2);
    // The report: every file, the runs re-evaluated and held against the hand-made solution.
    let report = starris(&["report", &study, "--from", &out_s, "--quick"]);
    assert!(report.status.success(), "{}{}", text(&report.stdout), text(&report.stderr));
    assert!(text(&report.stdout).contains("report of 7 runs"), "{}", text(&report.stdout));
    for file in
        ["REPORT.md", "verdicts.csv", "quantities.csv", "beta.csv", "starts.csv", "cross_check.csv"]
    {
        assert!(out.join("report").join(file).is_file(), "no {file}");
    }
    let md = std::fs::read_to_string(out.join("report/REPORT.md")).unwrap();
    assert!(md.contains("runs with a surface below their hand-made solution: none."), "{md}");
    let cross = std::fs::read_to_string(out.join("report/cross_check.csv")).unwrap();
    assert_eq!(cross.lines().count(), 2, "{cross}");
    // A folder without the study's cases: missing cases are an error unless allowed.
    let empty = dir.join("empty").to_string_lossy().into_owned();
    let missing = starris(&["report", &study, "--from", &empty, "--quick"]);
    assert!(
        !missing.status.success()
            && text(&missing.stderr).contains("7 cases of the study are not in")
    );
    // The full study in the same folder is another sweep, refused by name.
    let full = starris(&["sweep", &study, "--out", &out_s, "--quiet"]);
    assert!(!full.status.success());
    assert!(
        text(&full.stderr).contains("another sweep") || text(&full.stderr).contains("differ"),
        "{}",
        text(&full.stderr)
    );
}

#[test]
fn quick_is_for_study_files() {
    let dir = folder("quick-sweep");
    let sweep = dir.join("sweep.toml");
    std::fs::write(&sweep, "schemes = [\"no-surface\"]\n").unwrap();
    let out = dir.join("out").to_string_lossy().into_owned();
    let run = starris(&["sweep", &sweep.to_string_lossy(), "--out", &out, "--quick"]);
    assert!(!run.status.success());
    assert!(text(&run.stderr).contains("--quick takes a study file"), "{}", text(&run.stderr));
}
