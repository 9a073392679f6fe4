//! Sweeps: a grid of schemes × seeds × scenario fields expanded into cases, each named by a hash
//! of its inputs so that finished cases are recognised and any batch scheduler can run shards.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use starris_channel::{Fading, Scenario, ValidScenario};

use crate::error::StarrisError;
use crate::result::RunResult;
use crate::scheme::Scheme;
use crate::settings::JointSettings;

/// The `format` of a sweep manifest.
pub const SWEEP_FORMAT: &str = "starris-sweep/1";

/// A sweep file (TOML): the base scenario, the schemes, the seeds and a grid over any scenario
/// field named by its dotted path (`"surface.elements" = [10, 20]`, `"users.0.position_m" =
/// [[30, -20], [40, -20]]`). Cases are every scheme × grid point × seed.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    /// The base scenario, inline. At most one of `scenario` and `scenario_file`; the paper's
    /// default when both are absent.
    #[serde(default)]
    pub scenario: Option<Scenario>,
    /// The base scenario as a file (TOML, or JSON when it ends in `.json`), relative to the
    /// sweep file's folder.
    #[serde(default)]
    pub scenario_file: Option<PathBuf>,
    /// The schemes, by name.
    pub schemes: Vec<Scheme>,
    /// Fading seeds; the base scenario's own seed when absent.
    #[serde(default)]
    pub seeds: Option<Vec<u64>>,
    /// Scenario fields by dotted path, each with the values it takes.
    #[serde(default)]
    pub grid: BTreeMap<String, Vec<serde_json::Value>>,
    /// Settings of every run (`threads` does not change results and is not part of a case's id).
    #[serde(default)]
    pub settings: JointSettings,
}

/// One case of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    /// `<scheme>-<16 hex digits>`: the scheme and a hash of everything that decides the result.
    pub id: String,
    /// The scheme.
    pub scheme: Scheme,
    /// The fading seed.
    pub seed: u64,
    /// The grid values of this case, by dotted path.
    pub overrides: BTreeMap<String, serde_json::Value>,
    /// The case's scenario, validated.
    pub scenario: ValidScenario,
    /// The case's settings (a sweep's are every case's; a study's differ by start and
    /// beamformer).
    pub settings: JointSettings,
}

/// What a manifest records of each case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CaseLabel {
    /// The case id (its file is `<id>.json`).
    pub id: String,
    /// The scheme.
    pub scheme: Scheme,
    /// The fading seed.
    pub seed: u64,
    /// The grid values, by dotted path.
    pub overrides: BTreeMap<String, serde_json::Value>,
}

impl CaseLabel {
    /// The case in words: `energy-splitting, seed 2, surface.elements = 40`.
    pub fn describe(&self) -> String {
        describe_case(self.scheme, Some(self.seed), &self.overrides)
    }
}

impl Case {
    /// The case in words, as [`CaseLabel::describe`].
    pub fn describe(&self) -> String {
        describe_case(self.scheme, Some(self.seed), &self.overrides)
    }
}

/// A case in words: its scheme, its seed (`None`: the base scenario's) and each grid value as
/// `path = value` (strings without quotes).
pub fn describe_case(
    scheme: Scheme,
    seed: Option<u64>,
    overrides: &BTreeMap<String, serde_json::Value>,
) -> String {
    let seed = seed.map_or_else(|| "the scenario's seed".to_owned(), |s| format!("seed {s}"));
    let mut words = format!("{scheme}, {seed}");
    for (path, value) in overrides {
        let value = match value {
            serde_json::Value::String(text) => text.clone(),
            other => other.to_string(),
        };
        words += &format!(", {path} = {value}");
    }
    words
}

/// The manifest `starris sweep` writes beside the case files (`sweep.json`): every case of the
/// whole sweep, whichever shard ran.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepManifest {
    /// Always [`SWEEP_FORMAT`].
    pub format: String,
    /// The `starris` version that expanded the sweep (every case id includes it).
    #[serde(default)]
    pub version: String,
    /// The grid's dotted paths, in column order.
    pub grid: Vec<String>,
    /// Every case, in sweep order.
    pub cases: Vec<CaseLabel>,
}

impl SweepManifest {
    /// Why a folder holding manifest `self` cannot take the sweep of manifest `other`, in words;
    /// `None` when they are the same sweep.
    pub fn differs_from(&self, other: &SweepManifest) -> Option<String> {
        if self == other {
            return None;
        }
        if self.version != other.version {
            return Some(format!(
                "it was written by starris {}, this is starris {}",
                or_unknown(&self.version),
                or_unknown(&other.version)
            ));
        }
        if self.grid != other.grid {
            return Some(format!(
                "its grid is over [{}], this sweep's over [{}]",
                self.grid.join(", "),
                other.grid.join(", ")
            ));
        }
        let first = self.cases.iter().zip(&other.cases).find(|(a, b)| a != b);
        Some(match first {
            Some((a, b)) => format!(
                "its cases differ from this sweep's: {} ({}) where this sweep has {} ({})",
                a.id,
                a.describe(),
                b.id,
                b.describe()
            ),
            None => format!("it has {} cases, this sweep {}", self.cases.len(), other.cases.len()),
        })
    }
}

fn or_unknown(version: &str) -> &str {
    if version.is_empty() { "(unknown)" } else { version }
}

/// The `format` of a sweep summary.
pub const SWEEP_SUMMARY_FORMAT: &str = "starris-sweep-summary/1";

/// What one invocation of a sweep did to its shard (`starris sweep --summary FILE`), for tools
/// that drive sweeps.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSummary {
    /// Always [`SWEEP_SUMMARY_FORMAT`].
    pub format: String,
    /// Cases of the whole sweep.
    pub cases: usize,
    /// The shard (index, count).
    pub shard: [usize; 2],
    /// Cases in the shard.
    pub in_shard: usize,
    /// Cases optimised by this invocation.
    pub run: usize,
    /// Cases whose finished file was already there.
    pub already_finished: usize,
    /// Cases written as the relabelled run of an identical computation.
    pub relabelled: usize,
    /// Damaged case files that were recomputed, with the reason.
    pub recomputed_damaged: Vec<String>,
}

/// 64-bit FNV-1a: a small stable hash (the same on every machine and build) for case ids.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes
        .iter()
        .fold(0xcbf2_9ce4_8422_2325, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3))
}

/// The id of a run of `scheme` on `scenario` with `settings`: a hash of the scenario, the scheme,
/// the settings other than `threads` and this crate's version.
pub fn case_id(scenario: &Scenario, scheme: Scheme, settings: &JointSettings) -> String {
    let settings = settings.with(|d| d.threads = 1);
    let inputs = serde_json::json!({
        "scenario": scenario,
        "scheme": scheme,
        "settings": settings,
        "version": env!("CARGO_PKG_VERSION"),
    });
    format!("{scheme}-{:016x}", fnv1a(inputs.to_string().as_bytes()))
}

/// The key of the computation a case stands for: its [`case_id`] with every input that cannot
/// change the run normalised. Without direct links the fading never enters the model (h = +0
/// exactly), so the seed (unless the scheme draws its random phases from it) and the fading's
/// coherence do not matter: cases with the same key have the same run (MODEL.md §7).
pub fn computation_key(scenario: &Scenario, scheme: Scheme, settings: &JointSettings) -> String {
    let mut canonical = scenario.clone();
    if !canonical.propagation.direct_link {
        canonical.fading = starris_channel::FadingModel::default();
        canonical.propagation.direct_link_loss_db = 0.0;
        if !scheme.draws_random_phases() {
            canonical.seed = 0;
        }
    }
    case_id(&canonical, scheme, settings)
}

/// Sets the field at `path` (dots between object keys and array indices) of a JSON value. A key
/// missing from an object is added (fields at their defaults are not serialised; a key that is
/// no field at all is refused when the scenario is read back).
fn set_path(
    root: &mut serde_json::Value,
    path: &str,
    value: serde_json::Value,
) -> Result<(), String> {
    let mut target = root;
    for key in path.split('.') {
        target = match target {
            serde_json::Value::Object(map) => {
                map.entry(key).or_insert_with(|| serde_json::Value::Object(Default::default()))
            }
            serde_json::Value::Array(items) => {
                let index: usize = key.parse().map_err(|_| format!("`{key}` is not an index"))?;
                let len = items.len();
                items.get_mut(index).ok_or_else(|| format!("index {index} of {len} entries"))?
            }
            _ => return Err(format!("`{key}` goes below a plain value")),
        };
    }
    *target = value;
    Ok(())
}

/// The scenario `json` with `value` at `path`.
fn with_value(
    json: &serde_json::Value,
    path: &str,
    value: &serde_json::Value,
) -> Result<Scenario, String> {
    let mut json = json.clone();
    set_path(&mut json, path, value.clone())?;
    serde_json::from_value(json).map_err(|e| e.to_string())
}

impl SweepSpec {
    /// Reads a sweep file; `scenario_file` is read relative to `folder` (the sweep file's).
    pub fn from_toml(text: &str, folder: &Path) -> Result<SweepSpec, StarrisError> {
        let mut spec: SweepSpec =
            toml::from_str(text).map_err(|e| StarrisError::sweep("(file)", e.to_string()))?;
        if let Some(file) = spec.scenario_file.take() {
            if spec.scenario.is_some() {
                return Err(StarrisError::sweep(
                    "scenario_file",
                    "give either `scenario` or `scenario_file`, not both",
                ));
            }
            let path = folder.join(&file);
            let text = std::fs::read_to_string(&path).map_err(|e| {
                StarrisError::sweep("scenario_file", format!("{}: {e}", path.display()))
            })?;
            let scenario = if path.extension().is_some_and(|e| e == "json") {
                Scenario::from_json(&text)
            } else {
                Scenario::from_toml(&text)
            };
            spec.scenario = Some(scenario.map_err(|e| {
                StarrisError::sweep("scenario_file", format!("{}: {e}", path.display()))
            })?);
        }
        Ok(spec)
    }

    /// Every case of the sweep, validated, in order: scheme, then grid point (the last path
    /// varying fastest), then seed. An invalid grid value is an error naming the path.
    pub fn cases(&self) -> Result<Vec<Case>, StarrisError> {
        if self.schemes.is_empty() {
            return Err(StarrisError::sweep("schemes", "at least one scheme is needed"));
        }
        let base = self.scenario.clone().unwrap_or_else(Scenario::paper);
        // Seeds come from `seeds` or from a grid over `seed`, never both; `None` keeps the
        // grid's (or the base scenario's) seed.
        let seeds: Vec<Option<u64>> = match (&self.seeds, self.grid.contains_key("seed")) {
            (Some(_), true) => {
                return Err(StarrisError::sweep(
                    "grid.seed",
                    "give the seeds either as `seeds` or as a grid over `seed`, not both",
                ));
            }
            (Some(seeds), false) => seeds.iter().copied().map(Some).collect(),
            (None, _) => vec![None],
        };
        if seeds.is_empty() {
            return Err(StarrisError::sweep("seeds", "at least one seed is needed"));
        }
        let mut points: Vec<BTreeMap<String, serde_json::Value>> = vec![BTreeMap::new()];
        for (path, values) in &self.grid {
            if values.is_empty() {
                return Err(StarrisError::sweep(format!("grid.{path}"), "no values"));
            }
            points = points
                .into_iter()
                .flat_map(|point| {
                    values.iter().map(move |v| {
                        let mut next = point.clone();
                        next.insert(path.clone(), v.clone());
                        next
                    })
                })
                .collect();
        }
        let base_json = serde_json::to_value(&base)
            .map_err(|e| StarrisError::sweep("scenario", e.to_string()))?;
        // Each value alone on the base: a path that is no field, or a value of the wrong type,
        // is named by its path.
        for (path, values) in &self.grid {
            for value in values {
                with_value(&base_json, path, value)
                    .map_err(|reason| StarrisError::sweep(format!("grid.{path}"), reason))?;
            }
        }
        let mut cases = Vec::new();
        for &scheme in &self.schemes {
            for point in &points {
                let mut json = base_json.clone();
                for (path, value) in point {
                    set_path(&mut json, path, value.clone())
                        .map_err(|reason| StarrisError::sweep(format!("grid.{path}"), reason))?;
                }
                for &seed in &seeds {
                    if let Some(seed) = seed {
                        json["seed"] = serde_json::json!(seed);
                    }
                    let where_ = || format!("case {}", describe_case(scheme, seed, point));
                    let scenario: Scenario = serde_json::from_value(json.clone())
                        .map_err(|e| StarrisError::sweep(where_(), e.to_string()))?;
                    // A case is labelled with what it is computed from: setting any grid value
                    // again on the scenario as computed must change nothing.
                    let computed = serde_json::to_value(&scenario)
                        .map_err(|e| StarrisError::sweep(where_(), e.to_string()))?;
                    for (path, value) in point {
                        if with_value(&computed, path, value).as_ref() != Ok(&scenario) {
                            return Err(StarrisError::sweep(
                                format!("grid.{path}"),
                                format!("{value} does not reach the scenario it labels"),
                            ));
                        }
                    }
                    let id = case_id(&scenario, scheme, &self.settings);
                    let scenario = scenario
                        .validate()
                        .map_err(|e| StarrisError::sweep(where_(), e.to_string()))?;
                    let seed = scenario.seed();
                    let (overrides, settings) = (point.clone(), self.settings);
                    cases.push(Case { id, scheme, seed, overrides, scenario, settings });
                }
            }
        }
        Ok(cases)
    }

    /// The manifest of `cases` (as returned by [`SweepSpec::cases`]).
    pub fn manifest(&self, cases: &[Case]) -> SweepManifest {
        SweepManifest::of_cases(self.grid.keys().cloned().collect(), cases)
    }
}

impl SweepManifest {
    /// The manifest of `cases`, whose labels have the keys `grid` (the merged table's columns).
    pub fn of_cases(grid: Vec<String>, cases: &[Case]) -> SweepManifest {
        SweepManifest {
            format: SWEEP_FORMAT.to_owned(),
            version: env!("CARGO_PKG_VERSION").to_owned(),
            grid,
            cases: cases
                .iter()
                .map(|c| CaseLabel {
                    id: c.id.clone(),
                    scheme: c.scheme,
                    seed: c.seed,
                    overrides: c.overrides.clone(),
                })
                .collect(),
        }
    }
}

/// Whether a stored result is the finished run of `id`: the id recomputed from the result's own
/// scenario, scheme and settings.
pub fn result_is_case(result: &RunResult, id: &str) -> bool {
    case_id(&result.scenario, result.scheme, &result.settings) == id
}

/// Shard `index` of `count` (0 ≤ index < count): the cases whose position modulo `count` is
/// `index`, so that shards are balanced over the grid.
pub fn shard(cases: Vec<Case>, index: usize, count: usize) -> Result<Vec<Case>, StarrisError> {
    if count == 0 || index >= count {
        return Err(StarrisError::sweep("shard", "needs I/N with N ≥ 1 and 0 ≤ I < N"));
    }
    Ok(cases.into_iter().enumerate().filter(|(i, _)| i % count == index).map(|(_, c)| c).collect())
}

impl RunResult {
    /// This run as the run of `scenario`, a case with the same [`computation_key`]: the
    /// scenario and its fading draw replaced, every decision, objective, trace and timing kept
    /// (the timings are those of the computation that ran). An error when the keys differ.
    pub fn for_equivalent_case(&self, scenario: &ValidScenario) -> Result<RunResult, StarrisError> {
        let key = |s: &Scenario| computation_key(s, self.scheme, &self.settings);
        if key(scenario.scenario()) != key(&self.scenario) {
            return Err(StarrisError::InvalidResult {
                field: "scenario".to_owned(),
                reason: "the case is another computation (its key differs)".to_owned(),
            });
        }
        Ok(RunResult {
            scenario: scenario.scenario().clone(),
            fading: Fading::for_scenario(scenario).to_nested(),
            ..self.clone()
        })
    }
}
