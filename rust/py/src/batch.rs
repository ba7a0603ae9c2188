//! `Batch`: N environments stepped in parallel into caller-owned numpy buffers.

use crate::convert::*;
use crate::river::PyRiver;
use crate::task::task_args;
use asv_sim::batch::{Autoreset, Batch, StepBuffers};
use asv_sim::geom::Vec2;
use numpy::{PyArray2, PyArray3, PyReadonlyArrayDyn, PyReadwriteArrayDyn};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// N environments in Rust, stepped in parallel into caller-owned numpy buffers.
#[pyclass(name = "Batch", module = "asv_gym._core")]
pub(crate) struct PyBatch {
    pub(crate) inner: Batch,
}

pub(crate) fn slice_mut<'a, T: numpy::Element>(
    field: &str,
    a: &'a mut PyReadwriteArrayDyn<'_, T>,
) -> PyResult<&'a mut [T]> {
    a.as_slice_mut()
        .map_err(|_| PyValueError::new_err(format!("`{field}` must be a C-contiguous array")))
}

#[pymethods]
impl PyBatch {
    /// `autoreset` names a mode as Gymnasium's `AutoresetMode` values do (`"NextStep"`,
    /// `"SameStep"`); environment `i` is seeded with `seed + i`.
    #[new]
    #[pyo3(signature = (config, scenario, num_envs, random = None, seed = 0, autoreset = "NextStep"))]
    fn new(
        config: &Bound<'_, PyAny>,
        scenario: &Bound<'_, PyAny>,
        num_envs: usize,
        random: Option<&Bound<'_, PyAny>>,
        seed: u64,
        autoreset: &str,
    ) -> PyResult<Self> {
        let (config, episodes) = task_args(config, scenario, random)?;
        let mode = Autoreset::from_name(autoreset).ok_or_else(|| {
            let known: Vec<&str> = Autoreset::ALL.iter().map(|m| m.name()).collect();
            PyValueError::new_err(format!(
                "invalid `autoreset` = {autoreset:?}: expected one of {}",
                known.join(", ")
            ))
        })?;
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
