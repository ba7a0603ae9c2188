//! `asv_gym._core`: pyo3 bindings of the `asv-sim` core. Type conversion and error mapping only;
//! all simulation lives in `asv-sim`.
//!
//! Errors: every [`asv_sim::Error`] becomes a `ValueError` carrying its message (which names the
//! field and the value), except unreadable files, which raise `OSError`; a value of the wrong
//! Python type raises `TypeError`. Nothing here unwraps user input, so no Rust panic reaches
//! Python. Records going out (metrics, encounters, events, decisions, scenarios, defaults) are
//! the core's own `serde` serialisations, so their keys are spelled once, in the core.

use asv_sim::batch::{Autoreset, Batch, StepBuffers};
use asv_sim::geom::Vec2;
use asv_sim::planners::Method;
use asv_sim::river::{Crs, Current, GeneratorParams, River};
use asv_sim::scenario::{RandomParams, Scenario};
use asv_sim::task::{EncounterOutcome, Episodes, REWARD_TERMS, StepResult, Task, TaskConfig};
use asv_sim::world::{EndReason, World};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3, PyReadonlyArray2, PyReadonlyArrayDyn, PyReadwriteArrayDyn};
use pyo3::exceptions::{PyOSError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyMapping, PyString};
use serde_json::Value;
use std::sync::Arc;

fn to_py(e: asv_sim::Error) -> PyErr {
    match e {
        asv_sim::Error::Io { .. } => PyOSError::new_err(e.to_string()),
        _ => PyValueError::new_err(e.to_string()),
    }
}

/// Deepest nesting of a settings or scenario document.
const MAX_DEPTH: usize = 32;

/// Converts plain Python data (dicts with string keys, lists, tuples, numpy arrays and scalars,
/// strings, paths, numbers, booleans, `None`) into a JSON value, strictly: a `bool` (Python's or
/// numpy's) stays a boolean, so it is refused where a number is expected; NaN and infinities are
/// refused here, naming the field; integers must fit in 64 bits.
fn to_value(what: &str, path: &str, obj: &Bound<'_, PyAny>, depth: usize) -> PyResult<Value> {
    let field = |p: &str| {
        if p.is_empty() {
            String::new()
        } else {
            format!(" field `{p}`")
        }
    };
    let type_error = |reason: String| PyTypeError::new_err(format!("invalid {what}{}: {reason}", field(path)));
    if depth > MAX_DEPTH {
        return Err(PyValueError::new_err(format!(
            "invalid {what}{}: nested deeper than {MAX_DEPTH} levels",
            field(path)
        )));
    }
    if obj.is_none() {
        return Ok(Value::Null);
    }
    if let Ok(b) = obj.cast::<PyBool>() {
        return Ok(Value::Bool(b.is_true()));
    }
    // numpy's bool scalar is no Python bool, and no number either.
    if obj.get_type().name()?.to_str()?.starts_with("bool") {
        return Ok(Value::Bool(obj.is_truthy()?));
    }
    if obj.hasattr("__fspath__")? {
        let path = obj.call_method0("__fspath__")?;
        if let Ok(s) = path.cast::<PyString>() {
            return Ok(Value::String(s.to_str()?.to_owned()));
        }
    }
    if obj.is_instance_of::<PyInt>() || (obj.hasattr("__index__")? && !obj.is_instance_of::<PyFloat>()) {
        let n = obj.call_method0("__index__")?;
        if let Ok(v) = n.extract::<i64>() {
            return Ok(Value::from(v));
        }
        if let Ok(v) = n.extract::<u64>() {
            return Ok(Value::from(v));
        }
        return Err(PyValueError::new_err(format!(
            "invalid {what}{}: the integer {n} does not fit in 64 bits",
            field(path)
        )));
    }
    if obj.is_instance_of::<PyFloat>() || obj.hasattr("__float__")? {
        let v: f64 = obj.extract()?;
        return serde_json::Number::from_f64(v).map(Value::Number).ok_or_else(|| {
            PyValueError::new_err(format!("invalid {what}{} = {v}: must be a finite number", field(path)))
        });
    }
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(Value::String(s.to_str()?.to_owned()));
    }
    if let Ok(m) = obj.cast::<PyMapping>() {
        let mut out = serde_json::Map::new();
        for item in m.items()?.iter() {
            let (k, v): (Bound<'_, PyAny>, Bound<'_, PyAny>) = item.extract()?;
            let Ok(key) = k.extract::<String>() else {
                return Err(type_error(format!("keys must be strings, got {}", k.repr()?)));
            };
            let sub = if path.is_empty() {
                key.clone()
            } else {
                format!("{path}.{key}")
            };
            out.insert(key, to_value(what, &sub, &v, depth + 1)?);
        }
        return Ok(Value::Object(out));
    }
    if obj.hasattr("__len__")? && obj.hasattr("__getitem__")? && !obj.hasattr("keys")? {
        let n = obj.len()?;
        let mut out = Vec::with_capacity(n.min(1 << 20));
        for (i, item) in obj.try_iter()?.enumerate() {
            out.push(to_value(what, &format!("{path}[{i}]"), &item?, depth + 1)?);
        }
        return Ok(Value::Array(out));
    }
    Err(type_error(format!(
        "unsupported type {} (expected a dict, list, string, number, bool or None)",
        obj.get_type().name()?
    )))
}

/// Deserialises `obj` into `T`, with errors naming the path of the offending field: a value of
/// the wrong type raises `TypeError`, anything else `ValueError`.
fn depythonize<T: serde::de::DeserializeOwned>(what: &str, obj: &Bound<'_, PyAny>) -> PyResult<T> {
    let value = to_value(what, "", obj, 0)?;
    if !value.is_object() {
        return Err(PyTypeError::new_err(format!(
            "invalid {what}: expected a dict, got {}",
            obj.get_type().name()?
        )));
    }
    serde_path_to_error::deserialize(value).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        let msg = if path == "." {
            format!("invalid {what}: {inner}")
        } else {
            format!("invalid {what} field `{path}`: {inner}")
        };
        if inner.to_string().starts_with("invalid type") {
            PyTypeError::new_err(msg)
        } else {
            PyValueError::new_err(msg)
        }
    })
}

/// The core's serialisation of `value` as Python data.
fn to_py_data<'py, T: serde::Serialize>(py: Python<'py>, value: &T) -> PyResult<Bound<'py, PyAny>> {
    pythonize::pythonize(py, value).map_err(|e| PyValueError::new_err(e.to_string()))
}

fn points_to_array<'py>(py: Python<'py>, pts: &[Vec2]) -> Bound<'py, PyArray2<f64>> {
    let flat: Vec<f64> = pts.iter().flat_map(|p| [p.x, p.y]).collect();
    numpy::ndarray::Array2::from_shape_vec((pts.len(), 2), flat)
        .expect("shape matches the data")
        .into_pyarray(py)
}

fn array_to_points(field: &str, a: &PyReadonlyArray2<'_, f64>) -> PyResult<Vec<Vec2>> {
    let view = a.as_array();
    if view.ncols() != 2 {
        return Err(PyValueError::new_err(format!(
            "invalid `{field}`: expected an array of shape (n, 2), got {:?}",
            view.shape()
        )));
    }
    Ok(view.rows().into_iter().map(|r| Vec2::new(r[0], r[1])).collect())
}

fn method(name: &str) -> PyResult<Method> {
    Method::from_name(name).ok_or_else(|| {
        let known: Vec<&str> = Method::ALL.iter().map(|m| m.name()).collect();
        PyValueError::new_err(format!(
            "invalid `method` = {name:?}: known methods are {}",
            known.join(", ")
        ))
    })
}

/// A river reach: banks, centreline, arc-length frame and current.
#[pyclass(name = "River", module = "asv_gym._core", frozen)]
struct PyRiver {
    inner: Arc<River>,
}

impl PyRiver {
    fn wrap(river: asv_sim::Result<River>) -> PyResult<Self> {
        Ok(PyRiver {
            inner: Arc::new(river.map_err(to_py)?),
        })
    }
}

#[pymethods]
impl PyRiver {
    /// The built-in Kerian reach of the source paper.
    #[staticmethod]
    fn kerian() -> PyResult<Self> {
        Self::wrap(asv_sim::river::kerian_reach())
    }

    /// A procedural river; keyword arguments are the generator's parameters.
    #[staticmethod]
    #[pyo3(signature = (**params))]
    fn generate(params: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let p: GeneratorParams = match params {
            Some(d) => depythonize("river parameters", d.as_any())?,
            None => GeneratorParams::default(),
        };
        Self::wrap(p.generate())
    }

    /// Bank lines from a GeoJSON file: `crs` is `"wgs84"` (longitude and latitude, RFC 7946),
    /// `"planar"` (metres) or `None` to take the document's word (WGS84 unless it declares a
    /// projected CRS).
    #[staticmethod]
    #[pyo3(signature = (path, crs = None))]
    fn from_geojson(path: &str, crs: Option<&str>) -> PyResult<Self> {
        let crs = crs
            .map(|c| {
                serde_json::from_value::<Crs>(Value::String(c.to_string()))
                    .map_err(|e| PyValueError::new_err(format!("invalid `crs` = {c:?}: {e}")))
            })
            .transpose()?;
        Self::wrap(River::from_geojson_file(path, crs))
    }

    /// Bank lines from a CSV file with header `bank,x,y`.
    #[staticmethod]
    fn from_csv(path: &str) -> PyResult<Self> {
        Self::wrap(River::from_csv_file(path))
    }

    /// Bank lines given as (n, 2) arrays, upstream to downstream.
    #[staticmethod]
    fn from_banks(left: PyReadonlyArray2<'_, f64>, right: PyReadonlyArray2<'_, f64>) -> PyResult<Self> {
        let (l, r) = (array_to_points("left", &left)?, array_to_points("right", &right)?);
        Self::wrap(River::from_banks(l, r))
    }

    /// Centreline length, m.
    #[getter]
    fn length(&self) -> f64 {
        self.inner.length()
    }

    /// Centreline vertices, shape (n, 2).
    #[getter]
    fn centreline<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        points_to_array(py, self.inner.centreline())
    }

    /// Left bank vertices, shape (n, 2).
    #[getter]
    fn left_bank<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        points_to_array(py, self.inner.left_bank())
    }

    /// Right bank vertices, shape (n, 2).
    #[getter]
    fn right_bank<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        points_to_array(py, self.inner.right_bank())
    }

    /// Station of each centreline vertex, m.
    #[getter]
    fn stations<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.inner.stations().to_vec().into_pyarray(py)
    }

    /// `(s, offset, tangent_heading, half_left, half_right)` of the point (x, y).
    fn frame(&self, x: f64, y: f64) -> (f64, f64, f64, f64, f64) {
        let f = self.inner.frame(Vec2::new(x, y));
        (f.s, f.offset, f.tangent_heading, f.half_left, f.half_right)
    }

    /// Whether (x, y) is water.
    fn is_water(&self, x: f64, y: f64) -> bool {
        self.inner.is_water(Vec2::new(x, y))
    }

    /// Closest-point distances (left, right) to the banks, m.
    fn bank_distances(&self, x: f64, y: f64) -> (f64, f64) {
        self.inner.bank_distances(Vec2::new(x, y))
    }

    /// Distances (left, right) to the banks along the beam of a vessel heading `psi` (rad).
    #[pyo3(signature = (x, y, psi, max_range = 1000.0))]
    fn beam_distances(&self, x: f64, y: f64, psi: f64, max_range: f64) -> (f64, f64) {
        self.inner.beam_distances(Vec2::new(x, y), psi, max_range)
    }

    /// Width at station `s`, m.
    fn width_at(&self, s: f64) -> f64 {
        self.inner.width_at(s)
    }

    /// Point at station `s` and lateral offset `offset`.
    #[pyo3(signature = (s, offset = 0.0))]
    fn point_at(&self, s: f64, offset: f64) -> (f64, f64) {
        let p = self.inner.point_at(s, offset);
        (p.x, p.y)
    }

    /// Water velocity (vx, vy) at (x, y), m/s, for a current of mid-channel speed `max_speed`
    /// (positive downstream) and profile exponent `exponent`.
    #[pyo3(signature = (x, y, max_speed, exponent = 2.0))]
    fn current_at(&self, x: f64, y: f64, max_speed: f64, exponent: f64) -> PyResult<(f64, f64)> {
        let current = Current { max_speed, exponent };
        current.validate("").map_err(to_py)?;
        let c = self.inner.current_at(&current, Vec2::new(x, y));
        Ok((c.x, c.y))
    }

    fn __repr__(&self) -> String {
        format!(
            "River(length={:.1} m, vertices={})",
            self.inner.length(),
            self.inner.centreline().len()
        )
    }
}

fn obstacle_rows<'py>(py: Python<'py>, world: &World) -> Bound<'py, PyArray2<f64>> {
    let rows: Vec<f64> = world
        .obstacles()
        .iter()
        .flat_map(|o| [o.position.x, o.position.y, o.radius])
        .collect();
    numpy::ndarray::Array2::from_shape_vec((world.obstacles().len(), 3), rows)
        .expect("shape matches the data")
        .into_pyarray(py)
}

/// One episode of a scenario.
#[pyclass(name = "World", module = "asv_gym._core")]
struct PyWorld {
    inner: World,
    scenario: Scenario,
}

impl PyWorld {
    fn build(scenario: Scenario) -> PyResult<Self> {
        let inner = scenario.build().map_err(to_py)?;
        Ok(PyWorld { inner, scenario })
    }
}

#[pymethods]
impl PyWorld {
    /// Builds a world from a scenario: a built-in name (`"paper-overtaking"`, ...) or a dict with
    /// the scenario's fields (unknown keys raise `ValueError`).
    #[new]
    fn new(scenario: &Bound<'_, PyAny>) -> PyResult<Self> {
        let spec = if let Ok(name) = scenario.extract::<String>() {
            Scenario::builtin(&name).map_err(to_py)?
        } else {
            depythonize("scenario", scenario)?
        };
        Self::build(spec)
    }

    /// Builds a world from TOML text.
    #[staticmethod]
    fn from_toml(text: &str) -> PyResult<Self> {
        Self::build(Scenario::from_toml_str(text).map_err(to_py)?)
    }

    /// The scenario as a dict (every default filled in).
    #[getter]
    fn scenario<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py_data(py, &self.scenario)
    }

    /// Advances one control period steering for `heading_command` (rad). Returns the end reason
    /// when the episode ended, else `None`.
    fn step(&mut self, py: Python<'_>, heading_command: f64) -> PyResult<Option<&'static str>> {
        let world = &mut self.inner;
        let end = py.detach(|| world.step(heading_command)).map_err(to_py)?;
        Ok(end.map(EndReason::name))
    }

    /// What `method` (`"balance"`, `"khatib-apf"`, `"gecui-apf"`, `"colreg-apf"`) commands now.
    fn expert<'py>(&self, py: Python<'py>, method: &str) -> PyResult<Bound<'py, PyAny>> {
        let d = self.inner.expert(self::method(method)?);
        to_py_data(py, &d)
    }

    /// Runs the episode to its end with `method` steering the ASV; returns the end reason.
    fn run(&mut self, py: Python<'_>, method: &str) -> PyResult<&'static str> {
        let m = self::method(method)?;
        let world = &mut self.inner;
        let end = py.detach(|| world.run(m)).map_err(to_py)?;
        Ok(end.name())
    }

    /// The river.
    #[getter]
    fn river(&self) -> PyRiver {
        PyRiver {
            inner: self.inner.river().clone(),
        }
    }

    /// Simulated time, s.
    #[getter]
    fn time(&self) -> f64 {
        self.inner.time()
    }

    /// Whether the episode has ended.
    #[getter]
    fn done(&self) -> bool {
        self.inner.end().is_some()
    }

    /// Why the episode ended, or `None`.
    #[getter]
    fn end_reason(&self) -> Option<&'static str> {
        self.inner.end().map(EndReason::name)
    }

    /// What the ASV hit (for `collision`), as a dict `{"kind", "index"}`, or `None`.
    #[getter]
    fn collided_with<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        match self.inner.end() {
            Some(EndReason::Collision(t)) => {
                let d = PyDict::new(py);
                d.set_item("kind", t.kind())?;
                d.set_item("index", t.index())?;
                Ok(Some(d))
            }
            _ => Ok(None),
        }
    }

    /// ASV state `[x, y, psi, u, v, r]`.
    #[getter]
    fn asv_state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let s = self.inner.asv().state;
        vec![s.x, s.y, s.psi, s.u, s.v, s.r].into_pyarray(py)
    }

    /// ASV velocity over ground (vx, vy), m/s.
    #[getter]
    fn asv_velocity(&self) -> (f64, f64) {
        let v = self.inner.asv_velocity();
        (v.x, v.y)
    }

    /// Target ship states, shape (n, 6).
    #[getter]
    fn targets_state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let rows: Vec<f64> = self
            .inner
            .targets()
            .iter()
            .flat_map(|t| {
                let s = t.vessel.state;
                [s.x, s.y, s.psi, s.u, s.v, s.r]
            })
            .collect();
        numpy::ndarray::Array2::from_shape_vec((self.inner.targets().len(), 6), rows)
            .expect("shape matches the data")
            .into_pyarray(py)
    }

    /// Static obstacles `[x, y, radius]`, shape (n, 3).
    #[getter]
    fn obstacles<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        obstacle_rows(py, &self.inner)
    }

    /// Per-obstacle encounter records (static obstacles first, then targets), with the same keys
    /// as the `encounters` of the episode metrics.
    fn encounters<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let outcomes: Vec<EncounterOutcome> = self
            .inner
            .encounters()
            .iter()
            .map(|(t, r)| EncounterOutcome::new(*t, r, self.inner.planner_params().d_0))
            .collect();
        to_py_data(py, &outcomes)
    }

    /// Logged events: dicts with `time_s`, `kind` and the things involved.
    fn events<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py_data(py, &self.inner.events())
    }

    /// The recorded trajectory (scenario `sim.record = true`), or `None`: a dict with `time` (n,),
    /// `asv` (n, 6), `asv_frame` (n, 2: station, offset) and `targets` (k, n, 2).
    fn trajectory<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Some(tr) = self.inner.trajectory() else {
            return Ok(None);
        };
        let n = tr.time.len();
        let d = PyDict::new(py);
        d.set_item("time", tr.time.clone().into_pyarray(py))?;
        let asv: Vec<f64> = tr.asv.iter().flat_map(|s| [s.x, s.y, s.psi, s.u, s.v, s.r]).collect();
        d.set_item(
            "asv",
            numpy::ndarray::Array2::from_shape_vec((n, 6), asv)
                .expect("shape")
                .into_pyarray(py),
        )?;
        let fr: Vec<f64> = tr.asv_frame.iter().flat_map(|(s, o)| [*s, *o]).collect();
        d.set_item(
            "asv_frame",
            numpy::ndarray::Array2::from_shape_vec((n, 2), fr)
                .expect("shape")
                .into_pyarray(py),
        )?;
        let k = tr.targets.len();
        let tg: Vec<f64> = tr
            .targets
            .iter()
            .flat_map(|v| v.iter().flat_map(|p| [p.x, p.y]))
            .collect();
        let tg: Bound<'py, PyArray3<f64>> = numpy::ndarray::Array3::from_shape_vec((k, n, 2), tg)
            .expect("shape")
            .into_pyarray(py);
        d.set_item("targets", tg)?;
        Ok(Some(d))
    }

    /// RMS lateral offset of the ASV over recorded samples with x in [lo, hi), or `None`.
    fn rms_offset_over_x(&self, lo: f64, hi: f64) -> Option<f64> {
        self.inner.trajectory().and_then(|t| t.rms_offset_over_x(lo, hi))
    }

    fn __repr__(&self) -> String {
        format!(
            "World(scenario={:?}, time={:.1} s, end={:?})",
            self.scenario.name,
            self.inner.time(),
            self.inner.end().map(EndReason::name)
        )
    }
}

/// The reinforcement-learning task of `asv_gym.RiverEnv`: one environment in Rust.
#[pyclass(name = "Task", module = "asv_gym._core")]
struct PyTask {
    inner: Task,
}

/// Settings and episodes from the Python arguments shared by `Task` and `Batch`.
fn task_args(
    config: &Bound<'_, PyAny>,
    scenario: &Bound<'_, PyAny>,
    random: Option<&Bound<'_, PyAny>>,
) -> PyResult<(TaskConfig, Episodes)> {
    let config: TaskConfig = depythonize("environment settings", config)?;
    config.validate().map_err(to_py)?;
    let episodes = match scenario.extract::<String>() {
        Ok(name) if name == "random" => {
            let params: RandomParams = match random {
                Some(r) => depythonize("random scenario parameters", r)?,
                None => RandomParams::default(),
            };
            Episodes::random(params)
        }
        Ok(name) => Episodes::fixed(Scenario::builtin(&name).map_err(to_py)?),
        Err(_) => Episodes::fixed(depythonize("scenario", scenario)?),
    }
    .map_err(to_py)?;
    if random.is_some() && !matches!(episodes, Episodes::Random { .. }) {
        return Err(PyValueError::new_err(
            "invalid `random`: random scenario parameters need scenario=\"random\"",
        ));
    }
    Ok((config, episodes))
}

#[pymethods]
impl PyTask {
    /// `config`: the task settings (dict); `scenario`: a built-in name, `"random"`, or a scenario
    /// dict; `random`: the random family's parameters (dict) when `scenario == "random"`.
    #[new]
    #[pyo3(signature = (config, scenario, random = None, seed = 0))]
    fn new(
        config: &Bound<'_, PyAny>,
        scenario: &Bound<'_, PyAny>,
        random: Option<&Bound<'_, PyAny>>,
        seed: u64,
    ) -> PyResult<Self> {
        let (config, episodes) = task_args(config, scenario, random)?;
        Ok(PyTask {
            inner: Task::new(config, episodes, seed).map_err(to_py)?,
        })
    }

    /// Length of the observation vector.
    #[getter]
    fn observation_size(&self) -> usize {
        self.inner.observation_size()
    }

    /// An independent copy in the same state (same episode, same generator state).
    fn copy(&self) -> PyTask {
        PyTask {
            inner: self.inner.clone(),
        }
    }

    /// Names of the observation slots.
    fn observation_names(&self) -> Vec<String> {
        self.inner.observation_names()
    }

    /// Starts a new episode (reseeding first when `seed` is given); returns the observation.
    #[pyo3(signature = (seed = None))]
    fn reset<'py>(&mut self, py: Python<'py>, seed: Option<u64>) -> PyResult<Bound<'py, PyArray1<f32>>> {
        let task = &mut self.inner;
        let mut obs = vec![0.0f32; task.observation_size()];
        py.detach(|| -> asv_sim::Result<()> {
            task.reset(seed)?;
            task.observe(&mut obs);
            Ok(())
        })
        .map_err(to_py)?;
        Ok(obs.into_pyarray(py))
    }

    /// The current observation.
    fn observe<'py>(&mut self, py: Python<'py>) -> Bound<'py, PyArray1<f32>> {
        let mut obs = vec![0.0f32; self.inner.observation_size()];
        self.inner.observe(&mut obs);
        obs.into_pyarray(py)
    }

    /// One control period under `action` in [-1, 1]: `(obs, reward, terminated, truncated, terms)`.
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: f64,
    ) -> PyResult<(Bound<'py, PyArray1<f32>>, f64, bool, bool, Bound<'py, PyDict>)> {
        let task = &mut self.inner;
        let mut obs = vec![0.0f32; task.observation_size()];
        let r = py
            .detach(|| -> asv_sim::Result<StepResult> {
                let r = task.step(action)?;
                task.observe(&mut obs);
                Ok(r)
            })
            .map_err(to_py)?;
        let terms = PyDict::new(py);
        for (name, v) in r.terms.named() {
            terms.set_item(name, v)?;
        }
        Ok((obs.into_pyarray(py), r.reward, r.terminated, r.truncated, terms))
    }

    /// The action planner `method` would take now, in [-1, 1].
    fn expert_action(&mut self, method: &str) -> PyResult<f64> {
        Ok(self.inner.expert_action(self::method(method)?))
    }

    /// Metrics of the episode so far (complete once it has ended).
    fn metrics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py_data(py, &self.inner.metrics())
    }

    /// Whether the episode has ended.
    #[getter]
    fn done(&self) -> bool {
        self.inner.done()
    }

    /// ASV state `[x, y, psi, u, v, r]`.
    #[getter]
    fn asv_state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let s = self.inner.world().asv().state;
        vec![s.x, s.y, s.psi, s.u, s.v, s.r].into_pyarray(py)
    }

    /// Static obstacles of the current episode, `[x, y, radius]` rows.
    #[getter]
    fn obstacles<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        obstacle_rows(py, self.inner.world())
    }

    /// Time step of one `step`, s.
    #[getter]
    fn control_dt(&self) -> f64 {
        self.inner.world().sim().control_dt
    }

    /// The river of the current episode.
    #[getter]
    fn river(&self) -> PyRiver {
        PyRiver {
            inner: self.inner.world().river().clone(),
        }
    }

    /// An RGB frame of the current state, shape (height, width, 3), uint8.
    fn render<'py>(
        &self,
        py: Python<'py>,
        width: &Bound<'py, PyAny>,
        height: &Bound<'py, PyAny>,
        view: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray3<u8>>> {
        frame_array(py, &self.inner, width, height, view)
    }
}

/// N environments in Rust, stepped in parallel into caller-owned numpy buffers.
#[pyclass(name = "Batch", module = "asv_gym._core")]
struct PyBatch {
    inner: Batch,
}

fn slice_mut<'a, T: numpy::Element>(field: &str, a: &'a mut PyReadwriteArrayDyn<'_, T>) -> PyResult<&'a mut [T]> {
    a.as_slice_mut()
        .map_err(|_| PyValueError::new_err(format!("`{field}` must be a C-contiguous array")))
}

#[pymethods]
impl PyBatch {
    /// `autoreset` is `"next-step"` or `"same-step"`; environment `i` is seeded with `seed + i`.
    #[new]
    #[pyo3(signature = (config, scenario, num_envs, random = None, seed = 0, autoreset = "next-step"))]
    fn new(
        config: &Bound<'_, PyAny>,
        scenario: &Bound<'_, PyAny>,
        num_envs: usize,
        random: Option<&Bound<'_, PyAny>>,
        seed: u64,
        autoreset: &str,
    ) -> PyResult<Self> {
        let (config, episodes) = task_args(config, scenario, random)?;
        let mode = match autoreset {
            "next-step" => Autoreset::NextStep,
            "same-step" => Autoreset::SameStep,
            other => {
                return Err(PyValueError::new_err(format!(
                    "invalid `autoreset` = {other:?}: expected \"next-step\" or \"same-step\""
                )));
            }
        };
        Ok(PyBatch {
            inner: Batch::new(config, episodes, num_envs, seed, mode).map_err(to_py)?,
        })
    }

    #[getter]
    fn num_envs(&self) -> usize {
        self.inner.len()
    }

    /// An independent copy in the same state.
    fn copy(&self) -> PyBatch {
        PyBatch {
            inner: self.inner.clone(),
        }
    }

    #[getter]
    fn observation_size(&self) -> usize {
        self.inner.observation_size()
    }

    /// Names of the observation slots.
    fn observation_names(&self) -> Vec<String> {
        self.inner.task(0).observation_names()
    }

    /// Time step of one `step`, s.
    #[getter]
    fn control_dt(&self) -> f64 {
        self.inner.task(0).world().sim().control_dt
    }

    /// Resets environments (all, or where `mask`), reseeding those with a seed, and writes all
    /// observations into `obs` (float32, shape (n, observation_size)).
    #[pyo3(signature = (seeds, obs, mask = None))]
    fn reset(
        &mut self,
        py: Python<'_>,
        seeds: Vec<Option<u64>>,
        mut obs: PyReadwriteArrayDyn<'_, f32>,
        mask: Option<PyReadonlyArrayDyn<'_, bool>>,
    ) -> PyResult<()> {
        let obs = slice_mut("obs", &mut obs)?;
        let mask_slice = match &mask {
            Some(m) => Some(
                m.as_slice()
                    .map_err(|_| PyValueError::new_err("`reset_mask` must be contiguous"))?,
            ),
            None => None,
        };
        let batch = &mut self.inner;
        py.detach(|| batch.reset(&seeds, mask_slice, obs)).map_err(to_py)
    }

    /// Steps every environment with `actions` (float64, shape (n,)), writing into the buffers.
    #[allow(clippy::too_many_arguments)]
    fn step(
        &mut self,
        py: Python<'_>,
        actions: PyReadonlyArrayDyn<'_, f64>,
        mut obs: PyReadwriteArrayDyn<'_, f32>,
        mut rewards: PyReadwriteArrayDyn<'_, f64>,
        mut terminated: PyReadwriteArrayDyn<'_, bool>,
        mut truncated: PyReadwriteArrayDyn<'_, bool>,
        mut final_obs: PyReadwriteArrayDyn<'_, f32>,
        mut terms: PyReadwriteArrayDyn<'_, f64>,
    ) -> PyResult<()> {
        let actions = actions
            .as_slice()
            .map_err(|_| PyValueError::new_err("`actions` must be contiguous"))?;
        let out = StepBuffers {
            obs: slice_mut("obs", &mut obs)?,
            rewards: slice_mut("rewards", &mut rewards)?,
            terminated: slice_mut("terminated", &mut terminated)?,
            truncated: slice_mut("truncated", &mut truncated)?,
            final_obs: slice_mut("final_obs", &mut final_obs)?,
            terms: slice_mut("terms", &mut terms)?,
        };
        let batch = &mut self.inner;
        py.detach(|| batch.step(actions, out)).map_err(to_py)
    }

    /// Metrics of the episode environment `i` finished on the last step, or `None`.
    fn final_metrics<'py>(&self, py: Python<'py>, i: usize) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.check_index(i)?;
        self.inner.final_metrics(i).map(|m| to_py_data(py, m)).transpose()
    }

    /// Metrics of environment `i`'s running episode.
    fn metrics<'py>(&self, py: Python<'py>, i: usize) -> PyResult<Bound<'py, PyAny>> {
        self.check_index(i)?;
        to_py_data(py, &self.inner.task(i).metrics())
    }

    /// The action `method` would take now in every environment, written into `out` (float64, (n,)).
    fn expert_actions(&mut self, py: Python<'_>, method: &str, mut out: PyReadwriteArrayDyn<'_, f64>) -> PyResult<()> {
        let m = self::method(method)?;
        let out = slice_mut("out", &mut out)?;
        let batch = &mut self.inner;
        py.detach(|| batch.expert_actions(m, out)).map_err(to_py)
    }

    /// Environment `i`'s recent ASV track (one point per control step, up to 600), shape (n, 2).
    /// Right after an episode ends (next-step autoreset) it is that episode's track.
    fn trail<'py>(&self, py: Python<'py>, i: usize) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.check_index(i)?;
        let pts: Vec<Vec2> = self.inner.task(i).trail().iter().copied().collect();
        Ok(points_to_array(py, &pts))
    }

    /// The river of environment `i`'s current episode.
    fn river(&self, i: usize) -> PyResult<PyRiver> {
        self.check_index(i)?;
        Ok(PyRiver {
            inner: self.inner.task(i).world().river().clone(),
        })
    }

    /// Environment `i`'s river and static obstacles: `(left_bank, right_bank, obstacles)`.
    #[allow(clippy::type_complexity)]
    fn scene<'py>(
        &self,
        py: Python<'py>,
        i: usize,
    ) -> PyResult<(
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray2<f64>>,
    )> {
        self.check_index(i)?;
        let w = self.inner.task(i).world();
        Ok((
            points_to_array(py, w.river().left_bank()),
            points_to_array(py, w.river().right_bank()),
            obstacle_rows(py, w),
        ))
    }

    /// An RGB frame of environment `i`.
    fn render<'py>(
        &self,
        py: Python<'py>,
        i: usize,
        width: &Bound<'py, PyAny>,
        height: &Bound<'py, PyAny>,
        view: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray3<u8>>> {
        self.check_index(i)?;
        frame_array(py, self.inner.task(i), width, height, view)
    }
}

impl PyBatch {
    fn check_index(&self, i: usize) -> PyResult<()> {
        if i >= self.inner.len() {
            return Err(PyValueError::new_err(format!(
                "invalid environment index {i}: the batch has {}",
                self.inner.len()
            )));
        }
        Ok(())
    }
}

fn frame_array<'py>(
    py: Python<'py>,
    task: &Task,
    width: &Bound<'py, PyAny>,
    height: &Bound<'py, PyAny>,
    view: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray3<u8>>> {
    let (width, height, view) = render_args(width, height, view)?;
    let frame = asv_sim::render::render(task, width, height, view).map_err(to_py)?;
    numpy::ndarray::Array3::from_shape_vec((height as usize, width as usize, 3), frame)
        .map_err(|e| PyValueError::new_err(e.to_string()))
        .map(|a| a.into_pyarray(py))
}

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

fn render_args(
    width: &Bound<'_, PyAny>,
    height: &Bound<'_, PyAny>,
    view: &Bound<'_, PyAny>,
) -> PyResult<(u32, u32, f64)> {
    let int = |name: &str, v: &Bound<'_, PyAny>| -> PyResult<i64> {
        if v.is_instance_of::<PyBool>() || !v.is_instance_of::<PyInt>() {
            return Err(PyTypeError::new_err(format!(
                "invalid `{name}` = {}: expected an integer number of pixels",
                v.repr()?
            )));
        }
        v.extract::<i64>()
            .map_err(|_| PyValueError::new_err(format!("invalid `{name}` = {v}: out of range")))
    };
    let (w, h) = (int("render width", width)?, int("render height", height)?);
    if view.is_instance_of::<PyBool>() {
        return Err(PyTypeError::new_err(
            "invalid `render view` = True/False: expected metres",
        ));
    }
    let v: f64 = view.extract().map_err(|_| {
        PyTypeError::new_err(format!(
            "invalid `render view` = {}: expected metres",
            view.repr().map(|r| r.to_string()).unwrap_or_default()
        ))
    })?;
    let (w, h) = asv_sim::render::check(w, h, v).map_err(to_py)?;
    Ok((w, h, v))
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
    m.add_function(wrap_pyfunction!(builtin_scenarios, m)?)?;
    m.add_function(wrap_pyfunction!(builtin_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(parse_scenario_toml, m)?)?;
    m.add_function(wrap_pyfunction!(planner_methods, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(normalize_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(task_defaults, m)?)?;
    m.add_function(wrap_pyfunction!(random_defaults, m)?)?;
    m.add_function(wrap_pyfunction!(check_render, m)?)?;
    m.add("OBS_BOUND", asv_sim::task::OBS_BOUND)?;
    m.add("REWARD_TERMS", REWARD_TERMS.to_vec())?;
    m.add("END_REASONS", asv_sim::world::EndReason::NAMES.to_vec())?;
    m.add("MAX_ENVS", asv_sim::batch::MAX_ENVS)?;
    m.add("VERDICTS_VERSION", asv_sim::colreg::VERDICTS_VERSION)?;
    Ok(())
}
