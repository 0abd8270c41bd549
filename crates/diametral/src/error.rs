//! Errors of the library: every invalid parameter names its field, value and allowed range.

use thiserror::Error;

/// An invalid model parameter, with enough context for one clear message.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("{field} = {value} is invalid: {allowed}")]
pub struct ParamError {
    /// Dotted config path of the offending field, e.g. `robot.leg_length_m`.
    pub field: String,
    /// The offending value, formatted.
    pub value: String,
    /// The allowed range or rule, in words (e.g. `must be > 0`).
    pub allowed: String,
}

impl ParamError {
    /// Builds an error for `field` holding `value` that violates `allowed`.
    pub fn new(field: &str, value: impl std::fmt::Display, allowed: impl Into<String>) -> Self {
        Self {
            field: field.to_string(),
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }
}

/// Checks that `value` is finite and strictly positive.
pub(crate) fn positive(field: &str, value: f64) -> Result<(), ParamError> {
    if !value.is_finite() {
        return Err(ParamError::new(field, value, "must be a finite number"));
    }
    if value <= 0.0 {
        return Err(ParamError::new(field, value, "must be > 0"));
    }
    Ok(())
}

/// Checks that `value` is finite and non-negative.
pub(crate) fn non_negative(field: &str, value: f64) -> Result<(), ParamError> {
    if !value.is_finite() {
        return Err(ParamError::new(field, value, "must be a finite number"));
    }
    if value < 0.0 {
        return Err(ParamError::new(field, value, "must be >= 0"));
    }
    Ok(())
}

/// Checks that `value` is finite.
pub(crate) fn finite(field: &str, value: f64) -> Result<(), ParamError> {
    if !value.is_finite() {
        return Err(ParamError::new(field, value, "must be a finite number"));
    }
    Ok(())
}
