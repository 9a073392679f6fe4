//! Sweep expansion: case counts and order, ids that name inputs (not threads), grid paths
//! applied, bad grids refused with their path, shards that partition the cases.

use std::path::Path;

use starris::{JointSettings, Scheme, StarrisError, SweepSpec, case_id, shard};

const SWEEP: &str = r#"
schemes = ["energy-splitting", "conventional-ris"]
seeds = [1, 2, 3]

[grid]
"surface.elements" = [10, 20]
"users.0.position_m" = [[30.0, -20.0], [40.0, -10.0]]
"#;

#[test]
fn cases_are_every_scheme_point_and_seed_with_distinct_ids() {
    let spec = SweepSpec::from_toml(SWEEP, Path::new(".")).unwrap();
    let cases = spec.cases().unwrap();
    assert_eq!(cases.len(), 2 * 2 * 2 * 3);
    let mut ids: Vec<_> = cases.iter().map(|c| c.id.clone()).collect();
    ids.sort();
    ids.dedup();
    assert_eq!(ids.len(), cases.len(), "ids collide");
    // Order: scheme, then grid point (last path fastest), then seed.
    assert_eq!(cases[0].scheme, Scheme::EnergySplitting);
    assert_eq!((cases[0].seed, cases[1].seed, cases[3].seed), (1, 2, 1));
    let c = &cases[3];
    assert_eq!(c.scenario.elements(), 10);
    assert_eq!(c.scenario.user_position_m(0), [40.0, -10.0]);
    assert_eq!(c.scenario.seed(), 1);
    assert!(c.id.starts_with("energy-splitting-"));
    let last = cases.last().unwrap();
    assert_eq!(
        (last.scheme, last.scenario.elements(), last.seed),
        (Scheme::ConventionalRis, 20, 3)
    );

    // Ids depend on inputs but not on the thread count.
    let s = cases[0].scenario.scenario();
    let base = JointSettings::default();
    let id = case_id(s, Scheme::EnergySplitting, &base);
    assert_eq!(id, cases[0].id);
    assert_eq!(id, case_id(s, Scheme::EnergySplitting, &JointSettings { threads: 7, ..base }));
    assert_ne!(
        id,
        case_id(s, Scheme::EnergySplitting, &JointSettings { max_outer_iterations: 3, ..base })
    );
    assert_ne!(id, case_id(s, Scheme::ModeSelection, &base));

    // Shards partition the cases.
    let mut seen: Vec<String> =
        (0..5).flat_map(|i| shard(cases.clone(), i, 5).unwrap()).map(|c| c.id).collect();
    seen.sort();
    assert_eq!(seen, ids);
    assert!(shard(cases.clone(), 5, 5).is_err());
    assert!(shard(cases, 0, 0).is_err());
}

#[test]
fn bad_sweeps_name_what_is_wrong() {
    let field =
        |text: &str| match SweepSpec::from_toml(text, Path::new(".")).and_then(|s| s.cases()) {
            Err(StarrisError::InvalidSweep { field, .. }) => field,
            other => panic!("{text}: {other:?}"),
        };
    assert_eq!(field("schemes = []"), "schemes");
    assert_eq!(field("schemes = [\"no-surface\"]\nseeds = []"), "seeds");
    assert_eq!(field("schemes = [\"no-surface\"]\n[grid]\n\"uav.slot\" = [3]"), "grid.uav.slot");
    assert_eq!(field("schemes = [\"no-surface\"]\n[grid]\n\"uav.slots\" = []"), "grid.uav.slots");
    assert_eq!(
        field("schemes = [\"no-surface\"]\n[grid]\n\"users.9.name\" = [\"x\"]"),
        "grid.users.9.name"
    );
    // A value of the wrong type, or one that validation refuses, names the case.
    assert!(
        field("schemes = [\"no-surface\"]\n[grid]\n\"surface.elements\" = [\"ten\"]")
            .starts_with("case ")
    );
    assert!(
        field("schemes = [\"no-surface\"]\n[grid]\n\"surface.elements\" = [7]")
            .starts_with("case ")
    );
    assert_eq!(field("schemes = [\"es\"]"), "(file)");
    assert_eq!(
        field("schemes = [\"no-surface\"]\nscenario_file = \"/nonexistent.toml\""),
        "scenario_file"
    );
}
