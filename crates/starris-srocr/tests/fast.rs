//! The fast beamformers (`aligned`, `gradient`): the closed form on single-user slots, feasible
//! output never below the start on random slots, and their settings.

use proptest::prelude::*;
use starris_channel::Termination;
use starris_channel::{
    Complex64, DecodingOrder, Side, SlotChannel, SlotCoefficients, SurfaceKind, sic_rates_bps_hz,
};
use starris_srocr::{BeamformingMethod, BeamformingSettings, SlotBeamformingInput, SrocrError};

const FAST: [BeamformingMethod; 2] = [BeamformingMethod::Aligned, BeamformingMethod::Gradient];
const KINDS: [SurfaceKind; 3] =
    [SurfaceKind::EnergySplitting, SurfaceKind::ModeSelection, SurfaceKind::ConventionalPair];

fn beamformer(method: BeamformingMethod) -> starris_srocr::Beamformer {
    BeamformingSettings::default().with(|d| d.method = method).validate().unwrap()
}

/// Elements per side of `kind` on a surface of `elements`.
fn per_side(kind: SurfaceKind, elements: usize) -> usize {
    kind.elements_per_side(elements)
}

/// Checks the constraints of `kind` (7d–7f): β^r + β^t = 1 for energy splitting, each element
/// unit modulus on exactly one side for mode selection, unit modulus for the pair.
fn assert_feasible(kind: SurfaceKind, c: &SlotCoefficients) {
    for (r, t) in c.reflection.iter().zip(&c.transmission) {
        match kind {
            SurfaceKind::EnergySplitting => {
                assert!((r.norm_sqr() + t.norm_sqr() - 1.0).abs() <= 1e-12, "{r} {t}");
            }
            SurfaceKind::ModeSelection => {
                let (a, b) = (r.norm(), t.norm());
                let one_side = ((a - 1.0).abs() <= 1e-12 && b == 0.0)
                    || (a == 0.0 && (b - 1.0).abs() <= 1e-12);
                assert!(one_side, "{r} {t}");
            }
            SurfaceKind::ConventionalPair => {
                assert!((r.norm() - 1.0).abs() <= 1e-12 && (t.norm() - 1.0).abs() <= 1e-12);
            }
            SurfaceKind::NoSurface => {}
        }
    }
}

/// One user (on `side`) and nobody else: the optimum puts every element's energy on the user's
/// side with θ_m = arg h − arg c_m, so |g| = |h| + Σ|c_m| and R = log2(1 + p (|h| + Σ|c_m|)²/σ²).
/// `aligned` reaches it to rounding, and so does `gradient` (which starts from it).
#[test]
fn single_user_slots_reach_the_closed_form() {
    for kind in KINDS {
        for side in Side::BOTH {
            for direct in [Complex64::new(0.3, -0.4), Complex64::new(0.0, 0.0)] {
                let m = per_side(kind, 8);
                let cascade: Vec<Complex64> = (0..m)
                    .map(|i| Complex64::from_polar(0.1 + 0.05 * i as f64, 1.3 * i as f64 - 2.0))
                    .collect();
                let channel = SlotChannel {
                    direct: vec![direct],
                    cascade: vec![cascade.clone()],
                    sides: vec![side],
                };
                let start = SlotCoefficients::initial(kind, m);
                let (power, noise) = (2.0, 0.7);
                let modulus = direct.norm() + cascade.iter().map(|c| c.norm()).sum::<f64>();
                let optimum = (1.0 + power * modulus * modulus / noise).log2();
                let order = DecodingOrder::by_gain(&[1.0]);
                for method in FAST {
                    let input = SlotBeamformingInput {
                        channel: &channel,
                        kind,
                        start: &start,
                        powers_w: &[power],
                        order: &order,
                        noise,
                        objective: None,
                    };
                    let out = beamformer(method).optimise_slot(&input).unwrap();
                    assert!(
                        (out.exact_after_bps_hz - optimum).abs() <= 1e-12 * optimum,
                        "{kind:?} {side:?} {method}: {} against {optimum}",
                        out.exact_after_bps_hz
                    );
                    if kind != SurfaceKind::ConventionalPair {
                        let other_side = if side == Side::Reflection {
                            Side::Transmission
                        } else {
                            Side::Reflection
                        };
                        let other = out.coefficients.side(other_side);
                        assert!(
                            other.iter().all(|u| u.norm() <= 1e-9),
                            "{kind:?} {method}: {other:?}"
                        );
                    }
                    assert_feasible(kind, &out.coefficients);
                }
            }
        }
    }
}

fn complex() -> impl Strategy<Value = Complex64> {
    (0.0f64..1.0, -3.2f64..3.2).prop_map(|(r, t)| Complex64::from_polar(r, t))
}

/// A random slot: K users on random sides, a random start of `kind`, random powers.
fn slot(
    kind: SurfaceKind,
) -> impl Strategy<Value = (SlotChannel, SlotCoefficients, Vec<f64>, f64)> {
    (1usize..6, 1usize..7).prop_flat_map(move |(users, half)| {
        let m = per_side(kind, 2 * half);
        (
            prop::collection::vec(
                (complex(), prop::collection::vec(complex(), m), any::<bool>(), 0.1f64..3.0),
                users,
            ),
            prop::collection::vec((0.0f64..1.0, -3.2f64..3.2, -3.2f64..3.2), m),
            prop::sample::select(vec![0.0, 1.0]),
            0.01f64..2.0,
        )
            .prop_map(move |(users, start, direct_scale, noise)| {
                let channel = SlotChannel {
                    direct: users.iter().map(|u| u.0 * direct_scale).collect(),
                    cascade: users.iter().map(|u| u.1.clone()).collect(),
                    sides: users
                        .iter()
                        .map(|u| if u.2 { Side::Reflection } else { Side::Transmission })
                        .collect(),
                };
                let powers = users.iter().map(|u| u.3).collect();
                let coefficients = match kind {
                    SurfaceKind::EnergySplitting => {
                        let beta: Vec<f64> = start.iter().map(|s| s.0).collect();
                        let rest: Vec<f64> = beta.iter().map(|b| 1.0 - b).collect();
                        let (tr, tt): (Vec<f64>, Vec<f64>) =
                            start.iter().map(|s| (s.1, s.2)).unzip();
                        SlotCoefficients::from_polar((&beta, &tr), (&rest, &tt))
                    }
                    SurfaceKind::ModeSelection => {
                        let on: Vec<f64> =
                            start.iter().map(|s| f64::from(u8::from(s.0 < 0.5))).collect();
                        let off: Vec<f64> = on.iter().map(|b| 1.0 - b).collect();
                        let (tr, tt): (Vec<f64>, Vec<f64>) =
                            start.iter().map(|s| (s.1, s.2)).unzip();
                        SlotCoefficients::from_polar((&on, &tr), (&off, &tt))
                    }
                    _ => {
                        let ones = vec![1.0; start.len()];
                        let (tr, tt): (Vec<f64>, Vec<f64>) =
                            start.iter().map(|s| (s.1, s.2)).unzip();
                        SlotCoefficients::from_polar((&ones, &tr), (&ones, &tt))
                    }
                };
                (channel, coefficients, powers, noise)
            })
    })
}

fn check_random_slot(
    kind: SurfaceKind,
    (channel, start, powers, noise): (SlotChannel, SlotCoefficients, Vec<f64>, f64),
) -> Result<(), TestCaseError> {
    let order = DecodingOrder::by_gain(&channel.gains(&start).unwrap());
    let input = SlotBeamformingInput {
        channel: &channel,
        kind,
        start: &start,
        powers_w: &powers,
        order: &order,
        noise,
        objective: None,
    };
    for method in FAST {
        let out = beamformer(method).optimise_slot(&input).unwrap();
        prop_assert!(out.exact_after_bps_hz >= out.exact_before_bps_hz, "{method}: {out:?}");
        assert_feasible(kind, &out.coefficients);
        // The rate reported is the exact one, in a decoding order the gains follow (7h).
        let gains = channel.gains(&out.coefficients).unwrap();
        prop_assert_eq!(out.decision.order.gain_order_violation(&gains), 0.0);
        let rate: f64 =
            sic_rates_bps_hz(&gains, &out.decision.powers_w, &out.decision.order, noise)
                .unwrap()
                .iter()
                .sum();
        prop_assert!((rate - out.exact_after_bps_hz).abs() <= 1e-12 * rate.max(1.0));
        let expected_status = match method {
            BeamformingMethod::Aligned => Termination::ClosedForm,
            _ => Termination::Converged,
        };
        prop_assert_eq!(out.status.termination, expected_status);
        prop_assert_eq!(out.status.beamformer, method);
        prop_assert_eq!(out.iterations, out.ascent.len());
        prop_assert!(out.trace.is_empty());
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, failure_persistence: None, rng_seed: proptest::test_runner::RngSeed::Fixed(1), ..ProptestConfig::default() })]

    /// On random slots (with and without direct links) both fast methods return feasible
    /// coefficients, never below the start, with the exact rate and a feasible order.
    #[test]
    fn energy_splitting_is_feasible_and_never_below_the_start(case in slot(SurfaceKind::EnergySplitting)) {
        check_random_slot(SurfaceKind::EnergySplitting, case)?;
    }

    #[test]
    fn mode_selection_is_feasible_and_never_below_the_start(case in slot(SurfaceKind::ModeSelection)) {
        check_random_slot(SurfaceKind::ModeSelection, case)?;
    }

    #[test]
    fn the_pair_is_feasible_and_never_below_the_start(case in slot(SurfaceKind::ConventionalPair)) {
        check_random_slot(SurfaceKind::ConventionalPair, case)?;
    }
}

#[test]
fn the_method_is_a_setting() {
    let settings: BeamformingSettings = toml::from_str("method = \"gradient\"").unwrap();
    assert_eq!(settings.method, BeamformingMethod::Gradient);
    assert_eq!(BeamformingSettings::default().method, BeamformingMethod::Srocr);
    for method in BeamformingMethod::ALL {
        assert_eq!(method.name().parse::<BeamformingMethod>().unwrap(), method);
    }
    let unknown = "newton".parse::<BeamformingMethod>().unwrap_err();
    assert_eq!(unknown, SrocrError::UnknownMethod { name: "newton".into() });
    assert!(unknown.to_string().contains("expected srocr, aligned or gradient"));
    for (settings, field) in [
        (BeamformingSettings::default().with(|d| d.gradient_tolerance = 0.0), "gradient_tolerance"),
        (
            BeamformingSettings::default().with(|d| d.gradient_max_iterations = 0),
            "gradient_max_iterations",
        ),
    ] {
        assert!(
            matches!(settings.validate(), Err(SrocrError::InvalidSetting { field: f, .. }) if f == field)
        );
    }
}
