//! A study file (`starris-study/1`, MODEL.md §7): the grid, the replications, the layout
//! families, the starts and the claims' thresholds, declared before any result exists.

use starris::{BeamformingMethod, ObjectiveKind, Scheme, Start};
use starris_channel::Side;

use crate::error::StudyError;
use crate::verdict::{Direction, Rule};

/// The `format` a study file names.
pub const STUDY_FORMAT: &str = "starris-study/1";

/// A study file as written (unknown fields refused); [`Study::from_toml`] checks it.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Study {
    /// [`STUDY_FORMAT`].
    pub format: String,
    /// One line saying what the study decides.
    pub title: String,
    /// The confidence level of every interval, in (0, 1).
    pub confidence: f64,
    /// Replications r = 1 … this: replication r is scenario seed r (fading, stream 0) with
    /// the layout drawn from stream 2 of the same seed.
    pub replications: u64,
    /// The beamformer of every run of the grid.
    pub beamformer: BeamformingMethod,
    /// The initial points each run starts from; the reported run is the best of them.
    pub starts: Vec<Start>,
    /// The grid.
    pub grid: Grid,
    /// The layout families the grid names.
    pub layouts: Vec<LayoutFamily>,
    /// The claims' thresholds.
    pub claims: Claims,
    /// The beamformer cross-check on a subset.
    pub cross_check: CrossCheck,
    /// The smaller grid of `--quick`.
    pub quick: Quick,
    /// The time budget and how replications are cut to fit it.
    pub budget: Budget,
}

/// A direct-link regime: an extra loss L in dB, or no direct link.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(untagged)]
pub enum DirectLink {
    /// Direct links present with this extra loss, in dB.
    LossDb(f64),
    /// `"none"`: no direct link, only the surface serves.
    Absent(NoDirectLink),
}

/// The word `none` of [`DirectLink::Absent`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum NoDirectLink {
    /// No direct link.
    None,
}

/// The grid of the study.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Grid {
    /// What is maximised.
    pub objectives: Vec<ObjectiveKind>,
    /// The direct-link regimes.
    pub direct_links: Vec<DirectLink>,
    /// Names of layout families (of `layouts`).
    pub layouts: Vec<String>,
    /// The schemes, each with the side constraint on.
    pub schemes: Vec<Scheme>,
    /// M of claim (a) (every scheme with a surface).
    pub elements: Vec<u32>,
    /// M of every other claim; one of `elements`.
    pub claim_elements: u32,
    /// The schemes also run with the side constraint off, at `claim_elements` (claim (b)).
    pub side_constraint_off: Vec<Scheme>,
}

/// A layout family: a rectangle per user, each replication drawing every user uniformly in
/// its own.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LayoutFamily {
    /// The family's name.
    pub name: String,
    /// One line saying what it represents.
    pub description: String,
    /// The users, in order.
    pub users: Vec<UserRegion>,
}

/// Where one user of a layout family may stand.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UserRegion {
    /// The user's name.
    pub name: String,
    /// The side the whole rectangle lies on.
    pub side: Side,
    /// [x_min, x_max] in metres.
    pub x_m: [f64; 2],
    /// [y_min, y_max] in metres.
    pub y_m: [f64; 2],
}

/// The claims' thresholds; each claim's quantity and direction are fixed by MODEL.md §7.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Claims {
    /// (a) 100 (E_ES / E_MS − 1) at every M, in %.
    pub es_over_ms: Threshold,
    /// (a) 100 (E_MS / E_pair − 1) at every M, in %.
    pub ms_over_pair: Threshold,
    /// (a) 100 (E(M′) / E(M) − 1) per scheme with a surface and step of M, in %.
    pub grows_with_m: Threshold,
    /// (b′) the pair's closest approach minus the STAR-RIS scheme's, in m.
    pub closer_than_pair: Threshold,
    /// (b) energy splitting's deepest excursion into the transmission side with the side
    /// constraint off, in m.
    pub stays_on_reflection_side: Threshold,
    /// (c) mean(β^r − β^t) over the end slots minus the same over the middle third.
    pub beta_pattern: BetaClaim,
}

/// A practical threshold in its claim's unit.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Threshold {
    /// The threshold.
    pub threshold: f64,
}

/// Claim (c)'s threshold and its end windows.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BetaClaim {
    /// The threshold of the difference of β differences.
    pub threshold: f64,
    /// Slots at each end (the first and the last this many).
    pub end_slots: u32,
}

/// The beamformer cross-check: the same runs with another beamformer on a subset.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CrossCheck {
    /// The other beamformer.
    pub beamformer: BeamformingMethod,
    /// The replications it covers.
    pub replications: Vec<u64>,
    /// The objectives it covers.
    pub objectives: Vec<ObjectiveKind>,
    /// The direct-link regimes it covers.
    pub direct_links: Vec<DirectLink>,
    /// The layout families it covers.
    pub layouts: Vec<String>,
    /// The schemes it covers, at `claim_elements`.
    pub schemes: Vec<Scheme>,
    /// The starts it covers.
    pub starts: Vec<Start>,
}

/// The grid of `--quick` (CI): each a subset of the full grid's.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Quick {
    /// Replications r = 1 … this.
    pub replications: u64,
    /// Objectives.
    pub objectives: Vec<ObjectiveKind>,
    /// Direct-link regimes.
    pub direct_links: Vec<DirectLink>,
    /// Layout families.
    pub layouts: Vec<String>,
    /// M of claim (a).
    pub elements: Vec<u32>,
    /// The starts.
    pub starts: Vec<Start>,
    /// The cross-check's replications.
    pub cross_check_replications: Vec<u64>,
    /// The cross-check's objectives.
    pub cross_check_objectives: Vec<ObjectiveKind>,
}

/// The study's time budget on the reference machine (2 cores).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Budget {
    /// The full study, in minutes.
    pub full_minutes: f64,
    /// `--quick`, in minutes.
    pub quick_minutes: f64,
    /// Replications timed (and never reported) before the study to project its time.
    pub pilot_replications: Vec<u64>,
    /// The fewest replications the budget may cut to.
    pub min_replications: u64,
}

impl Study {
    /// Parses and checks a study file; an error names the field and the reason.
    pub fn from_toml(text: &str) -> Result<Study, StudyError> {
        let deserializer = toml::Deserializer::parse(text)
            .map_err(|e| StudyError::Parse { path: String::new(), reason: e.to_string() })?;
        let study: Study = serde_path_to_error::deserialize(deserializer).map_err(|e| {
            StudyError::Parse { path: e.path().to_string(), reason: e.inner().to_string() }
        })?;
        study.check()?;
        Ok(study)
    }

    /// The rule of each claim: (name, quantity's unit, rule), in MODEL.md §7's order.
    pub fn rules(&self) -> [(&'static str, &'static str, Rule); 6] {
        let c = &self.claims;
        let above = |t: Threshold| Rule { threshold: t.threshold, direction: Direction::Above };
        [
            ("es_over_ms", "%", above(c.es_over_ms)),
            ("ms_over_pair", "%", above(c.ms_over_pair)),
            ("grows_with_m", "%", above(c.grows_with_m)),
            ("closer_than_pair", "m", above(c.closer_than_pair)),
            (
                "stays_on_reflection_side",
                "m",
                Rule {
                    threshold: c.stays_on_reflection_side.threshold,
                    direction: Direction::Below,
                },
            ),
            (
                "beta_pattern",
                "",
                Rule { threshold: c.beta_pattern.threshold, direction: Direction::Above },
            ),
        ]
    }

    /// The layout family named `name`.
    pub fn layout(&self, name: &str) -> Option<&LayoutFamily> {
        self.layouts.iter().find(|l| l.name == name)
    }

    fn check(&self) -> Result<(), StudyError> {
        let bad =
            |field: &str, reason: String| StudyError::Invalid { field: field.to_owned(), reason };
        if self.format != STUDY_FORMAT {
            return Err(bad("format", format!("is {:?}, expected {STUDY_FORMAT:?}", self.format)));
        }
        if !(self.confidence > 0.0 && self.confidence < 1.0) {
            return Err(bad("confidence", format!("{} is not in (0, 1)", self.confidence)));
        }
        if self.replications < 2 {
            return Err(bad("replications", "must be at least 2 (an interval needs two)".into()));
        }
        not_empty("starts", &self.starts)?;
        distinct("starts", &self.starts)?;
        self.check_layouts()?;
        self.check_grid()?;
        self.check_claims()?;
        self.check_subsets()?;
        let b = &self.budget;
        if !(b.full_minutes > 0.0 && b.quick_minutes > 0.0) {
            return Err(bad("budget", "full_minutes and quick_minutes must be positive".into()));
        }
        if !(2..=self.replications).contains(&b.min_replications) {
            return Err(bad("budget.min_replications", "must lie in 2 ..= replications".into()));
        }
        if b.pilot_replications.iter().any(|r| (1..=self.replications).contains(r)) {
            return Err(bad(
                "budget.pilot_replications",
                "must not be replications of the study (their results are never read)".into(),
            ));
        }
        Ok(())
    }

    fn check_layouts(&self) -> Result<(), StudyError> {
        not_empty("layouts", &self.layouts)?;
        distinct("layouts", &self.layouts.iter().map(|l| &l.name).collect::<Vec<_>>())?;
        for (i, family) in self.layouts.iter().enumerate() {
            not_empty(&format!("layouts[{i}].users"), &family.users)?;
            for (j, user) in family.users.iter().enumerate() {
                let field = format!("layouts[{i}].users[{j}]");
                check_region(&field, user)?;
            }
        }
        Ok(())
    }

    fn check_grid(&self) -> Result<(), StudyError> {
        let g = &self.grid;
        not_empty("grid.objectives", &g.objectives)?;
        distinct("grid.objectives", &g.objectives)?;
        check_direct_links("grid.direct_links", &g.direct_links)?;
        self.known_layouts("grid.layouts", &g.layouts)?;
        not_empty("grid.schemes", &g.schemes)?;
        distinct("grid.schemes", &g.schemes)?;
        not_empty("grid.elements", &g.elements)?;
        distinct("grid.elements", &g.elements)?;
        if g.elements.contains(&0) {
            return Err(StudyError::Invalid {
                field: "grid.elements".into(),
                reason: "M must be at least 1".into(),
            });
        }
        if !g.elements.contains(&g.claim_elements) {
            return Err(StudyError::Invalid {
                field: "grid.claim_elements".into(),
                reason: format!("{} is not one of grid.elements", g.claim_elements),
            });
        }
        distinct("grid.side_constraint_off", &g.side_constraint_off)?;
        subset("grid.side_constraint_off", &g.side_constraint_off, &g.schemes)
    }

    fn check_claims(&self) -> Result<(), StudyError> {
        for (name, _, rule) in self.rules() {
            if !(rule.threshold.is_finite() && rule.threshold >= 0.0) {
                return Err(StudyError::Invalid {
                    field: format!("claims.{name}.threshold"),
                    reason: format!("{} is not a finite non-negative number", rule.threshold),
                });
            }
        }
        if self.claims.beta_pattern.end_slots == 0 {
            return Err(StudyError::Invalid {
                field: "claims.beta_pattern.end_slots".into(),
                reason: "must be at least 1".into(),
            });
        }
        Ok(())
    }

    fn check_subsets(&self) -> Result<(), StudyError> {
        let (g, c, q) = (&self.grid, &self.cross_check, &self.quick);
        not_empty("cross_check.replications", &c.replications)?;
        if let Some(r) = c.replications.iter().find(|r| !(1..=self.replications).contains(*r)) {
            return Err(StudyError::Invalid {
                field: "cross_check.replications".into(),
                reason: format!("{r} is not a replication of the study"),
            });
        }
        subset("cross_check.objectives", &c.objectives, &g.objectives)?;
        subset_links("cross_check.direct_links", &c.direct_links, &g.direct_links)?;
        subset("cross_check.layouts", &c.layouts, &g.layouts)?;
        subset("cross_check.schemes", &c.schemes, &g.schemes)?;
        subset("cross_check.starts", &c.starts, &self.starts)?;
        if !(2..=self.replications).contains(&q.replications) {
            return Err(StudyError::Invalid {
                field: "quick.replications".into(),
                reason: "must lie in 2 ..= replications".into(),
            });
        }
        subset("quick.objectives", &q.objectives, &g.objectives)?;
        subset_links("quick.direct_links", &q.direct_links, &g.direct_links)?;
        subset("quick.layouts", &q.layouts, &g.layouts)?;
        subset("quick.elements", &q.elements, &g.elements)?;
        subset("quick.starts", &q.starts, &self.starts)?;
        subset("quick.cross_check_replications", &q.cross_check_replications, &c.replications)?;
        subset("quick.cross_check_objectives", &q.cross_check_objectives, &c.objectives)?;
        if !q.elements.contains(&g.claim_elements) {
            return Err(StudyError::Invalid {
                field: "quick.elements".into(),
                reason: format!("must hold grid.claim_elements = {}", g.claim_elements),
            });
        }
        Ok(())
    }

    fn known_layouts(&self, field: &str, names: &[String]) -> Result<(), StudyError> {
        not_empty(field, names)?;
        distinct(field, names)?;
        match names.iter().find(|n| self.layout(n).is_none()) {
            Some(name) => Err(StudyError::Invalid {
                field: field.into(),
                reason: format!("{name:?} is no family of layouts"),
            }),
            None => Ok(()),
        }
    }
}

fn check_region(field: &str, user: &UserRegion) -> Result<(), StudyError> {
    let bad = |reason: String| StudyError::Invalid { field: field.to_owned(), reason };
    let [x0, x1] = user.x_m;
    let [y0, y1] = user.y_m;
    if ![x0, x1, y0, y1].iter().all(|v| v.is_finite()) || x0 > x1 || y0 > y1 {
        return Err(bad("x_m and y_m must be finite [min, max] ranges".into()));
    }
    // The surface plane is x = x_R of the base scenario, 0 m (MODEL.md §1).
    let on_side = match user.side {
        Side::Reflection => x0 > 0.0,
        Side::Transmission => x1 < 0.0,
    };
    if !on_side {
        return Err(bad(format!("the rectangle of {} crosses the surface plane x = 0", user.name)));
    }
    Ok(())
}

fn check_direct_links(field: &str, links: &[DirectLink]) -> Result<(), StudyError> {
    not_empty(field, links)?;
    for (i, link) in links.iter().enumerate() {
        if let DirectLink::LossDb(loss) = link
            && !(0.0..=300.0).contains(loss)
        {
            return Err(StudyError::Invalid {
                field: format!("{field}[{i}]"),
                reason: format!("{loss} dB is outside [0, 300] dB"),
            });
        }
        if links[..i].contains(link) {
            return Err(StudyError::Invalid {
                field: format!("{field}[{i}]"),
                reason: "appears twice".into(),
            });
        }
    }
    Ok(())
}

fn not_empty<T>(field: &str, values: &[T]) -> Result<(), StudyError> {
    if values.is_empty() {
        return Err(StudyError::Invalid { field: field.into(), reason: "is empty".into() });
    }
    Ok(())
}

fn distinct<T: PartialEq + std::fmt::Debug>(field: &str, values: &[T]) -> Result<(), StudyError> {
    match values
        .iter()
        .enumerate()
        .map(|(i, v)| (v, &values[..i]))
        .find(|(v, before)| before.contains(v))
        .map(|(v, _)| v)
    {
        Some(twice) => Err(StudyError::Invalid {
            field: field.into(),
            reason: format!("{twice:?} appears twice"),
        }),
        None => Ok(()),
    }
}

fn subset<T: PartialEq + std::fmt::Debug>(
    field: &str,
    values: &[T],
    of: &[T],
) -> Result<(), StudyError> {
    not_empty(field, values)?;
    match values.iter().find(|v| !of.contains(v)) {
        Some(outside) => Err(StudyError::Invalid {
            field: field.into(),
            reason: format!("{outside:?} is not in the full grid"),
        }),
        None => Ok(()),
    }
}

fn subset_links(field: &str, values: &[DirectLink], of: &[DirectLink]) -> Result<(), StudyError> {
    check_direct_links(field, values)?;
    subset(field, values, of)
}
