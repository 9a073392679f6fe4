//! The `[objective]` section of a scenario: the forms a user writes, round trips, the default
//! not written (so case ids stay), and refusals naming the field.

use starris_channel::{GuaranteeScope, ObjectiveKind, Scenario};

fn with_section(section: &str) -> Result<Scenario, String> {
    let text = format!("{}\n{section}\n", Scenario::small().to_toml());
    Scenario::from_toml(&text).map_err(|e| e.to_string())
}

#[test]
fn the_forms_a_user_writes_are_read() {
    let s = with_section("[objective]\nkind = \"max-min\"").unwrap();
    assert_eq!(s.objective.kind, ObjectiveKind::MaxMin);
    let v = s.validate().unwrap();
    assert!(v.objective().guarantee().is_none() && v.objective().couples_slots());

    let s = with_section(
        "[objective]\nkind = \"weighted-sum-rate\"\nweights = [2.0, 1.0, 0.5]\n\n\
         [objective.guarantee]\nrate_bps_hz = 0.25\nover = \"slot\"",
    )
    .unwrap();
    let v = s.clone().validate().unwrap();
    assert_eq!(v.objective().weights(), &[2.0, 1.0, 0.5]);
    let g = v.objective().guarantee().unwrap();
    assert_eq!((g.rates_bps_hz.clone(), g.scope), (vec![0.25; 3], GuaranteeScope::Slot));
    assert_eq!(Scenario::from_toml(&s.to_toml()).unwrap(), s);
    assert_eq!(Scenario::from_json(&serde_json::to_string(&s).unwrap()).unwrap(), s);

    let s = with_section("[objective.guarantee]\nrate_bps_hz = [1.0, 0.0, 2.0]").unwrap();
    let v = s.validate().unwrap();
    assert_eq!(v.objective().kind(), ObjectiveKind::SumRate);
    let g = v.objective().guarantee().unwrap();
    assert_eq!((g.rates_bps_hz.clone(), g.scope), (vec![1.0, 0.0, 2.0], GuaranteeScope::Flight));
    assert!(!v.objective().is_letters());
}

#[test]
fn the_default_is_the_letters_and_is_not_written() {
    let v = Scenario::paper().validate().unwrap();
    assert!(v.objective().is_letters());
    let json = serde_json::to_string(&Scenario::paper()).unwrap();
    assert!(!json.contains("objective"), "{json}");
    let explicit = with_section("[objective]\nkind = \"sum-rate\"").unwrap();
    assert_eq!(explicit, Scenario::small(), "an explicit sum rate is the default");
}

#[test]
fn bad_sections_are_refused_naming_the_field() {
    let unknown = with_section("[objective]\nkind = \"fairest\"").unwrap_err();
    assert!(unknown.contains("fairest") && unknown.contains("max-min"), "{unknown}");
    let extra = with_section("[objective]\nkind = \"max-min\"\nalpha = 2").unwrap_err();
    assert!(extra.contains("alpha"), "{extra}");
    let short = with_section("[objective]\nkind = \"weighted-sum-rate\"\nweights = [1.0]")
        .unwrap()
        .validate()
        .unwrap_err()
        .to_string();
    assert!(short.contains("objective.weights") && short.contains("expected 3"), "{short}");
    let missing = with_section("[objective]\nkind = \"weighted-sum-rate\"")
        .unwrap()
        .validate()
        .unwrap_err()
        .to_string();
    assert!(missing.contains("objective.weights") && missing.contains("required"), "{missing}");
    let scope =
        with_section("[objective.guarantee]\nrate_bps_hz = 1.0\nover = \"month\"").unwrap_err();
    assert!(scope.contains("month"), "{scope}");
}
