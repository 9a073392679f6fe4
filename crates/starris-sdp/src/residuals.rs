//! How far an iterate is from optimal: objectives, residuals and the relative accuracy.

use crate::block_diagonal::{BlockDiagonal, Iterate, vector_norm};
use crate::dense::Pool;
use crate::operators::Compiled;
use crate::solution::Accuracy;

/// The objective C and the norms ‖b‖, ‖C‖_F the residuals are relative to.
pub(crate) struct Scales {
    objective: BlockDiagonal,
    rhs_norm: f64,
    objective_norm: f64,
}

impl Scales {
    pub(crate) fn new(data: &Compiled) -> Scales {
        let objective: BlockDiagonal = data.blocks.iter().map(|b| b.objective.clone()).collect();
        let objective_norm = objective.norm();
        Scales { objective, rhs_norm: vector_norm(&data.rhs), objective_norm }
    }
}

/// Objectives, residuals and accuracy of one iterate.
pub(crate) struct Residuals {
    pub(crate) primal_objective: f64,
    pub(crate) dual_objective: f64,
    /// 𝒜(X).
    pub(crate) ax: Vec<f64>,
    /// b − 𝒜(X).
    pub(crate) r_p: Vec<f64>,
    /// 𝒜*(y).
    pub(crate) aty: BlockDiagonal,
    /// C − Z − 𝒜*(y).
    pub(crate) r_d: BlockDiagonal,
    pub(crate) accuracy: Accuracy,
}

impl Residuals {
    /// Measures `point` against `data`, with matrices from `pool`.
    pub(crate) fn of(data: &Compiled, scales: &Scales, point: &Iterate, pool: &mut Pool) -> Self {
        let Iterate { x, y, z } = point;
        let primal_objective = data.objective_value(x);
        let dual_objective: f64 = data.rhs.iter().zip(y).map(|(b, y)| b * y).sum();
        let ax = data.apply(x);
        let r_p: Vec<f64> = data.rhs.iter().zip(&ax).map(|(b, a)| b - a).collect();
        let aty = data.adjoint(y, pool);
        let r_d =
            BlockDiagonal::combination(pool, &[(1.0, &scales.objective), (-1.0, z), (-1.0, &aty)]);
        let accuracy = Accuracy {
            relative_gap: (primal_objective - dual_objective).abs()
                / (1.0 + primal_objective.abs() + dual_objective.abs()),
            primal_infeasibility: vector_norm(&r_p) / (1.0 + scales.rhs_norm),
            dual_infeasibility: r_d.norm() / (1.0 + scales.objective_norm),
        };
        Residuals { primal_objective, dual_objective, ax, r_p, aty, r_d, accuracy }
    }
}
