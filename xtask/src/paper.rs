//! `cargo xtask reproduce-paper`: the letter's Fig. 2 experiments as sweeps run by the release
//! `starris` binary, then the figures' data, the figures and REPORT.md with MODEL.md §7's claims.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, bail};
use serde::Serialize;
use starris::{RunResult, Scenario, Scheme};
use starris_channel::Side;

use crate::data::{
    FIG2A_SCHEMES, FIGURE_ELEMENTS, Fig2a, Fig2b, Fig2c, Plan, RunMap, Trajectory, csv_text,
    fig2a_data, fig2b_data, mean_beta,
};
use crate::figures::draw;
use crate::files::write_atomically;
use crate::sweeps::{Sweep, Sweeper, workspace_root};

/// Reads a base scenario (TOML, or JSON when the name ends in `.json`) and checks it.
pub(crate) fn read_scenario(path: &Path) -> anyhow::Result<Scenario> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let scenario = if path.extension().is_some_and(|e| e == "json") {
        Scenario::from_json(&text)
    } else {
        Scenario::from_toml(&text)
    }
    .with_context(|| format!("reading {}", path.display()))?;
    scenario.clone().validate().with_context(|| format!("checking {}", path.display()))?;
    Ok(scenario)
}

/// Runs the experiments and writes every output; returns the list of files written.
pub(crate) fn reproduce(plan: &Plan) -> anyhow::Result<Vec<PathBuf>> {
    let started = Instant::now();
    let root = workspace_root();
    let out = if plan.out.is_absolute() { plan.out.clone() } else { root.join(&plan.out) };
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    let mut sweeper = Sweeper::new(&root, plan.threads, "reproduce-paper")?;
    let build_s = started.elapsed().as_secs_f64();
    let computing = Instant::now();
    let base = plan.scenario.as_ref().map(|(_, s)| s);

    let mut runs = RunMap::default();
    for result in sweeper.run(&Sweep {
        dir: out.join("fig2"),
        scenario: base,
        schemes: &FIG2A_SCHEMES,
        seeds: &plan.seeds,
        grid: BTreeMap::from([(
            "surface.elements".to_owned(),
            plan.elements.iter().map(|&m| serde_json::json!(m)).collect(),
        )]),
        beamformer: None,
    })? {
        runs.insert(result);
    }
    let mut unconstrained: Vec<RunResult> = Vec::new();
    if !plan.quick {
        unconstrained = sweeper.run(&Sweep {
            dir: out.join("unconstrained"),
            scenario: base,
            schemes: &[Scheme::EnergySplitting, Scheme::ConventionalRis],
            seeds: &plan.seeds[..1],
            grid: BTreeMap::from([
                ("surface.elements".to_owned(), vec![serde_json::json!(FIGURE_ELEMENTS)]),
                ("uav.stay_on_reflection_side".to_owned(), vec![serde_json::json!(false)]),
            ]),
            beamformer: None,
        })?;
    }
    let compute_s = computing.elapsed().as_secs_f64();

    crate::figures::register_font()?;
    let mut written = Vec::new();
    let fig2a = fig2a_data(&plan.elements, &plan.seeds, &runs)?;
    write_data(&out, "fig2a", &fig2a, &fig2a_csv(&fig2a), &mut written)?;
    let seed = plan.seeds[0];
    let es = runs.get(Scheme::EnergySplitting, FIGURE_ELEMENTS, seed)?;
    let scenario = starris_channel::Scenario::validate(es.scenario.clone())?;
    let initial = Trajectory {
        label: "straight line (initial)".to_owned(),
        dashed: true,
        points_m: starris_channel::geometry::straight_line_m(&scenario),
    };
    let fig2b = fig2b_data(&runs, &scenario, seed, initial)?;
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

    let claims = crate::claims::decide(
        &fig2a,
        &runs,
        &plan.seeds,
        scenario.surface_position_m(),
        scenario.scenario().uav.stay_on_reflection_side,
    );
    let report = crate::report::report(&crate::report::ReportInput {
        plan,
        runs: &runs,
        unconstrained: &unconstrained,
        scenario: &scenario,
        fig2a: &fig2a,
        fig2c: &fig2c,
        claims: &claims,
        // The study varies the default scenario: it says nothing of another base.
        regimes: if plan.scenario.is_none() {
            crate::regimes::summary_for_paper(&root)
        } else {
            None
        },
        build_s,
        compute_s,
        computed: sweeper.computed,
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

pub(crate) fn write_data<T: Serialize>(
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

pub(crate) fn fig2b_csv(data: &Fig2b) -> String {
    let mut csv = String::from("trajectory,point,x_m,y_m\n");
    for t in &data.trajectories {
        for (i, p) in t.points_m.iter().enumerate() {
            csv += &format!("{},{},{},{}\n", csv_text(&t.label), i + 1, p[0], p[1]);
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
