//! STAR-RIS beamforming, the first block of the letter's Algorithm 4: problem P1 (maximise
//! Σ_k R_kn over the coefficients of slot n, s.t. 7d–7f and the gain order 7h) lifted to P2
//! (E^p = e^p e^pᴴ, letter eq. 9), made convex by the SCA bound of eqs. 10–12 on
//! log2(1 + 1/(A_k B_k)) ([`rate_tangent`]) and the sequential rank-one constraint relaxation
//! e_maxᴴ E e_max ≥ α Tr E (P3, eq. 13): Algorithm 1 ([`Beamformer::optimise_slot`]).
//!
//! P3 is an SDP with two complex Hermitian (M+1)-blocks, solved by the native solver of
//! `starris-sdp` through `starris-conic` (in the form of the project's docs/sdp-solver.md §6).
//! Every extracted rank-one point ([`principal`]) is evaluated with the exact rates of
//! `starris-channel`, and a slot's result is never worse than its start. The three surface kinds
//! of MODEL.md §6 (energy splitting, mode selection, the conventional pair) share the loop; slots
//! run in parallel (the block contract, [`starris_channel::BlockOptimiser`]). Two fast beamformers without an SDP,
//! `aligned` (closed form) and `gradient` (L-BFGS on the exact rate), are selected by
//! [`BeamformingSettings::method`] ([`BeamformingMethod`]).

/// The examples of this crate's README.md, compiled and run as doc tests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeExamples;

mod algorithm;
mod aligned;
mod block;
mod error;
mod extract;
mod gradient;
mod outcome;
mod p3;
mod settings;
mod slot;
mod taylor;

pub use block::Beamformer;
pub use error::SrocrError;
pub use extract::{Principal, coefficients_from, principal};
pub use outcome::{
    AscentStart, AscentStep, BeamformingReport, BeamformingStatus, SlotBeamforming,
    SlotBeamformingInput, SrocrStep,
};
pub use settings::{BeamformingMethod, BeamformingSettings};
pub use taylor::{RateSlopes, rate_bound, rate_slopes, rate_tangent};
