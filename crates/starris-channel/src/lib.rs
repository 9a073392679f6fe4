//! The bottom layer of starris: scenarios, geometry, the channel model and the NOMA rates.
//!
//! This crate implements the system model of Zhang et al., "Joint Optimization of STAR-RIS
//! Assisted UAV Communication Systems" (IEEE WCL 2022), Sec. II, with the defaults and
//! corrections of the project's `MODEL.md` §1–2. It has no solver dependency; every
//! optimisation layer builds on it and every result is checked with it.
//!
//! * Channels (letter eqs. 1–4): the direct Rayleigh link h_kn = √(ξ d_kn^{−o₁}) h̃_kn, the LoS
//!   links g_n (UAV–surface) and r_k (surface–user) with ULA steering vectors, and the combined
//!   channel g_kn = h_kn + r_kᴴ diag(u_n^p) g_n of user k on side p ([`ChannelModel`]).
//! * Rates (eq. 5): NOMA with SIC in a per-slot decoding order, weakest first
//!   ([`sic_rates_bps_hz`]); the objective Σ_n Σ_k R_kn of problem P (eq. 7a) and the average sum
//!   rate per slot ([`evaluate_rates`]).
//! * Constraints the rest of the workspace checks against: β ranges and β^r + β^t = 1 (7d–7f,
//!   [`SlotCoefficients::largest_violation`]), the gain order (7h,
//!   [`DecodingOrder::gain_order_violation`]) and the trajectory's endpoints, step length and
//!   side (7b, 7c, [`trajectory_violation`]).
//!
//! * The contract of Algorithm 4's blocks ([`BlockOptimiser`]): one input ([`BlockInput`]), one
//!   control ([`BlockControl`]: threads, a stop flag checked before every step, an
//!   [`Observer`] told after every step) and one outcome ([`BlockOutcome`]), with one status
//!   vocabulary ([`Termination`]); each block crate's runner implements it.
//!
//! A [`Scenario`] is read from TOML or JSON (unknown fields rejected) and becomes a
//! [`ValidScenario`] through [`Scenario::validate`], the only scenario type other crates take.
//! Fading is drawn once from the scenario's seed ([`Fading`]). Optimisers use the
//! [`Normalisation::NoiseNormalised`] form (channels divided by σ); rates agree either way.

/// The examples of this crate's README.md, compiled and run as doc tests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeExamples;

mod block;
mod budget;
mod channel;
mod constraints;
mod error;
mod fading;
pub mod geometry;
mod objective;
mod rates;
mod scenario;
mod side;
mod slot_objective;
mod surface;

pub use block::{
    Block, BlockControl, BlockEvent, BlockInput, BlockOptimiser, BlockOutcome, BlockReport,
    BlockStep, ControlError, Observer, StatusCounts, Termination,
};
pub use budget::{coherent_cascade_snr_db, mean_direct_snr_db, rate_upper_bound_bps_hz};
pub use channel::{ChannelModel, Normalisation, SlotChannel};
pub use constraints::{TrajectoryViolation, trajectory_violation};
pub use error::{ChannelError, Reason};
pub use fading::Fading;
pub use num_complex::Complex64;
pub use objective::{
    Guarantee, GuaranteeScope, GuaranteeSpec, GuaranteedRates, MAX_GUARANTEE_BPS_HZ, MAX_WEIGHT,
    Objective, ObjectiveKind, ObjectiveSpec, Standing, flight_rates_bps_hz, flight_totals_bps_hz,
};
pub use rates::{
    DecodingOrder, RateReport, SlotDecision, decisions_along, evaluate_rates, sic_rates_bps_hz,
    telescoped_sum_rate_bps_hz,
};
pub use scenario::{
    Coherence, DIRECT_LINK_LOSS_RANGE_DB, EXPONENT_RANGE, FadingModel, HEIGHT_RANGE_M,
    MAX_COORDINATE_M, MAX_ELEMENTS, MAX_POWER_RANGE_DBM, MAX_SLOTS, MAX_STEP_RANGE_M, MAX_USERS,
    NOISE_RANGE_DBM, PAPER_SCENARIO_TOML, PathLossExponents, Propagation, REFERENCE_GAIN_RANGE_DB,
    SPACING_RANGE_WAVELENGTHS, Scenario, Surface, Uav, User, ValidScenario, distance,
};
pub use side::{PerSide, Side};
pub use slot_objective::{SlotForm, SlotObjective};
pub use surface::{SlotCoefficients, SurfaceKind};
