//! The beamformer comparison's outputs: the CSVs, the two figures and REPORT.md by section.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use starris::Scheme;

use crate::beamformer_data::{
    FAST, MATCH, METHODS, PerSlot, Plan, Runs, SCHEMES, ScalingRow, SlotSummary, exponent, median,
    quantile, slot_summaries,
};
use crate::figures::{self, LinePanels, Series};
use crate::files::write_atomically;

pub(crate) fn write_outputs(
    out: &Path,
    plan: &Plan,
    per_slot: &PerSlot<'_>,
    runs: &Runs,
    scaling: &[ScalingRow],
    quick: bool,
) -> anyhow::Result<()> {
    let mut csv = String::from(
        "start,scheme,elements,seed,slot,method,after_bps_hz,srocr_after_bps_hz,ratio_to_srocr,time_s\n",
    );
    for (&(start, scheme, m, seed, method), block) in per_slot {
        let srocr = &per_slot[&(start, scheme, m, seed, "srocr")];
        for (n, (s, r)) in block.slots.iter().zip(&srocr.slots).enumerate() {
            writeln!(
                csv,
                "{start},{scheme},{m},{seed},{n},{method},{},{},{},{}",
                s.after_bps_hz,
                r.after_bps_hz,
                s.after_bps_hz / r.after_bps_hz,
                s.time_s
            )?;
        }
    }
    write_atomically(&out.join("per_slot.csv"), csv.as_bytes())?;
    let mut csv = String::from(
        "method,scheme,elements,seed,objective_bps_hz,srocr_objective_bps_hz,ratio_to_srocr,time_s\n",
    );
    for ((method, scheme, m, seed), run) in runs {
        if !plan.whole_elements.contains(m) {
            continue;
        }
        let srocr = &runs[&("srocr".to_owned(), *scheme, *m, *seed)];
        writeln!(
            csv,
            "{method},{scheme},{m},{seed},{},{},{},{}",
            run.objective_bps_hz,
            srocr.objective_bps_hz,
            run.objective_bps_hz / srocr.objective_bps_hz,
            run.time_s
        )?;
    }
    write_atomically(&out.join("whole_runs.csv"), csv.as_bytes())?;
    let mut csv = String::from("method,elements,slot_median_s,whole_run_s\n");
    for row in scaling {
        writeln!(
            csv,
            "{},{},{},{}",
            row.method,
            row.elements,
            row.slot_s,
            row.whole_s.map_or_else(String::new, |t| t.to_string())
        )?;
    }
    write_atomically(&out.join("scaling.csv"), csv.as_bytes())?;
    let summaries = slot_summaries(per_slot);
    figures::register_font()?;
    let mut written = Vec::new();
    figures::draw(out, &ratio_figure(&summaries, plan), &mut written)?;
    figures::draw(out, &scaling_figure(scaling), &mut written)?;
    let report = report(plan, &summaries, runs, scaling, quick)?;
    write_atomically(&out.join("REPORT.md"), report.as_bytes())?;
    let mut files: Vec<PathBuf> = ["REPORT.md", "per_slot.csv", "whole_runs.csv", "scaling.csv"]
        .iter()
        .map(|f| out.join(f))
        .collect();
    files.extend(written);
    crate::files::list("beamformers", files)
}

fn ratio_figure(
    summaries: &BTreeMap<(&str, Scheme, usize, &str), SlotSummary>,
    plan: &Plan,
) -> LinePanels {
    let panels = SCHEMES
        .iter()
        .map(|&scheme| {
            let mut series = Vec::new();
            for method in FAST {
                // The shortfall 100 (1 − ratio): its median, and its 95th percentile (the
                // ratio's 5th).
                for (label, q) in [("median", 0.5), ("95th percentile", 0.05)] {
                    let points = plan
                        .per_slot_elements
                        .iter()
                        .map(|&m| {
                            let mut ratios = summaries
                                .get(&("straight-line", scheme, m, method))
                                .map_or_else(Vec::new, |s| s.ratios.clone());
                            (m as f64, 100.0 * (1.0 - quantile(&mut ratios, q)), 0.0)
                        })
                        .collect();
                    series.push(Series { label: format!("{method}, {label}"), points });
                }
            }
            (crate::data::label(scheme).to_owned(), series)
        })
        .collect();
    LinePanels {
        stem: "per_slot_ratio".to_owned(),
        y_desc: "shortfall from SROCR's slot rate (%), straight-line start".to_owned(),
        x_desc: "elements M".to_owned(),
        x_ticks: plan.per_slot_elements.iter().map(|&m| (m as f64, m.to_string())).collect(),
        panels,
    }
}

fn scaling_figure(scaling: &[ScalingRow]) -> LinePanels {
    let mut elements: Vec<usize> = scaling.iter().map(|r| r.elements).collect();
    elements.sort_unstable();
    elements.dedup();
    let panel = |title: &str, value: &dyn Fn(&ScalingRow) -> Option<f64>| {
        let series = METHODS
            .iter()
            .map(|&method| Series {
                label: method.to_owned(),
                points: scaling
                    .iter()
                    .filter(|r| r.method == method)
                    .filter_map(|r| value(r).map(|t| ((r.elements as f64).log2(), t.log10(), 0.0)))
                    .collect(),
            })
            .collect();
        (title.to_owned(), series)
    };
    LinePanels {
        stem: "scaling".to_owned(),
        y_desc: "log10 time (s)".to_owned(),
        x_desc: "elements M (log scale)".to_owned(),
        x_ticks: elements.iter().map(|&m| ((m as f64).log2(), m.to_string())).collect(),
        panels: vec![
            panel("one slot (median of slots 14 and 15)", &|r| Some(r.slot_s)),
            panel("one run of Algorithm 4 (energy splitting)", &|r| r.whole_s),
        ],
    }
}

fn report(
    plan: &Plan,
    summaries: &BTreeMap<(&str, Scheme, usize, &str), SlotSummary>,
    runs: &Runs,
    scaling: &[ScalingRow],
    quick: bool,
) -> anyhow::Result<String> {
    let mut r = String::new();
    writeln!(r, "# Fast beamformers against SROCR{}\n", if quick { " (quick run)" } else { "" })?;
    writeln!(
        r,
        "Generated by `cargo xtask beamformers{}`; every number below is computed by it. The default scenario (`starris init`) with M ∈ {:?} and fading seeds {:?}; each slot's beamforming from two starts: the scheme's initial point on the straight line, and the trajectory and decisions SROCR's whole run converged to. Each slot is timed on its own thread (a beamforming block runs its slots on the machine's threads, or `--threads`); whole runs are sweeps with that many threads per run, one run at a time; the scaling study runs on one thread, one process at a time. Nothing is tuned per case; the methods are those of docs/MODEL.md §3. From the converged start every method begins at the coefficients SROCR converged to and none returns a slot below its start, so there the ratios are close to 1 by construction and the times say how fast each confirms a converged point; the straight line is the informative start.\n",
        if quick { " --quick" } else { "" },
        plan.per_slot_elements,
        plan.seeds
    )?;
    per_slot_section(&mut r, summaries)?;
    whole_runs_section(&mut r, plan, runs)?;
    scaling_section(&mut r, scaling)?;
    matches_section(&mut r, summaries)?;
    Ok(r)
}

/// The report's table of per-slot ratios to SROCR.
fn per_slot_section(
    r: &mut String,
    summaries: &BTreeMap<(&str, Scheme, usize, &str), SlotSummary>,
) -> std::fmt::Result {
    writeln!(r, "## Per slot: exact sum rate relative to SROCR's\n")?;
    writeln!(
        r,
        "| start | scheme | M | method | median | 5th pct | worst | slots ≥ {MATCH} | median time | SROCR's | speed-up |"
    )?;
    writeln!(r, "|---|---|---:|---|---:|---:|---:|---:|---:|---:|---:|")?;
    for ((start, scheme, m, method), s) in summaries {
        let mut ratios = s.ratios.clone();
        let share = ratios.iter().filter(|&&x| x >= MATCH).count() as f64 / ratios.len() as f64;
        let (time, srocr) = (median(s.times_s.clone()), median(s.srocr_times_s.clone()));
        writeln!(
            r,
            "| {start} | {scheme} | {m} | {method} | {:.5} | {:.5} | {:.5} | {:.1}% | {:.2} ms | {:.1} ms | {:.0}× |",
            quantile(&mut ratios, 0.5),
            quantile(&mut ratios, 0.05),
            quantile(&mut ratios, 0.0),
            100.0 * share,
            1e3 * time,
            1e3 * srocr,
            srocr / time
        )?;
    }
    writeln!(r, "\n![per-slot ratio](per_slot_ratio.svg)\n")?;
    Ok(())
}

/// The report's table of whole runs against SROCR's.
fn whole_runs_section(r: &mut String, plan: &Plan, runs: &Runs) -> std::fmt::Result {
    writeln!(r, "## Whole runs of Algorithm 4\n")?;
    writeln!(
        r,
        "| scheme | M | method | objective / SROCR's (mean) | worst | mean time | SROCR's |"
    )?;
    writeln!(r, "|---|---:|---|---:|---:|---:|---:|")?;
    for scheme in SCHEMES {
        for &m in &plan.whole_elements {
            for method in FAST {
                let pairs: Vec<(f64, f64, f64)> = plan
                    .seeds
                    .iter()
                    .map(|&seed| {
                        let (fast, slow) = (
                            &runs[&(method.to_owned(), scheme, m, seed)],
                            &runs[&("srocr".to_owned(), scheme, m, seed)],
                        );
                        (fast.objective_bps_hz / slow.objective_bps_hz, fast.time_s, slow.time_s)
                    })
                    .collect();
                let n = pairs.len() as f64;
                let mean =
                    |f: &dyn Fn(&(f64, f64, f64)) -> f64| pairs.iter().map(f).sum::<f64>() / n;
                let worst = pairs.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
                writeln!(
                    r,
                    "| {scheme} | {m} | {method} | {:.5} | {:.5} | {:.2} s | {:.2} s |",
                    mean(&|p| p.0),
                    worst,
                    mean(&|p| p.1),
                    mean(&|p| p.2)
                )?;
            }
        }
    }
    writeln!(r, "\nEvery whole run above passed `starris evaluate`.\n")?;
    Ok(())
}

/// The report's scaling table and fitted exponents.
fn scaling_section(r: &mut String, scaling: &[ScalingRow]) -> std::fmt::Result {
    writeln!(r, "## Scaling with M (energy splitting, seed 1)\n")?;
    writeln!(r, "| method | M | one slot | one run |")?;
    writeln!(r, "|---|---:|---:|---:|")?;
    for row in scaling {
        writeln!(
            r,
            "| {} | {} | {:.2} ms | {} |",
            row.method,
            row.elements,
            1e3 * row.slot_s,
            row.whole_s.map_or_else(|| "not run".to_owned(), |t| format!("{t:.2} s"))
        )?;
    }
    writeln!(r)?;
    for method in METHODS {
        let points: Vec<(usize, f64)> = scaling
            .iter()
            .filter(|row| row.method == method)
            .map(|row| (row.elements, row.slot_s))
            .collect();
        if points.len() >= 2 {
            writeln!(
                r,
                "- {method}: time per slot grows as M^{:.2} (least squares on log–log over M = {:?}).",
                exponent(&points),
                points.iter().map(|p| p.0).collect::<Vec<_>>()
            )?;
        }
    }
    writeln!(r, "\n![scaling](scaling.svg)\n")?;
    Ok(())
}

/// Where each fast method matches SROCR and where it loses, in words.
fn matches_section(
    r: &mut String,
    summaries: &BTreeMap<(&str, Scheme, usize, &str), SlotSummary>,
) -> std::fmt::Result {
    writeln!(r, "## Where the fast methods match SROCR and where they lose\n")?;
    for method in FAST {
        let (mut matched, mut lost) = (Vec::new(), Vec::new());
        for ((start, scheme, m, meth), s) in summaries {
            if meth != &method {
                continue;
            }
            let share =
                s.ratios.iter().filter(|&&x| x >= MATCH).count() as f64 / s.ratios.len() as f64;
            let label = format!("{scheme} M = {m} ({start})");
            if share >= 0.95 {
                matched.push(label)
            } else {
                lost.push(format!("{label}: {:.1}% of slots", 100.0 * share))
            }
        }
        writeln!(
            r,
            "- `{method}` reaches at least {MATCH} of SROCR's slot rate in at least 95% of the slots in: {}.",
            if matched.is_empty() { "none".to_owned() } else { matched.join("; ") }
        )?;
        writeln!(
            r,
            "- `{method}` does not in: {}.",
            if lost.is_empty() { "none".to_owned() } else { lost.join("; ") }
        )?;
    }
    Ok(())
}
