//! CSV export of a trace: a header of column names with units (`time_s,position_m,...`), one
//! row per sample, numbers as Rust prints them (shortest round-trip form).

use super::{Head, RowWriter, TraceWriter, WriteSeek};

/// The CSV format (`.csv`).
#[derive(Debug, Clone, Copy)]
pub struct Csv;

impl TraceWriter for Csv {
    fn name(&self) -> &'static str {
        "csv"
    }

    fn open<'w>(&self, head: &Head<'_>, out: &'w mut dyn WriteSeek) -> std::io::Result<Box<dyn RowWriter + 'w>> {
        write!(out, "time_s")?;
        for s in head.signals {
            write!(out, ",{}", s.name)?;
        }
        writeln!(out)?;
        Ok(Box::new(Rows { out, width: head.signals.len() }))
    }
}

/// The rows of a CSV log.
struct Rows<'w> {
    out: &'w mut dyn WriteSeek,
    width: usize,
}

impl RowWriter for Rows<'_> {
    fn row(&mut self, t_s: f64, values: &[f64]) -> std::io::Result<()> {
        super::check_width(values, self.width)?;
        write!(self.out, "{t_s}")?;
        for v in values {
            write!(self.out, ",{v}")?;
        }
        writeln!(self.out)
    }

    fn finish(self: Box<Self>) -> std::io::Result<()> {
        Ok(())
    }
}
