//! The gait: where Phase I starts (theta0, r_{1,0}), how the rear leg is driven, and which
//! impact model the transitions use.

use serde::{Deserialize, Serialize};

use crate::error::{ParamError, finite, non_negative};
use crate::model::impact::ImpactModel;
use crate::model::profile::Profile;

/// Gait parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Gait {
    /// theta0: angle between the rear leg and the ground at the start of Phase I [deg].
    /// Must lie in (90 - 90/N, 90). Default 70.
    pub theta0_deg: f64,
    /// r_{1,0}: protrusion of the rear leg end at the start of Phase I [m]. Default 0.15.
    pub r10_m: f64,
    /// Phase I actuation of the rear leg. Default: constant rate 0.25 m/s.
    pub profile: Profile,
    /// Impact model of the braking and touchdown transitions. Default `paper`.
    pub impact_model: ImpactModel,
}

impl Default for Gait {
    fn default() -> Self {
        Self {
            theta0_deg: 70.0,
            r10_m: 0.15,
            profile: Profile::default(),
            impact_model: ImpactModel::Paper,
        }
    }
}

/// The ends of the feasible theta0 interval for N legs, (90 - 90/N, 90) degrees, both
/// excluded: the lower end is the zero-length Phase I (all Phase II); at the upper end Phase
/// II has zero length and Phase I ends singular (dr1/dtheta = -2R cos(theta0) = 0 there, so
/// Eq. 3's theta-dot = r1-dot / (2R cos(phi + theta)) is infinite for any rate).
pub fn theta0_range_deg(legs: u32) -> (f64, f64) {
    (90.0 - 90.0 / f64::from(legs), 90.0)
}

impl Gait {
    /// Validates the gait for a robot with `legs` legs.
    pub fn validate(&self, legs: u32) -> Result<(), ParamError> {
        finite("gait.theta0_deg", self.theta0_deg)?;
        let (lo, hi) = theta0_range_deg(legs);
        if !(self.theta0_deg > lo && self.theta0_deg < hi) {
            return Err(ParamError::new(
                "gait.theta0_deg",
                crate::error::fmt_num(self.theta0_deg),
                format!(
                    "must lie in ({}, {}) for {legs} legs (90 - 90/N < theta0 < 90: at 90 - 90/N \
                     Phase I has zero length; at 90 Phase I ends singular, dr1/dtheta = \
                     -2R cos(theta0) = 0, so any extension rate needs an infinite rotation \
                     rate, Eq. 3)",
                    crate::error::fmt_num(lo),
                    crate::error::fmt_num(hi)
                ),
            ));
        }
        non_negative("gait.r10_m", self.r10_m)?;
        self.profile.validate()
    }
}
