//! The regime study's REPORT.md, section by section, and its tables as CSV.

use std::fmt::Write as _;

use starris::{RunResult, Scheme, Termination};

use crate::claims::holds;
use crate::data::{
    FIG2A_SCHEMES, FIGURE_ELEMENTS, Verdict, closest_approach_m, csv_text, label, threads_text,
};
use crate::regime_data::{CLAIM_TITLES, RegimePlan, RegimeRuns, claim_list};

/// Every run, one row each.
pub(crate) fn runs_csv(measured: &[RegimeRuns]) -> String {
    let mut csv = String::from(
        "direct_link_loss_db,direct_link,coherence,scheme,elements,seed,objective_bps_hz,\
         average_sum_rate_bps_hz,hand_made_bps_hz,closest_approach_m,status,outer_iterations,\
         time_s\n",
    );
    for m in measured {
        for r in m.runs.runs() {
            let check = m.checks.iter().find(|c| {
                c.scheme == r.scheme
                    && c.elements == r.scenario.surface.elements
                    && c.seed == r.scenario.seed
            });
            let _ = writeln!(
                csv,
                "{},{},{},{},{},{},{},{},{},{},{:?},{},{}",
                m.regime.loss_db.unwrap_or(0.0),
                m.regime.loss_db.is_some(),
                m.regime.coherence_name(),
                r.scheme,
                r.scenario.surface.elements,
                r.scenario.seed,
                r.objective_bps_hz,
                r.average_sum_rate_bps_hz,
                check.map_or(String::new(), |c| c.hand_made_bps_hz.to_string()),
                closest_approach_m(r, r.scenario.surface.position_m),
                r.status,
                r.outer_iterations,
                r.timings.total_s
            );
        }
    }
    csv
}

/// One row per regime: each claim's verdict and deciding number.
pub(crate) fn claims_csv(measured: &[RegimeRuns]) -> String {
    let mut csv = String::from("regime,claim,holds,deciding\n");
    for m in measured {
        for (name, verdict) in claim_list(&m.summary.claims) {
            let _ = writeln!(
                csv,
                "{},{name},{},{}",
                csv_text(&m.summary.label),
                verdict.is_some_and(|v| v.holds),
                csv_text(verdict.map_or("not decided", |v| v.short.as_str()))
            );
        }
    }
    csv
}

pub(crate) struct ReportInput<'a> {
    pub(crate) plan: &'a RegimePlan,
    pub(crate) measured: &'a [RegimeRuns],
    pub(crate) elements: &'a [usize],
    pub(crate) seeds: &'a [u64],
    pub(crate) build_s: f64,
    pub(crate) compute_s: f64,
    pub(crate) computed: usize,
    pub(crate) total_s: f64,
}

fn cell(verdict: Option<&Verdict>) -> String {
    match verdict {
        Some(v) => format!("{} ({})", if v.holds { "holds" } else { "does not hold" }, v.short),
        None => "not decided (one M)".to_owned(),
    }
}

pub(crate) fn report(input: &ReportInput<'_>) -> String {
    let mut out = String::new();
    header_section(&mut out, input);
    claims_section(&mut out, input);
    no_link_section(&mut out, input);
    hand_made_section(&mut out, input);
    rate_section(&mut out, input);
    approach_section(&mut out, input);
    figures_section(&mut out);
    full_section(&mut out, input);
    convergence_section(&mut out, input);
    out
}

/// The report's title and how it was made.
fn header_section(out: &mut String, input: &ReportInput<'_>) {
    let command =
        if input.plan.quick { "cargo xtask regimes --quick" } else { "cargo xtask regimes" };
    let _ = writeln!(
        out,
        "# Where the letter's effects appear: the regime study\n\nWritten by `{command}` ({} per \
         case). The grid was fixed before any of its results were seen (MODEL.md \
         §7): direct-link loss L and the fading's coherence as below, the schemes of Fig. 2(a), \
         M ∈ {:?}, fading seeds {:?}; everything else is the default scenario (MODEL.md §1). \
         Every point of the grid is reported. Each claim is decided by the same code as \
         `results/paper/REPORT.md`'s (xtask/src/claims.rs); Fig. 2(b) and 2(c) use M = 40 and \
         seed {} for the figures. Every result passed `starris evaluate` (`starris merge` \
         re-evaluates each and fails otherwise).\n",
        threads_text(input.plan.threads),
        input.elements,
        input.seeds,
        input.seeds[0]
    );
}

/// The verdict table by regime, and where each claim holds.
fn claims_section(out: &mut String, input: &ReportInput<'_>) {
    out.push_str("## Claims by regime\n\n| regime | surface's share at M = 40 |");
    for t in CLAIM_TITLES {
        let _ = write!(out, " {t} |");
    }
    out.push_str("\n|---|---|");
    out.push_str(&"---|".repeat(CLAIM_TITLES.len()));
    out.push('\n');
    for m in input.measured {
        let s = &m.summary;
        let _ = write!(out, "| {} | {:.1}% |", s.label, s.surface_share_pct);
        for (_, verdict) in claim_list(&s.claims) {
            let _ = write!(out, " {} |", cell(verdict));
        }
        out.push('\n');
    }
    out.push_str(
        "\nThe surface's share is (ES − no surface) / ES of the average sum rate, mean over the \
         seeds. \"(b) stays on reflection side\" holds by construction: the default scenario \
         constrains x_n ≥ x_R.\n",
    );
    out.push_str("\n## Where each claim appears\n\n");
    for (i, title) in CLAIM_TITLES.iter().enumerate() {
        let (holding, failing): (Vec<&RegimeRuns>, Vec<&RegimeRuns>) = input
            .measured
            .iter()
            .partition(|m| claim_list(&m.summary.claims)[i].1.is_some_and(|v| v.holds));
        let names = |list: &[&RegimeRuns]| {
            if list.is_empty() {
                "none".to_owned()
            } else {
                list.iter().map(|m| m.summary.label.clone()).collect::<Vec<_>>().join("; ")
            }
        };
        let _ = writeln!(
            out,
            "- **{title}** holds in {} of {} regimes: {}. It does not hold in: {}.",
            holding.len(),
            input.measured.len(),
            names(&holding),
            names(&failing)
        );
    }
}

/// Without direct links the fading does not enter the model (MODEL.md §7): the seeds and
/// the coherences must give identical runs.
fn no_link_section(out: &mut String, input: &ReportInput<'_>) {
    let no_link: Vec<&RegimeRuns> =
        input.measured.iter().filter(|m| m.regime.loss_db.is_none()).collect();
    if !no_link.is_empty() {
        let mut identical = true;
        let mut compared = 0;
        for scheme in FIG2A_SCHEMES {
            for &m in input.elements {
                let objectives: Vec<f64> = no_link
                    .iter()
                    .flat_map(|r| {
                        input.seeds.iter().filter_map(move |&s| r.runs.find(scheme, m, s))
                    })
                    .map(|r| r.objective_bps_hz)
                    .collect();
                compared += objectives.len();
                identical &= objectives.windows(2).all(|w| w[0].to_bits() == w[1].to_bits());
            }
        }
        let _ = writeln!(
            out,
            "\nWithout direct links the fading does not enter the model, so every seed and \
             coherence must give the same run: the {compared} runs without direct links have \
             bit-identical objectives per scheme and M: {}.",
            holds(identical)
        );
    }
}

/// The optimiser against the hand-made solution, regime by regime.
fn hand_made_section(out: &mut String, input: &ReportInput<'_>) {
    out.push_str("\n## The optimiser against the hand-made solution\n\n");
    let _ = writeln!(
        out,
        "Every run with a surface is compared with the hand-made solution of its scheme \
         (`starris::hand_made`: fly at full speed to 0.5 m beside the surface, hover, leave; per \
         slot each side co-phased to one of its users, the best of a few amplitude patterns; \
         equal powers):\n"
    );
    out.push_str(
        "| regime | runs at or above hand-made | worst optimiser / hand-made |\n|---|---|---|\n",
    );
    let mut all_pass = true;
    for m in input.measured {
        let s = &m.summary;
        all_pass &= s.hand_made_passed == s.hand_made_total;
        let _ = writeln!(
            out,
            "| {} | {} of {} | {:.4} |",
            s.label, s.hand_made_passed, s.hand_made_total, s.hand_made_worst_ratio
        );
    }
    let _ = writeln!(out, "\nEvery run at or above its hand-made solution: {}.", holds(all_pass));
    for m in input.measured {
        for c in m.checks.iter().filter(|c| c.optimiser_bps_hz < c.hand_made_bps_hz) {
            let _ = writeln!(
                out,
                "- below: {}, {}, M = {}, seed {}: {:.4} < {:.4} bit/s/Hz",
                m.summary.label,
                label(c.scheme),
                c.elements,
                c.seed,
                c.optimiser_bps_hz,
                c.hand_made_bps_hz
            );
        }
    }
}

/// The average sum rate at M = 40 by regime and scheme.
fn rate_section(out: &mut String, input: &ReportInput<'_>) {
    out.push_str("\n## Average sum rate at M = 40\n\n![rate against L](rate_vs_loss.png)\n\n");
    out.push_str("| regime |");
    for scheme in FIG2A_SCHEMES {
        let _ = write!(out, " {} |", label(scheme));
    }
    out.push_str("\n|---|");
    out.push_str(&"---|".repeat(FIG2A_SCHEMES.len()));
    out.push('\n');
    for m in input.measured {
        let _ = write!(out, "| {} |", m.summary.label);
        for scheme in FIG2A_SCHEMES {
            let p = m
                .fig2a
                .lines
                .iter()
                .find(|l| l.scheme == scheme)
                .and_then(|l| l.points.iter().find(|p| p.elements == FIGURE_ELEMENTS));
            match p {
                Some(p) => {
                    let _ = write!(out, " {:.4} ± {:.4} |", p.mean, p.half_width);
                }
                None => out.push_str(" – |"),
            }
        }
        out.push('\n');
    }
    out.push_str(
        "\nMean over the seeds ± the half-width of the 95% interval of the mean (Student t).\n",
    );
}

/// The closest approach to the surface by regime and scheme.
fn approach_section(out: &mut String, input: &ReportInput<'_>) {
    out.push_str(
        "\n## Closest approach to the surface\n\n![approach against L](approach_vs_loss.png)\n\n\
         Closest horizontal approach to ω_R at M = 40, metres, mean over the seeds (smallest, \
         largest):\n\n| regime | STAR-RIS, energy splitting | STAR-RIS, mode selection | \
         conventional RIS pair |\n|---|---|---|---|\n",
    );
    for m in input.measured {
        let _ = write!(out, "| {} |", m.summary.label);
        for scheme in [Scheme::EnergySplitting, Scheme::ModeSelection, Scheme::ConventionalRis] {
            let values: Vec<f64> = input
                .seeds
                .iter()
                .filter_map(|&s| m.runs.find(scheme, FIGURE_ELEMENTS, s))
                .map(|r| closest_approach_m(r, r.scenario.surface.position_m))
                .collect();
            let mean = values.iter().sum::<f64>() / values.len() as f64;
            let (lo, hi) = values
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
            let _ = write!(out, " {mean:.3} ({lo:.3}, {hi:.3}) |");
        }
        out.push('\n');
    }
}

/// The heat map and the trajectories, by reference.
fn figures_section(out: &mut String) {
    out.push_str("\n## The energy split per slot\n\n![β heat map](beta_heatmap.png)\n\n");
    out.push_str(
        "Mean β^r over the elements per slot (blue: the reflection side gets the energy, red: \
         the transmission side; energy splitting, M = 40, the figures' seed).\n",
    );
    out.push_str(
        "\n## Trajectories without direct links\n\n![trajectories](trajectories_no_direct_link.png)\n",
    );
}

/// Every claim's evidence and verdict, regime by regime.
fn full_section(out: &mut String, input: &ReportInput<'_>) {
    out.push_str("\n## Claims in full\n");
    for m in input.measured {
        let _ = writeln!(out, "\n### {}\n", m.summary.label);
        for (title, (_, verdict)) in CLAIM_TITLES.iter().zip(claim_list(&m.summary.claims)) {
            match verdict {
                Some(v) => {
                    let _ =
                        writeln!(out, "- {title}: {}. Verdict: {}.", v.evidence, holds(v.holds));
                }
                None => {
                    let _ = writeln!(out, "- {title}: only one M was run; not decided.");
                }
            }
        }
    }
}

/// Convergence and run time of the runs.
fn convergence_section(out: &mut String, input: &ReportInput<'_>) {
    let runs: Vec<&RunResult> = input.measured.iter().flat_map(|m| m.runs.runs()).collect();
    let converged = runs.iter().filter(|r| r.status == Termination::Converged).count();
    let case_s: f64 = runs.iter().map(|r| r.timings.total_s).sum();
    let _ = writeln!(
        out,
        "\n## Convergence and run time\n\n{converged} of {} runs converged (an outer iteration \
         gained less than the relative tolerance), the others stopped at the cap. Their own \
         optimisation times add up to {case_s:.1} s (release build, {} per case). This \
         invocation computed {} of them and read {} from the cache: release build {:.1} s, \
         sweeps and evaluation {:.1} s, {:.1} s in all (wall time), on the machine that ran it.",
        runs.len(),
        threads_text(input.plan.threads),
        input.computed,
        runs.len() - input.computed,
        input.build_s,
        input.compute_s,
        input.total_s
    );
}
