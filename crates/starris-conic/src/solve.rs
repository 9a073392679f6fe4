//! Solving a model: the backend its cones and settings choose.

use crate::error::ConicError;
use crate::model::{Constraint, Model};
use crate::settings::{Backend, Settings};
use crate::solution::Solution;

impl Model {
    /// Solves the model with the chosen backend.
    pub fn solve(&self, settings: &Settings) -> Result<Solution, ConicError> {
        settings.validate()?;
        let needs_psd = !self.matrices.is_empty()
            || self.constraints.iter().any(|(_, c)| matches!(c, Constraint::Psd(_)));
        match (settings.backend, needs_psd) {
            (Backend::Auto, false) | (Backend::Clarabel, _) => {
                crate::clarabel_backend::solve(self, settings)
            }
            (Backend::Auto, true) | (Backend::NativeSdp, _) => {
                crate::native_backend::solve(self, settings)
            }
        }
    }
}
