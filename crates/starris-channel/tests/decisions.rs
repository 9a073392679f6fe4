//! Slot decisions: the start along a trajectory and re-sorting a broken decoding order.

use starris_channel::{
    ChannelError, ChannelModel, DecodingOrder, Fading, Normalisation, Reason, Scenario,
    SlotCoefficients, SlotDecision, SurfaceKind, decisions_along, geometry::straight_line_m,
};

#[test]
fn decisions_along_the_line_follow_the_gains() {
    let s = Scenario::paper().validate().unwrap();
    let model = ChannelModel::new(
        &s,
        SurfaceKind::EnergySplitting,
        &Fading::for_scenario(&s),
        Normalisation::NoiseNormalised,
    )
    .unwrap();
    let line = straight_line_m(&s);
    let m = model.elements_per_side();
    let c = SlotCoefficients::from_polar(
        (&vec![0.5; m], &vec![0.0; m]),
        (&vec![0.5; m], &vec![0.0; m]),
    );
    let decisions = decisions_along(&model, &line, &c, &[0.2; 5]).unwrap();
    assert_eq!(decisions.len(), s.slots());
    for (n, d) in decisions.iter().enumerate() {
        let gains = model.slot(n, line[n]).unwrap().gains(&c).unwrap();
        assert_eq!(d.order.gain_order_violation(&gains), 0.0);
    }
    let error = decisions_along(&model, &line[1..], &c, &[0.2; 5]).unwrap_err();
    assert_eq!(
        error,
        ChannelError::Invalid {
            field: "trajectory_m".into(),
            reason: Reason::Length { got: 30, expected: 31 }
        }
    );
}

#[test]
fn resorting_keeps_the_power_values_non_increasing_along_the_new_order() {
    let mut d = SlotDecision {
        coefficients: SlotCoefficients { reflection: vec![], transmission: vec![] },
        powers_w: vec![0.5, 0.3, 0.2],
        order: DecodingOrder::from_indices(vec![0, 1, 2], 3).unwrap(),
    };
    assert!(!d.resort_to_gains(&[1.0, 2.0, 3.0]));
    assert!(d.resort_to_gains(&[3.0, 1.0, 2.0]));
    assert_eq!(d.order.as_slice(), &[1, 2, 0]);
    assert_eq!(d.powers_w, vec![0.2, 0.5, 0.3]);
}
