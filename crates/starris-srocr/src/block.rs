//! The beamforming block: the runner [`Beamformer`] its settings validate into, one slot, and
//! the block contract (every slot of a trajectory, in parallel, from the best of its own and its
//! neighbours' coefficients).

use starris_channel::{
    Block, BlockControl, BlockInput, BlockOptimiser, BlockOutcome, SlotDecision, SlotObjective,
    evaluate_rates, sic_rates_bps_hz,
};

use crate::algorithm;
use crate::error::SrocrError;
use crate::outcome::{BeamformingReport, SlotBeamforming, SlotBeamformingInput};
use crate::settings::BeamformingSettings;
use crate::slot::exact;

impl BeamformingSettings {
    /// Checks every field; the error names the first one out of range.
    pub fn validate(self) -> Result<Beamformer, SrocrError> {
        self.check()?;
        Ok(Beamformer { settings: self })
    }
}

/// Runs the beamformer of its settings (Algorithm 1 by default); built by
/// [`BeamformingSettings::validate`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Beamformer {
    settings: BeamformingSettings,
}

impl Beamformer {
    /// The settings it runs with.
    pub fn settings(&self) -> &BeamformingSettings {
        &self.settings
    }

    /// The settings' beamformer on one slot for its surface kind (MODEL.md §3 and §6). For
    /// Algorithm 1: energy splitting with β free; mode selection as energy splitting, β rounded
    /// to {0, 1}, then the phases re-solved with that diagonal fixed; the conventional pair with
    /// unit-modulus phases. The result is never worse than the start by the exact sum rate.
    pub fn optimise_slot(
        &self,
        input: &SlotBeamformingInput<'_>,
    ) -> Result<SlotBeamforming, SrocrError> {
        self.optimise_slot_with(input, &BlockControl::single_thread())
    }

    /// [`Beamformer::optimise_slot`] under a control: once its stop flag is set, the slot ends
    /// with [`starris_channel::ControlError::Stopped`] at the next SDP of Algorithm 1.
    pub fn optimise_slot_with(
        &self,
        input: &SlotBeamformingInput<'_>,
        control: &BlockControl<'_>,
    ) -> Result<SlotBeamforming, SrocrError> {
        algorithm::optimise_slot(&self.settings, input, control)
    }
}

impl BlockOptimiser for Beamformer {
    const BLOCK: Block = Block::Beamforming;
    type Report = BeamformingReport;
    type Error = SrocrError;

    /// The beamforming block of Algorithm 4: [`Beamformer::optimise_slot`] on every slot of the
    /// trajectory, on the control's threads (slots are independent), each started from the best
    /// of its own coefficients and its neighbours' (MODEL.md §8). The stop flag is checked
    /// before each slot and each SDP; every finished slot is reported. On an objective other
    /// than the letter's, each slot raises its share of it with the other slots held
    /// ([`SlotObjective`]), and the slots' results are then taken in slot order only where
    /// each still raises the whole flight's standing (MODEL.md §9).
    fn propose(
        &self,
        input: &BlockInput<'_>,
        control: &BlockControl<'_>,
    ) -> Result<BlockOutcome<BeamformingReport>, SrocrError> {
        let model = input.model;
        let start_rates = if input.objective.is_letters() {
            None
        } else {
            Some(evaluate_rates(model, input.trajectory_m, input.decisions)?.rate_bps_hz)
        };
        let budget = model.scenario().max_power_w();
        let objectives: Vec<Option<SlotObjective>> = (0..input.slots())
            .map(|n| {
                start_rates
                    .as_ref()
                    .and_then(|r| SlotObjective::for_slot(input.objective, r, n, budget))
            })
            .collect();
        let mut slots = control.map_slots(Block::Beamforming, input.slots(), |n| {
            let channel = model.slot(n, input.trajectory_m[n])?;
            let own = SlotBeamformingInput::from_decision(
                &channel,
                model.kind(),
                &input.decisions[n],
                model.noise_power(),
            )
            .with_objective(objectives[n].as_ref());
            let start = best_start(&own, input.decisions, n)?;
            let slot = SlotBeamformingInput::from_decision(
                &channel,
                model.kind(),
                &start,
                model.noise_power(),
            )
            .with_objective(objectives[n].as_ref());
            self.optimise_slot_with(&slot, control)
        })?;
        if let Some(rates) = start_rates {
            keep_raising(input, rates, &mut slots)?;
        }
        Ok(BlockOutcome {
            trajectory_m: input.trajectory_m.to_vec(),
            decisions: slots.iter().map(|slot| slot.decision.clone()).collect(),
            report: BeamformingReport { slots },
        })
    }
}

/// Takes the slots' results in slot order, each only if it raises the flight's standing with
/// the slots before it as taken and those after it as they were: every slot was judged with
/// all others held, and two slots that each raise the same user's flight rate can together
/// overshoot. A slot not taken keeps its input decision (`fell_back`).
fn keep_raising(
    input: &BlockInput<'_>,
    mut rates: Vec<Vec<f64>>,
    slots: &mut [SlotBeamforming],
) -> Result<(), SrocrError> {
    let model = input.model;
    let budget = model.scenario().max_power_w();
    for (n, slot) in slots.iter_mut().enumerate() {
        let Some(objective) = SlotObjective::for_slot(input.objective, &rates, n, budget) else {
            return Ok(());
        };
        let decision = &slot.decision;
        let gains = model.slot(n, input.trajectory_m[n])?.gains(&decision.coefficients)?;
        let new =
            sic_rates_bps_hz(&gains, &decision.powers_w, &decision.order, model.noise_power())?;
        if objective.score(&new) > objective.score(&rates[n]) {
            rates[n] = new;
        } else {
            let start = &input.decisions[n];
            slot.coefficients = start.coefficients.clone();
            slot.decision = start.clone();
            slot.exact_after_bps_hz = slot.exact_before_bps_hz;
            slot.fell_back = true;
        }
    }
    Ok(())
}

/// The start of slot `n`: the best by exact sum rate of its own coefficients and those of slots
/// n − 1 and n + 1, its own kept on ties (a hovering UAV's slots share their best local optimum).
fn best_start(
    own: &SlotBeamformingInput<'_>,
    decisions: &[SlotDecision],
    n: usize,
) -> Result<SlotDecision, SrocrError> {
    let (mut best_rate, mut best) = exact(own, own.start)?;
    for neighbour in [n.checked_sub(1), Some(n + 1)].into_iter().flatten() {
        let Some(decision) = decisions.get(neighbour) else { continue };
        let (rate, candidate) = exact(own, &decision.coefficients)?;
        if rate > best_rate {
            (best_rate, best) = (rate, candidate);
        }
    }
    Ok(best)
}
