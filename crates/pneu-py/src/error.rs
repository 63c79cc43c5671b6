//! The one place where Rust errors become Python exceptions.

use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::{PyErr, create_exception};

use pneu_sim::SimError;

create_exception!(_pneu, SimulationError, PyRuntimeError, "A simulation failed (the message gives the time).");

/// `ParamError` -> `ValueError`, with the message naming the parameter and its bound.
pub fn param(e: pneu_core::ParamError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// `SimError` -> `ValueError` for invalid input, `SimulationError` for a failed run.
pub fn sim(e: SimError) -> PyErr {
    match e {
        SimError::NonFinite { .. } => SimulationError::new_err(e.to_string()),
        SimError::Io { .. } => PyOSError::new_err(e.to_string()),
        // every other variant is invalid input: a parameter, a mismatch, an infeasible
        // scenario, a malformed file, an unknown name
        other => PyValueError::new_err(other.to_string()),
    }
}

/// I/O and log-writing failures -> `OSError`.
pub fn io(e: impl std::fmt::Display) -> PyErr {
    PyOSError::new_err(e.to_string())
}

/// Invalid input that the binding itself finds (an argument's shape, an unknown choice, a
/// malformed JSON document from the package) -> `ValueError`, with `message` as given.
pub fn invalid(message: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(message.to_string())
}
