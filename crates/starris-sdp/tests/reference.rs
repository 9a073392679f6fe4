//! P3-shaped fixtures against CVXPY with Clarabel and SCS (reference values committed; see
//! `tests/fixtures/README.md` to regenerate them).

use std::path::PathBuf;

use starris_sdp::{Settings, Status, json};

#[test]
fn p3_fixtures_match_clarabel_and_scs() {
    let folder = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures");
    let reference: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(folder.join("p3_reference.json")).unwrap())
            .unwrap();
    let problems = reference["problems"].as_object().unwrap();
    assert!(problems.len() >= 20, "only {} reference problems", problems.len());
    let solver = Settings::default().validate().unwrap();
    for (name, solvers) in problems {
        let problem =
            json::read(&std::fs::read_to_string(folder.join("p3").join(name)).unwrap()).unwrap();
        let solution = solver.solve(&problem);
        assert_eq!(solution.status, Status::Optimal, "{name}: {:?}", solution.accuracy);
        for solver_name in ["clarabel", "scs"] {
            let entry = &solvers[solver_name];
            let status = entry["status"].as_str().unwrap();
            assert!(status.starts_with("optimal"), "{name}: reference {solver_name} is {status}");
            let value = entry["objective"].as_f64().unwrap();
            let error = (solution.primal_objective - value).abs() / (1.0 + value.abs());
            assert!(
                error <= 1e-6,
                "{name}: ours {} vs {solver_name} {value}: {error:e}",
                solution.primal_objective
            );
        }
    }
}

#[test]
fn fixtures_round_trip_through_json() {
    let folder = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/p3");
    let path = folder.join("p3_m10_a03.json");
    let text = std::fs::read_to_string(path).unwrap();
    let problem = json::read(&text).unwrap();
    assert_eq!(json::read(&json::write(&problem)).unwrap(), problem);
}
