//! The native vector env (`crate::task::batch`) behind `zagi.vector`: numpy buffers
//! allocated once by the Python class and written in place.

use numpy::{PyReadonlyArray1, PyReadonlyArray2, PyReadwriteArray1, PyReadwriteArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use super::guard;
use super::task::{end_record, variation_dict, EndRecord, PyLandingTaskConfig};
use crate::error::Error;
use crate::task::batch::{AutoReset, Batch, StepBuffers};

/// N landings stepped in one call (``zagi.vector.ZagiLandingVectorEnv`` wraps it).
#[pyclass(name = "LandingBatch", module = "zagi._core")]
pub struct PyLandingBatch {
    inner: Batch,
}

impl PyLandingBatch {
    /// Env `index` of the batch, or an error naming `index`.
    fn task(&self, index: usize) -> PyResult<&crate::task::episode::LandingTask> {
        Ok(self
            .inner
            .tasks()
            .get(index)
            .ok_or_else(|| Error::invalid("index", "out of range"))?)
    }
}

#[pymethods]
impl PyLandingBatch {
    #[new]
    #[pyo3(signature = (config, num_envs, max_episode_steps=None, autoreset="next_step", threads=0))]
    fn new(
        py: Python<'_>,
        config: &PyLandingTaskConfig,
        num_envs: usize,
        max_episode_steps: Option<u64>,
        autoreset: &str,
        threads: usize,
    ) -> PyResult<Self> {
        guard(|| {
            let (config, mode) = (config.inner.clone(), autoreset.parse::<AutoReset>()?);
            Ok(PyLandingBatch {
                inner: py.detach(|| Batch::new(config, num_envs, max_episode_steps, mode, threads))?,
            })
        })
    }

    #[pyo3(signature = (seeds, observations, wind, mask=None))]
    fn reset(
        &mut self,
        py: Python<'_>,
        seeds: PyReadonlyArray1<'_, u64>,
        mut observations: PyReadwriteArray2<'_, f32>,
        mut wind: PyReadwriteArray2<'_, f64>,
        mask: Option<PyReadonlyArray1<'_, bool>>,
    ) -> PyResult<()> {
        guard(|| {
            let (seeds, obs, wind) = (seeds.as_slice()?, observations.as_slice_mut()?, wind.as_slice_mut()?);
            let mask = mask.as_ref().map(|m| m.as_slice()).transpose()?;
            Ok(py.detach(|| self.inner.reset(seeds, mask, obs, wind))?)
        })
    }

    /// One step of every env; returns how many envs ended (terminated or truncated) or
    /// were reset in it, so the caller skips its bookkeeping on the many steps with none.
    #[allow(clippy::too_many_arguments)]
    fn step(
        &mut self,
        py: Python<'_>,
        actions: PyReadonlyArray2<'_, f64>,
        seeds: PyReadonlyArray1<'_, u64>,
        mut observations: PyReadwriteArray2<'_, f32>,
        mut rewards: PyReadwriteArray1<'_, f64>,
        mut terminated: PyReadwriteArray1<'_, bool>,
        mut truncated: PyReadwriteArray1<'_, bool>,
        mut reset: PyReadwriteArray1<'_, bool>,
        mut final_observations: PyReadwriteArray2<'_, f32>,
        mut codes: PyReadwriteArray2<'_, u8>,
        mut info: PyReadwriteArray2<'_, f64>,
        mut reset_wind: PyReadwriteArray2<'_, f64>,
    ) -> PyResult<usize> {
        guard(|| {
            let (terminated, truncated, reset) = (
                terminated.as_slice_mut()?,
                truncated.as_slice_mut()?,
                reset.as_slice_mut()?,
            );
            let buffers = StepBuffers {
                actions: actions.as_slice()?,
                seeds: seeds.as_slice()?,
                observations: observations.as_slice_mut()?,
                rewards: rewards.as_slice_mut()?,
                terminated: &mut *terminated,
                truncated: &mut *truncated,
                reset: &mut *reset,
                final_observations: final_observations.as_slice_mut()?,
                codes: codes.as_slice_mut()?,
                info: info.as_slice_mut()?,
                reset_wind: reset_wind.as_slice_mut()?,
            };
            let inner = &mut self.inner;
            py.detach(|| inner.step(buffers))?;
            Ok((0..terminated.len())
                .filter(|&i| terminated[i] || truncated[i] || reset[i])
                .count())
        })
    }

    fn end_record(&self, index: usize) -> PyResult<Option<EndRecord>> {
        guard(|| Ok(end_record(self.task(index)?)))
    }

    fn plant_variation<'py>(&self, py: Python<'py>, index: usize) -> PyResult<Option<Bound<'py, PyDict>>> {
        guard(|| variation_dict(py, self.task(index)?.plant_variation()))
    }

    #[getter]
    fn num_envs(&self) -> usize {
        self.inner.len()
    }

    #[getter]
    fn threads(&self) -> usize {
        self.inner.threads_used()
    }
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyLandingBatch>()
}
