//! The intervals cover the true mean as often as they claim: 95% intervals of 5 normal draws,
//! 4000 times, from a seeded ChaCha stream (deterministic; the count is a binomial(4000, 0.95)
//! draw, sd 13.8, so the bounds below are ±5 sd). With 5 draws the normal quantile 1.96 in place
//! of t's 2.78 would cover 88% of the time and fail.

use rand_chacha::ChaCha20Rng;
use rand_core::{Rng, SeedableRng};
use starris_study::{Direction, Interval, Rule, Verdict};

fn uniform(rng: &mut ChaCha20Rng) -> f64 {
    ((rng.next_u64() >> 11) as f64 + 0.5) * 2f64.powi(-53)
}

/// A standard normal draw (Box–Muller).
fn normal(rng: &mut ChaCha20Rng) -> f64 {
    let (u, v) = (uniform(rng), uniform(rng));
    (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
}

#[test]
fn ninety_five_percent_intervals_cover_the_mean_ninety_five_percent_of_the_time() {
    let mut rng = ChaCha20Rng::seed_from_u64(7);
    let (trials, mean, spread) = (4000, 1.5, 2.0);
    let mut covered = 0;
    for _ in 0..trials {
        let sample: Vec<f64> = (0..5).map(|_| mean + spread * normal(&mut rng)).collect();
        let i = Interval::of_mean(&sample, 0.95).unwrap();
        covered += usize::from(i.low <= mean && mean <= i.high);
    }
    assert!((3731..=3869).contains(&covered), "{covered} of {trials} intervals covered the mean");
}

#[test]
fn a_true_effect_at_the_threshold_is_rarely_decided() {
    // The mean sits exactly on the threshold: "holds" and "does not hold" are each wrong, and
    // each happens in about 2.5% of samples (the interval's two tails).
    let mut rng = ChaCha20Rng::seed_from_u64(11);
    let rule = Rule { threshold: 1.0, direction: Direction::Above };
    let (trials, mut decided) = (4000, 0);
    for _ in 0..trials {
        let sample: Vec<f64> = (0..20).map(|_| 1.0 + 0.5 * normal(&mut rng)).collect();
        let verdict = rule.decide(&Interval::of_mean(&sample, 0.95).unwrap());
        decided += usize::from(verdict != Verdict::Undecided);
    }
    // binomial(4000, 0.05): mean 200, sd 13.8.
    assert!((131..=269).contains(&decided), "{decided} of {trials} decided");
}
