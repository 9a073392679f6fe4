//! Criterion benchmarks of whole runs of Algorithm 4 (energy splitting): the small scenario on
//! one thread, the default scenario (N = 30, K = 5, M = 40) on two threads, the default
//! scenario with M = 256 and the `gradient` beamformer on two threads, and the default scenario
//! once per objective (MODEL.md §9) with `gradient` and with SROCR on two threads.

use criterion::{Criterion, criterion_group, criterion_main};
use starris::{
    BeamformingMethod, BeamformingSettings, JointSettings, ObjectiveKind, ObjectiveSpec, Scenario,
    Scheme,
};

fn joint(c: &mut Criterion) {
    let mut group = c.benchmark_group("joint");
    group.sample_size(10);
    let small = Scenario::small().validate().unwrap();
    let one = JointSettings::default().with(|d| d.threads = 1).validate().unwrap();
    group.bench_function("small_N6_M8_threads1", |b| {
        b.iter(|| one.run(&small, Scheme::EnergySplitting).unwrap())
    });
    let paper = Scenario::paper().validate().unwrap();
    let two = JointSettings::default().with(|d| d.threads = 2).validate().unwrap();
    group.bench_function("paper_N30_M40_threads2", |b| {
        b.iter(|| two.run(&paper, Scheme::EnergySplitting).unwrap())
    });
    let mut large = Scenario::paper();
    large.surface.elements = 256;
    let large = large.validate().unwrap();
    let beamforming =
        BeamformingSettings::default().with(|d| d.method = BeamformingMethod::Gradient);
    let gradient = JointSettings::default()
        .with(|d| {
            d.threads = 2;
            d.beamforming = beamforming;
        })
        .validate()
        .unwrap();
    group.bench_function("paper_N30_M256_gradient_threads2", |b| {
        b.iter(|| gradient.run(&large, Scheme::EnergySplitting).unwrap())
    });
    group.finish();
}

fn objectives(c: &mut Criterion) {
    let mut group = c.benchmark_group("objectives");
    group.sample_size(10);
    for method in [BeamformingMethod::Gradient, BeamformingMethod::Srocr] {
        let optimiser = JointSettings::default()
            .with(|d| {
                d.threads = 2;
                d.beamforming.method = method;
            })
            .validate()
            .unwrap();
        for kind in ObjectiveKind::ALL {
            let mut scenario = Scenario::paper();
            // The transmission users count twice in the weighted sum.
            let weights = vec![1.0, 1.0, 2.0, 2.0, 2.0];
            let weights = (kind == ObjectiveKind::WeightedSumRate).then_some(weights);
            scenario.objective = ObjectiveSpec { kind, weights, guarantee: None };
            let scenario = scenario.validate().unwrap();
            group.bench_function(format!("paper_N30_M40_threads2/{method}/{kind}"), |b| {
                b.iter(|| optimiser.run(&scenario, Scheme::EnergySplitting).unwrap())
            });
        }
    }
    group.finish();
}

criterion_group!(benches, joint, objectives);
criterion_main!(benches);
