//! `asv_gym._core`: pyo3 bindings of the `asv-sim` core. Type conversion and error mapping only;
//! all simulation lives in `asv-sim`.
//!
//! Errors: every [`asv_sim::Error`] becomes a `ValueError` carrying its message (which names the
//! field and the value), except unreadable files, which raise `OSError`; a value of the wrong
//! Python type raises `TypeError`. Nothing here unwraps user input, so no Rust panic reaches
//! Python. Records going out (metrics, encounters, events, decisions, scenarios, defaults) are
//! the core's own `serde` serialisations, so their keys are spelled once, in the core.
//!
//! One file per class (`river.rs`, `world.rs`, `task.rs`, `batch.rs`) and the conversions they
//! share (`convert.rs`); this file holds the module's functions and its table.

mod batch;
mod convert;
mod multi;
mod multi_batch;
mod river;
mod task;
mod world;

use asv_sim::planners::Method;
use asv_sim::scenario::{RandomParams, Scenario};
use asv_sim::task::{REWARD_TERMS, TaskConfig};
use batch::PyBatch;
use convert::*;
use pyo3::prelude::*;
use river::PyRiver;
use task::PyTask;
use world::PyWorld;

/// Names of the built-in scenarios.
#[pyfunction]
fn builtin_scenarios() -> Vec<&'static str> {
    Scenario::BUILTIN.to_vec()
}

/// A built-in scenario as a dict, to inspect or modify before building a `World`.
#[pyfunction]
fn builtin_scenario<'py>(py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
    to_py_data(py, &Scenario::builtin(name).map_err(to_py)?)
}

/// Parses a scenario TOML text into a dict (validating keys and types).
#[pyfunction]
fn parse_scenario_toml<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    let s = Scenario::from_toml_str(text).map_err(to_py)?;
    s.validate().map_err(to_py)?;
    to_py_data(py, &s)
}

/// Checks a scenario dict (every field's type and the values that do not need the river) and
/// returns it with every default filled in. The river is built, and placements on it checked,
/// when an environment or a `World` is made from it.
#[pyfunction]
fn normalize_scenario<'py>(py: Python<'py>, scenario: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    let s: Scenario = depythonize("scenario", scenario)?;
    s.validate().map_err(to_py)?;
    to_py_data(py, &s)
}

/// The task's settings with their defaults (`reward` holds the weight of each reward term).
#[pyfunction]
fn task_defaults(py: Python<'_>) -> PyResult<Bound<'_, PyAny>> {
    to_py_data(py, &TaskConfig::default())
}

/// The environment's contract as data: the action, every observation slot (name, meaning,
/// scale), every reward term (name, default weight, what it charges), the episode metrics' keys,
/// the end reasons and the planners, under the task settings `config` (the defaults if omitted).
#[pyfunction]
#[pyo3(signature = (config = None))]
fn schema<'py>(py: Python<'py>, config: Option<&Bound<'py, PyAny>>) -> PyResult<Bound<'py, PyAny>> {
    let config: TaskConfig = match config {
        Some(c) => depythonize("task settings", c)?,
        None => TaskConfig::default(),
    };
    config.validate().map_err(to_py)?;
    to_py_data(py, &asv_sim::task::schema::schema(&config))
}

/// The random scenario family's parameters with their defaults.
#[pyfunction]
fn random_defaults(py: Python<'_>) -> PyResult<Bound<'_, PyAny>> {
    to_py_data(py, &RandomParams::default())
}

/// Checks a frame size and view, as `render` would: `width` and `height` in pixels, `view` in
/// metres across.
#[pyfunction]
fn check_render(width: &Bound<'_, PyAny>, height: &Bound<'_, PyAny>, view: &Bound<'_, PyAny>) -> PyResult<()> {
    render_args(width, height, view).map(|_| ())
}

/// The project's colours (name, RGB, what each marks), in the order of a legend: the frames'
/// and the figures'.
#[pyfunction]
fn palette(py: Python<'_>) -> PyResult<Bound<'_, PyAny>> {
    to_py_data(py, &asv_sim::render::palette::PALETTE)
}

/// Names of the planner methods.
#[pyfunction]
fn planner_methods() -> Vec<&'static str> {
    Method::ALL.iter().map(|m| m.name()).collect()
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyRiver>()?;
    m.add_class::<PyWorld>()?;
    m.add_class::<PyTask>()?;
    m.add_class::<PyBatch>()?;
    m.add_class::<multi::PyMultiTask>()?;
    m.add_class::<multi_batch::PyMultiBatch>()?;
    m.add_function(wrap_pyfunction!(builtin_scenarios, m)?)?;
    m.add_function(wrap_pyfunction!(builtin_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(parse_scenario_toml, m)?)?;
    m.add_function(wrap_pyfunction!(planner_methods, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(normalize_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(task_defaults, m)?)?;
    m.add_function(wrap_pyfunction!(random_defaults, m)?)?;
    m.add_function(wrap_pyfunction!(schema, m)?)?;
    m.add_function(wrap_pyfunction!(check_render, m)?)?;
    m.add_function(wrap_pyfunction!(palette, m)?)?;
    m.add("OBS_BOUND", asv_sim::task::OBS_BOUND)?;
    m.add("REWARD_TERMS", REWARD_TERMS.to_vec())?;
    m.add("END_REASONS", asv_sim::world::EndReason::NAMES.to_vec())?;
    m.add("MAX_ENVS", asv_sim::batch::MAX_ENVS)?;
    m.add("VERDICTS_VERSION", asv_sim::colreg::VERDICTS_VERSION)?;
    Ok(())
}
