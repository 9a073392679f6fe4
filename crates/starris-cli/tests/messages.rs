//! Error messages say where: byte offsets of invalid UTF-8, field paths of JSON errors, a
//! settings error once and under the field the user set, JSON problem errors with the reason,
//! and `check` warning when every link is far below the noise.

mod common;

use common::{folder, starris};

use starris_channel::Scenario;

fn stderr_of(args: &[&str]) -> String {
    let out = starris(args);
    assert_eq!(out.status.code(), Some(1), "{args:?}: {}", String::from_utf8_lossy(&out.stdout));
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn invalid_utf8_is_reported_with_its_byte_offset() {
    let dir = folder("messages_utf8");
    let mut bytes = Scenario::paper().to_toml().into_bytes();
    bytes.splice(7..7, [0xff, 0xfe]);
    let path = dir.join("bad.toml");
    std::fs::write(&path, bytes).unwrap();
    let stderr = stderr_of(&["check", path.to_str().unwrap()]);
    assert!(stderr.contains("offset 7") && stderr.contains("not UTF-8"), "{stderr}");
    let problem = dir.join("bad.dat-s");
    std::fs::write(&problem, b"1\n1\n2\n\xc3\n").unwrap();
    let stderr = stderr_of(&["sdp", problem.to_str().unwrap()]);
    assert!(stderr.contains("offset 6"), "{stderr}");
}

#[test]
fn json_errors_name_the_field_path() {
    let dir = folder("messages_json");
    let mut value = serde_json::to_value(Scenario::paper()).unwrap();
    value["uav"]["slots"] = serde_json::json!(-1);
    let path = dir.join("negative.json");
    std::fs::write(&path, serde_json::to_string_pretty(&value).unwrap()).unwrap();
    let stderr = stderr_of(&["check", path.to_str().unwrap()]);
    assert!(stderr.contains("uav.slots: invalid value: integer `-1`"), "{stderr}");
    value["uav"].as_object_mut().unwrap().remove("slots");
    std::fs::write(&path, serde_json::to_string_pretty(&value).unwrap()).unwrap();
    let stderr = stderr_of(&["check", path.to_str().unwrap()]);
    assert!(stderr.contains("uav: missing field `slots`"), "{stderr}");

    // A JSON problem file says what is wrong, not only where.
    let problem = dir.join("problem.json");
    std::fs::write(&problem, r#"{"format": "starris-sdp-problem/1", "blocks": []}"#).unwrap();
    let stderr = stderr_of(&["sdp", problem.to_str().unwrap()]);
    assert!(stderr.contains("a required field is missing"), "{stderr}");
}

#[test]
fn a_bad_setting_is_named_once_under_its_own_field_before_the_run() {
    let dir = folder("messages_settings");
    let scenario = dir.join("s.toml");
    std::fs::write(&scenario, Scenario::small().to_toml()).unwrap();
    let settings = dir.join("settings.toml");
    std::fs::write(&settings, "[trajectory]\ninitial_trust_radius_m = 1000.0\n").unwrap();
    let out = dir.join("r.json");
    let stderr = stderr_of(&[
        "run",
        scenario.to_str().unwrap(),
        "--settings",
        settings.to_str().unwrap(),
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(stderr.matches("initial_trust_radius_m").count(), 1, "{stderr}");
    assert!(!stderr.contains("max_trust_radius_m = "), "{stderr}");
    assert!(!out.exists());
}

/// `evaluate` says which scenario a result belongs to, which field differs and which slot
/// breaks a constraint.
#[test]
fn evaluate_names_the_other_scenario_the_field_and_the_slot() {
    let dir = folder("messages_evaluate");
    let scenario = Scenario::small();
    let path = dir.join("s.toml");
    std::fs::write(&path, scenario.to_toml()).unwrap();
    let result = dir.join("r.json");
    let (path_str, result_str) = (path.to_string_lossy(), result.to_string_lossy());
    let run =
        starris(&["run", &path_str, "--quiet", "--beamformer", "aligned", "--out", &result_str]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));

    // One user fewer: another scenario, said so before any check.
    let mut fewer = scenario.clone();
    fewer.users.pop();
    let other = dir.join("fewer.toml");
    std::fs::write(&other, fewer.to_toml()).unwrap();
    let stderr = stderr_of(&["evaluate", &other.to_string_lossy(), &result_str]);
    assert!(stderr.contains("the result was computed on another scenario (users"), "{stderr}");
    assert!(stderr.contains("evaluate it against the scenario it was run on"), "{stderr}");
    assert!(!stderr.contains("invalid fading"), "{stderr}");

    // A changed power budget: the check names the field and both values.
    let mut stronger = scenario.clone();
    stronger.uav.max_power_dbm += 3.0;
    std::fs::write(&other, stronger.to_toml()).unwrap();
    let out = starris(&["evaluate", &other.to_string_lossy(), &result_str]);
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    let line = stdout.lines().find(|l| l.contains("scenario matches")).unwrap_or_default();
    assert!(line.starts_with("FAIL"), "{stdout}");
    assert!(line.contains("at uav.max_power_dbm: 33"), "{line}");
    assert!(line.contains("in the scenario, 30"), "{line}");

    // A slot over the budget is named.
    let mut value: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&result).unwrap()).unwrap();
    let power = value["slots"][4]["power_w"][0].as_f64().unwrap();
    value["slots"][4]["power_w"][0] = serde_json::json!(power + 1.0);
    std::fs::write(&result, serde_json::to_string(&value).unwrap()).unwrap();
    let out = starris(&["evaluate", &path_str, &result_str]);
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    let line = stdout.lines().find(|l| l.contains("power budget (7g)")).unwrap_or_default();
    assert!(line.starts_with("FAIL") && line.ends_with("at slot 4"), "{stdout}");
}

#[test]
fn check_warns_when_every_link_is_far_below_the_noise() {
    let dir = folder("messages_weak_links");
    let mut scenario = Scenario::paper();
    let default = dir.join("default.toml");
    std::fs::write(&default, scenario.to_toml()).unwrap();
    scenario.propagation.noise_dbm = -10.0;
    let noisy = dir.join("noisy.toml");
    std::fs::write(&noisy, scenario.to_toml()).unwrap();
    let report = |path: &std::path::Path| {
        let out = starris(&["check", path.to_str().unwrap()]);
        assert!(out.status.success());
        String::from_utf8_lossy(&out.stdout).into_owned()
    };
    let warned = report(&noisy);
    assert!(
        warned.contains("warning: every link is more than 10 dB below the noise at full power")
            && warned.contains("R1's direct link, has an SNR of -38.5 dB")
            && warned.contains("propagation.noise_dbm"),
        "{warned}"
    );
    assert!(!report(&default).contains("below the noise"));
}
