//! [`ParamError`]: the one error type of the crate, returned by every validating constructor.
//!
//! Every variant names the offending parameter (by its field name, with its unit suffix) and,
//! where there is one, the bound it broke, so a message reads for example
//! `kcl_n_per_m = 100 must be > 125 (Kcl > M, eq. (43) of \[Abry16\])`.

use core::fmt;

use crate::Real;

/// An invalid parameter, rejected at construction.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum ParamError {
    /// The value is NaN or infinite.
    NotFinite {
        /// Parameter name.
        field: &'static str,
    },
    /// The value is below its lower bound (`value > bound`, or `>=` when `inclusive`).
    TooSmall {
        /// Parameter name.
        field: &'static str,
        /// The rejected value (SI units).
        value: f64,
        /// The bound it must exceed.
        bound: f64,
        /// Whether `value == bound` is allowed.
        inclusive: bool,
        /// Where the bound comes from (empty for a plain physical bound).
        rule: &'static str,
    },
    /// The value is above its upper bound (`value < bound`, or `<=` when `inclusive`).
    TooLarge {
        /// Parameter name.
        field: &'static str,
        /// The rejected value (SI units).
        value: f64,
        /// The bound it must stay below.
        bound: f64,
        /// Whether `value == bound` is allowed.
        inclusive: bool,
        /// Where the bound comes from (empty for a plain physical bound).
        rule: &'static str,
    },
    /// A grid axis is not strictly increasing at `index`.
    NotSorted {
        /// Axis name.
        field: &'static str,
        /// First index `i` with `axis[i] <= axis[i-1]`.
        index: usize,
    },
    /// A table row decreases where it must be non-decreasing.
    NotMonotonic {
        /// Table name.
        field: &'static str,
        /// Row (pressure index).
        row: usize,
        /// Column (voltage index) `j` with `q[row][j] < q[row][j-1]`.
        index: usize,
    },
    /// An array has the wrong length.
    Shape {
        /// Array name.
        field: &'static str,
        /// Required length (or minimum length).
        expected: usize,
        /// Actual length.
        found: usize,
    },
    /// A target that no physical state realises (e.g. a negative air mass).
    Infeasible {
        /// Parameter or result name.
        field: &'static str,
        /// Why it is infeasible.
        reason: &'static str,
    },
}

impl ParamError {
    /// The name of the offending parameter.
    pub fn field(&self) -> &'static str {
        match *self {
            ParamError::NotFinite { field }
            | ParamError::TooSmall { field, .. }
            | ParamError::TooLarge { field, .. }
            | ParamError::NotSorted { field, .. }
            | ParamError::NotMonotonic { field, .. }
            | ParamError::Shape { field, .. }
            | ParamError::Infeasible { field, .. } => field,
        }
    }
}

/// A number as a reader wants it: plain, except beyond 1e15 or below 1e-4 in magnitude,
/// where the 300 digits of `1e308` would hide the message.
struct Num(f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let a = self.0.abs();
        if a.is_finite() && (a >= 1e15 || (a < 1e-4 && a > 0.0)) {
            write!(f, "{:e}", self.0)
        } else {
            write!(f, "{}", self.0)
        }
    }
}

fn rule_suffix(f: &mut fmt::Formatter<'_>, rule: &str) -> fmt::Result {
    if rule.is_empty() { Ok(()) } else { write!(f, " ({rule})") }
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            ParamError::NotFinite { field } => write!(f, "{field} must be finite (got NaN or inf)"),
            ParamError::TooSmall { field, value, bound, inclusive, rule } => {
                let op = if inclusive { ">=" } else { ">" };
                write!(f, "{field} = {} must be {op} {}", Num(value), Num(bound))?;
                rule_suffix(f, rule)
            }
            ParamError::TooLarge { field, value, bound, inclusive, rule } => {
                let op = if inclusive { "<=" } else { "<" };
                write!(f, "{field} = {} must be {op} {}", Num(value), Num(bound))?;
                rule_suffix(f, rule)
            }
            ParamError::NotSorted { field, index } => {
                write!(f, "{field} must be strictly increasing (fails at index {index})")
            }
            ParamError::NotMonotonic { field, row, index } => {
                write!(f, "{field} must be non-decreasing in voltage (row {row} decreases at column {index})")
            }
            ParamError::Shape { field, expected, found } => {
                write!(f, "{field} has length {found}, expected {expected}")
            }
            ParamError::Infeasible { field, reason } => write!(f, "{field} is infeasible: {reason}"),
        }
    }
}

impl core::error::Error for ParamError {}

/// Checks that `value` is finite.
pub fn finite<T: Real>(field: &'static str, value: T) -> Result<T, ParamError> {
    if value.is_finite() { Ok(value) } else { Err(ParamError::NotFinite { field }) }
}

/// Checks `value > bound` (strict), after finiteness.
pub fn greater<T: Real>(field: &'static str, value: T, bound: T, rule: &'static str) -> Result<T, ParamError> {
    finite(field, value)?;
    if value > bound {
        Ok(value)
    } else {
        Err(ParamError::TooSmall { field, value: value.to_f64(), bound: bound.to_f64(), inclusive: false, rule })
    }
}

/// Checks `value > 0`, after finiteness.
pub fn positive<T: Real>(field: &'static str, value: T) -> Result<T, ParamError> {
    greater(field, value, T::ZERO, "")
}

/// Checks `value >= 0`, after finiteness.
pub fn non_negative<T: Real>(field: &'static str, value: T) -> Result<T, ParamError> {
    finite(field, value)?;
    if value >= T::ZERO {
        Ok(value)
    } else {
        Err(ParamError::TooSmall { field, value: value.to_f64(), bound: 0.0, inclusive: true, rule: "" })
    }
}

/// Checks `0 < value <= hi`: positive and within a plausible physical range, so that the
/// models' intermediate products stay finite in `f32` and `f64` (issue 19, R10: a mass of
/// 5e-324 kg or a gas constant of 1e308 made the laws non-finite without a flag).
pub(crate) fn plausible<T: Real>(field: &'static str, value: T, hi: f64) -> Result<T, ParamError> {
    positive(field, value)?;
    if value.to_f64() <= hi {
        Ok(value)
    } else {
        Err(ParamError::TooLarge {
            field,
            value: value.to_f64(),
            bound: hi,
            inclusive: true,
            rule: "a plausible physical range",
        })
    }
}

/// Checks `lo <= value <= hi` (both plausible physical bounds).
pub(crate) fn between<T: Real>(field: &'static str, value: T, lo: f64, hi: f64) -> Result<T, ParamError> {
    finite(field, value)?;
    if value.to_f64() < lo {
        return Err(ParamError::TooSmall {
            field,
            value: value.to_f64(),
            bound: lo,
            inclusive: true,
            rule: "a plausible physical range",
        });
    }
    plausible(field, value, hi)
}

/// The plausible ranges of physical parameters, one place for every model.
pub(crate) mod bounds {
    /// Specific gas constant (J/(kg·K)): hydrogen is 4124.
    pub const GAS_CONSTANT: (f64, f64) = (1.0, 1e5);
    /// Gas temperature (K).
    pub const TEMPERATURE: (f64, f64) = (1.0, 1e4);
    /// Ratio of specific heats: above 1, at most 3 (monatomic gases are 5/3).
    pub const HEAT_CAPACITY_RATIO_MAX: f64 = 3.0;
    /// Absolute pressure (Pa): 1000 bar.
    pub const PRESSURE_MAX: f64 = 1e8;
    /// Moving mass (kg).
    pub const MASS: (f64, f64) = (1e-6, 1e6);
    /// Piston or orifice area (m²): a 3.5 m bore.
    pub const AREA_MAX: f64 = 10.0;
    /// Closed-loop stiffness (N/m) and damping (N·s/m).
    pub const TUNING_MAX: f64 = 1e12;
}

/// Checks `value < bound` (strict), after finiteness.
pub(crate) fn less<T: Real>(field: &'static str, value: T, bound: T, rule: &'static str) -> Result<T, ParamError> {
    finite(field, value)?;
    if value < bound {
        Ok(value)
    } else {
        Err(ParamError::TooLarge { field, value: value.to_f64(), bound: bound.to_f64(), inclusive: false, rule })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    extern crate std;
    use std::string::ToString;

    #[test]
    fn messages_name_field_and_bound() {
        let e = greater("kcl_n_per_m", 100.0_f64, 125.0, "Kcl > M, eq. (43) of [Abry16]").unwrap_err();
        assert_eq!(e.field(), "kcl_n_per_m");
        assert_eq!(e.to_string(), "kcl_n_per_m = 100 must be > 125 (Kcl > M, eq. (43) of [Abry16])");
        let e = positive("mass_kg", f64::NAN).unwrap_err();
        assert_eq!(e, ParamError::NotFinite { field: "mass_kg" });
        assert!(non_negative("b", 0.0_f32).is_ok());
        assert!(less("x", 1.0_f32, 1.0, "").is_err());
    }
}
