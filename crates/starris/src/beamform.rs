//! One beamforming block on its own: the scheme's initial point or a result's trajectory and
//! decisions as the start, for comparing beamformers slot by slot (`starris beamform`).

use starris_channel::{
    BlockControl, BlockInput, BlockOptimiser, ChannelModel, SlotObjective, ValidScenario,
    evaluate_rates,
};
use starris_srocr::{BeamformingReport, BeamformingSettings, SlotBeamformingInput};

use crate::error::StarrisError;
use crate::initial::initial_point;
use crate::result::RunResult;
use crate::scheme::Scheme;
use crate::settings::Start;

/// The beamforming block of `settings` on a start: `result`'s trajectory and decisions when
/// given (its scheme must be `scheme`), else the scheme's initial point (the straight line,
/// MODEL.md §6). With `slots`, only those slots, one after another, each from its own start
/// (the block also tries its neighbours' coefficients); otherwise every slot on `threads`
/// threads. On an objective other than the letter's, each slot raises its share of it
/// (MODEL.md §9) and its "rates" before and after are that share's score. Returns the slots'
/// results and the trajectory they ran on.
pub fn beamform_block(
    scenario: &ValidScenario,
    scheme: Scheme,
    settings: BeamformingSettings,
    result: Option<&RunResult>,
    (threads, slots): (usize, Option<&[usize]>),
) -> Result<(BeamformingReport, Vec<[f64; 2]>), StarrisError> {
    let beamformer = settings.validate()?;
    let model = ChannelModel::for_scenario(scenario, scheme.surface())?;
    let (trajectory_m, decisions) = match result {
        Some(result) => {
            if result.scheme != scheme {
                return Err(StarrisError::result(
                    "scheme",
                    format!("the result is {}, the beamforming asked for {scheme}", result.scheme),
                ));
            }
            (result.trajectory_m.clone(), result.decisions(scenario)?)
        }
        None => initial_point(&model, scheme, Start::StraightLine)?,
    };
    let Some(slots) = slots else {
        let input = BlockInput::new(&model, &trajectory_m, &decisions)?;
        let block = beamformer.propose(&input, &BlockControl::new(threads)?)?;
        return Ok((block.report, trajectory_m));
    };
    let rates = if scenario.objective().is_letters() {
        None
    } else {
        Some(evaluate_rates(&model, &trajectory_m, &decisions)?.rate_bps_hz)
    };
    let slots = slots
        .iter()
        .map(|&n| {
            let decision = decisions.get(n).ok_or_else(|| {
                StarrisError::result(
                    "slot",
                    format!("{n} is past the last slot {}", decisions.len() - 1),
                )
            })?;
            let channel = model.slot(n, trajectory_m[n])?;
            let objective = rates.as_ref().and_then(|r| {
                SlotObjective::for_slot(scenario.objective(), r, n, scenario.max_power_w())
            });
            let input = SlotBeamformingInput::from_decision(
                &channel,
                model.kind(),
                decision,
                model.noise_power(),
            )
            .with_objective(objective.as_ref());
            Ok(beamformer.optimise_slot(&input)?)
        })
        .collect::<Result<Vec<_>, StarrisError>>()?;
    Ok((BeamformingReport { slots }, trajectory_m))
}
