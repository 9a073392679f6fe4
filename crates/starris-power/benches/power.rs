//! Criterion benchmark of the power block: all 30 slots of the default scenario (K = 5, M = 40,
//! β = 1/2, θ = 0, straight line), from the poorest feasible start (all power to the weakest
//! user) and from the equal split (the state in later outer iterations).

use criterion::{Criterion, criterion_group, criterion_main};
use starris_channel::{
    ChannelModel, Scenario, SlotCoefficients, SurfaceKind, decisions_along,
    geometry::straight_line_m,
};
use starris_power::{PowerSettings, SlotProblem, equal_split, optimise_slots};

fn power(c: &mut Criterion) {
    let s = Scenario::paper().validate().unwrap();
    let model = ChannelModel::for_scenario(&s, SurfaceKind::EnergySplitting).unwrap();
    let line = straight_line_m(&s);
    let m = model.elements_per_side();
    let coefficients = SlotCoefficients::initial(SurfaceKind::EnergySplitting, m);
    let powers = equal_split(s.users(), s.max_power_w());
    let decisions = decisions_along(&model, &line, &coefficients, &powers).unwrap();
    let gains: Vec<Vec<f64>> = (0..s.slots())
        .map(|n| model.slot(n, line[n]).unwrap().gains(&coefficients).unwrap())
        .collect();
    let orders: Vec<_> = decisions.into_iter().map(|d| d.order).collect();
    let budget = s.max_power_w();
    let weakest: Vec<Vec<f64>> = orders
        .iter()
        .map(|o| {
            let mut p = vec![0.0; s.users()];
            p[o.as_slice()[0]] = budget;
            p
        })
        .collect();
    let equal = powers;
    let settings = PowerSettings::default();
    let mut group = c.benchmark_group("power");
    for (name, starts) in [
        ("block/N30_K5/weakest_start", weakest.clone()),
        ("block/N30_K5/equal_start", vec![equal; s.slots()]),
    ] {
        let problems: Vec<SlotProblem<'_>> = (0..s.slots())
            .map(|n| SlotProblem { gains: &gains[n], order: &orders[n], start_w: &starts[n] })
            .collect();
        group.bench_function(name, |b| {
            b.iter(|| optimise_slots(&problems, budget, 1.0, &settings).unwrap())
        });
    }
    group.finish();
}

criterion_group!(benches, power);
criterion_main!(benches);
