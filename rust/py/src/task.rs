//! `Task`: one environment of `asv_gym.RiverEnv`.

use crate::convert::*;
use crate::river::PyRiver;
use asv_sim::scenario::{RandomParams, Scenario};
use asv_sim::task::{Episodes, StepResult, Task, TaskConfig};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The reinforcement-learning task of `asv_gym.RiverEnv`: one environment in Rust.
#[pyclass(name = "Task", module = "asv_gym._core")]
pub(crate) struct PyTask {
    pub(crate) inner: Task,
}

/// Settings and episodes from the Python arguments shared by `Task` and `Batch`.
pub(crate) fn task_args(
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
