//! Phase II (one-point contact): rigid rotation about the pivot Q, Eq. (19):
//!
//! [I_c + M_d rho^2] beta-ddot + M_d g rho cos(beta) = 0,   rho = r + r_{1,0},
//!
//! an inverted pendulum. Its energy first integral gives beta-dot^2 = 2 k (e - sin beta),
//! k = M_d g rho / J, with e the energy in units of M_d g rho. With x = (beta - 90 deg)/2
//! the time integral dt = dbeta / beta-dot is an elliptic integral of the first kind, so the
//! motion, the touchdown time and the stall apex are closed forms (Carlson's R_F); sampling
//! inverts them by safeguarded Newton. Energy is conserved to rounding by construction.
//!
//! * over the top (e > 1): t(x) = sqrt(2/k) [G(x) - G(x_s)],
//!   G(x) = sin x R_F((e-1) cos^2 x, e - 1 + 2 sin^2 x, e - 1);
//! * stall (e <= 1, apex at sin beta = e): with s = sin(-x), s_a^2 = (1 - e)/2, the time from
//!   the apex is F(psi | 1 - s_a^2) / sqrt(k), sin^2 psi = (1 - s_a^2/s^2)/(1 - s_a^2); the
//!   robot then falls back symmetrically to beta = theta0.

use serde::{Deserialize, Serialize};

use crate::math::elliptic::{carlson_rf, ellip_f, ellip_f_inverse};

/// How a Phase II ends.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum PhaseTwoEnd {
    /// beta reached 180 - theta0: the next end touches down.
    Touchdown {
        /// Duration of Phase II [s].
        duration_s: f64,
        /// beta-dot just before touchdown [rad/s].
        beta_rate: f64,
    },
    /// beta-dot reached zero first at the apex; the robot falls back to beta = theta0.
    Stall {
        /// Apex angle beta [rad].
        apex_beta: f64,
        /// Time of the apex since the start of Phase II [s] (infinite when the energy is
        /// exactly that of the upright).
        apex_time_s: f64,
    },
}

/// The Phase II mode: an inverted pendulum about the pivot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhaseTwo {
    /// Pivot radius rho = CQ [m].
    pub pivot_radius_m: f64,
    /// Inertia about the pivot, I_c + M_d rho^2 (+ legs) [kg m^2].
    pub pivot_inertia: f64,
    /// Gravity moment coefficient k = M g rho / J [1/s^2].
    pub k: f64,
    /// beta at the start [rad] (theta0).
    pub beta_start: f64,
    /// beta at touchdown [rad] (180 - theta0).
    pub beta_end: f64,
    /// beta-dot at the start [rad/s], after braking.
    pub beta_rate_start: f64,
    /// Normalised energy e = sin(beta) + beta-dot^2 / (2k).
    pub energy: f64,
    /// How the phase ends.
    pub end: PhaseTwoEnd,
    /// Over the top: G(x_s) of the start angle, the origin of every time of an angle (a
    /// constant of the mode, kept so that each time costs one G); 0 after a stall.
    pub(crate) g_start: f64,
}

/// State of Phase II at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhaseTwoState {
    /// beta [rad].
    pub beta: f64,
    /// beta-dot [rad/s].
    pub beta_rate: f64,
    /// beta-ddot [rad/s^2], from Eq. (19).
    pub beta_accel: f64,
}

/// G(x) of the over-the-top time integral (see the module docs).
pub(crate) fn g_over(x: f64, a: f64) -> f64 {
    let (s, c) = x.sin_cos();
    s * carlson_rf(a * c * c, a + 2.0 * s * s, a)
}

impl PhaseTwo {
    /// Solves Phase II for a pivot radius, total mass `mass_kg` whose centre is at the
    /// pivot distance, inertia about the pivot, gravity and start conditions.
    pub fn new(
        pivot_radius_m: f64,
        mass_kg: f64,
        pivot_inertia: f64,
        gravity: f64,
        theta0: f64,
        beta_rate_start: f64,
    ) -> Self {
        let k = mass_kg * gravity * pivot_radius_m / pivot_inertia;
        let beta_start = theta0;
        let beta_end = std::f64::consts::PI - theta0;
        let w = beta_rate_start.max(0.0);
        let energy = beta_start.sin() + w * w / (2.0 * k);
        let mut p = Self {
            pivot_radius_m,
            pivot_inertia,
            k,
            beta_start,
            beta_end,
            beta_rate_start: w,
            energy,
            end: PhaseTwoEnd::Touchdown {
                duration_s: 0.0,
                beta_rate: w,
            },
            g_start: 0.0,
        };
        if energy > 1.0 {
            p.g_start = g_over(
                0.5 * (beta_start - std::f64::consts::FRAC_PI_2),
                energy - 1.0,
            );
        }
        p.end = if beta_end <= beta_start {
            PhaseTwoEnd::Touchdown {
                duration_s: 0.0,
                beta_rate: w,
            }
        } else if energy > 1.0 {
            let a = energy - 1.0;
            let xs = 0.5 * (beta_start - std::f64::consts::FRAC_PI_2);
            let duration_s = (2.0 / k).sqrt() * 2.0 * g_over(-xs, a);
            PhaseTwoEnd::Touchdown {
                duration_s,
                beta_rate: p.rate_at(beta_end),
            }
        } else {
            let apex_beta = energy.clamp(-1.0, 1.0).asin();
            let apex_time_s = if w == 0.0 {
                0.0
            } else {
                p.time_to_apex(beta_start)
            };
            PhaseTwoEnd::Stall {
                apex_beta,
                apex_time_s,
            }
        };
        p
    }

    /// |beta-dot| at angle `beta` from the energy integral [rad/s].
    pub fn rate_at(&self, beta: f64) -> f64 {
        // e - sin(beta) = (e - 1) + 2 sin^2 x, x = (beta - 90)/2: exact near the top.
        let x = 0.5 * (beta - std::f64::consts::FRAC_PI_2);
        let sx = x.sin();
        (2.0 * self.k * ((self.energy - 1.0) + 2.0 * sx * sx))
            .max(0.0)
            .sqrt()
    }

    /// Time from angle `beta` (below the apex) up to the apex, stall case only [s].
    fn time_to_apex(&self, beta: f64) -> f64 {
        let sa2 = 0.5 * (1.0 - self.energy);
        if sa2 <= 0.0 {
            return f64::INFINITY;
        }
        let s = (0.5 * (std::f64::consts::FRAC_PI_2 - beta)).sin();
        let m = 1.0 - sa2;
        let sin2 = ((1.0 - sa2 / (s * s)) / m).clamp(0.0, 1.0);
        ellip_f(sin2.sqrt().asin(), m) / self.k.sqrt()
    }

    /// Closed-form state at angle `beta` (inside the mode's range), with its time since the
    /// start of Phase II; `falling` selects the return branch after a stall.
    pub fn state_at_beta(&self, beta: f64, falling: bool) -> (f64, PhaseTwoState) {
        let t = self.time_at_beta(beta, falling);
        let rate = self.rate_at(beta);
        (
            t,
            PhaseTwoState {
                beta,
                beta_rate: if falling { -rate } else { rate },
                beta_accel: -self.k * beta.cos(),
            },
        )
    }

    /// Time since the start of Phase II at angle `beta` (inside the mode's range);
    /// `falling` selects the return branch after a stall [s].
    pub fn time_at_beta(&self, beta: f64, falling: bool) -> f64 {
        match self.end {
            PhaseTwoEnd::Touchdown { .. } => {
                let a = self.energy - 1.0;
                let x = 0.5 * (beta - std::f64::consts::FRAC_PI_2);
                (2.0 / self.k).sqrt() * (g_over(x, a) - self.g_start)
            }
            PhaseTwoEnd::Stall { apex_time_s, .. } => {
                let to_apex = self.time_to_apex(beta);
                if falling {
                    apex_time_s + to_apex
                } else {
                    apex_time_s - to_apex
                }
            }
        }
    }

    /// Whether the phase reaches touchdown.
    pub fn completes(&self) -> bool {
        matches!(self.end, PhaseTwoEnd::Touchdown { .. })
    }

    /// Time at which the mode ends [s]: touchdown, or the fall back to beta = theta0 after
    /// a stall (twice the apex time).
    pub fn end_time_s(&self) -> f64 {
        match self.end {
            PhaseTwoEnd::Touchdown { duration_s, .. } => duration_s,
            PhaseTwoEnd::Stall { apex_time_s, .. } => 2.0 * apex_time_s,
        }
    }

    /// State at time `t` [s] since the start of Phase II (clamped to the mode's span).
    pub fn state(&self, t: f64) -> PhaseTwoState {
        let beta = match self.end {
            PhaseTwoEnd::Touchdown { duration_s, .. } => {
                if t <= 0.0 || duration_s == 0.0 {
                    self.beta_start
                } else if t >= duration_s {
                    self.beta_end
                } else {
                    self.beta_over_top(t)
                }
            }
            PhaseTwoEnd::Stall {
                apex_beta,
                apex_time_s,
            } => {
                if !apex_time_s.is_finite() {
                    self.beta_start
                } else {
                    let u = (apex_time_s - t).abs().min(apex_time_s);
                    if u == 0.0 {
                        apex_beta
                    } else {
                        self.beta_stall(u)
                    }
                }
            }
        };
        let mut beta_rate = self.rate_at(beta);
        if let PhaseTwoEnd::Stall { apex_time_s, .. } = self.end
            && t > apex_time_s
        {
            beta_rate = -beta_rate;
        }
        PhaseTwoState {
            beta,
            beta_rate,
            beta_accel: -self.k * beta.cos(),
        }
    }

    fn beta_over_top(&self, t: f64) -> f64 {
        let a = self.energy - 1.0;
        let xs = 0.5 * (self.beta_start - std::f64::consts::FRAC_PI_2);
        let target = self.g_start + t * (0.5 * self.k).sqrt();
        let (mut lo, mut hi) = (xs, -xs);
        let mut x = lo + (hi - lo) * (t / self.end_time_s()).clamp(0.0, 1.0);
        for _ in 0..200 {
            let f = g_over(x, a) - target;
            if f < 0.0 {
                lo = x;
            } else if f > 0.0 {
                hi = x;
            } else {
                break;
            }
            let sx = x.sin();
            let newton = x - f * (a + 2.0 * sx * sx).sqrt();
            let next = if newton > lo && newton < hi {
                newton
            } else {
                0.5 * (lo + hi)
            };
            let done = (next - x).abs() <= 2.0 * f64::EPSILON || hi - lo <= 2.0 * f64::EPSILON;
            x = next;
            if done {
                break;
            }
        }
        std::f64::consts::FRAC_PI_2 + 2.0 * x
    }

    fn beta_stall(&self, u: f64) -> f64 {
        let sa2 = 0.5 * (1.0 - self.energy);
        let m = 1.0 - sa2;
        let psi = ellip_f_inverse(u * self.k.sqrt(), m);
        let sp = psi.sin();
        let s = (sa2 / (1.0 - m * sp * sp)).sqrt().min(1.0);
        std::f64::consts::FRAC_PI_2 - 2.0 * s.asin()
    }

    /// Kinetic energy in Phase II at rate `beta_rate` [J].
    pub fn kinetic_energy(&self, beta_rate: f64) -> f64 {
        0.5 * self.pivot_inertia * beta_rate * beta_rate
    }
}
