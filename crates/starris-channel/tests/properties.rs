//! Property tests of the channel model: steering, lifting, SIC rates, normalisation, fading, TOML.

use proptest::prelude::*;
use starris_channel::geometry::{steering_vector, straight_line_m};
use starris_channel::{
    ChannelModel, Complex64, DecodingOrder, Fading, Normalisation, Scenario, Side,
    SlotCoefficients, SlotDecision, SurfaceKind, ValidScenario, evaluate_rates, sic_rates_bps_hz,
    telescoped_sum_rate_bps_hz,
};

fn paper() -> ValidScenario {
    Scenario::paper().validate().unwrap()
}

fn relative_difference(a: f64, b: f64) -> f64 {
    (a - b).abs() / a.abs().max(b.abs()).max(f64::MIN_POSITIVE)
}

/// Random coefficients of a kind: β and θ drawn from `unit` values in [0, 1).
fn coefficients(kind: SurfaceKind, per_side: usize, unit: &[f64]) -> SlotCoefficients {
    let tau = std::f64::consts::TAU;
    let beta_r: Vec<f64> = (0..per_side)
        .map(|m| match kind {
            SurfaceKind::ConventionalPair => 1.0,
            SurfaceKind::ModeSelection => (unit[m] > 0.5) as u8 as f64,
            _ => unit[m],
        })
        .collect();
    let beta_t: Vec<f64> = match kind {
        SurfaceKind::ConventionalPair => vec![1.0; per_side],
        _ => beta_r.iter().map(|b| 1.0 - b).collect(),
    };
    let theta_r: Vec<f64> = (0..per_side).map(|m| tau * unit[per_side + m]).collect();
    let theta_t: Vec<f64> = (0..per_side).map(|m| tau * unit[2 * per_side + m]).collect();
    SlotCoefficients::from_polar((&beta_r, &theta_r), (&beta_t, &theta_t))
}

fn kinds() -> impl Strategy<Value = SurfaceKind> {
    prop_oneof![
        Just(SurfaceKind::EnergySplitting),
        Just(SurfaceKind::ModeSelection),
        Just(SurfaceKind::ConventionalPair),
        Just(SurfaceKind::NoSurface),
    ]
}

proptest! {
    #[test]
    fn steering_entries_have_unit_modulus(cosine in -1.0f64..=1.0, elements in 1usize..200, spacing in 0.05f64..2.0) {
        let a = steering_vector(cosine, elements, spacing);
        prop_assert_eq!(a.len(), elements);
        prop_assert_eq!(a[0], Complex64::new(1.0, 0.0));
        for entry in a {
            prop_assert!((entry.norm() - 1.0).abs() < 1e-14);
        }
    }

    /// |g_kn|² = Tr(V_kn E) with V = vᴴv, E = e eᴴ, e = [u; 1] (MODEL.md §3).
    #[test]
    fn gain_equals_trace_of_lifted_matrices(
        kind in kinds(),
        slot in 0usize..30,
        x in 0.0f64..200.0,
        y in -300.0f64..300.0,
        unit in prop::collection::vec(0.0f64..1.0, 120),
    ) {
        let s = paper();
        let model = ChannelModel::new(&s, kind, &Fading::for_scenario(&s), Normalisation::NoiseNormalised).unwrap();
        let channel = model.slot(slot, [x, y]).unwrap();
        let coefficients = coefficients(kind, model.elements_per_side(), &unit);
        prop_assert_eq!(coefficients.largest_violation(kind, s.elements()).unwrap() < 1e-12, true);
        let gains = channel.gains(&coefficients).unwrap();
        for (k, &gain) in gains.iter().enumerate() {
            let v = channel.lifted(k);
            let mut e = coefficients.side(channel.sides[k]).to_vec();
            e.push(Complex64::new(1.0, 0.0));
            // Tr(vᴴ v e eᴴ) = Σ_ij conj(v_i) v_j e_j conj(e_i), summed explicitly.
            let mut trace = Complex64::new(0.0, 0.0);
            for i in 0..v.len() {
                for j in 0..v.len() {
                    trace += v[i].conj() * v[j] * e[j] * e[i].conj();
                }
            }
            prop_assert!(trace.im.abs() <= 1e-9 * trace.re.abs().max(1.0));
            prop_assert!(relative_difference(trace.re, gain) < 1e-10, "{} vs {}", trace.re, gain);
        }
    }

    /// Σ_k R_k equals the telescoped form of MODEL.md §5 for any gains, powers and order.
    #[test]
    fn sic_sum_equals_telescoped_form(
        users in 1usize..9,
        log_gains in prop::collection::vec(-6.0f64..6.0, 8),
        powers in prop::collection::vec(0.0f64..2.0, 8),
        shuffle in prop::collection::vec(any::<u32>(), 8),
        noise in 0.01f64..10.0,
    ) {
        let gains: Vec<f64> = log_gains[..users].iter().map(|l| 10f64.powf(*l)).collect();
        let powers = &powers[..users];
        let mut indices: Vec<usize> = (0..users).collect();
        indices.sort_by_key(|&k| shuffle[k]);
        let order = DecodingOrder::from_indices(indices, users).unwrap();
        let rates = sic_rates_bps_hz(&gains, powers, &order, noise).unwrap();
        let sum: f64 = rates.iter().sum();
        let telescoped = telescoped_sum_rate_bps_hz(&gains, powers, &order, noise).unwrap();
        prop_assert!((sum - telescoped).abs() <= 1e-9 * sum.abs().max(1.0), "{sum} vs {telescoped}");
        for rate in rates {
            prop_assert!(rate.is_finite() && rate >= 0.0);
        }
    }

    /// Raw and σ-normalised models give the same rates to 1e-12 relative.
    #[test]
    fn normalised_and_raw_rates_agree(
        kind in kinds(),
        seed in any::<u64>(),
        unit in prop::collection::vec(0.0f64..1.0, 120),
        split in prop::collection::vec(0.0f64..1.0, 5),
    ) {
        let mut raw = Scenario::paper();
        raw.seed = seed;
        let s = raw.validate().unwrap();
        let fading = Fading::for_scenario(&s);
        let trajectory = straight_line_m(&s);
        let total: f64 = split.iter().sum::<f64>().max(1e-9);
        let mut reports = Vec::new();
        for normalisation in [Normalisation::Raw, Normalisation::NoiseNormalised] {
            let model = ChannelModel::new(&s, kind, &fading, normalisation).unwrap();
            let slots: Vec<SlotDecision> = (0..s.slots())
                .map(|n| {
                    let coefficients = coefficients(kind, model.elements_per_side(), &unit);
                    let gains = model.slot(n, trajectory[n]).unwrap().gains(&coefficients).unwrap();
                    SlotDecision {
                        coefficients,
                        powers_w: split.iter().map(|p| p / total * s.max_power_w()).collect(),
                        order: DecodingOrder::by_gain(&gains),
                    }
                })
                .collect();
            reports.push(evaluate_rates(&model, &trajectory, &slots).unwrap());
        }
        for (a, b) in reports[0].rate_bps_hz.iter().flatten().zip(reports[1].rate_bps_hz.iter().flatten()) {
            prop_assert!(a.is_finite() && *a >= 0.0);
            prop_assert!(relative_difference(*a, *b) <= 1e-12 || (a - b).abs() <= 1e-15, "{a} vs {b}");
        }
        prop_assert!(relative_difference(reports[0].objective_bps_hz, reports[1].objective_bps_hz) <= 1e-12);
    }

    #[test]
    fn fading_is_a_function_of_the_seed(seed in any::<u64>(), other in any::<u64>()) {
        prop_assume!(seed != other);
        let a = Fading::draw(seed, 5, 30);
        prop_assert_eq!(&a, &Fading::draw(seed, 5, 30));
        let b = Fading::draw(other, 5, 30);
        let differing = (0..5).flat_map(|k| (0..30).map(move |n| (k, n))).filter(|&(k, n)| a.get(k, n) != b.get(k, n)).count();
        prop_assert_eq!(differing, 150);
        prop_assert_eq!(Fading::from_nested(&a.to_nested()).unwrap(), a);
    }

    #[test]
    fn scenario_round_trips_through_toml_and_json(seed in any::<u64>(), slots in 20usize..200, elements in 1usize..100, x in 1.0f64..100.0) {
        let mut s = Scenario::paper();
        s.seed = seed;
        s.uav.slots = slots;
        s.surface.elements = 2 * elements;
        s.users[0].position_m[0] = x;
        prop_assert_eq!(&Scenario::from_toml(&s.to_toml()).unwrap(), &s);
        prop_assert_eq!(&Scenario::from_json(&serde_json::to_string(&s).unwrap()).unwrap(), &s);
    }
}

/// The fading has the moments of CN(0, 1): E h̃ = 0, E |h̃|² = 1, E h̃² = 0 (within 5 σ).
#[test]
fn fading_has_unit_circular_gaussian_moments() {
    let count = 200_000usize;
    let fading = Fading::draw(7, 1, count);
    let (mut mean, mut power, mut pseudo) =
        (Complex64::new(0.0, 0.0), 0.0, Complex64::new(0.0, 0.0));
    for n in 0..count {
        let h = fading.get(0, n);
        mean += h;
        power += h.norm_sqr();
        pseudo += h * h;
    }
    let c = count as f64;
    let tolerance = 5.0 / c.sqrt();
    assert!((mean / c).norm() < tolerance, "mean {}", mean / c);
    assert!((power / c - 1.0).abs() < tolerance, "power {}", power / c);
    assert!((pseudo / c).norm() < tolerance * 2f64.sqrt(), "pseudo-variance {}", pseudo / c);
}

/// The decoding order by gain satisfies the gain order it is named after.
#[test]
fn order_by_gain_is_weakest_first() {
    let gains = [3.0, 1.0, 2.0, 1.0];
    let order = DecodingOrder::by_gain(&gains);
    assert_eq!(order.as_slice(), &[1, 3, 2, 0]);
    assert_eq!(order.gain_order_violation(&gains), 0.0);
    let reversed = DecodingOrder::from_indices(vec![0, 2, 1, 3], 4).unwrap();
    assert_eq!(reversed.gain_order_violation(&gains), 1.0);
}

/// A single user with the whole power gets log2(1 + P g / σ²).
#[test]
fn single_user_rate_is_shannon() {
    let order = DecodingOrder::from_indices(vec![0], 1).unwrap();
    let rate = sic_rates_bps_hz(&[3.0], &[5.0], &order, 1.0).unwrap();
    assert!((rate[0] - 16f64.log2()).abs() < 1e-15);
}

/// Aligning every element with the direct link gives |g| = |h| + Σ|c_m| (the coherent sum).
#[test]
fn aligned_coefficients_add_coherently() {
    let s = paper();
    let model = ChannelModel::new(
        &s,
        SurfaceKind::EnergySplitting,
        &Fading::for_scenario(&s),
        Normalisation::Raw,
    )
    .unwrap();
    let channel = model.slot(3, [10.0, -100.0]).unwrap();
    let k = 0;
    let h = channel.direct[k];
    let u: Vec<Complex64> =
        channel.cascade[k].iter().map(|c| Complex64::from_polar(1.0, h.arg() - c.arg())).collect();
    let coefficients = SlotCoefficients {
        reflection: u,
        transmission: vec![Complex64::new(0.0, 0.0); s.elements()],
    };
    let g = channel.combined(&coefficients).unwrap()[k];
    let expected = h.norm() + channel.cascade[k].iter().map(|c| c.norm()).sum::<f64>();
    assert!(relative_difference(g.norm(), expected) < 1e-12);
    // Transmission users see zero cascade with β^t = 0: only their direct link.
    assert!(
        relative_difference(
            channel.combined(&coefficients).unwrap()[2].norm(),
            channel.direct[2].norm()
        ) < 1e-15
    );
}

#[test]
fn the_small_scenario_is_valid_and_as_documented() {
    let s = Scenario::small().validate().unwrap();
    assert_eq!((s.slots(), s.elements(), s.users()), (6, 8, 3));
    let sides: Vec<_> = (0..3).map(|k| s.side(k)).collect();
    assert_eq!(sides, [Side::Reflection, Side::Reflection, Side::Transmission]);
    assert!(s.straight_line_step_m() <= s.max_step_m());
}

proptest! {
    /// Coefficients that follow the UAV keep every cascade aligned: at the new position each
    /// user's cascade Σ_m c_km u′_m is the old one scaled by exactly (l/l′)^{o₂/2} (MODEL.md §4),
    /// for every surface kind, array size, spacing and pair of positions.
    #[test]
    fn coefficients_following_the_uav_scale_every_cascade(
        kind in kinds(),
        half in 1usize..40,
        spacing in 0.1f64..1.5,
        from in (0.0f64..300.0, -300.0f64..300.0),
        to in (0.0f64..300.0, -300.0f64..300.0),
        unit in prop::collection::vec(0.0f64..1.0, 240),
    ) {
        let mut raw = Scenario::paper();
        raw.surface.elements = 2 * half;
        raw.surface.spacing_wavelengths = spacing;
        let s = raw.validate().unwrap();
        let model = ChannelModel::for_scenario(&s, kind).unwrap();
        let per_side = model.elements_per_side();
        let u = coefficients(kind, per_side, &unit);
        let (from, to) = ([from.0, from.1], [to.0, to.1]);
        let moved = u.following_uav(&s, from, to);
        prop_assert_eq!(moved.beta(Side::Reflection).len(), per_side);
        let (a, b) = (model.slot(0, from).unwrap(), model.slot(0, to).unwrap());
        let l = |q| starris_channel::geometry::uav_surface_distance_m(&s, q);
        let scale = (l(from) / l(to)).powf(s.exponents().uav_surface / 2.0);
        for k in 0..s.users() {
            let side = s.side(k);
            let cascade = |channel: &starris_channel::SlotChannel, u: &SlotCoefficients| {
                channel.cascade[k].iter().zip(u.side(side)).map(|(c, u)| c * u).sum::<Complex64>()
            };
            let (before, after) = (cascade(&a, &u), cascade(&b, &moved));
            let size: f64 = a.cascade[k].iter().zip(u.side(side)).map(|(c, u)| (c * u).norm()).sum();
            prop_assert!((after - before * scale).norm() <= 1e-12 * size.max(f64::MIN_POSITIVE),
                "user {k}: {after} vs {}", before * scale);
        }
        for side in [Side::Reflection, Side::Transmission] {
            for (x, y) in u.beta(side).iter().zip(moved.beta(side)) {
                prop_assert!((x - y).abs() <= 1e-15);
            }
        }
    }
}
