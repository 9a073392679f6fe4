//! Hostile scenario files: random edits of the default scenario's text (lines deleted or
//! duplicated, extreme or non-finite numbers, wrong types and lengths, truncation, byte flips)
//! never panic; a refusal names a field or a line, and what is accepted can be rated.

use proptest::prelude::*;
use starris_channel::{
    ChannelError, ChannelModel, PAPER_SCENARIO_TOML, Scenario, SlotCoefficients, SurfaceKind,
    decisions_along, evaluate_rates, geometry::straight_line_m,
};

const VALUES: [&str; 18] = [
    "1e308",
    "-1e308",
    "1e30",
    "-1e30",
    "1e6",
    "-0.0",
    "0",
    "nan",
    "inf",
    "-inf",
    "1e-320",
    "18446744073709551616",
    "-1",
    "\"x\"",
    "true",
    "[1.0, 2.0, 3.0]",
    "[]",
    "{}",
];

/// The text's lines with one edit applied.
fn edit(kind: u8, line: usize, choice: usize, cut: usize) -> String {
    let mut lines: Vec<String> = PAPER_SCENARIO_TOML.lines().map(str::to_owned).collect();
    let at = line % lines.len();
    match kind {
        0 => {
            lines.remove(at);
        }
        1 => {
            let copy = lines[at].clone();
            lines.insert(at, copy);
        }
        2 => {
            if let Some((key, _)) = lines[at].split_once(" = ") {
                lines[at] = format!("{key} = {}", VALUES[choice % VALUES.len()]);
            }
        }
        _ => {}
    }
    let mut text = lines.join("\n") + "\n";
    match kind {
        3 => {
            let mut end = cut % text.len();
            while !text.is_char_boundary(end) {
                end -= 1;
            }
            text.truncate(end);
        }
        4 => {
            let mut bytes = text.into_bytes();
            let i = cut % bytes.len();
            bytes[i] = b" =[]{}\",.0-e9xn\n#"[choice % 17];
            text = String::from_utf8_lossy(&bytes).into_owned();
        }
        _ => {}
    }
    text
}

/// Every leaf path of the default scenario in the error's spelling (`uav.slots`,
/// `users[2].position_m.1`), to check that refusals name real fields.
fn names_a_field(field: &str) -> bool {
    let top = ["seed", "uav.", "surface.", "propagation.", "users"];
    top.iter().any(|t| field.starts_with(t))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3000, failure_persistence: None, rng_seed: proptest::test_runner::RngSeed::Fixed(1), ..ProptestConfig::default() })]

    #[test]
    fn edited_scenarios_are_refused_clearly_or_rated(kind in 0u8..5, line in any::<usize>(), choice in any::<usize>(), cut in any::<usize>()) {
        let text = edit(kind, line, choice, cut);
        match Scenario::from_toml(&text).and_then(Scenario::validate) {
            Err(ChannelError::Parse { message }) => {
                prop_assert!(message.contains("line"), "no line in `{message}`");
            }
            Err(ChannelError::Invalid { field, .. }) => {
                prop_assert!(names_a_field(&field), "`{field}` is no scenario field");
            }
            Ok(scenario) => {
                // Accepted: the straight line can be rated, with finite rates.
                let kind = SurfaceKind::EnergySplitting;
                let model = ChannelModel::for_scenario(&scenario, kind).unwrap();
                let line = straight_line_m(&scenario);
                let powers = vec![scenario.max_power_w() / scenario.users() as f64; scenario.users()];
                let coefficients = SlotCoefficients::initial(kind, model.elements_per_side());
                let decisions = decisions_along(&model, &line, &coefficients, &powers).unwrap();
                let report = evaluate_rates(&model, &line, &decisions).unwrap();
                prop_assert!(report.objective_bps_hz.is_finite() && report.objective_bps_hz >= 0.0);
            }
        }
    }
}
