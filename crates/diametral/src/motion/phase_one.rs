//! Phase I (two-point contact): closed-form kinematics from the prescribed r1(t).
//!
//! The rear end stays at P, the front end at Q = P + (a, 0). Inverting Eq. (1),
//! r + r1 = 2R sin(phi + theta), with phi + theta in [90, 180] deg:
//!
//! * theta = 180 - phi - asin((r + r1) / 2R)
//! * theta-dot = r1-dot / (2R cos(phi + theta))                          (Eq. 3, first)
//! * theta-ddot = (r1-ddot + 2R sin(phi + theta) theta-dot^2) / (2R cos(phi + theta))
//!   (Eq. 3, second)
//!
//! and C = P + (r + r1)(cos theta, sin theta) in (forward z, height y), whose second
//! derivative is the corrected Eq. (18): the printed Eq. (18) shows first derivatives on the
//! left and r1-dot sin(theta) where r1-ddot sin(theta) belongs.

use crate::math::vec2::Vec2;
use crate::model::profile::BoundProfile;
use crate::motion::geometry::Geometry;

/// The Phase I mode: geometry and rear-leg actuation of one cycle.
#[derive(Debug, Clone, Copy)]
pub struct PhaseOne {
    /// Gait geometry.
    pub geometry: Geometry,
    /// Prescribed r1(t).
    pub profile: BoundProfile,
    /// Core radius r [m].
    pub core_radius_m: f64,
    /// sin and cos of phi.
    sin_cos_phi: (f64, f64),
}

/// The kinematic state during Phase I.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhaseOneState {
    /// theta [rad], its rate [rad/s] and acceleration [rad/s^2].
    pub theta: f64,
    /// theta-dot [rad/s].
    pub theta_rate: f64,
    /// theta-ddot [rad/s^2].
    pub theta_accel: f64,
    /// Rear-leg protrusion r1 [m] and its derivatives.
    pub r1: f64,
    /// r1-dot [m/s].
    pub r1_rate: f64,
    /// r1-ddot [m/s^2].
    pub r1_accel: f64,
    /// Front-leg protrusion r2 [m].
    pub r2: f64,
    /// r2-dot [m/s].
    pub r2_rate: f64,
    /// r2-ddot [m/s^2].
    pub r2_accel: f64,
    /// Centre C relative to the rear contact P [m].
    pub center: Vec2,
    /// Velocity of C [m/s].
    pub velocity: Vec2,
    /// Acceleration of C [m/s^2].
    pub acceleration: Vec2,
}

impl PhaseOne {
    /// Builds the mode.
    pub fn new(geometry: Geometry, profile: BoundProfile, core_radius_m: f64) -> Self {
        Self {
            geometry,
            profile,
            core_radius_m,
            sin_cos_phi: geometry.phi_rad.sin_cos(),
        }
    }

    /// Duration of Phase I [s].
    pub fn duration_s(&self) -> f64 {
        self.profile.duration_s
    }

    /// State at time `t` [s] since the start of this Phase I.
    pub fn state(&self, t: f64) -> PhaseOneState {
        let e = self.profile.at(t);
        self.state_from_extension(e.r, e.rate, e.accel)
    }

    /// [`PhaseOne::state`] without the angle itself (`theta` is NaN; its sine and cosine,
    /// and so every position, velocity and acceleration, are computed without it): the
    /// lean instants of the verdict's force scan, whose loads need no angle (one inverse
    /// sine less per instant).
    pub fn state_without_angle(&self, t: f64) -> PhaseOneState {
        let e = self.profile.at(t);
        self.state_inner(e.r, e.rate, e.accel, false)
    }

    /// State for a given rear-leg protrusion and its rates (Eqs. 1, 3, 18).
    pub fn state_from_extension(&self, r1: f64, r1_rate: f64, r1_accel: f64) -> PhaseOneState {
        self.state_inner(r1, r1_rate, r1_accel, true)
    }

    #[inline(always)]
    fn state_inner(&self, r1: f64, r1_rate: f64, r1_accel: f64, angle: bool) -> PhaseOneState {
        let g = &self.geometry;
        let two_r = 2.0 * g.circle_radius_m;
        let rho = self.core_radius_m + r1;
        let u = (rho / two_r).clamp(-1.0, 1.0);
        let theta = if angle {
            std::f64::consts::PI - g.phi_rad - u.asin()
        } else {
            f64::NAN
        };
        // phi + theta = pi - asin(u): sin = u, cos = -w with w = sqrt(1 - u^2); and
        // theta = pi - (phi + asin u): sin(theta) = sin(phi) w + cos(phi) u,
        // cos(theta) = sin(phi) u - cos(phi) w (no further trigonometric calls).
        let w = ((1.0 - u) * (1.0 + u)).sqrt();
        let (s, c) = (u, -w);
        let theta_rate = r1_rate / (two_r * c);
        let theta_accel = (r1_accel + two_r * s * theta_rate * theta_rate) / (two_r * c);
        let (sphi, cphi) = self.sin_cos_phi;
        let (st, ct) = (sphi * w + cphi * u, sphi * u - cphi * w);
        let r2 = two_r * st - self.core_radius_m;
        let r2_rate = two_r * ct * theta_rate;
        let r2_accel = two_r * (ct * theta_accel - st * theta_rate * theta_rate);
        let e_rho = Vec2::new(ct, st);
        let e_theta = Vec2::new(-st, ct);
        let center = e_rho * rho;
        let velocity = e_rho * r1_rate + e_theta * (rho * theta_rate);
        let acceleration = e_rho * (r1_accel - rho * theta_rate * theta_rate)
            + e_theta * (2.0 * r1_rate * theta_rate + rho * theta_accel);
        PhaseOneState {
            theta,
            theta_rate,
            theta_accel,
            r1,
            r1_rate,
            r1_accel,
            r2,
            r2_rate,
            r2_accel,
            center,
            velocity,
            acceleration,
        }
    }

    /// dC/dtheta at angle `theta`: the direction of every two-contact motion [m/rad].
    pub fn center_tangent(&self, theta: f64) -> Vec2 {
        let g = &self.geometry;
        let rho = g.rear_distance(theta);
        let drho = 2.0 * g.circle_radius_m * (g.phi_rad + theta).cos();
        let (st, ct) = theta.sin_cos();
        Vec2::new(drho * ct - rho * st, drho * st + rho * ct)
    }

    /// d r1 / d theta at angle `theta` [m/rad].
    pub fn extension_per_theta(&self, theta: f64) -> f64 {
        2.0 * self.geometry.circle_radius_m * (self.geometry.phi_rad + theta).cos()
    }
}
