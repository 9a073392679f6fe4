//! A run can be cancelled from another thread: once the stop flag is set it ends with
//! `StarrisError::Stopped` at the next block or slot, and an unset flag changes nothing.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use starris::{Block, JointSettings, Scenario, Scheme, StarrisError};

#[test]
fn a_set_flag_stops_the_run_and_an_unset_one_changes_nothing() {
    let optimiser = JointSettings { threads: 1, ..JointSettings::default() }.validate().unwrap();
    let scenario = Scenario::small().validate().unwrap();
    let plain = optimiser.run(&scenario, Scheme::EnergySplitting).unwrap();
    let never = AtomicBool::new(false);
    let unstopped =
        optimiser.run_until(&scenario, Scheme::EnergySplitting, &mut |_| {}, &never).unwrap();
    assert_eq!(plain.objective_bps_hz.to_bits(), unstopped.objective_bps_hz.to_bits());
    assert_eq!(plain.trajectory_m, unstopped.trajectory_m);

    // Set before the run: no block runs.
    let set = AtomicBool::new(true);
    let mut blocks = 0;
    let early = optimiser.run_until(&scenario, Scheme::EnergySplitting, &mut |_| blocks += 1, &set);
    assert!(matches!(early, Err(StarrisError::Stopped)), "{early:?}");
    assert_eq!(blocks, 0);

    // Set by the progress observer after the first beamforming block: the trajectory block
    // does not run.
    let stop = AtomicBool::new(false);
    let mut seen = Vec::new();
    let outcome = optimiser.run_until(
        &scenario,
        Scheme::EnergySplitting,
        &mut |p| {
            seen.push(p.block);
            stop.store(true, Ordering::Relaxed);
        },
        &stop,
    );
    assert!(matches!(outcome, Err(StarrisError::Stopped)), "{outcome:?}");
    assert_eq!(seen, [Block::Beamforming]);
}

#[test]
fn another_thread_stops_a_beamforming_block_between_slots() {
    // A scenario whose one beamforming block takes far longer than the wait below.
    let mut raw = Scenario::paper();
    raw.surface.elements = 40;
    raw.propagation.direct_link = false;
    let scenario = raw.validate().unwrap();
    let optimiser = JointSettings { threads: 1, ..JointSettings::default() }.validate().unwrap();
    let stop = AtomicBool::new(false);
    let mut blocks_done = 0;
    let outcome = std::thread::scope(|scope| {
        scope.spawn(|| {
            std::thread::sleep(Duration::from_millis(200));
            stop.store(true, Ordering::Relaxed);
        });
        optimiser.run_until(&scenario, Scheme::EnergySplitting, &mut |_| blocks_done += 1, &stop)
    });
    assert!(matches!(outcome, Err(StarrisError::Stopped)), "{outcome:?}");
    // Stopped inside the first beamforming block (tens of seconds here), not after it.
    assert_eq!(blocks_done, 0);
}
