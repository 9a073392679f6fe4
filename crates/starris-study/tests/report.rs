//! The report decides every claim from synthetic runs whose truth is known: the best start is
//! reported, each claim's paired quantity per replication is the one MODEL.md §7 defines, and
//! each verdict is the one its interval gives.

use starris::{BeamformingMethod, ObjectiveKind, Scheme, Start};
use starris_study::{
    CaseQuantities, DirectLink, Part, Study, StudyCase, StudyReport, Verdict, beta_contrast,
    quantities_from_csv,
};

const STUDY: &str = r#"
format = "starris-study/1"
title = "synthetic"
confidence = 0.95
replications = 6
beamformer = "gradient"
starts = ["straight-line", "dp-grid"]

[grid]
objectives = ["sum-rate"]
direct_links = [20.0]
layouts = ["letter"]
schemes = ["energy-splitting", "mode-selection", "conventional-ris", "no-surface"]
elements = [10, 40]
claim_elements = 40
side_constraint_off = ["energy-splitting"]

[[layouts]]
name = "letter"
description = "one user a side"
users = [
  { name = "R1", side = "reflection", x_m = [25.0, 35.0], y_m = [-25.0, -15.0] },
  { name = "T1", side = "transmission", x_m = [-25.0, -15.0], y_m = [-40.0, -30.0] },
]

[claims]
es_over_ms = { threshold = 1.0 }
ms_over_pair = { threshold = 1.0 }
grows_with_m = { threshold = 1.0 }
closer_than_pair = { threshold = 1.0 }
stays_on_reflection_side = { threshold = 1.0 }
beta_pattern = { threshold = 0.1, end_slots = 5 }

[cross_check]
beamformer = "srocr"
replications = [1]
objectives = ["sum-rate"]
direct_links = [20.0]
layouts = ["letter"]
schemes = ["energy-splitting"]
starts = ["straight-line"]

[quick]
replications = 2
objectives = ["sum-rate"]
direct_links = [20.0]
layouts = ["letter"]
elements = [40]
starts = ["straight-line"]
cross_check_replications = [1]
cross_check_objectives = ["sum-rate"]

[budget]
full_minutes = 1.0
quick_minutes = 1.0
pilot_replications = [101]
min_replications = 2
"#;

/// A deterministic wobble in [−1, 1] per replication and salt.
fn wobble(r: u64, salt: u64) -> f64 {
    (((r * 7919 + salt * 104_729) % 1000) as f64 / 500.0) - 1.0
}

fn run(r: u64, scheme: Scheme, elements: u32, side: bool, start: Start) -> CaseQuantities {
    // E: the pair 10, MS 0.05 % above it (no material difference), ES 5 % above MS; 1.5 % more
    // from M = 10 to 40 with a spread of 1.5 % (undecided against 1 %). The straight line ends
    // 2 % below the programme for ES.
    let base = 10.0 * if elements == 40 { 1.015 + 0.015 * wobble(r, 1) } else { 1.0 };
    let e = match scheme {
        Scheme::ConventionalRis => base,
        Scheme::ModeSelection => base * (1.0005 + 0.0002 * wobble(r, 2)),
        Scheme::EnergySplitting => base * 1.0005 * (1.05 + 0.005 * wobble(r, 3)),
        _ => 5.0,
    };
    let e = if start == Start::StraightLine && scheme == Scheme::EnergySplitting {
        e * 0.98
    } else {
        e
    };
    let approach = match scheme {
        Scheme::ConventionalRis => 30.0 + wobble(r, 4),
        _ => 10.0 + wobble(r, 5),
    };
    let slots = 30;
    // β^r − β^t: +0.6 at the ends (slots 1–5 and 26–30), −0.4 in the middle third.
    let (br, bt): (Vec<f64>, Vec<f64>) = (0..slots)
        .map(|n| {
            if !(5..25).contains(&n) {
                (0.8, 0.2)
            } else if (10..20).contains(&n) {
                (0.3, 0.7)
            } else {
                (0.5, 0.5)
            }
        })
        .unzip();
    let case = StudyCase {
        part: Part::Grid,
        objective: ObjectiveKind::SumRate,
        direct_link: DirectLink::LossDb(20.0),
        layout: "letter".into(),
        replication: r,
        scheme,
        elements,
        side_constraint: side,
        start,
        beamformer: BeamformingMethod::Gradient,
    };
    CaseQuantities {
        case,
        rate_equivalent_bps_hz: e,
        closest_approach_m: approach,
        excursion_m: if side { 0.0 } else { 3.0 + wobble(r, 6) },
        mean_beta_reflection: br,
        mean_beta_transmission: bt,
    }
}

fn report() -> (Study, StudyReport) {
    let study = Study::from_toml(STUDY).unwrap();
    let mut cases = Vec::new();
    for r in 1..=6 {
        for start in [Start::StraightLine, Start::DpGrid] {
            for scheme in [Scheme::EnergySplitting, Scheme::ModeSelection, Scheme::ConventionalRis]
            {
                for m in [10, 40] {
                    cases.push(run(r, scheme, m, true, start));
                }
            }
            cases.push(run(r, Scheme::NoSurface, 40, true, start));
            cases.push(run(r, Scheme::EnergySplitting, 40, false, start));
        }
    }
    // The cross-check: SROCR 1 % above the gradient run on replication 1.
    let mut cross = run(1, Scheme::EnergySplitting, 40, true, Start::StraightLine);
    cross.case.part = Part::CrossCheck;
    cross.rate_equivalent_bps_hz *= 1.01;
    cases.push(cross);
    let report = study.report(&cases);
    (study, report)
}

fn verdict_of(report: &StudyReport, claim: &str, instance: &str) -> (Verdict, bool, usize) {
    let v = report
        .verdicts
        .iter()
        .find(|v| v.claim == claim && v.instance == instance)
        .unwrap_or_else(|| panic!("no verdict for {claim} {instance}"));
    (v.verdict, v.no_material_difference, v.values.len())
}

#[test]
fn each_claim_gets_the_verdict_its_data_give() {
    let (_, report) = report();
    assert_eq!(verdict_of(&report, "es_over_ms", "M = 40"), (Verdict::Holds, false, 6));
    assert_eq!(verdict_of(&report, "es_over_ms", "M = 10"), (Verdict::Holds, false, 6));
    assert_eq!(verdict_of(&report, "ms_over_pair", "M = 40"), (Verdict::DoesNotHold, true, 6));
    assert_eq!(
        verdict_of(&report, "grows_with_m", "conventional-ris, M 10 → 40").0,
        Verdict::Undecided
    );
    assert_eq!(verdict_of(&report, "closer_than_pair", "energy-splitting").0, Verdict::Holds);
    assert_eq!(verdict_of(&report, "closer_than_pair", "mode-selection").0, Verdict::Holds);
    // 3 ± 1 m into the transmission side with the constraint off: it does not stay.
    assert_eq!(
        verdict_of(&report, "stays_on_reflection_side", "energy-splitting").0,
        Verdict::DoesNotHold
    );
    assert_eq!(verdict_of(&report, "beta_pattern", "energy-splitting").0, Verdict::Holds);
    // M = 10 and 40 twice, one step of M for each of 3 schemes, 2 approaches, (b) and (c).
    assert_eq!(report.verdicts.len(), 2 + 2 + 3 + 2 + 1 + 1);
}

#[test]
fn the_best_start_is_reported_and_the_spread_counted() {
    let (_, report) = report();
    // 6 replications × (3 schemes × 2 M + no-surface + ES without the constraint).
    assert_eq!(report.best.len(), 6 * 8);
    assert!(
        report
            .best
            .iter()
            .filter(|q| q.case.scheme == Scheme::EnergySplitting)
            .all(|q| q.case.start == Start::DpGrid)
    );
    let spread = &report.starts[0];
    assert_eq!(spread.runs, 48);
    // ES's straight line is 2 % lower in its 3 runs per replication.
    assert_eq!(spread.straight_line_below, 18);
    assert!((spread.largest_gap_percent - 2.0).abs() < 1e-9);
    let ratio = report.cross_check[0].ratio;
    assert!((ratio - 1.0 / 1.01).abs() < 1e-12 && report.cross_check.len() == 1);
}

#[test]
fn claim_c_contrasts_the_end_slots_with_the_middle_third() {
    let q = run(1, Scheme::EnergySplitting, 40, true, Start::DpGrid);
    let (ends, middle, d) = beta_contrast(&q, 5).unwrap();
    assert!((ends - 0.6).abs() < 1e-12 && (middle + 0.4).abs() < 1e-12 && (d - 1.0).abs() < 1e-12);
    assert!(beta_contrast(&q, 16).is_none());
    let (_, report) = report();
    let parts = &report.beta_parts[0];
    assert!((parts.ends.unwrap().mean - 0.6).abs() < 1e-12);
    assert!((parts.middle.unwrap().mean + 0.4).abs() < 1e-12);
}

#[test]
fn the_files_hold_every_verdict_and_every_replication() {
    let (study, report) = report();
    let verdicts = report.verdicts_csv();
    assert_eq!(verdicts.lines().count(), 1 + report.verdicts.len());
    assert!(
        verdicts
            .lines()
            .any(|l| l.starts_with("ms_over_pair,\"M = 40\",sum-rate,20,letter,%,above,1,6,")
                && l.ends_with(",does not hold,true"))
    );
    // β of every reported ES run with the constraint, every slot.
    assert_eq!(report.beta_csv().lines().count(), 1 + 6 * 2 * 30);
    assert_eq!(report.quantities_csv().lines().count(), 1 + 48);
    let md = report.markdown(&study);
    assert!(md.contains("**es_over_ms** (above 1 %): holds in 2 of 2 instances"), "{md}");
    assert!(md.contains("**does not hold** (no material difference)"));
}

#[test]
fn every_verdict_is_recomputed_from_the_report_tables() {
    let (study, report) = report();
    let runs = quantities_from_csv(&report.quantities_csv(), &report.beta_csv()).unwrap();
    assert_eq!(runs.len(), report.best.len());
    let again = study.report(&runs);
    assert_eq!(again.verdicts_csv(), report.verdicts_csv());
    assert_eq!(again.beta_parts, report.beta_parts);
    // A table that is not one is refused with its line.
    let broken = report.quantities_csv().replacen("\nsum-rate,", "\nsum-of-rates,", 1);
    let e = quantities_from_csv(&broken, "").unwrap_err();
    assert!(e.to_string().contains("line 2"), "{e}");
}
