//! The optimiser against a solution a researcher could write by hand, where the surface matters
//! (direct links made negligible): `starris::hand_made` (fly at full speed to just beside the
//! surface, hover, leave at uniform speed; per slot each side co-phased to one of its users in
//! closed form and the best of a few amplitude patterns; equal powers).

use starris::{
    JointSettings, Scenario, Scheme, ValidScenario, evaluate, fly_hover_leave, hand_made,
};
use starris_channel::{ChannelModel, distance, evaluate_rates, trajectory_violation};

/// The default scenario made small (10 slots, 8 elements, three users) with negligible direct
/// links (o₁ = 10), where only the cascade can serve the users.
fn cascade_dominated() -> ValidScenario {
    let mut s = Scenario::small();
    s.uav.slots = 10;
    s.propagation.exponent_uav_user = 10.0;
    s.validate().unwrap()
}

#[test]
fn the_hand_made_flight_is_feasible_and_hovers_beside_the_surface() {
    let s = Scenario::paper().validate().unwrap();
    let hover = [0.5, 0.0];
    let q = fly_hover_leave(&s, hover).unwrap();
    assert_eq!(q.len(), s.slots() + 1);
    assert_eq!((q[0], q[s.slots()]), (s.start_m(), s.end_m()));
    assert!(q.windows(2).all(|w| distance(w[0], w[1]) <= s.max_step_m() + 1e-9));
    // 250.2 m at 25 m per slot: 11 slots there, 11 back, the rest (9 points) at the hover point.
    assert_eq!(q.iter().filter(|&&p| p == hover).count(), 9);
    // Too few slots to get there and back is an error naming the field.
    let mut short = Scenario::paper();
    short.uav.slots = 20;
    let e = fly_hover_leave(&short.validate().unwrap(), hover).unwrap_err();
    assert!(e.to_string().contains("uav.slots"), "{e}");
    // The hand-made solution of every surface scheme is feasible and its objective recomputes.
    for scheme in [Scheme::EnergySplitting, Scheme::ModeSelection, Scheme::ConventionalRis] {
        let made = hand_made(&s, scheme).unwrap();
        let model = ChannelModel::for_scenario(&s, scheme.surface()).unwrap();
        assert!(trajectory_violation(&s, &made.trajectory_m).largest_m() <= 1e-9, "{scheme}");
        for d in &made.decisions {
            let violation = d.coefficients.largest_violation(model.kind(), s.elements()).unwrap();
            assert!(violation <= 1e-12, "{scheme}: {violation}");
        }
        let again = evaluate_rates(&model, &made.trajectory_m, &made.decisions).unwrap();
        assert_eq!(again.objective_bps_hz, made.objective_bps_hz);
    }
    assert!(hand_made(&s, Scheme::NoSurface).is_err());
}

#[test]
fn the_optimiser_beats_the_hand_made_solution_where_the_surface_matters() {
    let s = cascade_dominated();
    let reference = hand_made(&s, Scheme::EnergySplitting).unwrap().objective_bps_hz;
    assert!(reference > 0.0 && reference.is_finite());
    let optimiser = JointSettings::default().with(|d| d.threads = 2).validate().unwrap();
    let result = optimiser.run(&s, Scheme::EnergySplitting).unwrap();
    assert!(evaluate(&s, &result).unwrap().passed);
    assert!(
        result.objective_bps_hz >= reference,
        "energy splitting {} < hand-made {reference}",
        result.objective_bps_hz
    );
}
