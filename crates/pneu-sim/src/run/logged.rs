//! A run streamed to its logs, with memory bounded whatever its duration. Each recorded row
//! goes, as the run goes:
//! - to every log file, in its format, every n-th row ([`Log::every`]); each file is written
//!   atomically, a temporary file renamed when the run ends, and removed if it fails;
//! - to the report's whole-run sums ([`Tally`]);
//! - to the rows kept for the report's windowed metrics, when one reads it: the measure
//!   windows' spans ([`crate::metrics::stiffness_spans`]) and the run's last
//!   [`MAX_WINDOW_S`](crate::verdict::MAX_WINDOW_S) (the end-of-run verdict and the tracking
//!   verdict read no further back);
//! - to a preview of at most [`PREVIEW_ROWS`] rows for the run's figure, every row of a run
//!   that short.
//!
//! The report is the one [`crate::run()`] and [`RunReport::of`] give, bit for bit
//! (`tests/logged.rs`), and the logs are the bytes [`crate::record::save`] writes from the
//! whole trace.

use std::collections::{BTreeMap, VecDeque};
use std::path::Path;

use crate::bench::Bench;
use crate::error::SimError;
use crate::record::{AtomicFile, Head, Recorder, RowWriter, Signal, Trace, TraceWriter};
use crate::report::RunReport;
use crate::scenario::Scenario;
use crate::tally::Tally;

use super::{RunOptions, check_scenario};

/// Most rows of a run's preview: a run recording more is previewed every n-th row (the 25 s
/// of \[Abry16\] test 1 at 500 Hz are 12 500 rows, so a paper's run is previewed whole).
pub const PREVIEW_ROWS: usize = 50_000;

/// Which rows a log gets.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Every {
    /// Every n-th recorded row (0 and 1: all).
    Rows(usize),
    /// About this many rows per second (Hz): every [`every_for`]-th row.
    RateHz(f64),
}

/// The n of every n-th row that gives about `rate_hz` rows a second from rows `period_s`
/// apart: `1/(period_s rate_hz)` rounded half to even, at least 1 (every row for a rate at or
/// above the recording's, or a period or rate that is not positive and finite).
pub fn every_for(period_s: f64, rate_hz: f64) -> usize {
    let n = (1.0 / (period_s * rate_hz)).round_ties_even();
    if n.is_finite() && n >= 1.0 { n.min(usize::MAX as f64) as usize } else { 1 }
}

/// A log file of a streamed run.
#[derive(Clone, Copy)]
pub struct Log<'a> {
    /// Its format.
    pub format: &'static dyn TraceWriter,
    /// Its path.
    pub path: &'a Path,
    /// Which rows it gets.
    pub every: Every,
}

impl std::fmt::Debug for Log<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Log({} to {}, {:?})", self.format.name(), self.path.display(), self.every)
    }
}

/// `source` as an error of the file at `path`.
fn io(path: &Path) -> impl Fn(std::io::Error) -> SimError + '_ {
    move |source| SimError::Io { path: path.to_path_buf(), source }
}

/// A streamed run: its report, a preview of its trace, and how many rows it recorded.
#[derive(Debug, Clone)]
pub struct Logged {
    /// The run's report.
    pub report: RunReport,
    /// Every n-th row of the trace, at most [`PREVIEW_ROWS`] (every row of a shorter run).
    pub preview: Trace,
    /// Rows the run recorded.
    pub rows: usize,
    /// Rows the report's windowed metrics were measured on: the measure windows and the end
    /// of the run, whatever its length.
    pub kept_rows: usize,
}

/// Runs `scenario` on `bench`, streaming its rows to `logs` (with `metadata` where a format
/// has room for it) and measuring it with memory bounded whatever the duration. The logs are
/// in place only when the run and every write succeed.
pub fn logged(
    bench: &Bench,
    scenario: &Scenario,
    opt: &RunOptions,
    logs: &[Log<'_>],
    metadata: &BTreeMap<String, String>,
) -> Result<Logged, SimError> {
    logged_built(bench, bench.instantiate()?, scenario, opt, logs, metadata)
}

/// [`logged`] on a bench already built: `inst` must be `bench`'s own instance (as for
/// [`crate::run_built`]), which the run consumes.
pub fn logged_built(
    bench: &Bench,
    inst: crate::bench::Instance,
    scenario: &Scenario,
    opt: &RunOptions,
    logs: &[Log<'_>],
    metadata: &BTreeMap<String, String>,
) -> Result<Logged, SimError> {
    let (sc, notes) = check_scenario(bench, &inst, scenario, opt)?;
    let mut files = Vec::with_capacity(logs.len());
    for l in logs {
        files.push(AtomicFile::create(l.path).map_err(io(l.path))?);
    }
    let (tally, kept, preview) = {
        let targets = logs.iter().zip(files.iter_mut()).map(|(l, f)| (*l, f)).collect();
        let mut rec = Streamed::new(&sc, targets, metadata);
        super::run_recorded(bench, inst, &sc, opt, &mut rec)?;
        rec.finish()?
    };
    for (l, f) in logs.iter().zip(files) {
        f.commit().map_err(io(l.path))?;
    }
    let report = RunReport::of_tally(&sc.name, "", bench, &sc, &kept, &tally, notes)?;
    Ok(Logged { report, preview, rows: tally.rows, kept_rows: kept.len() })
}

/// A log being written: its file until the signals are known, then its row writer.
enum Target<'a> {
    Waiting(Log<'a>, &'a mut AtomicFile),
    Writing(Log<'a>, usize, Box<dyn RowWriter + 'a>),
    Done,
}

/// The recorder of a streamed run.
struct Streamed<'a> {
    sc: &'a Scenario,
    metadata: &'a BTreeMap<String, String>,
    targets: Vec<Target<'a>>,
    tally: Option<Tally>,
    spans: Vec<(f64, f64)>,
    kept: Trace,
    tail: VecDeque<(f64, Vec<f64>)>,
    tail_rows: usize,
    preview: Trace,
    preview_every: usize,
    n: usize,
}

impl<'a> Streamed<'a> {
    fn new(
        sc: &'a Scenario,
        files: Vec<(Log<'a>, &'a mut AtomicFile)>,
        metadata: &'a BTreeMap<String, String>,
    ) -> Self {
        Streamed {
            sc,
            metadata,
            targets: files.into_iter().map(|(l, f)| Target::Waiting(l, f)).collect(),
            tally: None,
            spans: Vec::new(),
            kept: Trace::default(),
            tail: VecDeque::new(),
            tail_rows: 0,
            preview: Trace::default(),
            preview_every: 1,
            n: 0,
        }
    }

    /// Ends the logs: the tally, the kept rows (spans and tail, in time order) and the
    /// preview.
    fn finish(mut self) -> Result<(Tally, Trace, Trace), SimError> {
        for t in std::mem::take(&mut self.targets) {
            if let Target::Writing(l, _, w) = t {
                w.finish().map_err(io(l.path))?;
            }
        }
        let tally = match self.tally {
            Some(t) => t,
            None => Tally::new(&[], self.sc)?,
        };
        let mut kept = Trace::new(self.kept.signals().to_vec(), self.kept.len() + self.tail.len());
        let mut tail = self.tail.into_iter().peekable();
        self.kept.for_each_row(|t, row| {
            while let Some((tt, r)) = tail.next_if(|(tt, _)| *tt < t) {
                kept.push(tt, &r);
            }
            tail.next_if(|(tt, _)| *tt == t);
            kept.push(t, row);
        });
        for (tt, r) in tail {
            kept.push(tt, &r);
        }
        Ok((tally, kept, self.preview))
    }
}

impl Recorder for Streamed<'_> {
    fn begin(&mut self, signals: &[Signal], period_s: f64, rows: usize) -> Result<(), SimError> {
        let head = Head { signals, metadata: self.metadata };
        for t in self.targets.iter_mut() {
            if let Target::Waiting(l, f) = std::mem::replace(t, Target::Done) {
                let w = l.format.open(&head, f.writer()).map_err(io(l.path))?;
                let every = match l.every {
                    Every::Rows(n) => n.max(1),
                    Every::RateHz(hz) => every_for(period_s, hz),
                };
                *t = Target::Writing(l, every, w);
            }
        }
        self.tally = Some(Tally::new(signals, self.sc)?);
        // a span's rows and the row before it (the last row before an empty window)
        self.spans = crate::metrics::stiffness_spans(self.sc)
            .into_iter()
            .map(|(a, b)| (a - 1.5 * period_s, b + 0.5 * period_s))
            .collect();
        self.kept = Trace::new(signals.to_vec(), 0);
        let tail_s = crate::verdict::MAX_WINDOW_S.max(crate::tracking::WINDOW_S);
        self.tail_rows = if period_s > 0.0 { (tail_s / period_s).ceil() as usize + 2 } else { rows };
        self.tail = VecDeque::with_capacity(self.tail_rows.min(rows) + 1);
        self.preview_every = rows.div_ceil(PREVIEW_ROWS).max(1);
        self.preview = Trace::new(signals.to_vec(), rows.min(PREVIEW_ROWS) + 1);
        Ok(())
    }

    fn record(&mut self, t_s: f64, row: &[f64]) -> Result<(), SimError> {
        let n = self.n;
        self.n += 1;
        for target in self.targets.iter_mut() {
            if let Target::Writing(l, every, w) = target
                && n % *every == 0
            {
                w.row(t_s, row).map_err(io(l.path))?;
            }
        }
        if let Some(tally) = &mut self.tally {
            tally.push(t_s, row);
        }
        if self.spans.iter().any(|&(a, b)| t_s >= a && t_s < b) {
            self.kept.push(t_s, row);
        }
        let reused = if self.tail.len() >= self.tail_rows { self.tail.pop_front().map(|(_, r)| r) } else { None };
        let mut r = reused.unwrap_or_else(|| vec![0.0; row.len()]);
        r.copy_from_slice(row);
        self.tail.push_back((t_s, r));
        if n % self.preview_every == 0 {
            self.preview.push(t_s, row);
        }
        Ok(())
    }
}
