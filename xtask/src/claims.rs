//! MODEL.md §7's claims decided from the runs of one base scenario: the one decision code of
//! reproduce-paper's REPORT and the regime study's table.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use starris::Scheme;
use starris_channel::Side;

use crate::data::{
    Claims, FIGURE_ELEMENTS, Fig2a, RunMap, Verdict, closest_approach_m, deepest_crossing_m,
    mean_beta,
};

/// "**holds**" or "**does not hold**".
pub(crate) fn holds(condition: bool) -> &'static str {
    if condition { "**holds**" } else { "**does not hold**" }
}

/// Claim (b)'s resolution: a closest approach counts as closer than the pair's only when it is
/// smaller by more than this (MODEL.md §7); the trajectory block's noise is about 1e-5 m.
pub(crate) const APPROACH_RESOLUTION_M: f64 = 1e-3;

/// Claim (b) in one seed: both STAR-RIS approaches closer than the pair's, beyond the resolution.
pub(crate) fn closer_than(energy_splitting_m: f64, mode_selection_m: f64, pair_m: f64) -> bool {
    energy_splitting_m < pair_m - APPROACH_RESOLUTION_M
        && mode_selection_m < pair_m - APPROACH_RESOLUTION_M
}

/// The middle third of `slots` slots (indices).
pub(crate) fn middle_slots(slots: usize) -> std::ops::Range<usize> {
    (slots / 3)..(2 * slots).div_ceil(3)
}

/// Claim (c) on one run's mean β per slot: (first and last slots as claimed, middle as claimed).
pub(crate) fn beta_pattern(reflection: &[f64], transmission: &[f64]) -> (bool, bool) {
    let slots = reflection.len();
    if slots == 0 {
        return (false, false);
    }
    let ends = reflection[0] > transmission[0] && reflection[slots - 1] > transmission[slots - 1];
    let mid = middle_slots(slots).all(|n| transmission[n] > reflection[n]);
    (ends, mid)
}

fn grows_with_m(fig: &Fig2a) -> Option<Verdict> {
    if fig.elements.len() < 2 {
        return None;
    }
    let mut evidence = String::new();
    let mut all = true;
    let mut smallest = f64::INFINITY;
    for l in fig.lines.iter().filter(|l| l.scheme != Scheme::NoSurface) {
        let steps: Vec<f64> = l.points.windows(2).map(|w| w[1].mean - w[0].mean).collect();
        let grows = steps.iter().all(|&d| d > 0.0);
        all &= grows;
        smallest = steps.iter().copied().fold(smallest, f64::min);
        let text: Vec<String> = steps.iter().map(|d| format!("{d:+.4}")).collect();
        let _ = write!(
            evidence,
            "{}: steps in M {} ({}). ",
            l.label,
            text.join(", "),
            if grows { "increasing" } else { "not increasing" }
        );
    }
    Some(Verdict {
        holds: all,
        evidence: evidence.trim_end().trim_end_matches('.').to_owned(),
        short: format!("smallest step {smallest:+.4}"),
    })
}

fn ordered(fig: &Fig2a) -> Verdict {
    let line = |scheme: Scheme| fig.lines.iter().find(|l| l.scheme == scheme);
    let (Some(es), Some(ms), Some(cp)) =
        (line(Scheme::EnergySplitting), line(Scheme::ModeSelection), line(Scheme::ConventionalRis))
    else {
        return Verdict {
            holds: false,
            evidence: "a scheme is missing".into(),
            short: "missing".into(),
        };
    };
    let mut evidence = String::new();
    let mut all = true;
    let (mut es_ms_min, mut ms_cp_min) = (f64::INFINITY, f64::INFINITY);
    for (i, m) in fig.elements.iter().enumerate() {
        let (a, b, c) = (es.points[i].mean, ms.points[i].mean, cp.points[i].mean);
        let seeds = es.points[i].values.len();
        let es_wins =
            (0..seeds).filter(|&k| es.points[i].values[k] > ms.points[i].values[k]).count();
        let ms_wins =
            (0..seeds).filter(|&k| ms.points[i].values[k] > cp.points[i].values[k]).count();
        all &= a > b && b > c;
        es_ms_min = es_ms_min.min(a - b);
        ms_cp_min = ms_cp_min.min(b - c);
        let _ = write!(
            evidence,
            "M = {m}: ES − MS = {:+.4}, MS − RIS = {:+.4} (per seed: ES > MS in {es_wins}/{seeds}, \
             MS > RIS in {ms_wins}/{seeds}). ",
            a - b,
            b - c
        );
    }
    Verdict {
        holds: all,
        evidence: evidence.trim_end().trim_end_matches('.').to_owned(),
        short: format!("ES − MS ≥ {es_ms_min:+.4}, MS − RIS ≥ {ms_cp_min:+.4}"),
    }
}

/// The claims of the runs `runs` at `elements` × `seeds` (Fig. 2(b), 2(c) at M = 40, the first
/// seed is the figures'), `fig` their Fig. 2(a) data, `surface_m` the surface's position, and
/// `side_constrained` whether the scenario keeps the UAV on the reflection side.
pub(crate) fn decide(
    fig: &Fig2a,
    runs: &RunMap,
    seeds: &[u64],
    surface_m: [f64; 2],
    side_constrained: bool,
) -> Claims {
    let (stays_on_reflection_side, closer_than_pair) =
        trajectory_claims(runs, seeds, surface_m, side_constrained);
    Claims {
        grows_with_m: grows_with_m(fig),
        ordered: ordered(fig),
        stays_on_reflection_side,
        closer_than_pair,
        beta_far_near: beta_claim(runs, seeds),
    }
}

/// Fig. 2(b)'s claims, the side and the closest approach, per seed.
fn trajectory_claims(
    runs: &RunMap,
    seeds: &[u64],
    surface_m: [f64; 2],
    side_constrained: bool,
) -> (Verdict, Verdict) {
    let schemes = [Scheme::EnergySplitting, Scheme::ModeSelection, Scheme::ConventionalRis];
    let mut on_side = true;
    let (mut closer, mut compared) = (0, 0);
    let mut deepest = f64::NEG_INFINITY;
    for &seed in seeds {
        let mut approach = BTreeMap::new();
        for scheme in schemes {
            let Some(r) = runs.find(scheme, FIGURE_ELEMENTS, seed) else { continue };
            approach.insert(scheme.to_string(), closest_approach_m(r, surface_m));
            if scheme != Scheme::ConventionalRis {
                let d = deepest_crossing_m(r, surface_m);
                deepest = deepest.max(d);
                on_side &= d <= 1e-6;
            }
        }
        if let (Some(es), Some(ms), Some(cp)) = (
            approach.get(Scheme::EnergySplitting.name()),
            approach.get(Scheme::ModeSelection.name()),
            approach.get(Scheme::ConventionalRis.name()),
        ) {
            compared += 1;
            closer += usize::from(closer_than(*es, *ms, *cp));
        }
    }
    let stays_on_reflection_side = Verdict {
        holds: on_side,
        evidence: if side_constrained {
            "by construction: the scenario constrains x_n ≥ x_R (MODEL.md §1), so these runs \
             cannot test it"
                .to_owned()
        } else {
            format!(
                "deepest excursion of a STAR-RIS trajectory into the transmission side {deepest:.2} m"
            )
        },
        short: if side_constrained { "by construction".into() } else { format!("{deepest:.2} m") },
    };
    let closer_than_pair = Verdict {
        holds: compared > 0 && closer == compared,
        evidence: format!(
            "both STAR-RIS schemes come closer than the conventional pair, by more than \
             {APPROACH_RESOLUTION_M} m, in {closer} of {compared} seeds"
        ),
        short: format!("{closer}/{compared} seeds"),
    };
    (stays_on_reflection_side, closer_than_pair)
}

/// Fig. 2(c)'s claim: decided on the figure's seed, counted over all.
fn beta_claim(runs: &RunMap, seeds: &[u64]) -> Verdict {
    let figure_seed = seeds.first().copied().unwrap_or(0);
    match runs.find(Scheme::EnergySplitting, FIGURE_ELEMENTS, figure_seed) {
        None => Verdict { holds: false, evidence: "no run".into(), short: "no run".into() },
        Some(es) => {
            let (r, t) = (mean_beta(es, Side::Reflection), mean_beta(es, Side::Transmission));
            let slots = r.len();
            let middle = middle_slots(slots);
            let (ends, mid) = beta_pattern(&r, &t);
            let mid_count = middle.clone().filter(|&n| t[n] > r[n]).count();
            let seeds_holding = seeds
                .iter()
                .filter_map(|&seed| runs.find(Scheme::EnergySplitting, FIGURE_ELEMENTS, seed))
                .filter(|run| {
                    let (e, m) = beta_pattern(
                        &mean_beta(run, Side::Reflection),
                        &mean_beta(run, Side::Transmission),
                    );
                    e && m
                })
                .count();
            Verdict {
                holds: ends && mid,
                evidence: format!(
                    "seed {figure_seed}: first slot β^r − β^t = {:+.4}, last slot {:+.4} (ends: \
                     {}); middle slots: β^t > β^r in {mid_count} of {} ({}). Over all {} seeds \
                     the whole claim holds in {seeds_holding}",
                    r[0] - t[0],
                    r[slots - 1] - t[slots - 1],
                    if ends { "as claimed" } else { "not as claimed" },
                    middle.len(),
                    if mid { "as claimed" } else { "not as claimed" },
                    seeds.len(),
                ),
                short: format!(
                    "ends {}, middle {mid_count}/{}; {seeds_holding}/{} seeds",
                    if ends { "yes" } else { "no" },
                    middle.len(),
                    seeds.len()
                ),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{
        APPROACH_RESOLUTION_M, beta_pattern, closer_than, grows_with_m, middle_slots, ordered,
    };
    use crate::data::{FIG2A_SCHEMES, Fig2a, RateLine, label, point};

    /// Fig. 2(a) data with one value per seed: `rates[scheme][m]`.
    fn fig(elements: &[usize], rates: [&[f64]; 4]) -> Fig2a {
        let lines = FIG2A_SCHEMES
            .iter()
            .zip(rates)
            .map(|(&scheme, values)| RateLine {
                scheme,
                label: label(scheme).to_owned(),
                points: elements.iter().zip(values).map(|(&m, &v)| point(m, vec![v])).collect(),
            })
            .collect();
        Fig2a { elements: elements.to_vec(), seeds: 1, lines }
    }

    #[test]
    fn the_middle_third_and_the_beta_pattern() {
        assert_eq!(middle_slots(30), 10..20);
        assert_eq!(middle_slots(3), 1..2);
        let (r, t) = ([0.8, 0.3, 0.9], [0.2, 0.7, 0.1]);
        assert_eq!(beta_pattern(&r, &t), (true, true));
        assert_eq!(beta_pattern(&[0.8, 0.8, 0.9], &t), (true, false));
        assert_eq!(beta_pattern(&[0.1, 0.3, 0.9], &t), (false, true));
        assert_eq!(beta_pattern(&[], &[]), (false, false));
    }

    #[test]
    fn approaches_closer_only_beyond_the_resolution() {
        // The no-direct-link runs pass over the surface: approaches of 2e-5 to 3e-5 m are a tie.
        assert!(!closer_than(2.1e-5, 2.4e-5, 2.9e-5));
        assert!(closer_than(2.0, 1.5, 2.0 + 2.0 * APPROACH_RESOLUTION_M));
        assert!(!closer_than(2.0, 5.0, 4.0), "both STAR-RIS schemes must be closer");
        assert!(!closer_than(1.0, 1.0, 1.0 + 0.5 * APPROACH_RESOLUTION_M));
    }

    #[test]
    fn rates_decide_growth_and_order() {
        let m = [10, 20];
        // ES > MS > pair, all growing (no surface flat: not part of the claim).
        let good = fig(&m, [&[3.0, 3.3], &[2.9, 3.2], &[2.8, 3.0], &[1.0, 1.0]]);
        assert!(grows_with_m(&good).unwrap().holds);
        assert!(ordered(&good).holds);
        // The pair falls with M, and MS ties the pair at M = 20.
        let bad = fig(&m, [&[3.0, 3.3], &[2.9, 2.95], &[2.96, 2.95], &[1.0, 1.0]]);
        assert!(!grows_with_m(&bad).unwrap().holds);
        assert!(!ordered(&bad).holds);
        // One M cannot decide growth.
        assert!(grows_with_m(&fig(&[40], [&[3.0], &[2.0], &[1.0], &[0.5]])).is_none());
    }
}
