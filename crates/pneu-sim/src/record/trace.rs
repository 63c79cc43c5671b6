//! [`Trace`]: a run's recorded signals as named columns with units, one row per controller
//! sample.

/// A named, unit-carrying signal.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Signal {
    /// Column name, with its unit suffix (`position_m`, `pressure_p_pa`, ...).
    pub name: &'static str,
    /// Group for log channels (`state`, `measurement`, `reference`, `command`, `controller`, ...).
    pub group: &'static str,
}

/// Unit suffixes of signal names and their units, longest suffix first where one ends
/// another (`_n_per_m` before `_m`).
const UNITS: [(&str, &str); 15] = [
    ("_n_per_m_s", "N/(m·s)"),
    ("_n_s_per_m", "N·s/m"),
    ("_n_per_m", "N/m"),
    ("_m_s2", "m/s²"),
    ("_m_s3", "m/s³"),
    ("_kg_s", "kg/s"),
    ("_m_s", "m/s"),
    ("_n_s", "N·s"),
    ("_kg", "kg"),
    ("_pa", "Pa"),
    ("_k", "K"),
    ("_n", "N"),
    ("_m", "m"),
    ("_v", "V"),
    ("_s", "s"),
];

/// The unit a signal name's suffix declares (`position_m` -> `m`, `pressure_p_pa` -> `Pa`),
/// or `""` for a code or a ratio (`valve_p`, `valve_command`).
pub fn unit_of(name: &str) -> &'static str {
    UNITS.iter().find(|(suffix, _)| name.ends_with(suffix)).map_or("", |(_, u)| u)
}

impl Signal {
    /// Its unit (see [`unit_of`]).
    pub fn unit(&self) -> &'static str {
        unit_of(self.name)
    }
}

/// Recorded columns of a run. All columns have the same length as `time_s`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Trace {
    /// Sample times (s).
    pub time_s: Vec<f64>,
    signals: Vec<Signal>,
    columns: Vec<Vec<f64>>,
}

impl Trace {
    /// An empty trace with these signals, room reserved for `rows` samples.
    pub fn new(signals: Vec<Signal>, rows: usize) -> Self {
        Trace {
            time_s: Vec::with_capacity(rows),
            columns: signals.iter().map(|_| Vec::with_capacity(rows)).collect(),
            signals,
        }
    }

    /// Appends one row; `values` in the order of the signals.
    pub fn push(&mut self, t_s: f64, values: &[f64]) {
        debug_assert_eq!(values.len(), self.columns.len());
        self.time_s.push(t_s);
        for (c, v) in self.columns.iter_mut().zip(values) {
            c.push(*v);
        }
    }

    /// The signals, in column order.
    pub fn signals(&self) -> &[Signal] {
        &self.signals
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.time_s.len()
    }

    /// `true` with no rows.
    pub fn is_empty(&self) -> bool {
        self.time_s.is_empty()
    }

    /// A column by name.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.signals.iter().position(|s| s.name == name).map(|i| self.columns[i].as_slice())
    }

    /// A column by name; an unknown name is an error that lists the known ones.
    pub fn col(&self, name: &str) -> Result<&[f64], crate::error::SimError> {
        self.column(name).ok_or_else(|| crate::error::SimError::Unknown {
            kind: "signal",
            name: name.to_string(),
            known: self.signals.iter().map(|s| s.name.to_string()).collect(),
        })
    }

    /// Calls `f` with each row in time order: its time (s) and its values in signal order.
    pub fn for_each_row(&self, mut f: impl FnMut(f64, &[f64])) {
        let mut row = vec![0.0; self.columns.len()];
        for (i, &t) in self.time_s.iter().enumerate() {
            for (v, c) in row.iter_mut().zip(&self.columns) {
                *v = c[i];
            }
            f(t, &row);
        }
    }

    /// Every column, in signal order.
    pub fn columns(&self) -> Vec<&[f64]> {
        self.columns.iter().map(Vec::as_slice).collect()
    }

    /// A trace from named columns read back (a pickle, a file): `known` gives each name's
    /// signal (the run's list of what it records, `run::signals::known`; a name it does not
    /// know is an error), and every column must be as long as `time_s`.
    pub fn from_columns(
        time_s: Vec<f64>,
        columns: Vec<(String, Vec<f64>)>,
        known: impl Fn(&str) -> Option<Signal>,
    ) -> Result<Trace, crate::error::SimError> {
        let mut signals = Vec::with_capacity(columns.len());
        let mut cols = Vec::with_capacity(columns.len());
        for (name, c) in columns {
            let s = known(&name).ok_or_else(|| crate::error::SimError::Unknown {
                kind: "signal",
                name: name.clone(),
                known: vec!["the columns pneu records (SimResult.signals)".into()],
            })?;
            if c.len() != time_s.len() {
                return Err(crate::error::SimError::Mismatch(format!(
                    "trace column {name:?} has {} rows, time_s has {}",
                    c.len(),
                    time_s.len()
                )));
            }
            signals.push(s);
            cols.push(c);
        }
        Ok(Trace { time_s, signals, columns: cols })
    }

    /// Takes the columns out (for zero-copy hand-over to Python).
    pub fn into_columns(self) -> (Vec<f64>, Vec<Signal>, Vec<Vec<f64>>) {
        (self.time_s, self.signals, self.columns)
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn units_follow_the_name_suffixes() {
        use super::unit_of;
        for (n, u) in [
            ("position_m", "m"),
            ("velocity_m_s", "m/s"),
            ("kcl_n_per_m", "N/m"),
            ("bcl_n_s_per_m", "N·s/m"),
            ("pressure_p_pa", "Pa"),
            ("qm_a_kg_s", "kg/s"),
            ("supply_air_kg", "kg"),
            ("temperature_p_k", "K"),
            ("z3_n", "N"),
            ("voltage_p_v", "V"),
            ("valve_p", ""),
        ] {
            assert_eq!(unit_of(n), u, "{n}");
        }
    }
}
