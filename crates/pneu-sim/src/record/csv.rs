//! CSV export of a [`Trace`]: a header of column names with units, one row per sample.

use std::io::Write;
use std::path::Path;

use super::{Trace, write_atomic};

/// Writes `trace` as CSV to `out`.
pub fn write_csv(trace: &Trace, out: &mut dyn Write) -> std::io::Result<()> {
    write!(out, "time_s")?;
    for s in trace.signals() {
        write!(out, ",{}", s.name)?;
    }
    writeln!(out)?;
    let cols: Vec<&[f64]> = trace.signals().iter().map(|s| trace.col(s.name)).collect();
    for (i, t) in trace.time_s.iter().enumerate() {
        write!(out, "{t}")?;
        for c in &cols {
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
