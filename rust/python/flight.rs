//! Wind, Dryden gusts and the simulator (`crate::dynamics`).

use std::collections::BTreeMap;

use nalgebra::Vector3;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use super::airframe::PyAirframe;
use super::{guard, to_dict};
use crate::dynamics::params::Airframe;
use crate::dynamics::simulator::{AnySimulator, ModelKind};
use crate::dynamics::wind::{self, GustModel, Turbulence, Wind};
use crate::names::named_fields;

/// Steady wind (NED, m/s) plus Dryden turbulence.
#[pyclass(name = "Wind", module = "zagi._core", frozen)]
#[derive(Clone)]
pub struct PyWind {
    inner: Wind,
}

#[pymethods]
impl PyWind {
    #[new]
    #[pyo3(signature = (steady_ned=(0.0, 0.0, 0.0), turbulence="none", model="mil-f-8785c"))]
    fn new(steady_ned: (f64, f64, f64), turbulence: &str, model: &str) -> PyResult<Self> {
        guard(|| {
            let steady = Vector3::new(steady_ned.0, steady_ned.1, steady_ned.2);
            Ok(PyWind {
                inner: Wind::new(steady, turbulence.parse()?, model.parse()?)?,
            })
        })
    }

    #[getter]
    fn steady_ned(&self) -> (f64, f64, f64) {
        let s = self.inner.steady_ned;
        (s.x, s.y, s.z)
    }

    #[getter]
    fn turbulence(&self) -> &'static str {
        self.inner.turbulence.name()
    }

    #[getter]
    fn model(&self) -> &'static str {
        self.inner.model.name()
    }

    /// Pickle and copy support: the constructor's arguments.
    #[allow(clippy::type_complexity)]
    fn __getnewargs_ex__<'py>(
        &self,
        py: Python<'py>,
    ) -> ((Bound<'py, PyAny>, &'static str, &'static str), Bound<'py, PyDict>) {
        let s = self.inner.steady_ned;
        let steady = (s.x, s.y, s.z)
            .into_pyobject(py)
            .expect("a tuple of floats converts")
            .into_any();
        (
            (steady, self.inner.turbulence.name(), self.inner.model.name()),
            PyDict::new(py),
        )
    }

    fn __eq__(&self, other: &Self) -> bool {
        self.inner == other.inner
    }

    fn __repr__(&self) -> String {
        let s = self.inner.steady_ned;
        format!(
            "Wind(steady_ned=({}, {}, {}), turbulence={:?}, model={:?})",
            s.x,
            s.y,
            s.z,
            self.inner.turbulence.name(),
            self.inner.model.name()
        )
    }
}

/// One of the four flight models stepped with RK4 at a fixed rate.
#[pyclass(name = "Simulator", module = "zagi._core")]
pub struct PySimulator {
    inner: AnySimulator,
}

#[pymethods]
impl PySimulator {
    #[new]
    #[pyo3(signature = (model="six_dof", airframe=None, wind=None, dt=0.01, seed=None))]
    fn new(
        model: &str,
        airframe: Option<PyAirframe>,
        wind: Option<PyWind>,
        dt: f64,
        seed: Option<u64>,
    ) -> PyResult<Self> {
        guard(|| {
            let kind: ModelKind = model.parse()?;
            let airframe = airframe.map_or_else(Airframe::zagi, |a| a.inner);
            let wind = wind.map_or_else(Wind::calm, |w| w.inner);
            let seed = seed.unwrap_or_else(rand::random);
            Ok(PySimulator {
                inner: AnySimulator::new(kind, airframe, wind, dt, seed)?,
            })
        })
    }

    #[pyo3(signature = (state, seed=None))]
    fn reset(&mut self, state: BTreeMap<String, f64>, seed: Option<u64>) -> PyResult<()> {
        guard(|| Ok(self.inner.reset(&state, seed)?))
    }

    fn step(&mut self, controls: BTreeMap<String, f64>) -> PyResult<()> {
        guard(|| Ok(self.inner.step(&controls)?))
    }

    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        to_dict(py, &self.inner.state())
    }

    #[getter]
    fn outputs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        to_dict(py, &self.inner.outputs())
    }

    #[getter]
    fn time(&self) -> f64 {
        self.inner.time()
    }

    #[getter]
    fn state_names(&self) -> Vec<&'static str> {
        self.inner.state_names().to_vec()
    }

    #[getter]
    fn control_names(&self) -> Vec<&'static str> {
        self.inner.control_names().to_vec()
    }
}

/// Dryden gust series (u, v, w) in body axes, m/s, shape (n, 3).
// The keyword arguments are the documented Python API; a struct would only hide them.
#[allow(clippy::too_many_arguments)]
#[pyfunction]
#[pyo3(signature = (turbulence, va, altitude, duration, dt=0.01, seed=0, model="mil-f-8785c"))]
fn dryden_gusts<'py>(
    py: Python<'py>,
    turbulence: &str,
    va: f64,
    altitude: f64,
    duration: f64,
    dt: f64,
    seed: u64,
    model: &str,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    guard(|| {
        let (level, model): (Turbulence, GustModel) = (turbulence.parse()?, model.parse()?);
        let series = py.detach(|| wind::gust_series(level, model, va, altitude, duration, dt, seed))?;
        let n = series.len();
        let flat: Vec<f64> = series.into_iter().flatten().collect();
        let array = Array2::from_shape_vec((n, 3), flat).expect("n rows of 3 values");
        Ok(array.into_pyarray(py))
    })
}

/// The σ (m/s) and scale lengths (m) of the Dryden model at an altitude.
#[pyfunction]
#[pyo3(signature = (turbulence, altitude, model="mil-f-8785c"))]
fn dryden_parameters<'py>(
    py: Python<'py>,
    turbulence: &str,
    altitude: f64,
    model: &str,
) -> PyResult<Bound<'py, PyDict>> {
    guard(|| {
        let p = wind::gust_params(
            turbulence.parse()?,
            model.parse()?,
            crate::error::require_finite("altitude", altitude)?,
        );
        to_dict(py, &named_fields!(p; sigma_u, sigma_v, sigma_w, l_u, l_v, l_w))
    })
}

/// Seconds that ``steps`` steps of the reference physics take on this thread: the 6-DoF
/// simulator with Dryden turbulence that ``cargo bench`` calls ``six_dof_step_with_dryden``
/// (``rust/dynamics/reference_step.rs``). For benchmarks that give a cost as a multiple of
/// it, measured in the same run.
#[pyfunction]
fn reference_step_seconds(py: Python<'_>, steps: u64) -> f64 {
    py.detach(|| crate::dynamics::reference_step::ReferenceStep::new().seconds(steps))
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyWind>()?;
    m.add_function(wrap_pyfunction!(reference_step_seconds, m)?)?;
    m.add_class::<PySimulator>()?;
    m.add_function(wrap_pyfunction!(dryden_gusts, m)?)?;
    m.add_function(wrap_pyfunction!(dryden_parameters, m)?)?;
    Ok(())
}
