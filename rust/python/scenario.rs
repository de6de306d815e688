//! The thesis' simulations and the reference policies (`crate::scenario`,
//! `crate::task::policy`).

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2};
use pyo3::prelude::*;

use super::guard;
use super::task::PyLandingTaskConfig;
use crate::dynamics::params::Airframe;
use crate::error::Error;
use crate::scenario::{self, Sample, ScenarioConfig};
use crate::task::plant::Plant;

/// Runs one of the thesis' scenarios with the PID or LQR autopilot: the samples (one row
/// per step, columns `Sample.NAMES`), their names, the flight modes, and the summary
/// (metrics, landing, end) as JSON.
#[pyfunction]
#[pyo3(signature = (scenario, controller, turbulence="none", crosswind=0.0, seed=1, plant=None, sensors=None, airframe=None))]
#[allow(clippy::type_complexity, clippy::too_many_arguments)]
fn run_scenario<'py>(
    py: Python<'py>,
    scenario: &str,
    controller: &str,
    turbulence: &str,
    crosswind: f64,
    seed: u64,
    plant: Option<&str>,
    sensors: Option<&str>,
    airframe: Option<&str>,
) -> PyResult<(Bound<'py, PyArray2<f64>>, Vec<&'static str>, Vec<&'static str>, String)> {
    guard(|| {
        let mut config = ScenarioConfig::new(scenario.parse()?, controller.parse()?);
        if let Some(name) = airframe {
            config = config.with_airframe(Airframe::named(name)?)?;
        }
        config.turbulence = turbulence.parse()?;
        config.crosswind = crosswind;
        config.seed = seed;
        // The landing's plant; the thesis' other scenarios fly the thesis' plant only.
        if plant.is_some() || sensors.is_some() {
            if config.scenario != scenario::ScenarioKind::Landing {
                return Err(Error::invalid(
                    "plant",
                    "only the landing scenario flies another plant than the thesis'",
                )
                .into());
            }
            let kind = plant.map(str::parse::<Plant>).transpose()?.unwrap_or(Plant::Realistic);
            let mut items = kind.config();
            if let Some(s) = sensors {
                items.sensors = s.parse()?;
            }
            config.plant = Some(items);
            config.airframe.deflection_drag = kind.deflection_drag(config.airframe.deflection_drag);
        }
        let run = py.detach(|| scenario::run(&config))?;
        let values: Vec<f64> = run.samples.iter().flat_map(|s| s.values()).collect();
        let samples = Array2::from_shape_vec((run.samples.len(), Sample::NAMES.len()), values)
            .map_err(|e| Error::Numerical(e.to_string()))?;
        let modes = run.samples.iter().map(|s| s.mode.name()).collect();
        let summary = serde_json::to_string(&run.summary()).map_err(|e| Error::Numerical(e.to_string()))?;
        Ok((samples.into_pyarray(py), Sample::NAMES.to_vec(), modes, summary))
    })
}

/// The PID, LQR or TECS autopilot with landing guidance, acting on `ZagiLanding-v0`
/// observations.
#[pyclass(name = "ReferencePolicy", module = "zagi._core")]
pub struct PyReferencePolicy {
    inner: crate::task::policy::ReferencePolicy,
}

#[pymethods]
impl PyReferencePolicy {
    #[new]
    fn new(controller: &str, config: &PyLandingTaskConfig) -> PyResult<Self> {
        guard(|| {
            let inner = crate::task::policy::ReferencePolicy::new(controller.parse()?, &config.inner)?;
            Ok(PyReferencePolicy { inner })
        })
    }

    fn reset(&mut self) {
        self.inner.reset();
    }

    fn act<'py>(
        &mut self,
        py: Python<'py>,
        observation: numpy::PyReadonlyArray1<'py, f32>,
    ) -> PyResult<Bound<'py, numpy::PyArray1<f32>>> {
        guard(|| {
            let obs = observation
                .as_slice()
                .map_err(|_| Error::invalid("observation", "must be contiguous"))?;
            let action = self.inner.act(obs)?;
            Ok(action.map(|a| a as f32).to_vec().into_pyarray(py))
        })
    }
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(run_scenario, m)?)?;
    m.add_class::<PyReferencePolicy>()?;
    m.add(
        "SCENARIOS",
        pyo3::types::PyTuple::new(m.py(), scenario::ScenarioKind::ALL.map(|s| s.name()))?,
    )?;
    m.add(
        "CONTROLLERS",
        pyo3::types::PyTuple::new(m.py(), crate::control::kind::ControllerKind::THESIS.map(|c| c.name()))?,
    )?;
    m.add(
        "AUTOPILOTS",
        pyo3::types::PyTuple::new(m.py(), crate::control::kind::ControllerKind::ALL.map(|c| c.name()))?,
    )?;
    Ok(())
}
