//! The committed study files parse and hold what MODEL.md §7 declares, and a study file's
//! errors name the field and the reason.

use std::path::Path;

use starris::{BeamformingMethod, JointSettings, Scheme, Start, case_id};
use starris_study::{Direction, Part, Study, StudyError};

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

fn claims() -> Study {
    Study::from_toml(&claims_text()).unwrap()
}

#[test]
fn the_study_expands_to_the_declared_runs() {
    let study = claims();
    let full = study.cases(false);
    // Per objective, layout and replication, and each of the two direct links: ES, MS and the
    // pair at M = 10, 20, 40, no-surface once, ES and the pair without the side constraint;
    // without direct links the same but no-surface (it serves no one); each from 3 starts.
    let grid = 3 * 3 * 20 * (2 * (3 * 3 + 1 + 2) + (3 * 3 + 2)) * 3;
    // The cross-check: 5 replications, 3 objectives, 2 direct links, one layout, scheme and
    // start.
    let cross = 5 * 3 * 2;
    assert_eq!(full.len(), grid + cross);
    assert_eq!(full.iter().filter(|c| c.part == Part::CrossCheck).count(), cross);
    assert!(full.iter().all(|c| c.scheme != Scheme::NoSurface || c.elements == 40));
    assert!(full.iter().filter(|c| !c.side_constraint).all(|c| c.elements == 40
        && [Scheme::EnergySplitting, Scheme::ConventionalRis].contains(&c.scheme)));
    let cross_beamformers: Vec<_> =
        full.iter().filter(|c| c.part == Part::CrossCheck).map(|c| c.beamformer).collect();
    assert!(cross_beamformers.iter().all(|b| *b == BeamformingMethod::Srocr));
    let quick = study.cases(true);
    // The cross-check of --quick: replication 1, the sum rate, both direct links, 1 start.
    assert_eq!(quick.len(), 2 * 2 * ((3 * 2 + 1 + 2) + (3 * 2 + 2)) * 2 + 2);
    assert!(quick.iter().all(|c| c.start != Start::Hover && c.replication <= 2));
}

#[test]
fn every_case_is_a_valid_scenario_with_its_layout_drawn_and_its_pairs_shared() {
    let study = claims();
    let mut ids = std::collections::BTreeSet::new();
    let mut layouts = std::collections::BTreeMap::new();
    for case in study.cases(true) {
        let scenario = study.scenario(&case).unwrap();
        let family = study.layout(&case.layout).unwrap();
        for (user, region) in scenario.users.iter().zip(&family.users) {
            let [x, y] = user.position_m;
            assert!((region.x_m[0]..=region.x_m[1]).contains(&x), "{x} outside {:?}", region.x_m);
            assert!((region.y_m[0]..=region.y_m[1]).contains(&y), "{y} outside {:?}", region.y_m);
        }
        assert_eq!(scenario.seed, case.replication);
        let positions: Vec<[f64; 2]> = scenario.users.iter().map(|u| u.position_m).collect();
        // Every case of a replication and family stands on the same layout (the pairs).
        let seen =
            layouts.entry((case.layout.clone(), case.replication)).or_insert(positions.clone());
        assert_eq!(*seen, positions);
        let settings = study.settings(&case, &JointSettings::default());
        let valid = scenario.clone().validate().unwrap();
        assert!(valid.users() == 5);
        assert!(ids.insert(case_id(&scenario, case.scheme, &settings)), "two cases share an id");
    }
    // Replications draw different layouts.
    assert_ne!(layouts[&("letter".to_owned(), 1)], layouts[&("letter".to_owned(), 2)]);
}

#[test]
fn a_layout_draw_is_stream_two_of_the_seed() {
    use rand_chacha::ChaCha20Rng;
    use rand_core::{Rng, SeedableRng};
    let study = claims();
    let random = study.layout("random").unwrap();
    let mut rng = ChaCha20Rng::seed_from_u64(7);
    rng.set_stream(starris_study::LAYOUT_STREAM);
    let (a, b) = (rng.next_u64(), rng.next_u64());
    let unit = 2f64.powi(-53);
    let first = random.draw(7)[0];
    assert_eq!(
        first,
        [5.0 + (a >> 11) as f64 * unit * 55.0, -60.0 + (b >> 11) as f64 * unit * 120.0]
    );
    assert_eq!(starris_study::LAYOUT_STREAM, 2);
    assert_eq!(random.draw(7), random.draw(7));
}
