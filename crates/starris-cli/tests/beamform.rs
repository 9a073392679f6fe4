//! `starris beamform --trace`: every P3 solve of a slot is reported, and the slot's result is
//! the best extracted or polished point of its trace.

mod common;

use common::{folder, starris, text};

use starris_channel::Scenario;

const STATUSES: [&str; 10] = [
    "optimal",
    "almost-optimal",
    "infeasible",
    "almost-infeasible",
    "unbounded",
    "almost-unbounded",
    "iteration-limit",
    "time-limit",
    "insufficient-progress",
    "numerical-error",
];

#[test]
fn the_trace_lists_every_solve_and_the_slot_keeps_its_best_point() {
    let dir = folder("beamform_trace");
    let path = dir.join("scenario.toml");
    std::fs::write(&path, Scenario::small().to_toml()).unwrap();
    let scenario = path.to_string_lossy().into_owned();
    let slots = ["--slot", "0", "--slot", "3"];
    let run = |extra: &[&str]| {
        let args = [&["beamform", scenario.as_str()][..], &slots, extra].concat();
        let out = starris(&args);
        assert!(out.status.success(), "{}", text(&out.stderr));
        text(&out.stdout)
    };

    let report: serde_json::Value = serde_json::from_str(&run(&["--json", "--trace"])).unwrap();
    let reported = report["slots"].as_array().unwrap();
    assert_eq!(reported.len(), 2);
    let mut solves = 0;
    for slot in reported {
        let trace = slot["trace"].as_array().unwrap();
        assert_eq!(trace.len() as u64, slot["solves"].as_u64().unwrap(), "{slot}");
        let ascent = slot["ascent_iterations"].as_u64().unwrap();
        assert_eq!(trace.len() as u64 + ascent, slot["iterations"].as_u64().unwrap(), "{slot}");
        solves += trace.len();
        // The rank-one polish's points count too (null: no ascent ran).
        let mut best = slot["ascent_best_bps_hz"].as_f64().unwrap_or(f64::NEG_INFINITY);
        for step in trace {
            assert!(STATUSES.contains(&step["status"].as_str().unwrap()), "{step}");
            assert_eq!(step["alpha"].as_array().unwrap().len(), 2);
            assert_eq!(step["rank_ratio"].as_array().unwrap().len(), 2);
            if let Some(exact) = step["exact_bps_hz"].as_f64() {
                best = best.max(exact);
            }
        }
        let (before, after) =
            (slot["before_bps_hz"].as_f64().unwrap(), slot["after_bps_hz"].as_f64().unwrap());
        assert!(after >= before, "{slot}");
        if slot["fell_back"] == false {
            assert_eq!(after, best, "the slot's result is its trace's best point: {slot}");
        } else {
            assert!(best <= before, "{slot}");
        }
    }
    assert!(solves > 2, "SROCR solved P3 {solves} times on two slots");

    // Without --trace the JSON has no trace; the text lists one line per solve with it.
    let plain: serde_json::Value = serde_json::from_str(&run(&["--json"])).unwrap();
    assert!(plain["slots"][0].get("trace").is_none(), "{plain}");
    let lines = run(&["--trace"]);
    assert_eq!(lines.lines().filter(|l| l.trim_start().starts_with("P3 ")).count(), solves);
}
