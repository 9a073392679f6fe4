//! A study's cases (MODEL.md §7): every run the grid and the cross-check call for, each with
//! its scenario (the default scenario with the cell's objective, direct link, layout draw, seed,
//! M and side constraint) and its settings (start, beamformer).

use std::collections::BTreeMap;

use starris::{
    BeamformingMethod, Case, JointSettings, ObjectiveKind, Scenario, Scheme, Start, SweepManifest,
    case_id,
};
use starris_channel::User;

use crate::error::StudyError;
use crate::study::{DirectLink, Study};

/// Which part of the study a case belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Part {
    /// The grid, with the study's beamformer.
    Grid,
    /// The cross-check, with its own beamformer.
    CrossCheck,
}

/// A cell of the grid: what is maximised, the direct link and the layout family.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Cell {
    /// What is maximised.
    pub objective: ObjectiveKind,
    /// The direct-link regime.
    pub direct_link: DirectLink,
    /// The layout family.
    pub layout: String,
}

/// One run of a study.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct StudyCase {
    /// The grid or the cross-check.
    pub part: Part,
    /// What is maximised.
    pub objective: ObjectiveKind,
    /// The direct-link regime.
    pub direct_link: DirectLink,
    /// The layout family's name.
    pub layout: String,
    /// The replication: the scenario's seed and the layout's draw.
    pub replication: u64,
    /// The scheme.
    pub scheme: Scheme,
    /// M.
    pub elements: u32,
    /// Whether the side constraint x_n ≥ x_R holds.
    pub side_constraint: bool,
    /// The initial trajectory.
    pub start: Start,
    /// The beamformer.
    pub beamformer: BeamformingMethod,
}

/// The subsets a study's cases range over (the full grid's, or `--quick`'s).
struct Ranges<'a> {
    replications: Vec<u64>,
    cross_check_replications: &'a [u64],
    cross_check_objectives: &'a [ObjectiveKind],
    starts: &'a [Start],
    objectives: &'a [ObjectiveKind],
    direct_links: &'a [DirectLink],
    layouts: &'a [String],
    elements: &'a [u32],
}

impl Study {
    /// Every case of the study (`quick`: of `--quick`'s subset), grid first, in a fixed order:
    /// per objective, direct link, layout and replication, the schemes with the side constraint
    /// (`no-surface`, which has no elements, at `claim_elements` only and only with direct
    /// links; the others at every M),
    /// then those run without it, each from every start.
    pub fn cases(&self, quick: bool) -> Vec<StudyCase> {
        let g = &self.grid;
        let ranges = if quick {
            Ranges {
                replications: (1..=self.quick.replications).collect(),
                cross_check_replications: &self.quick.cross_check_replications,
                cross_check_objectives: &self.quick.cross_check_objectives,
                starts: &self.quick.starts,
                objectives: &self.quick.objectives,
                direct_links: &self.quick.direct_links,
                layouts: &self.quick.layouts,
                elements: &self.quick.elements,
            }
        } else {
            Ranges {
                replications: (1..=self.replications).collect(),
                cross_check_replications: &self.cross_check.replications,
                cross_check_objectives: &self.cross_check.objectives,
                starts: &self.starts,
                objectives: &g.objectives,
                direct_links: &g.direct_links,
                layouts: &g.layouts,
                elements: &g.elements,
            }
        };
        let mut cases = Vec::new();
        for cell in cells(&ranges) {
            let (objective, direct_link, layout, replication) = cell;
            let mut add = |scheme, elements, side_constraint| {
                for &start in ranges.starts {
                    cases.push(StudyCase {
                        part: Part::Grid,
                        objective,
                        direct_link,
                        layout: layout.clone(),
                        replication,
                        scheme,
                        elements,
                        side_constraint,
                        start,
                        beamformer: self.beamformer,
                    });
                }
            };
            for &scheme in &g.schemes {
                if scheme == Scheme::NoSurface {
                    // Without direct links it serves no one (`StarrisError::UnreachableUsers`).
                    if matches!(direct_link, DirectLink::LossDb(_)) {
                        add(scheme, g.claim_elements, true);
                    }
                } else {
                    ranges.elements.iter().for_each(|&m| add(scheme, m, true));
                }
            }
            g.side_constraint_off.iter().for_each(|&scheme| add(scheme, g.claim_elements, false));
        }
        cases.extend(self.cross_check_cases(&ranges));
        cases
    }

    /// The cross-check's cases within `ranges`.
    fn cross_check_cases(&self, ranges: &Ranges<'_>) -> Vec<StudyCase> {
        let c = &self.cross_check;
        let within = Ranges {
            replications: ranges.cross_check_replications.to_vec(),
            cross_check_replications: ranges.cross_check_replications,
            cross_check_objectives: ranges.cross_check_objectives,
            starts: ranges.starts,
            objectives: ranges.cross_check_objectives,
            direct_links: &c.direct_links,
            layouts: &c.layouts,
            elements: ranges.elements,
        };
        let mut cases = Vec::new();
        for (objective, direct_link, layout, replication) in cells(&within) {
            let inside = ranges.objectives.contains(&objective)
                && ranges.direct_links.contains(&direct_link)
                && ranges.layouts.contains(&layout);
            if !inside {
                continue;
            }
            for &scheme in &c.schemes {
                for &start in ranges.starts.iter().filter(|s| c.starts.contains(s)) {
                    cases.push(StudyCase {
                        part: Part::CrossCheck,
                        objective,
                        direct_link,
                        layout: layout.clone(),
                        replication,
                        scheme,
                        elements: self.grid.claim_elements,
                        side_constraint: true,
                        start,
                        beamformer: c.beamformer,
                    });
                }
            }
        }
        cases
    }

    /// The scenario of `case`: the default scenario (`Scenario::paper`) with the case's
    /// objective, direct link, users (the layout family drawn for the replication), seed, M and
    /// side constraint.
    pub fn scenario(&self, case: &StudyCase) -> Result<Scenario, StudyError> {
        let family = self.layout(&case.layout).ok_or_else(|| StudyError::Invalid {
            field: "layout".into(),
            reason: format!("{:?} is no family of layouts", case.layout),
        })?;
        let mut s = Scenario::paper();
        s.seed = case.replication;
        s.objective.kind = case.objective;
        match case.direct_link {
            DirectLink::LossDb(loss) => s.propagation.direct_link_loss_db = loss,
            DirectLink::Absent(_) => s.propagation.direct_link = false,
        }
        s.users = family
            .users
            .iter()
            .zip(family.draw(case.replication))
            .map(|(region, position_m)| User {
                name: region.name.clone(),
                side: region.side,
                position_m,
            })
            .collect();
        s.surface.elements = case.elements as usize;
        s.uav.stay_on_reflection_side = case.side_constraint;
        Ok(s)
    }

    /// The settings of `case`: `base` with the case's start and beamformer.
    pub fn settings(&self, case: &StudyCase, base: &JointSettings) -> JointSettings {
        base.with(|s| {
            s.start = case.start;
            s.beamforming.method = case.beamformer;
        })
    }
}

/// The keys of a study case's label, in the merged table's column order (M has a column of
/// its own, `elements`, in every merged table).
pub const LABEL_KEYS: [&str; 7] =
    ["beamformer", "direct_link", "layout", "objective", "part", "side_constraint", "start"];

impl StudyCase {
    /// The case's cell.
    pub fn cell(&self) -> Cell {
        Cell {
            objective: self.objective,
            direct_link: self.direct_link,
            layout: self.layout.clone(),
        }
    }

    /// What the case's label shows beside its scheme and seed: every coordinate of the case
    /// but M, by the names of [`LABEL_KEYS`].
    pub fn labels(&self) -> BTreeMap<String, serde_json::Value> {
        let direct_link = match self.direct_link {
            DirectLink::LossDb(loss) => serde_json::json!(loss),
            DirectLink::Absent(_) => serde_json::json!("none"),
        };
        let values = [
            serde_json::json!(self.beamformer),
            direct_link,
            serde_json::json!(self.layout),
            serde_json::json!(self.objective),
            serde_json::json!(self.part),
            serde_json::json!(self.side_constraint),
            serde_json::json!(self.start),
        ];
        LABEL_KEYS.iter().map(|k| (*k).to_owned()).zip(values).collect()
    }
}

impl Study {
    /// The study as a sweep (`quick`: `--quick`'s subset): every case with its id, label,
    /// validated scenario and settings (`base` with the case's start and beamformer), and the
    /// manifest, so that `starris sweep` runs, shards, resumes and merges it as any sweep.
    pub fn sweep(
        &self,
        quick: bool,
        base: &JointSettings,
    ) -> Result<(Vec<Case>, SweepManifest), StudyError> {
        let mut cases = Vec::new();
        for case in self.cases(quick) {
            let scenario = self.scenario(&case)?;
            let settings = self.settings(&case, base);
            let id = case_id(&scenario, case.scheme, &settings);
            let labels = case.labels();
            let scenario = scenario.validate().map_err(|e| StudyError::Case {
                case: starris::describe_case(case.scheme, Some(case.replication), &labels),
                reason: e.to_string(),
            })?;
            cases.push(Case {
                id,
                scheme: case.scheme,
                seed: case.replication,
                overrides: labels,
                scenario,
                settings,
            });
        }
        let grid = LABEL_KEYS.iter().map(|k| (*k).to_owned()).collect();
        let manifest = SweepManifest::of_cases(grid, &cases);
        Ok((cases, manifest))
    }
}

/// Every (objective, direct link, layout, replication) of `ranges`, in that nesting.
fn cells(ranges: &Ranges<'_>) -> Vec<(ObjectiveKind, DirectLink, String, u64)> {
    let mut cells = Vec::new();
    for &objective in ranges.objectives {
        for &direct_link in ranges.direct_links {
            for layout in ranges.layouts {
                for &replication in &ranges.replications {
                    cells.push((objective, direct_link, layout.clone(), replication));
                }
            }
        }
    }
    cells
}
