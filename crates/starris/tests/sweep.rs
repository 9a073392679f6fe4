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
    assert_eq!(id, case_id(s, Scheme::EnergySplitting, &base.with(|d| d.threads = 7)));
    assert_ne!(id, case_id(s, Scheme::EnergySplitting, &base.with(|d| d.max_outer_iterations = 3)));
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
    // A value of the wrong type names its path; one that validation refuses names the case.
    assert_eq!(
        field("schemes = [\"no-surface\"]\n[grid]\n\"surface.elements\" = [\"ten\"]"),
        "grid.surface.elements"
    );
    assert_eq!(
        field("schemes = [\"no-surface\"]\n[grid]\n\"fading.coherance\" = [\"flight\"]"),
        "grid.fading.coherance"
    );
    assert_eq!(
        field("schemes = [\"no-surface\"]\n[grid]\n\"fading.coherence\" = [\"daily\"]"),
        "grid.fading.coherence"
    );
    // Five slots of 25 m cannot cover the 500 m flight: the case is named in words.
    assert_eq!(
        field("schemes = [\"no-surface\"]\n[grid]\n\"uav.slots\" = [5]"),
        "case no-surface, the scenario's seed, uav.slots = 5"
    );
    assert_eq!(field("schemes = [\"es\"]"), "(file)");
    assert_eq!(
        field("schemes = [\"no-surface\"]\nscenario_file = \"/nonexistent.toml\""),
        "scenario_file"
    );
}

/// Every leaf of a scenario as (dotted path, JSON value).
fn leaves(value: &serde_json::Value, path: String, out: &mut Vec<(String, serde_json::Value)>) {
    let join = |key: String| if path.is_empty() { key } else { format!("{path}.{key}") };
    match value {
        serde_json::Value::Object(map) => {
            for (k, v) in map {
                leaves(v, join(k.clone()), out);
            }
        }
        serde_json::Value::Array(items) => {
            for (i, v) in items.iter().enumerate() {
                leaves(v, join(i.to_string()), out);
            }
        }
        _ => out.push((path, value.clone())),
    }
}

/// A grid over any single scenario field, `seed` included, gives cases computed from the value
/// they are labelled with (a grid over `seed` was once overwritten by the seeds loop).
#[test]
fn every_grid_path_reaches_the_scenario_it_labels() {
    // Every field is serialised when it is away from its default (the options are skipped at
    // theirs, and a grid must still reach them).
    let mut every_field = starris::Scenario::paper();
    every_field.propagation.direct_link_loss_db = 5.0;
    every_field.propagation.direct_link = false;
    every_field.fading.coherence = starris_channel::Coherence::Flight;
    let base = serde_json::to_value(every_field).unwrap();
    let mut paths = Vec::new();
    leaves(&base, String::new(), &mut paths);
    assert!(paths.len() > 28, "{paths:?}");
    for option in ["propagation.direct_link_loss_db", "propagation.direct_link", "fading.coherence"]
    {
        assert!(paths.iter().any(|(p, _)| p == option), "{option}");
    }
    let mut tried = 0;
    for (path, value) in paths {
        // Another valid value for the field (sides must agree with positions, so they stay).
        let other = match (path.as_str(), &value) {
            ("seed", _) => serde_json::json!(7),
            ("uav.slots", _) => serde_json::json!(25),
            ("surface.elements", _) => serde_json::json!(42),
            ("propagation.direct_link", _) => serde_json::json!(false),
            ("propagation.direct_link_loss_db", _) => serde_json::json!(10),
            ("fading.coherence", _) => serde_json::json!("flight"),
            (_, serde_json::Value::Bool(b)) => serde_json::json!(!b),
            (p, serde_json::Value::String(_)) if p.ends_with(".name") => serde_json::json!("X"),
            (_, serde_json::Value::String(_)) => continue,
            (_, v) => serde_json::json!(v.as_f64().unwrap() * 1.01 + 0.01),
        };
        let toml_value = toml::Value::try_from(&other).unwrap();
        let sweep = format!("schemes = [\"no-surface\"]\n\n[grid]\n\"{path}\" = [{toml_value}]\n");
        let spec = SweepSpec::from_toml(&sweep, Path::new(".")).unwrap();
        let cases = spec.cases().unwrap_or_else(|e| panic!("{path} = {other}: {e}"));
        assert_eq!(cases.len(), 1, "{path}");
        let case = &cases[0];
        let computed = serde_json::to_value(case.scenario.scenario()).unwrap();
        let mut at = &computed;
        for key in path.split('.') {
            at = match at {
                serde_json::Value::Array(items) => &items[key.parse::<usize>().unwrap()],
                _ => &at[key],
            };
        }
        assert_eq!(at.as_f64().or(at.as_u64().map(|v| v as f64)), other.as_f64(), "{path}");
        if !other.is_number() {
            assert_eq!(at, &other, "{path}");
        }
        assert_eq!(case.seed, case.scenario.seed(), "{path}: the seed label");
        assert_eq!(case.overrides.get(&path), Some(&other), "{path}: the label");
        tried += 1;
    }
    assert!(tried > 25);

    // A grid over `seed` gives one case per seed, each drawn from its own seed.
    let sweep = "schemes = [\"no-surface\"]\n\n[grid]\n\"seed\" = [5, 6, 7]\n";
    let cases = SweepSpec::from_toml(sweep, Path::new(".")).unwrap().cases().unwrap();
    let seeds: Vec<u64> = cases.iter().map(|c| c.scenario.seed()).collect();
    assert_eq!(seeds, [5, 6, 7]);
    assert_eq!(cases.iter().map(|c| c.seed).collect::<Vec<_>>(), [5, 6, 7]);
    let ids: std::collections::BTreeSet<_> = cases.iter().map(|c| c.id.clone()).collect();
    assert_eq!(ids.len(), 3);
    // Both ways at once is ambiguous and refused, naming the grid path.
    let both = "schemes = [\"no-surface\"]\nseeds = [1, 2]\n\n[grid]\n\"seed\" = [5]\n";
    match SweepSpec::from_toml(both, Path::new(".")).unwrap().cases() {
        Err(e) => assert!(e.to_string().contains("grid.seed"), "{e}"),
        Ok(cases) => panic!("accepted both seeds and a seed grid: {} cases", cases.len()),
    }
}
