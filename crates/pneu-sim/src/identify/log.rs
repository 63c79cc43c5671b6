//! A recorded log of an actuator, as identification reads it: from CSV (any column order,
//! comma, semicolon or tab separated, the user's names and units mapped to pneu's) or from
//! MCAP (JSON channels, pneu's own included). Each signal keeps its own time base until
//! [`Log::resample`] puts them on the controller period.
//!
//! Nothing is dropped silently. A row whose time does not increase, a value that is not a
//! number or is outside its physical range, and a gap of more than [`GAP_FACTOR`] median
//! periods are each reported as a [`LogIssue`]; the samples they touch are marked invalid
//! after resampling (their residuals do not count, and a replay restarts after them).
//!
//! Signals (SI, pressures absolute): `position_m`, `pressure_p_pa`, `pressure_n_pa`, the
//! command columns of the bench's valves (`voltage_p_v`, `voltage_n_v`; `voltage_v`;
//! `valve_p`, `valve_n` as codes -1/0/1; `command_qm_p_kg_s`, `command_qm_n_kg_s`), and
//! optionally `velocity_m_s` and `external_force_n` (the load force, positive toward `-y`).
//! A pneu trace holds both the true and the measured signals: its `meas_*` columns are the
//! ones read, as a real actuator's log would hold them.

use std::collections::BTreeMap;
use std::path::Path;

use crate::error::SimError;
use crate::record::cdr;

/// A gap is a time step larger than this many median steps.
pub const GAP_FACTOR: f64 = 2.5;

/// Most issues listed one by one; the rest are counted.
pub const MAX_LISTED_ISSUES: usize = 50;

/// A unit a log column may be in, and its conversion to SI.
pub(crate) fn unit_factor(unit: &str) -> Option<(f64, bool)> {
    // (factor to SI, gauge: add the atmosphere)
    Some(match unit {
        "s" | "m" | "pa" | "n" | "v" | "kg_s" | "code" | "m_s" | "" => (1.0, false),
        "ms" | "mm" | "mm_s" | "mv" | "g_s" => (1e-3, false),
        "us" | "um" => (1e-6, false),
        "ns" => (1e-9, false),
        "kpa" | "kn" => (1e3, false),
        "mpa" => (1e6, false),
        "bar" => (1e5, false),
        "psi" => (6894.757, false),
        "pa_g" => (1.0, true),
        "kpa_g" => (1e3, true),
        "bar_g" => (1e5, true),
        "psi_g" => (6894.757, true),
        _ => return None,
    })
}

/// The units a column may be in (converted to SI when read), for messages.
pub const UNITS: &str = "s ms us ns; m mm um; m_s mm_s; Pa kPa MPa bar psi (absolute), Pa_g kPa_g bar_g psi_g (gauge); N kN; V mV; kg_s g_s; code";

/// The signals a log may carry, by their pneu names.
pub const SIGNALS: [&str; 13] = [
    "time_s",
    "position_m",
    "velocity_m_s",
    "pressure_p_pa",
    "pressure_n_pa",
    "external_force_n",
    "voltage_p_v",
    "voltage_n_v",
    "voltage_v",
    "valve_p",
    "valve_n",
    "command_qm_p_kg_s",
    "command_qm_n_kg_s",
];

/// How one of the user's columns maps to a pneu signal: `"position_m:mm"` reads the column
/// as the position in millimetres; `"pressure_p_pa:bar_g"` as the P pressure in gauge bar.
#[derive(Debug, Clone, PartialEq)]
pub struct ColumnMap {
    /// The user's column (CSV header, or an MCAP `field` / `/topic.field`) to `(pneu
    /// signal, factor to SI, gauge)`.
    entries: BTreeMap<String, (String, f64, bool)>,
}

impl ColumnMap {
    /// No mapping: columns already carry pneu's names in SI.
    pub fn identity() -> Self {
        ColumnMap { entries: BTreeMap::new() }
    }

    /// A mapping from `(user column, "signal[:unit]")` pairs; an unknown signal or unit is
    /// an error listing the known ones.
    pub fn new<'a>(pairs: impl IntoIterator<Item = (&'a str, &'a str)>) -> Result<Self, SimError> {
        let mut entries = BTreeMap::new();
        for (user, target) in pairs {
            let (sig, unit) = target.split_once(':').unwrap_or((target, ""));
            if !SIGNALS.contains(&sig) {
                return Err(SimError::Unknown {
                    kind: "log signal",
                    name: sig.to_string(),
                    known: SIGNALS.iter().map(|s| s.to_string()).collect(),
                });
            }
            let (f, gauge) = unit_factor(&unit.to_ascii_lowercase()).ok_or_else(|| {
                SimError::Mismatch(format!("column {user:?}: unknown unit {unit:?} (known: {UNITS})"))
            })?;
            entries.insert(user.to_string(), (sig.to_string(), f, gauge));
        }
        Ok(ColumnMap { entries })
    }

    /// The pneu signal, factor and gauge flag of a column, if it maps to one: its entry in
    /// the map; else `meas_X` reads as `X`; else a column named like a signal, unless the
    /// log also has its measured `meas_` twin (`measured_twin`) or the map sends another
    /// column to it.
    fn target(&self, column: &str, measured_twin: bool) -> Option<(String, f64, bool)> {
        if let Some(e) = self.entries.get(column) {
            return Some(e.clone());
        }
        let taken = |s: &str| self.entries.values().any(|(t, ..)| t == s);
        if let Some(bare) = column.strip_prefix("meas_") {
            return (SIGNALS.contains(&bare) && !taken(bare)).then(|| (bare.to_string(), 1.0, false));
        }
        (SIGNALS.contains(&column) && !measured_twin && !taken(column)).then(|| (column.to_string(), 1.0, false))
    }
}

/// Something wrong in a log, with where it is.
#[derive(Debug, Clone, PartialEq)]
pub enum LogIssue {
    /// A row whose time does not increase on the row before it (it is not used).
    NonMonotone {
        /// Source of the row (`file.csv:12`, or an MCAP topic and message index).
        at: String,
        /// Its time (s).
        time_s: f64,
    },
    /// A time step longer than [`GAP_FACTOR`] median steps; samples inside it are invalid.
    Gap {
        /// The signal.
        signal: String,
        /// Last time before the gap (s).
        from_s: f64,
        /// First time after it (s).
        to_s: f64,
    },
    /// A value that is not a number, not finite, or outside its physical range; it is not
    /// used, and samples next to it are invalid.
    BadValue {
        /// Where (`file.csv:12`).
        at: String,
        /// The signal.
        signal: String,
        /// The text or value.
        value: String,
        /// The range it breaks.
        range: String,
    },
}

impl std::fmt::Display for LogIssue {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            LogIssue::NonMonotone { at, time_s } => write!(f, "{at}: time {time_s} s does not increase (row skipped)"),
            LogIssue::Gap { signal, from_s, to_s } => {
                write!(f, "{signal}: gap from {from_s} s to {to_s} s (samples inside are invalid)")
            }
            LogIssue::BadValue { at, signal, value, range } => {
                write!(f, "{at}: {signal} = {value} is not in {range} (not used)")
            }
        }
    }
}

/// One signal's samples on its own time base.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    /// Times (s), increasing.
    pub time_s: Vec<f64>,
    /// Values (SI).
    pub values: Vec<f64>,
}

/// A log as read: each signal on its own time base, and what was wrong.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Log {
    /// The signals by pneu name.
    pub signals: BTreeMap<String, Series>,
    /// What was found wrong while reading.
    pub issues: Vec<LogIssue>,
    /// How many issues there were in all (more than are listed past [`MAX_LISTED_ISSUES`]).
    pub issue_count: usize,
}

/// The physical range of a signal (SI), for the out-of-range check.
fn range_of(signal: &str) -> (f64, f64) {
    match signal {
        "pressure_p_pa" | "pressure_n_pa" => (1.0, 1e8),
        "position_m" => (-10.0, 10.0),
        "velocity_m_s" => (-100.0, 100.0),
        "external_force_n" => (-1e7, 1e7),
        "valve_p" | "valve_n" => (-1.0, 1.0),
        _ => (-1e6, 1e6),
    }
}

/// A log laid on the controller period: what a replay reads.
#[derive(Debug, Clone, PartialEq)]
pub struct Samples {
    /// The period (s).
    pub period_s: f64,
    /// Sample times (s), from the first time every needed signal has a value.
    pub time_s: Vec<f64>,
    /// The signals, linearly interpolated (commands held from their last sample), by name.
    pub signals: BTreeMap<String, Vec<f64>>,
    /// `false` where a sample falls in a gap, next to a bad value, or outside a signal's
    /// span.
    pub valid: Vec<bool>,
}

impl Samples {
    /// A signal by name.
    pub fn get(&self, name: &str) -> Option<&[f64]> {
        self.signals.get(name).map(Vec::as_slice)
    }
}

impl Log {
    fn issue(&mut self, i: LogIssue) {
        self.issue_count += 1;
        if self.issues.len() < MAX_LISTED_ISSUES {
            self.issues.push(i);
        }
    }

    /// Adds one value of `signal` at `t`, converted to SI and range-checked.
    fn push(
        &mut self,
        at: &dyn Fn() -> String,
        signal: &str,
        t: f64,
        raw: f64,
        atmosphere_pa: f64,
        (f, gauge): (f64, bool),
    ) {
        let v = raw * f + if gauge { atmosphere_pa } else { 0.0 };
        let (lo, hi) = range_of(signal);
        if !(v >= lo && v <= hi) {
            self.issue(LogIssue::BadValue {
                at: at(),
                signal: signal.into(),
                value: format!("{v}"),
                range: format!("[{lo}, {hi}]"),
            });
            // a marker the resampler turns into invalid samples
            let s = self.signals.entry(signal.into()).or_default();
            s.time_s.push(t);
            s.values.push(f64::NAN);
            return;
        }
        let s = self.signals.entry(signal.into()).or_default();
        s.time_s.push(t);
        s.values.push(v);
    }

    /// Reads a CSV log. The header row names the columns (a leading `#` comment block and a
    /// byte-order mark are skipped); `map` turns the user's names and units into pneu's;
    /// gauge pressures add `atmosphere_pa`. Columns that map to no signal are ignored.
    pub fn from_csv_text(text: &str, path: &Path, map: &ColumnMap, atmosphere_pa: f64) -> Result<Log, SimError> {
        let perr = |line: usize, message: String| SimError::Parse { path: path.into(), line: Some(line), message };
        let mut lines =
            text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
        let (hl, header) = lines.next().ok_or_else(|| perr(1, "empty log file".into()))?;
        let header = header.trim_start_matches('\u{feff}');
        let sep = [';', '\t', ','].into_iter().find(|c| header.contains(*c)).unwrap_or(',');
        let names: Vec<String> = header.split(sep).map(|h| h.trim().trim_matches('"').to_string()).collect();
        let twin = |n: &str| names.iter().any(|m| *m == format!("meas_{n}"));
        let targets: Vec<Option<(String, f64, bool)>> = names.iter().map(|n| map.target(n, twin(n))).collect();
        let it = targets
            .iter()
            .position(|t| t.as_ref().is_some_and(|t| t.0 == "time_s"))
            .ok_or_else(|| perr(hl + 1, format!("no time column (time_s, or one mapped to it) in {names:?}")))?;
        let tf = targets[it].as_ref().map_or((1.0, false), |t| (t.1, false));
        for (j, t) in targets.iter().enumerate() {
            if let Some((s, ..)) = t {
                if targets[..j].iter().flatten().any(|o| &o.0 == s) {
                    return Err(perr(hl + 1, format!("two columns map to {s}")));
                }
            }
        }
        let mut log = Log::default();
        let mut last_t = f64::NEG_INFINITY;
        let name = path.display().to_string();
        for (i, l) in lines {
            let cells: Vec<&str> = l.split(sep).map(|c| c.trim().trim_matches('"')).collect();
            let at = || format!("{name}:{}", i + 1);
            let t = match cells.get(it).and_then(|c| c.parse::<f64>().ok()) {
                Some(t) if t.is_finite() => t * tf.0,
                _ => {
                    log.issue(LogIssue::BadValue {
                        at: at(),
                        signal: "time_s".into(),
                        value: cells.get(it).unwrap_or(&"").to_string(),
                        range: "finite numbers".into(),
                    });
                    continue;
                }
            };
            if !(t > last_t) {
                log.issue(LogIssue::NonMonotone { at: at(), time_s: t });
                continue;
            }
            last_t = t;
            for (j, tgt) in targets.iter().enumerate() {
                let Some((sig, f, gauge)) = tgt else { continue };
                if j == it {
                    continue;
                }
                let cell = cells.get(j).copied().unwrap_or("");
                match cell.parse::<f64>() {
                    Ok(v) => log.push(&at, sig, t, v, atmosphere_pa, (*f, *gauge)),
                    Err(_) => {
                        log.issue(LogIssue::BadValue {
                            at: at(),
                            signal: sig.clone(),
                            value: format!("{cell:?}"),
                            range: "numbers".into(),
                        });
                        let s = log.signals.entry(sig.clone()).or_default();
                        s.time_s.push(t);
                        s.values.push(f64::NAN);
                    }
                }
            }
        }
        Ok(log)
    }

    /// Reads a CSV log file (see [`Log::from_csv_text`]).
    pub fn read_csv(path: &Path, map: &ColumnMap, atmosphere_pa: f64) -> Result<Log, SimError> {
        let text = crate::files::read_text_at_most(path, crate::files::MAX_LOG_BYTES, "a log")?;
        Self::from_csv_text(&text, path, map, atmosphere_pa)
    }

    /// Reads an MCAP log: the numeric fields of every JSON channel and of every CDR channel
    /// of `float64` fields (pneu's `mcap-cdr` logs, [`cdr`]), each on its channel's log
    /// times. A channel in any other encoding is an error that names it. A field maps by its name, or by `/topic.field` (which wins). pneu's own MCAP
    /// (`/measurement`, `/command`, `/state`, ...) reads with the identity map.
    ///
    /// A malformed file is an error, never a panic: every record's length is checked against
    /// the bytes there are (in chunks too) before the `mcap` crate reads it, because its
    /// reader (0.26) overflows on a corrupt length (found by the `identify_logs` fuzz
    /// target); any other failure of that reader is caught as well.
    pub fn from_mcap_bytes(bytes: &[u8], path: &Path, map: &ColumnMap, atmosphere_pa: f64) -> Result<Log, SimError> {
        let perr = |message: String| SimError::Parse { path: path.into(), line: None, message };
        check_mcap_records(bytes).map_err(|m| perr(format!("not a readable MCAP file: {m}")))?;
        std::panic::catch_unwind(|| Self::mcap_unguarded(bytes, path, map, atmosphere_pa))
            .unwrap_or_else(|_| Err(perr("not a readable MCAP file (its reader failed on a corrupt record)".into())))
    }

    fn mcap_unguarded(bytes: &[u8], path: &Path, map: &ColumnMap, atmosphere_pa: f64) -> Result<Log, SimError> {
        let perr = |message: String| SimError::Parse { path: path.into(), line: None, message };
        let stream = || mcap::MessageStream::new(bytes).map_err(|e| perr(format!("not a readable MCAP file: {e}")));
        // first pass: how each channel is read, and which fields exist (a `meas_` twin hides
        // the true signal)
        let mut fields = std::collections::BTreeSet::new();
        let mut channels: BTreeMap<u16, McapChannel> = BTreeMap::new();
        for (k, msg) in stream()?.enumerate() {
            let msg = msg.map_err(|e| perr(format!("MCAP message {k}: {e}")))?;
            let ch = match channels.entry(msg.channel.id) {
                std::collections::btree_map::Entry::Occupied(e) => e.into_mut(),
                std::collections::btree_map::Entry::Vacant(e) => {
                    let c = McapChannel::of(&msg.channel)
                        .map_err(|m| perr(format!("channel {}: {m}", msg.channel.topic)))?;
                    if let McapChannel::Cdr(names) = &c {
                        fields.extend(names.iter().cloned());
                    }
                    e.insert(c)
                }
            };
            if let (McapChannel::Json, Ok(serde_json::Value::Object(o))) =
                (ch, serde_json::from_slice::<serde_json::Value>(&msg.data))
            {
                fields.extend(o.keys().cloned());
            }
        }
        let mut log = Log::default();
        let mut last: BTreeMap<String, f64> = BTreeMap::new();
        let name = path.display().to_string();
        for (k, msg) in stream()?.enumerate() {
            let msg = msg.map_err(|e| perr(format!("MCAP message {k}: {e}")))?;
            let topic = msg.channel.topic.clone();
            let t = msg.log_time as f64 * 1e-9;
            let lt = last.entry(topic.clone()).or_insert(f64::NEG_INFINITY);
            let at = || format!("{name} {topic} message {k}");
            if !(t > *lt) {
                log.issue(LogIssue::NonMonotone { at: at(), time_s: t });
                continue;
            }
            *lt = t;
            // each field's value, or the text of a value that is not a finite number
            let values: Vec<(String, Result<f64, String>)> = match channels.get(&msg.channel.id) {
                Some(McapChannel::Cdr(names)) => {
                    let v =
                        cdr::decode(&msg.data, names.len()).map_err(|m| perr(format!("{topic} message {k}: {m}")))?;
                    names
                        .iter()
                        .cloned()
                        .zip(v.map(|x| if x.is_finite() { Ok(x) } else { Err(x.to_string()) }))
                        .collect()
                }
                _ => {
                    let v: serde_json::Value =
                        serde_json::from_slice(&msg.data).map_err(|e| perr(format!("{topic} message {k}: {e}")))?;
                    let Some(obj) = v.as_object() else { continue };
                    obj.iter().map(|(f, x)| (f.clone(), x.as_f64().ok_or_else(|| x.to_string()))).collect()
                }
            };
            for (field, x) in values {
                let full = format!("{topic}.{field}");
                let twin = fields.contains(&format!("meas_{field}"));
                let tgt = map.entries.get(&full).cloned().or_else(|| map.target(&field, twin));
                let Some((sig, f, gauge)) = tgt else { continue };
                if sig == "time_s" {
                    continue;
                }
                match x {
                    Ok(v) => log.push(&at, &sig, t, v, atmosphere_pa, (f, gauge)),
                    Err(value) => {
                        log.issue(LogIssue::BadValue { at: at(), signal: sig.clone(), value, range: "numbers".into() });
                        let s = log.signals.entry(sig).or_default();
                        s.time_s.push(t);
                        s.values.push(f64::NAN);
                    }
                }
            }
        }
        Ok(log)
    }

    /// Reads an MCAP file (see [`Log::from_mcap_bytes`]).
    pub fn read_mcap(path: &Path, map: &ColumnMap, atmosphere_pa: f64) -> Result<Log, SimError> {
        let bytes = crate::files::read_bytes_at_most(path, crate::files::MAX_LOG_BYTES, "a log")?;
        Self::from_mcap_bytes(&bytes, path, map, atmosphere_pa)
    }

    /// Reads a log by its extension: `.mcap`, otherwise CSV.
    pub fn read(path: &Path, map: &ColumnMap, atmosphere_pa: f64) -> Result<Log, SimError> {
        match path.extension().and_then(|e| e.to_str()) {
            Some(e) if e.eq_ignore_ascii_case("mcap") => Self::read_mcap(path, map, atmosphere_pa),
            _ => Self::read_csv(path, map, atmosphere_pa),
        }
    }

    /// A pneu run's trace as a log: its measured signals (`meas_*`), its commands and the
    /// external force, as a real actuator's log would hold them.
    pub fn from_trace(trace: &crate::record::Trace) -> Log {
        let names: Vec<&str> = trace.signals().iter().map(|s| s.name).collect();
        Self::from_columns(&trace.time_s, &names, &trace.columns())
    }

    /// Named columns on one time base (a pneu trace's, or a table's) as a log, by the rules
    /// of the identity map: `meas_X` is `X`, a signal with a `meas_` twin is not read.
    pub fn from_columns(time_s: &[f64], names: &[&str], columns: &[&[f64]]) -> Log {
        let map = ColumnMap::identity();
        let mut log = Log::default();
        for (name, col) in names.iter().zip(columns) {
            let twin = names.iter().any(|m| *m == format!("meas_{name}"));
            if let Some((sig, ..)) = map.target(name, twin) {
                if sig != "time_s" {
                    log.signals.insert(sig, Series { time_s: time_s.to_vec(), values: col.to_vec() });
                }
            }
        }
        log
    }

    /// The signals' names.
    pub fn names(&self) -> Vec<&str> {
        self.signals.keys().map(String::as_str).collect()
    }

    /// Lays the signals `needed` (all required) and `optional` (used when present) on a
    /// grid of `period_s` from the first time all needed signals have started to the last
    /// time all have data. Command signals (`commands`) are held from their last sample, the
    /// others interpolated linearly. Gaps are reported into the log's issues.
    pub fn resample(
        &mut self,
        period_s: f64,
        needed: &[&str],
        optional: &[&str],
        commands: &[&str],
    ) -> Result<Samples, SimError> {
        pneu_core::check::positive("period_s", period_s)?;
        for n in needed {
            if self.signals.get(*n).is_none_or(|s| s.time_s.is_empty()) {
                return Err(SimError::Mismatch(format!(
                    "the log has no {n} (its signals: {}); map one of your columns to it",
                    self.names().join(", ")
                )));
            }
        }
        let used: Vec<&str> =
            needed.iter().chain(optional.iter().filter(|o| self.signals.contains_key(**o))).copied().collect();
        let start = used.iter().map(|n| self.signals[*n].time_s[0]).fold(f64::NEG_INFINITY, f64::max);
        let end = used.iter().map(|n| *self.signals[*n].time_s.last().unwrap_or(&0.0)).fold(f64::INFINITY, f64::min);
        if !(end > start + period_s) {
            return Err(SimError::Mismatch(format!(
                "the log's signals overlap over less than one period ({start} s to {end} s)"
            )));
        }
        let n = ((end - start) / period_s).floor() as usize + 1;
        if n > crate::run::MAX_SAMPLES {
            return Err(SimError::Mismatch(format!(
                "{n} samples at {period_s} s; at most {}",
                crate::run::MAX_SAMPLES
            )));
        }
        let time_s: Vec<f64> = (0..n).map(|k| start + k as f64 * period_s).collect();
        let mut valid = vec![true; n];
        let mut signals = BTreeMap::new();
        let mut gaps = Vec::new();
        for name in &used {
            let s = &self.signals[*name];
            let hold = commands.contains(name);
            let gap = GAP_FACTOR * median_step(&s.time_s).max(period_s);
            let mut out = Vec::with_capacity(n);
            let mut j = 0;
            for (k, &t) in time_s.iter().enumerate() {
                while j + 1 < s.time_s.len() && s.time_s[j + 1] <= t {
                    j += 1;
                }
                let (t0, v0) = (s.time_s[j], s.values[j]);
                let v = match s.time_s.get(j + 1) {
                    _ if hold => v0,
                    Some(&t1) if t > t0 => {
                        let v1 = s.values[j + 1];
                        if t1 - t0 > gap {
                            valid[k] = false;
                        }
                        v0 + (v1 - v0) * (t - t0) / (t1 - t0)
                    }
                    _ => v0,
                };
                if !v.is_finite() {
                    valid[k] = false;
                }
                out.push(if v.is_finite() { v } else { 0.0 });
            }
            for w in s.time_s.windows(2) {
                if w[1] - w[0] > gap && w[1] > start && w[0] < end {
                    gaps.push(LogIssue::Gap { signal: name.to_string(), from_s: w[0], to_s: w[1] });
                }
            }
            signals.insert(name.to_string(), out);
        }
        for g in gaps {
            self.issue(g);
        }
        Ok(Samples { period_s, time_s, signals, valid })
    }
}

/// Largest uncompressed size of one MCAP chunk pneu reads (bytes): pneu writes chunks of a
/// few MiB; a larger claim is refused before anything is allocated for it.
pub const MAX_CHUNK_BYTES: u64 = 256 << 20;

/// MCAP's magic, at both ends of a file.
const MCAP_MAGIC: &[u8; 8] = b"\x89MCAP0\r\n";

fn le_u64(b: &[u8], at: usize) -> Option<u64> {
    Some(u64::from_le_bytes(b.get(at..at + 8)?.try_into().ok()?))
}

/// Checks that every record (opcode, u64 length, body) of `b` fits in `b`, from `start`.
fn check_record_lengths(b: &[u8], start: usize, in_chunk: bool) -> Result<(), String> {
    let mut i = start;
    while i < b.len() {
        if !in_chunk && b.len() - i == 8 && &b[i..] == MCAP_MAGIC {
            return Ok(());
        }
        let len = le_u64(b, i + 1).ok_or_else(|| format!("truncated record header at byte {i}"))?;
        let rest = (b.len() - i - 9) as u64;
        if len > rest {
            return Err(format!("the record at byte {i} claims {len} bytes; {rest} remain"));
        }
        let body = &b[i + 9..i + 9 + len as usize];
        check_prefixed_fields(b[i], body).map_err(|e| format!("the record at byte {i}: {e}"))?;
        if b[i] == 0x06 {
            // chunk: start, end, uncompressed size (u64 each), crc (u32), compression
            // (u32-prefixed string), records (u64-prefixed)
            let clen = body.get(28..32).map(|x| u32::from_le_bytes([x[0], x[1], x[2], x[3]]) as usize);
            let clen = clen.ok_or_else(|| format!("truncated chunk at byte {i}"))?;
            let at = 32usize
                .checked_add(clen)
                .filter(|a| *a <= body.len())
                .ok_or_else(|| format!("truncated chunk at byte {i}"))?;
            let rlen = le_u64(body, at).ok_or_else(|| format!("truncated chunk at byte {i}"))?;
            if rlen > (body.len() - at - 8) as u64 {
                return Err(format!(
                    "the chunk at byte {i} claims {rlen} bytes of records; it has {}",
                    body.len() - at - 8
                ));
            }
            let records = &body[at + 8..at + 8 + rlen as usize];
            let inner =
                |r: &[u8]| check_record_lengths(r, 0, true).map_err(|e| format!("in the chunk at byte {i}: {e}"));
            match &body[32..at] {
                b"" => inner(records)?,
                b"zstd" => {
                    // the reader would allocate the claimed uncompressed size: bounded first,
                    // then the chunk is decompressed within it and its records checked
                    let size = le_u64(body, 16).ok_or_else(|| format!("truncated chunk at byte {i}"))?;
                    if size > MAX_CHUNK_BYTES {
                        return Err(format!(
                            "the chunk at byte {i} claims {size} bytes uncompressed; at most {MAX_CHUNK_BYTES}"
                        ));
                    }
                    let plain = zstd::bulk::decompress(records, size as usize)
                        .map_err(|e| format!("the chunk at byte {i} does not decompress: {e}"))?;
                    if plain.len() as u64 != size {
                        return Err(format!(
                            "the chunk at byte {i} claims {size} bytes uncompressed; it has {}",
                            plain.len()
                        ));
                    }
                    inner(&plain)?;
                }
                other => {
                    return Err(format!(
                        "the chunk at byte {i} is compressed with {:?}; pneu reads uncompressed and zstd chunks",
                        String::from_utf8_lossy(other)
                    ));
                }
            }
        }
        i += 9 + len as usize;
    }
    Ok(())
}

/// One field of an MCAP record, as far as its length matters to the reader.
#[derive(Clone, Copy)]
enum Field {
    /// Fixed-size fields (bytes).
    Fixed(usize),
    /// A u32-prefixed string: the `mcap` reader (0.26) reserves its length before it reads.
    Str,
    /// A u32-prefixed map of u32-prefixed strings.
    StrMap,
    /// A u32-prefixed byte string (a schema's data, borrowed as it is).
    Bytes,
    /// A u32-prefixed array or integer map of fixed-size entries of this many bytes. The
    /// reader reads whole entries while fewer than the prefix's bytes are read, so a length
    /// that is not a multiple of the entry overruns the field and shifts every field after it
    /// (found by `mcap_log` in a chunk index: the shifted compression string claimed 4 GiB).
    Entries(usize),
}

/// The fields an MCAP record of opcode `op` begins with (the MCAP specification's layouts),
/// up to the last length-prefixed one. The `mcap` reader (0.26) reserves a string's claimed
/// length before it reads the bytes, so a corrupt prefix would ask for up to 4 GiB (found by
/// the `identify_logs` fuzz target in schemas and channels, by `mcap_log` in the summary's
/// index records): each must fit in its record.
fn record_layout(op: u8) -> &'static [Field] {
    use Field::{Bytes, Entries, Fixed, Str, StrMap};
    match op {
        0x01 => &[Str, Str],                              // header: profile, library
        0x03 => &[Fixed(2), Str, Str, Bytes],             // schema: id; name, encoding, data
        0x04 => &[Fixed(4), Str, Str, StrMap],            // channel: ids; topic, encoding, metadata
        0x07 => &[Fixed(2), Entries(16)],                 // message index: channel; (time, offset)
        0x08 => &[Fixed(32), Entries(10), Fixed(8), Str], // chunk index: ...; (channel, offset); compression
        0x09 => &[Fixed(16), Str, Str],                   // attachment: times; name, media type
        0x0A => &[Fixed(40), Str, Str],                   // attachment index: ...; name, media type
        0x0B => &[Fixed(42), Entries(10)],                // statistics: counts, times; (channel, count)
        0x0C => &[Str, StrMap],                           // metadata: name, metadata
        0x0D => &[Fixed(16), Str],                        // metadata index: offset, length; name
        _ => &[],
    }
}

fn u32_at(b: &[u8], at: usize) -> Option<usize> {
    b.get(at..at.checked_add(4)?).map(|x| u32::from_le_bytes([x[0], x[1], x[2], x[3]]) as usize)
}

/// Checks that the length-prefixed fields of a record of opcode `op` fit in its `body`.
fn check_prefixed_fields(op: u8, body: &[u8]) -> Result<(), String> {
    let mut at = 0usize;
    for f in record_layout(op) {
        if let Field::Fixed(n) = f {
            at = at.saturating_add(*n);
            continue;
        }
        let n = u32_at(body, at).ok_or("truncated field")?;
        let end = (at + 4).checked_add(n).filter(|e| *e <= body.len());
        let end =
            end.ok_or_else(|| format!("a field claims {n} bytes; {} remain", body.len().saturating_sub(at + 4)))?;
        match f {
            Field::StrMap => {
                // a map: key and value strings, each u32-prefixed, in pairs inside its byte
                // length (an odd string would make the reader take its value from beyond it)
                let (mut j, mut strings) = (at + 4, 0usize);
                while j < end {
                    let k = u32_at(body, j).filter(|k| j + 4 + k <= end).ok_or("a map entry overruns its map")?;
                    j += 4 + k;
                    strings += 1;
                }
                if strings % 2 == 1 {
                    return Err("a map has a key without its value".into());
                }
            }
            Field::Entries(size) if n % size != 0 => {
                return Err(format!("an array of {size}-byte entries claims {n} bytes"));
            }
            _ => {}
        }
        at = end;
    }
    Ok(())
}

/// Checks an MCAP file's magic and record lengths.
fn check_mcap_records(b: &[u8]) -> Result<(), String> {
    if b.len() < 8 || &b[..8] != MCAP_MAGIC {
        return Err("it does not start with the MCAP magic".into());
    }
    check_record_lengths(b, 8, false)
}

fn median_step(t: &[f64]) -> f64 {
    let mut d: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    if d.is_empty() {
        return 0.0;
    }
    let mid = d.len() / 2;
    *d.select_nth_unstable_by(mid, f64::total_cmp).1
}

/// How the messages of one MCAP channel are read.
enum McapChannel {
    /// JSON objects of numbers.
    Json,
    /// CDR messages of these `float64` fields, from the channel's `ros2msg` schema.
    Cdr(Vec<String>),
}

impl McapChannel {
    /// The reading of `channel`, or why pneu cannot read it.
    fn of(channel: &mcap::Channel<'_>) -> Result<McapChannel, String> {
        match channel.message_encoding.as_str() {
            "json" => Ok(McapChannel::Json),
            cdr::MESSAGE_ENCODING => match channel.schema.as_deref() {
                Some(s) if s.encoding == cdr::SCHEMA_ENCODING => {
                    let text =
                        std::str::from_utf8(&s.data).map_err(|_| "its ros2msg schema is not UTF-8".to_string())?;
                    cdr::fields(text).map(McapChannel::Cdr)
                }
                _ => Err("its CDR messages have no ros2msg schema".into()),
            },
            e => Err(format!("encoded as {e:?}; pneu reads JSON channels and CDR channels of float64 fields")),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p() -> &'static Path {
        Path::new("log.csv")
    }

    /// An MCAP file of one record (opcode `op`, `body`) between the magics, read back: the error.
    fn one_record_error(op: u8, body: &[u8]) -> String {
        let mut b = MCAP_MAGIC.to_vec();
        b.push(op);
        b.extend_from_slice(&(body.len() as u64).to_le_bytes());
        b.extend_from_slice(body);
        b.extend_from_slice(MCAP_MAGIC);
        Log::from_mcap_bytes(&b, Path::new("x.mcap"), &ColumnMap::identity(), 1e5).unwrap_err().to_string()
    }

    #[test]
    fn a_summary_index_string_beyond_its_record_is_refused_before_the_reader_reserves_it() {
        // the mcap_log fuzz finding: a chunk index (in the summary, after the data) whose
        // compression string claims 0xFFFF0000 bytes made the reader reserve 4 GiB
        let mut body = vec![0u8; 32]; // times, chunk offset and length
        body.extend_from_slice(&0u32.to_le_bytes()); // no message index offsets
        body.extend_from_slice(&0u64.to_le_bytes()); // message index length
        body.extend_from_slice(&0xFFFF_0000u32.to_le_bytes()); // the compression string
        let e = one_record_error(0x08, &body);
        assert!(e.contains("a field claims 4294901760 bytes"), "{e}");
    }

    #[test]
    fn a_field_length_beyond_its_record_is_refused_before_the_reader_reserves_it() {
        // a schema record whose name claims 0xFFFF0000 bytes (the identify_logs fuzz finding:
        // the mcap reader reserved 4 GiB for it)
        let e = one_record_error(0x03, &[1u8, 0, 0x00, 0x00, 0xFF, 0xFF, 0, 0, 0, 0]);
        assert!(e.contains("a field claims 4294901760 bytes"), "{e}");
        // a channel whose metadata map holds an entry longer than the map
        let mut body = vec![1u8, 0, 1, 0];
        for s in ["/t", "json"] {
            body.extend_from_slice(&(s.len() as u32).to_le_bytes());
            body.extend_from_slice(s.as_bytes());
        }
        body.extend_from_slice(&8u32.to_le_bytes());
        body.extend_from_slice(&1000u32.to_le_bytes());
        body.extend_from_slice(b"abcd");
        let e = one_record_error(0x04, &body);
        assert!(e.contains("a map entry overruns its map"), "{e}");
    }

    #[test]
    fn csv_columns_map_by_name_and_unit_in_any_order() {
        let text = "# a comment\nP2 [bar g];t_ms;x_mm;P1 [bar g];uA;uB\n1;0;0;2;5;5\n1;2;0.5;2;5.5;4.5\n1;4;1;2;6;4\n";
        let map = ColumnMap::new([
            ("t_ms", "time_s:ms"),
            ("x_mm", "position_m:mm"),
            ("P1 [bar g]", "pressure_p_pa:bar_g"),
            ("P2 [bar g]", "pressure_n_pa:bar_g"),
            ("uA", "voltage_p_v"),
            ("uB", "voltage_n_v"),
        ])
        .unwrap();
        let mut log = Log::from_csv_text(text, p(), &map, 1e5).unwrap();
        assert!(log.issues.is_empty(), "{:?}", log.issues);
        assert_eq!(log.signals["pressure_p_pa"].values, vec![3e5; 3]);
        assert_eq!(log.signals["position_m"].values, vec![0.0, 5e-4, 1e-3]);
        let s = log.resample(1e-3, &["position_m", "pressure_p_pa"], &["velocity_m_s"], &["voltage_p_v"]).unwrap();
        assert_eq!(s.time_s.len(), 5);
        assert!((s.get("position_m").unwrap()[1] - 2.5e-4).abs() < 1e-15);
        assert!(s.valid.iter().all(|v| *v));
    }

    #[test]
    fn bad_rows_are_reported_not_dropped_silently() {
        let text = "time_s,position_m,pressure_p_pa\n0,0,2e5\n0.001,0,nan\n0.001,0,2e5\n0.002,0,-5\n0.003,0,2e5\n0.1,0,2e5\n0.101,0,2e5\n";
        let mut log = Log::from_csv_text(text, p(), &ColumnMap::identity(), 1e5).unwrap();
        let msgs: Vec<String> = log.issues.iter().map(|i| i.to_string()).collect();
        assert!(msgs.iter().any(|m| m.contains("log.csv:4") && m.contains("does not increase")), "{msgs:?}");
        assert!(msgs.iter().any(|m| m.contains("log.csv:3") && m.contains("pressure_p_pa")), "{msgs:?}");
        assert!(msgs.iter().any(|m| m.contains("log.csv:5") && m.contains("-5")), "{msgs:?}");
        let s = log.resample(1e-3, &["position_m", "pressure_p_pa"], &[], &[]).unwrap();
        assert!(log.issues.iter().any(|i| matches!(i, LogIssue::Gap { from_s, .. } if *from_s == 0.003)));
        // samples next to the bad value and inside the gap are invalid, the others valid
        assert!(!s.valid[2] && !s.valid[50] && s.valid[0] && s.valid[100]);
        let e = Log::from_csv_text("t,x\n0,1\n", p(), &ColumnMap::identity(), 1e5).unwrap_err().to_string();
        assert!(e.contains("no time column"), "{e}");
        let e = ColumnMap::new([("x", "position_m:furlong")]).unwrap_err().to_string();
        assert!(e.contains("furlong") && e.contains("mm"), "{e}");
    }
}
