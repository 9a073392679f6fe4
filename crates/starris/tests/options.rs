//! Runs made with the regime options (direct-link loss or none, fading held over the flight)
//! pass `evaluate`, which redraws their fading; a result with the other coherence's fading fails.

use starris::{JointSettings, RunResult, Scenario, Scheme, evaluate};
use starris_channel::Coherence;

#[test]
fn runs_with_the_options_are_recomputed_by_evaluate() {
    let optimiser = JointSettings::default().with(|d| d.threads = 2).validate().unwrap();
    for (loss_db, direct, coherence) in [
        (10.0, true, Coherence::Flight),
        (0.0, false, Coherence::Slot),
        (0.0, false, Coherence::Flight),
    ] {
        let mut raw = Scenario::small();
        raw.propagation.direct_link_loss_db = loss_db;
        raw.propagation.direct_link = direct;
        raw.fading.coherence = coherence;
        let s = raw.clone().validate().unwrap();
        for scheme in [Scheme::EnergySplitting, Scheme::NoSurface] {
            let result = optimiser.run(&s, scheme).unwrap();
            let report = evaluate(&s, &result).unwrap();
            assert!(report.passed, "{scheme}, {loss_db} dB, {direct}, {coherence:?}: {report:?}");
            assert!(result.objective_bps_hz.is_finite() && result.objective_bps_hz >= 0.0);
            if !direct && scheme == Scheme::NoSurface {
                assert_eq!(result.objective_bps_hz, 0.0, "no channel at all");
            }
            // The same decisions with the other coherence's fading do not pass.
            let mut other = raw.clone();
            other.fading.coherence = match coherence {
                Coherence::Slot => Coherence::Flight,
                Coherence::Flight => Coherence::Slot,
            };
            let other_fading = starris_channel::Fading::for_scenario(&other.validate().unwrap());
            let mut forged: RunResult = result.clone();
            forged.fading = (0..s.users())
                .map(|k| {
                    (0..s.slots())
                        .map(|n| {
                            let h = other_fading.get(k, n);
                            [h.re, h.im]
                        })
                        .collect()
                })
                .collect();
            assert!(!evaluate(&s, &forged).unwrap().passed, "{scheme}: forged fading passes");
        }
    }
}
