//! Developer aid: the beamforming block on the default scenario along the straight line (equal
//! powers) for one surface kind (argument: es | ms | cp; default es), printing per-slot numbers.
#![allow(clippy::print_stdout)]

#[path = "../tests/common/mod.rs"]
mod common;

use starris_channel::{BlockControl, BlockInput, BlockOptimiser, Scenario, SurfaceKind};
use starris_srocr::{BeamformingMethod, BeamformingSettings};

fn main() {
    let kind = match std::env::args().nth(1).as_deref() {
        Some("ms") => SurfaceKind::ModeSelection,
        Some("cp") => SurfaceKind::ConventionalPair,
        _ => SurfaceKind::EnergySplitting,
    };
    let threads = std::env::var("THREADS").ok().and_then(|t| t.parse().ok()).unwrap_or(1);
    // SCENARIO (a TOML file) replaces the default scenario.
    let scenario = std::env::var("SCENARIO").map_or_else(
        |_| Scenario::paper(),
        |file| Scenario::from_toml(&std::fs::read_to_string(file).unwrap()).unwrap(),
    );
    let (model, line, decisions) = common::straight_line(scenario, kind);
    let method =
        std::env::args().nth(2).map_or(Ok(BeamformingMethod::Srocr), |m| m.parse()).unwrap();
    let beamformer = BeamformingSettings::default().with(|d| d.method = method).validate().unwrap();
    let started = std::time::Instant::now();
    let slots = beamformer
        .propose(
            &BlockInput::new(&model, &line, &decisions).unwrap(),
            &BlockControl::new(threads).unwrap(),
        )
        .unwrap()
        .report
        .slots;
    let elapsed = started.elapsed();
    let (mut before, mut after) = (0.0, 0.0);
    for (n, slot) in slots.iter().enumerate() {
        before += slot.exact_before_bps_hz;
        after += slot.exact_after_bps_hz;
        println!(
            "slot {n:2}: {:8.4} -> {:8.4}  sdp {:8.4}  it {:2}  ratio [{:.6}, {:.6}]  {:?}{}  {:.0} ms",
            slot.exact_before_bps_hz,
            slot.exact_after_bps_hz,
            slot.sdp_objective_bps_hz,
            slot.iterations,
            slot.rank_ratio.reflection,
            slot.rank_ratio.transmission,
            slot.status,
            if slot.fell_back { " (fell back)" } else { "" },
            slot.time.as_secs_f64() * 1e3
        );
    }
    println!(
        "{kind:?}, {method}: total {before:.4} -> {after:.4} bit/s/Hz (+{:.4}), average {:.4} -> {:.4}; {:.2} s on {threads} thread(s)",
        after - before,
        before / slots.len() as f64,
        after / slots.len() as f64,
        elapsed.as_secs_f64()
    );
}
