//! `asv_gym._core`: pyo3 bindings of the `asv-sim` core. Type conversion and error mapping only;
//! all simulation lives in `asv-sim`.
//!
//! Errors: every [`asv_sim::Error`] becomes a `ValueError` carrying its message (which names the
//! field and the value), except unreadable files, which raise `OSError`. Nothing here unwraps
//! user input, so no Rust panic reaches Python.

use asv_sim::batch::{Autoreset, Batch, StepBuffers};
use asv_sim::colreg::EncounterRecord;
use asv_sim::env::{EpisodeMetrics, Episodes, StepResult, Task, TaskConfig};
use asv_sim::geom::Vec2;
use asv_sim::planner::{Decision, Method};
use asv_sim::river::{Current, GeneratorParams, River};
use asv_sim::scenario::{RandomParams, Scenario};
use asv_sim::world::{EndReason, EventKind, Thing, World};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3, PyReadonlyArray2, PyReadonlyArrayDyn, PyReadwriteArrayDyn};
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::sync::Arc;

fn to_py(e: asv_sim::Error) -> PyErr {
    match e {
        asv_sim::Error::Io { .. } => PyOSError::new_err(e.to_string()),
        _ => PyValueError::new_err(e.to_string()),
    }
}

/// Deserialises `obj` into `T`, with errors naming the path of the offending field.
fn depythonize<T: serde::de::DeserializeOwned>(what: &str, obj: &Bound<'_, PyAny>) -> PyResult<T> {
    let mut de = pythonize::Depythonizer::from_object(obj);
    serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        if path == "." {
            PyValueError::new_err(format!("invalid {what}: {inner}"))
        } else {
            PyValueError::new_err(format!("invalid {what} field `{path}`: {inner}"))
        }
    })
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

    /// Bank lines from a GeoJSON file.
    #[staticmethod]
    fn from_geojson(path: &str) -> PyResult<Self> {
        Self::wrap(River::from_geojson_file(path))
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

fn decision_dict<'py>(py: Python<'py>, d: &Decision) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    out.set_item("heading_command", d.heading_command)?;
    out.set_item("turn", d.turn)?;
    out.set_item("balance_turn", d.balance_turn)?;
    out.set_item("offset", d.offset)?;
    out.set_item("unavoidable", d.unavoidable)?;
    Ok(out)
}

fn thing_dict<'py>(py: Python<'py>, thing: Thing) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let (kind, index) = match thing {
        Thing::Obstacle(i) => ("static", i),
        Thing::Target(i) => ("target", i),
    };
    d.set_item("kind", kind)?;
    d.set_item("index", index)?;
    Ok(d)
}

fn encounter_dict<'py>(py: Python<'py>, thing: Thing, r: &EncounterRecord) -> PyResult<Bound<'py, PyDict>> {
    let d = thing_dict(py, thing)?;
    d.set_item("obstacle", thing.label())?;
    d.set_item("encounter", r.encounter_type().name())?;
    d.set_item("entered_influence", r.entered_at.is_some())?;
    d.set_item("entered_at_s", r.entered_at)?;
    d.set_item("evaded_to", r.evaded_to.name())?;
    d.set_item("min_distance_m", r.min_distance)?;
    d.set_item("cpa_time_s", r.cpa_time)?;
    Ok(d)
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
        pythonize::pythonize(py, &self.scenario).map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// Advances one control period steering for `heading_command` (rad). Returns the end reason
    /// when the episode ended, else `None`.
    fn step(&mut self, py: Python<'_>, heading_command: f64) -> PyResult<Option<&'static str>> {
        let world = &mut self.inner;
        let end = py.detach(|| world.step(heading_command)).map_err(to_py)?;
        Ok(end.map(EndReason::name))
    }

    /// What `method` (`"balance"`, `"khatib-apf"`, `"gecui-apf"`, `"colreg-apf"`) commands now.
    fn expert<'py>(&self, py: Python<'py>, method: &str) -> PyResult<Bound<'py, PyDict>> {
        let d = self.inner.expert(self::method(method)?);
        decision_dict(py, &d)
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

    /// What the ASV hit (for `collision`), as a dict, or `None`.
    #[getter]
    fn collided_with<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        match self.inner.end() {
            Some(EndReason::Collision(t)) => Ok(Some(thing_dict(py, t)?)),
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

    /// Per-obstacle encounter records (static obstacles first, then targets).
    fn encounters<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let items: Vec<_> = self
            .inner
            .encounters()
            .iter()
            .map(|(t, r)| encounter_dict(py, *t, r))
            .collect::<PyResult<_>>()?;
        PyList::new(py, items)
    }

    /// Logged events: dicts with `time_s`, `kind` and the things involved.
    fn events<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let list = PyList::empty(py);
        for e in self.inner.events() {
            let d = PyDict::new(py);
            d.set_item("time_s", e.time)?;
            match e.kind {
                EventKind::AsvGrounding => d.set_item("kind", "asv-grounding")?,
                EventKind::AsvCollision(t) => {
                    d.set_item("kind", "asv-collision")?;
                    d.set_item("with", t.label())?;
                }
                EventKind::TargetCollision { target, obstacle } => {
                    d.set_item("kind", "target-collision")?;
                    d.set_item("target", target)?;
                    d.set_item("obstacle", obstacle)?;
                }
                EventKind::TargetGrounding(i) => {
                    d.set_item("kind", "target-grounding")?;
                    d.set_item("target", i)?;
                }
                EventKind::TargetLeftReach(i) => {
                    d.set_item("kind", "target-left-reach")?;
                    d.set_item("target", i)?;
                }
            }
            list.append(d)?;
        }
        Ok(list)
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

fn metrics_dict<'py>(py: Python<'py>, m: &EpisodeMetrics) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("end_reason", m.end_reason.map(EndReason::name))?;
    d.set_item("collision", m.collision)?;
    d.set_item("grounding", m.grounding)?;
    d.set_item("steps", m.steps)?;
    d.set_item("time_s", m.time)?;
    d.set_item("return", m.episode_return)?;
    d.set_item("progress", m.progress)?;
    d.set_item("rms_offset_m", m.rms_offset)?;
    d.set_item("near_miss_steps", m.near_miss_steps)?;
    let list = PyList::empty(py);
    for e in &m.encounters {
        let ed = thing_dict(py, e.thing)?;
        ed.set_item("obstacle", e.thing.label())?;
        ed.set_item("encounter", e.encounter.name())?;
        ed.set_item("entered_influence", e.entered)?;
        ed.set_item("evaded_to", e.evaded_to.name())?;
        ed.set_item("min_distance_m", e.min_distance)?;
        ed.set_item("cpa_time_s", e.cpa_time)?;
        list.append(ed)?;
    }
    d.set_item("encounters", list)?;
    Ok(d)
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
    fn expert_action(&self, method: &str) -> PyResult<f64> {
        Ok(self.inner.expert_action(self::method(method)?))
    }

    /// Metrics of the episode so far (complete once it has ended).
    fn metrics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        metrics_dict(py, &self.inner.metrics())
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
    #[pyo3(signature = (width = 640, height = 480, view = 200.0))]
    fn render<'py>(&self, py: Python<'py>, width: u32, height: u32, view: f64) -> PyResult<Bound<'py, PyArray3<u8>>> {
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
    fn final_metrics<'py>(&self, py: Python<'py>, i: usize) -> PyResult<Option<Bound<'py, PyDict>>> {
        self.check_index(i)?;
        self.inner.final_metrics(i).map(|m| metrics_dict(py, m)).transpose()
    }

    /// Metrics of environment `i`'s running episode.
    fn metrics<'py>(&self, py: Python<'py>, i: usize) -> PyResult<Bound<'py, PyDict>> {
        self.check_index(i)?;
        metrics_dict(py, &self.inner.task(i).metrics())
    }

    /// The action `method` would take now in every environment, written into `out` (float64, (n,)).
    fn expert_actions(&self, py: Python<'_>, method: &str, mut out: PyReadwriteArrayDyn<'_, f64>) -> PyResult<()> {
        let m = self::method(method)?;
        let out = slice_mut("out", &mut out)?;
        let batch = &self.inner;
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
    #[pyo3(signature = (i, width = 640, height = 480, view = 200.0))]
    fn render<'py>(
        &self,
        py: Python<'py>,
        i: usize,
        width: u32,
        height: u32,
        view: f64,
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
    width: u32,
    height: u32,
    view: f64,
) -> PyResult<Bound<'py, PyArray3<u8>>> {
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
    let s = Scenario::builtin(name).map_err(to_py)?;
    pythonize::pythonize(py, &s).map_err(|e| PyValueError::new_err(e.to_string()))
}

/// Parses a scenario TOML text into a dict (validating keys and types).
#[pyfunction]
fn parse_scenario_toml<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    let s = Scenario::from_toml_str(text).map_err(to_py)?;
    pythonize::pythonize(py, &s).map_err(|e| PyValueError::new_err(e.to_string()))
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
    m.add("OBS_BOUND", asv_sim::env::OBS_BOUND)?;
    Ok(())
}
