//! What a study reads of each finished case (MODEL.md §7, "Quantities"): its coordinates, its
//! objective as a rate, where its UAV went relative to the surface, and its mean β per slot.

use starris::{ObjectiveKind, RunResult, Scheme};

use crate::cases::{Part, StudyCase};
use crate::error::StudyError;
use crate::study::DirectLink;

/// One finished case, reduced to what the claims need.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct CaseQuantities {
    /// The case: its coordinates.
    pub case: StudyCase,
    /// The objective as a rate, E (bit/s/Hz per slot): the average sum rate, the geometric mean
    /// of the flight-average user rates, or the least of them.
    pub rate_equivalent_bps_hz: f64,
    /// The least horizontal distance of q_1 … q_{N+1} from the surface's position ω_R, m.
    pub closest_approach_m: f64,
    /// max_n max(0, x_R − x_n) over q_1 … q_{N+1}: how deep the UAV went into the
    /// transmission side, m.
    pub excursion_m: f64,
    /// Per slot, the mean β over the elements serving the reflection side (NaN without a
    /// surface).
    pub mean_beta_reflection: Vec<f64>,
    /// Per slot, the same for the transmission side.
    pub mean_beta_transmission: Vec<f64>,
}

/// E of `objective` from per-slot rates `[slot][user]`.
pub fn rate_equivalent_bps_hz(objective: ObjectiveKind, rates_bps_hz: &[Vec<f64>]) -> f64 {
    let users = rates_bps_hz.first().map_or(0, Vec::len);
    let slots = rates_bps_hz.len().max(1) as f64;
    let flight: Vec<f64> =
        (0..users).map(|k| rates_bps_hz.iter().map(|r| r[k]).sum::<f64>() / slots).collect();
    match objective {
        ObjectiveKind::ProportionalFairness => {
            (flight.iter().map(|r| r.ln()).sum::<f64>() / users.max(1) as f64).exp()
        }
        ObjectiveKind::MaxMin => flight.iter().copied().fold(f64::INFINITY, f64::min),
        ObjectiveKind::SumRate | ObjectiveKind::WeightedSumRate => flight.iter().sum(),
    }
}

impl CaseQuantities {
    /// The quantities of `case`, finished as `result`.
    pub fn of(case: &StudyCase, result: &RunResult) -> CaseQuantities {
        let surface = result.scenario.surface.position_m;
        let slots = &result.slots;
        let q = &result.trajectory_m;
        let closest_approach_m =
            q.iter().map(|&p| starris_channel::distance(p, surface)).fold(f64::INFINITY, f64::min);
        let excursion_m = q.iter().map(|p| (surface[0] - p[0]).max(0.0)).fold(0.0, f64::max);
        let mean = |side: Option<&starris::SideCoefficients>| {
            side.filter(|c| !c.beta.is_empty())
                .map_or(f64::NAN, |c| c.beta.iter().sum::<f64>() / c.beta.len() as f64)
        };
        let rates: Vec<Vec<f64>> = slots.iter().map(|s| s.rate_bps_hz.clone()).collect();
        CaseQuantities {
            case: case.clone(),
            rate_equivalent_bps_hz: rate_equivalent_bps_hz(case.objective, &rates),
            closest_approach_m,
            excursion_m,
            mean_beta_reflection: slots.iter().map(|s| mean(s.reflection.as_ref())).collect(),
            mean_beta_transmission: slots.iter().map(|s| mean(s.transmission.as_ref())).collect(),
        }
    }
}

/// The value of column `name` in a CSV row, by the header.
fn column<'a>(
    header: &[&str],
    row: &[&'a str],
    name: &str,
    line: usize,
) -> Result<&'a str, StudyError> {
    header
        .iter()
        .position(|h| *h == name)
        .and_then(|i| row.get(i).copied())
        .ok_or_else(|| StudyError::Csv { line, reason: format!("no column {name}") })
}

fn parsed<T: std::str::FromStr>(text: &str, name: &str, line: usize) -> Result<T, StudyError> {
    text.parse().map_err(|_| StudyError::Csv { line, reason: format!("{name} = {text:?}") })
}

fn direct_link_of(text: &str, line: usize) -> Result<DirectLink, StudyError> {
    if text == "none" {
        Ok(DirectLink::Absent(crate::study::NoDirectLink::None))
    } else {
        Ok(DirectLink::LossDb(parsed(text, "direct_link", line)?))
    }
}

/// The reported runs back from a report's `quantities.csv` and `beta.csv` (as
/// [`crate::StudyReport::quantities_csv`] and [`crate::StudyReport::beta_csv`] write them), so
/// that [`crate::Study::report`] recomputes every verdict from the committed tables: runs
/// without rows in `beta.csv` get no β.
pub fn quantities_from_csv(
    quantities_csv: &str,
    beta_csv: &str,
) -> Result<Vec<CaseQuantities>, StudyError> {
    let mut lines = quantities_csv.lines();
    let header: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
    let mut runs = Vec::new();
    for (i, text) in lines.enumerate() {
        let (line, row) = (i + 2, text.split(',').collect::<Vec<_>>());
        let col = |name| column(&header, &row, name, line);
        let objective = ObjectiveKind::from_name(col("objective")?)
            .ok_or_else(|| StudyError::Csv { line, reason: "unknown objective".into() })?;
        let case = StudyCase {
            part: Part::Grid,
            objective,
            direct_link: direct_link_of(col("direct_link")?, line)?,
            layout: col("layout")?.to_owned(),
            replication: parsed(col("replication")?, "replication", line)?,
            scheme: parsed(col("scheme")?, "scheme", line)?,
            elements: parsed(col("elements")?, "elements", line)?,
            side_constraint: parsed(col("side_constraint")?, "side_constraint", line)?,
            start: parsed(col("start")?, "start", line)?,
            beamformer: parsed(col("beamformer")?, "beamformer", line)?,
        };
        runs.push(CaseQuantities {
            case,
            rate_equivalent_bps_hz: parsed(col("rate_equivalent_bps_hz")?, "E", line)?,
            closest_approach_m: parsed(col("closest_approach_m")?, "closest_approach_m", line)?,
            excursion_m: parsed(col("excursion_m")?, "excursion_m", line)?,
            mean_beta_reflection: Vec::new(),
            mean_beta_transmission: Vec::new(),
        });
    }
    let mut lines = beta_csv.lines();
    let header: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
    for (i, text) in lines.enumerate() {
        let (line, row) = (i + 2, text.split(',').collect::<Vec<_>>());
        let col = |name| column(&header, &row, name, line);
        let objective = ObjectiveKind::from_name(col("objective")?);
        let link = direct_link_of(col("direct_link")?, line)?;
        let (layout, replication, elements) = (
            col("layout")?,
            parsed::<u64>(col("replication")?, "replication", line)?,
            parsed::<u32>(col("elements")?, "elements", line)?,
        );
        let run = runs
            .iter_mut()
            .find(|q| {
                Some(q.case.objective) == objective
                    && q.case.direct_link == link
                    && q.case.layout == layout
                    && q.case.replication == replication
                    && q.case.elements == elements
                    && q.case.scheme == Scheme::EnergySplitting
                    && q.case.side_constraint
            })
            .ok_or_else(|| StudyError::Csv { line, reason: "no such run in quantities".into() })?;
        run.mean_beta_reflection.push(parsed(col("mean_beta_reflection")?, "β^r", line)?);
        run.mean_beta_transmission.push(parsed(col("mean_beta_transmission")?, "β^t", line)?);
    }
    Ok(runs)
}
