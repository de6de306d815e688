//! `zagi.Airframe`: the shipped airframes by name, a user's TOML file, field overrides.

use std::path::PathBuf;

use pyo3::prelude::*;
use pyo3::types::PyDict;

use super::{guard, plain_value, py_value};
use crate::dynamics::params::{airframe_names, Airframe};
use crate::error::Error;

/// Airframe parameters (SI units, radians): a shipped airframe by name, the Zagi by default.
#[pyclass(name = "Airframe", module = "zagi._core", frozen)]
#[derive(Clone)]
pub struct PyAirframe {
    pub(crate) inner: Airframe,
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
                overrides.push((field.clone(), plain_value(&format!("airframe.{field}"), &value)?));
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

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyAirframe>()?;
    m.add("AIRFRAMES", pyo3::types::PyTuple::new(m.py(), airframe_names())?)?;
    Ok(())
}
