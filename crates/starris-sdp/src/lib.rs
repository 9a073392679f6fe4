//! A native primal-dual interior-point solver for SDPs with complex Hermitian, real symmetric
//! and diagonal blocks, built for the beamforming subproblem P3 of the letter.
//!
//! The problem pair (standard SDPA-style form, block-diagonal variables):
//!
//! ```text
//! (P)  minimise ⟨C, X⟩  s.t.  ⟨A_i, X⟩ = b_i (i = 1…m),  X ⪰ 0
//! (D)  maximise bᵀy     s.t.  Σ_i y_i A_i + Z = C,       Z ⪰ 0
//! ```
//!
//! with ⟨A, X⟩ = Re Tr(A X) per block. In the letter (Zhang et al., IEEE WCL 2022), P3 is the
//! per-slot SDP in the lifted coefficient matrices E^r, E^t of size M + 1 (complex Hermitian),
//! with the SCA-linearised rate constraint (eq. 16) and the SROCR constraint (eq. 19): a few
//! dozen equality constraints, almost all unit entries or rank-one terms. The project's
//! `docs/sdp-solver.md` writes P3 in this form.
//!
//! Method: infeasible-start primal-dual path following with the HKM search direction and
//! Mehrotra's predictor–corrector. HKM (rather than NT) because its Schur complement
//! M_ij = Re Tr(A_i X A_j Z⁻¹) is formed directly from X and Z⁻¹ with the cheap sparse and
//! low-rank formulas P3 needs, without the NT scaling point's extra eigen-decomposition per
//! block; CSDP uses the same choice and it is robust on SDPLIB. The Schur complement is dense
//! and factored by Cholesky (faer); step lengths come from the smallest eigenvalue of
//! L⁻¹ ΔX L⁻ᴴ with X = L Lᴴ. Infeasibility is detected by certificate tests on the iterates
//! (see [`Status`]). Complex blocks are handled natively (no real embedding): a complex
//! n-block counts n in the barrier degree.
//!
//! ```
//! use starris_sdp::{Block, ProblemBuilder, Settings, Status, c64};
//! // minimise Re Tr(C X) s.t. Tr X = 1, X ⪰ 0 (Hermitian 2 × 2): the value is λ_min(C) = −1.
//! let mut p = ProblemBuilder::new(vec![Block::hermitian(2)]);
//! p.objective_entry(0, 0, 1, c64::new(0.0, 1.0)); // C = [[0, j], [−j, 0]]
//! let trace = p.add_constraint(1.0);
//! p.constraint_entry(trace, 0, 0, 0, c64::new(1.0, 0.0));
//! p.constraint_entry(trace, 0, 1, 1, c64::new(1.0, 0.0));
//! let solution = Settings::default().validate()?.solve(&p.build()?);
//! assert_eq!(solution.status, Status::Optimal);
//! assert!((solution.primal_objective + 1.0).abs() < 1e-7);
//! # Ok::<(), starris_sdp::SdpError>(())
//! ```
//!
//! Problems without a strictly feasible X: a constraint ⟨A, X⟩ = 0 with A ⪰ 0 (or ⪯ 0) confines
//! X to a face of the cone. By default such constraints are removed first by facial reduction
//! (`facial.rs`, [`Settings::facial_reduction`]): the method runs on the face, where the
//! problem can have the interior it lacked, and the solution is lifted back, with the removed
//! multipliers chosen so that Z ⪰ 0 ([`Solution::removed_constraints`]). When the original
//! dual has no optimal solution, the removed multiplier grows like 1/μ and Z's rounding with
//! it; the lifted accuracy then decides the status ([`Trouble::Lifting`]). Problems that are
//! ill-posed in other ways (no strictly feasible X that any single constraint reveals, as
//! SDPLIB's hinf1, where y diverges) can still end with the Newton systems losing their digits;
//! the solver refines each of them against the operator itself, to 1e-3 of the primal residual,
//! and reports a stall ([`Trouble::Stalled`], or [`Trouble::NoInterior`] when the growth of y
//! certifies that no X is strictly feasible: near optimal when the best iterate is within
//! `tolerance_near`, a numerical failure otherwise). The project's `docs/performance.md` has
//! what SDPLIB's gpp100 and hinf1 showed.
//!
//! Input is checked when a [`Problem`] is built ([`ProblemBuilder::build`]) or read
//! ([`sdpa::read`]); settings when validated ([`Settings::validate`]). A solve never fails:
//! infeasibility, iteration limits and numerical trouble are a [`Status`] in the [`Solution`].

/// The examples of this crate's README.md, compiled and run as doc tests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeExamples;

mod block_diagonal;
mod cholesky_batch;
mod dense;
mod error;
mod facial;
mod factors;
mod householder;
pub mod json;
mod newton;
mod operators;
mod problem;
mod residuals;
pub mod sdpa;
mod settings;
mod solution;
mod solver;
mod spectral;
mod step;
mod termination;
mod tridiagonal;
mod workspace;

pub use dense::{Eigen, hermitian_eigen};
pub use error::{JsonReason, Location, SdpError, SdpaReason};
pub use faer::{Mat, Par, c64};
pub use problem::{
    Block, BlockData, BlockKind, BlockMatrix, ConstraintId, DEFAULT_MEMORY_LIMIT_BYTES, Problem,
    ProblemBuilder,
};
pub use settings::{Settings, Solver};
pub use solution::{Accuracy, BlockValue, Iteration, Solution, Status, Trouble};
