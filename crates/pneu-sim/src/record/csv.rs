//! CSV export of a [`Trace`]: a header of column names with units, one row per sample.

use std::io::Write;
use std::path::Path;

use super::{Signal, Trace, write_atomic};

/// Writes `trace` as CSV to `out`.
pub fn write_csv(trace: &Trace, out: &mut dyn Write) -> std::io::Result<()> {
    let cols: Vec<&[f64]> = trace.columns();
    write_columns_csv(&trace.time_s, trace.signals(), &cols, out)
}

/// Writes columns (one per signal, each as long as `time_s`) as CSV to `out`.
pub fn write_columns_csv(
    time_s: &[f64],
    signals: &[Signal],
    cols: &[&[f64]],
    out: &mut dyn Write,
) -> std::io::Result<()> {
    if cols.len() != signals.len() || cols.iter().any(|c| c.len() != time_s.len()) {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            "every signal column must be as long as time_s",
        ));
    }
    write!(out, "time_s")?;
    for s in signals {
        write!(out, ",{}", s.name)?;
    }
    writeln!(out)?;
    for (i, t) in time_s.iter().enumerate() {
        write!(out, "{t}")?;
        for c in cols {
            write!(out, ",{}", c[i])?;
        }
        writeln!(out)?;
    }
    Ok(())
}

/// Writes `trace` as CSV to `path`, atomically.
pub fn save_csv(trace: &Trace, path: &Path) -> std::io::Result<()> {
    write_atomic(path, |w| write_csv(trace, w))
}

/// Writes columns as CSV to `path`, atomically.
pub fn save_columns_csv(time_s: &[f64], signals: &[Signal], cols: &[&[f64]], path: &Path) -> std::io::Result<()> {
    write_atomic(path, |w| write_columns_csv(time_s, signals, cols, w))
}
