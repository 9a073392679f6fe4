//! `starris merge --summary`: the merged runs as the table a paper takes, one row per scheme and
//! grid point over the seeds: n, mean, the 95% Student-t interval, least and greatest, of the
//! average sum rate and of the objective (CSV and Markdown).

use std::fmt::Write as _;

use starris_study::Interval;

/// What the summary reads of one merged run.
pub(crate) struct SummaryInput {
    /// The scheme.
    pub(crate) scheme: String,
    /// The run's grid values as table cells, in the grid's order.
    pub(crate) point: Vec<String>,
    /// Σ_n Σ_k R_kn / N.
    pub(crate) average_sum_rate_bps_hz: f64,
    /// The run's objective.
    pub(crate) objective_bps_hz: f64,
}

/// One metric over a group: n, mean, interval ends, least, greatest.
struct Spread {
    n: usize,
    mean: f64,
    low: f64,
    high: f64,
    least: f64,
    greatest: f64,
}

fn spread(values: &[f64]) -> Spread {
    let n = values.len();
    let mean = values.iter().sum::<f64>() / n.max(1) as f64;
    let (low, high) =
        Interval::of_mean(values, 0.95).map_or((f64::NAN, f64::NAN), |i| (i.low, i.high));
    let least = values.iter().copied().fold(f64::INFINITY, f64::min);
    let greatest = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    Spread { n, mean, low, high, least, greatest }
}

/// The groups of `runs` (scheme and grid point, in first-seen order) with their metrics.
fn groups(runs: &[SummaryInput]) -> Vec<(&str, &[String], Spread, Spread)> {
    let mut keys: Vec<(&str, &[String])> = Vec::new();
    for r in runs {
        let key = (r.scheme.as_str(), r.point.as_slice());
        if !keys.contains(&key) {
            keys.push(key);
        }
    }
    keys.into_iter()
        .map(|(scheme, point)| {
            let of = runs.iter().filter(|r| r.scheme == scheme && r.point == point);
            let rates: Vec<f64> = of.clone().map(|r| r.average_sum_rate_bps_hz).collect();
            let objectives: Vec<f64> = of.map(|r| r.objective_bps_hz).collect();
            (scheme, point, spread(&rates), spread(&objectives))
        })
        .collect()
}

/// `summary.csv` and `summary.md` of `runs` over the grid paths `grid`.
pub(crate) fn tables(grid: &[String], runs: &[SummaryInput]) -> (String, String) {
    let mut csv = String::from("scheme");
    let mut md = String::from("| scheme |");
    for path in grid {
        let _ = write!(csv, ",{path}");
        let _ = write!(md, " {path} |");
    }
    csv += ",n";
    for metric in ["average_sum_rate_bps_hz", "objective_bps_hz"] {
        for part in ["mean", "low", "high", "min", "max"] {
            let _ = write!(csv, ",{metric}_{part}");
        }
    }
    csv += "\n";
    md += " n | average sum rate, bit/s/Hz: mean [95% interval] (min – max) | objective: mean [95% interval] (min – max) |\n|---|";
    md += &"---|".repeat(grid.len() + 3);
    md += "\n";
    for (scheme, point, rate, objective) in groups(runs) {
        let _ = write!(csv, "{scheme}");
        let _ = write!(md, "| {scheme} |");
        for cell in point {
            let _ = write!(csv, ",{cell}");
            let _ = write!(md, " {cell} |");
        }
        let _ = write!(csv, ",{}", rate.n);
        for s in [&rate, &objective] {
            let _ = write!(csv, ",{},{},{},{},{}", s.mean, s.low, s.high, s.least, s.greatest);
        }
        csv += "\n";
        let text = |s: &Spread| {
            let interval = if s.low.is_finite() {
                format!("[{:.4}, {:.4}]", s.low, s.high)
            } else {
                "[—]".to_owned()
            };
            format!("{:.4} {interval} ({:.4} – {:.4})", s.mean, s.least, s.greatest)
        };
        let _ = writeln!(md, " {} | {} | {} |", rate.n, text(&rate), text(&objective));
    }
    (csv, md)
}
