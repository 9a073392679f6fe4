//! The model options of the regime study: a loss on (or no) direct links, and fading held over
//! the flight. Round trips, refusals, and an independent recomputation of h_kn.

use starris_channel::{
    ChannelError, ChannelModel, Coherence, Fading, Normalisation, Reason, Scenario, SurfaceKind,
};

fn with_options(loss_db: f64, direct: bool, coherence: Coherence) -> Scenario {
    let mut s = Scenario::small();
    s.propagation.direct_link_loss_db = loss_db;
    s.propagation.direct_link = direct;
    s.fading.coherence = coherence;
    s
}

#[test]
fn options_round_trip_and_defaults_are_not_written() {
    let s = with_options(20.0, false, Coherence::Flight);
    assert_eq!(Scenario::from_toml(&s.to_toml()).unwrap(), s);
    assert_eq!(Scenario::from_json(&serde_json::to_string(&s).unwrap()).unwrap(), s);
    let toml = s.to_toml();
    assert!(toml.contains("direct_link_loss_db = 20.0") && toml.contains("coherence = \"flight\""));
    // A scenario at the defaults serialises as before the options existed (its case ids stay).
    let json = serde_json::to_string(&Scenario::paper()).unwrap();
    assert!(!json.contains("direct_link") && !json.contains("coherence"), "{json}");
    assert_eq!(Scenario::paper().propagation.direct_link_loss_db, 0.0);
    assert!(Scenario::paper().propagation.direct_link);
}

#[test]
fn invalid_options_are_refused_with_the_field() {
    let error = with_options(-1.0, true, Coherence::Slot).validate().unwrap_err();
    match &error {
        ChannelError::Invalid { field, reason: Reason::OutsideRange { value, .. } } => {
            assert_eq!(field, "propagation.direct_link_loss_db");
            assert_eq!(*value, -1.0);
        }
        other => panic!("{other}"),
    }
    let text =
        with_options(0.0, true, Coherence::Flight).to_toml().replace("\"flight\"", "\"block\"");
    let error = Scenario::from_toml(&text).unwrap_err().to_string();
    assert!(error.contains("block") && error.contains("coherence"), "{error}");
    let text = Scenario::small().to_toml().replace("[uav]", "[fading]\nwhatever = 1\n\n[uav]");
    assert!(Scenario::from_toml(&text).is_err());
}

/// h_kn recomputed by hand from the seed: with `flight` the same h̃_k (the first K values of the
/// slot stream, in user order) in every slot, the loss applied to the amplitude, and h = 0
/// without direct links.
#[test]
fn direct_links_recomputed_independently() {
    for (loss_db, direct) in [(0.0, true), (13.0, true), (0.0, false)] {
        let s = with_options(loss_db, direct, Coherence::Flight).validate().unwrap();
        let fading = Fading::for_scenario(&s);
        let first = Fading::draw(s.seed(), s.users(), 1);
        let slot_stream = Fading::draw(s.seed(), s.users(), s.slots());
        let model =
            ChannelModel::new(&s, SurfaceKind::EnergySplitting, &fading, Normalisation::Raw)
                .unwrap();
        for n in 0..s.slots() {
            let q = [10.0, -50.0 + 10.0 * n as f64];
            let channel = model.slot(n, q).unwrap();
            for k in 0..s.users() {
                assert_eq!(fading.get(k, n), first.get(k, 0), "user {k}, slot {n}");
                let w = s.user_position_m(k);
                let d = (30f64.powi(2) + (q[0] - w[0]).powi(2) + (q[1] - w[1]).powi(2)).sqrt();
                let amplitude = if direct {
                    (1e-3 * 10f64.powf(-loss_db / 10.0) / d.powi(3)).sqrt()
                } else {
                    0.0
                };
                let expected = first.get(k, 0) * amplitude;
                assert!((channel.direct[k] - expected).norm() <= 1e-15 * amplitude.max(1e-300));
            }
        }
        // `slot` coherence draws a new value per slot from the same stream.
        let per_slot =
            Fading::for_scenario(&with_options(0.0, true, Coherence::Slot).validate().unwrap());
        assert_eq!(per_slot, slot_stream);
        assert_ne!(per_slot.get(0, 1), per_slot.get(0, 0));
    }
}

/// Without direct links the fading does not enter the model: every slot's channel is the same,
/// bit for bit, for any seed and either coherence, and h is exactly +0 (0 · h̃ can be −0, whose
/// argument is π, which once made the initial phases depend on the seed).
#[test]
fn without_direct_links_the_seed_does_not_matter() {
    let reference = with_options(0.0, false, Coherence::Slot).validate().unwrap();
    let channels = |s: &starris_channel::ValidScenario| {
        let model = ChannelModel::for_scenario(s, SurfaceKind::EnergySplitting).unwrap();
        (0..s.slots())
            .map(|n| model.slot(n, [10.0, -50.0 + 10.0 * n as f64]).unwrap())
            .collect::<Vec<_>>()
    };
    let expected = channels(&reference);
    for h in expected.iter().flat_map(|c| &c.direct) {
        assert!(h.re.to_bits() == 0 && h.im.to_bits() == 0, "{h:?}");
    }
    for (seed, coherence) in [(2, Coherence::Slot), (3, Coherence::Flight), (1, Coherence::Flight)]
    {
        let mut s = with_options(0.0, false, coherence);
        s.seed = seed;
        let got = channels(&s.validate().unwrap());
        for (a, b) in got.iter().zip(&expected) {
            assert_eq!(a.direct, b.direct);
            assert_eq!(a.cascade, b.cascade);
        }
    }
}
