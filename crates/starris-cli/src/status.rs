//! `starris status DIR`: where a sweep stands, case by case: finished, running (its claim is
//! held, by whom), failed (and why), damaged or missing.

use std::path::Path;

use serde::Serialize;

use crate::claim;
use crate::sweep::{CaseFile, case_file, case_path, failure_path, read_manifest};

/// Where one case stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
enum State {
    /// Its file holds its finished run, passing evaluation.
    Finished,
    /// A process holds its claim.
    Running,
    /// Its last run failed (`failed/<id>.txt`) and nobody runs it.
    Failed,
    /// A file is there that is not its finished run; the next sweep recomputes it.
    Damaged,
    /// Nothing yet.
    Missing,
}

/// One case that is not finished, with what is known of it.
#[derive(Debug, Serialize)]
struct Open {
    id: String,
    case: String,
    state: State,
    detail: String,
}

/// A sweep folder's standing (`starris status --json`: `starris-sweep-status/1`).
#[derive(Debug, Serialize)]
pub(crate) struct Status {
    format: &'static str,
    cases: usize,
    finished: usize,
    running: usize,
    failed: usize,
    damaged: usize,
    missing: usize,
    /// Every case that is not finished, in sweep order.
    open: Vec<Open>,
}

/// Reads the folder: every case of its manifest, checked as `starris merge` checks it.
pub(crate) fn status(dir: &Path) -> anyhow::Result<Status> {
    let manifest = read_manifest(dir)?;
    let mut status = Status {
        format: "starris-sweep-status/1",
        cases: manifest.cases.len(),
        finished: 0,
        running: 0,
        failed: 0,
        damaged: 0,
        missing: 0,
        open: Vec::new(),
    };
    for label in &manifest.cases {
        let (state, detail) = match (
            claim::holder_of(dir, &label.id),
            case_file(&case_path(dir, &label.id), &label.id),
        ) {
            (_, CaseFile::Finished) => (State::Finished, String::new()),
            (Some(holder), _) => (State::Running, holder),
            (None, CaseFile::Damaged(why)) => (State::Damaged, why),
            (None, CaseFile::Absent) => match std::fs::read_to_string(failure_path(dir, &label.id))
            {
                Ok(why) => (State::Failed, why.trim().to_owned()),
                Err(_) => (State::Missing, String::new()),
            },
        };
        *match state {
            State::Finished => &mut status.finished,
            State::Running => &mut status.running,
            State::Failed => &mut status.failed,
            State::Damaged => &mut status.damaged,
            State::Missing => &mut status.missing,
        } += 1;
        if state != State::Finished {
            status.open.push(Open { id: label.id.clone(), case: label.describe(), state, detail });
        }
    }
    Ok(status)
}

impl Status {
    /// Whether every case is finished.
    pub(crate) fn complete(&self) -> bool {
        self.finished == self.cases
    }

    /// The standing in words: the counts, then each open case.
    pub(crate) fn to_text(&self) -> String {
        let mut text = format!(
            "{} cases: {} finished, {} running, {} failed, {} damaged, {} missing\n",
            self.cases, self.finished, self.running, self.failed, self.damaged, self.missing
        );
        for open in &self.open {
            let state = serde_json::to_value(open.state)
                .ok()
                .and_then(|v| v.as_str().map(str::to_owned))
                .unwrap_or_default();
            text += &format!("{state}: {} ({})", open.id, open.case);
            if !open.detail.is_empty() {
                text += &format!(": {}", open.detail);
            }
            text += "\n";
        }
        text
    }
}
