//! The simulator: scenario runs and their traces. Wrappers only; the runs are `pneu_sim`'s.

use numpy::{IntoPyArray, PyArray1, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use pneu_sim::bench::{Abry16Bench, Zheng16Bench, to_toml};
use pneu_sim::record::csv::save_columns_csv;
use pneu_sim::record::mcap::save_columns_mcap;
use pneu_sim::record::{Signal, Trace};
use pneu_sim::reproduce::{SCENARIOS, run};

use crate::error;

/// A recorded run: named signal columns, one row per controller sample. The columns were
/// moved out of Rust into numpy arrays without a copy; the logs are written from them.
#[pyclass(name = "Trace", frozen, module = "pneu._pneu")]
pub struct PyTrace {
    signals: Vec<Signal>,
    time: Py<PyArray1<f64>>,
    columns: Vec<Py<PyArray1<f64>>>,
}

impl PyTrace {
    /// Moves every column of `trace` into a numpy array (no copy).
    pub fn new(py: Python<'_>, trace: Trace) -> Self {
        let (time, signals, columns) = trace.into_columns();
        PyTrace {
            signals,
            time: time.into_pyarray(py).unbind(),
            columns: columns.into_iter().map(|c| c.into_pyarray(py).unbind()).collect(),
        }
    }

    /// Runs `f` over read-only views of the columns.
    fn with_columns<R>(&self, py: Python<'_>, f: impl FnOnce(&[f64], &[&[f64]]) -> R) -> PyResult<R> {
        let time = self.time.bind(py).readonly();
        let cols: Vec<_> = self.columns.iter().map(|c| c.bind(py).readonly()).collect();
        let t = time.as_slice().map_err(|e| PyValueError::new_err(e.to_string()))?;
        let slices: Vec<&[f64]> = cols
            .iter()
            .map(|c| c.as_slice())
            .collect::<Result<_, _>>()
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok(f(t, &slices))
    }
}

#[pymethods]
impl PyTrace {
    /// Signal names in column order (without `time_s`).
    fn names(&self) -> Vec<&'static str> {
        self.signals.iter().map(|s| s.name).collect()
    }
    /// Signal groups in column order.
    fn groups(&self) -> Vec<&'static str> {
        self.signals.iter().map(|s| s.group).collect()
    }
    /// `{"time_s": array, name: array, ...}`: the float64 arrays themselves (not copies).
    fn arrays<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("time_s", self.time.bind(py))?;
        for (s, c) in self.signals.iter().zip(&self.columns) {
            d.set_item(s.name, c.bind(py))?;
        }
        Ok(d)
    }
    fn __len__(&self, py: Python<'_>) -> usize {
        self.time.bind(py).len()
    }
    /// Writes the trace as MCAP (atomically).
    fn save_mcap(&self, py: Python<'_>, path: std::path::PathBuf) -> PyResult<()> {
        let signals = &self.signals;
        self.with_columns(py, |t, c| save_columns_mcap(t, signals, c, &path))?.map_err(error::io)
    }
    /// Writes the trace as CSV (atomically).
    fn save_csv(&self, py: Python<'_>, path: std::path::PathBuf) -> PyResult<()> {
        let signals = &self.signals;
        self.with_columns(py, |t, c| save_columns_csv(t, signals, c, &path))?.map_err(error::io)
    }
}

/// Names of the papers' scenarios.
#[pyfunction]
fn scenario_names() -> Vec<&'static str> {
    SCENARIOS.to_vec()
}

/// Runs one scenario on its default bench: `(summary_json, [(label, Trace), ...])`.
#[pyfunction]
fn run_scenario<'py>(py: Python<'py>, name: &str) -> PyResult<(String, Bound<'py, PyList>)> {
    let name = name.to_string();
    let report = py.detach(|| run(&name)).map_err(error::sim)?;
    let traces = PyList::empty(py);
    for (label, tr) in report.traces {
        traces.append((label, Py::new(py, PyTrace::new(py, tr))?))?;
    }
    Ok((report.summary.to_string(), traces))
}

/// Runs scenario `scenario` (`abry16_test1` ... `abry16_test5`, `zheng16_exp1`,
/// `zheng16_exp2`, `zheng16_pid`) on a bench given as TOML text; the bench kind must fit the
/// scenario. Returns the trace.
#[pyfunction]
fn simulate(py: Python<'_>, scenario: &str, bench_toml: &str) -> PyResult<PyTrace> {
    use pneu_sim::scenario::{abry16, zheng16};
    let path = std::path::Path::new("<bench>");
    let sc = scenario.to_string();
    let text = bench_toml.to_string();
    let abry = match scenario {
        "abry16_test1" => Some(abry16::test1()),
        "abry16_test2" => Some(abry16::test2()),
        "abry16_test3" => Some(abry16::test3()),
        "abry16_test4" => Some(abry16::test4()),
        "abry16_test5" => Some(abry16::test5()),
        _ => None,
    };
    let zheng = match scenario {
        "zheng16_exp1" => Some(zheng16::exp1()),
        "zheng16_exp2" => Some(zheng16::exp2()),
        "zheng16_pid" => Some(zheng16::pid()),
        _ => None,
    };
    let tr = match (abry, zheng) {
        (Some(s), _) => {
            let b: Abry16Bench = pneu_sim::bench::from_toml(&text, path)
                .map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))?;
            py.detach(|| pneu_sim::run_abry16(&b, &s)).map_err(error::sim)?
        }
        (None, Some(s)) => {
            let b: Zheng16Bench = pneu_sim::bench::from_toml(&text, path)
                .map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))?;
            py.detach(|| pneu_sim::run_zheng16(&b, &s)).map_err(error::sim)?
        }
        _ => return Err(pyo3::exceptions::PyValueError::new_err(format!("unknown scenario {sc:?}"))),
    };
    Ok(PyTrace::new(py, tr))
}

/// One point of [Abry16] test 6 (Fig. 16) on the realistic bench: `Kcl` with minimal `Bcl`
/// and a 500 N step. Returns `(dkcl_pct, trace)`.
#[pyfunction]
fn test6_point(py: Python<'_>, kcl_n_per_m: f64) -> PyResult<(f64, PyTrace)> {
    let sc = pneu_sim::scenario::abry16::test6_point(kcl_n_per_m);
    let tr = py.detach(|| pneu_sim::run_abry16(&Abry16Bench::realistic(), &sc)).map_err(error::sim)?;
    let m = pneu_sim::metrics::abry16_stiffness(&tr, &sc);
    Ok((m.first().map_or(f64::NAN, |m| m.dkcl_pct), PyTrace::new(py, tr)))
}

/// A default bench as TOML: `abry16_realistic`, `abry16_realistic_with_observer`, `abry16_ideal`, `zheng16_onoff`,
/// `zheng16_onoff_paper`, `zheng16_proportional`.
#[pyfunction]
fn bench_toml(name: &str) -> PyResult<String> {
    Ok(match name {
        "abry16_realistic" => to_toml(&Abry16Bench::realistic()),
        "abry16_realistic_with_observer" => to_toml(&Abry16Bench::realistic_with_observer()),
        "abry16_ideal" => to_toml(&Abry16Bench::ideal()),
        "zheng16_onoff" => to_toml(&Zheng16Bench::predictive()),
        "zheng16_onoff_paper" => to_toml(&Zheng16Bench::predictive_paper()),
        "zheng16_proportional" => to_toml(&Zheng16Bench::pid()),
        _ => return Err(pyo3::exceptions::PyValueError::new_err(format!("unknown bench {name:?}"))),
    })
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyTrace>()?;
    m.add_function(wrap_pyfunction!(scenario_names, m)?)?;
    m.add_function(wrap_pyfunction!(run_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(bench_toml, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(test6_point, m)?)?;
    m.add("SimulationError", m.py().get_type::<error::SimulationError>())?;
    Ok(())
}
