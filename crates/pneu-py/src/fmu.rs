//! FMU export and the scenario's inputs for an FMU master: wrappers over `pneu-fmu` and
//! `pneu_sim::run::drive`.

use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::error;
use crate::sim::{PyBuiltBench, PyParsedScenario};

/// The FMU library (`crates/pneu-fmi`), built by this crate's build script when the
/// `fmu-binary` feature is on (the Python package's build turns it on).
#[cfg(feature = "fmu-binary")]
const BINARY: Option<&[u8]> = Some(include_bytes!(concat!(env!("OUT_DIR"), "/pneu_fmu.so")));
#[cfg(not(feature = "fmu-binary"))]
const BINARY: Option<&[u8]> = None;

/// Whether this build carries the FMU library.
#[pyfunction]
fn fmu_binary_available() -> bool {
    BINARY.is_some()
}

/// Writes the FMU `kind` ("bench" or "controller") of `bench` to `path`, a bench FMU
/// carrying the imposed motion of `motion` if given; dated `date`.
#[pyfunction]
#[pyo3(signature = (bench, path, kind, date, motion = None))]
fn export_fmu(
    py: Python<'_>,
    bench: &PyBuiltBench,
    path: &str,
    kind: &str,
    date: &str,
    motion: Option<&PyParsedScenario>,
) -> PyResult<()> {
    let binary = BINARY.ok_or_else(|| {
        error::invalid("this build of pneu carries no FMU library: install the package with pip (pip install .)")
    })?;
    let k = pneu_fmu::variables::Kind::named(kind)
        .ok_or_else(|| error::invalid(format!("kind = {kind:?}: \"bench\" or \"controller\"")))?;
    let m = match motion {
        None => None,
        Some(s) => Some(
            s.scenario
                .motion
                .clone()
                .ok_or_else(|| error::invalid(format!("scenario {} has no [motion] to carry", s.scenario.name)))?,
        ),
    };
    let b = &bench.bench;
    py.detach(|| {
        let c = pneu_fmu::archive::contents(k, b, m)?;
        pneu_fmu::archive::export(&c, binary, date, std::path::Path::new(path))
    })
    .map_err(error::invalid)
}

/// The scenario's inputs at every controller sample: `(time_s, {name: array})`.
#[pyfunction]
fn scenario_inputs<'py>(
    py: Python<'py>,
    scenario: &PyParsedScenario,
    bench: &PyBuiltBench,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyDict>)> {
    let (t, cols) = pneu_sim::run::drive::inputs(&bench.bench, &scenario.scenario).map_err(error::sim)?;
    let d = PyDict::new(py);
    for (name, c) in pneu_sim::run::drive::INPUT_NAMES.iter().zip(cols) {
        d.set_item(name, c.into_pyarray(py))?;
    }
    Ok((t.into_pyarray(py).into_any(), d))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(fmu_binary_available, m)?)?;
    m.add_function(wrap_pyfunction!(export_fmu, m)?)?;
    m.add_function(wrap_pyfunction!(scenario_inputs, m)?)?;
    Ok(())
}
