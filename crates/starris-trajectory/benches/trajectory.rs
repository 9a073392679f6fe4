//! Criterion benchmarks of Algorithm 2 on the default scenario (N = 30, K = 5, M = 40) with
//! β = 1/2, θ = 0 and equal powers held: one P6 step and the whole loop.

use criterion::{Criterion, criterion_group, criterion_main};
use starris_trajectory::TrajectorySettings;

#[path = "../tests/common/mod.rs"]
mod common;

fn trajectory(c: &mut Criterion) {
    let (_, model, line, decisions) = common::held_decisions(starris_channel::Scenario::paper());
    let mut group = c.benchmark_group("trajectory");
    group.sample_size(20);
    let one_step = TrajectorySettings::default().with(|d| d.max_iterations = 1);
    group.bench_function("step/N30_K5", |b| {
        b.iter(|| {
            one_step
                .validate()
                .map(|o| common::propose(&o, &model, &line, &decisions).unwrap())
                .unwrap()
        })
    });
    let full = TrajectorySettings::default();
    group.bench_function("algorithm2/N30_K5", |b| {
        b.iter(|| {
            full.validate()
                .map(|o| common::propose(&o, &model, &line, &decisions).unwrap())
                .unwrap()
        })
    });
    group.finish();
}

criterion_group!(benches, trajectory);
criterion_main!(benches);
