//! A study's folder read back (the output of `starris sweep STUDY --out DIR`): every case file
//! evaluated, reduced to its quantities, and held against the hand-made solution.

use std::path::Path;

use starris::{RunResult, Scheme, evaluate, hand_made};
use starris_channel::evaluate_rates;

use crate::error::StudyError;
use crate::quantities::{CaseQuantities, rate_equivalent_bps_hz};
use crate::study::Study;

/// What a study's folder holds.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct StudyRuns {
    /// The quantities of every case whose file is there and passes `starris evaluate`.
    pub quantities: Vec<CaseQuantities>,
    /// Cases without a file, in words.
    pub missing: Vec<String>,
    /// Cases whose file fails `starris evaluate`, with the failed checks.
    pub failed_evaluation: Vec<String>,
    /// Runs with a surface that end below their hand-made solution (MODEL.md §6), by E.
    pub below_hand_made: Vec<String>,
}

impl Study {
    /// Reads the case files of this study (`quick`: of its `--quick` subset) from `dir/cases/`.
    pub fn read_runs(&self, dir: &Path, quick: bool) -> Result<StudyRuns, StudyError> {
        let (cases, _) = self.sweep(quick, &starris::JointSettings::default())?;
        let mut runs = StudyRuns::default();
        for (case, study_case) in cases.iter().zip(self.cases(quick)) {
            let path = dir.join("cases").join(format!("{}.json", case.id));
            let read =
                |reason: String| StudyError::Read { path: path.display().to_string(), reason };
            let text = match std::fs::read_to_string(&path) {
                Ok(text) => text,
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                    runs.missing.push(format!("{} ({})", case.id, case.describe()));
                    continue;
                }
                Err(e) => return Err(read(e.to_string())),
            };
            let result = RunResult::from_json(&text).map_err(|e| read(e.to_string()))?;
            let evaluation = evaluate(&case.scenario, &result).map_err(|e| read(e.to_string()))?;
            if !evaluation.passed {
                let failed: Vec<&str> = evaluation
                    .checks
                    .iter()
                    .filter(|c| !c.passed)
                    .map(|c| c.name.as_str())
                    .collect();
                runs.failed_evaluation.push(format!("{}: {}", path.display(), failed.join(", ")));
                continue;
            }
            let quantities = CaseQuantities::of(&study_case, &result);
            let yardstick = hand_made_rate(&case.scenario, case.scheme, study_case.objective)?;
            if let Some(yardstick) = yardstick
                && quantities.rate_equivalent_bps_hz < yardstick * (1.0 - 1e-9)
            {
                runs.below_hand_made.push(format!(
                    "{} ({}): E = {} below the hand-made {yardstick}",
                    case.id,
                    case.describe(),
                    quantities.rate_equivalent_bps_hz
                ));
            }
            runs.quantities.push(quantities);
        }
        Ok(runs)
    }
}

/// E of the hand-made solution of `scheme` on `scenario` under `objective`; `None` for schemes
/// without one (no surface to co-phase).
fn hand_made_rate(
    scenario: &starris::ValidScenario,
    scheme: Scheme,
    objective: starris::ObjectiveKind,
) -> Result<Option<f64>, StudyError> {
    if !matches!(scheme, Scheme::EnergySplitting | Scheme::ModeSelection | Scheme::ConventionalRis)
    {
        return Ok(None);
    }
    let error = |e: starris::StarrisError| StudyError::Case {
        case: format!("the hand-made solution of {scheme}"),
        reason: e.to_string(),
    };
    let made = hand_made(scenario, scheme).map_err(error)?;
    let model = starris_channel::ChannelModel::for_scenario(scenario, scheme.surface())
        .map_err(|e| error(e.into()))?;
    let rates = evaluate_rates(&model, &made.trajectory_m, &made.decisions)
        .map_err(|e| error(e.into()))?
        .rate_bps_hz;
    Ok(Some(rate_equivalent_bps_hz(objective, &rates)))
}
