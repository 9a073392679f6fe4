//! Criterion benchmarks: P3-shaped SDPs at M = 10…60 (K = 5) and the SDPLIB set.

use std::path::PathBuf;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use starris_sdp::{Settings, sdpa};

#[path = "../tests/common/mod.rs"]
mod common;

fn p3(c: &mut Criterion) {
    let solver = Settings::default().validate().expect("default settings are valid");
    let mut group = c.benchmark_group("p3");
    group.sample_size(20);
    for elements in [10, 20, 30, 40, 60] {
        // α = 0.5: an SROCR iteration with both rank constraints active.
        let instance = common::p3::p3_instance(elements, 5, 2, 0.5, elements as u64);
        group.bench_with_input(
            BenchmarkId::from_parameter(elements),
            &instance.problem,
            |b, problem| b.iter(|| solver.solve(problem)),
        );
    }
    group.finish();
}

fn sdplib(c: &mut Criterion) {
    let folder = std::env::var_os("STARRIS_SDPLIB").map(PathBuf::from).unwrap_or_else(|| {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/sdplib")
    });
    let solver = Settings::default().validate().expect("default settings are valid");
    let mut group = c.benchmark_group("sdplib");
    group.sample_size(10);
    for name in [
        "control1", "control2", "hinf1", "qap5", "theta1", "truss1", "truss3", "truss4", "gpp100",
        "mcp100", "infp1", "infd1", "arch0",
    ] {
        let Ok(text) = std::fs::read_to_string(folder.join(format!("{name}.dat-s"))) else {
            continue;
        };
        let problem = sdpa::read(&text).expect("SDPLIB files parse");
        group.bench_with_input(BenchmarkId::from_parameter(name), &problem, |b, problem| {
            b.iter(|| solver.solve(problem))
        });
    }
    group.finish();
}

criterion_group!(benches, p3, sdplib);
criterion_main!(benches);
