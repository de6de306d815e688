//! The Python binding `zagi._core`: conversion, GIL handling and error mapping only.
//! Every computation lives in the pure-Rust modules.

use std::collections::BTreeMap;
use std::path::PathBuf;

use nalgebra::Vector3;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2, PyReadonlyArray2};
use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::error::Error;
use crate::linearize::{Linearization, StateSpace};
use crate::model_trim::{trim_model, ModelTrim};
use crate::models::six_dof::SixDof;
use crate::params::Airframe;
use crate::simulator::{AnySimulator, ModelKind};
use crate::trim::TrimTarget;
use crate::wind::{self, GustModel, Turbulence, Wind};

create_exception!(_core, ZagiError, PyException, "A numerical failure in the zagi core.");

impl From<Error> for PyErr {
    fn from(err: Error) -> PyErr {
        match err {
            Error::InvalidInput { .. } | Error::TrimInfeasible { .. } => PyValueError::new_err(err.to_string()),
            Error::Io { .. } => PyOSError::new_err(err.to_string()),
            Error::Numerical(_) => ZagiError::new_err(err.to_string()),
        }
    }
}

fn to_dict<'py>(py: Python<'py>, pairs: &[(&str, f64)]) -> PyResult<Bound<'py, PyDict>> {
    let dict = PyDict::new(py);
    for (k, v) in pairs {
        dict.set_item(*k, *v)?;
    }
    Ok(dict)
}

/// Airframe parameters (SI units, radians); the Zagi by default.
#[pyclass(name = "Airframe", module = "zagi._core", frozen)]
#[derive(Clone)]
pub struct PyAirframe {
    inner: Airframe,
}

#[pymethods]
impl PyAirframe {
    #[new]
    #[pyo3(signature = (**fields))]
    fn new(fields: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let mut overrides = Vec::new();
        for (key, value) in fields.into_iter().flatten() {
            let name: String = key.extract()?;
            let value = if let Ok(text) = value.extract::<String>() {
                toml::Value::String(text)
            } else {
                let number: f64 = value
                    .extract()
                    .map_err(|_| Error::invalid(format!("airframe.{name}"), "must be a number"))?;
                toml::Value::Float(number)
            };
            overrides.push((name, value));
        }
        Ok(PyAirframe { inner: Airframe::zagi().with_overrides(overrides)? })
    }

    #[staticmethod]
    fn zagi() -> Self {
        PyAirframe { inner: Airframe::zagi() }
    }

    #[staticmethod]
    fn from_toml(path: PathBuf) -> PyResult<Self> {
        Ok(PyAirframe { inner: Airframe::from_toml_file(&path)? })
    }

    fn to_toml(&self, path: PathBuf) -> PyResult<()> {
        Ok(self.inner.to_toml_file(&path)?)
    }

    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let dict = to_dict(py, &self.inner.numeric_fields())?;
        let drag = match self.inner.deflection_drag {
            crate::params::DeflectionDrag::Linear => "linear",
            crate::params::DeflectionDrag::Absolute => "absolute",
        };
        dict.set_item("deflection_drag", drag)?;
        Ok(dict)
    }

    fn __repr__(&self) -> String {
        format!(
            "Airframe(mass={}, wing_area={}, span={}, deflection_drag={:?})",
            self.inner.mass, self.inner.wing_area, self.inner.span, self.inner.deflection_drag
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
        let steady = Vector3::new(steady_ned.0, steady_ned.1, steady_ned.2);
        Ok(PyWind { inner: Wind::new(steady, turbulence.parse()?, model.parse()?)? })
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
        let kind: ModelKind = model.parse()?;
        let airframe = airframe.map_or_else(Airframe::zagi, |a| a.inner);
        let wind = wind.map_or_else(Wind::calm, |w| w.inner);
        let seed = seed.unwrap_or_else(rand::random);
        Ok(PySimulator { inner: AnySimulator::new(kind, airframe, wind, dt, seed)? })
    }

    #[pyo3(signature = (state, seed=None))]
    fn reset(&mut self, state: BTreeMap<String, f64>, seed: Option<u64>) -> PyResult<()> {
        Ok(self.inner.reset(&state, seed)?)
    }

    fn step(&mut self, controls: BTreeMap<String, f64>) -> PyResult<()> {
        Ok(self.inner.step(&controls)?)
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
    let (level, model): (Turbulence, GustModel) = (turbulence.parse()?, model.parse()?);
    let series = py.detach(|| wind::gust_series(level, model, va, altitude, duration, dt, seed))?;
    let n = series.len();
    let flat: Vec<f64> = series.into_iter().flatten().collect();
    let array = Array2::from_shape_vec((n, 3), flat).expect("n rows of 3 values");
    Ok(array.into_pyarray(py))
}

/// The σ (m/s) and scale lengths (m) of the Dryden model at an altitude.
#[pyfunction]
#[pyo3(signature = (turbulence, altitude, model="mil-f-8785c"))]
fn dryden_parameters<'py>(py: Python<'py>, turbulence: &str, altitude: f64, model: &str) -> PyResult<Bound<'py, PyDict>> {
    let p = wind::gust_params(turbulence.parse()?, model.parse()?, crate::error::require_finite("altitude", altitude)?);
    to_dict(
        py,
        &[("sigma_u", p.sigma_u), ("sigma_v", p.sigma_v), ("sigma_w", p.sigma_w), ("l_u", p.l_u), ("l_v", p.l_v), ("l_w", p.l_w)],
    )
}

fn matrix<'py>(py: Python<'py>, m: &nalgebra::DMatrix<f64>) -> Bound<'py, PyArray2<f64>> {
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
        self.inner.angles()[0]
    }
    #[getter]
    fn beta(&self) -> Option<f64> {
        self.inner.angles()[1]
    }
    #[getter]
    fn phi(&self) -> Option<f64> {
        self.inner.angles()[2]
    }
    #[getter]
    fn theta(&self) -> Option<f64> {
        self.inner.angles()[3]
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
        format!("Trim(model={:?}, va={}, gamma={}, radius={})", self.model, self.target.va, self.target.gamma, self.target.radius)
    }
}

/// Trims a model for airspeed `va` (m/s), flight-path angle `gamma` (rad) and turn radius.
#[pyfunction(name = "trim")]
#[pyo3(signature = (va, gamma=0.0, radius=f64::INFINITY, model="six_dof", airframe=None))]
fn trim_py(py: Python<'_>, va: f64, gamma: f64, radius: f64, model: &str, airframe: Option<PyAirframe>) -> PyResult<PyTrim> {
    let kind: ModelKind = model.parse()?;
    let airframe = airframe.map_or_else(Airframe::zagi, |a| a.inner);
    let target = TrimTarget { va, gamma, radius };
    let inner = py.detach(|| trim_model(kind, &airframe, &target))?;
    let model = match kind {
        ModelKind::SixDof => "six_dof",
        ModelKind::PointMass3d => "point_mass_3d",
        ModelKind::Coordinated2d => "coordinated_2d",
        ModelKind::PointMass2d => "point_mass_2d",
    };
    Ok(PyTrim { inner, airframe, target, model })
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
        PyStateSpace { inner: self.inner.longitudinal() }
    }
    fn lateral(&self) -> PyStateSpace {
        PyStateSpace { inner: self.inner.lateral() }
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
            let d = to_dict(py, &[("real", m.real), ("imag", m.imag), ("wn", m.wn), ("zeta", m.zeta)])?;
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
    match &trim.inner {
        ModelTrim::SixDof(t) => {
            let model = SixDof::new(trim.airframe.clone());
            Ok(PyLinearization { inner: crate::linearize::linearize(&model, t) })
        }
        _ => Err(Error::invalid("trim", format!("linearize needs a six_dof trim, got {}", trim.model)).into()),
    }
}

fn to_dmatrix(name: &str, array: &PyReadonlyArray2<'_, f64>) -> Result<nalgebra::DMatrix<f64>, Error> {
    let view = array.as_array();
    let (rows, cols) = view.dim();
    if rows == 0 || cols == 0 {
        return Err(Error::invalid(name, "must be a non-empty 2-D array"));
    }
    Ok(nalgebra::DMatrix::from_fn(rows, cols, |i, j| view[(i, j)]))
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
    let (a, b, q, r) = (to_dmatrix("a", &a)?, to_dmatrix("b", &b)?, to_dmatrix("q", &q)?, to_dmatrix("r", &r)?);
    let x = py.detach(|| crate::control::lqr::solve_care(&a, &b, &q, &r))?;
    Ok(matrix(py, &x))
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
    let (a, b, q, r) = (to_dmatrix("a", &a)?, to_dmatrix("b", &b)?, to_dmatrix("q", &q)?, to_dmatrix("r", &r)?);
    let x = py.detach(|| crate::control::lqr::solve_dare(&a, &b, &q, &r))?;
    Ok(matrix(py, &x))
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("ZagiError", m.py().get_type::<ZagiError>())?;
    m.add_class::<PyAirframe>()?;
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
    Ok(())
}
