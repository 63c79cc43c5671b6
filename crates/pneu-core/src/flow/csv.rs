//! Flow-table CSV format (feature `std`): load and save [`FlowTable`]s.
//!
//! The format is "long": one line per table entry, in any order, under a fixed header.
//! Blank lines and lines starting with `#` are ignored. Units are in the column names.
//!
//! ```text
//! # measured on bench 2, 2026-05-01
//! pressure_pa,voltage_v,mass_flow_kg_s
//! 100000,0,0
//! 100000,0.5,0
//! ...
//! ```
//! The entries must fill the full grid (every pressure × every voltage exactly once); the table
//! is then validated as by [`FlowTable::new`].

extern crate std;
use std::fmt;
use std::string::String;
use std::vec::Vec;

use crate::Real;
use crate::error::ParamError;
use crate::flow::table::FlowTable;

/// The header line of the CSV format.
pub const CSV_HEADER: &str = "pressure_pa,voltage_v,mass_flow_kg_s";

/// An error while reading a flow-table CSV. Lines are numbered from 1.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum CsvError {
    /// The first non-comment line is not [`CSV_HEADER`].
    Header {
        /// Line number.
        line: usize,
    },
    /// A line does not have exactly three fields.
    FieldCount {
        /// Line number.
        line: usize,
        /// Number of fields found.
        found: usize,
    },
    /// A field is not a number.
    Field {
        /// Line number.
        line: usize,
        /// Column name.
        column: &'static str,
    },
    /// The same (pressure, voltage) appears twice.
    Duplicate {
        /// Line number of the second occurrence.
        line: usize,
    },
    /// A grid cell has no entry.
    Missing {
        /// Pressure of the missing cell (Pa).
        pressure_pa: f64,
        /// Voltage of the missing cell (V).
        voltage_v: f64,
    },
    /// The entries cannot fill a grid: a full grid of `pressures × voltages` needs exactly
    /// that many entries. Checked before the grid is allocated, so a file of scattered points
    /// is refused at once.
    Incomplete {
        /// Entries in the file.
        entries: usize,
        /// Distinct pressures.
        pressures: usize,
        /// Distinct voltages.
        voltages: usize,
    },
    /// A value is out of its physical range (a pressure `<= 0`).
    Range {
        /// Line number.
        line: usize,
        /// Column name.
        column: &'static str,
    },
    /// The grid is complete but fails table validation.
    Invalid(ParamError),
}

impl fmt::Display for CsvError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CsvError::Header { line } => write!(f, "line {line}: expected header `{CSV_HEADER}`"),
            CsvError::FieldCount { line, found } => write!(f, "line {line}: expected 3 fields, found {found}"),
            CsvError::Field { line, column } => write!(f, "line {line}: field {column} is not a finite number"),
            CsvError::Incomplete { entries, pressures, voltages } => write!(
                f,
                "{entries} entries cannot fill the {pressures} pressures x {voltages} voltages grid they span \
                 (a full grid has every pressure at every voltage once)"
            ),
            CsvError::Range { line, column } => write!(f, "line {line}: {column} must be > 0 (absolute)"),
            CsvError::Duplicate { line } => write!(f, "line {line}: duplicate (pressure_pa, voltage_v) entry"),
            CsvError::Missing { pressure_pa, voltage_v } => {
                write!(f, "no entry for pressure_pa = {pressure_pa}, voltage_v = {voltage_v}")
            }
            CsvError::Invalid(e) => write!(f, "invalid table: {e}"),
        }
    }
}

impl std::error::Error for CsvError {}

impl From<ParamError> for CsvError {
    fn from(e: ParamError) -> Self {
        CsvError::Invalid(e)
    }
}

const COLUMNS: [&str; 3] = ["pressure_pa", "voltage_v", "mass_flow_kg_s"];

/// The largest grid a CSV may describe (pressures × voltages).
pub const MAX_GRID_CELLS: usize = 10_000_000;

impl<T: Real> FlowTable<T, Vec<T>> {
    /// Parses the CSV format above into a validated table with the given neutral voltage (V).
    pub fn from_csv(text: &str, neutral_voltage_v: T) -> Result<Self, CsvError> {
        let mut header_seen = false;
        let mut rows: Vec<(f64, f64, f64, usize)> = Vec::new();
        for (k, raw) in text.lines().enumerate() {
            let line = k + 1;
            // a UTF-8 byte-order mark, as spreadsheet exports write it
            let s = if k == 0 { raw.trim_start_matches('\u{feff}') } else { raw }.trim();
            if s.is_empty() || s.starts_with('#') {
                continue;
            }
            if !header_seen {
                let norm: String = s.chars().filter(|c| !c.is_whitespace()).collect();
                if norm != CSV_HEADER {
                    return Err(CsvError::Header { line });
                }
                header_seen = true;
                continue;
            }
            let fields: Vec<&str> = s.split(',').map(str::trim).collect();
            if fields.len() != 3 {
                return Err(CsvError::FieldCount { line, found: fields.len() });
            }
            let mut v = [0.0; 3];
            for (c, f) in fields.iter().enumerate() {
                v[c] = f.parse::<f64>().map_err(|_| CsvError::Field { line, column: COLUMNS[c] })?;
                if !v[c].is_finite() {
                    return Err(CsvError::Field { line, column: COLUMNS[c] });
                }
            }
            if !(v[0] > 0.0) {
                return Err(CsvError::Range { line, column: COLUMNS[0] });
            }
            rows.push((v[0], v[1], v[2], line));
        }
        if !header_seen {
            return Err(CsvError::Header { line: 1 });
        }
        let axis = |sel: fn(&(f64, f64, f64, usize)) -> f64| {
            let mut a: Vec<f64> = rows.iter().map(sel).collect();
            a.sort_by(f64::total_cmp);
            a.dedup();
            a
        };
        let ps = axis(|r| r.0);
        let us = axis(|r| r.1);
        let (np, nu) = (ps.len(), us.len());
        // a grid far larger than the entries cannot be filled: refuse it before allocating it
        // (60 000 scattered points span a 3.6e9-cell grid); a near-complete one is allocated so
        // that the first missing cell can be named
        match np.checked_mul(nu) {
            Some(cells) if cells <= MAX_GRID_CELLS && cells <= 4 * rows.len().max(1) => {}
            _ => return Err(CsvError::Incomplete { entries: rows.len(), pressures: np, voltages: nu }),
        }
        let mut q: Vec<Option<f64>> = std::vec![None; np * nu];
        for &(p, u, f, line) in &rows {
            let i = ps.partition_point(|&x| x < p);
            let j = us.partition_point(|&x| x < u);
            let cell = &mut q[i * nu + j];
            if cell.is_some() {
                return Err(CsvError::Duplicate { line });
            }
            *cell = Some(f);
        }
        let mut data: Vec<T> = Vec::with_capacity(np + nu + np * nu);
        data.extend(ps.iter().map(|&x| T::from_f64(x)));
        data.extend(us.iter().map(|&x| T::from_f64(x)));
        for (idx, c) in q.iter().enumerate() {
            match c {
                Some(f) => data.push(T::from_f64(*f)),
                None => return Err(CsvError::Missing { pressure_pa: ps[idx / nu], voltage_v: us[idx % nu] }),
            }
        }
        Ok(FlowTable::new(np, nu, data, neutral_voltage_v)?)
    }

    /// Builds an owned table from separate axes and a row-major flow array.
    pub fn from_axes(
        pressures_pa: &[T],
        voltages_v: &[T],
        flows_kg_s: &[T],
        neutral_voltage_v: T,
    ) -> Result<Self, ParamError> {
        let cells = pressures_pa.len().saturating_mul(voltages_v.len());
        if flows_kg_s.len() != cells {
            // checked here, so that the error counts the flows, not the whole buffer
            return Err(ParamError::Shape { field: "flows_kg_s", expected: cells, found: flows_kg_s.len() });
        }
        let mut data = Vec::with_capacity(pressures_pa.len() + voltages_v.len() + flows_kg_s.len());
        data.extend_from_slice(pressures_pa);
        data.extend_from_slice(voltages_v);
        data.extend_from_slice(flows_kg_s);
        FlowTable::new(pressures_pa.len(), voltages_v.len(), data, neutral_voltage_v)
    }
}

impl<T: Real, S: AsRef<[T]>> FlowTable<T, S> {
    /// Writes the table in the CSV format above (full `f64` precision, round-trips exactly).
    pub fn to_csv(&self) -> String {
        use std::fmt::Write;
        let mut out = String::new();
        let _ = writeln!(out, "# pneu flow table: mass flow into the chamber; pressures absolute");
        let _ = writeln!(out, "{CSV_HEADER}");
        let nu = self.voltages_v().len();
        for (i, p) in self.pressures_pa().iter().enumerate() {
            for (j, u) in self.voltages_v().iter().enumerate() {
                let q = self.flows_kg_s()[i * nu + j];
                let _ = writeln!(out, "{:?},{:?},{:?}", p.to_f64(), u.to_f64(), q.to_f64());
            }
        }
        out
    }

    /// Copies the table into an owned (`Vec`-backed) table.
    pub fn to_owned_table(&self) -> FlowTable<T, Vec<T>> {
        let n = self.pressures_pa().len();
        let m = self.voltages_v().len();
        let mut d = Vec::with_capacity(n + m + n * m);
        d.extend_from_slice(self.pressures_pa());
        d.extend_from_slice(self.voltages_v());
        d.extend_from_slice(self.flows_kg_s());
        FlowTable::from_valid(n, m, d, self.neutral_voltage_v())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::flow::default_table;

    #[test]
    fn csv_round_trip_is_exact() {
        let t = default_table::<f64>();
        let back = FlowTable::<f64, Vec<f64>>::from_csv(&t.to_csv(), 5.0).unwrap();
        assert_eq!(back.flows_kg_s(), t.flows_kg_s());
        assert_eq!(back.pressures_pa(), t.pressures_pa());
        assert_eq!(back.voltages_v(), t.voltages_v());
    }

    #[test]
    fn scattered_points_are_refused_before_the_grid_is_allocated() {
        // issue 19 R1: 60 000 lines, each a new pressure and voltage, made the loader allocate
        // a 3.6e9-cell grid (57.6 GB) and abort
        let mut text = std::string::String::from("pressure_pa,voltage_v,mass_flow_kg_s\n");
        for i in 0..60_000 {
            text.push_str(&std::format!("{},{},0\n", 1e5 + i as f64, i as f64 * 1e-4));
        }
        let e = FlowTable::<f64, Vec<f64>>::from_csv(&text, 5.0).unwrap_err();
        assert_eq!(e, CsvError::Incomplete { entries: 60_000, pressures: 60_000, voltages: 60_000 });
    }

    #[test]
    fn non_finite_and_negative_values_name_their_line_and_a_bom_is_accepted() {
        for (bad, line, column) in
            [("1e5,0,nan", 3, "mass_flow_kg_s"), ("1e5,inf,0", 3, "voltage_v"), ("1e400,0,0", 3, "pressure_pa")]
        {
            let text = std::format!("pressure_pa,voltage_v,mass_flow_kg_s\n2e5,0,0\n{bad}\n");
            assert_eq!(FlowTable::<f64, Vec<f64>>::from_csv(&text, 5.0).unwrap_err(), CsvError::Field { line, column });
        }
        let text = "pressure_pa,voltage_v,mass_flow_kg_s\n-1e5,0,0\n";
        assert_eq!(
            FlowTable::<f64, Vec<f64>>::from_csv(text, 5.0).unwrap_err(),
            CsvError::Range { line: 2, column: "pressure_pa" }
        );
        let t = default_table::<f64>();
        let bom = std::format!("\u{feff}{}", t.to_csv());
        assert!(FlowTable::<f64, Vec<f64>>::from_csv(&bom, 5.0).is_ok());
    }

    #[test]
    fn csv_errors_carry_line_and_field() {
        let bad = "# c\npressure_pa,voltage_v,mass_flow_kg_s\n1e5,0,0\n1e5,x,0\n";
        assert_eq!(
            FlowTable::<f64, Vec<f64>>::from_csv(bad, 5.0).unwrap_err(),
            CsvError::Field { line: 4, column: "voltage_v" }
        );
        let bad = "p,u,q\n";
        assert_eq!(FlowTable::<f64, Vec<f64>>::from_csv(bad, 5.0).unwrap_err(), CsvError::Header { line: 1 });
        let bad = "pressure_pa,voltage_v,mass_flow_kg_s\n1e5,0,0\n1e5,10,1\n7e5,0,-1\n";
        assert_eq!(
            FlowTable::<f64, Vec<f64>>::from_csv(bad, 5.0).unwrap_err(),
            CsvError::Missing { pressure_pa: 7e5, voltage_v: 10.0 }
        );
        let bad = "pressure_pa,voltage_v,mass_flow_kg_s\n1e5,0,0\n1e5,0,0\n";
        assert_eq!(FlowTable::<f64, Vec<f64>>::from_csv(bad, 5.0).unwrap_err(), CsvError::Duplicate { line: 3 });
        let bad = "pressure_pa,voltage_v,mass_flow_kg_s\n1e5,0,1\n1e5,10,0\n7e5,0,-1\n7e5,10,1\n";
        assert!(matches!(
            FlowTable::<f64, Vec<f64>>::from_csv(bad, 5.0).unwrap_err(),
            CsvError::Invalid(ParamError::NotMonotonic { row: 0, index: 1, .. })
        ));
        let bad = "pressure_pa,voltage_v,mass_flow_kg_s\n1e5,0\n";
        assert_eq!(
            FlowTable::<f64, Vec<f64>>::from_csv(bad, 5.0).unwrap_err(),
            CsvError::FieldCount { line: 2, found: 2 }
        );
    }
}
