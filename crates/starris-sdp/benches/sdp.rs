//! Criterion benchmarks: P3-shaped SDPs at M = 10…60 (K = 5) and the SDPLIB set.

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
    let folder = common::sdplib();
    let solver = Settings::default().validate().expect("default settings are valid");
    let mut group = c.benchmark_group("sdplib");
    group.sample_size(10);
    for name in [
        "control1", "control2", "hinf1", "qap5", "theta1", "truss1", "truss3", "truss4", "gpp100",
        "mcp100", "infp1", "infd1", "arch0",
    ] {
        let path = folder.join(format!("{name}.dat-s"));
        let text = std::fs::read_to_string(&path)
            .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
        let problem = sdpa::read(&text).expect("SDPLIB files parse");
        group.bench_with_input(BenchmarkId::from_parameter(name), &problem, |b, problem| {
            b.iter(|| solver.solve(problem))
        });
    }
    group.finish();
}

criterion_group!(benches, p3, sdplib);
criterion_main!(benches);
