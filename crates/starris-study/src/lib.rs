//! Declared studies for starris (the project's `docs/MODEL.md` §7): a study file fixes the grid,
//! the replications, the layout families, the starts and every claim's practical threshold
//! before any result exists ([`Study`]), and each claim is decided from the confidence interval
//! of its paired per-replication quantity ([`Interval`]) against its threshold ([`Rule`]), with
//! three verdicts: holds, does not hold, undecided ([`Verdict`]).

/// The examples of this crate's README.md, compiled and run as doc tests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeExamples;

mod cases;
mod error;
mod layout;
mod quantities;
mod read;
mod render;
mod report;
mod study;
mod verdict;

pub use cases::{Cell, LABEL_KEYS, Part, StudyCase};
pub use error::StudyError;
pub use layout::LAYOUT_STREAM;
pub use quantities::{CaseQuantities, quantities_from_csv, rate_equivalent_bps_hz};
pub use read::StudyRuns;
pub use report::{
    BetaParts, ClaimVerdict, CrossCheckRatio, StartSpread, StudyReport, beta_contrast,
};
pub use study::{
    BetaClaim, Budget, Claims, CrossCheck, DirectLink, Grid, LayoutFamily, NoDirectLink, Quick,
    STUDY_FORMAT, Study, Threshold, UserRegion,
};
pub use verdict::{
    Direction, Interval, Rule, Verdict, paired_differences, relative_gap_percent, t_quantile,
};
