//! JSON Lines export of a trace (`.jsonl`): one JSON object per sample,
//! `{"time_s": 0.002, "position_m": ..., ...}`, for `pandas.read_json(path, lines=True)` and
//! log tools that take one record a line. A non-finite value is `null` (JSON has no NaN).
//! It is also the worked example of adding an output format (`docs/extending.md`): this file
//! and one line in [`WRITERS`](super::WRITERS).

use std::io::Write;

use super::{Columns, TraceWriter};

/// The JSON Lines format (`.jsonl`).
#[derive(Debug, Clone, Copy)]
pub struct JsonLines;

impl TraceWriter for JsonLines {
    fn name(&self) -> &'static str {
        "jsonl"
    }

    fn write(&self, cols: &Columns<'_>, out: &mut dyn Write) -> std::io::Result<()> {
        cols.check()?;
        let number = |v: f64| if v.is_finite() { format!("{v}") } else { "null".to_string() };
        for (i, t) in cols.time_s.iter().enumerate() {
            write!(out, "{{\"time_s\":{}", number(*t))?;
            for (s, c) in cols.signals.iter().zip(cols.columns) {
                write!(out, ",\"{}\":{}", s.name, number(c[i]))?;
            }
            writeln!(out, "}}")?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use std::collections::BTreeMap;

    use super::*;
    use crate::record::Signal;

    #[test]
    fn one_object_a_sample_with_null_for_non_finite_values() {
        let signals = [Signal { name: "position_m", group: "state" }, Signal { name: "z3_n", group: "controller" }];
        let (y, z) = ([0.0, 1.5e-3], [f64::NAN, -2.0]);
        let meta = BTreeMap::new();
        let cols = Columns { time_s: &[0.0, 0.002], signals: &signals, columns: &[&y, &z], metadata: &meta };
        let mut out = Vec::new();
        JsonLines.write(&cols, &mut out).expect("writes");
        let text = String::from_utf8(out).expect("utf-8");
        let lines: Vec<serde_json::Value> = text.lines().map(|l| serde_json::from_str(l).expect("JSON")).collect();
        assert_eq!(lines.len(), 2);
        assert_eq!(lines[0]["z3_n"], serde_json::Value::Null);
        assert_eq!(lines[1]["time_s"], 0.002);
        assert_eq!(lines[1]["position_m"], 1.5e-3);
        assert_eq!(lines[1]["z3_n"], -2.0);
        let short = Columns { columns: &[&y], ..cols };
        assert!(JsonLines.write(&short, &mut Vec::new()).is_err());
    }
}
