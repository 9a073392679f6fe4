//! Cases that are one computation: without direct links the fading never enters the model, so
//! runs that differ only in the seed or the coherence are the same run, and a sweep relabels one
//! instead of recomputing it (`computation_key`, `RunResult::for_equivalent_case`). These tests
//! are what makes that shortcut safe: for every scheme the relabelled run equals a fresh run.

use starris::{JointSettings, RunResult, Scenario, Scheme, computation_key, evaluate};
use starris_channel::Coherence;

/// A result as JSON with its timings zeroed (the only part a relabelled run does not share).
fn without_timings(result: &RunResult) -> serde_json::Value {
    let mut r = result.clone();
    r.timings =
        starris::Timings { total_s: 0.0, beamforming_s: 0.0, trajectory_s: 0.0, power_s: 0.0 };
    for block in &mut r.trace {
        block.time_s = 0.0;
    }
    serde_json::to_value(r).unwrap()
}

fn no_direct_links(seed: u64, coherence: Coherence) -> Scenario {
    let mut s = Scenario::small();
    s.propagation.direct_link = false;
    s.seed = seed;
    s.fading.coherence = coherence;
    s
}

#[test]
fn without_direct_links_a_relabelled_run_is_the_fresh_run() {
    let settings = JointSettings::default().with(|d| d.threads = 2);
    let optimiser = settings.validate().unwrap();
    let (a, b) = (no_direct_links(1, Coherence::Slot), no_direct_links(2, Coherence::Flight));
    for scheme in Scheme::ALL {
        let same = computation_key(&a, scheme, &settings) == computation_key(&b, scheme, &settings);
        // Random phases are drawn from the seed (stream 1): another seed is another run.
        assert_eq!(same, scheme != Scheme::RandomPhase, "{scheme}");
        let (va, vb) = (a.clone().validate().unwrap(), b.clone().validate().unwrap());
        let run_a = optimiser.run(&va, scheme).unwrap();
        let vb = if same {
            vb
        } else {
            assert!(run_a.for_equivalent_case(&vb).is_err(), "{scheme}");
            // The same seed with the other coherence is the same run.
            no_direct_links(1, Coherence::Flight).validate().unwrap()
        };
        let fresh_b = optimiser.run(&vb, scheme).unwrap();
        let relabelled = run_a.for_equivalent_case(&vb).unwrap();
        assert_eq!(without_timings(&relabelled), without_timings(&fresh_b), "{scheme}");
        assert!(evaluate(&vb, &relabelled).unwrap().passed, "{scheme}");
    }
    // With direct links the seed and coherence are inputs: keys differ, relabelling is refused.
    let (mut c, mut d) = (Scenario::small(), Scenario::small());
    (c.seed, d.seed) = (1, 2);
    let key = |s: &Scenario| computation_key(s, Scheme::EnergySplitting, &settings);
    assert_ne!(key(&c), key(&d));
    d.seed = 1;
    d.fading.coherence = Coherence::Flight;
    assert_ne!(key(&c), key(&d));
    let run_c = optimiser.run(&c.clone().validate().unwrap(), Scheme::NoSurface).unwrap();
    assert!(run_c.for_equivalent_case(&d.validate().unwrap()).is_err());
}
