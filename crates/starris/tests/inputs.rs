//! Refusals of the `starris` crate: settings out of range, unknown scheme names, bad result files.

use starris::{BeamformingSettings, JointSettings, RunResult, Scheme, StarrisError};

#[test]
fn scheme_names_round_trip_and_unknown_names_list_the_known_ones() {
    for scheme in Scheme::ALL {
        assert_eq!(scheme.name().parse::<Scheme>().unwrap(), scheme);
        let json = serde_json::to_string(&scheme).unwrap();
        assert_eq!(json, format!("\"{}\"", scheme.name()));
    }
    let error = "es".parse::<Scheme>().unwrap_err();
    assert!(matches!(&error, StarrisError::UnknownScheme { name, .. } if name == "es"));
    let message = error.to_string();
    for scheme in Scheme::ALL {
        assert!(message.contains(scheme.name()), "{message}");
    }
}

#[test]
fn settings_out_of_range_name_their_field() {
    let bad = [
        (JointSettings::default().with(|d| d.relative_tolerance = 0.0), "relative_tolerance"),
        (JointSettings::default().with(|d| d.relative_tolerance = f64::NAN), "relative_tolerance"),
        (JointSettings::default().with(|d| d.max_outer_iterations = 0), "max_outer_iterations"),
        (JointSettings::default().with(|d| d.threads = 0), "threads"),
        (JointSettings::default().with(|d| d.threads = 1_000_000), "threads"),
        (JointSettings::default().with(|d| d.beamforming.rank_tolerance = -1.0), "rank_tolerance"),
        (JointSettings::default().with(|d| d.trajectory.max_iterations = 0), "max_iterations"),
        (
            JointSettings::default().with(|d| d.power.solver_tolerance = f64::INFINITY),
            "solver_tolerance",
        ),
    ];
    for (settings, field) in bad {
        let message = settings.validate().unwrap_err().to_string();
        assert!(message.contains(field), "{field}: {message}");
    }
    assert!(JointSettings::default().validate().is_ok());
}

#[test]
fn settings_read_from_json_with_defaults_and_no_unknown_fields() {
    let settings: JointSettings =
        serde_json::from_str(r#"{"threads": 2, "power": {"max_iterations": 7}}"#).unwrap();
    assert_eq!(settings.threads, 2);
    assert_eq!(settings.power.max_iterations, 7);
    assert_eq!(settings.beamforming, BeamformingSettings::default());
    assert!(serde_json::from_str::<JointSettings>(r#"{"thread": 2}"#).is_err());
}

#[test]
fn result_files_that_are_not_results_are_refused() {
    for (text, field) in [
        ("not json", "(file)"),
        ("{}", "format"),
        (r#"{"format": "starris-result/9"}"#, "format"),
        (r#"{"format": "starris-result/1"}"#, "(file)"),
    ] {
        match RunResult::from_json(text) {
            Err(StarrisError::InvalidResult { field: got, .. }) => assert_eq!(got, field, "{text}"),
            other => panic!("{text}: {other:?}"),
        }
    }
}
