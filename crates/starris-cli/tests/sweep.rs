//! `starris sweep` and `starris merge`: shards cover the grid, finished cases are never
//! recomputed (also after a kill), and the merged table re-evaluates every case.

mod common;

use common::{folder, starris, text};

use std::path::Path;
use std::process::Command;
use std::time::{Duration, SystemTime};

use starris_channel::Scenario;

/// A sweep of the small scenario: 2 schemes × 2 element counts × 2 seeds = 8 cases.
fn write_sweep(dir: &Path) -> String {
    std::fs::write(dir.join("small.toml"), Scenario::small().to_toml()).unwrap();
    let sweep = "schemes = [\"energy-splitting\", \"no-surface\"]\nseeds = [1, 2]\n\
                 scenario_file = \"small.toml\"\n\n[grid]\n\"surface.elements\" = [4, 8]\n";
    let path = dir.join("sweep.toml");
    std::fs::write(&path, sweep).unwrap();
    path.to_string_lossy().into_owned()
}

/// Case file name → modification time.
fn case_files(out: &Path) -> Vec<(String, SystemTime)> {
    let Ok(entries) = std::fs::read_dir(out.join("cases")) else { return Vec::new() };
    // A file listed here can be renamed away before its metadata is read (the sweep writes
    // through temporary files): those are skipped.
    let mut files: Vec<_> = entries
        .flatten()
        .filter_map(|e| {
            let modified = e.metadata().and_then(|m| m.modified()).ok()?;
            Some((e.file_name().to_string_lossy().into_owned(), modified))
        })
        .filter(|(name, _)| !name.ends_with(".tmp"))
        .collect();
    files.sort();
    files
}

#[test]
fn shards_cover_the_grid_and_merge_evaluates_every_case() {
    let dir = folder("sweep_shards");
    let sweep = write_sweep(&dir);
    let out = dir.join("out");
    let out_str = out.to_string_lossy().into_owned();
    for shard in ["0/3", "1/3", "2/3"] {
        let run = starris(&["sweep", &sweep, "--out", &out_str, "--shard", shard, "--quiet"]);
        assert!(run.status.success(), "{}", text(&run.stderr));
    }
    let files = case_files(&out);
    assert_eq!(files.len(), 8, "{files:?}");
    assert!(files.iter().all(|(name, _)| !name.starts_with('.')), "temporary files left");
    let merge = starris(&["merge", &out_str]);
    assert!(merge.status.success(), "{}", text(&merge.stderr));
    let csv = std::fs::read_to_string(out.join("merged.csv")).unwrap();
    let mut lines = csv.lines();
    let header = lines.next().unwrap();
    assert!(header.starts_with("id,scheme,seed,surface.elements,elements,status"), "{header}");
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), 8);
    assert!(rows.iter().all(|r| r.ends_with(",true")), "{csv}");
    // The element count the grid set is the one the stored scenario has.
    for row in &rows {
        let fields: Vec<&str> = row.split(',').collect();
        assert_eq!(fields[3], fields[4], "{row}");
    }

    // A missing case makes merge fail unless allowed, and merge names it in words.
    std::fs::remove_file(out.join("cases").join(&files[0].0)).unwrap();
    let id = files[0].0.trim_end_matches(".json");
    let merge = starris(&["merge", &out_str]);
    assert!(!merge.status.success());
    let stderr = text(&merge.stderr);
    let named = stderr.lines().find(|l| l.starts_with(&format!("missing: {id} (")));
    let named = named.unwrap_or_else(|| panic!("the missing case is not named: {stderr}"));
    assert!(named.contains(", seed ") && named.contains("surface.elements = "), "{named}");
    assert!(!named.contains("Some(") && !named.contains("Number("), "{named}");
    let allowed = starris(&["merge", &out_str, "--allow-missing"]);
    assert!(allowed.status.success());
    assert!(
        text(&allowed.stdout).contains(&format!("missing: {id} (")),
        "{}",
        text(&allowed.stdout)
    );

    // A case the scenario refuses is named in words too.
    let slow = dir.join("slow.toml");
    std::fs::write(&slow, "schemes = [\"no-surface\"]\nseeds = [1]\n[grid]\n\"uav.slots\" = [5]\n")
        .unwrap();
    let bad = starris(&["sweep", &slow.to_string_lossy(), "--out", &out_str]);
    let stderr = text(&bad.stderr);
    assert!(
        stderr.contains("case no-surface, seed 1, uav.slots = 5: invalid uav.max_step_m"),
        "{stderr}"
    );

    // Bad shards and grids are refused.
    let bad = starris(&["sweep", &sweep, "--out", &out_str, "--shard", "3/3"]);
    assert!(!bad.status.success());
    assert!(text(&bad.stderr).contains("shard"), "{}", text(&bad.stderr));
    let typo = dir.join("typo.toml");
    std::fs::write(&typo, "schemes = [\"energy-splitting\"]\n[grid]\n\"surface.element\" = [4]\n")
        .unwrap();
    let bad = starris(&["sweep", &typo.to_string_lossy(), "--out", &out_str]);
    assert!(!bad.status.success());
    assert!(text(&bad.stderr).contains("grid.surface.element"), "{}", text(&bad.stderr));
}

#[test]
fn a_killed_sweep_resumes_without_recomputing_finished_cases() {
    let dir = folder("sweep_resume");
    let sweep = write_sweep(&dir);
    let out = dir.join("out");
    let out_str = out.to_string_lossy().into_owned();
    let mut child = Command::new(env!("CARGO_BIN_EXE_starris"))
        .args(["sweep", &sweep, "--out", &out_str, "--quiet", "--threads", "1"])
        .spawn()
        .unwrap();
    // Kill as soon as some but not all cases are written.
    let deadline = std::time::Instant::now() + Duration::from_secs(120);
    loop {
        let n = case_files(&out).iter().filter(|(name, _)| !name.starts_with('.')).count();
        if n >= 2 || std::time::Instant::now() > deadline {
            break;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let before: Vec<_> =
        case_files(&out).into_iter().filter(|(name, _)| !name.starts_with('.')).collect();
    assert!(before.len() >= 2, "{before:?}");
    // A killed case may leave its temporary file; it never becomes a result file.
    let resumed = starris(&["sweep", &sweep, "--out", &out_str, "--quiet"]);
    assert!(resumed.status.success(), "{}", text(&resumed.stderr));
    let summary = text(&resumed.stdout);
    assert!(summary.contains(&format!("{} already finished", before.len())), "{summary}");
    let after = case_files(&out);
    // The killed writer's temporary file was removed when its case was written again.
    assert!(after.iter().all(|(name, _)| !name.starts_with('.')), "left over: {after:?}");
    assert_eq!(after.len(), 8);
    for (name, modified) in &before {
        let now = after.iter().find(|(n, _)| n == name).unwrap();
        assert_eq!(&now.1, modified, "{name} was rewritten");
    }
    // A third run has nothing to do.
    let again = starris(&["sweep", &sweep, "--out", &out_str, "--quiet"]);
    assert!(text(&again.stdout).contains("0 run, 8 already finished"), "{}", text(&again.stdout));
}

/// A damaged case file is named by `merge` with the failed check, and the next sweep recomputes
/// it (a parsable but tampered file was once never recomputed, and random bytes counted as
/// "missing").
#[test]
fn damaged_case_files_are_named_and_recomputed() {
    let dir = folder("sweep_damaged");
    let sweep = write_sweep(&dir);
    let out = dir.join("out");
    let out_str = out.to_string_lossy().into_owned();
    let run = starris(&["sweep", &sweep, "--out", &out_str, "--quiet"]);
    assert!(run.status.success(), "{}", text(&run.stderr));
    let files = case_files(&out);
    assert_eq!(files.len(), 8);

    // A parsable file with a forged rate: merge names the file and the check.
    let tampered = out.join("cases").join(&files[0].0);
    let mut result: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&tampered).unwrap()).unwrap();
    let rate = &mut result["slots"][3]["rate_bps_hz"][0];
    *rate = serde_json::json!(rate.as_f64().unwrap() + 0.5);
    std::fs::write(&tampered, serde_json::to_string(&result).unwrap()).unwrap();
    let merge = starris(&["merge", &out_str]);
    assert!(!merge.status.success());
    let stderr = text(&merge.stderr);
    assert!(stderr.contains(&files[0].0) && stderr.contains("rates, bit/s/Hz"), "{stderr}");

    // Random bytes: named as unreadable, not counted as missing.
    let garbage = out.join("cases").join(&files[1].0);
    std::fs::write(&garbage, [0xff, 0xfe, 0x00, 0x80, 0x41]).unwrap();
    let merge = starris(&["merge", &out_str, "--allow-missing"]);
    assert!(!merge.status.success());
    let stderr = text(&merge.stderr);
    assert!(stderr.contains(&files[1].0) && stderr.contains("not UTF-8"), "{stderr}");

    // The sweep recomputes both, says so, and the merge passes again.
    let rerun = starris(&["sweep", &sweep, "--out", &out_str, "--quiet"]);
    assert!(rerun.status.success(), "{}", text(&rerun.stderr));
    let summary = text(&rerun.stdout);
    assert!(summary.contains("2 run, 6 already finished"), "{summary}");
    assert!(summary.contains("recomputed a damaged case file") && summary.contains(&files[0].0));
    let merge = starris(&["merge", &out_str]);
    assert!(merge.status.success(), "{}", text(&merge.stderr));
}

/// SIGKILL after 1, 3 and 6 finished cases, each time resumed by the next start: every
/// interrupted sweep resumes without rewriting a finished case, and the final folder holds the
/// eight results only, all passing the merge.
#[test]
fn sweeps_killed_repeatedly_resume_and_merge() {
    let dir = folder("sweep_killed_repeatedly");
    let sweep = write_sweep(&dir);
    let out = dir.join("out");
    let out_str = out.to_string_lossy().into_owned();
    let done =
        |out: &Path| case_files(out).into_iter().filter(|(n, _)| !n.starts_with('.')).count();
    for kill_after in [1, 3, 6] {
        let before = case_files(&out);
        let mut child = Command::new(env!("CARGO_BIN_EXE_starris"))
            .args(["sweep", &sweep, "--out", &out_str, "--quiet", "--threads", "1"])
            .stdout(std::process::Stdio::null())
            .spawn()
            .unwrap();
        let deadline = std::time::Instant::now() + Duration::from_secs(120);
        while done(&out) < kill_after && std::time::Instant::now() < deadline {
            std::thread::sleep(Duration::from_millis(2));
        }
        let _ = child.kill();
        child.wait().unwrap();
        let after = case_files(&out);
        for (name, modified) in before.iter().filter(|(n, _)| !n.starts_with('.')) {
            let now = after.iter().find(|(n, _)| n == name).expect("a finished case vanished");
            assert_eq!(&now.1, modified, "{name} was rewritten after a kill at {kill_after}");
        }
    }
    let last = starris(&["sweep", &sweep, "--out", &out_str, "--quiet"]);
    assert!(last.status.success(), "{}", text(&last.stderr));
    let files = case_files(&out);
    assert_eq!(files.len(), 8, "{files:?}");
    assert!(files.iter().all(|(n, _)| !n.starts_with('.')), "{files:?}");
    assert!(starris(&["merge", &out_str]).status.success());
}

/// Without direct links the seeds and coherences are one computation: the sweep runs it once
/// and relabels it for the other cases, and every case file still passes its evaluation.
#[test]
fn identical_computations_run_once() {
    let dir = folder("sweep_identical");
    let mut scenario = Scenario::small();
    scenario.propagation.direct_link = false;
    std::fs::write(dir.join("small.toml"), scenario.to_toml()).unwrap();
    let sweep = "schemes = [\"energy-splitting\", \"random-phase\"]\nseeds = [1, 2]\n\
                 scenario_file = \"small.toml\"\n\n[grid]\n\"fading.coherence\" = [\"slot\", \"flight\"]\n";
    std::fs::write(dir.join("sweep.toml"), sweep).unwrap();
    let out = dir.join("out");
    let (sweep, out_str) = (dir.join("sweep.toml"), out.to_string_lossy().into_owned());
    let summary_path = dir.join("summary.json");
    let run = starris(&[
        "sweep",
        &sweep.to_string_lossy(),
        "--out",
        &out_str,
        "--quiet",
        "--summary",
        &summary_path.to_string_lossy(),
    ]);
    assert!(run.status.success(), "{}", text(&run.stderr));
    // Energy splitting: one run for its four cases; random phases depend on the seed: two runs,
    // each relabelled for the other coherence.
    let summary = text(&run.stdout);
    assert!(
        summary.contains("3 run, 0 already finished, 5 the run of an identical computation"),
        "{summary}"
    );
    // The same as data.
    let data: starris::SweepSummary =
        serde_json::from_str(&std::fs::read_to_string(&summary_path).unwrap()).unwrap();
    assert_eq!(
        data,
        starris::SweepSummary {
            format: starris::SWEEP_SUMMARY_FORMAT.to_owned(),
            cases: 8,
            shard: [0, 1],
            in_shard: 8,
            run: 3,
            already_finished: 0,
            relabelled: 5,
            recomputed_damaged: Vec::new(),
        }
    );
    assert_eq!(case_files(&out).len(), 8);
    let merge = starris(&["merge", &out_str]);
    assert!(merge.status.success(), "{}", text(&merge.stderr));
    assert!(text(&merge.stdout).contains("0 failed evaluation"), "{}", text(&merge.stdout));
}

/// The rows of a CSV file without quoted commas, as maps from its header.
fn csv_rows(text: &str) -> Vec<std::collections::BTreeMap<String, String>> {
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    lines
        .map(|l| {
            header.iter().map(|h| h.to_string()).zip(l.split(',').map(str::to_owned)).collect()
        })
        .collect()
}

#[test]
fn merge_summary_tabulates_each_scheme_and_grid_point_over_the_seeds() {
    let dir = folder("sweep-summary");
    std::fs::write(dir.join("small.toml"), Scenario::small().to_toml()).unwrap();
    let sweep = "schemes = [\"energy-splitting\", \"no-surface\"]\nseeds = [1, 2, 3]\n\
                 scenario_file = \"small.toml\"\n\n[grid]\n\"surface.elements\" = [4, 8]\n\n\
                 [settings.beamforming]\nmethod = \"gradient\"\n";
    std::fs::write(dir.join("sweep.toml"), sweep).unwrap();
    let out = dir.join("out").to_string_lossy().into_owned();
    let run =
        starris(&["sweep", &dir.join("sweep.toml").to_string_lossy(), "--out", &out, "--quiet"]);
    assert!(run.status.success(), "{}", text(&run.stderr));
    let merge = starris(&["merge", &out, "--summary"]);
    assert!(merge.status.success(), "{}", text(&merge.stderr));
    let merged = csv_rows(&std::fs::read_to_string(dir.join("out/merged.csv")).unwrap());
    let summary = csv_rows(&std::fs::read_to_string(dir.join("out/summary.csv")).unwrap());
    assert_eq!(summary.len(), 4, "2 schemes × 2 M");
    // Independently: the mean, the sample standard deviation and t(0.975, 2) = 4.302653 from the
    // table (NIST/SEMATECH e-Handbook 1.3.6.7.2).
    for row in &summary {
        let values: Vec<f64> = merged
            .iter()
            .filter(|m| {
                m["scheme"] == row["scheme"] && m["surface.elements"] == row["surface.elements"]
            })
            .map(|m| m["average_sum_rate_bps_hz"].parse().unwrap())
            .collect();
        assert_eq!(values.len(), 3);
        let mean = values.iter().sum::<f64>() / 3.0;
        let sd = (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / 2.0).sqrt();
        let half = 4.302653 * sd / 3f64.sqrt();
        let got = |name: &str| row[name].parse::<f64>().unwrap();
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-6 * b.abs().max(1e-9);
        assert_eq!(row["n"], "3");
        assert!(close(got("average_sum_rate_bps_hz_mean"), mean));
        assert!(close(got("average_sum_rate_bps_hz_low"), mean - half), "{row:?}");
        assert!(close(got("average_sum_rate_bps_hz_high"), mean + half), "{row:?}");
        let least = values.iter().copied().fold(f64::INFINITY, f64::min);
        assert_eq!(got("average_sum_rate_bps_hz_min"), least);
    }
    let md = std::fs::read_to_string(dir.join("out/summary.md")).unwrap();
    assert!(md.starts_with("| scheme | surface.elements | n |") && md.lines().count() == 6, "{md}");
}
