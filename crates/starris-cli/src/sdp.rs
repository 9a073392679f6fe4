//! `starris sdp`: solve one SDPA or JSON problem file with the native solver and report it.

use std::path::Path;

use anyhow::Context;
use serde::Serialize;
use starris_sdp::{Iteration, Settings, Status, json, sdpa};

use crate::output;

/// What `starris sdp` prints.
#[derive(Debug, Serialize)]
pub(crate) struct Report {
    file: String,
    /// `sdpa` (objectives and statuses in SDPA's convention) or `starris` (this crate's).
    convention: &'static str,
    constraints: usize,
    blocks: usize,
    status: String,
    primal_objective: f64,
    dual_objective: f64,
    relative_gap: f64,
    primal_infeasibility: f64,
    dual_infeasibility: f64,
    iterations: usize,
    time_s: f64,
    /// Constraints removed by facial reduction before the solve, in the file's numbering (from
    /// 1 in SDPA files, from 0 in JSON ones).
    removed_constraints: Vec<usize>,
    /// The process's exit code for this status: 0 optimal or near optimal, 3 primal
    /// infeasible, 4 dual infeasible (in the file's convention), 5 iteration limit, 6
    /// numerical failure.
    pub(crate) exit_code: u8,
    /// The per-iteration trace, when asked for (in the solver's own convention).
    #[serde(skip_serializing_if = "Option::is_none")]
    trace: Option<Vec<Iteration>>,
}

/// Reads, solves and summarises `file`.
pub(crate) fn solve(
    file: &Path,
    settings: Settings,
    trace: bool,
    memory_limit_gib: f64,
) -> anyhow::Result<Report> {
    if !(memory_limit_gib.is_finite() && memory_limit_gib > 0.0) {
        anyhow::bail!("--memory-limit-gib must be a positive number, got {memory_limit_gib}");
    }
    let limit_bytes = (memory_limit_gib * (1u64 << 30) as f64).min(u64::MAX as f64) as u64;
    let text = output::read_text(file, "problem")?;
    let is_json = file.extension().is_some_and(|e| e == "json");
    let problem = if is_json {
        json::read_limited(&text, limit_bytes)
    } else {
        sdpa::read_limited(&text, limit_bytes)
    }
    .with_context(|| format!("{} is not a valid problem", file.display()))?;
    let solution = settings.validate().context("invalid solver settings")?.solve(&problem);
    let (primal_objective, dual_objective, status) = if is_json {
        (solution.primal_objective, solution.dual_objective, status_name(&solution.status, false))
    } else {
        let sdpa::SdpaObjectives { primal, dual } = sdpa::sdpa_objectives(&solution);
        (primal, dual, status_name(&solution.status, true))
    };
    let exit_code = exit_code(&solution.status, !is_json);
    Ok(Report {
        file: file.display().to_string(),
        convention: if is_json { "starris" } else { "sdpa" },
        constraints: problem.constraints(),
        blocks: problem.blocks().len(),
        status,
        primal_objective,
        dual_objective,
        relative_gap: solution.accuracy.relative_gap,
        primal_infeasibility: solution.accuracy.primal_infeasibility,
        dual_infeasibility: solution.accuracy.dual_infeasibility,
        iterations: solution.iterations,
        time_s: solution.solve_time.as_secs_f64(),
        removed_constraints: solution
            .removed_constraints
            .iter()
            .map(|i| if is_json { *i } else { i + 1 })
            .collect(),
        exit_code,
        trace: trace.then(|| solution.trace.clone()),
    })
}

/// The documented exit code of a status; infeasibility is named in the file's convention (an
/// SDPA file's primal is this crate's dual).
fn exit_code(status: &Status, sdpa_convention: bool) -> u8 {
    match (status, sdpa_convention) {
        (Status::Optimal | Status::NearOptimal { .. }, _) => 0,
        (Status::PrimalInfeasible { .. }, false) | (Status::DualInfeasible { .. }, true) => 3,
        (Status::DualInfeasible { .. }, false) | (Status::PrimalInfeasible { .. }, true) => 4,
        (Status::IterationLimit { .. }, _) => 5,
        (Status::NumericalFailure { .. }, _) => 6,
    }
}

/// The status in words; for SDPA files in SDPA's naming (its (P) is our dual).
fn status_name(status: &Status, sdpa_convention: bool) -> String {
    match (status, sdpa_convention) {
        (Status::PrimalInfeasible { certificate_residual }, true) => {
            format!("dual infeasible (SDPA's (D); certificate residual {certificate_residual:.1e})")
        }
        (Status::DualInfeasible { certificate_residual }, true) => {
            format!(
                "primal infeasible (SDPA's (P); certificate residual {certificate_residual:.1e})"
            )
        }
        (Status::PrimalInfeasible { certificate_residual }, false) => {
            format!("primal infeasible (certificate residual {certificate_residual:.1e})")
        }
        (Status::DualInfeasible { certificate_residual }, false) => {
            format!("dual infeasible (certificate residual {certificate_residual:.1e})")
        }
        (Status::Optimal, _) => "optimal".into(),
        (Status::NearOptimal { stopped, .. }, _) => format!("near optimal (stopped: {stopped:?})"),
        (Status::IterationLimit { .. }, _) => "iteration limit".into(),
        (Status::NumericalFailure { trouble, .. }, _) => format!("numerical failure ({trouble:?})"),
    }
}

impl Report {
    pub(crate) fn to_text(&self) -> String {
        let mut text = String::new();
        if let Some(trace) = &self.trace {
            text.push_str("iter   primal objective     dual objective     rel gap   p-infeas  d-infeas        mu   sigma   step\n");
            for i in trace {
                text.push_str(&format!(
                    "{:4} {:+.10e} {:+.10e} {:9.2e} {:9.2e} {:9.2e} {:9.2e} {:7.3} {:6.3}\n",
                    i.iteration,
                    i.primal_objective,
                    i.dual_objective,
                    i.accuracy.relative_gap,
                    i.accuracy.primal_infeasibility,
                    i.accuracy.dual_infeasibility,
                    i.mu,
                    i.sigma,
                    i.step_primal
                ));
            }
        }
        text.push_str(&format!(
            "{}: {} constraints, {} blocks ({} convention)\n\
             status: {}\n\
             primal objective {:.10e}, dual objective {:.10e}\n\
             relative gap {:.2e}, primal infeasibility {:.2e}, dual infeasibility {:.2e}\n\
             {} iterations in {:.3} ms\n",
            self.file,
            self.constraints,
            self.blocks,
            self.convention,
            self.status,
            self.primal_objective,
            self.dual_objective,
            self.relative_gap,
            self.primal_infeasibility,
            self.dual_infeasibility,
            self.iterations,
            self.time_s * 1e3
        ));
        if !self.removed_constraints.is_empty() {
            let list: Vec<String> =
                self.removed_constraints.iter().map(|i| i.to_string()).collect();
            text.push_str(&format!(
                "facial reduction removed constraint(s) {} first (the trace is the reduced problem's)\n",
                list.join(", ")
            ));
        }
        text
    }
}
