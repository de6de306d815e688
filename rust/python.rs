//! The Python binding `zagi._core`: conversion, GIL handling and error mapping only.
//! Every computation lives in the pure-Rust modules.

use std::collections::BTreeMap;
use std::path::PathBuf;

use nalgebra::{DMatrix, Vector3};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2, PyReadonlyArray2};
use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::analysis::linearize::{Linearization, StateSpace};
use crate::analysis::model_trim::{trim_model, ModelTrim};
use crate::analysis::trim::TrimTarget;
use crate::dynamics::models::six_dof::SixDof;
use crate::dynamics::params::Airframe;
use crate::dynamics::simulator::{AnySimulator, ModelKind};
use crate::dynamics::wind::{self, GustModel, Turbulence, Wind};
use crate::error::Error;
use crate::task::scenario::{self, Sample, ScenarioConfig};

create_exception!(_core, ZagiError, PyException, "A numerical failure in the zagi core.");
create_exception!(
    _core,
    ResetNeeded,
    PyRuntimeError,
    "An episode was stepped before its first reset or after it ended."
);

impl From<Error> for PyErr {
    fn from(err: Error) -> PyErr {
        match err {
            Error::InvalidInput { .. } | Error::TrimInfeasible { .. } => PyValueError::new_err(err.to_string()),
            Error::Io { .. } => PyOSError::new_err(err.to_string()),
            Error::ResetNeeded(_) => ResetNeeded::new_err(err.to_string()),
            Error::Numerical(_) => ZagiError::new_err(err.to_string()),
        }
    }
}

/// Runs one entry point, turning a Rust panic into `zagi.ZagiError`: pyo3 would raise
/// `PanicException`, a `BaseException` that `except Exception` does not catch. A panic is
/// a bug in the core; the message says so.
fn guard<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)).unwrap_or_else(|payload| {
        let message = payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown panic".into());
        Err(ZagiError::new_err(format!(
            "internal error in the zagi core (please report it): {message}"
        )))
    })
}

/// Panics inside [`guard`] (for the test that no panic reaches Python).
#[pyfunction]
fn _provoke_panic(message: &str) -> PyResult<()> {
    guard(|| panic!("{message}"))
}

fn to_dict<'py>(py: Python<'py>, pairs: &[(&str, f64)]) -> PyResult<Bound<'py, PyDict>> {
    let dict = PyDict::new(py);
    for (k, v) in pairs {
        dict.set_item(*k, *v)?;
    }
    Ok(dict)
}

/// Airframe parameters (SI units, radians): a shipped airframe by name, the Zagi by default.
#[pyclass(name = "Airframe", module = "zagi._core", frozen)]
#[derive(Clone)]
pub struct PyAirframe {
    inner: Airframe,
}

/// A Python value as a TOML value: str, bool, dict (a table) or a number.
fn toml_value(name: &str, value: &Bound<'_, PyAny>) -> PyResult<toml::Value> {
    if let Ok(text) = value.extract::<String>() {
        return Ok(toml::Value::String(text));
    }
    if let Ok(flag) = value.cast::<pyo3::types::PyBool>() {
        return Ok(toml::Value::Boolean(flag.is_true()));
    }
    if let Ok(dict) = value.cast::<PyDict>() {
        let mut table = toml::Table::new();
        for (k, v) in dict {
            let key: String = k.extract()?;
            table.insert(key.clone(), toml_value(&format!("{name}.{key}"), &v)?);
        }
        return Ok(toml::Value::Table(table));
    }
    let number: f64 = value
        .extract()
        .map_err(|_| Error::invalid(format!("airframe.{name}"), "must be a number"))?;
    Ok(toml::Value::Float(number))
}

/// A TOML value as a Python object (tables as dicts).
fn py_value<'py>(py: Python<'py>, value: &toml::Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match value {
        toml::Value::Table(table) => {
            let dict = PyDict::new(py);
            for (k, v) in table {
                dict.set_item(k, py_value(py, v)?)?;
            }
            dict.into_any()
        }
        toml::Value::String(s) => s.into_pyobject(py)?.into_any(),
        toml::Value::Float(f) => f.into_pyobject(py)?.into_any(),
        toml::Value::Integer(i) => i.into_pyobject(py)?.into_any(),
        toml::Value::Boolean(b) => b.into_pyobject(py)?.to_owned().into_any(),
        other => other.to_string().into_pyobject(py)?.into_any(),
    })
}

#[pymethods]
impl PyAirframe {
    #[new]
    #[pyo3(signature = (name="zagi", **fields))]
    fn new(name: &str, fields: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        guard(|| {
            let mut overrides = Vec::new();
            for (key, value) in fields.into_iter().flatten() {
                let field: String = key.extract()?;
                overrides.push((field.clone(), toml_value(&field, &value)?));
            }
            Ok(PyAirframe {
                inner: Airframe::named(name)?.with_overrides(overrides)?,
            })
        })
    }

    #[staticmethod]
    fn zagi() -> Self {
        PyAirframe {
            inner: Airframe::zagi(),
        }
    }

    #[staticmethod]
    fn named(name: &str) -> PyResult<Self> {
        guard(|| {
            Ok(PyAirframe {
                inner: Airframe::named(name)?,
            })
        })
    }

    #[staticmethod]
    fn from_toml(path: PathBuf) -> PyResult<Self> {
        guard(|| {
            Ok(PyAirframe {
                inner: Airframe::from_toml_file(&path)?,
            })
        })
    }

    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }

    fn to_toml(&self, path: PathBuf) -> PyResult<()> {
        Ok(self.inner.to_toml_file(&path)?)
    }

    /// Pickle and copy support: the constructor's keyword arguments.
    fn __getnewargs_ex__<'py>(&self, py: Python<'py>) -> PyResult<((), Bound<'py, PyDict>)> {
        Ok(((), self.to_dict(py)?))
    }

    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let table = toml::Value::try_from(&self.inner).map_err(|e| Error::Numerical(e.to_string()))?;
        Ok(py_value(py, &table)?.cast_into::<PyDict>()?)
    }

    fn __repr__(&self) -> String {
        format!(
            "Airframe(name={:?}, mass={}, wing_area={}, span={}, deflection_drag={:?})",
            self.inner.name,
            self.inner.mass,
            self.inner.wing_area,
            self.inner.span,
            self.inner.deflection_drag.name()
        )
    }

    fn __eq__(&self, other: &Self) -> bool {
        self.inner == other.inner
    }
}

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
        to_dict(
            py,
            &[
                ("sigma_u", p.sigma_u),
                ("sigma_v", p.sigma_v),
                ("sigma_w", p.sigma_w),
                ("l_u", p.l_u),
                ("l_v", p.l_v),
                ("l_w", p.l_w),
            ],
        )
    })
}

fn matrix<'py>(py: Python<'py>, m: &DMatrix<f64>) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((m.nrows(), m.ncols()), |(i, j)| m[(i, j)]).into_pyarray(py)
}

/// A trim of one model (see `zagi.trim`).
#[pyclass(name = "Trim", module = "zagi._core", frozen)]
pub struct PyTrim {
    inner: ModelTrim,
    airframe: Airframe,
    target: TrimTarget,
    model: &'static str,
}

#[pymethods]
impl PyTrim {
    #[getter]
    fn model(&self) -> &'static str {
        self.model
    }
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        to_dict(py, &self.inner.state())
    }
    #[getter]
    fn controls<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        to_dict(py, &self.inner.controls())
    }
    #[getter]
    fn alpha(&self) -> Option<f64> {
        self.inner.angles().alpha
    }
    #[getter]
    fn beta(&self) -> Option<f64> {
        self.inner.angles().beta
    }
    #[getter]
    fn phi(&self) -> Option<f64> {
        self.inner.angles().phi
    }
    #[getter]
    fn theta(&self) -> Option<f64> {
        self.inner.angles().theta
    }
    #[getter]
    fn residual(&self) -> f64 {
        self.inner.residual(&self.airframe, &self.target)
    }
    #[getter]
    fn target(&self) -> (f64, f64, f64) {
        (self.target.va, self.target.gamma, self.target.radius)
    }
    fn __repr__(&self) -> String {
        format!(
            "Trim(model={:?}, va={}, gamma={}, radius={})",
            self.model, self.target.va, self.target.gamma, self.target.radius
        )
    }
}

/// Trims a model for airspeed `va` (m/s), flight-path angle `gamma` (rad) and turn radius.
#[pyfunction(name = "trim")]
#[pyo3(signature = (va, gamma=0.0, radius=f64::INFINITY, model="six_dof", airframe=None))]
fn trim_py(
    py: Python<'_>,
    va: f64,
    gamma: f64,
    radius: f64,
    model: &str,
    airframe: Option<PyAirframe>,
) -> PyResult<PyTrim> {
    guard(|| {
        let kind: ModelKind = model.parse()?;
        let airframe = airframe.map_or_else(Airframe::zagi, |a| a.inner);
        let target = TrimTarget { va, gamma, radius };
        let inner = py.detach(|| trim_model(kind, &airframe, &target))?;
        Ok(PyTrim {
            inner,
            airframe,
            target,
            model: kind.name(),
        })
    })
}

/// A linear state-space subsystem ẋ = A x + B u.
#[pyclass(name = "StateSpace", module = "zagi._core", frozen)]
pub struct PyStateSpace {
    inner: StateSpace,
}

#[pymethods]
impl PyStateSpace {
    #[getter]
    fn a<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        matrix(py, &self.inner.a)
    }
    #[getter]
    fn b<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        matrix(py, &self.inner.b)
    }
    #[getter]
    fn state_names(&self) -> Vec<&'static str> {
        self.inner.state_names.clone()
    }
    #[getter]
    fn input_names(&self) -> Vec<&'static str> {
        self.inner.input_names.clone()
    }
}

/// The 6-DoF model linearized about a trim (Euler-angle states).
#[pyclass(name = "Linearization", module = "zagi._core", frozen)]
pub struct PyLinearization {
    inner: Linearization,
}

#[pymethods]
impl PyLinearization {
    #[getter]
    fn a<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        matrix(py, &self.inner.a)
    }
    #[getter]
    fn b<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        matrix(py, &self.inner.b)
    }
    #[getter]
    fn state_names(&self) -> Vec<&'static str> {
        self.inner.state_names.clone()
    }
    #[getter]
    fn input_names(&self) -> Vec<&'static str> {
        self.inner.input_names.clone()
    }
    fn longitudinal(&self) -> PyStateSpace {
        PyStateSpace {
            inner: self.inner.longitudinal(),
        }
    }
    fn lateral(&self) -> PyStateSpace {
        PyStateSpace {
            inner: self.inner.lateral(),
        }
    }
    fn transfer_functions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let t = self.inner.transfer_functions();
        let pairs = [
            ("a_phi1", t.a_phi1),
            ("a_phi2", t.a_phi2),
            ("a_theta1", t.a_theta1),
            ("a_theta2", t.a_theta2),
            ("a_theta3", t.a_theta3),
            ("a_v1", t.a_v1),
            ("a_v2", t.a_v2),
            ("a_v3", t.a_v3),
        ];
        to_dict(py, &pairs)
    }
    fn modes<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        let mut out = Vec::new();
        for m in self.inner.modes()? {
            let d = to_dict(
                py,
                &[("real", m.real), ("imag", m.imag), ("wn", m.wn), ("zeta", m.zeta)],
            )?;
            d.set_item("name", m.name)?;
            d.set_item("subsystem", m.subsystem)?;
            d.set_item("time_constant", m.time_constant)?;
            out.push(d);
        }
        Ok(out)
    }
}

/// Linearizes the 6-DoF model about a 6-DoF trim.
#[pyfunction(name = "linearize")]
fn linearize_trim(trim: &PyTrim) -> PyResult<PyLinearization> {
    guard(|| match &trim.inner {
        ModelTrim::SixDof(t) => {
            let model = SixDof::new(trim.airframe.clone());
            Ok(PyLinearization {
                inner: crate::analysis::linearize::linearize(&model, t),
            })
        }
        _ => Err(Error::invalid("trim", format!("linearize needs a six_dof trim, got {}", trim.model)).into()),
    })
}

fn to_dmatrix(name: &str, array: &PyReadonlyArray2<'_, f64>) -> Result<DMatrix<f64>, Error> {
    let view = array.as_array();
    let (rows, cols) = view.dim();
    if rows == 0 || cols == 0 {
        return Err(Error::invalid(name, "must be a non-empty 2-D array"));
    }
    Ok(DMatrix::from_fn(rows, cols, |i, j| view[(i, j)]))
}

type RiccatiSolver =
    fn(&DMatrix<f64>, &DMatrix<f64>, &DMatrix<f64>, &DMatrix<f64>) -> crate::error::Result<DMatrix<f64>>;

fn riccati<'py>(
    py: Python<'py>,
    solver: RiccatiSolver,
    matrices: [(&str, PyReadonlyArray2<'py, f64>); 4],
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    guard(|| {
        let [a, b, q, r] = matrices.map(|(name, m)| to_dmatrix(name, &m));
        let (a, b, q, r) = (a?, b?, q?, r?);
        let x = py.detach(|| solver(&a, &b, &q, &r))?;
        Ok(matrix(py, &x))
    })
}

/// Stabilizing solution X of the continuous algebraic Riccati equation
/// AᵀX + XA − XBR⁻¹BᵀX + Q = 0.
#[pyfunction]
fn solve_care<'py>(
    py: Python<'py>,
    a: PyReadonlyArray2<'py, f64>,
    b: PyReadonlyArray2<'py, f64>,
    q: PyReadonlyArray2<'py, f64>,
    r: PyReadonlyArray2<'py, f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    riccati(
        py,
        crate::control::lqr::solve_care,
        [("a", a), ("b", b), ("q", q), ("r", r)],
    )
}

/// Stabilizing solution X of the discrete algebraic Riccati equation
/// X = AᵀXA − AᵀXB(R + BᵀXB)⁻¹BᵀXA + Q.
#[pyfunction]
fn solve_dare<'py>(
    py: Python<'py>,
    a: PyReadonlyArray2<'py, f64>,
    b: PyReadonlyArray2<'py, f64>,
    q: PyReadonlyArray2<'py, f64>,
    r: PyReadonlyArray2<'py, f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    riccati(
        py,
        crate::control::lqr::solve_dare,
        [("a", a), ("b", b), ("q", q), ("r", r)],
    )
}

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

/// The PID or LQR autopilot with landing guidance, acting on `ZagiLanding-v0` observations.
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

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("ZagiError", m.py().get_type::<ZagiError>())?;
    m.add("ResetNeeded", m.py().get_type::<ResetNeeded>())?;
    m.add_class::<PyAirframe>()?;
    m.add(
        "AIRFRAMES",
        pyo3::types::PyTuple::new(m.py(), crate::dynamics::params::airframe_names())?,
    )?;
    m.add_class::<PyWind>()?;
    m.add_class::<PySimulator>()?;
    m.add_function(wrap_pyfunction!(dryden_gusts, m)?)?;
    m.add_function(wrap_pyfunction!(dryden_parameters, m)?)?;
    m.add_class::<PyTrim>()?;
    m.add_class::<PyStateSpace>()?;
    m.add_class::<PyLinearization>()?;
    m.add_function(wrap_pyfunction!(trim_py, m)?)?;
    m.add_function(wrap_pyfunction!(linearize_trim, m)?)?;
    m.add_function(wrap_pyfunction!(solve_care, m)?)?;
    m.add_function(wrap_pyfunction!(solve_dare, m)?)?;
    m.add_function(wrap_pyfunction!(run_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(_provoke_panic, m)?)?;
    m.add_class::<PyReferencePolicy>()?;
    m.add(
        "SCENARIOS",
        pyo3::types::PyTuple::new(m.py(), scenario::ScenarioKind::ALL.map(|s| s.name()))?,
    )?;
    m.add(
        "CONTROLLERS",
        pyo3::types::PyTuple::new(m.py(), crate::control::kind::ControllerKind::ALL.map(|c| c.name()))?,
    )?;
    register_landing(m)?;
    Ok(())
}

// ---- landing environment ----
// The bindings of `crate::task::landing` (one landing) and `crate::task::batch` (the native vector
// env) behind `zagi.env` and `zagi.vector`: argument conversion, buffer borrowing and the
// GIL only. Numpy buffers are allocated once by the Python classes and written in place.

use numpy::{PyReadonlyArray1, PyReadwriteArray1, PyReadwriteArray2};

use crate::dynamics::actuators::ActuatorConfig;
use crate::dynamics::params::DeflectionDrag;
use crate::guidance::touchdown::Criteria;
use crate::task::action::{self, ACTION_NAMES};
use crate::task::batch::{AutoReset, Batch, StepBuffers};
use crate::task::config::{self, TaskConfig, TaskOptions, MAX_EPISODE_STEPS};
use crate::task::episode::LandingTask;
use crate::task::observation::{self, OBSERVATION_FIELDS};
use crate::task::outcome::{Outcome, Reason, END_FIGURES};
use crate::task::plant::{Plant, PlantConfig, SensorSuite, SIDESLIP_LIMIT};
use crate::task::randomize::{PlantVariation, Randomization};
use crate::task::reward_weights::RewardWeights;
use crate::task::start::WIND_FIGURES;
use pyo3::types::PyBool;

/// A keyword that is None (not given: `None`), a bool (`Some(None)` for False, `Some(Some(d))`
/// for True, `d` the defaults) or a dict of numbers by field over the defaults, each set with
/// `set` (which names an unknown field); errors name `keyword` or `keyword.<field>`.
fn parse_flag_or_fields<T>(
    value: Option<&Bound<'_, PyAny>>,
    keyword: &str,
    names: &[&str],
    defaults: fn() -> T,
    set: fn(&mut T, &str, f64) -> crate::error::Result<()>,
) -> PyResult<Option<Option<T>>> {
    let Some(value) = value.filter(|v| !v.is_none()) else {
        return Ok(None);
    };
    if let Ok(flag) = value.cast::<PyBool>() {
        return Ok(Some(flag.is_true().then(defaults)));
    }
    let expected = format!("expected None, True, False or a dict of {}", names.join(", "));
    parse_fields(value, keyword, &expected, defaults(), set).map(|fields| Some(Some(fields)))
}

/// The dict `value` of numbers by field name over `fields`; anything else is an error
/// naming `keyword` (`keyword.<key>` for a bad entry) and saying what was `expected`.
fn parse_fields<T>(
    value: &Bound<'_, PyAny>,
    keyword: &str,
    expected: &str,
    mut fields: T,
    set: fn(&mut T, &str, f64) -> crate::error::Result<()>,
) -> PyResult<T> {
    let Ok(dict) = value.cast::<PyDict>() else {
        return Err(Error::invalid(keyword, format!("{expected}, got {}", value.repr()?)).into());
    };
    for (key, item) in dict.iter() {
        let key: String = key
            .extract()
            .map_err(|_| Error::invalid(keyword, format!("{expected}: keys must be strings")))?;
        let number: f64 = item.extract().map_err(|_| {
            Error::invalid(
                format!("{keyword}.{key}"),
                format!(
                    "must be a number, got {}",
                    item.repr().map(|r| r.to_string()).unwrap_or_default()
                ),
            )
        })?;
        set(&mut fields, &key, number)?;
    }
    Ok(fields)
}

/// `reward_weights=`: None (the defaults) or a dict of `RewardWeights::NAMES` over them.
fn parse_reward_weights(value: Option<&Bound<'_, PyAny>>) -> PyResult<Option<RewardWeights>> {
    let Some(value) = value.filter(|v| !v.is_none()) else {
        return Ok(None);
    };
    let expected = format!("expected None or a dict of {}", RewardWeights::NAMES.join(", "));
    parse_fields(
        value,
        "reward_weights",
        &expected,
        RewardWeights::default(),
        RewardWeights::set,
    )
    .map(Some)
}

/// `actuators=`: None (the plant's), False (instant), True (PyFly's servos) or a dict of
/// `ActuatorConfig::NAMES` over PyFly's values.
fn parse_actuators(value: Option<&Bound<'_, PyAny>>) -> PyResult<Option<Option<ActuatorConfig>>> {
    parse_flag_or_fields(
        value,
        "actuators",
        &ActuatorConfig::NAMES,
        ActuatorConfig::pyfly,
        ActuatorConfig::set,
    )
}

/// `sideslip_limit=`: None (the preset's), False (no limit), True
/// ([`SIDESLIP_LIMIT`]) or a limit in rad (checked by the plant's validation).
fn parse_sideslip_limit(value: Option<&Bound<'_, PyAny>>) -> PyResult<Option<Option<f64>>> {
    let Some(v) = value.filter(|v| !v.is_none()) else {
        return Ok(None);
    };
    if let Ok(flag) = v.cast::<PyBool>() {
        return Ok(Some(flag.is_true().then_some(SIDESLIP_LIMIT)));
    }
    match v.extract::<f64>() {
        Ok(limit) => Ok(Some(Some(limit))),
        Err(_) => Err(Error::invalid(
            "sideslip_limit",
            format!("must be None, True, False or a number of radians, got {v}"),
        )
        .into()),
    }
}

fn actuators_value<'py>(py: Python<'py>, actuators: &Option<ActuatorConfig>) -> PyResult<Bound<'py, PyAny>> {
    Ok(match actuators {
        None => PyBool::new(py, false).to_owned().into_any(),
        Some(a) => to_dict(py, &a.values())?.into_any(),
    })
}

/// `randomize=`: None or False (off), True (`Randomization::default`) or a dict of
/// `Randomization::NAMES` over the defaults.
fn parse_randomize(value: Option<&Bound<'_, PyAny>>) -> PyResult<Option<Randomization>> {
    Ok(parse_flag_or_fields(
        value,
        "randomize",
        &Randomization::NAMES,
        Randomization::default,
        Randomization::set,
    )?
    .flatten())
}

fn randomize_value<'py>(py: Python<'py>, randomize: &Option<Randomization>) -> PyResult<Bound<'py, PyAny>> {
    Ok(match randomize {
        None => py.None().into_bound(py),
        Some(r) => to_dict(py, &r.values())?.into_any(),
    })
}

/// An episode's draw for its reset `info`: every multiplier by field name,
/// `typical_sensors` and `added_delay`.
fn variation_dict<'py>(py: Python<'py>, variation: Option<&PlantVariation>) -> PyResult<Option<Bound<'py, PyDict>>> {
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

/// The plant keywords of `plant` with the airframe's `deflection_drag`.
fn plant_dict<'py>(
    py: Python<'py>,
    plant: &PlantConfig,
    deflection_drag: DeflectionDrag,
    dict: &Bound<'py, PyDict>,
) -> PyResult<()> {
    dict.set_item("actuators", actuators_value(py, &plant.actuators)?)?;
    dict.set_item("rotational_gusts", plant.rotational_gusts)?;
    dict.set_item("deflection_drag", deflection_drag.name())?;
    dict.set_item("sensors", plant.sensors.name())?;
    dict.set_item("action_delay", plant.action_delay)?;
    match plant.sideslip_limit {
        Some(limit) => dict.set_item("sideslip_limit", limit)?,
        None => dict.set_item("sideslip_limit", false)?,
    }
    Ok(())
}

/// The settings of the landing task (the keyword arguments of ``ZagiLandingEnv``).
#[pyclass(name = "LandingTaskConfig", module = "zagi._core", frozen)]
#[derive(Clone)]
pub struct PyLandingTaskConfig {
    inner: TaskConfig,
}

#[pymethods]
impl PyLandingTaskConfig {
    #[new]
    #[pyo3(signature = (*, turbulence=None, gust_model=None, wind_speed=None, wind_direction=None, glide_slope=None,
        approach_speed=None, dispersion=None, start_distance=None, control_rate=None, substeps=None, airframe=None,
        plant=None, actuators=None, rotational_gusts=None, deflection_drag=None, sensors=None, action_delay=None,
        sideslip_limit=None, randomize=None, action_penalty=None, reward_weights=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        turbulence: Option<&str>,
        gust_model: Option<&str>,
        wind_speed: Option<(f64, f64)>,
        wind_direction: Option<(f64, f64)>,
        glide_slope: Option<f64>,
        approach_speed: Option<f64>,
        dispersion: Option<f64>,
        start_distance: Option<f64>,
        control_rate: Option<f64>,
        substeps: Option<usize>,
        airframe: Option<PyAirframe>,
        plant: Option<&str>,
        actuators: Option<Bound<'_, PyAny>>,
        rotational_gusts: Option<bool>,
        deflection_drag: Option<&str>,
        sensors: Option<&str>,
        action_delay: Option<usize>,
        sideslip_limit: Option<Bound<'_, PyAny>>,
        randomize: Option<Bound<'_, PyAny>>,
        action_penalty: Option<f64>,
        reward_weights: Option<Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        guard(|| {
            let actuators = parse_actuators(actuators.as_ref())?;
            let sideslip_limit = parse_sideslip_limit(sideslip_limit.as_ref())?;
            let randomize = parse_randomize(randomize.as_ref())?;
            let reward_weights = parse_reward_weights(reward_weights.as_ref())?;
            let gust_model = gust_model
                .map(|g| {
                    g.parse::<GustModel>()
                        .map_err(|e| Error::invalid("gust_model", e.to_string()))
                })
                .transpose()?;
            let inner = TaskOptions {
                airframe: airframe.map(|a| a.inner),
                turbulence: turbulence.map(str::parse).transpose()?,
                gust_model,
                wind_speed,
                wind_direction,
                glide_slope,
                approach_speed,
                dispersion,
                start_distance,
                control_rate,
                substeps,
                plant: plant.map(str::parse::<Plant>).transpose()?,
                actuators,
                rotational_gusts,
                deflection_drag: deflection_drag.map(str::parse::<DeflectionDrag>).transpose()?,
                sensors: sensors.map(str::parse::<SensorSuite>).transpose()?,
                action_delay,
                sideslip_limit,
                randomize,
                action_penalty,
                reward_weights,
            }
            .build()?;
            Ok(PyLandingTaskConfig { inner })
        })
    }

    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        task_config_dict(py, &self.inner)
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

fn task_config_dict<'py>(py: Python<'py>, c: &TaskConfig) -> PyResult<Bound<'py, PyDict>> {
    let dict = to_dict(
        py,
        &[
            ("glide_slope", c.glide_slope),
            ("approach_speed", c.approach_speed),
            ("dispersion", c.dispersion),
            ("start_distance", c.start_distance),
            ("control_rate", c.control_rate),
            ("action_penalty", c.reward_weights.action_change),
        ],
    )?;
    dict.set_item("reward_weights", to_dict(py, &c.reward_weights.values())?)?;
    dict.set_item("turbulence", c.turbulence.name())?;
    dict.set_item("gust_model", c.gust_model.name())?;
    dict.set_item("wind_speed", c.wind_speed)?;
    dict.set_item("wind_direction", c.wind_direction)?;
    dict.set_item("substeps", c.substeps)?;
    plant_dict(py, &c.plant, c.airframe.deflection_drag, &dict)?;
    dict.set_item("randomize", randomize_value(py, &c.randomize)?)?;
    dict.set_item(
        "airframe",
        PyAirframe {
            inner: c.airframe.clone(),
        },
    )?;
    Ok(dict)
}

/// The env's keyword defaults: the task's, with `substeps` and `airframe` as `None`
/// (derived from the control rate; the Zagi), `plant` the preset and its items `None`
/// (the preset's), `randomize` `None` (off).
fn task_defaults(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let dict = task_config_dict(py, &TaskConfig::default())?;
    dict.set_item("substeps", py.None())?;
    dict.set_item("airframe", py.None())?;
    dict.set_item("approach_speed", py.None())?;
    dict.set_item("glide_slope", py.None())?;
    dict.set_item("plant", Plant::Realistic.name())?;
    for item in [
        "actuators",
        "rotational_gusts",
        "deflection_drag",
        "sensors",
        "action_delay",
        "sideslip_limit",
    ] {
        dict.set_item(item, py.None())?;
    }
    Ok(dict)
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
type EndRecord = (&'static str, &'static str, bool, bool, bool, Vec<f64>, Vec<f64>);

fn end_record(task: &LandingTask) -> Option<EndRecord> {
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
}

#[pymethods]
impl PyLandingTask {
    #[new]
    fn new(py: Python<'_>, config: &PyLandingTaskConfig) -> PyResult<Self> {
        guard(|| {
            let config = config.inner.clone();
            Ok(PyLandingTask {
                inner: py.detach(|| LandingTask::new(config))?,
            })
        })
    }

    /// Starts an episode from `seed`, writing the first observation into `observation`.
    fn reset(&mut self, seed: u64, mut observation: PyReadwriteArray1<'_, f32>) -> PyResult<()> {
        guard(|| Ok(self.inner.reset(seed, observation.as_slice_mut()?)?))
    }

    /// One control step (no GIL release: it takes about as long as a thread switch).
    fn step(
        &mut self,
        action: PyReadonlyArray1<'_, f64>,
        mut observation: PyReadwriteArray1<'_, f32>,
    ) -> PyResult<(f64, bool)> {
        guard(|| {
            let action = action::check_action(action.as_slice()?)?;
            let r = self.inner.step(&action, observation.as_slice_mut()?)?;
            Ok((r.reward, r.terminated))
        })
    }

    fn end_record(&self) -> Option<EndRecord> {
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

/// N landings stepped in one call (``zagi.vector.ZagiLandingVectorEnv`` wraps it).
#[pyclass(name = "LandingBatch", module = "zagi._core")]
pub struct PyLandingBatch {
    inner: Batch,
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
    ) -> PyResult<()> {
        guard(|| {
            let buffers = StepBuffers {
                actions: actions.as_slice()?,
                seeds: seeds.as_slice()?,
                observations: observations.as_slice_mut()?,
                rewards: rewards.as_slice_mut()?,
                terminated: terminated.as_slice_mut()?,
                truncated: truncated.as_slice_mut()?,
                reset: reset.as_slice_mut()?,
                final_observations: final_observations.as_slice_mut()?,
                codes: codes.as_slice_mut()?,
                info: info.as_slice_mut()?,
                reset_wind: reset_wind.as_slice_mut()?,
            };
            let inner = &mut self.inner;
            Ok(py.detach(|| inner.step(buffers))?)
        })
    }

    fn end_record(&self, index: usize) -> PyResult<Option<EndRecord>> {
        guard(|| {
            let task = self
                .inner
                .tasks()
                .get(index)
                .ok_or_else(|| Error::invalid("index", "out of range"))?;
            Ok(end_record(task))
        })
    }

    fn plant_variation<'py>(&self, py: Python<'py>, index: usize) -> PyResult<Option<Bound<'py, PyDict>>> {
        guard(|| {
            let task = self
                .inner
                .tasks()
                .get(index)
                .ok_or_else(|| Error::invalid("index", "out of range"))?;
            variation_dict(py, task.plant_variation())
        })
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
        Ok(py.detach(|| config::steepest_glide_slope(&SixDof::new(af), va)))
    })
}

/// Registers the landing-environment classes, functions and layout constants.
fn register_landing(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyLandingTaskConfig>()?;
    m.add_class::<PyLandingTask>()?;
    m.add_class::<PyLandingBatch>()?;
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
    m.add("TASK_DEFAULTS", task_defaults(m.py())?)?;
    m.add(
        "PLANTS",
        pyo3::types::PyTuple::new(m.py(), Plant::ALL.map(|p| p.name()))?,
    )?;
    m.add(
        "SENSOR_SUITES",
        pyo3::types::PyTuple::new(m.py(), SensorSuite::ALL.map(|s| s.name()))?,
    )?;
    let presets = PyDict::new(m.py());
    for p in Plant::ALL {
        let items = PyDict::new(m.py());
        plant_dict(
            m.py(),
            &p.config(),
            p.deflection_drag(Airframe::zagi().deflection_drag),
            &items,
        )?;
        presets.set_item(p.name(), items)?;
    }
    m.add("PLANT_PRESETS", presets)?;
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
