//! `MultiTask`: the episodes of `asv_gym.multi.MultiRiverEnv`, several agents on one river.

use crate::convert::*;
use crate::task::task_args;
use asv_sim::task::{AgentStep, MultiTask};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3, PyReadonlyArray1};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Several agents on one river in Rust: the ASV and every target ship whose conduct is
/// `"agent"`, each with the single-agent task's observation, action and reward from its side.
#[pyclass(name = "MultiTask", module = "asv_gym._core")]
pub(crate) struct PyMultiTask {
    inner: MultiTask,
    out: Vec<AgentStep>,
}

#[pymethods]
impl PyMultiTask {
    /// `config`, `scenario`, `random` and `seed` as for `Task`.
    #[new]
    #[pyo3(signature = (config, scenario, random = None, seed = 0))]
    fn new(
        config: &Bound<'_, PyAny>,
        scenario: &Bound<'_, PyAny>,
        random: Option<&Bound<'_, PyAny>>,
        seed: u64,
    ) -> PyResult<Self> {
        let (config, episodes) = task_args(config, scenario, random)?;
        Ok(PyMultiTask {
            inner: MultiTask::new(config, episodes, seed).map_err(to_py)?,
            out: Vec::new(),
        })
    }

    #[getter]
    fn observation_size(&self) -> usize {
        self.inner.observation_size()
    }

    /// Names of the observation slots.
    fn observation_names(&self) -> Vec<String> {
        self.inner.observation_names()
    }

    /// The most agents an episode can hold.
    #[getter]
    fn max_agents(&self) -> usize {
        self.inner.max_agents()
    }

    /// This episode's agents, as their vessels: 0 the ASV, `i + 1` target ship `i`.
    #[getter]
    fn agents(&self) -> Vec<usize> {
        self.inner.agents().to_vec()
    }

    /// The planner the scenario pilots each agent with (`None`: a policy steers it).
    #[getter]
    fn pilots(&self) -> PyResult<Vec<Option<&'static str>>> {
        (0..self.inner.agents().len())
            .map(|a| Ok(self.inner.pilot(a).map_err(to_py)?.map(|m| m.name())))
            .collect()
    }

    /// Whether agent `a`'s part has ended, for each agent.
    #[getter]
    fn agents_done(&self) -> Vec<bool> {
        (0..self.inner.agents().len())
            .map(|a| self.inner.agent_done(a))
            .collect()
    }

    /// Starts a new episode (reseeding first when `seed` is given).
    #[pyo3(signature = (seed = None))]
    fn reset(&mut self, py: Python<'_>, seed: Option<u64>) -> PyResult<()> {
        let task = &mut self.inner;
        py.detach(|| task.reset(seed)).map_err(to_py)
    }

    /// Every agent's observation, one row each, in the order of `agents`.
    fn observe<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let (n, size) = (self.inner.agents().len(), self.inner.observation_size());
        let mut obs = vec![0.0f32; n * size];
        for (a, row) in obs.chunks_exact_mut(size).enumerate() {
            self.inner.observe(a, row).map_err(to_py)?;
        }
        Array2::from_shape_vec((n, size), obs)
            .map_err(|e| PyValueError::new_err(e.to_string()))
            .map(|a| a.into_pyarray(py))
    }

    /// One control period, agent `a` under `actions[a]` in [-1, 1] (an agent whose part has
    /// ended ignores its own): `(rewards, terminated, truncated, terms)`, one entry per agent,
    /// `terms` a list of dicts.
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, Vec<bool>, Vec<bool>, Vec<Bound<'py, PyDict>>)> {
        let actions = actions.as_slice()?.to_vec();
        let (task, out) = (&mut self.inner, &mut self.out);
        py.detach(|| task.step(&actions, out)).map_err(to_py)?;
        let mut terms = Vec::with_capacity(self.out.len());
        for r in &self.out {
            let d = PyDict::new(py);
            for (name, v) in r.terms.named() {
                d.set_item(name, v)?;
            }
            terms.push(d);
        }
        let rewards: Vec<f64> = self.out.iter().map(|r| r.reward).collect();
        Ok((
            rewards.into_pyarray(py),
            self.out.iter().map(|r| r.terminated).collect(),
            self.out.iter().map(|r| r.truncated).collect(),
            terms,
        ))
    }

    /// The action planner `method` would take now for agent `a`, in [-1, 1].
    fn expert_action(&mut self, a: usize, method: &str) -> PyResult<f64> {
        self.inner.expert_action(a, self::method(method)?).map_err(to_py)
    }

    /// Agent `a`'s metrics so far (complete once its part has ended).
    fn metrics<'py>(&self, py: Python<'py>, a: usize) -> PyResult<Bound<'py, PyAny>> {
        to_py_data(py, &self.inner.metrics(a).map_err(to_py)?)
    }

    /// Every vessel's state `[x, y, psi, u, v, r]`, the ASV first, then the target ships.
    #[getter]
    fn vessel_states<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let w = self.inner.world();
        let n = 1 + w.targets().len();
        let rows: Vec<f64> = (0..n)
            .flat_map(|k| {
                let s = w.vessel(k).state;
                [s.x, s.y, s.psi, s.u, s.v, s.r]
            })
            .collect();
        Array2::from_shape_vec((n, 6), rows)
            .expect("shape matches the data")
            .into_pyarray(py)
    }

    /// Time step of one `step`, s.
    #[getter]
    fn control_dt(&self) -> f64 {
        self.inner.world().sim().control_dt
    }

    /// An RGB frame from agent `a`'s side, shape (height, width, 3), uint8.
    fn render<'py>(
        &self,
        py: Python<'py>,
        a: usize,
        width: &Bound<'py, PyAny>,
        height: &Bound<'py, PyAny>,
        view: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let (width, height, view) = render_args(width, height, view)?;
        let frame = asv_sim::render::render_agent(&self.inner, a, width, height, view).map_err(to_py)?;
        rgb_array(py, frame, width, height)
    }
}
