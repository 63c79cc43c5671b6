//! CSV export of a trace: a header of column names with units (`time_s,position_m,...`), one
//! row per sample, numbers as Rust prints them (shortest round-trip form).

use std::io::Write;

use super::{Columns, TraceWriter};

/// The CSV format (`.csv`).
#[derive(Debug, Clone, Copy)]
pub struct Csv;

impl TraceWriter for Csv {
    fn name(&self) -> &'static str {
        "csv"
    }

    fn write(&self, cols: &Columns<'_>, out: &mut dyn Write) -> std::io::Result<()> {
        cols.check()?;
        write!(out, "time_s")?;
        for s in cols.signals {
            write!(out, ",{}", s.name)?;
        }
        writeln!(out)?;
        for (i, t) in cols.time_s.iter().enumerate() {
            write!(out, "{t}")?;
            for c in cols.columns {
                write!(out, ",{}", c[i])?;
            }
            writeln!(out)?;
        }
        Ok(())
    }
}
