//! The objectives study (MODEL.md §9): whole runs of energy splitting per objective on the
//! default scenario and on it without direct links, with `gradient` and SROCR, each run scored
//! on its own objective against the sum-rate run and the hand-made solution; rules fixed here.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use anyhow::{Context, bail};
use starris::{
    ObjectiveKind, ObjectiveSpec, RunResult, Scenario, Scheme, ValidScenario, evaluate, hand_made,
};
use starris_channel::{ChannelModel, evaluate_rates, flight_rates_bps_hz};

use crate::files::write_atomically;
use crate::sweeps::{release_binary, workspace_root};

/// The weighted sum's weights on the default users (R1, R2, T1, T2, T3): the transmission users,
/// the letter's "more users in the transmission space", count twice.
const WEIGHTS: [f64; 5] = [1.0, 1.0, 2.0, 2.0, 2.0];
/// A run starves a user when that user's flight rate is below this fraction of the users' mean.
const STARVED_FRACTION: f64 = 0.1;
/// The objectives, the letter's first.
const KINDS: [ObjectiveKind; 4] = [
    ObjectiveKind::SumRate,
    ObjectiveKind::WeightedSumRate,
    ObjectiveKind::ProportionalFairness,
    ObjectiveKind::MaxMin,
];
const BEAMFORMERS: [&str; 2] = ["gradient", "srocr"];

/// What the study is run with.
pub(crate) struct ObjectivesPlan {
    pub(crate) threads: usize,
    pub(crate) out: PathBuf,
}

fn spec(kind: ObjectiveKind) -> ObjectiveSpec {
    let weights = (kind == ObjectiveKind::WeightedSumRate).then(|| WEIGHTS.to_vec());
    ObjectiveSpec { kind, weights, guarantee: None }
}

/// The two scenarios: the default, and the default without direct links.
fn scenarios() -> Vec<(&'static str, Scenario)> {
    let mut without = Scenario::paper();
    without.propagation.direct_link = false;
    vec![("default", Scenario::paper()), ("no-direct-link", without)]
}

/// One run's row.
struct Row {
    scenario: &'static str,
    beamformer: &'static str,
    kind: ObjectiveKind,
    /// On its own objective: the run, the sum-rate run, the hand-made solution.
    own: f64,
    sum_rate_run: f64,
    hand_made: f64,
    least_flight_rate_bps_hz: f64,
    mean_flight_rate_bps_hz: f64,
    outer_iterations: usize,
    time_s: f64,
}

/// `rates` `[slot][user]` scored on `kind`'s objective for `base`.
fn score(base: &Scenario, kind: ObjectiveKind, rates: &[Vec<f64>]) -> anyhow::Result<f64> {
    let mut s = base.clone();
    s.objective = spec(kind);
    Ok(s.validate()?.objective().value(rates))
}

/// Runs one case with the release binary (its own objective in its scenario file) and reads it.
fn run_case(
    binary: &Path,
    dir: &Path,
    (name, base): (&str, &Scenario),
    beamformer: &str,
    kind: ObjectiveKind,
    threads: usize,
) -> anyhow::Result<(ValidScenario, RunResult)> {
    let mut scenario = base.clone();
    scenario.objective = spec(kind);
    let stem = format!("{name}.{beamformer}.{kind}");
    let scenario_path = dir.join(format!("{stem}.toml"));
    write_atomically(&scenario_path, scenario.to_toml().as_bytes())?;
    let out = dir.join(format!("{stem}.json"));
    let status = Command::new(binary)
        .args(["run", &scenario_path.to_string_lossy(), "--quiet", "--force"])
        .args(["--beamformer", beamformer, "--threads", &threads.to_string()])
        .args(["--out", &out.to_string_lossy()])
        .stdout(Stdio::null())
        .status()
        .with_context(|| format!("running {stem}"))?;
    if !status.success() {
        bail!("the run {stem} failed");
    }
    let result = RunResult::from_json(&std::fs::read_to_string(&out)?)?;
    let valid = scenario.validate()?;
    if !evaluate(&valid, &result)?.passed {
        bail!("the run {stem} fails its evaluation");
    }
    Ok((valid, result))
}

/// Runs the study and writes `runs.csv` and `REPORT.md` into the plan's folder.
pub(crate) fn objectives(plan: &ObjectivesPlan) -> anyhow::Result<Vec<PathBuf>> {
    let root = workspace_root();
    let (binary, _) = release_binary(&root)?;
    let out = root.join(&plan.out);
    let runs = out.join("runs");
    std::fs::create_dir_all(&runs)?;
    let mut rows = Vec::new();
    for (name, base) in scenarios() {
        let valid = base.clone().validate()?;
        let model = ChannelModel::for_scenario(&valid, Scheme::EnergySplitting.surface())?;
        let made = hand_made(&valid, Scheme::EnergySplitting)?;
        let made_rates = evaluate_rates(&model, &made.trajectory_m, &made.decisions)?.rate_bps_hz;
        for beamformer in BEAMFORMERS {
            let mut sum_rate_rates = None;
            for kind in KINDS {
                let (_, result) =
                    run_case(&binary, &runs, (name, &base), beamformer, kind, plan.threads)?;
                let rates = result.rates_bps_hz();
                let reference = sum_rate_rates.get_or_insert_with(|| rates.clone());
                let flight = flight_rates_bps_hz(&rates, valid.users());
                rows.push(Row {
                    scenario: name,
                    beamformer,
                    kind,
                    own: score(&base, kind, &rates)?,
                    sum_rate_run: score(&base, kind, reference)?,
                    hand_made: score(&base, kind, &made_rates)?,
                    least_flight_rate_bps_hz: flight.iter().copied().fold(f64::INFINITY, f64::min),
                    mean_flight_rate_bps_hz: flight.iter().sum::<f64>() / flight.len() as f64,
                    outer_iterations: result.outer_iterations,
                    time_s: result.timings.total_s,
                });
            }
        }
    }
    let csv = out.join("runs.csv");
    write_atomically(&csv, runs_csv(&rows).as_bytes())?;
    let report = out.join("REPORT.md");
    write_atomically(&report, report_text(&rows, plan.threads).as_bytes())?;
    Ok(vec![csv, report])
}

fn runs_csv(rows: &[Row]) -> String {
    let mut text = "scenario,beamformer,objective,own_value,sum_rate_run_value,hand_made_value,\
                    least_flight_rate_bps_hz,mean_flight_rate_bps_hz,outer_iterations,time_s\n"
        .to_owned();
    for r in rows {
        text += &format!(
            "{},{},{},{:e},{:e},{:e},{:e},{:e},{},{:.3}\n",
            r.scenario,
            r.beamformer,
            r.kind,
            r.own,
            r.sum_rate_run,
            r.hand_made,
            r.least_flight_rate_bps_hz,
            r.mean_flight_rate_bps_hz,
            r.outer_iterations,
            r.time_s
        );
    }
    text
}

/// The sum-rate run of a row's scenario and beamformer.
fn sum_rate_row<'a>(rows: &'a [Row], of: &'a Row) -> &'a Row {
    rows.iter()
        .find(|r| {
            r.scenario == of.scenario
                && r.beamformer == of.beamformer
                && r.kind == ObjectiveKind::SumRate
        })
        .unwrap_or(of)
}

fn report_text(rows: &[Row], threads: usize) -> String {
    let mut text = String::from(
        "# Objectives beyond the sum rate: whole runs\n\n\
         Energy splitting on the default scenario (MODEL.md §1) and on it without direct links, \
         with the `gradient` and `srocr` beamformers, once per objective of MODEL.md §9 \
         (weighted sum: weights 1, 1, 2, 2, 2 on R1, R2, T1, T2, T3). Each run is scored on its \
         own objective, and so are the sum-rate run of the same scenario and beamformer and the \
         hand-made solution (MODEL.md §6). The rule, fixed before the runs: a run scores at least \
         as high on its own objective as both. Max–min must also lift the least flight rate \
         strictly above the sum-rate run's wherever that run starves a user (a flight rate below \
         0.1 of the users' mean). Regenerate with `cargo xtask objectives`.\n\n",
    );
    text += "| scenario | beamformer | objective | its run | sum-rate run | hand-made | holds | \
             least / mean flight rate, bit/s/Hz | outer iterations | time, s | time / sum-rate run's |\n\
             |---|---|---|---|---|---|---|---|---|---|---|\n";
    for r in rows {
        let holds = r.own >= r.sum_rate_run - 1e-9 * r.sum_rate_run.abs() && r.own >= r.hand_made;
        let base = sum_rate_row(rows, r);
        text += &format!(
            "| {} | {} | {} | {:.4} | {:.4} | {:.4} | {} | {:.4} / {:.4} | {} | {:.2} | {:.2} |\n",
            r.scenario,
            r.beamformer,
            r.kind,
            r.own,
            r.sum_rate_run,
            r.hand_made,
            if holds { "yes" } else { "**no**" },
            r.least_flight_rate_bps_hz,
            r.mean_flight_rate_bps_hz,
            r.outer_iterations,
            r.time_s,
            r.time_s / base.time_s
        );
    }
    text += "\n## Starved users and max–min\n\n";
    for r in rows.iter().filter(|r| r.kind == ObjectiveKind::MaxMin) {
        let base = sum_rate_row(rows, r);
        let starves =
            base.least_flight_rate_bps_hz < STARVED_FRACTION * base.mean_flight_rate_bps_hz;
        let lifted = r.least_flight_rate_bps_hz > base.least_flight_rate_bps_hz;
        text += &format!(
            "- {}, {}: the sum-rate run's least flight rate is {:.4} bit/s/Hz against a mean of \
             {:.4} ({}); the max–min run's is {:.4}: {}.\n",
            r.scenario,
            r.beamformer,
            base.least_flight_rate_bps_hz,
            base.mean_flight_rate_bps_hz,
            if starves { "it starves a user" } else { "it starves no user" },
            r.least_flight_rate_bps_hz,
            match (starves, lifted) {
                (true, true) => "strictly above, as the rule requires",
                (true, false) => "**not above: the rule fails**",
                (false, true) => "above (not required)",
                (false, false) => "not above (not required)",
            }
        );
    }
    text += &format!(
        "\nTimes are wall times of one release run each with {threads} threads per run, on the \
         machine that ran the study; the bench (`cargo xtask bench`) measures the default \
         scenario's runs repeatedly.\n"
    );
    text
}
