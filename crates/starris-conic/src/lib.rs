//! A small typed convex-modelling layer, in the spirit of CVXPY, for the subproblems of the
//! letter once linearised: the trajectory step P6 (second-order cones), the power step P8
//! (log terms through exponential cones) and, with the native SDP backend (next increment), the
//! beamforming SDP P3. This is the only crate that names Clarabel; its API exposes none of
//! Clarabel's types.
//!
//! A [`Model`] owns variables ([`Var`] handles) and constraints built from [`Affine`]
//! expressions: equalities and inequalities, ‖x‖ ≤ t, hyperbolic x·y ≥ ‖z‖² with x, y ≥ 0, and
//! t ≤ ln(u). Bad input (NaN coefficients, handles of another model, empty constraints) is an
//! `Err` when it is added; solver outcomes are a [`Status`] in the [`Solution`].
//!
//! ```
//! use starris_conic::{Affine, Constraint, Domain, Model, Settings, Status};
//! // maximise x + y s.t. ‖(x, y)‖ ≤ 1: the optimum is √2 at x = y = 1/√2.
//! let mut m = Model::new();
//! let (x, y) = (m.variable("x", Domain::Free), m.variable("y", Domain::Free));
//! m.add("disc", Constraint::norm_at_most(vec![x.into(), y.into()], 1.0))?;
//! m.maximise(x + y)?;
//! let solution = m.solve(&Settings::default())?;
//! assert_eq!(solution.status, Status::Optimal);
//! assert!((solution.objective - 2f64.sqrt()).abs() < 1e-7);
//! # Ok::<(), starris_conic::ConicError>(())
//! ```

mod clarabel_backend;
mod error;
mod model;
mod solve;

pub use error::ConicError;
pub use model::{Affine, Constraint, ConstraintId, Domain, Model, Sense, Var};
pub use solve::{Backend, Settings, Solution, Status};
