//! [`SimError`]: the one error type of pneu-sim. Every variant says what failed and where: the
//! parameter and its bound, the file and line, the simulated time, the quantity and its limit.

use std::fmt;
use std::path::PathBuf;

use pneu_core::ParamError;

/// Which side of a limit an infeasible value is on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Bound {
    /// The value is below the least the bench can do.
    Minimum,
    /// The value is above the most the bench can do.
    Maximum,
}

/// `x` with four significant digits, as a person reads it: `4343`, `0.02500`, `4.383e5`.
pub fn sig4(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let e = x.abs().log10().floor();
    if (-3.0..4.0).contains(&e) { format!("{x:.*}", (3.0 - e).max(0.0) as usize) } else { format!("{x:.3e}") }
}

/// A failed bench, scenario or run.
#[derive(Debug)]
#[non_exhaustive]
pub enum SimError {
    /// A parameter is invalid (named, with its bound).
    Param(ParamError),
    /// A parameter is invalid, in a named part of a bench or scenario (`valves`, `controller`).
    In {
        /// The part (`valves`, `controller`, `scenario`, ...).
        part: &'static str,
        /// The parameter error.
        source: ParamError,
    },
    /// The parts of a bench, or a bench and a scenario, do not fit together.
    Mismatch(String),
    /// A scenario asks for more than the bench can do (refused unless allowed).
    Infeasible {
        /// The quantity (`external force`, `Kpneu reference`, `position reference`).
        quantity: &'static str,
        /// Its SI unit (`N`, `N/m`, `m`).
        unit: &'static str,
        /// The requested value (SI).
        value: f64,
        /// Which side of the limit the value is on.
        bound: Bound,
        /// The limit it breaks (SI).
        limit: f64,
        /// When it is asked for (s).
        time_s: f64,
        /// Why the limit is what it is.
        reason: String,
        /// What would make the scenario feasible.
        fix: String,
    },
    /// The servovalve model gives no usable flow table at this supply.
    Table {
        /// Which valve.
        valve: &'static str,
        /// The bench's supply (Pa absolute).
        supply_pa: f64,
        /// The table row's chamber pressure (Pa absolute).
        pressure_pa: f64,
        /// The voltage where the flow decreases (V).
        voltage_v: f64,
    },
    /// The plant state became non-finite at `time_s`.
    NonFinite {
        /// Simulated time (s).
        time_s: f64,
        /// Which state.
        state: &'static str,
    },
    /// A file could not be read or written.
    Io {
        /// File.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// A file is malformed or does not match its schema (an unknown field, a wrong type).
    Parse {
        /// File.
        path: PathBuf,
        /// Line (1-based), when known.
        line: Option<usize>,
        /// What is wrong, naming the field.
        message: String,
    },
    /// An invalid value of a file, located: the file, and the line that sets it when that
    /// file does (not when it comes from the bench it `extends` or a default).
    At {
        /// File.
        path: PathBuf,
        /// Line (1-based) of the value, when the file sets it.
        line: Option<usize>,
        /// What is wrong.
        source: Box<SimError>,
    },
    /// No shipped bench, scenario or signal has this name.
    Unknown {
        /// What was looked up (`bench`, `scenario`, `signal`).
        kind: &'static str,
        /// The name asked for.
        name: String,
        /// The names that exist.
        known: Vec<String>,
    },
}

impl fmt::Display for SimError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SimError::Param(e) => write!(f, "invalid parameter: {e}"),
            SimError::In { part, source } => write!(f, "invalid parameter in [{part}]: {source}"),
            SimError::Mismatch(m) => write!(f, "mismatch: {m}"),
            SimError::Infeasible { quantity, unit, value, bound, limit, time_s, reason, fix } => write!(
                f,
                "infeasible scenario: {quantity} = {} {unit} at t = {} s is {} {} {unit} ({reason}). {fix}; \
                 or pass allow_infeasible (--allow-infeasible) to run it anyway",
                sig4(*value),
                sig4(*time_s),
                match bound {
                    Bound::Minimum => "below the minimum",
                    Bound::Maximum => "above the maximum",
                },
                sig4(*limit)
            ),
            SimError::Table { valve, supply_pa, pressure_pa, voltage_v } => write!(
                f,
                "the {valve} model gives no flow table monotone in voltage at supply {supply_pa} Pa: \
                 the flow decreases at chamber pressure {pressure_pa} Pa, voltage {voltage_v} V"
            ),
            SimError::NonFinite { time_s, state } => {
                write!(f, "plant state {state} became non-finite at t = {time_s} s")
            }
            SimError::Io { path, source } => {
                // an error of an atomic write names its path already
                let (p, e) = (path.display().to_string(), source.to_string());
                if e.starts_with(&format!("{p}: ")) { write!(f, "{e}") } else { write!(f, "{p}: {e}") }
            }
            SimError::Parse { path, line: Some(l), message } => write!(f, "{}:{l}: {message}", path.display()),
            SimError::Parse { path, line: None, message } => write!(f, "{}: {message}", path.display()),
            SimError::At { path, line: Some(l), source } => write!(f, "{}:{l}: {source}", path.display()),
            SimError::At { path, line: None, source } => {
                write!(
                    f,
                    "{}: {source} (not set in this file: from the bench it extends, or a default)",
                    path.display()
                )
            }
            SimError::Unknown { kind, name, known } => {
                write!(f, "unknown {kind} {name:?}; known: {}", known.join(", "))
            }
        }
    }
}

impl std::error::Error for SimError {}

impl From<ParamError> for SimError {
    fn from(e: ParamError) -> Self {
        SimError::Param(e)
    }
}

impl SimError {
    /// The `(part, field)` an invalid-parameter error names; the part is `None` when unknown.
    pub fn field(&self) -> Option<(Option<&'static str>, &'static str)> {
        match self {
            SimError::Param(e) => Some((None, e.field())),
            SimError::In { part, source } => Some((Some(*part), source.field())),
            SimError::At { source, .. } => source.field(),
            _ => None,
        }
    }

    /// Locates this error in the file `path` whose text is `text`: the line of
    /// `[part]`'s `field = ...` (the first line setting `field` when the part is unknown).
    /// Errors that name no field, or are located already, are returned as they are.
    pub fn located(self, path: &std::path::Path, text: &str) -> SimError {
        match self.field() {
            Some((part, field)) if !matches!(self, SimError::At { .. }) => {
                let line = locate(text, part, field).or_else(|| locate(text, None, field));
                SimError::At { path: path.into(), line, source: Box::new(self) }
            }
            _ => self,
        }
    }
}

/// The 1-based line of `field = ...` in TOML `text`, inside the table `[part]` (or any of its
/// sub-tables, `[part.model]`) when `part` is given; a top-level `bench` part means the lines
/// before the first table. Inline tables (`velocity = { kind = ..., cutoff_hz = 0 }`) count.
fn locate(text: &str, part: Option<&str>, field: &str) -> Option<usize> {
    let mut table = String::new();
    let in_part = |t: &str| match part {
        None => true,
        Some("bench") => t.is_empty(),
        Some(p) => t == p || t.starts_with(&format!("{p}.")),
    };
    for (i, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("").trim();
        if let Some(h) = line.strip_prefix('[') {
            table = h.trim_start_matches('[').trim_end_matches(']').trim().to_string();
            continue;
        }
        if !in_part(&table) {
            continue;
        }
        let sets = |s: &str| {
            s.split([',', '{']).any(|kv| kv.split('=').next().is_some_and(|k| k.trim() == field) && kv.contains('='))
        };
        if sets(line) {
            return Some(i + 1);
        }
    }
    None
}

/// Tags a parameter error with the part of the bench it comes from.
pub(crate) fn within(part: &'static str) -> impl Fn(ParamError) -> SimError {
    move |source| SimError::In { part, source }
}

#[cfg(test)]
mod tests {
    #[test]
    fn sig4_gives_four_significant_digits() {
        let cases = [
            (4342.8, "4343"),
            (-5000.0, "-5000"),
            (0.025, "0.02500"),
            (1.0, "1.000"),
            (62569.0, "6.257e4"),
            (438_000.0, "4.380e5"),
            (1e-5, "1.000e-5"),
            (0.0, "0"),
        ];
        for (x, want) in cases {
            assert_eq!(super::sig4(x), want, "{x}");
        }
    }
}
