//! `World`: one episode of a scenario.

use crate::convert::*;
use crate::river::PyRiver;
use asv_sim::scenario::Scenario;
use asv_sim::task::EncounterOutcome;
use asv_sim::world::{EndReason, World};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// One episode of a scenario.
#[pyclass(name = "World", module = "asv_gym._core")]
pub(crate) struct PyWorld {
    pub(crate) inner: World,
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
