//! `pneu reproduce`: the papers' tables on the shipped benches, as the catalogue's
//! `reproduce.toml` lists them (scenario, benches, sweeps, the paper's table-wide claims).

use std::collections::BTreeMap;

use serde::Deserialize;

use crate::catalogue;
use crate::error::SimError;
use crate::record::Trace;
use crate::report::{Report, RunReport, max_abs};
use crate::run::{RunOptions, run};
use crate::sweep::sweep;

/// One run of an entry.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunSpec {
    /// Label of the run (its log file).
    pub label: String,
    /// Shipped bench name.
    pub bench: String,
    /// Role in the table (`""`: the main run).
    #[serde(default)]
    pub key: String,
    /// Drop the scenario's tuning schedule (for controllers without `(Kcl, Bcl)`).
    #[serde(default)]
    pub without_tuning: bool,
    /// Keep the trace for logs and figures. Default `true`.
    #[serde(default = "yes")]
    pub keep_trace: bool,
}

fn yes() -> bool {
    true
}

/// A `Kcl` sweep: `n` log-spaced values from `from` to `to` (N/m), each a run with minimal
/// `Bcl`.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KclSweep {
    /// First `Kcl` (N/m).
    pub from: f64,
    /// Last `Kcl` (N/m).
    pub to: f64,
    /// Number of values (>= 2).
    pub n: usize,
}

impl KclSweep {
    /// The `Kcl` values.
    pub fn values(&self) -> Vec<f64> {
        let n = self.n.max(2);
        (0..n).map(|i| self.from * (self.to / self.from).powf(i as f64 / (n - 1) as f64)).collect()
    }
}

/// One paper table.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Entry {
    /// Name.
    pub name: String,
    /// Shipped scenario name.
    pub scenario: String,
    /// Its runs.
    pub runs: Vec<RunSpec>,
    /// A `Kcl` sweep, if the table is one.
    #[serde(default)]
    pub sweep_kcl: Option<KclSweep>,
    /// The paper's table-wide claims.
    #[serde(default)]
    pub paper: BTreeMap<String, f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Catalogue {
    entry: Vec<Entry>,
}

/// The entries, in report order.
pub fn entries() -> Result<Vec<Entry>, SimError> {
    let c: Catalogue = crate::files::parse(catalogue::REPRODUCE, std::path::Path::new("<catalogue>/reproduce.toml"))?;
    Ok(c.entry)
}

/// The entry names, in report order.
pub fn names() -> Vec<String> {
    entries().map(|e| e.into_iter().map(|e| e.name).collect()).unwrap_or_default()
}

/// The bench the first entry that runs shipped scenario `scenario` uses for its main run.
pub fn default_bench(scenario: &str) -> Option<String> {
    entries()
        .ok()?
        .into_iter()
        .find(|e| e.scenario == scenario)
        .and_then(|e| e.runs.into_iter().next())
        .map(|r| r.bench)
}

/// Runs one entry: its report and the traces it keeps.
pub fn reproduce(name: &str) -> Result<(Report, Vec<(String, Trace)>), SimError> {
    let all = entries()?;
    let e = all.iter().find(|e| e.name == name).ok_or_else(|| SimError::Unknown {
        kind: "reproduce entry",
        name: name.into(),
        known: all.iter().map(|e| e.name.clone()).collect(),
    })?;
    let sc = catalogue::scenario(&e.scenario)?;
    let mut report = Report::new(&e.name, &sc, e.paper.clone());
    let mut traces = Vec::new();
    for r in &e.runs {
        let bench = catalogue::bench(&r.bench)?;
        let mut s = sc.clone();
        if r.without_tuning {
            s.tuning.clear();
        }
        match e.sweep_kcl {
            Some(sw) => {
                let kcls = sw.values();
                let rows: Result<Vec<_>, SimError> = sweep(&kcls, None, |&k| {
                    let opt = RunOptions { tuning: Some((k, None)), ..RunOptions::default() };
                    let out = run(&bench, &s, &opt)?;
                    let rr = RunReport::of(&r.label, &r.key, &bench, &s, &out.trace, out.notes)?;
                    let verdict = rr.oscillation.map(|o| o.verdict);
                    let warnings: Vec<String> =
                        rr.warnings.iter().map(|w| format!("Kcl = {} N/m: {w}", crate::error::sig4(k))).collect();
                    let row =
                        rr.stiffness.into_iter().next().map(|m| crate::metrics::StiffnessMeasure { verdict, ..m });
                    Ok((row, warnings))
                })
                .into_iter()
                .collect();
                let (rows, warnings): (Vec<_>, Vec<_>) = rows?.into_iter().unzip();
                let rows: Vec<_> = rows.into_iter().flatten().collect();
                let mut rr = RunReport {
                    label: r.label.clone(),
                    key: r.key.clone(),
                    bench: crate::report::Source::bench(&bench),
                    stiffness: Vec::new(),
                    spring: None,
                    max_abs_dkcl_pct: None,
                    supply_air_g: f64::NAN,
                    tracking_rms_error_mm: None,
                    tracking_max_error_mm: None,
                    oscillation: None,
                    tracking: None,
                    notes: Vec::new(),
                    warnings: warnings.into_iter().flatten().collect(),
                };
                rr.max_abs_dkcl_pct = max_abs(&rows);
                rr.stiffness = rows;
                report.runs.push(rr);
            }
            None => {
                let out = run(&bench, &s, &RunOptions::default())?;
                report.runs.push(RunReport::of(&r.label, &r.key, &bench, &s, &out.trace, out.notes)?);
                if r.keep_trace {
                    traces.push((r.label.clone(), out.trace));
                }
            }
        }
    }
    Ok((report, traces))
}
