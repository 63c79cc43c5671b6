//! JSON Lines export of a trace (`.jsonl`): one JSON object per sample,
//! `{"time_s": 0.002, "position_m": ..., ...}`, for `pandas.read_json(path, lines=True)` and
//! log tools that take one record a line. A non-finite value is `null` (JSON has no NaN).
//! It is also the worked example of adding an output format (`docs/extending.md`): this file
//! and one line in [`WRITERS`](super::WRITERS).

use super::{Head, RowWriter, Signal, TraceWriter, WriteSeek};

/// The JSON Lines format (`.jsonl`).
#[derive(Debug, Clone, Copy)]
pub struct JsonLines;

impl TraceWriter for JsonLines {
    fn name(&self) -> &'static str {
        "jsonl"
    }

    fn open<'w>(&self, head: &Head<'_>, out: &'w mut dyn WriteSeek) -> std::io::Result<Box<dyn RowWriter + 'w>> {
        Ok(Box::new(Lines { out, signals: head.signals.to_vec() }))
    }
}

/// The lines of a JSON Lines log, one object a row.
struct Lines<'w> {
    out: &'w mut dyn WriteSeek,
    signals: Vec<Signal>,
}

impl RowWriter for Lines<'_> {
    fn row(&mut self, t_s: f64, values: &[f64]) -> std::io::Result<()> {
        super::check_width(values, self.signals.len())?;
        let number = |v: f64| if v.is_finite() { format!("{v}") } else { "null".to_string() };
        write!(self.out, "{{\"time_s\":{}", number(t_s))?;
        for (s, v) in self.signals.iter().zip(values) {
            write!(self.out, ",\"{}\":{}", s.name, number(*v))?;
        }
        writeln!(self.out, "}}")
    }

    fn finish(self: Box<Self>) -> std::io::Result<()> {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use std::collections::BTreeMap;

    use super::*;
    use crate::record::{Columns, Signal};

    #[test]
    fn one_object_a_sample_with_null_for_non_finite_values() {
        let signals = [Signal { name: "position_m", group: "state" }, Signal { name: "z3_n", group: "controller" }];
        let (y, z) = ([0.0, 1.5e-3], [f64::NAN, -2.0]);
        let meta = BTreeMap::new();
        let cols = Columns { time_s: &[0.0, 0.002], signals: &signals, columns: &[&y, &z], metadata: &meta };
        let mut out = std::io::Cursor::new(Vec::new());
        crate::record::write_columns(&JsonLines, &cols, &mut out).expect("writes");
        let text = String::from_utf8(out.into_inner()).expect("utf-8");
        let lines: Vec<serde_json::Value> = text.lines().map(|l| serde_json::from_str(l).expect("JSON")).collect();
        assert_eq!(lines.len(), 2);
        assert_eq!(lines[0]["z3_n"], serde_json::Value::Null);
        assert_eq!(lines[1]["time_s"], 0.002);
        assert_eq!(lines[1]["position_m"], 1.5e-3);
        assert_eq!(lines[1]["z3_n"], -2.0);
        let short = Columns { columns: &[&y], ..cols };
        assert!(crate::record::write_columns(&JsonLines, &short, &mut std::io::Cursor::new(Vec::new())).is_err());
    }
}
