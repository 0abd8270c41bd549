//! Feasibility limits of the Phase I actuation: the range of the profile's parameter (the
//! rate for `constant_rate`) over which a design passes every check, each bound with the
//! check that sets it.
//!
//! The parameter is scanned on a geometric grid, every feasible/infeasible transition is
//! bracketed, and each bracket is bisected to the requested relative tolerance; the check
//! that fails just outside the bound is the one that sets it.

use serde::{Deserialize, Serialize};

use crate::error::ParamError;
use crate::model::gait::Gait;
use crate::model::profile::Profile;

/// One bound of the feasible range.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Bound {
    /// Parameter value at the bound, in the profile's unit.
    pub value: f64,
    /// Name of the check that fails just beyond the bound, or `scan_limit` when nothing
    /// failed up to the end of the scanned range.
    pub check: String,
}

/// The feasible range of one actuation parameter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Limits {
    /// Dotted config key of the parameter, e.g. `gait.profile.rate_mps`.
    pub parameter: String,
    /// Unit of the parameter.
    pub unit: String,
    /// Least feasible value.
    pub lower: Bound,
    /// Largest feasible value.
    pub upper: Bound,
    /// Feasible sub-intervals found by the scan (more than one means the feasible set is
    /// not an interval; `lower` and `upper` then describe the first).
    pub intervals: usize,
}

/// What one design evaluation says: feasible, or the name of the first failing check.
pub type Verdict = Result<(), String>;

/// The actuation parameter of a profile: its config key, unit, and a setter.
pub fn parameter_of(profile: &Profile) -> (&'static str, &'static str) {
    match profile {
        Profile::ConstantRate { .. } => ("gait.profile.rate_mps", "m/s"),
        Profile::ConstantAcceleration { .. } => ("gait.profile.acceleration_mps2", "m/s^2"),
        Profile::Smooth { .. } => ("gait.profile.end_rate_mps", "m/s"),
        // The largest knot, the others scaled with it (the spline's shape kept).
        Profile::Spline { .. } => ("gait.profile.rates_mps", "m/s"),
    }
}

/// `gait` with its actuation parameter set to `value`.
pub fn with_parameter(gait: &Gait, value: f64) -> Gait {
    let mut g = gait.clone();
    match &mut g.profile {
        Profile::ConstantRate { rate_mps } => *rate_mps = value,
        Profile::ConstantAcceleration {
            acceleration_mps2, ..
        } => *acceleration_mps2 = value,
        Profile::Smooth { end_rate_mps, .. } => *end_rate_mps = value,
        Profile::Spline { rates_mps } => {
            let top = rates_mps.iter().copied().fold(0.0, f64::max);
            for v in rates_mps.iter_mut() {
                *v *= value / top;
            }
        }
    }
    g
}

/// Finds the feasible range of the actuation parameter of `gait` in [lo, hi] (both > 0),
/// scanning `scan_points` geometric points, then bisecting each bound to `rel_tol`.
/// `evaluate` runs one design.
pub fn actuation_limits(
    gait: &Gait,
    lo: f64,
    hi: f64,
    scan_points: usize,
    rel_tol: f64,
    evaluate: impl Fn(&Gait) -> Verdict + Sync,
) -> Result<Limits, ParamError> {
    let (key, unit) = parameter_of(&gait.profile);
    if !(lo > 0.0 && hi > lo && scan_points >= 2) {
        return Err(ParamError::new(
            key,
            format!("[{lo}, {hi}]"),
            "scan range must satisfy 0 < lo < hi",
        ));
    }
    let ratio = (hi / lo).powf(1.0 / (scan_points - 1) as f64);
    let mut values: Vec<f64> = (0..scan_points)
        .map(|i| lo * ratio.powi(i as i32))
        .collect();
    // The scan ends exactly at hi (not at a rounding of lo * ratio^(n-1)).
    values[scan_points - 1] = hi;
    let verdicts: Vec<Verdict> = values
        .iter()
        .map(|&v| evaluate(&with_parameter(gait, v)))
        .collect();
    let first = verdicts.iter().position(|v| v.is_ok()).ok_or_else(|| {
        ParamError::new(
            key,
            format!("[{lo}, {hi}]"),
            format!(
                "no feasible value in the scanned range; at the ends: {} / {}",
                verdicts[0].clone().err().unwrap_or_default(),
                verdicts[scan_points - 1].clone().err().unwrap_or_default()
            ),
        )
    })?;
    let last = first
        + verdicts[first..]
            .iter()
            .position(|v| v.is_err())
            .unwrap_or(scan_points - first)
        - 1;
    let intervals = {
        let mut n = 0;
        let mut prev = false;
        for v in &verdicts {
            if v.is_ok() && !prev {
                n += 1;
            }
            prev = v.is_ok();
        }
        n
    };
    let bisect = |mut good: f64, mut bad: f64, mut why: String| {
        while (good - bad).abs() > rel_tol * good.abs() {
            let mid = 0.5 * (good + bad);
            match evaluate(&with_parameter(gait, mid)) {
                Ok(()) => good = mid,
                Err(c) => {
                    bad = mid;
                    why = c;
                }
            }
        }
        Bound {
            value: good,
            check: why,
        }
    };
    let lower = if first == 0 {
        Bound {
            value: values[0],
            check: "scan_limit".into(),
        }
    } else {
        bisect(
            values[first],
            values[first - 1],
            verdicts[first - 1].clone().unwrap_err(),
        )
    };
    let upper = if last + 1 == scan_points {
        Bound {
            value: values[last],
            check: "scan_limit".into(),
        }
    } else {
        bisect(
            values[last],
            values[last + 1],
            verdicts[last + 1].clone().unwrap_err(),
        )
    };
    Ok(Limits {
        parameter: key.to_string(),
        unit: unit.to_string(),
        lower,
        upper,
        intervals,
    })
}
