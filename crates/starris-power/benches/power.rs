//! Criterion benchmark of the power block: all 30 slots of the default scenario (K = 5, M = 40,
//! β = 1/2, θ = 0, straight line), from the poorest feasible start (all power to the weakest
//! user) and from the equal split (the state in later outer iterations).

use criterion::{Criterion, criterion_group, criterion_main};
use starris_channel::{
    BlockControl, BlockInput, BlockOptimiser, ChannelModel, Scenario, SlotCoefficients,
    SurfaceKind, decisions_along, geometry::straight_line_m,
};
use starris_power::{PowerSettings, equal_split};

fn power(c: &mut Criterion) {
    let s = Scenario::paper().validate().unwrap();
    let model = ChannelModel::for_scenario(&s, SurfaceKind::EnergySplitting).unwrap();
    let line = straight_line_m(&s);
    let m = model.elements_per_side();
    let coefficients = SlotCoefficients::initial(SurfaceKind::EnergySplitting, m);
    let powers = equal_split(s.users(), s.max_power_w());
    let decisions = decisions_along(&model, &line, &coefficients, &powers).unwrap();
    let weakest: Vec<_> = decisions
        .iter()
        .map(|d| {
            let mut weakest = d.clone();
            weakest.powers_w = vec![0.0; s.users()];
            weakest.powers_w[d.order.as_slice()[0]] = s.max_power_w();
            weakest
        })
        .collect();
    let optimiser = PowerSettings::default().validate().unwrap();
    let mut group = c.benchmark_group("power");
    for (name, starts) in
        [("block/N30_K5/weakest_start", &weakest), ("block/N30_K5/equal_start", &decisions)]
    {
        group.bench_function(name, |b| {
            b.iter(|| {
                let input = BlockInput::new(&model, &line, starts).unwrap();
                optimiser.propose(&input, &BlockControl::single_thread()).unwrap()
            })
        });
    }
    group.finish();
}

criterion_group!(benches, power);
criterion_main!(benches);
