//! The power block: the runner [`PowerOptimiser`] its settings validate into, one slot, and the
//! block contract (every slot of a trajectory, in parallel).

use starris_channel::{
    Block, BlockControl, BlockInput, BlockOptimiser, BlockOutcome, Objective, sic_rates_bps_hz,
};

use crate::algorithm::algorithm_3;
use crate::error::PowerError;
use crate::objective::optimise_objective;
use crate::outcome::{ObjectivePower, PowerReport, SlotPower, SlotPowerInput};
use crate::settings::PowerSettings;

impl PowerSettings {
    /// Checks every field (the error names the first one out of range) and returns the
    /// optimiser that runs with them.
    pub fn validate(self) -> Result<PowerOptimiser, PowerError> {
        self.check()?;
        Ok(PowerOptimiser { settings: self })
    }
}

/// Wraps a refusal of slot `slot`; a stop passes through as it is.
fn in_slot<E: Into<PowerError>>(slot: usize) -> impl Fn(E) -> PowerError {
    move |error| match error.into() {
        control @ PowerError::Control(_) => control,
        error => PowerError::Slot { slot, error: Box::new(error) },
    }
}

/// Runs Algorithm 3; built by [`PowerSettings::validate`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PowerOptimiser {
    settings: PowerSettings,
}

impl PowerOptimiser {
    /// The settings it runs with.
    pub fn settings(&self) -> &PowerSettings {
        &self.settings
    }

    /// Solves P7 for one slot by Algorithm 3 from the feasible `input.start_w`.
    ///
    /// Three additions to the letter, none of which changes the fixed point:
    /// - *Extrapolation.* The plain iteration advances ψ_{k+1} by at most σ²(1/g_k − 1/g_{k+1})
    ///   per step (the surrogate's maximiser along ψ_{k+1}), so close gains need millions of
    ///   steps. Points `map(p + t d)` along the SCA step d, t = 1, 2, 4, …, are tried (`map`
    ///   pools, clips and scales into the feasible set) and the best by the exact sum rate is
    ///   kept.
    /// - *Gradient safeguard.* When the SCA step gains nothing (it can be smaller than the
    ///   solver's accuracy), the same search runs along the exact gradient of the sum rate; the
    ///   trace says which direction each kept point came from ([`crate::StepKind`]).
    /// - *Crossover.* An interior-point P8 stops inside the active order constraints by about
    ///   gap / slope, and near the optimum the slope is tiny for close gains. The iterate's
    ///   nearly equal powers are merged at a few relative thresholds (at most 1e-4) and a
    ///   candidate is kept only with a KKT certificate of P7 ([`crate::KktCertificate`]), which proves
    ///   it globally optimal.
    pub fn optimise_slot(&self, input: &SlotPowerInput<'_>) -> Result<SlotPower, PowerError> {
        self.optimise_slot_with(input, &BlockControl::single_thread())
    }

    /// [`PowerOptimiser::optimise_slot`] under a control: once its stop flag is set, the slot
    /// ends with [`starris_channel::ControlError::Stopped`] at the next P8.
    pub fn optimise_slot_with(
        &self,
        input: &SlotPowerInput<'_>,
        control: &BlockControl<'_>,
    ) -> Result<SlotPower, PowerError> {
        algorithm_3(input, &self.settings, control)
    }

    /// The powers of every slot for `objective` (MODEL.md §9), gains and orders fixed, from
    /// the feasible starts: a minorise–maximise loop on P8's lower bound of every rate, all
    /// slots in one conic problem, each step kept only if the exact standing does not fall.
    /// Under max–min the result is not the equal split.
    pub fn optimise_objective(
        &self,
        slots: &[SlotPowerInput<'_>],
        objective: &Objective,
        control: &BlockControl<'_>,
    ) -> Result<ObjectivePower, PowerError> {
        optimise_objective(slots, objective, &self.settings, control)
    }
}

impl BlockOptimiser for PowerOptimiser {
    const BLOCK: Block = Block::Power;
    type Report = PowerReport;
    type Error = PowerError;

    /// The power block of Algorithm 4: [`PowerOptimiser::optimise_slot`] on every slot with its
    /// decision's coefficients, order and powers as the start (the slots separate; they run on
    /// the control's threads). The proposal is the input with every slot's powers replaced. A
    /// refused slot is a [`PowerError::Slot`] naming it.
    fn propose(
        &self,
        input: &BlockInput<'_>,
        control: &BlockControl<'_>,
    ) -> Result<BlockOutcome<PowerReport>, PowerError> {
        if !input.objective.is_letters() {
            return self.propose_objective(input, control);
        }
        let model = input.model;
        let slots = control.map_slots(Block::Power, input.slots(), |n| {
            let decision = &input.decisions[n];
            let channel = model.slot(n, input.trajectory_m[n]).map_err(in_slot(n))?;
            let gains = channel.gains(&decision.coefficients).map_err(in_slot(n))?;
            let slot = SlotPowerInput {
                gains: &gains,
                order: &decision.order,
                start_w: &decision.powers_w,
                max_power_w: model.scenario().max_power_w(),
                noise: model.noise_power(),
            };
            self.optimise_slot_with(&slot, control).map_err(in_slot(n))
        })?;
        let mut decisions = input.decisions.to_vec();
        for (decision, slot) in decisions.iter_mut().zip(&slots) {
            decision.powers_w.clone_from(&slot.powers_w);
        }
        Ok(BlockOutcome {
            trajectory_m: input.trajectory_m.to_vec(),
            decisions,
            report: PowerReport { slots, objective: None },
        })
    }
}

impl PowerOptimiser {
    /// The block on an objective other than the letter's: every slot at once.
    fn propose_objective(
        &self,
        input: &BlockInput<'_>,
        control: &BlockControl<'_>,
    ) -> Result<BlockOutcome<PowerReport>, PowerError> {
        let model = input.model;
        let gains = (0..input.slots())
            .map(|n| {
                let channel = model.slot(n, input.trajectory_m[n]).map_err(in_slot(n))?;
                channel.gains(&input.decisions[n].coefficients).map_err(in_slot(n))
            })
            .collect::<Result<Vec<_>, PowerError>>()?;
        let slots: Vec<SlotPowerInput<'_>> = input
            .decisions
            .iter()
            .zip(&gains)
            .map(|(decision, gains)| SlotPowerInput {
                gains,
                order: &decision.order,
                start_w: &decision.powers_w,
                max_power_w: model.scenario().max_power_w(),
                noise: model.noise_power(),
            })
            .collect();
        let found = self.optimise_objective(&slots, input.objective, control)?;
        let mut decisions = input.decisions.to_vec();
        let mut per_slot = Vec::with_capacity(decisions.len());
        for ((decision, powers), slot) in decisions.iter_mut().zip(&found.powers_w).zip(&slots) {
            decision.powers_w.clone_from(powers);
            let rates = sic_rates_bps_hz(slot.gains, powers, slot.order, slot.noise)?;
            per_slot.push(SlotPower {
                powers_w: powers.clone(),
                sum_rate_bps_hz: rates.iter().sum(),
                termination: found.termination,
                solver: found.solver,
                certificate: None,
                trace: Vec::new(),
            });
        }
        Ok(BlockOutcome {
            trajectory_m: input.trajectory_m.to_vec(),
            decisions,
            report: PowerReport { slots: per_slot, objective: Some(found) },
        })
    }
}
