//! Algorithm 4: the outer loop over the beamforming, trajectory and power blocks, which keeps a
//! block's output only if the exact objective does not decrease.

use std::collections::BTreeMap;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

use starris_channel::{
    Block, BlockControl, BlockEvent, BlockInput, BlockOptimiser, BlockReport, ChannelModel,
    Observer, SlotDecision, Standing, StatusCounts, Termination, ValidScenario, evaluate_rates,
};
use starris_power::PowerOptimiser;
use starris_srocr::Beamformer;
use starris_trajectory::TrajectoryOptimiser;

use crate::error::StarrisError;
use crate::initial::initial_point;
use crate::record::{BlockRecord, ObjectiveStep, Progress, Stage};
use crate::result::{Assembly, RunResult, Timings};
use crate::scheme::Scheme;
use crate::settings::{JointSettings, MAX_THREADS};

impl JointSettings {
    /// Checks every setting, the blocks' included, and returns the optimiser that runs with them.
    pub fn validate(self) -> Result<JointOptimiser, StarrisError> {
        if !(self.relative_tolerance.is_finite() && self.relative_tolerance > 0.0) {
            return Err(StarrisError::InvalidSetting {
                field: "relative_tolerance",
                value: self.relative_tolerance,
                reason: "must be finite and positive",
            });
        }
        if self.max_outer_iterations == 0 {
            return Err(StarrisError::InvalidSetting {
                field: "max_outer_iterations",
                value: self.max_outer_iterations as f64,
                reason: "must be at least 1",
            });
        }
        if self.threads == 0 || self.threads > MAX_THREADS {
            return Err(StarrisError::InvalidSetting {
                field: "threads",
                value: self.threads as f64,
                reason: "must be at least 1 and at most 1024",
            });
        }
        let beamformer = self.beamforming.validate()?;
        let trajectory = self.trajectory.validate()?;
        let power = self.power.validate()?;
        Ok(JointOptimiser { settings: self, beamformer, trajectory, power })
    }
}

/// Runs Algorithm 4; built by [`JointSettings::validate`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointOptimiser {
    settings: JointSettings,
    beamformer: Beamformer,
    trajectory: TrajectoryOptimiser,
    power: PowerOptimiser,
}

/// Where a configuration stands: Σ_n Σ_k R_kn and the run's objective (MODEL.md §9).
fn stand(
    model: &ChannelModel,
    trajectory_m: &[[f64; 2]],
    decisions: &[SlotDecision],
) -> Result<(f64, Standing), StarrisError> {
    let report = evaluate_rates(model, trajectory_m, decisions)?;
    let standing = model.scenario().objective().standing(&report.rate_bps_hz);
    Ok((report.objective_bps_hz, standing))
}

/// Refuses proportional fairness where a user's flight rate is 0 at the initial point `rates`:
/// every power is positive there, so that user has no channel at all under the scheme and
/// Σ ln R̄_k is −∞ everywhere.
fn refuse_unreachable(
    model: &ChannelModel,
    scheme: Scheme,
    rates_bps_hz: &[Vec<f64>],
) -> Result<(), StarrisError> {
    let s = model.scenario();
    if s.objective().kind() != starris_channel::ObjectiveKind::ProportionalFairness {
        return Ok(());
    }
    let flight = starris_channel::flight_rates_bps_hz(rates_bps_hz, s.users());
    let names: Vec<&str> = (0..s.users())
        .filter(|&k| flight[k] <= 0.0 || flight[k].is_nan())
        .map(|k| s.scenario().users[k].name.as_str())
        .collect();
    if names.is_empty() {
        return Ok(());
    }
    Err(StarrisError::UnreachableUsers { scheme: scheme.to_string(), users: names.join(", ") })
}

/// The current point of the outer loop.
struct Point {
    trajectory_m: Vec<[f64; 2]>,
    decisions: Vec<SlotDecision>,
    objective_bps_hz: f64,
    standing: Standing,
}

/// A block's proposal and its statuses.
struct Proposal {
    trajectory_m: Vec<[f64; 2]>,
    decisions: Vec<SlotDecision>,
    status: StatusCounts,
}

/// One block's proposal through the contract.
fn propose<B: BlockOptimiser>(
    block: &B,
    input: &BlockInput<'_>,
    control: &BlockControl<'_>,
) -> Result<Proposal, StarrisError>
where
    StarrisError: From<B::Error>,
{
    let outcome = block.propose(input, control)?;
    Ok(Proposal {
        status: outcome.report.counts(),
        trajectory_m: outcome.trajectory_m,
        decisions: outcome.decisions,
    })
}

impl JointOptimiser {
    /// The settings it runs with.
    pub fn settings(&self) -> &JointSettings {
        &self.settings
    }

    /// Runs `scheme` on `scenario` without progress reports.
    pub fn run(&self, scenario: &ValidScenario, scheme: Scheme) -> Result<RunResult, StarrisError> {
        self.run_with_progress(scenario, scheme, &|_: &Progress| {})
    }

    /// Algorithm 4 (MODEL.md §6). From the initial point (straight line at uniform speed, equal
    /// powers, β as [`starris_channel::SlotCoefficients::initial`] with phases aligned to the
    /// strongest user of each side, or random ones for [`Scheme::RandomPhase`]), each outer
    /// iteration refreshes every slot's decoding order to its gains, then runs the scheme's
    /// blocks in the letter's order: beamforming, trajectory, power. A block's output is kept
    /// only if the exact objective, recomputed from the channel model, does not decrease, so the
    /// trace is monotone. The loop stops when an iteration gains less than
    /// `relative_tolerance` of the objective, or at `max_outer_iterations`. `progress` observes
    /// every step of every block (a slot, a P6 solve; from the block's threads) and the end of
    /// every block ([`Stage`]).
    pub fn run_with_progress(
        &self,
        scenario: &ValidScenario,
        scheme: Scheme,
        progress: &dyn Observer<Progress>,
    ) -> Result<RunResult, StarrisError> {
        self.run_until(scenario, scheme, progress, &AtomicBool::new(false))
    }

    /// [`JointOptimiser::run_with_progress`] that another thread can cancel: once `stop` is set
    /// the run ends with [`StarrisError::Stopped`] at the next check, without a result. Every
    /// block checks before each of its steps: a slot and an SDP of the beamforming block, a P6
    /// solve of the trajectory block, a slot and a P8 solve of the power block.
    pub fn run_until(
        &self,
        scenario: &ValidScenario,
        scheme: Scheme,
        progress: &dyn Observer<Progress>,
        stop: &AtomicBool,
    ) -> Result<RunResult, StarrisError> {
        let started = Instant::now();
        let s = &self.settings;
        let model = ChannelModel::for_scenario(scenario, scheme.surface())?;
        let (trajectory_m, decisions) = initial_point(&model, scheme, s.start)?;
        let initial = evaluate_rates(&model, &trajectory_m, &decisions)?;
        refuse_unreachable(&model, scheme, &initial.rate_bps_hz)?;
        let initial_objective_bps_hz = initial.objective_bps_hz;
        let standing = scenario.objective().standing(&initial.rate_bps_hz);
        let initial_standing = standing.clone();
        let mut point =
            Point { trajectory_m, decisions, objective_bps_hz: initial_objective_bps_hz, standing };
        let blocks = scheme.blocks();
        let mut trace = Vec::new();
        let mut block_time = BTreeMap::<Block, Duration>::new();
        let mut status = Termination::IterationLimit;
        let mut iterations = 0;
        let mut resorted_slots = Vec::new();
        // The trajectory block of a scheme that does not optimise the surface (random phases)
        // keeps its coefficients as drawn: turning them with the UAV would be an optimisation
        // of its own.
        let trajectory = if scheme.optimises_coefficients() {
            self.trajectory
        } else {
            self.trajectory.holding_coefficients()
        };
        for iteration in 1..=s.max_outer_iterations {
            iterations = iteration;
            let start = (point.standing.value, point.standing.shortfall_bps_hz);
            resorted_slots.push(self.refresh_orders(&model, &mut point)?);
            for &block in &blocks {
                // What the block's reports say; each sets its own `stage`.
                let at = Progress {
                    iteration,
                    max_iterations: s.max_outer_iterations,
                    block,
                    blocks_per_iteration: blocks.len(),
                    objective_bps_hz: point.objective_bps_hz,
                    objective: scenario.objective().kind(),
                    objective_value: point.standing.value,
                    stage: Stage::Finished { accepted: false },
                };
                let record =
                    self.run_block(&model, &trajectory, &mut point, (at, progress), stop)?;
                *block_time.entry(block).or_default() += Duration::from_secs_f64(record.time_s);
                trace.push(record);
            }
            let end = (point.standing.value, point.standing.shortfall_bps_hz);
            if scenario.objective().converged(start, end, s.relative_tolerance) {
                status = Termination::Converged;
                break;
            }
        }
        if !point.standing.meets_guarantees() {
            status = Termination::GuaranteesUnmet;
        }
        let seconds = |block| block_time.get(&block).map_or(0.0, Duration::as_secs_f64);
        let timings = Timings {
            total_s: started.elapsed().as_secs_f64(),
            beamforming_s: seconds(Block::Beamforming),
            trajectory_s: seconds(Block::Trajectory),
            power_s: seconds(Block::Power),
        };
        RunResult::assemble(Assembly {
            model: &model,
            scheme,
            settings: *s,
            trajectory_m: &point.trajectory_m,
            decisions: &point.decisions,
            initial_objective_bps_hz,
            initial_standing: &initial_standing,
            status,
            outer_iterations: iterations,
            resorted_slots,
            trace,
            timings,
        })
    }

    /// One block through the contract from `point`, which it replaces if the exact standing
    /// does not fall ([`Standing::at_least`]: for the letter's sum rate, if the objective does
    /// not decrease); `at` is the progress report the block's steps and end are reported as.
    fn run_block(
        &self,
        model: &ChannelModel,
        trajectory: &TrajectoryOptimiser,
        point: &mut Point,
        (at, progress): (Progress, &dyn Observer<Progress>),
        stop: &AtomicBool,
    ) -> Result<BlockRecord, StarrisError> {
        let forward = |event: &BlockEvent| {
            progress.observe(&Progress { stage: Stage::Step(event.step), ..at })
        };
        let control =
            BlockControl::new(self.settings.threads)?.with_stop(stop).with_observer(&forward);
        control.check()?;
        let started = Instant::now();
        let input = BlockInput::new(model, &point.trajectory_m, &point.decisions)?;
        let proposal = match at.block {
            Block::Beamforming => propose(&self.beamformer, &input, &control)?,
            Block::Trajectory => propose(trajectory, &input, &control)?,
            Block::Power => propose(&self.power, &input, &control)?,
        };
        let (after, standing) = stand(model, &proposal.trajectory_m, &proposal.decisions)?;
        let before = point.objective_bps_hz;
        let accepted = standing.at_least(&point.standing);
        let objective = (!model.scenario().objective().is_letters()).then_some(ObjectiveStep {
            value_before: point.standing.value,
            value_after: standing.value,
            shortfall_before_bps_hz: point.standing.shortfall_bps_hz,
            shortfall_after_bps_hz: standing.shortfall_bps_hz,
        });
        let time_s = started.elapsed().as_secs_f64();
        if accepted {
            *point = Point {
                trajectory_m: proposal.trajectory_m,
                decisions: proposal.decisions,
                objective_bps_hz: after,
                standing,
            };
        }
        progress.observe(&Progress {
            objective_bps_hz: point.objective_bps_hz,
            objective_value: point.standing.value,
            stage: Stage::Finished { accepted },
            ..at
        });
        Ok(BlockRecord {
            iteration: at.iteration,
            block: at.block,
            objective_before_bps_hz: before,
            objective_after_bps_hz: after,
            accepted,
            time_s,
            status: proposal.status,
            objective,
        })
    }

    /// Re-sorts every slot's decoding order to its current gains (MODEL.md §2); returns how many
    /// slots changed. The blocks keep their outputs in gain order, so this is a guard.
    fn refresh_orders(
        &self,
        model: &ChannelModel,
        point: &mut Point,
    ) -> Result<usize, StarrisError> {
        let mut changed = 0;
        for (n, decision) in point.decisions.iter_mut().enumerate() {
            let gains = model.slot(n, point.trajectory_m[n])?.gains(&decision.coefficients)?;
            changed += usize::from(decision.resort_to_gains(&gains));
        }
        if changed > 0 {
            (point.objective_bps_hz, point.standing) =
                stand(model, &point.trajectory_m, &point.decisions)?;
        }
        Ok(changed)
    }
}
