//! `MultiBatch`: N multi-agent worlds stepped in parallel into caller-owned numpy buffers.

use crate::batch::slice_mut;
use crate::convert::*;
use crate::task::task_args;
use asv_sim::multi_batch::{MultiBatch, MultiBuffers};
use numpy::{PyReadonlyArrayDyn, PyReadwriteArrayDyn};
use pyo3::exceptions::{PyIndexError, PyValueError};
use pyo3::prelude::*;

/// N multi-agent worlds in Rust, `agent_slots` slots each, stepped in parallel.
#[pyclass(name = "MultiBatch", module = "asv_gym._core")]
pub(crate) struct PyMultiBatch {
    inner: MultiBatch,
}

#[pymethods]
impl PyMultiBatch {
    /// World `w` is seeded with `seed + w`.
    #[new]
    #[pyo3(signature = (config, scenario, num_worlds, random = None, seed = 0))]
    fn new(
        config: &Bound<'_, PyAny>,
        scenario: &Bound<'_, PyAny>,
        num_worlds: usize,
        random: Option<&Bound<'_, PyAny>>,
        seed: u64,
    ) -> PyResult<Self> {
        let (config, episodes) = task_args(config, scenario, random)?;
        Ok(PyMultiBatch {
            inner: MultiBatch::new(config, episodes, num_worlds, seed).map_err(to_py)?,
        })
    }

    #[getter]
    fn num_worlds(&self) -> usize {
        self.inner.len()
    }

    /// Agent slots per world.
    #[getter]
    fn agent_slots(&self) -> usize {
        self.inner.agent_slots()
    }

    #[getter]
    fn observation_size(&self) -> usize {
        self.inner.observation_size()
    }

    /// World `w`'s agents, as their vessels (0 the ASV, `i + 1` target ship `i`): slot
    /// `w·k + j` holds vessel `agents(w)[j]`.
    fn agents(&self, w: usize) -> PyResult<Vec<usize>> {
        if w >= self.inner.len() {
            return Err(PyIndexError::new_err(format!(
                "invalid world {w}: the batch has {}",
                self.inner.len()
            )));
        }
        Ok(self.inner.task(w).agents().to_vec())
    }

    /// Names of the observation slots.
    fn observation_names(&self) -> Vec<String> {
        self.inner.task(0).observation_names()
    }

    /// Resets every world (reseeding those with a seed); writes every slot's observation into
    /// `obs` (float32, (n·k, observation_size)) and whether it holds an agent into `alive`.
    fn reset(
        &mut self,
        py: Python<'_>,
        seeds: Vec<Option<u64>>,
        mut obs: PyReadwriteArrayDyn<'_, f32>,
        mut alive: PyReadwriteArrayDyn<'_, bool>,
    ) -> PyResult<()> {
        let (obs, alive) = (slice_mut("obs", &mut obs)?, slice_mut("alive", &mut alive)?);
        let batch = &mut self.inner;
        py.detach(|| batch.reset(&seeds, obs, alive)).map_err(to_py)
    }

    /// Steps every world with `actions` (float64, (n·k,)), writing into the buffers.
    #[allow(clippy::too_many_arguments)]
    fn step(
        &mut self,
        py: Python<'_>,
        actions: PyReadonlyArrayDyn<'_, f64>,
        mut obs: PyReadwriteArrayDyn<'_, f32>,
        mut rewards: PyReadwriteArrayDyn<'_, f64>,
        mut terminated: PyReadwriteArrayDyn<'_, bool>,
        mut truncated: PyReadwriteArrayDyn<'_, bool>,
        mut alive: PyReadwriteArrayDyn<'_, bool>,
        mut final_obs: PyReadwriteArrayDyn<'_, f32>,
        mut terms: PyReadwriteArrayDyn<'_, f64>,
    ) -> PyResult<()> {
        let actions = actions
            .as_slice()
            .map_err(|_| PyValueError::new_err("`actions` must be contiguous"))?;
        let out = MultiBuffers {
            obs: slice_mut("obs", &mut obs)?,
            rewards: slice_mut("rewards", &mut rewards)?,
            terminated: slice_mut("terminated", &mut terminated)?,
            truncated: slice_mut("truncated", &mut truncated)?,
            alive: slice_mut("alive", &mut alive)?,
            final_obs: slice_mut("final_obs", &mut final_obs)?,
            terms: slice_mut("terms", &mut terms)?,
        };
        let batch = &mut self.inner;
        py.detach(|| batch.step(actions, out)).map_err(to_py)
    }

    /// Metrics of the part that ended on the last step in slot `i` (world `i // k`, agent
    /// `i % k`), or `None`.
    fn final_metrics<'py>(&self, py: Python<'py>, i: usize) -> PyResult<Option<Bound<'py, PyAny>>> {
        let k = self.inner.agent_slots();
        if i >= self.inner.len() * k {
            return Err(PyIndexError::new_err(format!(
                "invalid slot {i}: the batch has {}",
                self.inner.len() * k
            )));
        }
        self.inner
            .final_metrics(i / k, i % k)
            .map(|m| to_py_data(py, m))
            .transpose()
    }

    /// The action `method` would take now for every slot's agent, written into `out`
    /// (float64, (n·k,); 0 where no agent runs).
    fn expert_actions(&mut self, py: Python<'_>, method: &str, mut out: PyReadwriteArrayDyn<'_, f64>) -> PyResult<()> {
        let m = self::method(method)?;
        let out = slice_mut("out", &mut out)?;
        let batch = &mut self.inner;
        py.detach(|| batch.expert_actions(m, out)).map_err(to_py)
    }
}
