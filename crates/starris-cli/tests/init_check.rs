//! `starris init | starris check -`: the default scenario, its summary, and refusals of bad input.

use std::io::Write;
use std::process::{Command, Output, Stdio};

fn starris(args: &[&str], stdin: Option<&[u8]>) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_starris"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the starris binary starts");
    let mut input = child.stdin.take().expect("stdin is piped");
    if let Some(bytes) = stdin {
        input.write_all(bytes).expect("stdin accepts the scenario");
    }
    drop(input);
    child.wait_with_output().expect("the starris binary finishes")
}

/// SNRs by hand from MODEL.md §2 for the default scenario: P = 1 W, ξ = 1e-3, σ² = 1e-11,
/// H = 30, z_R = 20, ω_R = (0, 0), o = (3, 2, 2.8), M = 40.
fn by_hand(user: [f64; 2], uav: [f64; 2]) -> (f64, f64) {
    let (p, xi, noise, h, z) = (1.0, 1e-3, 1e-11, 30.0, 20.0);
    let sq = |a: f64| a * a;
    let d2 = sq(h) + sq(uav[0] - user[0]) + sq(uav[1] - user[1]);
    let l2 = sq(h - z) + sq(uav[0]) + sq(uav[1]);
    let e2 = sq(z) + sq(user[0]) + sq(user[1]);
    let direct = p * xi / d2.powf(1.5) / noise;
    let cascade = p * sq(40.0 * xi) / (l2 * e2.powf(1.4)) / noise;
    (10.0 * direct.log10(), 10.0 * cascade.log10())
}

#[test]
fn init_piped_into_check_prints_the_budget_table() {
    let init = starris(&["init"], None);
    assert!(init.status.success());
    assert_eq!(init.stdout, starris_channel::PAPER_SCENARIO_TOML.as_bytes());

    let text = starris(&["check", "-"], Some(&init.stdout));
    assert!(text.status.success(), "{}", String::from_utf8_lossy(&text.stderr));
    let text = String::from_utf8(text.stdout).unwrap();
    assert!(
        text.contains("straight line: 16.67 m per slot against max_step_m = 25.00 m"),
        "{text}"
    );
    assert!(text.contains("users K = 5 (2 reflection, 3 transmission)"), "{text}");

    let json = starris(&["check", "-", "--json"], Some(&init.stdout));
    assert!(json.status.success());
    let summary: serde_json::Value = serde_json::from_slice(&json.stdout).unwrap();
    let users = [[30.0, -20.0], [25.0, 30.0], [-20.0, -35.0], [-30.0, 5.0], [-15.0, 40.0]];
    let positions = [[10.0, -250.0], [10.0, 0.0], [10.0, 250.0]];
    for (k, user) in users.iter().enumerate() {
        let row = &summary["users"][k];
        for (i, uav) in positions.iter().enumerate() {
            let (direct, cascade) = by_hand(*user, *uav);
            let got_direct = row["direct_snr_db"][i].as_f64().unwrap();
            let got_cascade = row["cascade_snr_db"][i].as_f64().unwrap();
            assert!(
                (got_direct - direct).abs() < 1e-9,
                "user {k} at {uav:?}: {got_direct} vs {direct}"
            );
            assert!(
                (got_cascade - cascade).abs() < 1e-9,
                "user {k} at {uav:?}: {got_cascade} vs {cascade}"
            );
            // Each printed value appears in the text table, rounded to 0.01 dB.
            assert!(text.contains(&format!("{direct:.2}")), "{direct:.2} missing from\n{text}");
            assert!(text.contains(&format!("{cascade:.2}")), "{cascade:.2} missing from\n{text}");
        }
    }
    assert!((summary["straight_line_step_m"].as_f64().unwrap() - 500.0 / 30.0).abs() < 1e-12);
}

#[test]
fn init_writes_the_file_and_check_reads_it() {
    let folder = std::env::temp_dir().join(format!("starris-init-{}", std::process::id()));
    std::fs::create_dir_all(&folder).unwrap();
    let path = folder.join("paper.toml");
    let init = starris(&["init", "--out", path.to_str().unwrap()], None);
    assert!(init.status.success());
    assert_eq!(std::fs::read_to_string(&path).unwrap(), starris_channel::PAPER_SCENARIO_TOML);
    assert!(starris(&["check", path.to_str().unwrap()], None).status.success());
    // No temporary file is left behind.
    assert_eq!(std::fs::read_dir(&folder).unwrap().count(), 1);
    std::fs::remove_dir_all(&folder).unwrap();
}

#[test]
fn check_refuses_an_invalid_scenario_naming_the_field() {
    let text =
        starris_channel::PAPER_SCENARIO_TOML.replace("max_step_m = 25.0", "max_step_m = 5.0");
    let out = starris(&["check", "-"], Some(text.as_bytes()));
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("uav.max_step_m"), "{stderr}");
    assert!(stderr.contains("needs at least"), "{stderr}");
}

#[test]
fn check_refuses_a_missing_file() {
    let out = starris(&["check", "/nonexistent/scenario.toml"], None);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("/nonexistent/scenario.toml"));
}

/// With M large enough that SROCR would take hours, `check` warns (and names the way out);
/// at the default M, or with a fast beamformer, it does not.
#[test]
fn check_warns_when_srocr_would_take_hours() {
    let default = String::from_utf8(starris(&["init"], None).stdout).unwrap();
    let large = default.replace("elements = 40", "elements = 512");
    assert_ne!(large, default, "the default scenario sets elements = 40");
    let warned = starris(&["check", "-"], Some(large.as_bytes()));
    assert!(warned.status.success());
    let text = String::from_utf8(warned.stdout).unwrap();
    assert!(
        text.contains("warning: beamformer srocr at M = 512")
            && text.contains("--beamformer gradient"),
        "{text}"
    );
    for (scenario, args) in
        [(&default, vec!["check", "-"]), (&large, vec!["check", "-", "--beamformer", "gradient"])]
    {
        let quiet = starris(&args, Some(scenario.as_bytes()));
        assert!(quiet.status.success());
        assert!(!String::from_utf8(quiet.stdout).unwrap().contains("warning"), "{args:?}");
    }
    let json = starris(&["check", "-", "--json"], Some(large.as_bytes()));
    let summary: serde_json::Value = serde_json::from_slice(&json.stdout).unwrap();
    assert!(summary["srocr_run_estimate_s"].as_f64().unwrap() > 3600.0);
    assert_eq!(summary["warnings"].as_array().unwrap().len(), 1);
}
