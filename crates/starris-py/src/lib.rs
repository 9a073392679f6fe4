//! `starris._starris`: the thin PyO3 layer under the Python package `starris`. Scenarios,
//! settings and results cross as the crates' own JSON (`starris-result/1` and the scenario's
//! fields), so the Python objects are exactly what the CLI writes; the Python side
//! (`python/starris/`) turns them into NumPy arrays and classes.

use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, RecvTimeoutError};
use std::time::Duration;

use pyo3::exceptions::PyKeyboardInterrupt;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use starris::{BlockStep, JointSettings, Progress, RunResult, Scheme, Stage, StarrisError};
use starris_channel::{ChannelError, Scenario, ValidScenario};
use starris_sdp::{BlockValue, Settings, Solution, Status, json, sdpa};

pyo3::create_exception!(
    _starris,
    InputError,
    pyo3::exceptions::PyValueError,
    "Refused input: args are (kind, message, field or None); the Python package re-raises it as \
     ScenarioError, SettingsError, ResultError or SdpInputError."
);

/// How often a waiting run looks for Ctrl-C (Python's signal handlers run on this thread).
const SIGNAL_POLL: Duration = Duration::from_millis(50);

fn input_error(kind: &str, message: String, field: Option<String>) -> PyErr {
    InputError::new_err((kind.to_owned(), message, field))
}

fn scenario_error(error: ChannelError) -> PyErr {
    let field = error.field().map(str::to_owned);
    input_error("scenario", error.to_string(), field)
}

fn starris_error(error: StarrisError) -> PyErr {
    match error {
        StarrisError::Stopped => PyKeyboardInterrupt::new_err("the run was stopped"),
        StarrisError::Channel(error) => scenario_error(error),
        StarrisError::InvalidSetting { field, .. } => {
            input_error("settings", error.to_string(), Some(field.to_owned()))
        }
        StarrisError::InvalidResult { ref field, .. } => {
            let field = Some(field.clone());
            input_error("result", error.to_string(), field)
        }
        StarrisError::Beamforming(starris_srocr::SrocrError::InvalidSetting { field, .. })
        | StarrisError::Trajectory(starris_trajectory::TrajectoryError::InvalidSetting {
            field,
            ..
        })
        | StarrisError::Power(starris_power::PowerError::InvalidSetting { field, .. }) => {
            input_error("settings", error.to_string(), Some(field.to_owned()))
        }
        StarrisError::UnknownScheme { .. } => {
            input_error("settings", error.to_string(), Some("scheme".to_owned()))
        }
        StarrisError::UnreachableUsers { .. } => {
            input_error("scenario", error.to_string(), Some("objective.kind".to_owned()))
        }
        other => pyo3::exceptions::PyRuntimeError::new_err(other.to_string()),
    }
}

fn json_error(kind: &str, error: serde_json::Error) -> PyErr {
    input_error(kind, error.to_string(), None)
}

/// Every field of the scenario as JSON, including the optional ones its own serialisation leaves
/// out at their defaults, so that Python can show and set them all.
fn full_json(scenario: &Scenario) -> PyResult<String> {
    let mut value = serde_json::to_value(scenario).map_err(|e| json_error("scenario", e))?;
    let fading = serde_json::to_value(scenario.fading).map_err(|e| json_error("scenario", e))?;
    value["fading"] = fading;
    value["propagation"]["direct_link_loss_db"] = scenario.propagation.direct_link_loss_db.into();
    value["propagation"]["direct_link"] = scenario.propagation.direct_link.into();
    let objective = &scenario.objective;
    value["objective"] = serde_json::json!({
        "kind": objective.kind,
        "weights": objective.weights,
        "guarantee": objective.guarantee,
    });
    serde_json::to_string(&value).map_err(|e| json_error("scenario", e))
}

/// The default scenario (the letter's setup, MODEL.md §1) as JSON, every field present.
#[pyfunction]
fn default_scenario_json() -> PyResult<String> {
    full_json(&Scenario::paper())
}

/// A scenario in TOML (`toml = True`) or JSON, read field by field (unknown or missing fields
/// are refused), as JSON with every field present (`full`) or as `starris` writes it.
#[pyfunction]
fn read_scenario(text: &str, toml: bool, full: bool) -> PyResult<String> {
    let scenario = if toml { Scenario::from_toml(text) } else { Scenario::from_json(text) }
        .map_err(scenario_error)?;
    if full {
        full_json(&scenario)
    } else {
        serde_json::to_string(&scenario).map_err(|e| json_error("scenario", e))
    }
}

/// The scenario as TOML (without the comments of `scenarios/paper.toml`).
#[pyfunction]
fn scenario_to_toml(scenario_json: &str) -> PyResult<String> {
    Ok(Scenario::from_json(scenario_json).map_err(scenario_error)?.to_toml())
}

fn valid(scenario_json: &str) -> PyResult<ValidScenario> {
    Scenario::from_json(scenario_json).map_err(scenario_error)?.validate().map_err(scenario_error)
}

/// Checks every field; raises naming the first one out of range.
#[pyfunction]
fn validate_scenario(scenario_json: &str) -> PyResult<()> {
    valid(scenario_json).map(|_| ())
}

/// The default joint settings (with one thread per core) as JSON.
#[pyfunction]
fn default_settings_json() -> PyResult<String> {
    let threads = std::thread::available_parallelism().map_or(1, usize::from);
    let settings = JointSettings::default().with(|d| d.threads = threads);
    serde_json::to_string(&settings).map_err(|e| json_error("settings", e))
}

/// A progress report as the Python callback gets it: `iteration`, `max_iterations`, `block`
/// (as results spell it), `objective_bps_hz` (the sum rate), `objective` and `objective_value`
/// (the run's own objective, MODEL.md §9), and `stage`: `"step"` with `slot`, `done` and
/// `slots` (per-slot blocks) or `step` and `max_steps` (the trajectory block, and the power
/// block on an objective other than the sum rate), or `"finished"` with `accepted`.
fn event_dict<'py>(py: Python<'py>, report: &Progress) -> PyResult<Bound<'py, PyDict>> {
    let event = PyDict::new(py);
    event.set_item("iteration", report.iteration)?;
    event.set_item("max_iterations", report.max_iterations)?;
    event.set_item("block", report.block.name())?;
    event.set_item("objective_bps_hz", report.objective_bps_hz)?;
    event.set_item("objective", report.objective.name())?;
    event.set_item("objective_value", report.objective_value)?;
    match report.stage {
        Stage::Step(step) => {
            event.set_item("stage", "step")?;
            match step {
                BlockStep::Slot { slot, done, slots } => {
                    event.set_item("slot", slot)?;
                    event.set_item("done", done)?;
                    event.set_item("slots", slots)?;
                }
                BlockStep::Step { step, max_steps } => {
                    event.set_item("step", step)?;
                    event.set_item("max_steps", max_steps)?;
                }
            }
        }
        Stage::Finished { accepted } => {
            event.set_item("stage", "finished")?;
            event.set_item("accepted", accepted)?;
        }
    }
    Ok(event)
}

/// Runs `scheme` on the scenario with the settings (JSON) and returns the result's JSON
/// (`starris-result/1`, as `starris run` writes it). The optimisation runs on its own thread
/// without the GIL; this thread calls `progress` after every block step and every block (see
/// `event_dict`) and checks for Ctrl-C, which stops the run at the next step of whichever block
/// runs and raises `KeyboardInterrupt`.
#[pyfunction]
#[pyo3(signature = (scenario_json, scheme, settings_json, progress=None))]
fn run(
    py: Python<'_>,
    scenario_json: &str,
    scheme: &str,
    settings_json: &str,
    progress: Option<Py<PyAny>>,
) -> PyResult<String> {
    let scenario = valid(scenario_json)?;
    let scheme: Scheme = scheme.parse().map_err(starris_error)?;
    let settings: JointSettings =
        serde_json::from_str(settings_json).map_err(|e| json_error("settings", e))?;
    let optimiser = settings.validate().map_err(starris_error)?;
    let stop = AtomicBool::new(false);
    let (sender, receiver) = mpsc::channel::<Progress>();
    // Shared with the GIL-free waits below, which need a `Sync` handle.
    let receiver = Mutex::new(receiver);
    let (scenario, optimiser, stop_flag) = (&scenario, &optimiser, &stop);
    std::thread::scope(|scope| {
        let worker = scope.spawn(move || {
            // Per-slot blocks report from their pool's threads (a `Sender` is `Sync`).
            optimiser.run_until(
                scenario,
                scheme,
                &|p: &Progress| {
                    // The receiver outlives the worker unless this thread is being abandoned.
                    let _ = sender.send(*p);
                },
                stop_flag,
            )
        });
        let mut failure: Option<PyErr> = None;
        loop {
            let next = py.detach(|| match receiver.lock() {
                Ok(receiver) => receiver.recv_timeout(SIGNAL_POLL),
                Err(_) => Err(RecvTimeoutError::Disconnected),
            });
            match next {
                Ok(report) => {
                    let called = match (&progress, &failure) {
                        (Some(callback), None) => event_dict(py, &report)
                            .and_then(|event| callback.call1(py, (event,)).map(|_| ())),
                        _ => Ok(()),
                    };
                    // Ctrl-C is looked for after every report too: steps can come faster than
                    // the poll.
                    if let (None, Err(error)) = (&failure, called.and_then(|()| py.check_signals()))
                    {
                        stop.store(true, Ordering::Relaxed);
                        failure = Some(error);
                    }
                }
                Err(RecvTimeoutError::Timeout) => {
                    if let (None, Err(error)) = (&failure, py.check_signals()) {
                        stop.store(true, Ordering::Relaxed);
                        failure = Some(error);
                    }
                }
                Err(RecvTimeoutError::Disconnected) => break,
            }
        }
        let outcome = py
            .detach(|| worker.join())
            .map_err(|_| pyo3::exceptions::PyRuntimeError::new_err("the optimiser panicked"))?;
        if let Some(error) = failure {
            return Err(error);
        }
        let result = outcome.map_err(starris_error)?;
        result.to_json().map_err(starris_error)
    })
}

/// The scheme names, in the CLI's order.
#[pyfunction]
fn schemes() -> Vec<String> {
    Scheme::ALL.iter().map(|scheme| scheme.to_string()).collect()
}

/// Reads a result (JSON) as `starris-result/1`; raises naming the field if it is not one.
#[pyfunction]
fn check_result(result_json: &str) -> PyResult<()> {
    RunResult::from_json(result_json).map(|_| ()).map_err(starris_error)
}

/// Re-checks a result (JSON) against the scenario with the channel model alone; returns the
/// evaluation as JSON.
#[pyfunction]
fn evaluate(py: Python<'_>, scenario_json: &str, result_json: &str) -> PyResult<String> {
    let scenario = valid(scenario_json)?;
    let result = RunResult::from_json(result_json).map_err(starris_error)?;
    let evaluation = py.detach(|| starris::evaluate(&scenario, &result)).map_err(starris_error)?;
    serde_json::to_string(&evaluation).map_err(|e| json_error("result", e))
}

fn sdp_error(error: starris_sdp::SdpError) -> PyErr {
    input_error("sdp", error.to_string(), None)
}

/// The status's name; for SDPA files in SDPA's naming, whose (P) is the solver's dual.
fn status_name(status: &Status, sdpa_convention: bool) -> (&'static str, String) {
    let (primal, dual) = if sdpa_convention {
        ("dual_infeasible", "primal_infeasible")
    } else {
        ("primal_infeasible", "dual_infeasible")
    };
    let name = match status {
        Status::Optimal => "optimal",
        Status::NearOptimal { .. } => "near_optimal",
        Status::PrimalInfeasible { .. } => primal,
        Status::DualInfeasible { .. } => dual,
        Status::IterationLimit { .. } => "iteration_limit",
        Status::NumericalFailure { .. } => "numerical_failure",
    };
    (name, format!("{status:?}"))
}

fn block_value<'py>(py: Python<'py>, value: &BlockValue) -> PyResult<Bound<'py, PyDict>> {
    let block = PyDict::new(py);
    match value {
        BlockValue::Diagonal(values) => {
            block.set_item("kind", "diagonal")?;
            block.set_item("values", values.clone())?;
        }
        BlockValue::Matrix(matrix) => {
            let rows = |part: fn(&starris_sdp::c64) -> f64| -> Vec<Vec<f64>> {
                (0..matrix.nrows())
                    .map(|i| (0..matrix.ncols()).map(|j| part(&matrix[(i, j)])).collect())
                    .collect()
            };
            block.set_item("kind", "matrix")?;
            block.set_item("re", rows(|z| z.re))?;
            block.set_item("im", rows(|z| z.im))?;
        }
    }
    Ok(block)
}

fn solution_dict<'py>(
    py: Python<'py>,
    solution: &Solution,
    sdpa_convention: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    let (name, detail) = status_name(&solution.status, sdpa_convention);
    out.set_item("status", name)?;
    out.set_item("status_detail", detail)?;
    let (primal, dual) = if sdpa_convention {
        let sdpa::SdpaObjectives { primal, dual } = sdpa::sdpa_objectives(solution);
        (primal, dual)
    } else {
        (solution.primal_objective, solution.dual_objective)
    };
    out.set_item("primal_objective", primal)?;
    out.set_item("dual_objective", dual)?;
    out.set_item("iterations", solution.iterations)?;
    out.set_item("solve_time_s", solution.solve_time.as_secs_f64())?;
    let accuracy = PyDict::new(py);
    accuracy.set_item("relative_gap", solution.accuracy.relative_gap)?;
    accuracy.set_item("primal_infeasibility", solution.accuracy.primal_infeasibility)?;
    accuracy.set_item("dual_infeasibility", solution.accuracy.dual_infeasibility)?;
    out.set_item("accuracy", accuracy)?;
    let blocks = |values: &[BlockValue]| -> PyResult<Bound<'py, PyList>> {
        let list = PyList::empty(py);
        for value in values {
            list.append(block_value(py, value)?)?;
        }
        Ok(list)
    };
    out.set_item("x", blocks(&solution.x)?)?;
    out.set_item("y", solution.y.clone())?;
    out.set_item("z", blocks(&solution.z)?)?;
    out.set_item("removed_constraints", solution.removed_constraints.clone())?;
    Ok(out)
}

/// Solves an SDP given as SDPA sparse text (`sdpa = True`, objectives in SDPA's convention) or
/// as starris-sdp JSON, with the solver settings as JSON (`None`: defaults), without the GIL.
#[pyfunction]
#[pyo3(signature = (text, sdpa, settings_json=None))]
fn solve_sdp<'py>(
    py: Python<'py>,
    text: &str,
    sdpa: bool,
    settings_json: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    let problem = if sdpa { sdpa::read(text) } else { json::read(text) }.map_err(sdp_error)?;
    let settings: Settings = match settings_json {
        Some(text) => serde_json::from_str(text).map_err(|e| json_error("sdp-settings", e))?,
        None => Settings::default(),
    };
    let solver = settings.validate().map_err(sdp_error)?;
    let solution = py.detach(|| solver.solve(&problem));
    solution_dict(py, &solution, sdpa)
}

/// The compiled half of the Python package `starris`.
#[pymodule]
fn _starris(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("InputError", m.py().get_type::<InputError>())?;
    m.add_function(wrap_pyfunction!(default_scenario_json, m)?)?;
    m.add_function(wrap_pyfunction!(read_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(scenario_to_toml, m)?)?;
    m.add_function(wrap_pyfunction!(validate_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(default_settings_json, m)?)?;
    m.add_function(wrap_pyfunction!(schemes, m)?)?;
    m.add_function(wrap_pyfunction!(check_result, m)?)?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(solve_sdp, m)?)?;
    Ok(())
}
