//! How a solve ended and its values by handle.

use std::time::Duration;

use starris_sdp::{Mat, c64};

use crate::error::ConicError;
use crate::model::{Affine, MatVar, MatrixTerm, Var};
use crate::settings::Backend;

/// How a solve ended. Every Clarabel outcome maps to exactly one of these.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// Solved to the tolerances.
    Optimal,
    /// Solved to Clarabel's reduced tolerances only (its `AlmostSolved`).
    AlmostOptimal,
    /// The constraints admit no point (a certificate was found).
    Infeasible,
    /// Infeasible to the reduced tolerances only.
    AlmostInfeasible,
    /// The objective is unbounded on the feasible set (a certificate was found).
    Unbounded,
    /// Unbounded to the reduced tolerances only.
    AlmostUnbounded,
    /// The iteration cap was reached.
    IterationLimit,
    /// A time limit was reached.
    TimeLimit,
    /// The solver stopped for lack of progress (Clarabel's `InsufficientProgress`): the
    /// values are the last iterate and may be inaccurate.
    InsufficientProgress,
    /// Numerical trouble (or a solver that reports no outcome).
    NumericalError,
}

impl Status {
    /// Optimal or almost optimal: the values can be used as a solution.
    pub fn is_solved(&self) -> bool {
        matches!(self, Status::Optimal | Status::AlmostOptimal)
    }

    /// The status in kebab case, as reports print it (`almost-optimal`).
    pub fn name(&self) -> &'static str {
        match self {
            Status::Optimal => "optimal",
            Status::AlmostOptimal => "almost-optimal",
            Status::Infeasible => "infeasible",
            Status::AlmostInfeasible => "almost-infeasible",
            Status::Unbounded => "unbounded",
            Status::AlmostUnbounded => "almost-unbounded",
            Status::IterationLimit => "iteration-limit",
            Status::TimeLimit => "time-limit",
            Status::InsufficientProgress => "insufficient-progress",
            Status::NumericalError => "numerical-error",
        }
    }
}

/// The outcome of a solve.
#[derive(Debug, Clone)]
pub struct Solution {
    pub(crate) model: u64,
    /// How it ended.
    pub status: Status,
    /// The objective value at the returned point (in the model's sense: maximised objectives
    /// are not negated); NaN for infeasible and unbounded outcomes, whose values are
    /// certificates rather than points.
    pub objective: f64,
    /// The backend's dual objective, in the same sense and units as `objective` (NaN where
    /// `objective` is).
    pub dual_objective: f64,
    /// The values of all variables, by index.
    pub(crate) values: Vec<f64>,
    /// The values of all matrix variables, by index (native backend only).
    pub(crate) matrix_values: Vec<Mat<c64>>,
    /// The backend that ran.
    pub backend: Backend,
    /// Iterations of the backend.
    pub iterations: u32,
    /// The backend's solve time.
    pub solve_time: Duration,
}

impl Solution {
    /// The value of a variable.
    pub fn value(&self, v: Var) -> Result<f64, ConicError> {
        if v.model != self.model || v.index >= self.values.len() {
            return Err(ConicError::ForeignHandle { what: "variable" });
        }
        Ok(self.values[v.index])
    }

    /// The value of a matrix variable (native backend only).
    pub fn matrix_value(&self, x: MatVar) -> Result<&Mat<c64>, ConicError> {
        if x.model != self.model {
            return Err(ConicError::ForeignHandle { what: "matrix" });
        }
        self.matrix_values.get(x.index).ok_or(ConicError::ForeignHandle { what: "matrix" })
    }

    /// The value of an affine expression.
    pub fn evaluate(&self, e: &Affine) -> Result<f64, ConicError> {
        if e.mixed || e.model.is_some_and(|m| m != self.model) {
            return Err(ConicError::ForeignHandle { what: "variable" });
        }
        let mut total = e.terms.iter().try_fold(e.constant, |sum, &(j, a)| {
            self.values
                .get(j)
                .map(|x| sum + a * x)
                .ok_or(ConicError::ForeignHandle { what: "variable" })
        })?;
        for term in &e.matrix_terms {
            let index = match term {
                MatrixTerm::Entry { matrix, .. } | MatrixTerm::LowRank { matrix, .. } => *matrix,
            };
            let x = self
                .matrix_values
                .get(index)
                .ok_or(ConicError::ForeignHandle { what: "matrix" })?;
            total += match term {
                // Re Tr(A X) with A_{rc} = v and A_{cr} = conj v.
                MatrixTerm::Entry { row, col, value, .. } if row == col => {
                    (value * x[(*col, *row)]).re
                }
                MatrixTerm::Entry { row, col, value, .. } => {
                    (value * x[(*col, *row)]).re + (value.conj() * x[(*row, *col)]).re
                }
                MatrixTerm::LowRank { weight, vector, .. } => {
                    let mut q = c64::new(0.0, 0.0);
                    for i in 0..vector.len() {
                        for j in 0..vector.len() {
                            q += vector[i].conj() * x[(i, j)] * vector[j];
                        }
                    }
                    weight * q.re
                }
            };
        }
        Ok(total)
    }
}
