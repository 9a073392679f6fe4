//! `cargo xtask reproduce-paper`: the letter's Fig. 2 experiments as a sweep run by the release
//! `starris` binary, then the figures' data, the figures and REPORT.md with MODEL.md §7's claims.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use anyhow::{Context, bail};
use serde::Serialize;
use starris::{RunResult, Scheme, SweepManifest};
use starris_channel::{Side, ValidScenario};

use crate::figures::{Figure, write_both};
use crate::write_atomically;

/// The schemes of Fig. 2(a), in legend order.
pub(crate) const FIG2A_SCHEMES: [Scheme; 4] =
    [Scheme::EnergySplitting, Scheme::ModeSelection, Scheme::ConventionalRis, Scheme::NoSurface];
/// The surface size of Fig. 2(b) and 2(c).
const FIGURE_ELEMENTS: usize = 40;

/// What to run.
pub(crate) struct Plan {
    pub(crate) elements: Vec<usize>,
    pub(crate) seeds: Vec<u64>,
    pub(crate) threads: usize,
    pub(crate) out: PathBuf,
    pub(crate) quick: bool,
}

/// One point of a Fig. 2(a) line.
#[derive(Debug, Serialize)]
pub(crate) struct RatePoint {
    pub(crate) elements: usize,
    pub(crate) mean: f64,
    pub(crate) std_dev: f64,
    /// Half-width of the 95% interval of the mean (Student t, S − 1 degrees of freedom).
    pub(crate) half_width: f64,
    /// Average sum rate of each seed, in seed order.
    pub(crate) values: Vec<f64>,
}

/// One line of Fig. 2(a).
#[derive(Debug, Serialize)]
pub(crate) struct RateLine {
    pub(crate) scheme: Scheme,
    pub(crate) label: String,
    pub(crate) points: Vec<RatePoint>,
}

/// Fig. 2(a)'s data.
#[derive(Debug, Serialize)]
pub(crate) struct Fig2a {
    pub(crate) elements: Vec<usize>,
    pub(crate) seeds: usize,
    pub(crate) lines: Vec<RateLine>,
}

/// One trajectory of Fig. 2(b).
#[derive(Debug, Serialize)]
pub(crate) struct Trajectory {
    pub(crate) label: String,
    pub(crate) dashed: bool,
    pub(crate) points_m: Vec<[f64; 2]>,
}

/// A user marker of Fig. 2(b).
#[derive(Debug, Serialize)]
pub(crate) struct UserMark {
    pub(crate) name: String,
    pub(crate) reflection: bool,
    pub(crate) position_m: [f64; 2],
}

/// Fig. 2(b)'s data.
#[derive(Debug, Serialize)]
pub(crate) struct Fig2b {
    pub(crate) seed: u64,
    pub(crate) surface_m: [f64; 2],
    pub(crate) users: Vec<UserMark>,
    pub(crate) trajectories: Vec<Trajectory>,
}

/// Fig. 2(c)'s data.
#[derive(Debug, Serialize)]
pub(crate) struct Fig2c {
    pub(crate) seed: u64,
    pub(crate) mean_beta_reflection: Vec<f64>,
    pub(crate) mean_beta_transmission: Vec<f64>,
}

pub(crate) fn label(scheme: Scheme) -> &'static str {
    match scheme {
        Scheme::EnergySplitting => "STAR-RIS, energy splitting",
        Scheme::ModeSelection => "STAR-RIS, mode selection",
        Scheme::ConventionalRis => "conventional RIS pair",
        Scheme::NoSurface => "no surface",
        Scheme::RandomPhase => "STAR-RIS, random phases",
        Scheme::StraightLine => "STAR-RIS, straight line",
    }
}

/// The 0.975 quantile of Student's t with `df` degrees of freedom.
fn t_975(df: usize) -> f64 {
    const TABLE: [f64; 30] = [
        12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160,
        2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056,
        2.052, 2.048, 2.045, 2.042,
    ];
    if df == 0 { f64::NAN } else { TABLE.get(df - 1).copied().unwrap_or(1.96) }
}

fn point(elements: usize, values: Vec<f64>) -> RatePoint {
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let var = if values.len() > 1 {
        values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)
    } else {
        0.0
    };
    let std_dev = var.sqrt();
    let half_width =
        if values.len() > 1 { t_975(values.len() - 1) * std_dev / n.sqrt() } else { 0.0 };
    RatePoint { elements, mean, std_dev, half_width, values }
}

/// The workspace root (xtask sits in it).
pub(crate) fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map_or_else(|| PathBuf::from("."), Path::to_path_buf)
}

/// Builds the release binary and returns its path.
fn build_release(root: &Path) -> anyhow::Result<PathBuf> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let status = Command::new(cargo)
        .args(["build", "--release", "-p", "starris-cli"])
        .current_dir(root)
        .status()
        .context("running cargo build --release")?;
    if !status.success() {
        bail!("cargo build --release -p starris-cli failed");
    }
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map_or_else(|| root.join("target"), |d| root.join(PathBuf::from(d)));
    Ok(target.join("release").join(format!("starris{}", std::env::consts::EXE_SUFFIX)))
}

/// Runs the binary with inherited standard error (its progress display), passes its standard
/// output on, fails on a non-zero exit, and returns that output.
fn starris(binary: &Path, args: &[&str]) -> anyhow::Result<String> {
    let output = Command::new(binary)
        .args(args)
        .stderr(std::process::Stdio::inherit())
        .output()
        .with_context(|| format!("running {}", binary.display()))?;
    let stdout = String::from_utf8_lossy(&output.stdout).into_owned();
    use std::io::Write;
    std::io::stdout().write_all(stdout.as_bytes()).context("writing to standard output")?;
    if !output.status.success() {
        bail!("starris {} failed ({})", args.join(" "), output.status);
    }
    Ok(stdout)
}

/// The number of cases a `starris sweep` summary says it ran (`…: R run, F already finished`).
fn cases_run(summary: &str) -> usize {
    summary
        .split_once(" run, ")
        .and_then(|(head, _)| head.rsplit(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or(0)
}

/// Writes a sweep file for `schemes` × `seeds` × the grid, and runs and merges it.
fn run_sweep(
    binary: &Path,
    dir: &Path,
    schemes: &[Scheme],
    seeds: &[u64],
    grid: &[(&str, String)],
    threads: usize,
    computed: &mut usize,
) -> anyhow::Result<Vec<(starris::CaseLabel, RunResult)>> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let names: Vec<String> = schemes.iter().map(|s| format!("\"{s}\"")).collect();
    let seeds_text: Vec<String> = seeds.iter().map(u64::to_string).collect();
    let mut sweep = format!(
        "# Written by cargo xtask reproduce-paper; the paper's default scenario is the base.\n\
         schemes = [{}]\nseeds = [{}]\n\n[grid]\n",
        names.join(", "),
        seeds_text.join(", ")
    );
    for (path, values) in grid {
        sweep += &format!("\"{path}\" = {values}\n");
    }
    sweep += &format!("\n[settings]\nthreads = {threads}\n");
    let sweep_path = dir.join("sweep.toml");
    write_atomically(&sweep_path, sweep.as_bytes())?;
    let runs = dir.join("runs");
    let (sweep_arg, runs_arg) = (sweep_path.to_string_lossy(), runs.to_string_lossy());
    let summary = starris(binary, &["sweep", &sweep_arg, "--out", &runs_arg])?;
    *computed += cases_run(&summary);
    starris(binary, &["merge", &runs_arg])?;
    let manifest: SweepManifest =
        serde_json::from_str(&std::fs::read_to_string(runs.join("sweep.json"))?)?;
    manifest
        .cases
        .into_iter()
        .map(|label| {
            let path = runs.join("cases").join(format!("{}.json", label.id));
            let text = std::fs::read_to_string(&path)
                .with_context(|| format!("reading {}", path.display()))?;
            Ok((label, RunResult::from_json(&text)?))
        })
        .collect()
}

/// Mean β of one side over the elements, per slot.
pub(crate) fn mean_beta(result: &RunResult, side: Side) -> Vec<f64> {
    result
        .slots
        .iter()
        .map(|s| {
            let coefficients = match side {
                Side::Reflection => s.reflection.as_ref(),
                Side::Transmission => s.transmission.as_ref(),
            };
            coefficients.map_or(f64::NAN, |c| c.beta.iter().sum::<f64>() / c.beta.len() as f64)
        })
        .collect()
}

/// Closest horizontal approach of a trajectory to the surface, metres.
pub(crate) fn closest_approach_m(result: &RunResult, surface: [f64; 2]) -> f64 {
    result
        .trajectory_m
        .iter()
        .map(|&q| starris_channel::distance(q, surface))
        .fold(f64::INFINITY, f64::min)
}

/// Largest distance of a trajectory into the transmission side (x_R − x), metres (≤ 0: never).
pub(crate) fn deepest_crossing_m(result: &RunResult, surface: [f64; 2]) -> f64 {
    result.trajectory_m.iter().map(|q| surface[0] - q[0]).fold(f64::NEG_INFINITY, f64::max)
}

pub(crate) fn holds(condition: bool) -> &'static str {
    if condition { "**holds**" } else { "**does not hold**" }
}

/// Everything the experiments produced, keyed for the report.
struct Runs {
    /// (scheme, M, seed) → result.
    main: BTreeMap<(String, usize, u64), RunResult>,
    /// The extra runs without the side constraint (full mode only).
    unconstrained: Vec<RunResult>,
}

impl Runs {
    fn get(&self, scheme: Scheme, elements: usize, seed: u64) -> anyhow::Result<&RunResult> {
        self.main
            .get(&(scheme.to_string(), elements, seed))
            .with_context(|| format!("no result for {scheme}, M = {elements}, seed {seed}"))
    }
}

/// Runs the experiments and writes every output; returns the list of files written.
pub(crate) fn reproduce(plan: &Plan) -> anyhow::Result<Vec<PathBuf>> {
    let started = Instant::now();
    let root = workspace_root();
    let out = if plan.out.is_absolute() { plan.out.clone() } else { root.join(&plan.out) };
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    let binary = build_release(&root)?;
    let build_s = started.elapsed().as_secs_f64();
    let computing = Instant::now();
    let mut computed = 0;

    let elements_text =
        format!("[{}]", plan.elements.iter().map(usize::to_string).collect::<Vec<_>>().join(", "));
    let cases = run_sweep(
        &binary,
        &out.join("fig2"),
        &FIG2A_SCHEMES,
        &plan.seeds,
        &[("surface.elements", elements_text)],
        plan.threads,
        &mut computed,
    )?;
    let mut runs = Runs { main: BTreeMap::new(), unconstrained: Vec::new() };
    for (label, result) in cases {
        let elements = result.scenario.surface.elements;
        runs.main.insert((label.scheme.to_string(), elements, label.seed), result);
    }
    if !plan.quick {
        let extra = run_sweep(
            &binary,
            &out.join("unconstrained"),
            &[Scheme::EnergySplitting, Scheme::ConventionalRis],
            &plan.seeds[..1],
            &[
                ("surface.elements", format!("[{FIGURE_ELEMENTS}]")),
                ("uav.stay_on_reflection_side", "[false]".to_owned()),
            ],
            plan.threads,
            &mut computed,
        )?;
        runs.unconstrained = extra.into_iter().map(|(_, r)| r).collect();
    }
    let compute_s = computing.elapsed().as_secs_f64();

    crate::figures::register_font()?;
    let mut written = Vec::new();
    let fig2a = fig2a_data(plan, &runs)?;
    write_data(&out, "fig2a", &fig2a, &fig2a_csv(&fig2a), &mut written)?;
    let seed = plan.seeds[0];
    let es = runs.get(Scheme::EnergySplitting, FIGURE_ELEMENTS, seed)?;
    let scenario = starris_channel::Scenario::validate(es.scenario.clone())?;
    let fig2b = fig2b_data(&runs, &scenario, seed)?;
    write_data(&out, "fig2b", &fig2b, &fig2b_csv(&fig2b), &mut written)?;
    let fig2c = Fig2c {
        seed,
        mean_beta_reflection: mean_beta(es, Side::Reflection),
        mean_beta_transmission: mean_beta(es, Side::Transmission),
    };
    write_data(&out, "fig2c", &fig2c, &fig2c_csv(&fig2c), &mut written)?;
    draw(&out, &fig2a, &mut written)?;
    draw(&out, &fig2b, &mut written)?;
    draw(&out, &fig2c, &mut written)?;

    let report = crate::report::report(&crate::report::ReportInput {
        plan,
        runs: &runs.main,
        unconstrained: &runs.unconstrained,
        scenario: &scenario,
        fig2a: &fig2a,
        fig2c: &fig2c,
        build_s,
        compute_s,
        computed,
        total_s: started.elapsed().as_secs_f64(),
    })?;
    let report_path = out.join("REPORT.md");
    write_atomically(&report_path, report.as_bytes())?;
    written.push(report_path);
    for path in &written {
        if !path.is_file() {
            bail!("{} was not written", path.display());
        }
    }
    Ok(written)
}

fn write_data<T: Serialize>(
    out: &Path,
    stem: &str,
    data: &T,
    csv: &str,
    written: &mut Vec<PathBuf>,
) -> anyhow::Result<()> {
    let json = out.join(format!("{stem}.json"));
    write_atomically(&json, (serde_json::to_string_pretty(data)? + "\n").as_bytes())?;
    let csv_path = out.join(format!("{stem}.csv"));
    write_atomically(&csv_path, csv.as_bytes())?;
    written.extend([json, csv_path]);
    Ok(())
}

fn draw<F: Figure>(out: &Path, figure: &F, written: &mut Vec<PathBuf>) -> anyhow::Result<()> {
    write_both(out, figure)?;
    written.extend(["svg", "png"].map(|e| out.join(format!("{}.{e}", F::STEM))));
    Ok(())
}

fn fig2a_data(plan: &Plan, runs: &Runs) -> anyhow::Result<Fig2a> {
    let mut lines = Vec::new();
    for scheme in FIG2A_SCHEMES {
        let mut points = Vec::new();
        for &m in &plan.elements {
            let values = plan
                .seeds
                .iter()
                .map(|&seed| Ok(runs.get(scheme, m, seed)?.average_sum_rate_bps_hz))
                .collect::<anyhow::Result<Vec<f64>>>()?;
            points.push(point(m, values));
        }
        lines.push(RateLine { scheme, label: label(scheme).to_owned(), points });
    }
    Ok(Fig2a { elements: plan.elements.clone(), seeds: plan.seeds.len(), lines })
}

fn fig2a_csv(data: &Fig2a) -> String {
    let mut csv =
        String::from("scheme,elements,mean_bps_hz,std_dev_bps_hz,ci95_half_width_bps_hz,seeds\n");
    for line in &data.lines {
        for p in &line.points {
            csv += &format!(
                "{},{},{},{},{},{}\n",
                line.scheme,
                p.elements,
                p.mean,
                p.std_dev,
                p.half_width,
                p.values.len()
            );
        }
    }
    csv
}

fn fig2b_data(runs: &Runs, scenario: &ValidScenario, seed: u64) -> anyhow::Result<Fig2b> {
    let mut trajectories = Vec::new();
    for scheme in [Scheme::EnergySplitting, Scheme::ModeSelection, Scheme::ConventionalRis] {
        let r = runs.get(scheme, FIGURE_ELEMENTS, seed)?;
        trajectories.push(Trajectory {
            label: label(scheme).to_owned(),
            dashed: false,
            points_m: r.trajectory_m.clone(),
        });
    }
    trajectories.push(Trajectory {
        label: "straight line (initial)".to_owned(),
        dashed: true,
        points_m: starris_channel::geometry::straight_line_m(scenario),
    });
    let users = scenario
        .scenario()
        .users
        .iter()
        .map(|u| UserMark {
            name: u.name.clone(),
            reflection: u.side == Side::Reflection,
            position_m: u.position_m,
        })
        .collect();
    Ok(Fig2b { seed, surface_m: scenario.surface_position_m(), users, trajectories })
}

fn fig2b_csv(data: &Fig2b) -> String {
    let mut csv = String::from("trajectory,point,x_m,y_m\n");
    for t in &data.trajectories {
        for (i, p) in t.points_m.iter().enumerate() {
            csv += &format!("{},{},{},{}\n", t.label, i + 1, p[0], p[1]);
        }
    }
    csv
}

fn fig2c_csv(data: &Fig2c) -> String {
    let mut csv = String::from("slot,mean_beta_reflection,mean_beta_transmission\n");
    for (n, (r, t)) in
        data.mean_beta_reflection.iter().zip(&data.mean_beta_transmission).enumerate()
    {
        csv += &format!("{},{r},{t}\n", n + 1);
    }
    csv
}

#[cfg(test)]
mod tests {
    use super::{cases_run, point, t_975};

    #[test]
    fn the_95_percent_interval_is_students() {
        // Two values 1 and 3: mean 2, s = √2, half-width t(1) · s / √2 = 12.706.
        let p = point(40, vec![1.0, 3.0]);
        assert_eq!(p.mean, 2.0);
        assert!((p.std_dev - 2f64.sqrt()).abs() < 1e-15);
        assert!((p.half_width - 12.706).abs() < 1e-12);
        // Five values: t(4) = 2.776.
        let p = point(10, vec![1.0, 2.0, 3.0, 4.0, 5.0]);
        assert!((p.half_width - 2.776 * 2.5f64.sqrt() / 5f64.sqrt()).abs() < 1e-12);
        // One value has no interval.
        assert_eq!(point(10, vec![7.0]).half_width, 0.0);
        assert!(t_975(0).is_nan());
        assert_eq!(t_975(100), 1.96);
    }

    #[test]
    fn the_sweep_summary_says_how_many_cases_ran() {
        let line = "sweep: 16 cases, shard 0/1 has 16: 6 run, 10 already finished\nresults in x\n";
        assert_eq!(cases_run(line), 6);
        assert_eq!(cases_run("sweep: 2 cases, shard 1/2 has 1: 0 run, 1 already finished"), 0);
        assert_eq!(cases_run("something else"), 0);
    }
}
