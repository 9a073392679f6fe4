//! UAV trajectory design, the second block of the letter's Algorithm 4: problem P4 (maximise
//! Σ_n Σ_k R_kn over the trajectory, s.t. the endpoints 7b and the step length 7c) solved by
//! Algorithm 2, successive convex approximation on P6 (letter eqs. 15–20).
//!
//! With the coefficients, powers and decoding orders held, each gain is written in the slack
//! distances as S = C/l^{o₂} + F/(l^{o₂/2} j^{o₁/2}) + G/j^{o₁} ([`GainModel`], eq. 15); the
//! squared slacks are bounded by their tangents ([`square_tangent`], eq. 18), the gains by
//! theirs (eq. 17, for the order constraints), and the rate by its tangent with the factor W
//! (eq. 16). MODEL.md §4 corrects the letter: P6 keeps W in its objective, and since F can be
//! negative the surrogate is not a lower bound, so every step is judged by the exact objective
//! under a trust region (the block contract, [`starris_channel::BlockOptimiser`]). Returned trajectories satisfy P4's
//! constraints ([`trajectory_violation`]).

/// The examples of this crate's README.md, compiled and run as doc tests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeExamples;

mod algorithm;
mod block;
mod bounds;
mod error;
mod outcome;
mod settings;

pub use block::TrajectoryOptimiser;
pub use bounds::{Exponents, GainModel, GainSlopes, square_tangent};
pub use error::TrajectoryError;
pub use outcome::{StepOutcome, TrajectoryReport, TrajectoryStep};
pub use settings::TrajectorySettings;
pub use starris_channel::{TrajectoryViolation, trajectory_violation};
