//! The beamforming block: the runner [`Beamformer`] its settings validate into, one slot, and
//! the block contract (every slot of a trajectory, in parallel, from the best of its own and its
//! neighbours' coefficients).

use starris_channel::{
    Block, BlockControl, BlockInput, BlockOptimiser, BlockOutcome, SlotDecision,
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
    /// before each slot and each SDP; every finished slot is reported.
    fn propose(
        &self,
        input: &BlockInput<'_>,
        control: &BlockControl<'_>,
    ) -> Result<BlockOutcome<BeamformingReport>, SrocrError> {
        let model = input.model;
        let slots = control.map_slots(Block::Beamforming, input.slots(), |n| {
            let channel = model.slot(n, input.trajectory_m[n])?;
            let own = SlotBeamformingInput::from_decision(
                &channel,
                model.kind(),
                &input.decisions[n],
                model.noise_power(),
            );
            let start = best_start(&own, input.decisions, n)?;
            let slot = SlotBeamformingInput::from_decision(
                &channel,
                model.kind(),
                &start,
                model.noise_power(),
            );
            self.optimise_slot_with(&slot, control)
        })?;
        Ok(BlockOutcome {
            trajectory_m: input.trajectory_m.to_vec(),
            decisions: slots.iter().map(|slot| slot.decision.clone()).collect(),
            report: BeamformingReport { slots },
        })
    }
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
