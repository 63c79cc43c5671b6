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
    pub fn col(&self, name: &str) -> Result<&[f64], crate::SimError> {
        self.column(name).ok_or_else(|| crate::SimError::Unknown {
            kind: "signal",
            name: name.to_string(),
            known: self.signals.iter().map(|s| s.name.to_string()).collect(),
        })
    }

    /// Every column, in signal order.
    pub fn columns(&self) -> Vec<&[f64]> {
        self.columns.iter().map(Vec::as_slice).collect()
    }

    /// Takes the columns out (for zero-copy hand-over to Python).
    pub fn into_columns(self) -> (Vec<f64>, Vec<Signal>, Vec<Vec<f64>>) {
        (self.time_s, self.signals, self.columns)
    }
}
