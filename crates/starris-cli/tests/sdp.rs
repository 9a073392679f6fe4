//! `starris sdp FILE [--json]`: a tiny SDPA problem with a known optimum, and bad files.

use std::process::Command;

fn temp_file(name: &str, text: &str) -> std::path::PathBuf {
    let folder = std::env::temp_dir().join(format!("starris-sdp-{}", std::process::id()));
    std::fs::create_dir_all(&folder).unwrap();
    let path = folder.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

/// SDPA's (P): minimise x s.t. x·I − F_0 = [[x, 1], [1, x]] ⪰ 0, whose optimum is x = 1.
const TINY: &str =
    "\"min x s.t. [[x,1],[1,x]] psd\n1\n1\n2\n1.0\n0 1 1 2 -1.0\n1 1 1 1 1.0\n1 1 2 2 1.0\n";

#[test]
fn solves_a_tiny_sdpa_problem() {
    let path = temp_file("tiny.dat-s", TINY);
    let out = Command::new(env!("CARGO_BIN_EXE_starris"))
        .args(["sdp", path.to_str().unwrap(), "--json"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(report["status"], "optimal");
    assert_eq!(report["convention"], "sdpa");
    for key in ["primal_objective", "dual_objective"] {
        let value = report[key].as_f64().unwrap();
        assert!((value - 1.0).abs() < 1e-7, "{key} = {value}");
    }
    assert!(report["relative_gap"].as_f64().unwrap() <= 1e-8);
    let text = Command::new(env!("CARGO_BIN_EXE_starris"))
        .args(["sdp", path.to_str().unwrap()])
        .output()
        .unwrap();
    let text = String::from_utf8(text.stdout).unwrap();
    assert!(text.contains("status: optimal") && text.contains("iterations in"), "{text}");
    let traced = Command::new(env!("CARGO_BIN_EXE_starris"))
        .args(["sdp", path.to_str().unwrap(), "--trace"])
        .output()
        .unwrap();
    let traced = String::from_utf8(traced.stdout).unwrap();
    let rows =
        traced.lines().filter(|l| l.trim_start().starts_with(|c: char| c.is_ascii_digit())).count();
    assert!(traced.starts_with("iter ") && rows >= 2, "{traced}");
}

#[test]
fn refuses_a_corrupt_file() {
    let path = temp_file("corrupt.dat-s", "1\n1\n2\n1.0\n0 1 1 2\n");
    let out = Command::new(env!("CARGO_BIN_EXE_starris"))
        .args(["sdp", path.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("SDPA line 5") && stderr.contains("needs 5 fields"), "{stderr}");
    assert_eq!(out.status.code(), Some(1));
}

/// Each status has its documented exit code, and the report is on standard output either way
/// (`starris sdp` once exited 0 on infeasible and failed solves).
#[test]
fn exit_codes_follow_the_status() {
    // SDPA's (P): minimise x s.t. diag(x − 1, −x − 1) ⪰ 0, infeasible; its (D) is unbounded.
    let primal_infeasible = "1\n1\n-2\n1.0\n0 1 1 1 1.0\n0 1 2 2 1.0\n1 1 1 1 1.0\n1 1 2 2 -1.0\n";
    // SDPA's (P): minimise −x s.t. diag(x, x) ⪰ 0, unbounded; its (D) is infeasible.
    let dual_infeasible = "1\n1\n-2\n-1.0\n1 1 1 1 1.0\n1 1 2 2 1.0\n";
    let cases = [
        ("tiny.dat-s", TINY, &[][..], 0, "optimal"),
        ("pinf.dat-s", primal_infeasible, &[][..], 3, "primal infeasible"),
        ("dinf.dat-s", dual_infeasible, &[][..], 4, "dual infeasible"),
        ("limit.dat-s", TINY, &["--max-iterations", "1"][..], 5, "iteration limit"),
    ];
    for (name, text, extra, code, status) in cases {
        let path = temp_file(name, text);
        let out = Command::new(env!("CARGO_BIN_EXE_starris"))
            .args(["sdp", path.to_str().unwrap(), "--json"])
            .args(extra)
            .output()
            .unwrap();
        assert_eq!(
            out.status.code(),
            Some(code),
            "{name}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert!(report["status"].as_str().unwrap().starts_with(status), "{name}: {report}");
        assert_eq!(report["exit_code"], code, "{name}");
    }
}
