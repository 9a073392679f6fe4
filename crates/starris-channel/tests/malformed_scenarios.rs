//! Malformed scenarios: each gives a typed error naming the field and the reason, never a panic.

use starris_channel::{
    ChannelError, ChannelModel, PAPER_SCENARIO_TOML, Reason, Scenario, Side, SurfaceKind,
};

/// Applies `edit` to the paper scenario and validates it.
fn edited(edit: impl FnOnce(&mut Scenario)) -> ChannelError {
    let mut s = Scenario::paper();
    edit(&mut s);
    s.validate().expect_err("the edited scenario must be refused")
}

/// Replaces one line of the paper file and parses and validates the text.
fn text_with(find: &str, replace: &str) -> ChannelError {
    assert!(PAPER_SCENARIO_TOML.contains(find), "the paper file has no `{find}`");
    let text = PAPER_SCENARIO_TOML.replacen(find, replace, 1);
    Scenario::from_toml(&text)
        .and_then(Scenario::validate)
        .expect_err("the edited text must be refused")
}

fn assert_invalid(error: ChannelError, field: &str, check: impl Fn(&Reason) -> bool) {
    match &error {
        ChannelError::Invalid { field: got, reason } => {
            assert_eq!(got, field, "wrong field in `{error}`");
            assert!(check(reason), "unexpected reason in `{error}`");
            assert!(error.to_string().contains(field), "message `{error}` does not name the field");
        }
        other => panic!("expected an invalid-field error for {field}, got `{other}`"),
    }
}

fn assert_parse_error_mentions(error: ChannelError, words: &[&str]) {
    match &error {
        ChannelError::Parse { message } => {
            for word in words {
                assert!(
                    message.contains(word),
                    "parse error `{message}` does not mention `{word}`"
                );
            }
        }
        other => panic!("expected a parse error, got `{other}`"),
    }
}

#[test]
fn zero_slots() {
    assert_invalid(edited(|s| s.uav.slots = 0), "uav.slots", |r| matches!(r, Reason::Zero));
}

#[test]
fn negative_slots_do_not_parse() {
    assert_parse_error_mentions(text_with("slots = 30", "slots = -3"), &["slots"]);
}

#[test]
fn too_many_slots() {
    assert_invalid(edited(|s| s.uav.slots = 10_000_000), "uav.slots", |r| {
        matches!(r, Reason::TooLarge { .. })
    });
}

#[test]
fn zero_elements() {
    assert_invalid(edited(|s| s.surface.elements = 0), "surface.elements", |r| {
        matches!(r, Reason::Zero)
    });
}

#[test]
fn odd_elements_are_refused_for_the_conventional_pair_only() {
    let mut scenario = Scenario::paper();
    scenario.surface.elements = 41;
    let valid = scenario.validate().expect("an odd M is a valid scenario");
    for kind in [SurfaceKind::EnergySplitting, SurfaceKind::ModeSelection, SurfaceKind::NoSurface] {
        assert!(ChannelModel::for_scenario(&valid, kind).is_ok(), "{kind:?}");
    }
    let error = ChannelModel::for_scenario(&valid, SurfaceKind::ConventionalPair).unwrap_err();
    assert!(
        matches!(&error, ChannelError::Invalid { field, reason: Reason::Odd { value: 41 } } if field == "surface.elements"),
        "{error}"
    );
    assert!(error.to_string().contains("conventional-RIS pair needs an even M"), "{error}");
}

#[test]
fn no_users() {
    assert_invalid(edited(|s| s.users.clear()), "users", |r| matches!(r, Reason::Zero));
}

#[test]
fn user_on_the_wrong_side() {
    assert_invalid(edited(|s| s.users[3].side = Side::Reflection), "users[3].side", |r| {
        matches!(r, Reason::WrongSide { label: Side::Reflection, actual: Side::Transmission, .. })
    });
}

#[test]
fn user_in_the_surface_plane() {
    assert_invalid(edited(|s| s.users[1].position_m[0] = 0.0), "users[1].position_m", |r| {
        matches!(r, Reason::OnSurfacePlane)
    });
}

#[test]
fn max_step_too_small_to_reach_the_end() {
    assert_invalid(
        edited(|s| s.uav.max_step_m = 10.0),
        "uav.max_step_m",
        |r| matches!(r, Reason::EndUnreachable { needed_m, .. } if (needed_m - 500.0 / 30.0).abs() < 1e-12),
    );
}

#[test]
fn nan_altitude() {
    assert_invalid(
        text_with("altitude_m = 30.0", "altitude_m = nan"),
        "uav.altitude_m",
        |r| matches!(r, Reason::NotFinite { value } if value.is_nan()),
    );
}

#[test]
fn infinite_user_coordinate() {
    assert_invalid(
        edited(|s| s.users[4].position_m[1] = f64::INFINITY),
        "users[4].position_m.1",
        |r| matches!(r, Reason::NotFinite { .. }),
    );
}

#[test]
fn zero_power_as_minus_infinity_dbm() {
    assert_invalid(
        text_with("max_power_dbm = 30.0", "max_power_dbm = -inf"),
        "uav.max_power_dbm",
        |r| matches!(r, Reason::NotFinite { value } if *value == f64::NEG_INFINITY),
    );
}

#[test]
fn zero_noise_as_minus_infinity_dbm() {
    assert_invalid(
        text_with("noise_dbm = -80.0", "noise_dbm = -inf"),
        "propagation.noise_dbm",
        |r| matches!(r, Reason::NotFinite { .. }),
    );
}

#[test]
fn unknown_field() {
    assert_parse_error_mentions(
        text_with("altitude_m = 30.0", "altitude_m = 30.0\naltitude_ft = 98.0"),
        &["altitude_ft"],
    );
}

#[test]
fn missing_field() {
    assert_parse_error_mentions(text_with("max_step_m = 25.0\n", ""), &["max_step_m"]);
}

#[test]
fn misspelt_side_label() {
    assert_parse_error_mentions(
        text_with("side = \"reflection\"", "side = \"reflect\""),
        &["reflect"],
    );
}

#[test]
fn negative_surface_height() {
    assert_invalid(
        edited(|s| s.surface.height_m = -1.0),
        "surface.height_m",
        |r| matches!(r, Reason::Negative { value } if *value == -1.0),
    );
}

#[test]
fn uav_below_the_surface() {
    assert_invalid(edited(|s| s.surface.height_m = 35.0), "uav.altitude_m", |r| {
        matches!(r, Reason::NotAbove { .. })
    });
}

#[test]
fn two_users_at_the_same_position() {
    assert_invalid(
        edited(|s| s.users[4].position_m = s.users[2].position_m),
        "users[4].position_m",
        |r| matches!(r, Reason::SamePosition { other: 2 }),
    );
}

#[test]
fn two_users_with_the_same_name() {
    assert_invalid(edited(|s| s.users[1].name = "R1".into()), "users[1].name", |r| {
        matches!(r, Reason::SameName { other: 0 })
    });
}

#[test]
fn empty_user_name() {
    assert_invalid(edited(|s| s.users[0].name = "  ".into()), "users[0].name", |r| {
        matches!(r, Reason::Empty)
    });
}

#[test]
fn zero_altitude() {
    assert_invalid(edited(|s| s.uav.altitude_m = 0.0), "uav.altitude_m", |r| {
        matches!(r, Reason::NotPositive { .. })
    });
}

#[test]
fn negative_path_loss_exponent() {
    assert_invalid(
        edited(|s| s.propagation.exponent_surface_user = -2.8),
        "propagation.exponent_surface_user",
        |r| matches!(r, Reason::OutsideRange { value, min, .. } if *value == -2.8 && *min == 1.0),
    );
}

#[test]
fn zero_element_spacing() {
    assert_invalid(
        edited(|s| s.surface.spacing_wavelengths = 0.0),
        "surface.spacing_wavelengths",
        |r| matches!(r, Reason::NotPositive { .. }),
    );
}

#[test]
fn start_behind_the_surface() {
    assert_invalid(edited(|s| s.uav.start_m = [-10.0, -250.0]), "uav.start_m", |r| {
        matches!(r, Reason::NotOnReflectionSide { .. })
    });
}

#[test]
fn not_toml_at_all() {
    assert!(matches!(Scenario::from_toml("seed = [[["), Err(ChannelError::Parse { .. })));
    assert!(matches!(Scenario::from_json("{\"seed\": 1"), Err(ChannelError::Parse { .. })));
}

#[test]
fn wrong_type() {
    assert_parse_error_mentions(text_with("elements = 40", "elements = \"forty\""), &["elements"]);
}

/// Every number is bounded to a physically meaningful range (MODEL.md §1): magnitudes that once
/// passed validation and failed deep inside an optimisation block are refused here, naming the
/// field.
#[test]
fn every_number_outside_its_range_is_refused() {
    type Edit = fn(&mut Scenario, f64);
    let fields: [(&str, Edit); 16] = [
        ("uav.altitude_m", |s, v| s.uav.altitude_m = v),
        ("uav.start_m.0", |s, v| s.uav.start_m[0] = v),
        ("uav.start_m.1", |s, v| s.uav.start_m[1] = v),
        ("uav.end_m.0", |s, v| s.uav.end_m[0] = v),
        ("uav.end_m.1", |s, v| s.uav.end_m[1] = v),
        ("uav.max_step_m", |s, v| s.uav.max_step_m = v),
        ("uav.max_power_dbm", |s, v| s.uav.max_power_dbm = v),
        ("surface.position_m.1", |s, v| s.surface.position_m[1] = v),
        ("surface.spacing_wavelengths", |s, v| s.surface.spacing_wavelengths = v),
        ("propagation.reference_gain_db", |s, v| s.propagation.reference_gain_db = v),
        ("propagation.noise_dbm", |s, v| s.propagation.noise_dbm = v),
        ("propagation.exponent_uav_user", |s, v| s.propagation.exponent_uav_user = v),
        ("propagation.exponent_uav_surface", |s, v| s.propagation.exponent_uav_surface = v),
        ("propagation.exponent_surface_user", |s, v| s.propagation.exponent_surface_user = v),
        ("users[0].position_m.0", |s, v| s.users[0].position_m[0] = v),
        ("users[3].position_m.1", |s, v| s.users[3].position_m[1] = v),
    ];
    for (field, edit) in fields {
        for value in [1e6, 1e30, 1e308] {
            let error = edited(|s| edit(s, value));
            let ChannelError::Invalid { field: got, .. } = &error else {
                panic!("{field} = {value}: {error}");
            };
            // A huge altitude or step may first break another rule that names it; what counts
            // is that the scenario is refused naming the field.
            assert_eq!(got, field, "{field} = {value}: {error}");
        }
    }
    assert_invalid(
        edited(|s| s.uav.max_power_dbm = 61.0),
        "uav.max_power_dbm",
        |r| matches!(r, Reason::OutsideRange { min, max, .. } if *min == -30.0 && *max == 60.0),
    );
    assert_invalid(
        edited(|s| s.propagation.exponent_uav_user = 0.5),
        "propagation.exponent_uav_user",
        |r| matches!(r, Reason::OutsideRange { value, .. } if *value == 0.5),
    );
    // The ends of each range are accepted (the cascade-dominated scenario uses o₁ = 10).
    let mut s = Scenario::paper();
    s.propagation.exponent_uav_user = 10.0;
    s.uav.max_power_dbm = 60.0;
    s.propagation.noise_dbm = -200.0;
    assert!(s.validate().is_ok());
}

/// A point with three coordinates is refused, not truncated to two.
#[test]
fn points_of_the_wrong_length_are_refused() {
    for (find, replace) in [
        ("start_m = [10.0, -250.0]", "start_m = [10.0, -40.0, 30.0]"),
        ("end_m = [10.0, 250.0]", "end_m = [10.0]"),
        ("position_m = [0.0, 0.0]", "position_m = [0.0, 0.0, 20.0]"),
        ("position_m = [30.0, -20.0]", "position_m = []"),
    ] {
        let error = text_with(find, replace);
        assert_parse_error_mentions(error, &["invalid length", "a point [x, y]"]);
    }
    let json = serde_json::to_string(&Scenario::paper()).unwrap();
    let json = json.replacen("\"start_m\":[10.0,-250.0]", "\"start_m\":[10.0,-250.0,1.0]", 1);
    assert!(json.contains("-250.0,1.0"));
    assert_parse_error_mentions(Scenario::from_json(&json).unwrap_err(), &["invalid length"]);
}
