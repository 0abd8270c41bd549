//! Phase I actuation of the rear leg, r1(t): the input a user prescribes.
//!
//! Time `t` is measured from the start of each Phase I. Every profile is monotone
//! (r1-dot >= 0), so Phase I ends at the unique time where r1 reaches its end value.

use serde::{Deserialize, Serialize};

use crate::error::{ParamError, finite, non_negative, positive};
use crate::model::spline::{MAX_KNOTS, RateSpline};

/// How the rear leg's extension r1 is driven during Phase I.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Profile {
    /// The paper's actuation: r1-dot constant, r1-ddot = 0.
    ConstantRate {
        /// Extension rate [m/s], > 0. Default 0.25 (the paper's simulations).
        rate_mps: f64,
    },
    /// r1-ddot constant: r1 = r_{1,0} + v0 t + a t^2 / 2.
    ConstantAcceleration {
        /// Extension rate at the start of Phase I [m/s], >= 0.
        start_rate_mps: f64,
        /// Constant extension acceleration [m/s^2]; may be negative if the rate stays
        /// positive until Phase I ends.
        acceleration_mps2: f64,
    },
    /// A smooth change of rate, with zero r1-ddot at both ends of the blend:
    /// r1-dot = v0 + (v1 - v0)(3 s^2 - 2 s^3), s = t / T, then v1 after T. r1(t) is the
    /// unique polynomial of degree <= 5 meeting r1, r1-dot, r1-ddot at t = 0 and t = T.
    Smooth {
        /// Rate at the start of Phase I [m/s], >= 0.
        start_rate_mps: f64,
        /// Rate at the end of the blend [m/s], >= 0.
        end_rate_mps: f64,
        /// Blend duration T [s]; `None` solves T so the blend ends exactly when Phase I
        /// ends: T = 2 (r_end - r_{1,0}) / (v0 + v1).
        duration_s: Option<f64>,
    },
    /// The rate r1-dot as a monotone piecewise cubic (PCHIP) through K knots equispaced in
    /// normalised Phase I time t / T (see [`crate::model::spline`]): r1, r1-dot and r1-ddot are
    /// continuous and closed form, and T = travel / (mean rate) exactly. Equal knots are
    /// exactly `constant_rate`.
    Spline {
        /// Knot rates [m/s], 1 to [`crate::model::spline::MAX_KNOTS`] values, each > 0; knot i sits
        /// at t = i T / (K - 1).
        rates_mps: Vec<f64>,
    },
}

impl Default for Profile {
    fn default() -> Self {
        Profile::ConstantRate { rate_mps: 0.25 }
    }
}

/// r1 and its first two time derivatives at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Extension {
    /// r1 [m].
    pub r: f64,
    /// r1-dot [m/s].
    pub rate: f64,
    /// r1-ddot [m/s^2].
    pub accel: f64,
}

/// A profile bound to its Phase I: start extension and the extension where Phase I ends.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoundProfile {
    kind: Kind,
    r_start: f64,
    /// Duration of Phase I [s].
    pub duration_s: f64,
}

// The spline variant holds its knots inline (a few hundred bytes) so a bound profile stays
// `Copy`, like the modes that hold it; it is built once per design.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    Rate { v: f64 },
    Accel { v0: f64, a: f64 },
    Smooth { v0: f64, v1: f64, t_blend: f64 },
    Spline { s: RateSpline, t_total: f64 },
}

impl Profile {
    /// Validates the profile's own numbers (field names are under `gait.profile`).
    pub fn validate(&self) -> Result<(), ParamError> {
        match *self {
            Profile::ConstantRate { rate_mps } => positive("gait.profile.rate_mps", rate_mps),
            Profile::ConstantAcceleration {
                start_rate_mps,
                acceleration_mps2,
            } => {
                non_negative("gait.profile.start_rate_mps", start_rate_mps)?;
                finite("gait.profile.acceleration_mps2", acceleration_mps2)
            }
            Profile::Smooth {
                start_rate_mps,
                end_rate_mps,
                duration_s,
            } => {
                non_negative("gait.profile.start_rate_mps", start_rate_mps)?;
                non_negative("gait.profile.end_rate_mps", end_rate_mps)?;
                if let Some(d) = duration_s {
                    positive("gait.profile.duration_s", d)?;
                }
                if end_rate_mps == 0.0 && (start_rate_mps == 0.0 || duration_s.is_some()) {
                    return Err(ParamError::new(
                        "gait.profile.end_rate_mps",
                        end_rate_mps,
                        "must be > 0 (with a rate that ends at 0 Phase I never finishes)",
                    ));
                }
                Ok(())
            }
            Profile::Spline { ref rates_mps } => {
                if rates_mps.is_empty() || rates_mps.len() > MAX_KNOTS {
                    return Err(ParamError::new(
                        "gait.profile.rates_mps",
                        format!("{rates_mps:?}"),
                        format!("must hold 1 to {MAX_KNOTS} knot rates"),
                    ));
                }
                for (i, &v) in rates_mps.iter().enumerate() {
                    positive(&format!("gait.profile.rates_mps[{i}]"), v)?;
                }
                Ok(())
            }
        }
    }

    /// Rate r1-dot at the start of Phase I [m/s].
    pub fn start_rate_mps(&self) -> f64 {
        match *self {
            Profile::ConstantRate { rate_mps } => rate_mps,
            Profile::ConstantAcceleration { start_rate_mps, .. }
            | Profile::Smooth { start_rate_mps, .. } => start_rate_mps,
            Profile::Spline { ref rates_mps } => rates_mps.first().copied().unwrap_or(f64::NAN),
        }
    }

    /// Binds the profile to a Phase I from `r_start` to `r_end` (> r_start) and finds the
    /// Phase I duration. Fails if r1 never reaches `r_end`.
    pub fn bind(&self, r_start: f64, r_end: f64) -> Result<BoundProfile, ParamError> {
        self.validate()?;
        let travel = r_end - r_start;
        let (kind, duration_s) = match *self {
            Profile::ConstantRate { rate_mps } => (Kind::Rate { v: rate_mps }, travel / rate_mps),
            Profile::ConstantAcceleration {
                start_rate_mps: v0,
                acceleration_mps2: a,
            } => {
                // Smallest t > 0 with v0 t + a t^2 / 2 = travel, with the rate still > 0.
                let disc = v0 * v0 + 2.0 * a * travel;
                if disc < 0.0 || (v0 == 0.0 && a <= 0.0) {
                    return Err(ParamError::new(
                        "gait.profile.acceleration_mps2",
                        a,
                        format!(
                            "never finishes Phase I: r1 must travel {travel:.6} m but stops; \
                             need acceleration >= {:.6} m/s^2",
                            -v0 * v0 / (2.0 * travel)
                        ),
                    ));
                }
                // Stable root of a/2 t^2 + v0 t - travel = 0.
                let t = 2.0 * travel / (v0 + disc.sqrt());
                (Kind::Accel { v0, a }, t)
            }
            Profile::Smooth {
                start_rate_mps: v0,
                end_rate_mps: v1,
                duration_s,
            } => {
                let t_blend = match duration_s {
                    Some(d) => d,
                    None => {
                        if v0 + v1 <= 0.0 {
                            return Err(ParamError::new(
                                "gait.profile.end_rate_mps",
                                v1,
                                "start and end rates must not both be 0",
                            ));
                        }
                        2.0 * travel / (v0 + v1)
                    }
                };
                let kind = Kind::Smooth { v0, v1, t_blend };
                let blend_travel = 0.5 * (v0 + v1) * t_blend;
                let t = if blend_travel >= travel {
                    // Root inside the blend: r1 is monotone there, so bisect+Newton.
                    solve_monotone(|t| eval_kind(kind, t), travel, 0.0, t_blend)
                } else {
                    if v1 <= 0.0 {
                        return Err(ParamError::new(
                            "gait.profile.end_rate_mps",
                            v1,
                            "must be > 0: the blend ends before Phase I and r1 then stops",
                        ));
                    }
                    t_blend + (travel - blend_travel) / v1
                };
                (kind, t)
            }
            Profile::Spline { ref rates_mps } => {
                let s = RateSpline::new(rates_mps);
                // r1 = r_{1,0} + T * integral_0^1 v reaches r_end at tau = 1 exactly.
                let t_total = travel / s.mean_rate();
                (Kind::Spline { s, t_total }, t_total)
            }
        };
        if !(duration_s.is_finite() && duration_s >= 0.0) {
            return Err(ParamError::new(
                "gait.profile",
                format!("{self:?}"),
                "never finishes Phase I",
            ));
        }
        let bound = BoundProfile {
            kind,
            r_start,
            duration_s,
        };
        if let Kind::Accel { v0, a } = kind {
            let v_end = v0 + a * duration_s;
            if v_end < 0.0 {
                return Err(ParamError::new(
                    "gait.profile.acceleration_mps2",
                    a,
                    "makes the rate negative before Phase I ends",
                ));
            }
        }
        Ok(bound)
    }
}

fn eval_kind(kind: Kind, t: f64) -> Extension {
    match kind {
        Kind::Rate { v } => Extension {
            r: v * t,
            rate: v,
            accel: 0.0,
        },
        Kind::Accel { v0, a } => Extension {
            r: v0 * t + 0.5 * a * t * t,
            rate: v0 + a * t,
            accel: a,
        },
        Kind::Smooth { v0, v1, t_blend } => {
            if t <= t_blend {
                let s = t / t_blend;
                let dv = v1 - v0;
                // integral of 3 s^2 - 2 s^3 over [0, s] is s^3 - s^4 / 2
                Extension {
                    r: v0 * t + dv * t_blend * (s * s * s - 0.5 * s * s * s * s),
                    rate: v0 + dv * (3.0 * s * s - 2.0 * s * s * s),
                    accel: dv * (6.0 * s - 6.0 * s * s) / t_blend,
                }
            } else {
                let r_blend = 0.5 * (v0 + v1) * t_blend;
                Extension {
                    r: r_blend + v1 * (t - t_blend),
                    rate: v1,
                    accel: 0.0,
                }
            }
        }
        Kind::Spline { s, t_total } => {
            // r1 - r_{1,0} = v_0 t + T * integral_0^tau (v - v_0): exactly v_0 t for equal knots.
            let p = s.at(t / t_total);
            Extension {
                r: s.rates()[0] * t + t_total * p.excess,
                rate: p.rate,
                accel: p.slope / t_total,
            }
        }
    }
}

/// Solves f(t).r = target on [lo, hi] for a non-decreasing f, by safeguarded Newton.
fn solve_monotone(f: impl Fn(f64) -> Extension, target: f64, mut lo: f64, mut hi: f64) -> f64 {
    let mut t = 0.5 * (lo + hi);
    for _ in 0..200 {
        let e = f(t);
        let g = e.r - target;
        if g == 0.0 {
            return t;
        }
        if g < 0.0 {
            lo = t;
        } else {
            hi = t;
        }
        let newton = if e.rate > 0.0 {
            t - g / e.rate
        } else {
            f64::NAN
        };
        let next = if newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
        if (next - t).abs() <= 4.0 * f64::EPSILON * t.abs().max(1e-300)
            || hi - lo <= f64::EPSILON * hi
        {
            return next;
        }
        t = next;
    }
    t
}

impl BoundProfile {
    /// r1, r1-dot, r1-ddot at time `t` [s] since the start of Phase I.
    pub fn at(&self, t: f64) -> Extension {
        let mut e = eval_kind(self.kind, t);
        e.r += self.r_start;
        e
    }
}
