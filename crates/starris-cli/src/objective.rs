//! The objective flags of `starris run`, `evaluate` and `check` (MODEL.md §9): they replace the
//! scenario's `[objective]` section before it is validated.

use starris_channel::{GuaranteeScope, GuaranteeSpec, GuaranteedRates, ObjectiveKind, Scenario};

/// The objective a command uses [default: the scenario's `[objective]` section, else the
/// letter's sum rate].
#[derive(Debug, Clone, Default, clap::Args)]
pub(crate) struct ObjectiveArgs {
    /// What is maximised: sum-rate, weighted-sum-rate (needs --weights or the scenario's
    /// weights), proportional-fairness or max-min.
    #[arg(long, value_name = "KIND")]
    pub(crate) objective: Option<ObjectiveKind>,
    /// Per-user weights of weighted-sum-rate, in user order: W1,W2,…
    #[arg(long, value_name = "W,...", value_delimiter = ',', allow_negative_numbers = true)]
    pub(crate) weights: Option<Vec<f64>>,
    /// A rate guarantee in bit/s/Hz: one value for every user, or R1,R2,… per user (0: none).
    #[arg(long, value_name = "R,...", value_delimiter = ',', allow_negative_numbers = true)]
    pub(crate) guarantee: Option<Vec<f64>>,
    /// Over what the guarantee holds: flight (the flight-average rate) or slot (every slot)
    /// [default: the scenario's, else flight].
    #[arg(long, value_name = "OVER", value_parser = parse_scope)]
    pub(crate) guarantee_over: Option<GuaranteeScope>,
}

fn parse_scope(text: &str) -> Result<GuaranteeScope, String> {
    match text {
        "flight" => Ok(GuaranteeScope::Flight),
        "slot" => Ok(GuaranteeScope::Slot),
        other => Err(format!("`{other}` is not flight or slot")),
    }
}

impl ObjectiveArgs {
    /// `scenario` with the flags given replacing its objective section's fields; a flag given
    /// alone (--weights without --objective) changes only its own field.
    pub(crate) fn apply(&self, mut scenario: Scenario) -> anyhow::Result<Scenario> {
        let objective = &mut scenario.objective;
        if let Some(kind) = self.objective {
            objective.kind = kind;
            // The scenario's weights belong to its weighted sum; another kind does not read them.
            if kind != ObjectiveKind::WeightedSumRate && self.weights.is_none() {
                objective.weights = None;
            }
        }
        if let Some(weights) = &self.weights {
            objective.weights = Some(weights.clone());
        }
        let rate_bps_hz = match self.guarantee.as_deref() {
            None => None,
            Some([one]) => Some(GuaranteedRates::All(*one)),
            Some(rates) => Some(GuaranteedRates::PerUser(rates.to_vec())),
        };
        match (rate_bps_hz, self.guarantee_over) {
            (Some(rate_bps_hz), over) => {
                let over =
                    over.or(objective.guarantee.as_ref().map(|g| g.over)).unwrap_or_default();
                objective.guarantee = Some(GuaranteeSpec { rate_bps_hz, over });
            }
            (None, Some(over)) => match &mut objective.guarantee {
                Some(guarantee) => guarantee.over = over,
                None => anyhow::bail!("--guarantee-over needs a guarantee (--guarantee R)"),
            },
            (None, None) => {}
        }
        Ok(scenario)
    }
}
