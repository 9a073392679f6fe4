//! REPORT.md of reproduce-paper: the setup, MODEL.md §7's claims decided by the numbers, the
//! convergence of the runs and the run time.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use starris::{RunResult, Scheme, Termination};
use starris_channel::{Side, ValidScenario};

use crate::claims::{holds, middle_slots};
use crate::data::{
    Claims, FIG2A_SCHEMES, FIGURE_ELEMENTS, Fig2a, Fig2c, Plan, RegimeSummary, RunMap, Verdict,
    closest_approach_m, deepest_crossing_m, label, threads_text,
};

/// What the report is written from.
pub(crate) struct ReportInput<'a> {
    pub(crate) plan: &'a Plan,
    pub(crate) runs: &'a RunMap,
    pub(crate) unconstrained: &'a [RunResult],
    pub(crate) scenario: &'a ValidScenario,
    pub(crate) fig2a: &'a Fig2a,
    pub(crate) fig2c: &'a Fig2c,
    pub(crate) claims: &'a Claims,
    /// The regime study's verdicts (`None` when it has not been run).
    pub(crate) regimes: Option<Vec<RegimeSummary>>,
    pub(crate) build_s: f64,
    pub(crate) compute_s: f64,
    /// Cases this invocation computed (the others came from the cache).
    pub(crate) computed: usize,
    pub(crate) total_s: f64,
}

fn run<'a>(input: &'a ReportInput<'_>, scheme: Scheme, seed: u64) -> Option<&'a RunResult> {
    input.runs.find(scheme, FIGURE_ELEMENTS, seed)
}

/// A claim's paragraph: its statement, the numbers that decide it, the verdict.
fn claim(out: &mut String, statement: &str, verdict: &Verdict) {
    let mut evidence = verdict.evidence.chars();
    let first = evidence.next().map(|c| c.to_uppercase().collect::<String>()).unwrap_or_default();
    let _ = writeln!(
        out,
        "\n**Claim: {statement}** {first}{}. Verdict: {}.",
        evidence.as_str(),
        holds(verdict.holds)
    );
}

/// The setup table: every parameter, with where its value comes from.
fn setup(out: &mut String, input: &ReportInput<'_>) {
    let s = input.scenario.scenario();
    let rows: Vec<(&str, String, &str)> = vec![
        ("time slots N", s.uav.slots.to_string(), "letter"),
        ("UAV altitude H", format!("{} m", s.uav.altitude_m), "letter"),
        ("start q_1, end q_{N+1}", format!("{:?} m, {:?} m", s.uav.start_m, s.uav.end_m), "letter"),
        ("largest step D", format!("{} m", s.uav.max_step_m), "ours (MODEL.md §1)"),
        ("power budget P_max", format!("{} dBm", s.uav.max_power_dbm), "letter"),
        (
            "trajectory kept on the reflection side",
            s.uav.stay_on_reflection_side.to_string(),
            "ours (MODEL.md §1)",
        ),
        (
            "surface ω_R, height z_R",
            format!("{:?} m, {} m", s.surface.position_m, s.surface.height_m),
            "letter",
        ),
        (
            "elements M",
            format!("{:?} (Fig. 2(a)); 40 (Fig. 2(b), 2(c))", input.plan.elements),
            "letter",
        ),
        ("element spacing d/λ", s.surface.spacing_wavelengths.to_string(), "ours"),
        (
            "path gain ξ at 1 m",
            format!("{} dB", s.propagation.reference_gain_db),
            "ours (peers' value)",
        ),
        ("noise σ²", format!("{} dBm", s.propagation.noise_dbm), "ours (peers' value)"),
        (
            "path-loss exponents o₁, o₂, o₃",
            format!(
                "{}, {}, {}",
                s.propagation.exponent_uav_user,
                s.propagation.exponent_uav_surface,
                s.propagation.exponent_surface_user
            ),
            "letter",
        ),
        (
            "users",
            s.users
                .iter()
                .map(|u| format!("{} {:?}", u.name, u.position_m))
                .collect::<Vec<_>>()
                .join(", "),
            "ours (the letter: more users in transmission space)",
        ),
        ("fading seeds", format!("{:?}", input.plan.seeds), "ours"),
    ];
    out.push_str("| parameter | value | source |\n|---|---|---|\n");
    for (name, value, source) in rows {
        let _ = writeln!(out, "| {name} | {value} | {source} |");
    }
    let settings = input.runs.runs().next().map(|r| r.settings);
    if let Some(st) = settings {
        let _ = writeln!(
            out,
            "\nOptimiser settings (ours): outer relative tolerance {:e}, at most {} outer \
             iterations; SROCR rank tolerance {:e}, rank-one polish {} (MODEL.md §8), SDP \
             tolerance {:e}; trajectory relative \
             tolerance {:e}, trust radius {} m; power relative tolerance {:e}. Initial point: \
             straight line, equal powers, β = 1/2 (mode selection: half the elements each way; \
             conventional pair: β = 1), phases aligned to each side's strongest user \
             (docs/results.md).",
            st.relative_tolerance,
            st.max_outer_iterations,
            st.beamforming.rank_tolerance,
            if st.beamforming.rank_one_polish { "on" } else { "off" },
            st.beamforming.solver_tolerance,
            st.trajectory.relative_tolerance,
            st.trajectory.initial_trust_radius_m,
            st.power.relative_tolerance,
        );
    }
}

/// How much of the optimised rate at M = 40 the surface and the trajectory account for (seed
/// of the figures): (energy splitting over no surface, no surface over its straight line), in %.
fn contributions(input: &ReportInput<'_>) -> Option<(f64, f64)> {
    let seed = input.plan.seeds[0];
    let es = run(input, Scheme::EnergySplitting, seed)?;
    let ns = run(input, Scheme::NoSurface, seed)?;
    Some((
        100.0 * (es.objective_bps_hz / ns.objective_bps_hz - 1.0),
        100.0 * (ns.objective_bps_hz / ns.initial_objective_bps_hz - 1.0),
    ))
}

/// The sentence on how much the surface matters, shared by the explanations.
fn contribution_sentence(input: &ReportInput<'_>) -> String {
    match contributions(input) {
        Some((surface, trajectory)) => format!(
            "At M = 40 (seed {}) the surface adds {surface:.2}% to the sum rate of the same \
             optimisation without a surface, while the trajectory alone adds {trajectory:.1}% \
             over the straight line (no surface).",
            input.plan.seeds[0]
        ),
        None => String::new(),
    }
}

fn fig2a_section(out: &mut String, input: &ReportInput<'_>) {
    let data = input.fig2a;
    out.push_str("\n## Fig. 2(a): average sum rate against M\n\n![Fig. 2(a)](fig2a.png)\n\n");
    let _ = writeln!(
        out,
        "Mean over {} fading seeds of the average sum rate per slot (bit/s/Hz), ± the half-width \
         of the 95% interval of the mean (Student t):\n",
        data.seeds
    );
    out.push_str("| M |");
    for line in &data.lines {
        let _ = write!(out, " {} |", line.label);
    }
    out.push_str("\n|---|");
    out.push_str(&"---|".repeat(data.lines.len()));
    out.push('\n');
    for (i, m) in data.elements.iter().enumerate() {
        let _ = write!(out, "| {m} |");
        for line in &data.lines {
            let p = &line.points[i];
            let _ = write!(out, " {:.4} ± {:.4} |", p.mean, p.half_width);
        }
        out.push('\n');
    }
    match &input.claims.grows_with_m {
        Some(verdict) => {
            claim(out, "the average sum rate grows with M.", verdict);
            if !verdict.holds {
                let _ = writeln!(
                    out,
                    "Why we think it fails: {} The schemes differ by little against the \
                     seed-to-seed spread, so an increase in M can be smaller than what the SCA's \
                     local optima move by.",
                    contribution_sentence(input)
                );
            }
        }
        None => out.push_str(
            "\n**Claim: the average sum rate grows with M.** Only one M was run: the claim \
             cannot be decided.\n",
        ),
    }
    claim(
        out,
        "energy splitting > mode selection > conventional RIS at every M.",
        &input.claims.ordered,
    );
}

fn fig2b_section(out: &mut String, input: &ReportInput<'_>) {
    let surface = input.scenario.surface_position_m();
    let seed = input.plan.seeds[0];
    out.push_str("\n## Fig. 2(b): trajectories at M = 40\n\n![Fig. 2(b)](fig2b.png)\n\n");
    let _ = writeln!(
        out,
        "The figure shows seed {seed}. Closest horizontal approach to the surface at ω_R and the \
         deepest excursion into the transmission side (x_R − x), metres, per seed:\n"
    );
    out.push_str(
        "| seed | scheme | closest approach (m) | deepest crossing (m) |\n|---|---|---|---|\n",
    );
    let schemes = [Scheme::EnergySplitting, Scheme::ModeSelection, Scheme::ConventionalRis];
    for &seed in &input.plan.seeds {
        for scheme in schemes {
            let Some(r) = run(input, scheme, seed) else { continue };
            let (a, d) = (closest_approach_m(r, surface), deepest_crossing_m(r, surface));
            let crossing = if d <= 1e-6 { "never crossed".to_owned() } else { format!("{d:.2}") };
            let _ = writeln!(out, "| {seed} | {} | {a:.2} | {crossing} |", label(scheme));
        }
    }
    claim(
        out,
        "with STAR-RIS the trajectory stays on the reflection side.",
        &input.claims.stays_on_reflection_side,
    );
    if input.unconstrained.is_empty() {
        out.push_str(
            "The full run also repeats seed 1 without that constraint; this quick run does not.\n",
        );
    } else {
        out.push_str("Without the constraint (`uav.stay_on_reflection_side = false`, seed ");
        let _ = write!(out, "{seed}, M = 40): ");
        for r in input.unconstrained {
            let _ = write!(
                out,
                "{}: deepest crossing {:.2} m, closest approach {:.2} m, average sum rate {:.4} bit/s/Hz; ",
                label(r.scheme),
                deepest_crossing_m(r, surface),
                closest_approach_m(r, surface),
                r.average_sum_rate_bps_hz
            );
        }
        let es_free = input.unconstrained.iter().find(|r| r.scheme == Scheme::EnergySplitting);
        if let Some(r) = es_free {
            let stays = deepest_crossing_m(r, surface) <= 1e-6;
            let _ = writeln!(
                out,
                "so unconstrained, the energy-splitting trajectory {} on the reflection side \
                 (the user side labels stay those of the scenario).",
                if stays { "still stays" } else { "does not stay" }
            );
        }
    }
    let verdict = &input.claims.closer_than_pair;
    claim(
        out,
        "with STAR-RIS the UAV comes closer to the surface than with the conventional pair.",
        verdict,
    );
    if !verdict.holds {
        // How much of each trajectory lies on the plane x = x_R (within 1 cm), seed of the figure.
        let on_plane: Vec<String> = schemes
            .iter()
            .filter_map(|&scheme| {
                let r = run(input, scheme, seed)?;
                let n = r.trajectory_m.iter().filter(|q| (q[0] - surface[0]).abs() <= 0.01).count();
                Some(format!("{} {n} of {}", label(scheme), r.trajectory_m.len()))
            })
            .collect();
        let _ = writeln!(
            out,
            "\nWhat we see: {} Points of each trajectory on the side constraint's plane x = x_R \
             (within 1 cm, seed {seed}): {}.",
            contribution_sentence(input),
            on_plane.join(", ")
        );
        regime_paragraph(out, input, |c| &c.closer_than_pair);
    }
}

/// Where the regime study found a claim (picked from the claims by `pick`) to hold.
fn regime_paragraph(out: &mut String, input: &ReportInput<'_>, pick: fn(&Claims) -> &Verdict) {
    let Some(regimes) = &input.regimes else {
        out.push_str(
            "\nThe regime study (`cargo xtask regimes`), which tests where the claims appear, has \
             not been run in this checkout.\n",
        );
        return;
    };
    let (holding, failing): (Vec<&RegimeSummary>, Vec<&RegimeSummary>) =
        regimes.iter().partition(|r| pick(&r.claims).holds);
    let names = |list: &[&RegimeSummary]| {
        if list.is_empty() {
            "none".to_owned()
        } else {
            list.iter().map(|r| r.label.clone()).collect::<Vec<_>>().join("; ")
        }
    };
    let shares: Vec<String> =
        regimes.iter().map(|r| format!("{}: {:.1}%", r.label, r.surface_share_pct)).collect();
    let _ = writeln!(
        out,
        "\nWhat the regime study measured (`results/regimes/REPORT.md`, the default scenario \
         with the direct links weakened or removed and the fading per slot or per flight): this \
         claim holds in {} of {} regimes ({}) and does not hold in {}. The surface's share of \
         the energy-splitting sum rate at M = 40 per regime: {}.",
        holding.len(),
        regimes.len(),
        names(&holding),
        names(&failing),
        shares.join("; ")
    );
}

fn fig2c_section(out: &mut String, input: &ReportInput<'_>) {
    let c = input.fig2c;
    let slots = c.mean_beta_reflection.len();
    let middle = middle_slots(slots);
    out.push_str(
        "\n## Fig. 2(c): mean β^r and β^t against the slot (energy splitting, M = 40)\n\n",
    );
    out.push_str("![Fig. 2(c)](fig2c.png)\n\n");
    let _ = writeln!(
        out,
        "Seed {} (the figure). \"First\" and \"last\" are slots 1 and {slots}; \"middle\" are \
         slots {} to {} (the middle third).\n",
        c.seed,
        middle.start + 1,
        middle.end
    );
    out.push_str("| slot | mean β^r | mean β^t |\n|---|---|---|\n");
    for n in 0..slots {
        let _ = writeln!(
            out,
            "| {} | {:.4} | {:.4} |",
            n + 1,
            c.mean_beta_reflection[n],
            c.mean_beta_transmission[n]
        );
    }
    let verdict = &input.claims.beta_far_near;
    claim(
        out,
        "mean β^r exceeds mean β^t in the first and last slots, and the opposite holds in the \
         middle slots.",
        verdict,
    );
    if !verdict.holds {
        let decisive: Vec<usize> = (0..slots)
            .filter(|&n| c.mean_beta_reflection[n].max(c.mean_beta_transmission[n]) > 0.9)
            .collect();
        // Whether the favoured side is the side of the slot's strongest user (last decoded).
        let users = &input.scenario.scenario().users;
        let strongest_side = run(input, Scheme::EnergySplitting, c.seed).map_or(0, |r| {
            decisive
                .iter()
                .filter(|&&n| {
                    let strongest = r.slots[n].order.last().copied().unwrap_or(0);
                    let favoured = if c.mean_beta_reflection[n] > 0.5 {
                        Side::Reflection
                    } else {
                        Side::Transmission
                    };
                    users.get(strongest).is_some_and(|u| u.side == favoured)
                })
                .count()
        });
        let decisive_count = decisive.len();
        let _ = writeln!(
            out,
            "\nWhat we see: the split is nearly all-or-nothing per slot (in {decisive_count} of \
             {slots} slots one side holds more than 90% of the energy, and in {strongest_side} of \
             those it is the side of the slot's strongest user) and alternates between \
             neighbouring slots. With (7i) the optimal power split is the equal one, so each \
             slot's sum rate is dominated by its strongest user's SIC rate, and the SDP gives the \
             surface to whichever side's user decides that slot. {} Nothing was tuned to make \
             the claim hold.",
            contribution_sentence(input)
        );
        regime_paragraph(out, input, |c| &c.beta_far_near);
    }
}

fn convergence_section(out: &mut String, input: &ReportInput<'_>) {
    out.push_str("\n## Convergence\n\n");
    let total = input.runs.len();
    let converged = input.runs.runs().filter(|r| r.status == Termination::Converged).count();
    let most = input.runs.runs().map(|r| r.outer_iterations).max().unwrap_or(0);
    let monotone = input.runs.runs().all(|r| {
        let mut current = r.initial_objective_bps_hz;
        r.trace.iter().all(|b| {
            let ok = !b.accepted || b.objective_after_bps_hz >= current;
            if b.accepted {
                current = b.objective_after_bps_hz;
            }
            ok
        })
    });
    let _ = writeln!(
        out,
        "{converged} of {total} runs converged (an outer iteration gained less than the relative \
         tolerance), {} stopped at the cap; at most {most} outer iterations; every trace \
         monotone: {monotone}. Every result passed `starris evaluate`'s checks (`starris merge` \
         re-evaluates each and fails otherwise). Objective Σ_n Σ_k R_kn after each outer \
         iteration at M = 40, seed {}:\n",
        total - converged,
        input.plan.seeds[0]
    );
    out.push_str("| scheme | initial | after each outer iteration | status |\n|---|---|---|---|\n");
    for scheme in FIG2A_SCHEMES {
        let Some(r) = run(input, scheme, input.plan.seeds[0]) else { continue };
        let mut per_iteration = BTreeMap::new();
        let mut current = r.initial_objective_bps_hz;
        for b in &r.trace {
            if b.accepted {
                current = b.objective_after_bps_hz;
            }
            per_iteration.insert(b.iteration, current);
        }
        let values: Vec<String> = per_iteration.values().map(|v| format!("{v:.4}")).collect();
        let _ = writeln!(
            out,
            "| {} | {:.4} | {} | {:?} after {} |",
            label(scheme),
            r.initial_objective_bps_hz,
            values.join(" → "),
            r.status,
            r.outer_iterations
        );
    }
}

/// The whole report.
pub(crate) fn report(input: &ReportInput<'_>) -> anyhow::Result<String> {
    let mut out = String::new();
    let mut command = String::from("cargo xtask reproduce-paper");
    if input.plan.quick {
        command += " --quick";
    }
    if let Some((path, _)) = &input.plan.scenario {
        command += &format!(" --scenario {}", path.display());
    }
    let _ = writeln!(
        out,
        "# Reproduction of Fig. 2 of Zhang et al., IEEE WCL 2022\n\nWritten by `{command}` \
         (seeds {:?}, {}). Every number below was computed by this run or read from \
         the cached results of an identical earlier run (cases are keyed by a hash of their \
         inputs). Parameters are never tuned to make a claim hold (MODEL.md §7).\n\n## Setup\n",
        input.plan.seeds,
        threads_text(input.plan.threads)
    );
    setup(&mut out, input);
    fig2a_section(&mut out, input);
    fig2b_section(&mut out, input);
    fig2c_section(&mut out, input);
    convergence_section(&mut out, input);
    let case_s: f64 = input.runs.runs().chain(input.unconstrained).map(|r| r.timings.total_s).sum();
    let cases = input.runs.len() + input.unconstrained.len();
    let _ = writeln!(
        out,
        "\n## Run time\n\n{cases} cases; their own optimisation times add up to {case_s:.1} s \
         (release build, {} per case). This invocation computed {} of them and read {} \
         from the cache: release build {:.1} s, sweeps and evaluation {:.1} s, {:.1} s in all \
         (wall time), on the machine that ran it.",
        threads_text(input.plan.threads),
        input.computed,
        cases - input.computed,
        input.build_s,
        input.compute_s,
        input.total_s
    );
    Ok(out)
}
