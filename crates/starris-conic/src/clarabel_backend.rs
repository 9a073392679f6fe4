//! The Clarabel backend: a model compiled to min qᵀx s.t. A x + s = b, s ∈ K.

use std::time::Duration;

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT, SupportedConeT::*,
};

use crate::error::ConicError;
use crate::model::{Affine, Constraint, Domain, Model, Sense};
use crate::settings::{Backend, Settings};
use crate::solution::{Solution, Status};

/// Rows of A and b with their cones, built expression by expression (s = e ∈ K means
/// A = −coefficients, b = constant).
struct Rows {
    rows: usize,
    i: Vec<usize>,
    j: Vec<usize>,
    v: Vec<f64>,
    b: Vec<f64>,
    cones: Vec<SupportedConeT<f64>>,
}

impl Rows {
    fn push(&mut self, e: &Affine) {
        let mut terms = e.terms.clone();
        terms.sort_by_key(|t| t.0);
        let mut merged: Vec<(usize, f64)> = Vec::with_capacity(terms.len());
        for (j, a) in terms {
            match merged.last_mut() {
                Some(last) if last.0 == j => last.1 += a,
                _ => merged.push((j, a)),
            }
        }
        for (j, a) in merged {
            if a != 0.0 {
                self.i.push(self.rows);
                self.j.push(j);
                self.v.push(-a);
            }
        }
        self.b.push(e.constant);
        self.rows += 1;
    }

    fn cone(&mut self, exprs: &[Affine], cone: SupportedConeT<f64>) {
        exprs.iter().for_each(|e| self.push(e));
        self.cones.push(cone);
    }
}

fn map_status(status: SolverStatus) -> Status {
    match status {
        SolverStatus::Solved => Status::Optimal,
        SolverStatus::AlmostSolved => Status::AlmostOptimal,
        SolverStatus::PrimalInfeasible => Status::Infeasible,
        SolverStatus::AlmostPrimalInfeasible => Status::AlmostInfeasible,
        SolverStatus::DualInfeasible => Status::Unbounded,
        SolverStatus::AlmostDualInfeasible => Status::AlmostUnbounded,
        SolverStatus::MaxIterations => Status::IterationLimit,
        SolverStatus::MaxTime => Status::TimeLimit,
        SolverStatus::InsufficientProgress => Status::InsufficientProgress,
        // Unsolved (no outcome), callback termination (never set here) and numerical errors.
        SolverStatus::NumericalError
        | SolverStatus::Unsolved
        | SolverStatus::CallbackTerminated => Status::NumericalError,
    }
}

pub(crate) fn solve(model: &Model, settings: &Settings) -> Result<Solution, ConicError> {
    if let Some((name, _, _)) = model.matrices.first() {
        return Err(ConicError::Unsupported {
            backend: "clarabel",
            cone: "PSD matrix variable",
            name: name.clone(),
        });
    }
    for (name, constraint) in &model.constraints {
        if matches!(constraint, Constraint::Psd(_)) {
            return Err(ConicError::Unsupported {
                backend: "clarabel",
                cone: "PSD",
                name: name.clone(),
            });
        }
    }
    let n = model.variables.len();
    let mut rows = Rows {
        rows: 0,
        i: Vec::new(),
        j: Vec::new(),
        v: Vec::new(),
        b: Vec::new(),
        cones: Vec::new(),
    };
    let nonnegative: Vec<Affine> = model
        .variables
        .iter()
        .enumerate()
        .filter(|(_, (_, d))| *d == Domain::NonNegative)
        .map(|(j, _)| Affine { model: Some(model.id), terms: vec![(j, 1.0)], ..Affine::default() })
        .collect();
    if !nonnegative.is_empty() {
        rows.cone(&nonnegative, NonnegativeConeT(nonnegative.len()));
    }
    for (_, constraint) in &model.constraints {
        match constraint {
            Constraint::Zero(e) => rows.cone(e, ZeroConeT(e.len())),
            Constraint::NonNegative(e) => rows.cone(e, NonnegativeConeT(e.len())),
            Constraint::SecondOrder(e) => rows.cone(e, SecondOrderConeT(e.len())),
            Constraint::Hyperbolic(x, y, z) => {
                // x y ≥ ‖z‖², x, y ≥ 0  ⇔  ‖(x − y, 2z)‖ ≤ x + y.
                let mut e = vec![x.clone() + y.clone(), x.clone() - y.clone()];
                e.extend(z.iter().map(|zi| zi.clone() * 2.0));
                let len = e.len();
                rows.cone(&e, SecondOrderConeT(len));
            }
            Constraint::Psd(_) => unreachable!("refused above"),
            Constraint::BelowLog(t, u) => {
                // Clarabel's K_exp = cl{(x, y, z): y e^{x/y} ≤ z, y > 0}; (t, 1, u): e^t ≤ u.
                rows.cone(&[t.clone(), Affine::constant(1.0), u.clone()], ExponentialConeT());
            }
        }
    }
    let (sense, objective) = &model.objective;
    let sign = if *sense == Sense::Maximise { -1.0 } else { 1.0 };
    let mut q = vec![0.0; n];
    for &(j, a) in &objective.terms {
        q[j] += sign * a;
    }
    let a = CscMatrix::new_from_triplets(rows.rows, n, rows.i, rows.j, rows.v);
    let p = CscMatrix::zeros((n, n));
    let clarabel_settings = DefaultSettings {
        verbose: false,
        max_iter: settings.max_iterations,
        tol_gap_abs: settings.tolerance_gap,
        tol_gap_rel: settings.tolerance_gap,
        tol_feas: settings.tolerance_feasibility,
        // Presolve would drop rows and break the row ↔ constraint map used by callers.
        presolve_enable: false,
        ..DefaultSettings::default()
    };
    let mut solver = DefaultSolver::new(&p, &q, &a, &rows.b, &rows.cones, clarabel_settings)
        .map_err(|e| ConicError::Backend { backend: "clarabel", message: format!("{e:?}") })?;
    solver.solve();
    let result = &solver.solution;
    let status = map_status(result.status);
    let mut solution = Solution {
        model: model.id,
        status,
        objective: f64::NAN,
        dual_objective: f64::NAN,
        values: result.x.clone(),
        matrix_values: Vec::new(),
        backend: Backend::Clarabel,
        iterations: result.iterations,
        solve_time: Duration::from_secs_f64(result.solve_time.max(0.0)),
    };
    // Certificates are not points: the objective is only reported for iterates.
    if !matches!(
        status,
        Status::Infeasible | Status::AlmostInfeasible | Status::Unbounded | Status::AlmostUnbounded
    ) {
        solution.objective = solution.evaluate(objective)?;
        solution.dual_objective = sign * result.obj_val_dual + objective.constant;
    }
    Ok(solution)
}
