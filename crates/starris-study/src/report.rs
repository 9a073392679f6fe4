//! The claims decided from a study's finished cases (MODEL.md §7): the best start of every run,
//! each claim's paired quantity per replication in every cell, its interval and verdict, the
//! spread between starts and the beamformer cross-check.

use std::collections::BTreeMap;

use starris::{Scheme, Start};

use crate::cases::{Cell, Part};
use crate::quantities::CaseQuantities;
use crate::study::Study;
use crate::verdict::{Direction, Interval, Verdict, relative_gap_percent};

/// One claim instance decided in one cell.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ClaimVerdict {
    /// The cell.
    pub cell: Cell,
    /// The claim (a [`Study::rules`] name).
    pub claim: &'static str,
    /// Which instance of it: `M = 10`, `energy-splitting, M 10 → 20`, `mode-selection`, ….
    pub instance: String,
    /// The quantity's unit.
    pub unit: &'static str,
    /// The practical threshold.
    pub threshold: f64,
    /// Which side of it the claim asserts.
    pub direction: Direction,
    /// The per-replication quantities, by replication (those where every run it needs is
    /// finished).
    pub values: Vec<(u64, f64)>,
    /// The interval of their mean; `None` with fewer than two.
    pub interval: Option<Interval>,
    /// The verdict (`undecided` without an interval).
    pub verdict: Verdict,
    /// Whether the interval lies within ± the threshold (no material difference).
    pub no_material_difference: bool,
}

/// How the straight-line start compares with the best start, over one cell's runs.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct StartSpread {
    /// The cell.
    pub cell: Cell,
    /// Runs (scheme, M, side constraint and replication) with every start finished.
    pub runs: usize,
    /// Runs where the straight line's E is below the best start's by more than 1 %.
    pub straight_line_below: usize,
    /// The largest such gap, in %.
    pub largest_gap_percent: f64,
    /// The mean gap over the runs, in %.
    pub mean_gap_percent: f64,
    /// How often each start is the best (in [`Study::starts`] order).
    pub best_counts: Vec<(Start, usize)>,
}

/// The cross-check of one run: the grid's E against the cross-check beamformer's, same start.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct CrossCheckRatio {
    /// The cell.
    pub cell: Cell,
    /// The replication.
    pub replication: u64,
    /// The scheme.
    pub scheme: Scheme,
    /// The start.
    pub start: Start,
    /// E with the grid's beamformer over E with the cross-check's.
    pub ratio: f64,
}

/// Claim (c)'s two parts in one cell, each with its interval and no verdict.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct BetaParts {
    /// The cell.
    pub cell: Cell,
    /// mean (β^r − β^t) over the end slots.
    pub ends: Option<Interval>,
    /// The same over the middle third.
    pub middle: Option<Interval>,
}

/// Everything a study's report says.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct StudyReport {
    /// Every claim instance in every cell.
    pub verdicts: Vec<ClaimVerdict>,
    /// Claim (c)'s parts, per cell.
    pub beta_parts: Vec<BetaParts>,
    /// The spread between starts, per cell.
    pub starts: Vec<StartSpread>,
    /// The cross-check, per run.
    pub cross_check: Vec<CrossCheckRatio>,
    /// The reported runs: the best start of every grid run.
    pub best: Vec<CaseQuantities>,
}

/// What identifies a run apart from its start.
type RunKey = (String, u64, Scheme, u32, bool);

fn run_key(q: &CaseQuantities) -> RunKey {
    (cell_name(q), q.case.replication, q.case.scheme, q.case.elements, q.case.side_constraint)
}

fn cell_of(q: &CaseQuantities) -> Cell {
    Cell {
        objective: q.case.objective,
        direct_link: q.case.direct_link,
        layout: q.case.layout.clone(),
    }
}

fn cell_name(q: &CaseQuantities) -> String {
    format!("{}|{:?}|{}", q.case.objective, q.case.direct_link, q.case.layout)
}

/// The best start of each grid run (by E; on a tie the earlier start), with every start's E.
fn best_starts(cases: &[CaseQuantities]) -> BTreeMap<RunKey, Vec<&CaseQuantities>> {
    let mut runs: BTreeMap<RunKey, Vec<&CaseQuantities>> = BTreeMap::new();
    for q in cases.iter().filter(|q| q.case.part == Part::Grid) {
        runs.entry(run_key(q)).or_default().push(q);
    }
    for starts in runs.values_mut() {
        starts.sort_by(|a, b| {
            b.rate_equivalent_bps_hz
                .total_cmp(&a.rate_equivalent_bps_hz)
                .then(a.case.start.cmp(&b.case.start))
        });
    }
    runs
}

/// The reported runs of one cell, by (replication, scheme, M, side constraint).
type CellRuns<'a> = BTreeMap<(u64, Scheme, u32, bool), &'a CaseQuantities>;

impl Study {
    /// The report of `cases` (every finished case of this study, or of its `--quick` subset).
    pub fn report(&self, cases: &[CaseQuantities]) -> StudyReport {
        let runs = best_starts(cases);
        let mut cells: Vec<(Cell, CellRuns<'_>)> = Vec::new();
        for (key, starts) in &runs {
            let best = starts[0];
            let cell = cell_of(best);
            let index = match cells.iter().position(|(c, _)| *c == cell) {
                Some(i) => i,
                None => {
                    cells.push((cell, BTreeMap::new()));
                    cells.len() - 1
                }
            };
            cells[index].1.insert((key.1, key.2, key.3, key.4), best);
        }
        let verdicts =
            cells.iter().flat_map(|(cell, runs)| self.cell_verdicts(cell, runs)).collect();
        let beta_parts = cells.iter().map(|(cell, runs)| self.beta_parts(cell, runs)).collect();
        StudyReport {
            verdicts,
            beta_parts,
            starts: self.start_spreads(&runs),
            cross_check: cross_check(cases),
            best: runs.values().map(|starts| starts[0].clone()).collect(),
        }
    }

    /// Every claim instance of one cell.
    fn cell_verdicts(&self, cell: &Cell, runs: &CellRuns<'_>) -> Vec<ClaimVerdict> {
        let g = &self.grid;
        let rules: BTreeMap<&str, (&str, crate::verdict::Rule)> =
            self.rules().into_iter().map(|(name, unit, rule)| (name, (unit, rule))).collect();
        let replications: Vec<u64> = runs
            .keys()
            .map(|k| k.0)
            .collect::<std::collections::BTreeSet<_>>()
            .into_iter()
            .collect();
        let run = |r: u64, s: Scheme, m: u32, side: bool| runs.get(&(r, s, m, side)).copied();
        let e = |r, s, m| run(r, s, m, true).map(|q| q.rate_equivalent_bps_hz);
        let mut out = Vec::new();
        let mut decide =
            |claim: &'static str, instance: String, value: &dyn Fn(u64) -> Option<f64>| {
                let (unit, rule) = rules[claim];
                let values: Vec<(u64, f64)> =
                    replications.iter().filter_map(|&r| value(r).map(|v| (r, v))).collect();
                out.push(verdict(cell, claim, instance, unit, rule, values, self.confidence));
            };
        // The M the cell's runs have (the grid's, or `--quick`'s), in increasing order.
        let elements: Vec<u32> = runs
            .keys()
            .filter(|k| k.1 != Scheme::NoSurface)
            .map(|k| k.2)
            .collect::<std::collections::BTreeSet<_>>()
            .into_iter()
            .collect();
        let (es, ms, pair) =
            (Scheme::EnergySplitting, Scheme::ModeSelection, Scheme::ConventionalRis);
        for &m in &elements {
            decide("es_over_ms", format!("M = {m}"), &|r| {
                Some(relative_gap_percent(e(r, es, m)?, e(r, ms, m)?))
            });
        }
        for &m in &elements {
            decide("ms_over_pair", format!("M = {m}"), &|r| {
                Some(relative_gap_percent(e(r, ms, m)?, e(r, pair, m)?))
            });
        }
        for s in [es, ms, pair].into_iter().filter(|s| g.schemes.contains(s)) {
            for step in elements.windows(2) {
                let (from, to) = (step[0], step[1]);
                decide("grows_with_m", format!("{s}, M {from} → {to}"), &|r| {
                    Some(relative_gap_percent(e(r, s, to)?, e(r, s, from)?))
                });
            }
        }
        let m = g.claim_elements;
        for s in [es, ms] {
            decide("closer_than_pair", s.to_string(), &|r| {
                Some(
                    run(r, pair, m, true)?.closest_approach_m
                        - run(r, s, m, true)?.closest_approach_m,
                )
            });
        }
        decide("stays_on_reflection_side", es.to_string(), &|r| {
            Some(run(r, es, m, false)?.excursion_m)
        });
        let end_slots = self.claims.beta_pattern.end_slots as usize;
        decide("beta_pattern", es.to_string(), &|r| {
            beta_contrast(run(r, es, m, true)?, end_slots).map(|(_, _, d)| d)
        });
        out
    }

    /// Claim (c)'s parts in one cell: energy splitting at `claim_elements` with the side
    /// constraint.
    fn beta_parts(&self, cell: &Cell, runs: &CellRuns<'_>) -> BetaParts {
        let end_slots = self.claims.beta_pattern.end_slots as usize;
        let m = self.grid.claim_elements;
        let parts: Vec<(f64, f64, f64)> = runs
            .iter()
            .filter(|(k, _)| k.1 == Scheme::EnergySplitting && k.2 == m && k.3)
            .filter_map(|(_, q)| beta_contrast(q, end_slots))
            .collect();
        let interval = |values: Vec<f64>| Interval::of_mean(&values, self.confidence).ok();
        BetaParts {
            cell: cell.clone(),
            ends: interval(parts.iter().map(|p| p.0).collect()),
            middle: interval(parts.iter().map(|p| p.1).collect()),
        }
    }

    fn start_spreads(&self, runs: &BTreeMap<RunKey, Vec<&CaseQuantities>>) -> Vec<StartSpread> {
        let mut spreads: Vec<StartSpread> = Vec::new();
        for starts in runs.values().filter(|s| s.len() == self.starts.len()) {
            let best = starts[0];
            let cell = cell_of(best);
            let index = match spreads.iter().position(|s| s.cell == cell) {
                Some(i) => i,
                None => {
                    spreads.push(StartSpread {
                        cell,
                        runs: 0,
                        straight_line_below: 0,
                        largest_gap_percent: 0.0,
                        mean_gap_percent: 0.0,
                        best_counts: self.starts.iter().map(|&s| (s, 0)).collect(),
                    });
                    spreads.len() - 1
                }
            };
            let spread = &mut spreads[index];
            spread.runs += 1;
            if let Some(count) = spread.best_counts.iter_mut().find(|(s, _)| *s == best.case.start)
            {
                count.1 += 1;
            }
            if let Some(line) = starts.iter().find(|q| q.case.start == Start::StraightLine) {
                let gap =
                    -relative_gap_percent(line.rate_equivalent_bps_hz, best.rate_equivalent_bps_hz);
                spread.straight_line_below += usize::from(gap > 1.0);
                spread.largest_gap_percent = spread.largest_gap_percent.max(gap);
                spread.mean_gap_percent += gap;
            }
        }
        for spread in &mut spreads {
            spread.mean_gap_percent /= spread.runs.max(1) as f64;
        }
        spreads
    }
}

/// Claim (c)'s parts for one run: mean (β^r − β^t) over the first and last `end_slots` slots,
/// the same over the middle third (slots ⌊N/3⌋ … ⌈2N/3⌉ − 1 from 0), and their difference;
/// `None` without a surface or with fewer than 2 × `end_slots` slots.
pub fn beta_contrast(run: &CaseQuantities, end_slots: usize) -> Option<(f64, f64, f64)> {
    let n = run.mean_beta_reflection.len();
    if n < 2 * end_slots || end_slots == 0 {
        return None;
    }
    let diff = |i: usize| run.mean_beta_reflection[i] - run.mean_beta_transmission[i];
    let ends: Vec<usize> = (0..end_slots).chain(n - end_slots..n).collect();
    let middle: Vec<usize> = ((n / 3)..(2 * n).div_ceil(3)).collect();
    let mean = |slots: &[usize]| slots.iter().map(|&i| diff(i)).sum::<f64>() / slots.len() as f64;
    let (e, m) = (mean(&ends), mean(&middle));
    (e.is_finite() && m.is_finite()).then_some((e, m, e - m))
}

fn verdict(
    cell: &Cell,
    claim: &'static str,
    instance: String,
    unit: &'static str,
    rule: crate::verdict::Rule,
    values: Vec<(u64, f64)>,
    confidence: f64,
) -> ClaimVerdict {
    let sample: Vec<f64> = values.iter().map(|v| v.1).collect();
    let interval = Interval::of_mean(&sample, confidence).ok();
    let verdict = interval.as_ref().map_or(Verdict::Undecided, |i| rule.decide(i));
    let no_material_difference = interval.as_ref().is_some_and(|i| i.within(rule.threshold));
    ClaimVerdict {
        cell: cell.clone(),
        claim,
        instance,
        unit,
        threshold: rule.threshold,
        direction: rule.direction,
        values,
        interval,
        verdict,
        no_material_difference,
    }
}

/// The cross-check's ratios: each cross-check run against the grid run of the same cell,
/// replication, scheme, M and start.
fn cross_check(cases: &[CaseQuantities]) -> Vec<CrossCheckRatio> {
    let key = |q: &CaseQuantities| (run_key(q), q.case.start);
    let grid: BTreeMap<_, &CaseQuantities> =
        cases.iter().filter(|q| q.case.part == Part::Grid).map(|q| (key(q), q)).collect();
    cases
        .iter()
        .filter(|q| q.case.part == Part::CrossCheck)
        .filter_map(|q| {
            let other = grid.get(&key(q))?;
            Some(CrossCheckRatio {
                cell: cell_of(q),
                replication: q.case.replication,
                scheme: q.case.scheme,
                start: q.case.start,
                ratio: other.rate_equivalent_bps_hz / q.rate_equivalent_bps_hz,
            })
        })
        .collect()
}
