//! NOMA power allocation, the third block of the letter's Algorithm 4: problem P7 (maximise
//! Σ_n Σ_k R_kn over the powers, s.t. the budget 7g and the power order 7i) solved by
//! Algorithm 3, successive convex approximation on P8 in ψ_i = Σ_{j ≥ i} p_π(j) (eq. 21–22).
//!
//! The slots separate, so each slot is solved alone ([`PowerOptimiser::optimise_slot`]; the
//! block, the contract's `propose`, runs them all). With SIC and the gain
//! order (7h), the sum rate telescopes (MODEL.md §5) and the equal split p = P_max/K is optimal
//! ([`equal_split`]); the SCA must converge there from any feasible start, which the tests check.
//! P7 is concave in ψ, so a returned [`KktCertificate`] proves a slot's powers globally optimal.
//!
//! Everything is in the noise-normalised form of `starris-channel` (gains |g|²/σ², noise 1)
//! unless the caller passes another noise power.

/// The examples of this crate's README.md, compiled and run as doc tests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeExamples;

mod algorithm;
mod block;
mod error;
mod kkt;
mod objective;
mod outcome;
mod settings;

pub use algorithm::{equal_split, surrogate_bps_hz};
pub use block::PowerOptimiser;
pub use error::PowerError;
pub use kkt::KktCertificate;
pub use outcome::{
    ObjectivePower, ObjectivePowerStep, PowerReport, PowerStep, SlotPower, SlotPowerInput, StepKind,
};
pub use settings::PowerSettings;
