//! Parameter checks for the simulator's own parameter structs; they return core's
//! [`ParamError`] so that every invalid parameter reads the same way.

use pneu_core::ParamError;

/// `value > 0` and finite.
pub fn positive(field: &'static str, value: f64) -> Result<f64, ParamError> {
    greater(field, value, 0.0)
}

/// `value >= 0` and finite.
pub fn non_negative(field: &'static str, value: f64) -> Result<f64, ParamError> {
    if !value.is_finite() {
        return Err(ParamError::NotFinite { field });
    }
    if value >= 0.0 {
        Ok(value)
    } else {
        Err(ParamError::TooSmall { field, value, bound: 0.0, inclusive: true, rule: "" })
    }
}

/// `value > bound` and finite.
pub fn greater(field: &'static str, value: f64, bound: f64) -> Result<f64, ParamError> {
    if !value.is_finite() {
        return Err(ParamError::NotFinite { field });
    }
    if value > bound {
        Ok(value)
    } else {
        Err(ParamError::TooSmall { field, value, bound, inclusive: false, rule: "" })
    }
}
