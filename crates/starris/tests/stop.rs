//! A run can be cancelled from another thread: once the stop flag is set it ends with
//! `StarrisError::Stopped` at the next step of whichever block is running (a slot or an SDP of
//! the beamforming block, a P6 solve of the trajectory block, a slot or a P8 solve of the power
//! block), and an unset flag changes nothing.

use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use starris::{Block, JointSettings, Progress, Scenario, Scheme, Stage, StarrisError};

#[test]
fn a_set_flag_stops_the_run_and_an_unset_one_changes_nothing() {
    let optimiser = JointSettings::default().with(|d| d.threads = 1).validate().unwrap();
    let scenario = Scenario::small().validate().unwrap();
    let plain = optimiser.run(&scenario, Scheme::EnergySplitting).unwrap();
    let never = AtomicBool::new(false);
    let unstopped = optimiser
        .run_until(&scenario, Scheme::EnergySplitting, &|_: &Progress| {}, &never)
        .unwrap();
    assert_eq!(plain.objective_bps_hz.to_bits(), unstopped.objective_bps_hz.to_bits());
    assert_eq!(plain.trajectory_m, unstopped.trajectory_m);

    // Set before the run: no block step runs.
    let set = AtomicBool::new(true);
    let events = Mutex::new(0);
    let early = optimiser.run_until(
        &scenario,
        Scheme::EnergySplitting,
        &|_: &Progress| *events.lock().unwrap() += 1,
        &set,
    );
    assert!(matches!(early, Err(StarrisError::Stopped)), "{early:?}");
    assert_eq!(*events.lock().unwrap(), 0);
}

/// Every progress event of a run on the small scenario whose observer sets the stop flag at the
/// first step `block` reports.
fn stopped_at_first_step_of(block: Block) -> Vec<Progress> {
    let optimiser = JointSettings::default().with(|d| d.threads = 1).validate().unwrap();
    let scenario = Scenario::small().validate().unwrap();
    let stop = AtomicBool::new(false);
    let seen = Mutex::new(Vec::new());
    let outcome = optimiser.run_until(
        &scenario,
        Scheme::EnergySplitting,
        &|p: &Progress| {
            seen.lock().unwrap().push(*p);
            if p.block == block && matches!(p.stage, Stage::Step(_)) {
                stop.store(true, Ordering::Relaxed);
            }
        },
        &stop,
    );
    assert!(matches!(outcome, Err(StarrisError::Stopped)), "{block}: {outcome:?}");
    seen.into_inner().unwrap()
}

#[test]
fn each_block_stops_at_its_next_step() {
    for block in [Block::Beamforming, Block::Trajectory, Block::Power] {
        let seen = stopped_at_first_step_of(block);
        let first = seen
            .iter()
            .position(|p| p.block == block && matches!(p.stage, Stage::Step(_)))
            .unwrap_or_else(|| panic!("{block} reported no step"));
        // The event that set the flag is the last one: the block checked before its next step
        // and stopped there, and neither it nor a later block reported anything more.
        assert_eq!(first + 1, seen.len(), "{block}: {:?}", &seen[first..]);
        // It stopped in the first iteration, inside the block: earlier blocks finished.
        assert!(seen.iter().all(|p| p.iteration == 1), "{block}");
        let finished: Vec<Block> = seen
            .iter()
            .filter(|p| matches!(p.stage, Stage::Finished { .. }))
            .map(|p| p.block)
            .collect();
        let earlier: Vec<Block> = [Block::Beamforming, Block::Trajectory, Block::Power]
            .into_iter()
            .take_while(|b| *b != block)
            .collect();
        assert_eq!(finished, earlier, "{block}");
    }
}

#[test]
fn another_thread_stops_a_beamforming_block_between_slots() {
    // A scenario whose one beamforming block takes far longer than the wait below.
    let mut raw = Scenario::paper();
    raw.surface.elements = 40;
    raw.propagation.direct_link = false;
    let scenario = raw.validate().unwrap();
    let optimiser = JointSettings::default().with(|d| d.threads = 1).validate().unwrap();
    let stop = AtomicBool::new(false);
    let blocks_done = Mutex::new(0);
    let outcome = std::thread::scope(|scope| {
        scope.spawn(|| {
            std::thread::sleep(Duration::from_millis(200));
            stop.store(true, Ordering::Relaxed);
        });
        optimiser.run_until(
            &scenario,
            Scheme::EnergySplitting,
            &|p: &Progress| {
                if matches!(p.stage, Stage::Finished { .. }) {
                    *blocks_done.lock().unwrap() += 1;
                }
            },
            &stop,
        )
    });
    assert!(matches!(outcome, Err(StarrisError::Stopped)), "{outcome:?}");
    // Stopped inside the first beamforming block (tens of seconds here), not after it.
    assert_eq!(*blocks_done.lock().unwrap(), 0);
}
