//! A study report as files: the verdicts, the reported runs' quantities, claim (c)'s β per
//! slot, the starts and the cross-check as CSV (full precision, so that every verdict can be
//! recomputed from them), and REPORT.md.

use std::fmt::Write as _;

use starris::Scheme;

use crate::cases::Cell;
use crate::report::{ClaimVerdict, StudyReport};
use crate::study::{DirectLink, Study};
use crate::verdict::{Direction, Interval, Verdict};

fn link_text(link: DirectLink) -> String {
    match link {
        DirectLink::LossDb(loss) => format!("{loss}"),
        DirectLink::Absent(_) => "none".to_owned(),
    }
}

fn cell_columns(cell: &Cell) -> String {
    format!("{},{},{}", cell.objective, link_text(cell.direct_link), cell.layout)
}

fn direction_text(direction: Direction) -> &'static str {
    match direction {
        Direction::Above => "above",
        Direction::Below => "below",
    }
}

impl StudyReport {
    /// `verdicts.csv`: one row per claim instance and cell.
    pub fn verdicts_csv(&self) -> String {
        let mut csv = String::from(
            "claim,instance,objective,direct_link,layout,unit,direction,threshold,replications,\
             mean,low,high,verdict,no_material_difference\n",
        );
        for v in &self.verdicts {
            let (mean, low, high) =
                v.interval.map_or((f64::NAN, f64::NAN, f64::NAN), |i| (i.mean, i.low, i.high));
            let _ = writeln!(
                csv,
                "{},\"{}\",{},{},{},{},{},{mean},{low},{high},{},{}",
                v.claim,
                v.instance,
                cell_columns(&v.cell),
                v.unit,
                direction_text(v.direction),
                v.threshold,
                v.values.len(),
                v.verdict.label(),
                v.no_material_difference
            );
        }
        csv
    }

    /// `quantities.csv`: every reported run (the best start of each grid run).
    pub fn quantities_csv(&self) -> String {
        let mut csv = String::from(
            "objective,direct_link,layout,replication,scheme,elements,side_constraint,start,\
             beamformer,rate_equivalent_bps_hz,closest_approach_m,excursion_m\n",
        );
        for q in &self.best {
            let cell = q.case.cell();
            let _ = writeln!(
                csv,
                "{},{},{},{},{},{},{},{},{},{}",
                cell_columns(&cell),
                q.case.replication,
                q.case.scheme,
                q.case.elements,
                q.case.side_constraint,
                q.case.start,
                q.case.beamformer,
                q.rate_equivalent_bps_hz,
                q.closest_approach_m,
                q.excursion_m
            );
        }
        csv
    }

    /// `beta.csv`: the mean β per side and slot of every reported energy-splitting run with the
    /// side constraint (claim (c)'s data, every replication).
    pub fn beta_csv(&self) -> String {
        let mut csv = String::from(
            "objective,direct_link,layout,replication,elements,slot,mean_beta_reflection,\
             mean_beta_transmission\n",
        );
        let runs = self
            .best
            .iter()
            .filter(|q| q.case.scheme == Scheme::EnergySplitting && q.case.side_constraint);
        for q in runs {
            let cell = q.case.cell();
            for (n, (r, t)) in
                q.mean_beta_reflection.iter().zip(&q.mean_beta_transmission).enumerate()
            {
                let _ = writeln!(
                    csv,
                    "{},{},{},{},{r},{t}",
                    cell_columns(&cell),
                    q.case.replication,
                    q.case.elements,
                    n + 1
                );
            }
        }
        csv
    }

    /// `starts.csv`: per cell, how the straight-line start compares with the best.
    pub fn starts_csv(&self) -> String {
        let mut csv = String::from(
            "objective,direct_link,layout,runs,straight_line_below_1_percent,largest_gap_percent,\
             mean_gap_percent,best_counts\n",
        );
        for s in &self.starts {
            let counts: Vec<String> =
                s.best_counts.iter().map(|(st, n)| format!("{st} {n}")).collect();
            let _ = writeln!(
                csv,
                "{},{},{},{},{},\"{}\"",
                cell_columns(&s.cell),
                s.runs,
                s.straight_line_below,
                s.largest_gap_percent,
                s.mean_gap_percent,
                counts.join("; ")
            );
        }
        csv
    }

    /// `cross_check.csv`: E with the grid's beamformer over E with the cross-check's, per run.
    pub fn cross_check_csv(&self) -> String {
        let mut csv = String::from("objective,direct_link,layout,replication,scheme,start,ratio\n");
        for c in &self.cross_check {
            let _ = writeln!(
                csv,
                "{},{},{},{},{}",
                cell_columns(&c.cell),
                c.replication,
                c.scheme,
                c.start,
                c.ratio
            );
        }
        csv
    }

    /// REPORT.md: per objective, a table of claim instance × cell with the verdict and its
    /// interval; a sentence per claim counting where it holds; the starts and the cross-check.
    pub fn markdown(&self, study: &Study) -> String {
        let mut md = format!("# {}\n\n", study.title);
        let _ = writeln!(
            md,
            "Every verdict is the {}% Student-t interval of the claim's mean paired quantity over \
             the replications against the practical threshold declared in the study file \
             (docs/MODEL.md §7): **holds** when the interval lies wholly on the claimed side, \
             **does not hold** when it lies wholly on the other (\"no material difference\" when \
             within ± the threshold), *undecided* when it contains the threshold. Each entry: \
             verdict, mean [low, high], replications.\n",
            study.confidence * 100.0
        );
        md += &self.claim_sentences(study);
        for objective in &study.grid.objectives {
            let rows: Vec<&ClaimVerdict> =
                self.verdicts.iter().filter(|v| v.cell.objective == *objective).collect();
            if rows.is_empty() {
                continue;
            }
            let _ = writeln!(md, "## Objective: {objective}\n");
            md += &verdict_table(&rows);
        }
        md += &self.beta_parts_section();
        md += &self.starts_section();
        md += &self.cross_check_section(study);
        md
    }

    fn claim_sentences(&self, study: &Study) -> String {
        let mut md = String::from("## The claims in one sentence each\n\n");
        for (claim, unit, rule) in study.rules() {
            let of: Vec<&ClaimVerdict> =
                self.verdicts.iter().filter(|v| v.claim == claim).collect();
            let count = |verdict| of.iter().filter(|v| v.verdict == verdict).count();
            let flat = of
                .iter()
                .filter(|v| v.verdict == Verdict::DoesNotHold && v.no_material_difference)
                .count();
            let holds_in: Vec<String> = of
                .iter()
                .filter(|v| v.verdict == Verdict::Holds)
                .map(|v| {
                    format!(
                        "{}, L = {}, {}, {}",
                        v.cell.objective,
                        link_text(v.cell.direct_link),
                        v.cell.layout,
                        v.instance
                    )
                })
                .collect();
            let _ = write!(
                md,
                "- **{claim}** ({} {} {unit}): holds in {} of {} instances, does not hold in {} \
                 ({flat} of them no material difference), undecided in {}.",
                direction_text(rule.direction),
                rule.threshold,
                count(Verdict::Holds),
                of.len(),
                count(Verdict::DoesNotHold),
                count(Verdict::Undecided)
            );
            if holds_in.is_empty() {
                md += " It holds nowhere.\n";
            } else {
                let _ = writeln!(md, " It holds in: {}.", holds_in.join("; "));
            }
        }
        md + "\n"
    }

    fn beta_parts_section(&self) -> String {
        let mut md = String::from(
            "## Claim (c) in parts\n\nEnergy splitting: mean (β^r − β^t) over the end slots and \
             over the middle third, each with its interval (no verdict; the claim is their \
             difference).\n\n| objective | L (dB) | layout | ends | middle third |\n|---|---|---|---|---|\n",
        );
        let text = |i: Option<Interval>| {
            i.map_or("—".to_owned(), |i| format!("{:.3} [{:.3}, {:.3}]", i.mean, i.low, i.high))
        };
        for p in &self.beta_parts {
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {} |",
                p.cell.objective,
                link_text(p.cell.direct_link),
                p.cell.layout,
                text(p.ends),
                text(p.middle)
            );
        }
        md + "\n"
    }

    fn starts_section(&self) -> String {
        let mut md = String::from(
            "## Starts\n\nPer cell: runs with every start finished, how many of them end more \
             than 1 % lower from the straight line than from the best start, the largest and \
             the mean gap, and how often each start is the best.\n\n\
             | objective | L (dB) | layout | runs | straight line > 1 % lower | largest gap % | mean gap % | best |\n\
             |---|---|---|---|---|---|---|---|\n",
        );
        for s in &self.starts {
            let counts: Vec<String> =
                s.best_counts.iter().map(|(st, n)| format!("{st} {n}")).collect();
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {} | {:.2} | {:.2} | {} |",
                s.cell.objective,
                link_text(s.cell.direct_link),
                s.cell.layout,
                s.runs,
                s.straight_line_below,
                s.largest_gap_percent,
                s.mean_gap_percent,
                counts.join(", ")
            );
        }
        md + "\n"
    }

    fn cross_check_section(&self, study: &Study) -> String {
        let mut md = format!(
            "## Cross-check: {} against {}\n\nE with {} over E with {}, per objective and direct \
             link: mean, least and greatest ratio over the runs.\n\n\
             | objective | L (dB) | runs | mean | least | greatest |\n|---|---|---|---|---|---|\n",
            study.beamformer.name(),
            study.cross_check.beamformer.name(),
            study.beamformer.name(),
            study.cross_check.beamformer.name()
        );
        let mut groups: Vec<(String, String, Vec<f64>)> = Vec::new();
        for c in &self.cross_check {
            let (o, l) = (c.cell.objective.to_string(), link_text(c.cell.direct_link));
            match groups.iter_mut().find(|g| g.0 == o && g.1 == l) {
                Some(g) => g.2.push(c.ratio),
                None => groups.push((o, l, vec![c.ratio])),
            }
        }
        for (o, l, ratios) in groups {
            let mean = ratios.iter().sum::<f64>() / ratios.len() as f64;
            let least = ratios.iter().copied().fold(f64::INFINITY, f64::min);
            let greatest = ratios.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let _ = writeln!(
                md,
                "| {o} | {l} | {} | {mean:.4} | {least:.4} | {greatest:.4} |",
                ratios.len()
            );
        }
        md + "\n"
    }
}

/// A claim instance × cell table of one objective's verdicts.
fn verdict_table(rows: &[&ClaimVerdict]) -> String {
    let mut cells: Vec<&Cell> = Vec::new();
    let mut instances: Vec<(&str, &str)> = Vec::new();
    for v in rows {
        if !cells.contains(&&v.cell) {
            cells.push(&v.cell);
        }
        if !instances.contains(&(v.claim, v.instance.as_str())) {
            instances.push((v.claim, &v.instance));
        }
    }
    let mut md = String::from("| claim | instance |");
    for c in &cells {
        let _ = write!(md, " L = {}, {} |", link_text(c.direct_link), c.layout);
    }
    md += "\n|---|---|";
    md += &"---|".repeat(cells.len());
    md += "\n";
    for (claim, instance) in instances {
        let _ = write!(md, "| {claim} | {instance} |");
        for c in &cells {
            let entry =
                rows.iter().find(|v| v.claim == claim && v.instance == instance && v.cell == **c);
            let text = entry.map_or("—".to_owned(), |v| entry_text(v));
            let _ = write!(md, " {text} |");
        }
        md += "\n";
    }
    md + "\n"
}

fn entry_text(v: &ClaimVerdict) -> String {
    let verdict = match v.verdict {
        Verdict::Holds => "**holds**".to_owned(),
        Verdict::DoesNotHold if v.no_material_difference => {
            "**does not hold** (no material difference)".to_owned()
        }
        Verdict::DoesNotHold => "**does not hold**".to_owned(),
        Verdict::Undecided => "*undecided*".to_owned(),
    };
    match v.interval {
        Some(i) => format!(
            "{verdict} {:.3} [{:.3}, {:.3}] {}, n = {}",
            i.mean, i.low, i.high, v.unit, i.replications
        ),
        None => format!("{verdict} (n = {})", v.values.len()),
    }
}
