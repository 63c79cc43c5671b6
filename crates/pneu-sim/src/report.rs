//! Typed reports: what a run, or a paper table of `pneu reproduce`, measured. One schema for
//! `summary.json`, the CLI and Python. Each report carries the pneu version and the names and
//! content hashes of its bench and scenario, so a number can be traced to its inputs.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::bench::Bench;
use crate::error::SimError;
use crate::metrics::{SpringMetrics, StiffnessMeasure};
use crate::record::Trace;
use crate::scenario::Scenario;
use crate::tally::{FlagCount, Tally};

/// A bench or scenario a report was computed from.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Source {
    /// Its name.
    pub name: String,
    /// FNV-1a 64-bit hash (hex) of its complete TOML as pneu writes it: equal hashes, equal
    /// inputs.
    pub hash: String,
}

/// FNV-1a, 64 bit: a stable content hash (not a cryptographic one).
pub fn content_hash(text: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

impl Source {
    /// The source of a bench.
    pub fn bench(b: &Bench) -> Self {
        Source { name: b.name.clone(), hash: content_hash(&b.to_toml()) }
    }
    /// The source of a scenario.
    pub fn scenario(s: &Scenario) -> Self {
        Source { name: s.name.clone(), hash: content_hash(&s.to_toml()) }
    }
}

/// What one run measured.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunReport {
    /// The run's label (its log file's name).
    pub label: String,
    /// Its role in a paper table (`""` for the main run, `observer`, `pva`, ...).
    pub key: String,
    /// The bench.
    pub bench: Source,
    /// One stiffness measurement per window (or per sweep point).
    pub stiffness: Vec<StiffnessMeasure>,
    /// Spring metrics, for runs with spring commands.
    pub spring: Option<SpringMetrics>,
    /// Largest `|ΔKcl|` over the stiffness rows (%), when there are any.
    pub max_abs_dkcl_pct: Option<f64>,
    /// Air drawn from the supply over the run (g).
    pub supply_air_g: f64,
    /// RMS of the position error `y - yd` over the run (mm); position controllers only.
    pub tracking_rms_error_mm: Option<f64>,
    /// Largest `|y - yd|` over the run (mm); position controllers only.
    pub tracking_max_error_mm: Option<f64>,
    /// How the run ends once its inputs stop changing: oscillation amplitudes, the fraction
    /// of samples at a flow limit, and the verdict (settled, settling, limit cycle,
    /// diverged); `None` when the inputs change too close to the end or the piston follows an
    /// imposed motion, and then a note says which.
    #[serde(default)]
    pub oscillation: Option<crate::verdict::Oscillation>,
    /// For a position-controlled run whose reference moves until the end: how it tracks over
    /// its last window, with its verdict (healthy, limit cycle, chatter, saturated, diverged;
    /// [`crate::tracking`]), in place of `oscillation`.
    #[serde(default)]
    pub tracking: Option<crate::tracking::Tracking>,
    /// Notes on the run: scenario parts the controller does not use, and why a verdict is
    /// missing.
    pub notes: Vec<String>,
    /// What the run warns about ([`crate::judge`]): a window whose stiffness is far from the
    /// command, a run that ends in a limit cycle or diverges. Empty for a healthy run.
    #[serde(default)]
    pub warnings: Vec<String>,
}

/// One scenario's report: one or more runs of it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Report {
    /// Name (the paper table's, or the scenario's).
    pub name: String,
    /// pneu version that computed it.
    pub pneu_version: String,
    /// The scenario.
    pub scenario: Source,
    /// The paper's claims about the whole table (values in the units their keys name).
    pub paper: BTreeMap<String, f64>,
    /// The runs, main run first.
    pub runs: Vec<RunReport>,
}

impl RunReport {
    /// Measures a [`crate::Run`]: [`RunReport::of`] with its notes, and a run that stopped
    /// early ([`crate::run::external`]) warned of where and why.
    pub fn of_run(label: &str, key: &str, bench: &Bench, sc: &Scenario, run: &crate::Run) -> Result<Self, SimError> {
        let mut r = Self::of(label, key, bench, sc, &run.trace, run.notes.clone())?;
        if let Some(s) = &run.stopped {
            r.warnings.insert(0, format!("the run stopped early: {s}"));
        }
        Ok(r)
    }

    /// Measures a finished run.
    pub fn of(
        label: &str,
        key: &str,
        bench: &Bench,
        sc: &Scenario,
        trace: &Trace,
        notes: Vec<String>,
    ) -> Result<Self, SimError> {
        let tally = Tally::of_trace(trace, sc)?;
        Self::of_tally(label, key, bench, sc, trace, &tally, notes)
    }

    /// Measures a run from its [`Tally`] and the rows of its windows: `trace` may be the
    /// whole run, or only the rows the windowed metrics read (a run streamed to its logs,
    /// [`crate::run::logged`]).
    pub fn of_tally(
        label: &str,
        key: &str,
        bench: &Bench,
        sc: &Scenario,
        trace: &Trace,
        tally: &Tally,
        mut notes: Vec<String>,
    ) -> Result<Self, SimError> {
        let st = crate::metrics::stiffness_in(trace, sc, tally.period_s())?;
        let last = tally.inputs.last_s;
        let window = tally.end_s().and_then(|end| crate::verdict::end_window_of(end, last, bench));
        let oscillation = crate::verdict::oscillation_in(trace, window, bench)?;
        let tracking = match tally.first_s() {
            Some(t0) => crate::tracking::tracking_in(trace, t0, window.is_some(), bench)?,
            None => None,
        };
        if oscillation.is_none() {
            let why = tally.end_s().and_then(|end| crate::verdict::no_verdict_reason_of(end, last, bench));
            notes.extend(why.map(|why| match &tracking {
                None => format!("no verdict: {why}"),
                Some(t) => format!(
                    "no end-of-run verdict ({why}); judged instead by its tracking from t = {} s: {}",
                    crate::error::sig4(t.from_s),
                    t.verdict.name()
                ),
            }));
        }
        notes.extend(fault_notes(tally, sc, bench));
        let sp = if sc.spring.is_empty() { None } else { tally.spring() };
        if !sc.spring.is_empty() && sp.is_none() {
            notes.push(crate::tally::SPRING_LEFT_OUT.into());
        }
        let (rms, max) = match (sc.motion.is_none(), tally.tracking_error_m()) {
            (true, Some((rms, max))) => (Some(1e3 * rms), Some(1e3 * max)),
            _ => (None, None),
        };
        Ok(RunReport {
            label: label.into(),
            key: key.into(),
            bench: Source::bench(bench),
            max_abs_dkcl_pct: max_abs(&st),
            supply_air_g: 1e3 * tally.supply_air_kg(),
            tracking_rms_error_mm: rms,
            tracking_max_error_mm: max,
            warnings: crate::judge::warnings(&st, oscillation.as_ref(), tracking.as_ref()),
            oscillation,
            tracking,
            stiffness: st,
            spring: sp,
            notes,
        })
    }
}

/// A note per fault flag the controller raised in `trace` (its `fault_bits` term): the flag,
/// in how many samples and over which times, what it means on this run, and that the
/// controller applied its safe command there (issue 29: a \[Zheng16\] spring command that
/// needs more than the supply was refused in silence, its mass error then `null`).
pub fn fault_notes(tally: &Tally, sc: &Scenario, bench: &Bench) -> Vec<String> {
    use pneu_core::control::Fault;
    let sig4 = crate::error::sig4;
    let mut out = Vec::new();
    for (name, flag, FlagCount { count, first_s: t0, last_s }) in tally.flags() {
        let meaning = match flag {
            Fault::INVALID_REFERENCE => match sc.spring.iter().rev().find(|c| c.time_s <= t0) {
                Some(c) => format!(
                    "the spring command at t = {} s (K = {} N/m, xe = {} mm) needs chamber masses (17)-(19) \
                     whose pressure lies outside atmosphere .. supply ({} .. {} Pa) at the piston's position; \
                     its target masses and their errors are then undefined (null). pneu spring shows the \
                     reachable commands",
                    sig4(c.time_s),
                    sig4(c.stiffness_n_per_m),
                    sig4(1e3 * c.equilibrium_m),
                    sig4(bench.supply.atmosphere_pa),
                    sig4(bench.supply.pressure_pa)
                ),
                None => "the reference is non-finite or outside its physical range (a position beyond the \
                         stroke, a Kpneu beyond reach)"
                    .to_string(),
            },
            Fault::NON_FINITE_MEASUREMENT => "a measurement was NaN or infinite (a sensor dropout)".to_string(),
            Fault::PRESSURE_OUT_OF_RANGE => {
                "a pressure reading was below the plausible floor or above twice the supply".to_string()
            }
            Fault::POSITION_OUT_OF_RANGE => "the position reading was at or beyond the stroke's ends".to_string(),
            Fault::VELOCITY_OUT_OF_RANGE => "the velocity estimate exceeded the plausible maximum".to_string(),
            _ => "the law computed a non-finite term".to_string(),
        };
        out.push(format!(
            "the controller raised {name} in {count} of {} samples, t = {} .. {} s: {meaning}; it applied its \
             safe command there",
            tally.rows,
            sig4(t0),
            sig4(last_s)
        ));
    }
    out
}

/// Runs `scenario` on `bench` and measures it, keeping only the report (a study's run: the
/// trace is dropped once measured). The label is the scenario's name.
pub fn measure(bench: &Bench, scenario: &Scenario, opt: &crate::RunOptions) -> Result<RunReport, SimError> {
    let run = crate::run(bench, scenario, opt)?;
    // the requested Kcl of each window is read from the trace, so a tuning override needs
    // no scenario change here
    RunReport::of(&scenario.name, "", bench, scenario, &run.trace, run.notes)
}

/// The largest `|ΔKcl|` (%) of `rows`, `None` without rows.
pub fn max_abs(rows: &[StiffnessMeasure]) -> Option<f64> {
    if rows.is_empty() { None } else { Some(rows.iter().map(|m| m.dkcl_pct.abs()).fold(0.0, f64::max)) }
}

impl Report {
    /// An empty report of scenario `sc` under `name`.
    pub fn new(name: &str, sc: &Scenario, paper: BTreeMap<String, f64>) -> Self {
        Report {
            name: name.into(),
            pneu_version: env!("CARGO_PKG_VERSION").into(),
            scenario: Source::scenario(sc),
            paper,
            runs: Vec::new(),
        }
    }

    /// The run with role `key` (`""`: the main run).
    pub fn run(&self, key: &str) -> Option<&RunReport> {
        self.runs.iter().find(|r| r.key == key)
    }

    /// The report as JSON (non-finite numbers as `null`).
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"))
    }
}
