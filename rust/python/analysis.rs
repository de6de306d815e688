//! Trim, linearization and the Riccati solvers (`crate::analysis`, `crate::control::lqr`).

use nalgebra::DMatrix;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use super::airframe::PyAirframe;
use super::{guard, to_dict};
use crate::analysis::linearize::{Linearization, StateSpace};
use crate::analysis::model_trim::{trim_model, ModelTrim};
use crate::analysis::trim::TrimTarget;
use crate::dynamics::models::six_dof::SixDof;
use crate::dynamics::params::Airframe;
use crate::dynamics::simulator::ModelKind;
use crate::error::Error;
use crate::names::named_fields;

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

/// The `#[pymethods]` of a class whose `inner` has the matrices `a`, `b` and their names:
/// the four getters, then the class's own `methods`.
macro_rules! state_space_methods {
    ($class:ty { $($methods:tt)* }) => {
        #[pymethods]
        impl $class {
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
            $($methods)*
        }
    };
}

state_space_methods!(PyStateSpace {});

/// The 6-DoF model linearized about a trim (Euler-angle states).
#[pyclass(name = "Linearization", module = "zagi._core", frozen)]
pub struct PyLinearization {
    inner: Linearization,
}

state_space_methods!(PyLinearization {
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
        to_dict(py, &named_fields!(t; a_phi1, a_phi2, a_theta1, a_theta2, a_theta3, a_v1, a_v2, a_v3))
    }
    fn modes<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        let mut out = Vec::new();
        for m in self.inner.modes()? {
            let d = to_dict(py, &named_fields!(m; real, imag, wn, zeta))?;
            d.set_item("name", m.name)?;
            d.set_item("subsystem", m.subsystem)?;
            d.set_item("time_constant", m.time_constant)?;
            out.push(d);
        }
        Ok(out)
    }
});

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

/// The `#[pyfunction]` `$name(a, b, q, r)` of the solver `crate::control::lqr::$name`.
macro_rules! riccati_function {
    ($(#[$doc:meta])* $name:ident) => {
        $(#[$doc])*
        #[pyfunction]
        fn $name<'py>(
            py: Python<'py>,
            a: PyReadonlyArray2<'py, f64>,
            b: PyReadonlyArray2<'py, f64>,
            q: PyReadonlyArray2<'py, f64>,
            r: PyReadonlyArray2<'py, f64>,
        ) -> PyResult<Bound<'py, PyArray2<f64>>> {
            riccati(py, crate::control::lqr::$name, [("a", a), ("b", b), ("q", q), ("r", r)])
        }
    };
}

riccati_function!(
    /// Stabilizing solution X of the continuous algebraic Riccati equation
    /// AᵀX + XA − XBR⁻¹BᵀX + Q = 0.
    solve_care
);

riccati_function!(
    /// Stabilizing solution X of the discrete algebraic Riccati equation
    /// X = AᵀXA − AᵀXB(R + BᵀXB)⁻¹BᵀXA + Q.
    solve_dare
);

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyTrim>()?;
    m.add_class::<PyStateSpace>()?;
    m.add_class::<PyLinearization>()?;
    m.add_function(wrap_pyfunction!(trim_py, m)?)?;
    m.add_function(wrap_pyfunction!(linearize_trim, m)?)?;
    m.add_function(wrap_pyfunction!(solve_care, m)?)?;
    m.add_function(wrap_pyfunction!(solve_dare, m)?)?;
    Ok(())
}
