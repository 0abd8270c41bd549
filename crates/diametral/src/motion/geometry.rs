//! Closed-form gait geometry for N legs (the paper's Eqs. 1-3, 7, 9 are the N = 3 case).
//!
//! With phi = 180/N degrees between neighbouring ends, the two contact ends P (rear) and Q
//! (front) of Phase I are neighbours, so the angle PCQ = phi for every configuration. By the
//! inscribed-angle theorem C moves on the circle through P and Q with chord
//! a = 2 R sin(phi), and in triangle CPQ (angles theta at P, beta at Q, phi at C):
//!
//! * beta = 180 - phi - theta                                (Eq. 1's beta = 120 - theta)
//! * r + r1 = CP = 2R sin(beta) = 2R sin(phi + theta)         (Eq. 1)
//! * r + r2 = CQ = 2R sin(theta)
//! * R = (r + r_{1,0}) / (2 sin(phi + theta0)), a = 2R sin(phi)   (Eq. 2: a = sqrt(3) R)
//! * h = (r + r_{1,0}) sin(theta0)                            (Eq. 9)
//!
//! Phase I runs from theta = theta0 to theta = beta0 = 180 - phi - theta0 (the mirror
//! configuration), Phase II rotates about Q from beta = theta0 to 180 - theta0, and the
//! next end lands with protrusion 2R sin(theta0) - r, the largest any end needs.

use serde::{Deserialize, Serialize};

use crate::error::ParamError;
use crate::model::gait::{Gait, theta0_range_deg};
use crate::model::robot::Robot;

/// Derived, closed-form geometry of one gait on one robot.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Geometry {
    /// Angle between neighbouring leg ends, phi = 180/N [rad].
    pub phi_rad: f64,
    /// theta0 [rad].
    pub theta0_rad: f64,
    /// beta0 = 180 - phi - theta0 [rad]: beta at the start of Phase I, theta at its end.
    pub beta0_rad: f64,
    /// Radius R of the Phase I circle of C [m] (Eq. 2).
    pub circle_radius_m: f64,
    /// Step length a = |PQ| = 2R sin(phi) [m]: forward travel of C per cycle.
    pub step_length_m: f64,
    /// Height h of C at every transition [m] (Eq. 9).
    pub transition_height_m: f64,
    /// Pivot distance CQ in Phase II, r + r_{1,0} [m].
    pub pivot_radius_m: f64,
    /// Largest protrusion any end needs, 2R sin(theta0) - r [m]: the rear leg at the end
    /// of Phase I and the landing leg at touchdown.
    pub max_extension_m: f64,
    /// Least protrusion any contact end needs, r_{1,0} [m].
    pub min_extension_m: f64,
    /// Core rotation during Phase I, theta0 - beta0 [rad].
    pub phase1_rotation_rad: f64,
    /// Core rotation during Phase II, 180 - 2 theta0 [rad].
    pub phase2_rotation_rad: f64,
    /// Speed factor of the paper's impact model at both transitions (Eq. 4, generalised):
    /// cos(theta0 + phi - 90) = sin(theta0 + phi).
    pub velocity_factor: f64,
    /// Highest point of C in Phase I, R (1 + cos phi) [m] (Eq. 7: 1.5 R for N = 3).
    pub phase1_apex_height_m: f64,
    /// Highest point of C in Phase II, r + r_{1,0} [m] (Eq. 7).
    pub phase2_apex_height_m: f64,
    /// Feasible theta0 interval for this N, (lo, hi] [deg].
    pub theta0_range_deg: (f64, f64),
}

impl Geometry {
    /// Derives the geometry of `gait` on `robot` (both validated first).
    pub fn new(robot: &Robot, gait: &Gait) -> Result<Self, ParamError> {
        robot.validate()?;
        gait.validate(robot.legs)?;
        Ok(Self::from_parts(
            robot.legs,
            robot.core_radius_m,
            gait.theta0_deg.to_radians(),
            gait.r10_m,
        ))
    }

    /// Derives the geometry from N, r, theta0 [rad] and r_{1,0} without validation.
    pub fn from_parts(legs: u32, core_radius_m: f64, theta0_rad: f64, r10_m: f64) -> Self {
        use std::f64::consts::PI;
        let phi = PI / f64::from(legs);
        let rho = core_radius_m + r10_m;
        let big_r = rho / (2.0 * (phi + theta0_rad).sin());
        let beta0 = PI - phi - theta0_rad;
        Self {
            phi_rad: phi,
            theta0_rad,
            beta0_rad: beta0,
            circle_radius_m: big_r,
            step_length_m: 2.0 * big_r * phi.sin(),
            transition_height_m: rho * theta0_rad.sin(),
            pivot_radius_m: rho,
            max_extension_m: 2.0 * big_r * theta0_rad.sin() - core_radius_m,
            min_extension_m: r10_m,
            phase1_rotation_rad: theta0_rad - beta0,
            phase2_rotation_rad: PI - 2.0 * theta0_rad,
            velocity_factor: (theta0_rad + phi).sin(),
            phase1_apex_height_m: big_r * (1.0 + phi.cos()),
            phase2_apex_height_m: rho,
            theta0_range_deg: theta0_range_deg(legs),
        }
    }

    /// Distance CP from C to the rear contact at Phase I angle theta [m] (Eq. 1).
    pub fn rear_distance(&self, theta: f64) -> f64 {
        2.0 * self.circle_radius_m * (self.phi_rad + theta).sin()
    }

    /// Distance CQ from C to the front contact at Phase I angle theta [m].
    pub fn front_distance(&self, theta: f64) -> f64 {
        2.0 * self.circle_radius_m * theta.sin()
    }

    /// beta0 in degrees.
    pub fn beta0_deg(&self) -> f64 {
        self.beta0_rad.to_degrees()
    }
}
