//! A small typed convex-modelling layer, in the spirit of CVXPY, for the subproblems of the
//! letter once linearised: the trajectory step P6 (second-order cones), the power step P8
//! (log terms through exponential cones) and the beamforming SDP P3 (Hermitian PSD matrices).
//! This is the only crate that names Clarabel; its API exposes none of Clarabel's types.
//!
//! Two backends: Clarabel for linear, second-order, hyperbolic and exponential cones, and the
//! native `starris-sdp` solver for models with PSD matrix variables or linear matrix
//! inequalities (compiled to its standard form: free scalars split, inequalities with slacks,
//! second-order and hyperbolic cones as arrow matrices). [`Backend::Auto`] picks by the
//! model's cones; a cone a backend cannot take is an `Err`, never a silent reformulation.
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
//!
//! // A small complex SDP: minimise Re Tr(C E) s.t. E_11 = E_22 = 1, E ⪰ 0 (Hermitian), with
//! // C = [[0, 1 + j], [1 − j, 0]]; the optimum is −2√2 (unit-modulus phases, as for a RIS).
//! use starris_conic::{Backend, MatrixKind, c64};
//! let mut m = Model::new();
//! let e = m.matrix("E", 2, MatrixKind::Hermitian)?;
//! m.add("e11", e.re(0, 0).equals(1.0))?;
//! m.add("e22", e.re(1, 1).equals(1.0))?;
//! m.minimise(e.inner(&[(0, 1, c64::new(1.0, 1.0))]))?;
//! let solution = m.solve(&Settings::default())?;
//! assert_eq!((solution.status, solution.backend), (Status::Optimal, Backend::NativeSdp));
//! assert!((solution.objective + 2.0 * 2f64.sqrt()).abs() < 1e-7);
//! # Ok::<(), starris_conic::ConicError>(())
//! ```

/// The examples of this crate's README.md, compiled and run as doc tests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeExamples;

mod clarabel_backend;
mod error;
mod model;
mod native_backend;
mod objective;
mod settings;
mod solution;
mod solve;

pub use error::ConicError;
pub use model::{Affine, Constraint, ConstraintId, Domain, MatVar, MatrixKind, Model, Sense, Var};
pub use objective::{ComposedObjective, compose_objective};
pub use settings::{Backend, Settings};
pub use solution::{Solution, Status};
pub use starris_sdp::{Mat, c64};
