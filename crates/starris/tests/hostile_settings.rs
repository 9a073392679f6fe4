//! Hostile settings files: any field of every block set to an extreme, non-finite or mistyped
//! value never panics; `validate` refuses what a run could not use, naming the field.

use proptest::prelude::*;
use starris::JointSettings;

const VALUES: [&str; 14] = [
    "0",
    "-1",
    "1e308",
    "-1e308",
    "nan",
    "inf",
    "1e-320",
    "0.5",
    "2.0",
    "1000000",
    "\"x\"",
    "true",
    "[]",
    "18446744073709551616",
];

/// Every `table.field` (or top-level `field`) of the default settings.
fn fields() -> Vec<(Option<String>, String)> {
    let text = toml::to_string(&JointSettings::default()).unwrap();
    let table: toml::Table = text.parse().unwrap();
    let mut out = Vec::new();
    for (key, value) in &table {
        match value {
            toml::Value::Table(inner) => {
                out.extend(inner.keys().map(|k| (Some(key.clone()), k.clone())));
            }
            _ => out.push((None, key.clone())),
        }
    }
    out
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1500, failure_persistence: None, rng_seed: proptest::test_runner::RngSeed::Fixed(1), ..ProptestConfig::default() })]

    #[test]
    fn edited_settings_are_refused_by_name_or_valid(pick in any::<prop::sample::Index>(), value in prop::sample::select(VALUES.to_vec())) {
        let fields = fields();
        prop_assert!(fields.len() > 15);
        let (table, field) = &fields[pick.index(fields.len())];
        let text = match table {
            Some(t) => format!("[{t}]\n{field} = {value}\n"),
            None => format!("{field} = {value}\n"),
        };
        match toml::from_str::<JointSettings>(&text) {
            Err(error) => prop_assert!(error.to_string().contains("line"), "{error}"),
            Ok(settings) => match settings.validate() {
                Err(error) => prop_assert!(error.to_string().contains(field.as_str()), "{text}: {error}"),
                Ok(_) => {
                    // Accepted: every number a run uses is finite.
                    let json = serde_json::to_value(settings).unwrap();
                    let finite = |v: &serde_json::Value| v.as_f64().is_none_or(f64::is_finite);
                    prop_assert!(json.as_object().unwrap().values().all(|v| match v {
                        serde_json::Value::Object(inner) => inner.values().all(finite),
                        other => finite(other),
                    }), "{text}");
                }
            },
        }
    }
}
