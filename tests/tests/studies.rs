//! The committed study files parse and hold what MODEL.md §7 declares, and a study file's
//! errors name the field and the reason.

use std::path::Path;

use starris_study::{Direction, Study, StudyError};

fn claims_text() -> String {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("tests/ sits in the root");
    std::fs::read_to_string(root.join("studies").join("claims.toml")).unwrap()
}

#[test]
fn the_claims_study_is_the_declared_one() {
    let study = Study::from_toml(&claims_text()).unwrap();
    assert_eq!((study.confidence, study.replications), (0.95, 20));
    assert_eq!(study.grid.objectives.len() * study.grid.direct_links.len(), 9);
    assert_eq!(study.grid.layouts, ["letter", "reflection-nearer", "random"]);
    assert_eq!(
        (study.grid.elements.as_slice(), study.grid.claim_elements),
        (&[10, 20, 40][..], 40)
    );
    let rules: Vec<(&str, f64, Direction)> =
        study.rules().iter().map(|(name, _, r)| (*name, r.threshold, r.direction)).collect();
    assert_eq!(
        rules,
        [
            ("es_over_ms", 1.0, Direction::Above),
            ("ms_over_pair", 1.0, Direction::Above),
            ("grows_with_m", 1.0, Direction::Above),
            ("closer_than_pair", 1.0, Direction::Above),
            ("stays_on_reflection_side", 1.0, Direction::Below),
            ("beta_pattern", 0.1, Direction::Above),
        ]
    );
    assert_eq!(study.claims.beta_pattern.end_slots, 5);
    // The reflection-nearer family is what its name says: every reflection user nearer the
    // surface (at the origin) than every transmission user, wherever they are drawn.
    let nearer = study.layout("reflection-nearer").unwrap();
    let farthest = |x: [f64; 2], y: [f64; 2]| {
        let (ax, ay) = (x[0].abs().max(x[1].abs()), y[0].abs().max(y[1].abs()));
        ax.hypot(ay)
    };
    let nearest = |x: [f64; 2], y: [f64; 2]| {
        let ax = if x[0] <= 0.0 && 0.0 <= x[1] { 0.0 } else { x[0].abs().min(x[1].abs()) };
        let ay = if y[0] <= 0.0 && 0.0 <= y[1] { 0.0 } else { y[0].abs().min(y[1].abs()) };
        ax.hypot(ay)
    };
    let (reflection, transmission): (Vec<_>, Vec<_>) =
        nearer.users.iter().partition(|u| u.name.starts_with('R'));
    let far_r = reflection.iter().map(|u| farthest(u.x_m, u.y_m)).fold(0.0, f64::max);
    let near_t = transmission.iter().map(|u| nearest(u.x_m, u.y_m)).fold(f64::MAX, f64::min);
    assert!(far_r < near_t, "reflection users up to {far_r} m, transmission from {near_t} m");
}

/// The error of the claims study with `from` replaced by `to` (once).
fn error_with(from: &str, to: &str) -> StudyError {
    let text = claims_text();
    assert!(text.contains(from), "the study file has no {from:?}");
    Study::from_toml(&text.replacen(from, to, 1)).unwrap_err()
}

fn invalid_field(error: StudyError) -> String {
    match error {
        StudyError::Invalid { field, .. } => field,
        other => panic!("not an Invalid error: {other}"),
    }
}

#[test]
fn bad_study_files_name_the_field() {
    assert_eq!(invalid_field(error_with("replications = 20", "replications = 1")), "replications");
    assert_eq!(invalid_field(error_with("confidence = 0.95", "confidence = 95")), "confidence");
    assert_eq!(
        invalid_field(error_with("claim_elements = 40", "claim_elements = 30")),
        "grid.claim_elements"
    );
    assert_eq!(
        invalid_field(error_with("x_m = [25.0, 35.0]", "x_m = [-25.0, 35.0]")),
        "layouts[0].users[0]"
    );
    assert_eq!(
        invalid_field(error_with("pilot_replications = [101, 102]", "pilot_replications = [1]")),
        "budget.pilot_replications"
    );
    assert_eq!(
        invalid_field(error_with(
            "layouts = [\"letter\"]\nschemes",
            "layouts = [\"nowhere\"]\nschemes"
        )),
        "cross_check.layouts"
    );
    assert_eq!(
        invalid_field(error_with(
            "direct_links = [0.0, 20.0, \"none\"]",
            "direct_links = [0.0, 0.0]"
        )),
        "grid.direct_links[1]"
    );
    assert_eq!(
        invalid_field(error_with(
            "es_over_ms = { threshold = 1.0 }",
            "es_over_ms = { threshold = -1.0 }"
        )),
        "claims.es_over_ms.threshold"
    );
    assert_eq!(
        invalid_field(error_with("elements = [10, 40]", "elements = [10, 30]")),
        "quick.elements"
    );
    match error_with("beamformer = \"gradient\"", "beamformer = \"gradient\"\nseeds = 3") {
        StudyError::Parse { reason, .. } => assert!(reason.contains("seeds"), "{reason}"),
        other => panic!("{other}"),
    }
    match error_with(
        "\"proportional-fairness\", \"max-min\"]",
        "\"proportional-fairness\", \"maxmin\"]",
    ) {
        StudyError::Parse { path, .. } => assert_eq!(path, "grid.objectives[2]"),
        other => panic!("{other}"),
    }
}
