//! The simulator: scenario runs and their traces. Wrappers only; the runs are `pneu_sim`'s.

use numpy::{IntoPyArray, PyArray1, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use pneu_sim::bench::Bench;
use pneu_sim::bench::new::{NewBench, ValveChoice};
use pneu_sim::design::commission::{commented_toml, commission};
use pneu_sim::design::sizing::{Catalogue, Spec};
use pneu_sim::plant::valves::ValveDatasheet;
use pneu_sim::record::{Signal, Trace};
use pneu_sim::report::{Report, RunReport};
use pneu_sim::scenario::Scenario;
use pneu_sim::{RunOptions, catalogue, reproduce};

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
        let t = time.as_slice().map_err(|e| error::invalid(e.to_string()))?;
        let slices: Vec<&[f64]> =
            cols.iter().map(|c| c.as_slice()).collect::<Result<_, _>>().map_err(|e| error::invalid(e.to_string()))?;
        Ok(f(t, &slices))
    }

    /// Runs `f` over every `every`-th row of the columns (all of them for 0 or 1).
    fn with_rows<R>(&self, py: Python<'_>, every: usize, f: impl FnOnce(&[f64], &[&[f64]]) -> R) -> PyResult<R> {
        if every <= 1 {
            return self.with_columns(py, f);
        }
        self.with_columns(py, |t, c| {
            let pick = |x: &[f64]| x.iter().step_by(every).copied().collect::<Vec<f64>>();
            let (tt, cc): (Vec<f64>, Vec<Vec<f64>>) = (pick(t), c.iter().map(|x| pick(x)).collect());
            let refs: Vec<&[f64]> = cc.iter().map(Vec::as_slice).collect();
            f(&tt, &refs)
        })
    }
}

impl PyTrace {
    /// The trace as an identification log (its measured signals, commands and force).
    pub fn log(&self, py: Python<'_>) -> PyResult<pneu_sim::identify::log::Log> {
        let names: Vec<&str> = self.signals.iter().map(|s| s.name).collect();
        self.with_columns(py, |t, c| pneu_sim::identify::log::Log::from_columns(t, &names, c))
    }
}

#[pymethods]
impl PyTrace {
    /// A trace from `time_s` and named columns read back (a pickle); each name must be a
    /// signal pneu records, each column as long as `time_s` (`ValueError` otherwise).
    #[staticmethod]
    fn from_columns(py: Python<'_>, time_s: Vec<f64>, columns: Vec<(String, Vec<f64>)>) -> PyResult<Self> {
        let t = pneu_sim::run::signals::trace_from_columns(time_s, columns).map_err(error::sim)?;
        Ok(PyTrace::new(py, t))
    }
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
    /// Writes the trace to `path` in output format `format` (`pneu_sim::record::WRITERS`:
    /// csv, mcap, mcap-cdr, jsonl), atomically; `metadata` (e.g. `bench`, `scenario` TOML) goes where
    /// the format has room for it (MCAP's `pneu` record); `every` keeps every n-th row.
    #[pyo3(signature = (path, format, metadata = None, every = 1))]
    fn save(
        &self,
        py: Python<'_>,
        path: std::path::PathBuf,
        format: &str,
        metadata: Option<std::collections::BTreeMap<String, String>>,
        every: usize,
    ) -> PyResult<()> {
        let writer = pneu_sim::record::writer(format).map_err(error::sim)?;
        let signals = &self.signals;
        let metadata = metadata.unwrap_or_default();
        self.with_rows(py, every, |time_s, columns| {
            let cols = pneu_sim::record::Columns { time_s, signals, columns, metadata: &metadata };
            pneu_sim::record::save(writer, &cols, &path)
        })?
        .map_err(error::io)
    }
}

fn json_err(e: serde_json::Error) -> PyErr {
    error::invalid(e.to_string())
}

pub(crate) fn to_json<T: serde::Serialize>(v: &T) -> PyResult<String> {
    serde_json::to_string(v).map_err(json_err)
}

pub(crate) fn bench_of(json: &str) -> PyResult<Bench> {
    Bench::from_json(json).map_err(error::sim)
}

/// A bench parsed and built once (`pneu.Bench` keeps one for the document it was made from,
/// so a run does not parse or build it again).
#[pyclass(name = "BuiltBench", frozen, module = "pneu._pneu")]
pub struct PyBuiltBench {
    pub(crate) bench: Bench,
    instance: pneu_sim::bench::Instance,
}

#[pymethods]
impl PyBuiltBench {
    /// Parses and builds a bench from its JSON document.
    #[new]
    fn new(py: Python<'_>, json: &str) -> PyResult<Self> {
        let bench = bench_of(json)?;
        let instance = py.detach(|| bench.instantiate()).map_err(error::sim)?;
        Ok(PyBuiltBench { bench, instance })
    }

    /// The bench as JSON.
    fn json(&self) -> PyResult<String> {
        to_json(&self.bench)
    }

    /// The bench as complete TOML.
    fn to_toml(&self) -> String {
        self.bench.to_toml()
    }

    /// The controller this bench builds, as the parts its Python class takes: `(kind,
    /// params_json, table)`, `kind` one of `backstepping` (ideal flow sources, no table),
    /// `servo` (with the table), `single_valve` (one 5/3 valve's table) or `predictive`;
    /// `table` is `(pressures_pa, voltages_v, flows_kg_s, neutral_voltage_v)` or `None`.
    #[allow(clippy::type_complexity)]
    fn controller_parts(&self) -> PyResult<(&'static str, String, Option<(Vec<f64>, Vec<f64>, Vec<f64>, f64)>)> {
        use pneu_sim::bench::controller::Built;
        let table = |t: &pneu_core::flow::FlowTable<f64, Vec<f64>>| {
            Some((t.pressures_pa().to_vec(), t.voltages_v().to_vec(), t.flows_kg_s().to_vec(), t.neutral_voltage_v()))
        };
        Ok(match &self.instance.controller {
            Built::Law(c) => ("backstepping", to_json(&c.params())?, None),
            Built::Servo(c) => ("servo", to_json(&c.law().params())?, table(c.table())),
            Built::SingleValve(c) => ("single_valve", to_json(&c.law().params())?, table(c.table())),
            Built::Predictive(c) => ("predictive", to_json(c.params())?, None),
            _ => {
                return Err(error::invalid(format!(
                    "bench {}: its controller {} has no Python class; Bench.build_controller() gives the \
                     backstepping (servovalves, one 5/3 valve, ideal valves) and predictive controllers",
                    self.bench.name,
                    self.bench.controller.name()
                )));
            }
        })
    }
}

/// A scenario parsed once (`pneu.Scenario` keeps one, as `pneu.Bench` keeps a built bench).
#[pyclass(name = "ParsedScenario", frozen, module = "pneu._pneu")]
pub struct PyParsedScenario {
    pub(crate) scenario: Scenario,
}

#[pymethods]
impl PyParsedScenario {
    /// Parses a scenario from its JSON document.
    #[new]
    fn new(json: &str) -> PyResult<Self> {
        Ok(PyParsedScenario { scenario: scenario_of(json)? })
    }

    /// The scenario as JSON.
    fn json(&self) -> PyResult<String> {
        to_json(&self.scenario)
    }

    /// The scenario as TOML.
    fn to_toml(&self) -> String {
        self.scenario.to_toml()
    }
}

/// The field of a bench or scenario document (`kind`: `bench` or `scenario`) that does not
/// parse, as `(dotted path, message)`, or `None` when the document parses (its values are
/// checked later, when it is built).
#[pyfunction]
fn document_field_error(kind: &str, json: &str) -> PyResult<Option<(String, String)>> {
    use pneu_sim::files::parse_json_at;
    Ok(match kind {
        "bench" => parse_json_at::<Bench>(json).err(),
        "scenario" => parse_json_at::<Scenario>(json).err(),
        _ => return Err(error::invalid(format!("document kind {kind:?}: give bench or scenario"))),
    })
}

/// The valve choices of `pneu bench new --valve`.
#[pyfunction]
fn bench_new_valves() -> Vec<&'static str> {
    ValveChoice::NAMES.to_vec()
}

/// `(parsed, built)` benches in this process so far (`pneu_sim::bench::counts`).
#[pyfunction]
fn bench_counts() -> (usize, usize) {
    pneu_sim::bench::counts()
}

fn scenario_of(json: &str) -> PyResult<Scenario> {
    Scenario::from_json(json).map_err(error::sim)
}

/// The unit a signal name's suffix declares (`position_m` -> `m`), or `""`.
#[pyfunction]
fn unit_of(name: &str) -> &'static str {
    pneu_sim::record::trace::unit_of(name)
}

/// Names of the `pneu reproduce` entries (the papers' tables), in report order.
#[pyfunction]
fn scenario_names() -> Vec<String> {
    reproduce::names()
}

/// Names of the shipped benches.
#[pyfunction]
fn bench_names() -> Vec<&'static str> {
    catalogue::BENCHES.iter().map(|(n, _)| *n).collect()
}

/// Names of the shipped scenarios.
#[pyfunction]
fn shipped_scenario_names() -> Vec<&'static str> {
    catalogue::SCENARIOS.iter().map(|(n, _)| *n).collect()
}

/// Runs one `pneu reproduce` entry: `(report_json, [(label, Trace), ...])`.
#[pyfunction]
fn run_scenario<'py>(py: Python<'py>, name: &str) -> PyResult<(String, Bound<'py, PyList>)> {
    let name = name.to_string();
    let (report, traces) = py.detach(|| reproduce::reproduce(&name)).map_err(error::sim)?;
    let list = PyList::empty(py);
    for (label, tr) in traces {
        list.append((label, Py::new(py, PyTrace::new(py, tr))?))?;
    }
    Ok((report.to_json(), list))
}

/// The bench `pneu reproduce` runs a shipped scenario on first, if any.
#[pyfunction]
fn default_bench(scenario: &str) -> Option<String> {
    reproduce::default_bench(scenario)
}

/// A shipped bench's TOML text.
#[pyfunction]
fn bench_toml(name: &str) -> PyResult<String> {
    catalogue::bench_text(name).map(str::to_string).map_err(error::sim)
}

/// A shipped scenario's TOML text.
#[pyfunction]
fn scenario_toml(name: &str) -> PyResult<String> {
    catalogue::scenario_text(name).map(str::to_string).map_err(error::sim)
}

fn built(
    py: Python<'_>,
    (bench, instance): (Bench, pneu_sim::bench::Instance),
) -> PyResult<(String, Py<PyBuiltBench>)> {
    Ok((to_json(&bench)?, Py::new(py, PyBuiltBench { bench, instance })?))
}

fn parsed(py: Python<'_>, scenario: Scenario) -> PyResult<(String, Py<PyParsedScenario>)> {
    Ok((to_json(&scenario)?, Py::new(py, PyParsedScenario { scenario })?))
}

/// A bench given by a shipped name or a `.toml` path: `(json, BuiltBench)`, parsed and built
/// once.
#[pyfunction]
fn load_bench(py: Python<'_>, name_or_path: &str) -> PyResult<(String, Py<PyBuiltBench>)> {
    built(py, catalogue::bench_or_file_built(name_or_path).map_err(error::sim)?)
}

/// A scenario given by a shipped name or a `.toml` path: `(json, ParsedScenario)`.
#[pyfunction]
fn load_scenario(py: Python<'_>, name_or_path: &str) -> PyResult<(String, Py<PyParsedScenario>)> {
    parsed(py, catalogue::scenario_or_file(name_or_path).map_err(error::sim)?)
}

/// Parses bench TOML text (`path` labels errors and anchors `extends`): `(json, BuiltBench)`.
#[pyfunction]
fn bench_from_toml(py: Python<'_>, text: &str, path: &str) -> PyResult<(String, Py<PyBuiltBench>)> {
    built(py, Bench::from_toml_built(text, std::path::Path::new(path)).map_err(error::sim)?)
}

/// Parses scenario TOML text: `(json, ParsedScenario)`.
#[pyfunction]
fn scenario_from_toml(py: Python<'_>, text: &str, path: &str) -> PyResult<(String, Py<PyParsedScenario>)> {
    parsed(py, Scenario::from_toml(text, std::path::Path::new(path)).map_err(error::sim)?)
}

/// A bench (JSON) as complete TOML.
#[pyfunction]
fn bench_to_toml(json: &str) -> PyResult<String> {
    Ok(bench_of(json)?.to_toml())
}

/// A scenario (JSON) as TOML.
#[pyfunction]
fn scenario_to_toml(json: &str) -> PyResult<String> {
    Ok(scenario_of(json)?.to_toml())
}

/// Validates a bench (JSON) and returns `(summary_json, summary_text)`.
#[pyfunction]
fn bench_check(json: &str) -> PyResult<(String, String)> {
    let s = bench_of(json)?.summary().map_err(error::sim)?;
    Ok((to_json(&s)?, s.render()))
}

/// A complete bench for a user's cylinder (`pneu bench new`), commissioned on its own design
/// map (`pneu_sim::design::commission`): `(toml_with_comments, commissioning_text,
/// commissioning_json)`. `datasheet_json` is the valves' `[valves.datasheet]` as JSON,
/// `tubes_json` the `[tubes]` table, `regulator_json` the `[supply.regulator]` table.
#[pyfunction]
#[pyo3(signature = (bore_m, rod_m, stroke_m, mass_kg, supply_pa, valve = "servovalves", through_rod = false, name = "", datasheet_json = None, tubes_json = None, regulator_json = None))]
#[allow(clippy::too_many_arguments)]
fn bench_new(
    py: Python<'_>,
    bore_m: f64,
    rod_m: f64,
    stroke_m: f64,
    mass_kg: f64,
    supply_pa: f64,
    valve: &str,
    through_rod: bool,
    name: &str,
    datasheet_json: Option<&str>,
    tubes_json: Option<&str>,
    regulator_json: Option<&str>,
) -> PyResult<(String, String, String)> {
    let valve = ValveChoice::named(valve).map_err(error::sim)?;
    let datasheet = datasheet_json.map(ValveDatasheet::from_json).transpose().map_err(error::sim)?;
    let tubes = tubes_json.map(pneu_sim::plant::tube::TubeSpec::from_json).transpose().map_err(error::sim)?;
    let regulator =
        regulator_json.map(pneu_sim::plant::regulator::RegulatorSpec::from_json).transpose().map_err(error::sim)?;
    let mut b =
        NewBench { bore_m, rod_m, stroke_m, mass_kg, supply_pa, valve, through_rod, datasheet, tubes, regulator }
            .bench()
            .map_err(error::sim)?;
    b.name = name.to_string();
    let c = py.detach(|| commission(&mut b, None)).map_err(error::sim)?;
    Ok((commented_toml(&b, &c), c.render(), to_json(&c)?))
}

/// The scenario, bench and options of `measure` (a study's run: a new document each time).
fn run_args(
    scenario_json: &str,
    bench_json: &str,
    allow_infeasible: bool,
    kcl: Option<f64>,
    bcl: Option<f64>,
) -> PyResult<(Scenario, Bench, RunOptions)> {
    let opt = RunOptions { allow_infeasible, tuning: kcl.map(|k| (k, bcl)), ..RunOptions::default() };
    Ok((scenario_of(scenario_json)?, bench_of(bench_json)?, opt))
}

/// Runs a parsed scenario on a built bench: `(report_json, Trace)`. `kcl`/`bcl` replace the
/// scenario's tuning schedule (`bcl = None`: the (43) minimum). Neither is parsed or built
/// again.
#[pyfunction]
#[pyo3(signature = (scenario, bench, allow_infeasible = false, kcl = None, bcl = None))]
fn simulate(
    py: Python<'_>,
    scenario: &PyParsedScenario,
    bench: &PyBuiltBench,
    allow_infeasible: bool,
    kcl: Option<f64>,
    bcl: Option<f64>,
) -> PyResult<(String, PyTrace)> {
    let opt = RunOptions { allow_infeasible, tuning: kcl.map(|k| (k, bcl)), ..RunOptions::default() };
    let (sc, b) = (&scenario.scenario, &bench.bench);
    let out = py.detach(|| pneu_sim::run_built(b, bench.instance.clone(), sc, &opt)).map_err(error::sim)?;
    let rr = RunReport::of(&sc.name, "", b, sc, &out.trace, out.notes).map_err(error::sim)?;
    let mut report = Report::new(&sc.name, sc, Default::default());
    report.runs.push(rr);
    Ok((report.to_json(), PyTrace::new(py, out.trace)))
}

/// Runs a parsed scenario on a built bench streamed to its logs, with memory bounded
/// whatever the duration (`pneu_sim::run::logged`): `logs` are `(path, format, every)`, each
/// log getting every n-th row, or about `log_rate_hz` rows a second when given;
/// `metadata` goes where a format has room for it. Returns `(report_json, preview, rows,
/// kept_rows)`: the preview holds every row of a run of up to `PREVIEW_ROWS` rows, every n-th
/// of a longer one.
#[pyfunction]
#[pyo3(signature = (scenario, bench, logs, metadata = None, log_rate_hz = None, allow_infeasible = false, kcl = None, bcl = None))]
#[allow(clippy::too_many_arguments)]
fn simulate_logged(
    py: Python<'_>,
    scenario: &PyParsedScenario,
    bench: &PyBuiltBench,
    logs: Vec<(std::path::PathBuf, String, usize)>,
    metadata: Option<std::collections::BTreeMap<String, String>>,
    log_rate_hz: Option<f64>,
    allow_infeasible: bool,
    kcl: Option<f64>,
    bcl: Option<f64>,
) -> PyResult<(String, PyTrace, usize, usize)> {
    use pneu_sim::run::logged::{Every, Log, logged_built};
    let opt = RunOptions { allow_infeasible, tuning: kcl.map(|k| (k, bcl)), ..RunOptions::default() };
    let (sc, b) = (&scenario.scenario, &bench.bench);
    let logs: Vec<Log<'_>> = logs
        .iter()
        .map(|(path, format, every)| {
            let every = log_rate_hz.map_or(Every::Rows(*every), Every::RateHz);
            Ok(Log { format: pneu_sim::record::writer(format)?, path, every })
        })
        .collect::<Result<_, pneu_sim::SimError>>()
        .map_err(error::sim)?;
    let metadata = metadata.unwrap_or_default();
    let out = py.detach(|| logged_built(b, bench.instance.clone(), sc, &opt, &logs, &metadata)).map_err(error::sim)?;
    let mut report = Report::new(&sc.name, sc, Default::default());
    report.runs.push(out.report);
    Ok((report.to_json(), PyTrace::new(py, out.preview), out.rows, out.kept_rows))
}

/// Runs a parsed scenario on a built bench with the bench's controller on the emulated
/// Cortex-M4F (the firmware's `pil` image `elf` under QEMU) and the same `f32` controller on
/// the host (`pneu_pil::run::run`): `(report_json, Trace, difference, instructions, verdict,
/// wall_s)`.
/// The report and the trace are the target's run; `difference` is `None` when the two traces
/// are identical, else `(sample, time_s, signal)` of the first difference; `instructions`
/// is the mean and the largest per step on the target, `verdict` the comparison in words
/// (ending in `MATCH` or `MISMATCH`). `uart` takes QEMU's UART in place of
/// the semihosting pipes.
#[pyfunction]
#[pyo3(signature = (elf, scenario, bench, uart = false, allow_infeasible = false, kcl = None, bcl = None, timeout_s = 10.0))]
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
fn simulate_pil(
    py: Python<'_>,
    elf: std::path::PathBuf,
    scenario: &PyParsedScenario,
    bench: &PyBuiltBench,
    uart: bool,
    allow_infeasible: bool,
    kcl: Option<f64>,
    bcl: Option<f64>,
    timeout_s: f64,
) -> PyResult<(String, PyTrace, Option<(usize, f64, String)>, (u64, u32), String, f64)> {
    use pneu_pil::run::{Link, run};
    let opt = RunOptions { allow_infeasible, tuning: kcl.map(|k| (k, bcl)), ..RunOptions::default() };
    if !(timeout_s.is_finite() && timeout_s > 0.0 && timeout_s <= 3600.0) {
        return Err(error::invalid(format!("timeout_s = {timeout_s} must be in (0, 3600] s")));
    }
    let (sc, b) = (&scenario.scenario, &bench.bench);
    let link = if uart { Link::Uart } else { Link::Pipes };
    let timeout = std::time::Duration::from_secs_f64(timeout_s);
    let out = py
        .detach(|| run(&elf, b, sc, &opt, link, timeout).map_err(|e| e.to_string()))
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(format!("processor in the loop: {e}")))?;
    let rr = RunReport::of(&sc.name, "", b, sc, &out.target, Vec::new()).map_err(error::sim)?;
    let mut report = Report::new(&sc.name, sc, Default::default());
    report.runs.push(rr);
    let (instructions, verdict) = (out.instructions_mean_max(), out.verdict());
    Ok((report.to_json(), PyTrace::new(py, out.target), out.difference, instructions, verdict, out.wall_s))
}

/// The n of every n-th row that gives about `rate_hz` rows a second from rows `period_s`
/// apart (`pneu_sim::run::logged::every_for`).
#[pyfunction]
fn log_every(period_s: f64, rate_hz: f64) -> usize {
    pneu_sim::run::logged::every_for(period_s, rate_hz)
}

/// Runs a parsed scenario on a built bench with a Python object as the controller
/// (`pneu.loop`'s protocol): `(report_json, Trace, stopped, error)`. `stopped` is `None`, or
/// `(sample, time_s, reason)` where the controller failed and the run stopped (the trace
/// holds the samples before it); `error` is the Python exception it raised, if any.
#[pyfunction]
#[pyo3(signature = (scenario, bench, controller, allow_infeasible = false, kcl = None, bcl = None))]
#[allow(clippy::type_complexity)]
fn simulate_with(
    py: Python<'_>,
    scenario: &PyParsedScenario,
    bench: &PyBuiltBench,
    controller: Bound<'_, PyAny>,
    allow_infeasible: bool,
    kcl: Option<f64>,
    bcl: Option<f64>,
) -> PyResult<(String, PyTrace, Option<(usize, f64, String)>, Option<PyErr>)> {
    let opt = RunOptions { allow_infeasible, tuning: kcl.map(|k| (k, bcl)), ..RunOptions::default() };
    let (sc, b) = (&scenario.scenario, &bench.bench);
    let mut ctl = crate::external::PyController::new(controller)?;
    let out = pneu_sim::run::run_external(b, sc, &opt, &mut ctl).map_err(error::sim)?;
    let rr = RunReport::of_run(&sc.name, "", b, sc, &out).map_err(error::sim)?;
    let mut report = Report::new(&sc.name, sc, Default::default());
    report.runs.push(rr);
    let stopped = out.stopped.map(|s| (s.sample, s.time_s, s.reason));
    Ok((report.to_json(), PyTrace::new(py, out.trace), stopped, ctl.error.take()))
}

/// `measure` with a Python controller: `(report_json, stopped)`, `stopped` the reason a
/// failed controller stopped the run (the report warns of it too).
#[pyfunction]
#[pyo3(signature = (scenario_json, bench_json, controller, allow_infeasible = false, kcl = None, bcl = None))]
fn measure_with(
    scenario_json: &str,
    bench_json: &str,
    controller: Bound<'_, PyAny>,
    allow_infeasible: bool,
    kcl: Option<f64>,
    bcl: Option<f64>,
) -> PyResult<(String, Option<String>)> {
    let (sc, b, opt) = run_args(scenario_json, bench_json, allow_infeasible, kcl, bcl)?;
    let mut ctl = crate::external::PyController::new(controller)?;
    let out = pneu_sim::run::run_external(&b, &sc, &opt, &mut ctl).map_err(error::sim)?;
    let r = RunReport::of_run(&sc.name, "", &b, &sc, &out).map_err(error::sim)?;
    Ok((to_json(&r)?, out.stopped.map(|s| s.to_string())))
}

/// Runs a scenario (JSON) on a bench (JSON) and returns only its report (JSON), the trace
/// dropped once measured: one run of a study. Arguments as for `simulate`.
#[pyfunction]
#[pyo3(signature = (scenario_json, bench_json, allow_infeasible = false, kcl = None, bcl = None))]
fn measure(
    py: Python<'_>,
    scenario_json: &str,
    bench_json: &str,
    allow_infeasible: bool,
    kcl: Option<f64>,
    bcl: Option<f64>,
) -> PyResult<String> {
    let (sc, b, opt) = run_args(scenario_json, bench_json, allow_infeasible, kcl, bcl)?;
    let r = py.detach(|| pneu_sim::report::measure(&b, &sc, &opt)).map_err(error::sim)?;
    to_json(&r)
}

/// The loop of a bench (JSON) linearised at `(kcl, bcl)` (N/m, N·s/m; `bcl = None`: the (43)
/// minimum) about rest position `position_m`, dry friction `"small_signal"` or `"removed"`,
/// with the loop broken at the valve command: `pneu_sim::design::linear::Linearisation` as
/// JSON.
#[pyfunction]
#[pyo3(signature = (bench_json, kcl, bcl = None, dry_friction = "small_signal", position_m = 0.0))]
fn linear_loop(
    py: Python<'_>,
    bench_json: &str,
    kcl: f64,
    bcl: Option<f64>,
    dry_friction: &str,
    position_m: f64,
) -> PyResult<String> {
    use pneu_sim::design::linear::{DryFriction, LinearOptions, linearise};
    let df = match dry_friction {
        "small_signal" => DryFriction::SmallSignal,
        "removed" => DryFriction::Removed,
        other => {
            return Err(pyo3::exceptions::PyValueError::new_err(format!(
                "dry_friction = {other:?}: choose \"small_signal\" or \"removed\""
            )));
        }
    };
    let b = bench_of(bench_json)?;
    let opt = LinearOptions { dry_friction: df, position_m, open_loop: true, ..LinearOptions::default() };
    let l = py.detach(|| linearise(&b, &[(kcl, bcl)], &opt)).map_err(error::sim)?;
    to_json(&l[0])
}

/// `pneu tune BENCH`: the `Bcl` per `Kcl` (N/m) for an external-force step `force_n` (N)
/// and an allowed overshoot (%), verified on the bench (JSON), with the limit that binds
/// where none meets it: `pneu_sim::design::tune::TuneRow`s as JSON.
#[pyfunction]
fn tune_bench(py: Python<'_>, bench_json: &str, kcl: Vec<f64>, force_n: f64, overshoot_pct: f64) -> PyResult<String> {
    use pneu_sim::design::tune::{TuneSpec, tune};
    let b = bench_of(bench_json)?;
    let spec = TuneSpec { kcl_n_per_m: kcl, force_n, overshoot_pct };
    let rows = py.detach(|| tune(&b, &spec)).map_err(error::sim)?;
    to_json(&rows)
}

/// The design map of a bench (JSON) over `kcl` (N/m) and `bcl_factors` (multiples of the
/// (43) minimum), with its probe; `None` takes the bench's defaults
/// (`pneu_sim::design::map::design_map_for_bench`). `progress(done, total)` is
/// called as probe runs finish. Returns the map as JSON.
#[pyfunction]
#[pyo3(signature = (bench_json, kcl = None, bcl_factors = None, probe_force_n = None, probe_s = None, progress = None))]
#[allow(clippy::too_many_arguments)]
fn design_map(
    py: Python<'_>,
    bench_json: &str,
    kcl: Option<Vec<f64>>,
    bcl_factors: Option<Vec<f64>>,
    probe_force_n: Option<f64>,
    probe_s: Option<f64>,
    progress: Option<Py<PyAny>>,
) -> PyResult<String> {
    let b = bench_of(bench_json)?;
    // a progress callback's own errors are not the map's: they are dropped
    let report = |done: usize, total: usize| {
        if let Some(cb) = &progress {
            Python::attach(|py| {
                let _ = cb.call1(py, (done, total));
            });
        }
    };
    let map = py
        .detach(|| pneu_sim::design::map::design_map_for_bench(&b, kcl, bcl_factors, probe_force_n, probe_s, &report))
        .map_err(error::sim)?;
    to_json(&map)
}

/// Writes `text` to `path` atomically: a temporary `.NAME.pneu-tmp.PID`, then a rename; the
/// temporary is removed on failure, and stale ones of killed writers first.
#[pyfunction]
fn write_text(path: std::path::PathBuf, text: &str) -> PyResult<()> {
    pneu_sim::record::write_text_atomic(&path, text).map_err(error::io)
}

/// The \[Zheng16\] spring region of a bench (JSON) at `n` equilibria, as JSON.
#[pyfunction]
#[pyo3(signature = (bench_json, n = 21))]
fn spring_region(bench_json: &str, n: usize) -> PyResult<String> {
    let b = bench_of(bench_json)?;
    to_json(&pneu_sim::design::spring::spring_region(&b, n).map_err(error::sim)?)
}

/// Sizing (JSON specification): the shipped catalogue, plus the entries of the TOML file
/// `catalogue` if given; returns the candidates, best margin first, as JSON.
#[pyfunction]
#[pyo3(signature = (spec_json, catalogue = None))]
fn size(py: Python<'_>, spec_json: &str, catalogue: Option<&str>) -> PyResult<String> {
    let spec: Spec = serde_json::from_str(spec_json).map_err(|e| error::invalid(format!("specification: {e}")))?;
    let cat = Catalogue::shipped_and(catalogue.map(std::path::Path::new)).map_err(error::sim)?;
    let out = py.detach(|| pneu_sim::design::sizing::size(&spec, &cat, None)).map_err(error::sim)?;
    to_json(&out)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyTrace>()?;
    m.add_class::<PyBuiltBench>()?;
    m.add_class::<PyParsedScenario>()?;
    m.add_function(wrap_pyfunction!(bench_counts, m)?)?;
    m.add_function(wrap_pyfunction!(bench_new_valves, m)?)?;
    m.add_function(wrap_pyfunction!(document_field_error, m)?)?;
    m.add_function(wrap_pyfunction!(scenario_names, m)?)?;
    m.add_function(wrap_pyfunction!(unit_of, m)?)?;
    m.add_function(wrap_pyfunction!(bench_names, m)?)?;
    m.add_function(wrap_pyfunction!(shipped_scenario_names, m)?)?;
    m.add_function(wrap_pyfunction!(run_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(bench_toml, m)?)?;
    m.add_function(wrap_pyfunction!(default_bench, m)?)?;
    m.add_function(wrap_pyfunction!(scenario_toml, m)?)?;
    m.add_function(wrap_pyfunction!(load_bench, m)?)?;
    m.add_function(wrap_pyfunction!(load_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(bench_from_toml, m)?)?;
    m.add_function(wrap_pyfunction!(scenario_from_toml, m)?)?;
    m.add_function(wrap_pyfunction!(bench_to_toml, m)?)?;
    m.add_function(wrap_pyfunction!(scenario_to_toml, m)?)?;
    m.add_function(wrap_pyfunction!(bench_check, m)?)?;
    m.add_function(wrap_pyfunction!(bench_new, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(simulate_logged, m)?)?;
    m.add_function(wrap_pyfunction!(simulate_pil, m)?)?;
    m.add_function(wrap_pyfunction!(log_every, m)?)?;
    m.add_function(wrap_pyfunction!(simulate_with, m)?)?;
    m.add_function(wrap_pyfunction!(measure_with, m)?)?;
    m.add_function(wrap_pyfunction!(linear_loop, m)?)?;
    m.add_function(wrap_pyfunction!(tune_bench, m)?)?;
    m.add_function(wrap_pyfunction!(measure, m)?)?;
    m.add_function(wrap_pyfunction!(design_map, m)?)?;
    m.add("MAX_DESIGN_GRID", pneu_sim::design::map::MAX_GRID)?;
    m.add("PREVIEW_ROWS", pneu_sim::run::logged::PREVIEW_ROWS)?;
    m.add("MAX_TEXT_BYTES", pneu_sim::files::MAX_TEXT_BYTES)?;
    m.add_function(wrap_pyfunction!(size, m)?)?;
    m.add_function(wrap_pyfunction!(spring_region, m)?)?;
    m.add_function(wrap_pyfunction!(write_text, m)?)?;
    m.add("SimulationError", m.py().get_type::<error::SimulationError>())?;
    Ok(())
}
