//! Algorithm 4: the outer loop over the beamforming, trajectory and power blocks, its settings,
//! its trace, and the progress events it reports to the caller.

use std::collections::BTreeMap;
use std::time::{Duration, Instant};

use serde::{Deserialize, Serialize};
use starris_channel::{ChannelModel, SlotDecision, ValidScenario, evaluate_rates};
use starris_power::{PowerSettings, SlotProblem, SlotStatus, optimise_slots};
use starris_srocr::{Beamformer, BeamformingSettings, SrocrStatus};
use starris_trajectory::{TrajectorySettings, TrajectoryStatus, optimise_trajectory};

use crate::error::StarrisError;
use crate::initial::initial_point;
use crate::result::RunResult;
use crate::scheme::Scheme;

/// Settings of a joint run, checked by [`JointSettings::validate`].
///
/// | field | default | meaning |
/// |---|---|---|
/// | `relative_tolerance` | 1e-3 | stop when an outer iteration gains less than this fraction (MODEL.md §6's δ'') |
/// | `max_outer_iterations` | 20 | cap on outer iterations |
/// | `threads` | 1 | threads of the beamforming block (its slots are independent) |
/// | `beamforming`, `trajectory`, `power` | each crate's defaults | the blocks' own settings |
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct JointSettings {
    /// Relative improvement of one outer iteration below which the run has converged.
    pub relative_tolerance: f64,
    /// Cap on outer iterations.
    pub max_outer_iterations: usize,
    /// Threads of the beamforming block. Results do not depend on it.
    pub threads: usize,
    /// Algorithm 1's settings.
    pub beamforming: BeamformingSettings,
    /// Algorithm 2's settings.
    pub trajectory: TrajectorySettings,
    /// Algorithm 3's settings.
    pub power: PowerSettings,
}

impl Default for JointSettings {
    fn default() -> JointSettings {
        JointSettings {
            relative_tolerance: 1e-3,
            max_outer_iterations: 20,
            threads: 1,
            beamforming: BeamformingSettings::default(),
            trajectory: TrajectorySettings::default(),
            power: PowerSettings::default(),
        }
    }
}

impl JointSettings {
    /// Checks every setting, the blocks' included, and returns the optimiser that runs with them.
    pub fn validate(self) -> Result<JointOptimiser, StarrisError> {
        if !(self.relative_tolerance.is_finite() && self.relative_tolerance > 0.0) {
            return Err(StarrisError::InvalidSetting {
                field: "relative_tolerance",
                reason: "must be finite and positive",
            });
        }
        if self.max_outer_iterations == 0 {
            return Err(StarrisError::InvalidSetting {
                field: "max_outer_iterations",
                reason: "must be at least 1",
            });
        }
        if self.threads == 0 || self.threads > MAX_THREADS {
            return Err(StarrisError::InvalidSetting {
                field: "threads",
                reason: "must be at least 1 and at most 1024",
            });
        }
        let beamformer = self.beamforming.validate()?;
        self.trajectory.validate()?;
        self.power.validate().map_err(StarrisError::PowerSettings)?;
        Ok(JointOptimiser { settings: self, beamformer })
    }
}

/// The most threads a run accepts (a guard against a typo that would start a million).
pub const MAX_THREADS: usize = 1024;

/// The three blocks of Algorithm 4, in the order they run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Block {
    /// Surface coefficients (Algorithm 1).
    Beamforming,
    /// UAV trajectory (Algorithm 2).
    Trajectory,
    /// NOMA power split (Algorithm 3).
    Power,
}

/// One block of one outer iteration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BlockRecord {
    /// The outer iteration, from 1.
    pub iteration: usize,
    /// The block.
    pub block: Block,
    /// Exact objective Σ_n Σ_k R_kn before the block, bit/s/Hz.
    pub objective_before_bps_hz: f64,
    /// Exact objective of the block's output, recomputed from the channel model.
    pub objective_after_bps_hz: f64,
    /// Whether the output was kept (it is kept only if the objective did not decrease).
    pub accepted: bool,
    /// Wall time of the block in seconds.
    pub time_s: f64,
    /// The block's own statuses, counted: per slot for beamforming and power (`converged`,
    /// `delta-floor`, `optimal`, …, plus `fell-back` for slots that kept their start), one for
    /// the trajectory, with `steps` its number of P6 solves.
    pub status: BTreeMap<String, usize>,
}

/// How the outer loop ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RunStatus {
    /// An outer iteration gained less than the relative tolerance.
    Converged,
    /// The iteration cap was reached first.
    IterationLimit,
}

/// What the optimiser reports after each block, for progress displays.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    /// The outer iteration, from 1.
    pub iteration: usize,
    /// The cap on outer iterations.
    pub max_iterations: usize,
    /// The block just finished.
    pub block: Block,
    /// Blocks per outer iteration for this scheme.
    pub blocks_per_iteration: usize,
    /// The exact objective now, bit/s/Hz.
    pub objective_bps_hz: f64,
}

/// Runs Algorithm 4; built by [`JointSettings::validate`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointOptimiser {
    settings: JointSettings,
    beamformer: Beamformer,
}

/// Σ_n Σ_k R_kn of a configuration.
fn objective(
    model: &ChannelModel,
    trajectory_m: &[[f64; 2]],
    decisions: &[SlotDecision],
) -> Result<f64, StarrisError> {
    Ok(evaluate_rates(model, trajectory_m, decisions)?.objective_bps_hz)
}

/// A status name in the trace's counts.
fn count(counts: &mut BTreeMap<String, usize>, name: &str) {
    *counts.entry(name.to_owned()).or_default() += 1;
}

/// The current point of the outer loop.
struct Point {
    trajectory_m: Vec<[f64; 2]>,
    decisions: Vec<SlotDecision>,
    objective_bps_hz: f64,
}

/// A block's proposal and its statuses.
struct Proposal {
    trajectory_m: Vec<[f64; 2]>,
    decisions: Vec<SlotDecision>,
    status: BTreeMap<String, usize>,
}

impl JointOptimiser {
    /// The settings it runs with.
    pub fn settings(&self) -> &JointSettings {
        &self.settings
    }

    /// Runs `scheme` on `scenario` without progress reports.
    pub fn run(&self, scenario: &ValidScenario, scheme: Scheme) -> Result<RunResult, StarrisError> {
        self.run_with_progress(scenario, scheme, &mut |_| {})
    }

    /// Algorithm 4 (MODEL.md §6). From the initial point (straight line at uniform speed, equal
    /// powers, β as [`starris_channel::SlotCoefficients::initial`] with phases aligned to the
    /// strongest user of each side, or random ones for [`Scheme::RandomPhase`]), each outer
    /// iteration refreshes every slot's decoding order to its gains, then runs the scheme's
    /// blocks in the letter's order: beamforming, trajectory, power. A block's output is kept
    /// only if the exact objective, recomputed from the channel model, does not decrease, so the
    /// trace is monotone. The loop stops when an iteration gains less than
    /// `relative_tolerance` of the objective, or at `max_outer_iterations`. `progress` is called
    /// after every block.
    pub fn run_with_progress(
        &self,
        scenario: &ValidScenario,
        scheme: Scheme,
        progress: &mut dyn FnMut(&Progress),
    ) -> Result<RunResult, StarrisError> {
        let started = Instant::now();
        let s = &self.settings;
        let model = ChannelModel::for_scenario(scenario, scheme.surface())?;
        let (trajectory_m, decisions) = initial_point(&model, scheme)?;
        let initial_objective_bps_hz = objective(&model, &trajectory_m, &decisions)?;
        let mut point =
            Point { trajectory_m, decisions, objective_bps_hz: initial_objective_bps_hz };
        let blocks = scheme.blocks();
        let mut trace = Vec::new();
        let mut block_time = BTreeMap::<Block, Duration>::new();
        let mut status = RunStatus::IterationLimit;
        let mut iterations = 0;
        let mut resorted_slots = Vec::new();
        for iteration in 1..=s.max_outer_iterations {
            iterations = iteration;
            let start_objective = point.objective_bps_hz;
            resorted_slots.push(self.refresh_orders(&model, &mut point)?);
            for &block in &blocks {
                let block_started = Instant::now();
                let proposal = match block {
                    Block::Beamforming => self.beamforming(&model, &point)?,
                    Block::Trajectory => self.trajectory(&model, &point, scheme)?,
                    Block::Power => self.power(&model, &point)?,
                };
                let after = objective(&model, &proposal.trajectory_m, &proposal.decisions)?;
                let before = point.objective_bps_hz;
                let accepted = after >= before;
                if accepted {
                    point = Point {
                        trajectory_m: proposal.trajectory_m,
                        decisions: proposal.decisions,
                        objective_bps_hz: after,
                    };
                }
                let elapsed = block_started.elapsed();
                *block_time.entry(block).or_default() += elapsed;
                trace.push(BlockRecord {
                    iteration,
                    block,
                    objective_before_bps_hz: before,
                    objective_after_bps_hz: after,
                    accepted,
                    time_s: elapsed.as_secs_f64(),
                    status: proposal.status,
                });
                progress(&Progress {
                    iteration,
                    max_iterations: s.max_outer_iterations,
                    block,
                    blocks_per_iteration: blocks.len(),
                    objective_bps_hz: point.objective_bps_hz,
                });
            }
            let gained = point.objective_bps_hz - start_objective;
            if gained <= s.relative_tolerance * start_objective.abs() {
                status = RunStatus::Converged;
                break;
            }
        }
        let seconds = |block| block_time.get(&block).map_or(0.0, Duration::as_secs_f64);
        let timings = crate::result::Timings {
            total_s: started.elapsed().as_secs_f64(),
            beamforming_s: seconds(Block::Beamforming),
            trajectory_s: seconds(Block::Trajectory),
            power_s: seconds(Block::Power),
        };
        crate::result::RunResult::assemble(crate::result::Assembly {
            model: &model,
            scheme,
            settings: *s,
            trajectory_m: &point.trajectory_m,
            decisions: &point.decisions,
            initial_objective_bps_hz,
            status,
            outer_iterations: iterations,
            resorted_slots,
            trace,
            timings,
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
            point.objective_bps_hz = objective(model, &point.trajectory_m, &point.decisions)?;
        }
        Ok(changed)
    }

    fn beamforming(&self, model: &ChannelModel, point: &Point) -> Result<Proposal, StarrisError> {
        let slots = self.beamformer.optimise_slots(
            model,
            &point.trajectory_m,
            &point.decisions,
            self.settings.threads,
        )?;
        let mut status = BTreeMap::new();
        for slot in &slots {
            count(
                &mut status,
                match slot.status {
                    SrocrStatus::Converged => "converged",
                    SrocrStatus::DeltaFloor => "delta-floor",
                    SrocrStatus::IterationLimit => "iteration-limit",
                    SrocrStatus::SolverTrouble(_) => "solver-trouble",
                    SrocrStatus::NothingToOptimise => "nothing-to-optimise",
                },
            );
            if slot.fell_back {
                count(&mut status, "fell-back");
            }
        }
        Ok(Proposal {
            trajectory_m: point.trajectory_m.clone(),
            decisions: slots.into_iter().map(|slot| slot.decision).collect(),
            status,
        })
    }

    fn trajectory(
        &self,
        model: &ChannelModel,
        point: &Point,
        scheme: Scheme,
    ) -> Result<Proposal, StarrisError> {
        // A scheme that does not optimise the surface (random phases) keeps its coefficients
        // as drawn: turning them with the UAV would be an optimisation of its own.
        let mut settings = self.settings.trajectory;
        settings.coefficients_follow_uav &= scheme.optimises_coefficients();
        let result = optimise_trajectory(model, &point.decisions, &point.trajectory_m, &settings)?;
        let mut status = BTreeMap::new();
        count(
            &mut status,
            match result.status {
                TrajectoryStatus::Converged => "converged",
                TrajectoryStatus::TrustRegionFloor => "trust-region-floor",
                TrajectoryStatus::IterationLimit => "iteration-limit",
            },
        );
        status.insert("steps".to_owned(), result.trace.len());
        Ok(Proposal { trajectory_m: result.trajectory_m, decisions: result.decisions, status })
    }

    fn power(&self, model: &ChannelModel, point: &Point) -> Result<Proposal, StarrisError> {
        let gains = point
            .decisions
            .iter()
            .enumerate()
            .map(|(n, d)| Ok(model.slot(n, point.trajectory_m[n])?.gains(&d.coefficients)?))
            .collect::<Result<Vec<_>, StarrisError>>()?;
        let problems: Vec<SlotProblem<'_>> = point
            .decisions
            .iter()
            .zip(&gains)
            .map(|(d, g)| SlotProblem { gains: g, order: &d.order, start_w: &d.powers_w })
            .collect();
        let solved = optimise_slots(
            &problems,
            model.scenario().max_power_w(),
            model.noise_power(),
            &self.settings.power,
        )
        .map_err(|(slot, error)| StarrisError::Power { slot, error })?;
        let mut status = BTreeMap::new();
        let mut decisions = point.decisions.clone();
        for (decision, slot) in decisions.iter_mut().zip(solved) {
            count(
                &mut status,
                match slot.status {
                    SlotStatus::Optimal => "optimal",
                    SlotStatus::Converged => "converged",
                    SlotStatus::IterationLimit => "iteration-limit",
                    SlotStatus::SolverTrouble(_) => "solver-trouble",
                },
            );
            decision.powers_w = slot.powers_w;
        }
        Ok(Proposal { trajectory_m: point.trajectory_m.clone(), decisions, status })
    }
}
