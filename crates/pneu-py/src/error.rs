//! The one place where Rust errors become Python exceptions.

use pyo3::PyErr;
use pyo3::exceptions::PyValueError;

/// `ParamError` -> `ValueError`, with the message naming the parameter and its bound.
pub fn param(e: pneu_core::ParamError) -> PyErr {
    PyValueError::new_err(e.to_string())
}
