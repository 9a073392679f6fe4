//! The beamformer comparison's data: the grid (fixed before any result was seen, issue 21), what
//! is kept of each beamforming block and whole run, the per-slot summaries against SROCR, the
//! statistics, and the CSVs read back for a report-only rewrite.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::Context;
use serde::Deserialize;
use starris::Scheme;

pub(crate) const METHODS: [&str; 3] = ["srocr", "aligned", "gradient"];
pub(crate) const FAST: [&str; 2] = ["aligned", "gradient"];
pub(crate) const SCHEMES: [Scheme; 3] =
    [Scheme::EnergySplitting, Scheme::ModeSelection, Scheme::ConventionalRis];
/// The slots timed in the scaling study (the middle of the flight, each from its own start).
pub(crate) const SCALING_SLOTS: [&str; 2] = ["14", "15"];
/// A method's per-slot rate counts as matching SROCR's from this fraction of it.
pub(crate) const MATCH: f64 = 0.999;

/// The grid, fixed before any result is seen (issue 21).
pub(crate) struct Plan {
    pub(crate) per_slot_elements: Vec<usize>,
    pub(crate) seeds: Vec<u64>,
    pub(crate) whole_elements: Vec<usize>,
    pub(crate) scaling_elements: Vec<usize>,
    /// SROCR's scaling stops after the first M whose slot takes longer than this…
    pub(crate) srocr_slot_limit_s: f64,
    /// … or at this M.
    pub(crate) srocr_scaling_max: usize,
    /// Whole SROCR runs in the scaling study up to this M.
    pub(crate) srocr_whole_max: usize,
}

impl Plan {
    pub(crate) fn new(quick: bool) -> Plan {
        if quick {
            Plan {
                per_slot_elements: vec![10, 40],
                seeds: vec![1],
                whole_elements: vec![10],
                scaling_elements: vec![16, 64, 256, 1024],
                srocr_slot_limit_s: 60.0,
                srocr_scaling_max: 64,
                srocr_whole_max: 16,
            }
        } else {
            Plan {
                per_slot_elements: vec![10, 20, 30, 40, 50],
                seeds: (1..=5).collect(),
                whole_elements: vec![10, 30, 50],
                scaling_elements: vec![16, 32, 64, 128, 256, 512, 1024],
                srocr_slot_limit_s: 60.0,
                srocr_scaling_max: 1024,
                srocr_whole_max: 64,
            }
        }
    }
}

/// `starris beamform --json` as this task reads it.
#[derive(Debug, Clone, Deserialize)]
pub(crate) struct Beamformed {
    pub(crate) slots: Vec<BeamformedSlot>,
}

#[derive(Debug, Clone, Deserialize)]
pub(crate) struct BeamformedSlot {
    pub(crate) after_bps_hz: f64,
    pub(crate) time_s: f64,
}

/// One row of the scaling study: a method at M, per-slot median and whole-run times.
pub(crate) struct ScalingRow {
    pub(crate) method: &'static str,
    pub(crate) elements: usize,
    pub(crate) slot_s: f64,
    pub(crate) whole_s: Option<f64>,
}

pub(crate) fn median(mut values: Vec<f64>) -> f64 {
    quantile(&mut values, 0.5)
}

/// The q-quantile by linear interpolation between order statistics (NaN when empty).
pub(crate) fn quantile(values: &mut [f64], q: f64) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    values.sort_by(f64::total_cmp);
    let position = q * (values.len() - 1) as f64;
    let (low, high) = (position.floor() as usize, position.ceil() as usize);
    values[low] + (values[high] - values[low]) * (position - low as f64)
}

/// The least-squares slope of log time against log M: the fitted exponent.
pub(crate) fn exponent(points: &[(usize, f64)]) -> f64 {
    let xy: Vec<(f64, f64)> = points.iter().map(|&(m, t)| ((m as f64).ln(), t.ln())).collect();
    let n = xy.len() as f64;
    let (mx, my) =
        (xy.iter().map(|p| p.0).sum::<f64>() / n, xy.iter().map(|p| p.1).sum::<f64>() / n);
    let sxy: f64 = xy.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = xy.iter().map(|p| (p.0 - mx).powi(2)).sum();
    sxy / sxx
}

pub(crate) type PerSlot<'a> = BTreeMap<(&'a str, Scheme, usize, u64, &'a str), Beamformed>;
pub(crate) type Runs = BTreeMap<(String, Scheme, usize, u64), WholeRun>;

/// What the report reads of a whole run.
pub(crate) struct WholeRun {
    pub(crate) objective_bps_hz: f64,
    pub(crate) time_s: f64,
}

/// Per (start, scheme, M) and fast method: the per-slot ratios to SROCR and times.
pub(crate) struct SlotSummary {
    pub(crate) ratios: Vec<f64>,
    pub(crate) times_s: Vec<f64>,
    pub(crate) srocr_times_s: Vec<f64>,
}

pub(crate) fn slot_summaries<'a>(
    per_slot: &PerSlot<'a>,
) -> BTreeMap<(&'a str, Scheme, usize, &'a str), SlotSummary> {
    let mut summaries = BTreeMap::new();
    for (&(start, scheme, m, seed, method), block) in per_slot {
        if method == "srocr" {
            continue;
        }
        let srocr = &per_slot[&(start, scheme, m, seed, "srocr")];
        let entry = summaries.entry((start, scheme, m, method)).or_insert_with(|| SlotSummary {
            ratios: Vec::new(),
            times_s: Vec::new(),
            srocr_times_s: Vec::new(),
        });
        for (fast, slow) in block.slots.iter().zip(&srocr.slots) {
            entry.ratios.push(fast.after_bps_hz / slow.after_bps_hz);
            entry.times_s.push(fast.time_s);
            entry.srocr_times_s.push(slow.time_s);
        }
    }
    summaries
}

/// The CSVs a run left in `out`, read back: the per-slot blocks, the whole runs, the scaling rows.
pub(crate) fn read_outputs(
    out: &Path,
) -> anyhow::Result<(PerSlot<'static>, Runs, Vec<ScalingRow>)> {
    let read = |name: &str| -> anyhow::Result<Vec<Vec<String>>> {
        let path = out.join(name);
        let text = std::fs::read_to_string(&path)
            .with_context(|| format!("reading {}", path.display()))?;
        Ok(text.lines().skip(1).map(|l| l.split(',').map(str::to_owned).collect()).collect())
    };
    let known = |names: &[&'static str], name: &str| -> anyhow::Result<&'static str> {
        names.iter().copied().find(|n| *n == name).with_context(|| format!("unknown name {name}"))
    };
    let mut per_slot: PerSlot<'static> = BTreeMap::new();
    for row in read("per_slot.csv")? {
        let key = (
            known(&["straight-line", "converged"], &row[0])?,
            row[1].parse::<Scheme>()?,
            row[2].parse()?,
            row[3].parse()?,
            known(&METHODS, &row[5])?,
        );
        let slot = BeamformedSlot { after_bps_hz: row[6].parse()?, time_s: row[9].parse()? };
        per_slot.entry(key).or_insert_with(|| Beamformed { slots: Vec::new() }).slots.push(slot);
    }
    let mut runs: Runs = BTreeMap::new();
    for row in read("whole_runs.csv")? {
        let run = WholeRun { objective_bps_hz: row[4].parse()?, time_s: row[7].parse()? };
        runs.insert((row[0].clone(), row[1].parse()?, row[2].parse()?, row[3].parse()?), run);
    }
    let scaling = read("scaling.csv")?
        .iter()
        .map(|row| {
            Ok(ScalingRow {
                method: known(&METHODS, &row[0])?,
                elements: row[1].parse()?,
                slot_s: row[2].parse()?,
                whole_s: if row[3].is_empty() { None } else { Some(row[3].parse()?) },
            })
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    Ok((per_slot, runs, scaling))
}
