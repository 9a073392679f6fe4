//! SIGINT (Ctrl-C) and SIGTERM during each block of `starris run`: the run stops inside that
//! block, says where, exits 130 and writes nothing.

mod common;

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Command, Stdio};

use common::folder;
use starris_channel::Scenario;

/// Starts `starris run --progress lines` on `scenario` with `extra` arguments, sends `signals`
/// once a line reports a step of `block`, and returns the exit code and every line of standard
/// error after the one the signal followed.
fn signalled_in(
    dir: &Path,
    scenario: &Scenario,
    extra: &[&str],
    block: &str,
    signals: &[&str],
) -> (Option<i32>, Vec<String>) {
    let path = dir.join("scenario.toml");
    std::fs::write(&path, scenario.to_toml()).unwrap();
    let out = dir.join("result.json");
    let mut child = Command::new(env!("CARGO_BIN_EXE_starris"))
        .args(["run", &path.to_string_lossy(), "--progress", "lines", "--threads", "1"])
        .args(["--out", &out.to_string_lossy()])
        .args(extra)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut lines = BufReader::new(child.stderr.take().unwrap()).lines();
    let marker = format!("{block} block: ");
    let mut signalled = false;
    for line in lines.by_ref() {
        let line = line.unwrap();
        if line.contains(&marker) && line.contains(" done") {
            for signal in signals {
                let kill = Command::new("kill").args([*signal, &child.id().to_string()]).status();
                assert!(kill.unwrap().success());
            }
            signalled = true;
            break;
        }
    }
    assert!(signalled, "the run never reported a step of the {block} block");
    let after: Vec<String> = lines.map(Result::unwrap).collect();
    let status = child.wait().unwrap();
    (status.code(), after)
}

/// The checks every stopped run must pass: exit 130, a last line saying it stopped inside
/// `block` and wrote nothing, and only the scenario left in the folder.
fn assert_stopped_inside(dir: &Path, block: &str, code: Option<i32>, after: &[String]) {
    assert_eq!(code, Some(130), "{after:?}");
    let last = after.last().map(String::as_str).unwrap_or_default();
    assert!(last.starts_with("stopped: "), "{last}");
    assert!(last.contains(&format!("was interrupted in the {block} block")), "{last}");
    assert!(last.contains("nothing written"), "{last}");
    // The block did not finish: no line reports its end after the signal.
    assert!(
        !after.iter().any(|l| l.contains(&format!("{block} block: finished"))),
        "{block} finished after the signal: {after:?}"
    );
    let mut left: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    left.sort();
    assert_eq!(left, ["scenario.toml"], "files left by the stopped run");
}

#[test]
fn sigint_in_the_beamforming_block_stops_it_there() {
    // SROCR at M = 40: each slot takes a good part of a second.
    let dir = folder("signal_beamforming");
    let (code, after) = signalled_in(&dir, &Scenario::paper(), &[], "beamforming", &["-INT"]);
    assert_stopped_inside(&dir, "beamforming", code, &after);
}

#[test]
fn sigint_in_the_trajectory_block_stops_it_there() {
    // No surface over 300 slots: the first trajectory block takes about 2 s (13 P6 solves).
    let mut scenario = Scenario::paper();
    scenario.uav.slots = 300;
    let dir = folder("signal_trajectory");
    let extra = ["--scheme", "no-surface"];
    let (code, after) = signalled_in(&dir, &scenario, &extra, "trajectory", &["-INT"]);
    assert_stopped_inside(&dir, "trajectory", code, &after);
    // Within one step: at most the P6 solve in flight reports after the signal.
    let steps = after
        .iter()
        .filter(|l| l.starts_with("no-surface: ") && l.contains("trajectory block: step"))
        .count();
    assert!(steps <= 1, "{steps} steps after the signal: {after:?}");
}

#[test]
fn sigint_and_sigterm_in_the_power_block_stop_it_there() {
    // Under max–min the power block takes every slot at once in up to 50 conic steps (MODEL.md
    // §9), tens of milliseconds each at 60 slots, after a fast closed-form beamforming block.
    let mut scenario = Scenario::paper();
    scenario.uav.slots = 60;
    let extra = ["--scheme", "straight-line", "--beamformer", "aligned", "--objective", "max-min"];
    for signal in ["-INT", "-TERM"] {
        let dir = folder(&format!("signal_power{signal}"));
        let (code, after) = signalled_in(&dir, &scenario, &extra, "power", &[signal]);
        assert_stopped_inside(&dir, "power", code, &after);
        // Within one step: at most the step in flight reports after the signal.
        let steps = after.iter().filter(|l| l.contains("power block: step")).count();
        assert!(steps <= 1, "{steps} steps after the signal: {after:?}");
    }
}

#[test]
fn a_second_sigint_ends_the_run_at_once_with_nothing_written() {
    let dir = folder("signal_twice");
    let (code, after) =
        signalled_in(&dir, &Scenario::paper(), &[], "beamforming", &["-INT", "-INT"]);
    assert_eq!(code, Some(130), "{after:?}");
    let left: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(left, ["scenario.toml"], "files left by the stopped run");
}
