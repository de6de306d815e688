//! The landing task's bindings (`crate::task`: one landing, its settings, the reference
//! policies' observation helpers and the layout constants) behind `zagi.env`: argument
//! conversion and the GIL only.

use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadwriteArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use super::airframe::PyAirframe;
use super::{guard, plain_value, py_value, to_dict};
use crate::dynamics::models::six_dof::SixDof;
use crate::dynamics::params::Airframe;
use crate::dynamics::wind::{GustModel, Turbulence};
use crate::error::Error;
use crate::guidance::touchdown::Criteria;
use crate::task::action::{self, ACTION_NAMES, ACTION_SIZE};
use crate::task::config::{TaskConfig, TaskOptions, MAX_EPISODE_STEPS};
use crate::task::episode::LandingTask;
use crate::task::keywords::{keyword_defaults, KEYWORDS, PLANT_ITEMS};
use crate::task::observation::{self, OBSERVATION_FIELDS};
use crate::task::outcome::{Outcome, Reason, END_FIGURES};
use crate::task::plant::{Plant, SensorSuite};
use crate::task::randomize::{PlantVariation, Randomization};
use crate::task::start::WIND_FIGURES;

/// The values of an action given as a contiguous float32 or float64 array of shape (3,);
/// any other form is a `TypeError`, which sends the caller to the general conversion.
fn action_values(action: &Bound<'_, PyAny>) -> PyResult<[f64; ACTION_SIZE]> {
    let parsed = if let Ok(a) = action.cast::<PyArray1<f32>>() {
        a.try_readonly().ok().and_then(|a| {
            let a = a.as_slice().ok()?;
            (a.len() == ACTION_SIZE).then(|| [f64::from(a[0]), f64::from(a[1]), f64::from(a[2])])
        })
    } else if let Ok(a) = action.cast::<PyArray1<f64>>() {
        a.try_readonly().ok().and_then(|a| a.as_slice().ok()?.try_into().ok())
    } else {
        None
    };
    parsed.ok_or_else(|| {
        pyo3::exceptions::PyTypeError::new_err("action: expected a contiguous float32 or float64 array of shape (3,)")
    })
}

/// An episode's draw for its reset `info`: every multiplier by field name,
/// `typical_sensors` and `added_delay`.
pub(crate) fn variation_dict<'py>(
    py: Python<'py>,
    variation: Option<&PlantVariation>,
) -> PyResult<Option<Bound<'py, PyDict>>> {
    let Some(v) = variation else {
        return Ok(None);
    };
    let dict = PyDict::new(py);
    for (name, k) in v.multipliers() {
        dict.set_item(name, k)?;
    }
    dict.set_item("typical_sensors", v.typical_sensors)?;
    dict.set_item("added_delay", v.added_delay)?;
    Ok(Some(dict))
}

/// The settings of the landing task (the keyword arguments of ``ZagiLandingEnv``, declared
/// once in `crate::task::keywords`).
#[pyclass(name = "LandingTaskConfig", module = "zagi._core", frozen)]
#[derive(Clone)]
pub struct PyLandingTaskConfig {
    pub(crate) inner: TaskConfig,
}

#[pymethods]
impl PyLandingTaskConfig {
    #[new]
    #[pyo3(signature = (**keywords))]
    fn new(keywords: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        guard(|| {
            let mut options = TaskOptions::default();
            for (key, value) in keywords.into_iter().flatten() {
                let name: String = key.extract()?;
                // None keeps the default, as the env's keywords document.
                if !value.is_none() {
                    options.set(&name, &keyword_value(&name, &value)?)?;
                }
            }
            Ok(PyLandingTaskConfig {
                inner: options.build()?,
            })
        })
    }

    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        keywords_dict(py, self.inner.keyword_values())
    }

    /// Pickle and copy support: the constructor's keyword arguments.
    fn __getnewargs_ex__<'py>(&self, py: Python<'py>) -> PyResult<((), Bound<'py, PyDict>)> {
        Ok(((), self.to_dict(py)?))
    }

    fn __eq__(&self, other: &Self) -> bool {
        self.inner == other.inner
    }

    fn __repr__(&self) -> String {
        format!("LandingTaskConfig({:?})", self.inner)
    }
}

/// A keyword's Python value as the plain value `TaskOptions::set` reads; a `zagi.Airframe`
/// as the table of its fields.
fn keyword_value(name: &str, value: &Bound<'_, PyAny>) -> PyResult<toml::Value> {
    if let Ok(airframe) = value.cast::<PyAirframe>() {
        return Ok(toml::Value::try_from(&airframe.get().inner).map_err(|e| Error::Numerical(e.to_string()))?);
    }
    plain_value(name, value)
}

/// Keyword values as a dict (`None` where a value is `None`), the airframe as a `zagi.Airframe`.
fn keywords_dict<'py>(
    py: Python<'py>,
    values: Vec<(&'static str, Option<toml::Value>)>,
) -> PyResult<Bound<'py, PyDict>> {
    let dict = PyDict::new(py);
    for (name, value) in values {
        match (name, value) {
            ("airframe", Some(table)) => {
                let inner = table
                    .try_into::<Airframe>()
                    .map_err(|e| Error::Numerical(e.to_string()))?;
                dict.set_item(name, PyAirframe { inner })?;
            }
            (_, Some(value)) => dict.set_item(name, py_value(py, &value)?)?,
            (_, None) => dict.set_item(name, py.None())?,
        }
    }
    Ok(dict)
}

/// Each plant preset's items, as a configuration on that preset holds them (the Zagi's
/// deflection drag).
fn plant_presets(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let presets = PyDict::new(py);
    for plant in Plant::ALL {
        let config = TaskOptions {
            plant: Some(plant),
            ..TaskOptions::default()
        }
        .build()?;
        let items = config
            .keyword_values()
            .into_iter()
            .filter(|(n, _)| PLANT_ITEMS.contains(n))
            .collect();
        presets.set_item(plant.name(), keywords_dict(py, items)?)?;
    }
    Ok(presets)
}

fn criteria_dict<'py>(py: Python<'py>, c: &Criteria) -> PyResult<Bound<'py, PyDict>> {
    let dict = to_dict(
        py,
        &[
            ("stall_speed", c.stall_speed),
            ("good_sink", c.good_sink),
            ("max_sink", c.max_sink),
            ("crash_sink", c.crash_sink),
            ("good_lateral", c.good_lateral),
            ("max_lateral", c.max_lateral),
            ("good_roll", c.good_roll),
            ("max_roll", c.max_roll),
            ("good_speed_ratio", c.good_speed_ratio),
        ],
    )?;
    dict.set_item("good_along", c.good_along)?;
    dict.set_item("along", c.along)?;
    dict.set_item("good_pitch", c.good_pitch)?;
    dict.set_item("pitch", c.pitch)?;
    Ok(dict)
}

/// The end record of a task as (outcome, reason, touched_down, success, good, figures, wind).
pub(crate) type EndRecord = (&'static str, &'static str, bool, bool, bool, Vec<f64>, Vec<f64>);

pub(crate) fn end_record(task: &LandingTask) -> Option<EndRecord> {
    let (end, figures) = (task.end()?, task.end_figures()?);
    let (o, r) = (end.outcome.name(), end.reason.name());
    Some((
        o,
        r,
        end.touched_down,
        end.is_success(),
        end.is_good(),
        figures.to_vec(),
        task.wind_figures().to_vec(),
    ))
}

/// One landing (``zagi.env.ZagiLandingEnv`` wraps it).
#[pyclass(name = "LandingTask", module = "zagi._core")]
pub struct PyLandingTask {
    inner: LandingTask,
    /// The actions of the episode so far, as given (the env replays them when unpickled).
    episode_actions: Vec<[f64; ACTION_SIZE]>,
}

#[pymethods]
impl PyLandingTask {
    #[new]
    fn new(py: Python<'_>, config: &PyLandingTaskConfig) -> PyResult<Self> {
        guard(|| {
            let config = config.inner.clone();
            Ok(PyLandingTask {
                inner: py.detach(|| LandingTask::new(config))?,
                episode_actions: Vec::new(),
            })
        })
    }

    /// Starts an episode from `seed`, writing the first observation into `observation`.
    fn reset(&mut self, seed: u64, mut observation: PyReadwriteArray1<'_, f32>) -> PyResult<()> {
        guard(|| {
            self.inner.reset(seed, observation.as_slice_mut()?)?;
            self.episode_actions.clear();
            Ok(())
        })
    }

    /// One control step (no GIL release: it takes about as long as a thread switch).
    /// `action` is a float32 or float64 array of shape (3,); anything else is a
    /// `TypeError` (``zagi.env.as_actions`` casts the other forms, or names the problem).
    fn step(
        &mut self,
        action: &Bound<'_, PyAny>,
        mut observation: PyReadwriteArray1<'_, f32>,
    ) -> PyResult<(f64, bool)> {
        let action = action_values(action)?;
        guard(|| {
            let action = action::check_action(&action)?;
            let r = self.inner.step(&action, observation.as_slice_mut()?)?;
            self.episode_actions.push(action);
            Ok((r.reward, r.terminated))
        })
    }

    /// The actions of the episode so far, shape (steps, 3).
    fn episode_actions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let rows: Vec<Vec<f64>> = self.episode_actions.iter().map(|a| a.to_vec()).collect();
        if rows.is_empty() {
            return Ok(PyArray2::zeros(py, [0, ACTION_SIZE], false));
        }
        Ok(PyArray2::from_vec2(py, &rows)?)
    }

    pub(crate) fn end_record(&self) -> Option<EndRecord> {
        end_record(&self.inner)
    }

    fn wind_figures(&self) -> Vec<f64> {
        self.inner.wind_figures().to_vec()
    }

    fn plant_variation<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        variation_dict(py, self.inner.plant_variation())
    }

    fn flight(&self) -> Vec<f64> {
        self.inner.flight().to_values().to_vec()
    }

    #[getter]
    fn glide_path(&self) -> (f64, f64) {
        (self.inner.glide_path().h_aim, self.inner.glide_path().tan_slope)
    }

    #[getter]
    fn criteria<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        criteria_dict(py, self.inner.criteria())
    }

    #[getter]
    fn stall_speed(&self) -> f64 {
        self.inner.criteria().stall_speed
    }

    #[getter]
    fn trim_action(&self) -> (f64, f64, f64) {
        let a = action::controls_to_action(&self.inner.trim().controls, &self.inner.config().airframe);
        (a[0], a[1], a[2])
    }

    #[getter]
    fn config(&self) -> PyLandingTaskConfig {
        PyLandingTaskConfig {
            inner: self.inner.config().clone(),
        }
    }
}

/// The measured flight (``FLIGHT_NAMES``) that an observation encodes.
#[pyfunction]
#[pyo3(signature = (observation, time=0.0))]
fn decode_observation<'py>(
    py: Python<'py>,
    observation: PyReadonlyArray1<'py, f32>,
    time: f64,
) -> PyResult<Bound<'py, PyDict>> {
    guard(|| {
        let f = observation::decode_observation(observation.as_slice()?, time)?;
        let pairs: Vec<(&str, f64)> = crate::control::Flight::NAMES
            .iter()
            .copied()
            .zip(f.to_values())
            .collect();
        to_dict(py, &pairs)
    })
}

/// Physical controls (delta_e, delta_a in rad, delta_t) of a normalized action (three
/// finite values, any sequence; clipped to [-1, 1]).
#[pyfunction]
#[pyo3(signature = (action, airframe=None))]
fn action_to_controls(action: Vec<f64>, airframe: Option<PyAirframe>) -> PyResult<(f64, f64, f64)> {
    guard(|| {
        let af = airframe.map_or_else(Airframe::zagi, |a| a.inner);
        let u = action::action_to_controls(&action::check_action(&action)?, &af);
        Ok((u.delta_e, u.delta_a, u.delta_t))
    })
}

/// The normalized action of physical controls (delta_e, delta_a in rad, delta_t; three
/// finite values, any sequence).
#[pyfunction]
#[pyo3(signature = (controls, airframe=None))]
fn controls_to_action(controls: Vec<f64>, airframe: Option<PyAirframe>) -> PyResult<(f64, f64, f64)> {
    guard(|| {
        let af = airframe.map_or_else(Airframe::zagi, |a| a.inner);
        let a = action::controls_to_action(&action::check_controls(&controls)?, &af);
        Ok((a[0], a[1], a[2]))
    })
}

/// The steepest glide slope (rad) that the airframe trims at airspeed `va` (None if none).
#[pyfunction]
#[pyo3(signature = (va, airframe=None))]
fn steepest_glide_slope(py: Python<'_>, va: f64, airframe: Option<PyAirframe>) -> PyResult<Option<f64>> {
    guard(|| {
        let af = airframe.map_or_else(Airframe::zagi, |a| a.inner);
        af.validate()?;
        Ok(py.detach(|| crate::task::approach::steepest_glide_slope(&SixDof::new(af), va)))
    })
}

/// Registers the landing-environment classes, functions and layout constants.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyLandingTaskConfig>()?;
    m.add_class::<PyLandingTask>()?;
    m.add_function(wrap_pyfunction!(decode_observation, m)?)?;
    m.add_function(wrap_pyfunction!(action_to_controls, m)?)?;
    m.add_function(wrap_pyfunction!(controls_to_action, m)?)?;
    m.add_function(wrap_pyfunction!(steepest_glide_slope, m)?)?;
    let fields: Vec<_> = OBSERVATION_FIELDS
        .iter()
        .map(|f| (f.name, f.offset, f.scale, f.low, f.high, f.description))
        .collect();
    m.add("OBSERVATION_FIELDS", pyo3::types::PyTuple::new(m.py(), fields)?)?;
    m.add("ACTION_NAMES", pyo3::types::PyTuple::new(m.py(), ACTION_NAMES)?)?;
    m.add("MAX_EPISODE_STEPS", MAX_EPISODE_STEPS)?;
    m.add("TASK_DEFAULTS", keywords_dict(m.py(), keyword_defaults())?)?;
    m.add("TASK_KEYWORDS", pyo3::types::PyTuple::new(m.py(), KEYWORDS)?)?;
    m.add(
        "PLANTS",
        pyo3::types::PyTuple::new(m.py(), Plant::ALL.map(|p| p.name()))?,
    )?;
    m.add(
        "SENSOR_SUITES",
        pyo3::types::PyTuple::new(m.py(), SensorSuite::ALL.map(|s| s.name()))?,
    )?;
    m.add("PLANT_PRESETS", plant_presets(m.py())?)?;
    m.add(
        "RANDOMIZATION_DEFAULTS",
        to_dict(m.py(), &Randomization::default().values())?,
    )?;
    m.add(
        "TOUCHDOWN_CRITERIA",
        criteria_dict(m.py(), &Criteria::for_airframe(&Airframe::zagi()))?,
    )?;
    m.add(
        "TURBULENCE_LEVELS",
        pyo3::types::PyTuple::new(m.py(), Turbulence::ALL.map(|t| t.name()))?,
    )?;
    m.add(
        "GUST_MODELS",
        pyo3::types::PyTuple::new(m.py(), GustModel::ALL.map(|g| g.name()))?,
    )?;
    m.add(
        "FLIGHT_NAMES",
        pyo3::types::PyTuple::new(m.py(), crate::control::Flight::NAMES)?,
    )?;
    m.add(
        "OUTCOMES",
        pyo3::types::PyTuple::new(m.py(), Outcome::ALL.map(|o| o.name()))?,
    )?;
    m.add(
        "REASONS",
        pyo3::types::PyTuple::new(m.py(), Reason::ALL.map(|r| r.name()))?,
    )?;
    m.add("END_FIGURES", pyo3::types::PyTuple::new(m.py(), END_FIGURES)?)?;
    m.add("WIND_FIGURES", pyo3::types::PyTuple::new(m.py(), WIND_FIGURES)?)?;
    m.add("TRUNCATED_CODE", crate::task::batch::TRUNCATED_CODE)?;
    Ok(())
}
