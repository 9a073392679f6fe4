//! Criterion benchmarks of Algorithm 1 (energy splitting) on the default scenario along the
//! straight line with equal powers: one mid-flight slot (n = 15) at M = 10…50, and the whole
//! 30-slot block at M = 40 on one and on two threads; the fast beamformers (`aligned`,
//! `gradient`) on the same slot at M = 10…1024 (group `fast`), to be read against `srocr/slot`.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use starris_channel::{BlockControl, BlockInput, BlockOptimiser, Scenario, SurfaceKind};
use starris_srocr::{BeamformingMethod, BeamformingSettings, SlotBeamformingInput};

#[path = "../tests/common/mod.rs"]
mod common;

fn srocr(c: &mut Criterion) {
    let beamformer = BeamformingSettings::default().validate().unwrap();
    let mut group = c.benchmark_group("srocr");
    group.sample_size(10);
    for elements in [10, 20, 30, 40, 50] {
        let mut scenario = Scenario::paper();
        scenario.surface.elements = elements;
        let (model, line, decisions) =
            common::straight_line(scenario, SurfaceKind::EnergySplitting);
        let channel = model.slot(15, line[15]).unwrap();
        let input = SlotBeamformingInput::from_decision(
            &channel,
            SurfaceKind::EnergySplitting,
            &decisions[15],
            1.0,
        );
        group.bench_with_input(BenchmarkId::new("slot", elements), &input, |b, input| {
            b.iter(|| beamformer.optimise_slot(input).unwrap())
        });
    }
    let (model, line, decisions) =
        common::straight_line(Scenario::paper(), SurfaceKind::EnergySplitting);
    for threads in [1, 2] {
        group.bench_function(BenchmarkId::new("block_M40_N30_threads", threads), |b| {
            b.iter(|| {
                beamformer
                    .propose(
                        &BlockInput::new(&model, &line, &decisions).unwrap(),
                        &BlockControl::new(threads).unwrap(),
                    )
                    .unwrap()
            })
        });
    }
    group.finish();
}

fn fast(c: &mut Criterion) {
    let mut group = c.benchmark_group("fast");
    group.sample_size(20);
    for method in [BeamformingMethod::Aligned, BeamformingMethod::Gradient] {
        let beamformer =
            BeamformingSettings::default().with(|d| d.method = method).validate().unwrap();
        for elements in [10, 20, 30, 40, 50, 256, 1024] {
            let mut scenario = Scenario::paper();
            scenario.surface.elements = elements;
            let (model, line, decisions) =
                common::straight_line(scenario, SurfaceKind::EnergySplitting);
            let channel = model.slot(15, line[15]).unwrap();
            let input = SlotBeamformingInput::from_decision(
                &channel,
                SurfaceKind::EnergySplitting,
                &decisions[15],
                1.0,
            );
            let id = BenchmarkId::new(format!("{method}_slot"), elements);
            group.bench_with_input(id, &input, |b, input| {
                b.iter(|| beamformer.optimise_slot(input).unwrap())
            });
        }
    }
    group.finish();
}

criterion_group!(benches, srocr, fast);
criterion_main!(benches);
