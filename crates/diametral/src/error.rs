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

/// A number as short, readable text (like C's `%.6g`, for messages): the shortest
/// round-trip form when it is short (`0.2`, `71.25`, `1000`), otherwise six significant
/// digits, in exponent form below 1e-4 and from 1e6 on (`1e-310`, `2.5e300`, `0.3` for
/// 0.30000000000000004). Never hundreds of digits.
pub fn fmt_num(x: f64) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    if x == 0.0 {
        return "0".to_string();
    }
    let mag = x.abs().log10().floor();
    let plain = (-4.0..6.0).contains(&mag);
    let short = format!("{x}");
    if plain && short.len() <= 10 {
        return short;
    }
    if plain {
        let decimals = (5.0 - mag).max(0.0) as usize;
        let s = format!("{x:.decimals$}");
        let s = if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        };
        return s;
    }
    let s = format!("{x:.5e}");
    let (mantissa, exp) = s.split_once('e').unwrap_or((&s, "0"));
    let mantissa = if mantissa.contains('.') {
        mantissa.trim_end_matches('0').trim_end_matches('.')
    } else {
        mantissa
    };
    format!("{mantissa}e{exp}")
}

/// Checks that `value` is finite and strictly positive.
pub(crate) fn positive(field: &str, value: f64) -> Result<(), ParamError> {
    if !value.is_finite() {
        return Err(ParamError::new(
            field,
            fmt_num(value),
            "must be a finite number",
        ));
    }
    if value <= 0.0 {
        return Err(ParamError::new(field, fmt_num(value), "must be > 0"));
    }
    Ok(())
}

/// Checks that `value` is finite and non-negative.
pub(crate) fn non_negative(field: &str, value: f64) -> Result<(), ParamError> {
    if !value.is_finite() {
        return Err(ParamError::new(
            field,
            fmt_num(value),
            "must be a finite number",
        ));
    }
    if value < 0.0 {
        return Err(ParamError::new(field, fmt_num(value), "must be >= 0"));
    }
    Ok(())
}

/// Checks that `value` is finite.
pub(crate) fn finite(field: &str, value: f64) -> Result<(), ParamError> {
    if !value.is_finite() {
        return Err(ParamError::new(
            field,
            fmt_num(value),
            "must be a finite number",
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::fmt_num;

    #[test]
    fn numbers_in_messages_are_short() {
        assert_eq!(fmt_num(0.2), "0.2");
        assert_eq!(fmt_num(71.25), "71.25");
        assert_eq!(fmt_num(1000.0), "1000");
        assert_eq!(fmt_num(1e6), "1e6");
        assert_eq!(fmt_num(1e-310), "1e-310");
        assert_eq!(fmt_num(-2.5e300), "-2.5e300");
        assert_eq!(fmt_num(0.1 + 0.2), "0.3");
        assert_eq!(fmt_num(71.234567891), "71.2346");
        assert_eq!(fmt_num(f64::MAX), "1.79769e308");
        assert_eq!(fmt_num(f64::NAN), "NaN");
        for x in [1e-300, 3.3e-7, 0.123456789, 12345.6789, 9.99999e5, 1e300] {
            assert!(fmt_num(x).len() <= 12, "{x}: {}", fmt_num(x));
            let back: f64 = fmt_num(x).parse().unwrap();
            assert!((back - x).abs() <= 1e-5 * x.abs(), "{x}");
        }
    }
}
