//! The size of a run before it is run: how many samples [`crate::simulate`] would produce.
//!
//! A run's samples are the multiples of `1 / sample_rate_hz` strictly inside each mode plus
//! the mode's two event instants (and a stall apex), so their number follows from the mode
//! boundaries alone. [`estimate`] computes those boundaries (the cheap, sample-free part of
//! the run: the cycles' timing) and counts the samples by arithmetic, so a front end can
//! refuse, or warn about, a run whose output would not fit before spending the time.

use crate::analysis::checks;
use crate::error::ParamError;
use crate::model::Model;
use crate::motion::run::{Motion, SimulationParams, run_cycles};
use crate::pipeline::evaluate::RunOptions;

/// The size of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunEstimate {
    /// Samples the run produces (rows of its trajectory): exact, or at most one more per
    /// stalled cycle (a stall apex that falls on a sampling instant is counted twice).
    pub samples: u64,
    /// Modes (Phase I or Phase II spans) the run goes through.
    pub modes: u64,
    /// Simulated time from the start to the end of the run [s].
    pub duration_s: f64,
    /// Whether the run starts at all (no static geometric check fails).
    pub started: bool,
}

/// Number of `k / rate` (k a non-negative integer) with `t0 < k / rate < t1`, exactly as
/// the sampler enumerates them (the same floating-point arithmetic).
pub fn samples_between(t0: f64, t1: f64, rate: f64) -> u64 {
    let usable = rate > 0.0 && t1 > t0 && t0.is_finite() && t1.is_finite();
    if !usable {
        return 0;
    }
    if t1 * rate > 1e15 {
        // Beyond exact integer steps of f64: the count is only an estimate anyway.
        return ((t1 - t0) * rate) as u64;
    }
    let at = |k: u64| k as f64 / rate;
    // First k with k / rate > t0.
    let mut k0 = (t0 * rate).floor().max(0.0) as u64;
    while at(k0) <= t0 {
        k0 += 1;
    }
    while k0 > 0 && at(k0 - 1) > t0 {
        k0 -= 1;
    }
    // Last k with k / rate < t1.
    let mut k1 = (t1 * rate).ceil().max(0.0) as u64;
    while k1 > 0 && at(k1) >= t1 {
        k1 -= 1;
    }
    while at(k1 + 1) < t1 {
        k1 += 1;
    }
    if at(k1) < t1 && k1 >= k0 {
        k1 - k0 + 1
    } else {
        0
    }
}

/// The size of the run [`crate::simulate`] would make of `model` with `params`, without
/// making it (cost: the cycles' timing, no samples).
pub fn estimate(model: &Model, params: &SimulationParams) -> Result<RunEstimate, ParamError> {
    estimate_with(model, params, &RunOptions::default())
}

/// [`estimate`] of the run [`crate::run`] makes with `options`: a failing static check that
/// `options` allows does not stop it.
pub fn estimate_with(
    model: &Model,
    params: &SimulationParams,
    options: &RunOptions,
) -> Result<RunEstimate, ParamError> {
    params.validate()?;
    let statics = checks::static_checks(model);
    if statics
        .iter()
        .any(|c| !c.ok && c.kind.stops_run() && !options.allowed.contains(&c.kind))
    {
        return Ok(RunEstimate {
            samples: 0,
            modes: 0,
            duration_s: 0.0,
            started: false,
        });
    }
    let mut sim = Motion::empty(model, params);
    run_cycles(&mut sim);
    let rate = params.sample_rate_hz;
    let mut samples = 0u64;
    let mut modes = 0u64;
    for span in &sim.spans {
        for (t0, t1) in [(span.t1s, span.t1e), (span.t1e, span.t2e)] {
            modes += 1;
            samples = samples
                .saturating_add(2)
                .saturating_add(samples_between(t0, t1, rate));
        }
        if !span.completed {
            samples = samples.saturating_add(1); // the stall apex
        }
    }
    Ok(RunEstimate {
        samples,
        modes,
        duration_s: sim.end_time_s,
        started: true,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn count_matches_enumeration() {
        for &(t0, t1, rate) in &[
            (0.0f64, 0.5f64, 2.0f64),
            (0.0, 1.0, 10.0),
            (0.1, 0.3, 10.0),
            (0.138426, 0.52, 1000.0),
            (1.0 / 3.0, 2.0 / 3.0, 3.0),
            (0.0, 0.0, 5.0),
            (2.5, 2.5000001, 1e6),
        ] {
            let mut n = 0u64;
            let mut k = (t0 * rate).floor() as u64;
            loop {
                let t = k as f64 / rate;
                k += 1;
                if t <= t0 {
                    continue;
                }
                if t >= t1 {
                    break;
                }
                n += 1;
            }
            assert_eq!(samples_between(t0, t1, rate), n, "{t0} {t1} {rate}");
        }
        assert_eq!(samples_between(0.0, 1.0, 0.0), 0);
        assert_eq!(samples_between(0.0, 1e300, 1e6), u64::MAX);
        assert_eq!(samples_between(0.0, 1e12, 1e6), 1_000_000_000_000_000_000);
    }
}
