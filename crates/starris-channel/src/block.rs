//! The contract of Algorithm 4's blocks: one input ([`BlockInput`]), one control
//! ([`BlockControl`]: threads, a stop flag, an observer) and one outcome ([`BlockOutcome`]),
//! implemented by each block crate's runner ([`BlockOptimiser`]).

use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use serde::{Deserialize, Serialize};

use crate::channel::ChannelModel;
use crate::error::{ChannelError, Reason};
use crate::objective::Objective;
use crate::rates::SlotDecision;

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

impl Block {
    /// The name results and progress lines use: `beamforming`, `trajectory`, `power`.
    pub fn name(self) -> &'static str {
        match self {
            Block::Beamforming => "beamforming",
            Block::Trajectory => "trajectory",
            Block::Power => "power",
        }
    }
}

impl std::fmt::Display for Block {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// How an iterative method ended: the one status vocabulary of the blocks (per slot or per
/// block) and of the joint loop. Each producer documents which of these it reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Termination {
    /// The point carries a certificate of global optimality (the power block's KKT test).
    Optimal,
    /// The method's own convergence test held.
    Converged,
    /// The iteration cap was reached first.
    IterationLimit,
    /// SROCR: halving the step Δ took it below its floor.
    DeltaFloor,
    /// Trajectory: rejected steps shrank the trust radius below its floor.
    TrustRegionFloor,
    /// A convex subproblem could not be solved; the best point found is kept.
    SolverTrouble,
    /// There was nothing to optimise (no surface).
    NothingToOptimise,
    /// A closed form was evaluated (no iteration to converge).
    ClosedForm,
    /// A joint run ended with a rate guarantee unmet (MODEL.md §9): not a solution.
    GuaranteesUnmet,
}

impl Termination {
    /// Every termination, in declaration order.
    pub const ALL: [Termination; 9] = [
        Termination::Optimal,
        Termination::Converged,
        Termination::IterationLimit,
        Termination::DeltaFloor,
        Termination::TrustRegionFloor,
        Termination::SolverTrouble,
        Termination::NothingToOptimise,
        Termination::ClosedForm,
        Termination::GuaranteesUnmet,
    ];

    /// The name in results and traces: `optimal`, `converged`, `iteration-limit`, `delta-floor`,
    /// `trust-region-floor`, `solver-trouble`, `nothing-to-optimise`, `closed-form`,
    /// `guarantees-unmet`.
    pub fn name(self) -> &'static str {
        match self {
            Termination::Optimal => "optimal",
            Termination::Converged => "converged",
            Termination::IterationLimit => "iteration-limit",
            Termination::DeltaFloor => "delta-floor",
            Termination::TrustRegionFloor => "trust-region-floor",
            Termination::SolverTrouble => "solver-trouble",
            Termination::NothingToOptimise => "nothing-to-optimise",
            Termination::ClosedForm => "closed-form",
            Termination::GuaranteesUnmet => "guarantees-unmet",
        }
    }

    /// The termination of this name, if any.
    pub fn from_name(name: &str) -> Option<Termination> {
        Termination::ALL.into_iter().find(|t| t.name() == name)
    }
}

impl std::fmt::Display for Termination {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A block's statuses, counted: how its slots (or the whole block) ended, how many slots kept
/// their start, and how many steps a whole-block method took. Results write it as one map
/// `{"converged": 29, "fell-back": 1}`, `{"converged": 1, "steps": 7}`.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct StatusCounts {
    /// Slots (or the block, once) by how they ended.
    pub terminations: BTreeMap<Termination, usize>,
    /// Slots whose start was kept because nothing better was found (written when not 0).
    pub fell_back: usize,
    /// Steps of a whole-block method (the trajectory block's P6 solves).
    pub steps: Option<usize>,
}

const FELL_BACK: &str = "fell-back";
const STEPS: &str = "steps";

impl StatusCounts {
    /// The counts of these terminations.
    pub fn of(terminations: impl IntoIterator<Item = Termination>) -> StatusCounts {
        let mut counts = StatusCounts::default();
        for termination in terminations {
            *counts.terminations.entry(termination).or_default() += 1;
        }
        counts
    }

    /// How many ended with `termination`.
    pub fn count(&self, termination: Termination) -> usize {
        self.terminations.get(&termination).copied().unwrap_or(0)
    }

    /// The counts as results write them, by name.
    pub fn by_name(&self) -> BTreeMap<&'static str, usize> {
        let mut map: BTreeMap<&'static str, usize> =
            self.terminations.iter().map(|(t, &n)| (t.name(), n)).collect();
        if self.fell_back > 0 {
            map.insert(FELL_BACK, self.fell_back);
        }
        if let Some(steps) = self.steps {
            map.insert(STEPS, steps);
        }
        map
    }
}

impl Serialize for StatusCounts {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        self.by_name().serialize(serializer)
    }
}

impl<'de> Deserialize<'de> for StatusCounts {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let map = BTreeMap::<String, usize>::deserialize(deserializer)?;
        let mut counts = StatusCounts::default();
        for (name, count) in map {
            match name.as_str() {
                FELL_BACK => counts.fell_back = count,
                STEPS => counts.steps = Some(count),
                _ => {
                    let termination = Termination::from_name(&name).ok_or_else(|| {
                        serde::de::Error::custom(format!(
                            "unknown status `{name}`; known: {}, {FELL_BACK}, {STEPS}",
                            Termination::ALL.map(Termination::name).join(", ")
                        ))
                    })?;
                    counts.terminations.insert(termination, count);
                }
            }
        }
        Ok(counts)
    }
}

/// What a block starts from: the model, the current trajectory and decisions (their lengths
/// checked at construction) and the objective to raise. New fields come with setters, so that
/// code building it with [`BlockInput::new`] keeps compiling.
#[derive(Debug, Clone, Copy)]
#[non_exhaustive]
pub struct BlockInput<'a> {
    /// The channel model (noise-normalised or raw).
    pub model: &'a ChannelModel,
    /// q_1 … q_{N+1}, in metres.
    pub trajectory_m: &'a [[f64; 2]],
    /// One decision per slot: coefficients, powers, decoding order.
    pub decisions: &'a [SlotDecision],
    /// What the block raises and which guarantees it keeps (the scenario's by default).
    pub objective: &'a Objective,
}

impl<'a> BlockInput<'a> {
    /// The input with the scenario's objective, refused when the trajectory does not have
    /// N + 1 points or the decisions are not one per slot.
    pub fn new(
        model: &'a ChannelModel,
        trajectory_m: &'a [[f64; 2]],
        decisions: &'a [SlotDecision],
    ) -> Result<BlockInput<'a>, ChannelError> {
        let slots = model.scenario().slots();
        for (field, got, expected) in
            [("decisions", decisions.len(), slots), ("trajectory_m", trajectory_m.len(), slots + 1)]
        {
            if got != expected {
                return Err(ChannelError::invalid(field, Reason::Length { got, expected }));
            }
        }
        Ok(BlockInput { model, trajectory_m, decisions, objective: model.scenario().objective() })
    }

    /// The same input with another objective, refused when it is for another number of users.
    pub fn with_objective(self, objective: &'a Objective) -> Result<BlockInput<'a>, ChannelError> {
        let (got, expected) = (objective.weights().len(), self.model.scenario().users());
        if got != expected {
            return Err(ChannelError::invalid("objective", Reason::Length { got, expected }));
        }
        Ok(BlockInput { objective, ..self })
    }

    /// N, the number of slots.
    pub fn slots(&self) -> usize {
        self.decisions.len()
    }
}

/// Where a block is: the step it just finished.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BlockStep {
    /// A per-slot block finished slot `slot`; `done` of `slots` are finished.
    Slot {
        /// The slot (from 0).
        slot: usize,
        /// Slots finished so far, this one included.
        done: usize,
        /// N.
        slots: usize,
    },
    /// A whole-trajectory block (the trajectory block; the power block on an objective other
    /// than the sum rate) finished step `step` (from 1) of at most `max_steps`.
    Step {
        /// The step (from 1).
        step: usize,
        /// The cap on steps.
        max_steps: usize,
    },
}

/// A block's progress report.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BlockEvent {
    /// The block.
    pub block: Block,
    /// The step it just finished.
    pub step: BlockStep,
}

/// Receives progress reports, possibly from several threads at once (per-slot blocks run their
/// slots in parallel). Any `Fn(&E) + Sync` closure is one.
pub trait Observer<E>: Sync {
    /// Called after each step.
    fn observe(&self, event: &E);
}

impl<E, F: Fn(&E) + Sync> Observer<E> for F {
    fn observe(&self, event: &E) {
        self(event)
    }
}

/// Why a block did not finish: the caller stopped it, or its threads could not run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum ControlError {
    /// The stop flag was set; the block ended at its next check without an outcome.
    #[error("stopped before the block finished")]
    Stopped,
    /// A thread count the block cannot run with.
    #[error("threads = {threads}: {reason}")]
    Threads {
        /// The count given.
        threads: usize,
        /// Why it is refused.
        reason: &'static str,
    },
}

/// The flag of a control nobody stops.
static NEVER: AtomicBool = AtomicBool::new(false);

/// How a block runs: on how many threads, until which flag is set, reporting to whom. Every
/// block checks the flag before each of its steps (a slot, an SDP, a P6 or P8 solve) and reports
/// after each.
#[derive(Clone, Copy)]
pub struct BlockControl<'a> {
    threads: usize,
    stop: &'a AtomicBool,
    observer: &'a dyn Observer<BlockEvent>,
}

impl std::fmt::Debug for BlockControl<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("BlockControl")
            .field("threads", &self.threads)
            .field("stopped", &self.stopped())
            .finish_non_exhaustive()
    }
}

impl BlockControl<'static> {
    /// One thread, never stopped, reporting to nobody.
    pub fn single_thread() -> BlockControl<'static> {
        BlockControl { threads: 1, stop: &NEVER, observer: &|_: &BlockEvent| {} }
    }
}

impl<'a> BlockControl<'a> {
    /// `threads` threads (at least 1), never stopped, reporting to nobody.
    pub fn new(threads: usize) -> Result<BlockControl<'a>, ControlError> {
        if threads == 0 {
            return Err(ControlError::Threads { threads, reason: "at least one thread is needed" });
        }
        Ok(BlockControl { threads, ..BlockControl::single_thread() })
    }

    /// The same control, stopped by `stop`.
    pub fn with_stop<'b>(self, stop: &'b AtomicBool) -> BlockControl<'b>
    where
        'a: 'b,
    {
        BlockControl { stop, ..self }
    }

    /// The same control, reporting to `observer`.
    pub fn with_observer<'b>(self, observer: &'b dyn Observer<BlockEvent>) -> BlockControl<'b>
    where
        'a: 'b,
    {
        BlockControl { observer, ..self }
    }

    /// The thread count.
    pub fn threads(&self) -> usize {
        self.threads
    }

    /// Whether the stop flag is set.
    pub fn stopped(&self) -> bool {
        self.stop.load(Ordering::Relaxed)
    }

    /// `Err(Stopped)` once the stop flag is set: the check before each step.
    pub fn check(&self) -> Result<(), ControlError> {
        if self.stopped() { Err(ControlError::Stopped) } else { Ok(()) }
    }

    /// Reports a finished step.
    pub fn report(&self, event: BlockEvent) {
        self.observer.observe(&event);
    }

    /// `slot` for every slot 0..`slots`, on a pool of the control's threads, in slot order: the
    /// flag is checked before each slot and each finished slot is reported as `block`'s.
    pub fn map_slots<T, E, F>(&self, block: Block, slots: usize, slot: F) -> Result<Vec<T>, E>
    where
        T: Send,
        E: Send + From<ControlError>,
        F: Fn(usize) -> Result<T, E> + Sync,
    {
        use rayon::prelude::*;
        let threads = self.threads;
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().map_err(|_| {
            ControlError::Threads { threads, reason: "the thread pool could not be built" }
        })?;
        let done = AtomicUsize::new(0);
        pool.install(|| {
            (0..slots)
                .into_par_iter()
                .map(|n| {
                    self.check()?;
                    let value = slot(n)?;
                    let finished = done.fetch_add(1, Ordering::Relaxed) + 1;
                    self.report(BlockEvent {
                        block,
                        step: BlockStep::Slot { slot: n, done: finished, slots },
                    });
                    Ok(value)
                })
                .collect()
        })
    }
}

/// What a block proposes: the whole trajectory and decisions (the joint loop keeps them only if
/// the exact objective does not decrease), and its typed report.
#[derive(Debug, Clone, PartialEq)]
pub struct BlockOutcome<R> {
    /// q_1 … q_{N+1}, in metres.
    pub trajectory_m: Vec<[f64; 2]>,
    /// One decision per slot.
    pub decisions: Vec<SlotDecision>,
    /// The block's own report: per-slot results or the whole block's trace.
    pub report: R,
}

/// What every block report tells the joint loop's record.
pub trait BlockReport {
    /// Its statuses, counted.
    fn counts(&self) -> StatusCounts;
}

/// A block of Algorithm 4: the runner a block crate's settings validate into. It proposes a new
/// point from the input, honouring the control (threads, stop flag, observer), and never returns
/// one worse than its start by the exact objective.
pub trait BlockOptimiser {
    /// Which block it is.
    const BLOCK: Block;
    /// Its typed report.
    type Report: BlockReport;
    /// Its crate's error.
    type Error: From<ControlError> + From<ChannelError>;

    /// One run of the block from `input`.
    fn propose(
        &self,
        input: &BlockInput<'_>,
        control: &BlockControl<'_>,
    ) -> Result<BlockOutcome<Self::Report>, Self::Error>;
}
