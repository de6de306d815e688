//! The Python binding `zagi._core`, the only module that names pyo3 and numpy: conversion,
//! GIL handling and error mapping only; every computation lives in the pure-Rust modules.
//! One file per domain: [`airframe`], [`flight`] (wind, gusts, the simulator), [`analysis`]
//! (trim, linearization, Riccati), [`scenario`] (the thesis' simulations, the reference
//! policy), [`task`] (one landing and its settings) and [`batch`] (the native vector env).

use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyInt, PyList, PyTuple};

use crate::error::Error;

mod airframe;
mod analysis;
mod batch;
mod flight;
mod scenario;
mod task;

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
pub(crate) fn guard<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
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

pub(crate) fn to_dict<'py>(py: Python<'py>, pairs: &[(&str, f64)]) -> PyResult<Bound<'py, PyDict>> {
    let dict = PyDict::new(py);
    for (k, v) in pairs {
        dict.set_item(*k, *v)?;
    }
    Ok(dict)
}

/// A Python value as a plain (TOML) value: str, bool, int, float, a sequence (an array) or
/// a dict (a table); anything else is an error naming `field`.
pub(crate) fn plain_value(field: &str, value: &Bound<'_, PyAny>) -> PyResult<toml::Value> {
    if let Ok(text) = value.extract::<String>() {
        return Ok(toml::Value::String(text));
    }
    if let Ok(flag) = value.cast::<PyBool>() {
        return Ok(toml::Value::Boolean(flag.is_true()));
    }
    if let Ok(int) = value.cast::<PyInt>() {
        if let Ok(i) = int.extract::<i64>() {
            return Ok(toml::Value::Integer(i));
        }
    }
    if let Ok(dict) = value.cast::<PyDict>() {
        let mut table = toml::Table::new();
        for (k, v) in dict {
            let key: String = k
                .extract()
                .map_err(|_| Error::invalid(field, format!("a dict's keys must be strings, got {k}")))?;
            table.insert(key.clone(), plain_value(&format!("{field}.{key}"), &v)?);
        }
        return Ok(toml::Value::Table(table));
    }
    if value.cast::<PyList>().is_ok() || value.cast::<PyTuple>().is_ok() {
        let items: Vec<Bound<'_, PyAny>> = value.extract()?;
        let array = items.iter().map(|v| plain_value(field, v)).collect::<PyResult<_>>()?;
        return Ok(toml::Value::Array(array));
    }
    let number: f64 = value.extract().map_err(|_| {
        let shown = value.repr().map(|r| r.to_string()).unwrap_or_default();
        Error::invalid(
            field,
            format!("must be a number, a string, a bool or a dict, got {shown}"),
        )
    })?;
    Ok(toml::Value::Float(number))
}

/// A plain value as a Python object (tables as dicts, arrays as tuples).
pub(crate) fn py_value<'py>(py: Python<'py>, value: &toml::Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match value {
        toml::Value::Table(table) => {
            let dict = PyDict::new(py);
            for (k, v) in table {
                dict.set_item(k, py_value(py, v)?)?;
            }
            dict.into_any()
        }
        toml::Value::Array(items) => {
            let items = items.iter().map(|v| py_value(py, v)).collect::<PyResult<Vec<_>>>()?;
            PyTuple::new(py, items)?.into_any()
        }
        toml::Value::String(s) => s.into_pyobject(py)?.into_any(),
        toml::Value::Float(f) => f.into_pyobject(py)?.into_any(),
        toml::Value::Integer(i) => i.into_pyobject(py)?.into_any(),
        toml::Value::Boolean(b) => b.into_pyobject(py)?.to_owned().into_any(),
        toml::Value::Datetime(d) => d.to_string().into_pyobject(py)?.into_any(),
    })
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("ZagiError", m.py().get_type::<ZagiError>())?;
    m.add("ResetNeeded", m.py().get_type::<ResetNeeded>())?;
    m.add_function(wrap_pyfunction!(_provoke_panic, m)?)?;
    airframe::register(m)?;
    flight::register(m)?;
    analysis::register(m)?;
    scenario::register(m)?;
    task::register(m)?;
    batch::register(m)?;
    Ok(())
}
