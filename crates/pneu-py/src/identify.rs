//! Identification: logs, replays and their residuals, fit groups, plans, flow-table fits.
//! Wrappers only; the computations are `pneu_sim::identify`'s.

use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use pneu_sim::identify::log::{ColumnMap, Log};
use pneu_sim::identify::replay::{Drive, ReplayOptions, Replayer};
use pneu_sim::identify::subsets::subsets;

use crate::error;
use crate::sim::{PyTrace, bench_of, to_json};

/// The rows of a 2-D array, owned (the threads of a Jacobian take them).
fn rows_of(values: &PyReadonlyArray2<'_, f64>) -> Vec<Vec<f64>> {
    values.as_array().rows().into_iter().map(|r| r.to_vec()).collect()
}

/// Equal-length residual vectors as one array, a row each.
fn stack<'py>(py: Python<'py>, rows: Vec<Vec<f64>>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let (m, n) = (rows.len(), rows.first().map_or(0, Vec::len));
    numpy::ndarray::Array2::from_shape_vec((m, n), rows.into_iter().flatten().collect())
        .map(|a| a.into_pyarray(py))
        .map_err(|e| error::invalid(e.to_string()))
}

/// A log ready to replay on variants of one bench (`pneu_sim::identify::replay::Replayer`).
#[pyclass(name = "Replayer", frozen, module = "pneu._pneu")]
pub struct PyReplayer {
    inner: Replayer,
    issues: Vec<String>,
    issue_count: usize,
}

fn drive_of(d: Option<&str>) -> PyResult<Option<Drive>> {
    match d {
        None => Ok(None),
        Some("force") => Ok(Some(Drive::Force)),
        Some("motion") => Ok(Some(Drive::Motion)),
        Some(o) => Err(error::invalid(format!("drive = {o:?}: use \"force\" or \"motion\""))),
    }
}

#[pymethods]
impl PyReplayer {
    /// Reads the log (`path`: CSV or MCAP; or `trace`: a pneu run's) and resamples it to
    /// the bench's controller period. `columns` maps the user's column names to
    /// `"signal[:unit]"`.
    #[new]
    #[allow(clippy::too_many_arguments)] // Python keyword arguments
    #[pyo3(signature = (bench_json, path = None, trace = None, columns = None, segment_s = 0.5, drive = None, velocity_window_s = 0.004))]
    fn new(
        py: Python<'_>,
        bench_json: &str,
        path: Option<std::path::PathBuf>,
        trace: Option<PyRef<'_, PyTrace>>,
        columns: Option<Vec<(String, String)>>,
        segment_s: f64,
        drive: Option<&str>,
        velocity_window_s: f64,
    ) -> PyResult<Self> {
        let bench = bench_of(bench_json)?;
        let cols = columns.unwrap_or_default();
        let map = ColumnMap::new(cols.iter().map(|(a, b)| (a.as_str(), b.as_str()))).map_err(error::sim)?;
        let mut log = match (path, trace) {
            (Some(p), None) => Log::read(&p, &map, bench.supply.atmosphere_pa).map_err(error::sim)?,
            (None, Some(t)) => t.log(py)?,
            _ => return Err(error::invalid("give the log as path= or trace=, one of them")),
        };
        let opt = ReplayOptions { segment_s, drive: drive_of(drive)?, velocity_window_s };
        let inner = py.detach(|| Replayer::new(&bench, &mut log, opt)).map_err(error::sim)?;
        Ok(PyReplayer {
            inner,
            issues: log.issues.iter().map(|i| i.to_string()).collect(),
            issue_count: log.issue_count,
        })
    }

    /// What was wrong in the log (the first 50), and how many issues there were.
    fn issues(&self) -> (Vec<String>, usize) {
        (self.issues.clone(), self.issue_count)
    }

    /// The compared signals and their residual scales (SI).
    fn weights(&self) -> Vec<(&'static str, f64)> {
        let (n, s) = self.inner.weights();
        n.iter().copied().zip(s.iter().copied()).collect()
    }

    /// `true` when the log has the load force.
    fn has_force(&self) -> bool {
        self.inner.has_force()
    }

    /// `"force"` or `"motion"`.
    fn drive(&self) -> &'static str {
        match self.inner.drive() {
            Drive::Force => "force",
            Drive::Motion => "motion",
        }
    }

    /// The free-running segment of each sample (see `Replayer::segments`).
    fn segments<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u32>> {
        self.inner.segments().into_pyarray(py)
    }

    /// The sample period (s) of the resampled log: the bench's controller period.
    fn period_s(&self) -> f64 {
        self.inner.samples().period_s
    }

    /// Number of samples and of valid ones.
    fn samples(&self) -> (usize, usize) {
        let s = self.inner.samples();
        (s.time_s.len(), s.valid.iter().filter(|v| **v).count())
    }

    /// The weighted residuals with the numbers at `paths` set to `values`.
    fn residuals<'py>(
        &self,
        py: Python<'py>,
        paths: Vec<String>,
        values: Vec<f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let p: Vec<&str> = paths.iter().map(String::as_str).collect();
        let r = py.detach(|| self.inner.residuals(&p, &values)).map_err(error::sim)?;
        Ok(r.into_pyarray(py))
    }

    /// The residuals for each row of `values` (rows × paths), on `threads` threads: an array
    /// rows × residuals.
    fn residuals_many<'py>(
        &self,
        py: Python<'py>,
        paths: Vec<String>,
        values: PyReadonlyArray2<'py, f64>,
        threads: usize,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let p: Vec<&str> = paths.iter().map(String::as_str).collect();
        let rows = rows_of(&values);
        let out = py.detach(|| self.inner.residuals_many(&p, &rows, threads));
        stack(py, out.into_iter().collect::<Result<_, _>>().map_err(error::sim)?)
    }

    /// The replay with the numbers at `paths` set to `values`: `{"time_s", "valid",
    /// "recorded": {signal: array}, "simulated": {...}, "errors": {signal: (rms, peak)}}`.
    fn run<'py>(&self, py: Python<'py>, paths: Vec<String>, values: Vec<f64>) -> PyResult<Bound<'py, PyDict>> {
        let p: Vec<&str> = paths.iter().map(String::as_str).collect();
        let b = self.inner.bench().with_values(&p, &values).map_err(error::sim)?;
        let run = py.detach(|| self.inner.run(&b)).map_err(error::sim)?;
        let d = PyDict::new(py);
        d.set_item("time_s", run.time_s.into_pyarray(py))?;
        d.set_item("valid", run.valid)?;
        let (rec, sim, err) = (PyDict::new(py), PyDict::new(py), PyDict::new(py));
        for (i, s) in run.signals.iter().enumerate() {
            rec.set_item(*s, run.recorded[i].clone().into_pyarray(py))?;
            sim.set_item(*s, run.simulated[i].clone().into_pyarray(py))?;
            err.set_item(*s, (run.errors[i].rms, run.errors[i].peak))?;
        }
        d.set_item("recorded", rec)?;
        d.set_item("simulated", sim)?;
        d.set_item("errors", err)?;
        Ok(d)
    }

    /// The friction force balance of the log (`pneu_sim::identify::friction`).
    #[pyo3(signature = (half_window_s = 0.01))] // pneu_sim::identify::friction::HALF_WINDOW_S
    fn force_balance(&self, half_window_s: f64) -> PyResult<PyForceBalance> {
        Ok(PyForceBalance { inner: self.inner.force_balance(half_window_s).map_err(error::sim)? })
    }

    /// The bench with the numbers at `paths` set to `values`, validated, as complete TOML.
    fn bench_toml(&self, paths: Vec<String>, values: Vec<f64>) -> PyResult<String> {
        let p: Vec<&str> = paths.iter().map(String::as_str).collect();
        let b = self.inner.bench().with_values(&p, &values).map_err(error::sim)?;
        b.instantiate().map_err(error::sim)?;
        Ok(b.to_toml())
    }
}

/// A log's friction force balance (`pneu_sim::identify::friction::ForceBalance`), with the
/// same fitting interface as `Replayer`.
#[pyclass(name = "ForceBalance", frozen, module = "pneu._pneu")]
pub struct PyForceBalance {
    inner: pneu_sim::identify::friction::ForceBalance,
}

#[pymethods]
impl PyForceBalance {
    /// `[("friction_n", 1.0)]`: one signal, in newtons.
    fn weights(&self) -> Vec<(&'static str, f64)> {
        vec![("friction_n", 1.0)]
    }
    /// The residual block of each used sample.
    fn segments<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u32>> {
        self.inner.blocks.clone().into_pyarray(py)
    }
    /// `(velocity_m_s, friction_n)` of the used samples.
    fn data<'py>(&self, py: Python<'py>) -> (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>) {
        (self.inner.velocity_m_s.clone().into_pyarray(py), self.inner.friction_n.clone().into_pyarray(py))
    }
    /// The smallest speed (m/s) a used sample has.
    fn min_speed_m_s(&self) -> f64 {
        self.inner.min_speed_m_s
    }
    /// Law minus measured friction (N) with the numbers at `paths` set to `values`.
    fn residuals<'py>(
        &self,
        py: Python<'py>,
        paths: Vec<String>,
        values: Vec<f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let p: Vec<&str> = paths.iter().map(String::as_str).collect();
        Ok(self.inner.residuals(&p, &values).map_err(error::sim)?.into_pyarray(py))
    }
    /// The residuals for each row of `values` (rows × residuals); `threads` is ignored (the
    /// law is fast).
    fn residuals_many<'py>(
        &self,
        py: Python<'py>,
        paths: Vec<String>,
        values: PyReadonlyArray2<'py, f64>,
        threads: usize,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let _ = threads;
        let p: Vec<&str> = paths.iter().map(String::as_str).collect();
        let out = rows_of(&values).iter().map(|r| self.inner.residuals(&p, r)).collect::<Result<_, _>>();
        stack(py, out.map_err(error::sim)?)
    }
}

/// The parameters of the fit groups on a bench (JSON): a list of `{name, paths, start,
/// lower, upper}` as JSON.
/// The signals a log's columns may be mapped to (`pneu_sim::identify::log::SIGNALS`) and the
/// units they may be given in (`UNITS`, as text).
#[pyfunction]
fn log_signals() -> (Vec<&'static str>, &'static str) {
    (pneu_sim::identify::log::SIGNALS.to_vec(), pneu_sim::identify::log::UNITS)
}

#[pyfunction]
fn fit_parameters(bench_json: &str, groups: Vec<String>) -> PyResult<String> {
    let b = bench_of(bench_json)?;
    let g: Vec<&str> = groups.iter().map(String::as_str).collect();
    let ps = subsets(&b, &g).map_err(error::sim)?;
    let v: Vec<serde_json::Value> = ps
        .iter()
        .map(|p| {
            serde_json::json!({"name": p.name, "paths": p.paths, "start": p.start,
                "lower": p.lower, "upper": if p.upper.is_finite() { p.upper } else { f64::MAX }})
        })
        .collect();
    to_json(&v)
}

/// The excitation scenario for the fit groups on a bench (JSON), as TOML.
#[pyfunction]
fn identify_plan(bench_json: &str, groups: Vec<String>) -> PyResult<String> {
    let b = bench_of(bench_json)?;
    let g: Vec<&str> = groups.iter().map(String::as_str).collect();
    Ok(pneu_sim::identify::plan::plan(&b, &g).map_err(error::sim)?.to_toml())
}

/// A measured valve characterisation (`path`, CSV) projected onto a valid flow table:
/// `(FlowTable, report_json)`; the report has `measurements`, `max_move_kg_s`,
/// `rms_move_kg_s`, `moved_cells` and per cell `moves` `[p, u, measured, projected]`.
#[pyfunction]
#[pyo3(signature = (path, columns = None, neutral_voltage_v = 5.0, atmosphere_pa = 101_325.0))]
fn fit_flow_table(
    path: std::path::PathBuf,
    columns: Option<Vec<(String, String)>>,
    neutral_voltage_v: f64,
    atmosphere_pa: f64,
) -> PyResult<(crate::flow::PyFlowTable, String)> {
    let text = pneu_sim::files::read_text_at_most(&path, pneu_sim::files::MAX_TEXT_BYTES, "a flow table")
        .map_err(error::sim)?;
    let cols = columns.unwrap_or_default();
    let c: Vec<(&str, &str)> = cols.iter().map(|(a, b)| (a.as_str(), b.as_str())).collect();
    let pr = pneu_sim::identify::flow_fit::fit_flow_table(&text, &path, &c, neutral_voltage_v, atmosphere_pa)
        .map_err(error::sim)?;
    let report = serde_json::json!({
        "measurements": pr.measurements, "max_move_kg_s": pr.max_move_kg_s, "rms_move_kg_s": pr.rms_move_kg_s,
        "moved_cells": pr.moved_cells, "cells": pr.moves.len(),
        "moves": pr.moves.iter().map(|m| [m.0, m.1, m.2, m.3]).collect::<Vec<_>>(),
    });
    Ok((crate::flow::PyFlowTable(pr.table), report.to_string()))
}

/// A flow-table CSV in any column order and delimiter (`path`), validated as it is:
/// `(FlowTable, [file column of the pressure, the voltage, the mass flow])`.
#[pyfunction]
#[pyo3(signature = (path, columns = None, neutral_voltage_v = 5.0, atmosphere_pa = 101_325.0))]
fn read_flow_table(
    path: std::path::PathBuf,
    columns: Option<Vec<(String, String)>>,
    neutral_voltage_v: f64,
    atmosphere_pa: f64,
) -> PyResult<(crate::flow::PyFlowTable, [String; 3])> {
    let text = pneu_sim::files::read_text_at_most(&path, pneu_sim::files::MAX_TEXT_BYTES, "a flow table")
        .map_err(error::sim)?;
    let cols = columns.unwrap_or_default();
    let c: Vec<(&str, &str)> = cols.iter().map(|(a, b)| (a.as_str(), b.as_str())).collect();
    let (t, m) = pneu_sim::identify::flow_fit::read_flow_table(&text, &path, &c, neutral_voltage_v, atmosphere_pa)
        .map_err(error::sim)?;
    Ok((crate::flow::PyFlowTable(t), m.matched))
}

/// The fit groups' names.
#[pyfunction]
fn fit_groups() -> Vec<&'static str> {
    pneu_sim::identify::subsets::SUBSETS.to_vec()
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyReplayer>()?;
    m.add_class::<PyForceBalance>()?;
    m.add_function(wrap_pyfunction!(log_signals, m)?)?;
    m.add_function(wrap_pyfunction!(fit_parameters, m)?)?;
    m.add_function(wrap_pyfunction!(identify_plan, m)?)?;
    m.add_function(wrap_pyfunction!(fit_groups, m)?)?;
    m.add_function(wrap_pyfunction!(fit_flow_table, m)?)?;
    m.add_function(wrap_pyfunction!(read_flow_table, m)?)?;
    Ok(())
}
