//! Python bindings of pneu: the `pneu._pneu` extension module. Thin wrappers and error mapping
//! only; every computation lives in `pneu-core` and `pneu-sim`.
#![allow(missing_docs)] // pyo3 macros generate undocumented items; the .pyi carries the docs

mod batch;
mod control;
mod error;
mod external;
mod flow;
mod fmu;
mod identify;
mod params;
mod sim;
mod tuning;

use pyo3::prelude::*;

/// The `pneu._pneu` extension module.
#[pymodule]
fn _pneu(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    tuning::register(m)?;
    sim::register(m)?;
    control::register(m)?;
    batch::register(m)?;
    flow::register(m)?;
    identify::register(m)?;
    external::register(m)?;
    fmu::register(m)?;
    m.add_function(wrap_pyfunction!(params::default_params, m)?)?;
    Ok(())
}
