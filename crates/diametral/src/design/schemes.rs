//! Geometric gait optimisation (the paper's Schemes 1 and 2, Eqs. 6-14), for any N.
//!
//! Per unit pivot radius rho = r + r_{1,0}, the vertical departures of C from h are
//!
//! * Phase I:  q1 = R(1 + cos phi)/rho - sin(theta0) = (1 + cos phi) / (2 sin(phi + theta0)) - sin theta0
//!   (the Phase I arc passes the top of its circle, at height R(1 + cos phi); Eq. 7 has 1.5R for N = 3);
//! * Phase II: q2 = 1 - sin(theta0) (Eq. 10).
//!
//! Scheme 1 (min max(q1, q2)): q1 is increasing and q2 decreasing on the feasible range, so
//! the optimum is q1 = q2, i.e. sin(phi + theta0) = cos^2(phi/2):
//! theta0 = 180 - phi - asin(cos^2(phi/2)), in closed form (71.41 deg for N = 3, Eq. 8).
//!
//! Scheme 2 (min q1 + q2): dD/dtheta0 = -(1 + cos phi) cos(phi + theta0) / (2 sin^2(phi + theta0))
//! - 2 cos theta0 = 0 (Eq. 14 for N = 3 gives 68.08 deg); solved by bracketed bisection.

use serde::{Deserialize, Serialize};

use crate::error::ParamError;

/// Optimal theta0 of one scheme and the departures it gives.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SchemeOptimum {
    /// Leg count N.
    pub legs: u32,
    /// Optimal theta0 [deg].
    pub theta0_deg: f64,
    /// Phase I departure per metre of r + r_{1,0} [m/m].
    pub q_max1_m_per_m: f64,
    /// Phase II departure per metre of r + r_{1,0} [m/m].
    pub q_max2_m_per_m: f64,
}

/// Vertical departures (q1, q2) per unit r + r_{1,0} at theta0 [rad] for N legs.
pub fn departures(legs: u32, theta0: f64) -> (f64, f64) {
    let phi = std::f64::consts::PI / f64::from(legs);
    let q1 = (1.0 + phi.cos()) / (2.0 * (phi + theta0).sin()) - theta0.sin();
    (q1, 1.0 - theta0.sin())
}

fn check_legs(legs: u32) -> Result<(), ParamError> {
    if !(2..=1000).contains(&legs) {
        return Err(ParamError::new(
            "legs",
            legs,
            "must be an integer in 2..=1000",
        ));
    }
    Ok(())
}

fn optimum(legs: u32, theta0: f64) -> SchemeOptimum {
    let (q1, q2) = departures(legs, theta0);
    SchemeOptimum {
        legs,
        theta0_deg: theta0.to_degrees(),
        q_max1_m_per_m: q1,
        q_max2_m_per_m: q2,
    }
}

/// Scheme 1: theta0 minimising the larger departure (closed form).
pub fn scheme1(legs: u32) -> Result<SchemeOptimum, ParamError> {
    check_legs(legs)?;
    let phi = std::f64::consts::PI / f64::from(legs);
    let c = (0.5 * phi).cos();
    Ok(optimum(legs, std::f64::consts::PI - phi - (c * c).asin()))
}

/// Scheme 2: theta0 minimising the sum of the departures (root of dD/dtheta0).
pub fn scheme2(legs: u32) -> Result<SchemeOptimum, ParamError> {
    check_legs(legs)?;
    let phi = std::f64::consts::PI / f64::from(legs);
    let k = 1.0 + phi.cos();
    let d = |t: f64| {
        let s = (phi + t).sin();
        -k * (phi + t).cos() / (2.0 * s * s) - 2.0 * t.cos()
    };
    // dD is negative at the lower end of the range (90 - phi/2) and positive at 90 deg.
    let (mut lo, mut hi) = (
        std::f64::consts::FRAC_PI_2 - 0.5 * phi,
        std::f64::consts::FRAC_PI_2,
    );
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if d(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(optimum(legs, 0.5 * (lo + hi)))
}

/// One of the paper's two geometric schemes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Scheme {
    /// Scheme 1: minimise the larger departure, max(q1, q2).
    MinMax,
    /// Scheme 2: minimise the sum of the departures, q1 + q2.
    MinSum,
}

impl Scheme {
    /// 1 or 2, the paper's numbering.
    pub fn number(self) -> u8 {
        match self {
            Scheme::MinMax => 1,
            Scheme::MinSum => 2,
        }
    }

    /// The scheme's objective at theta0 [rad] for N legs [m/m].
    pub fn objective(self, legs: u32, theta0: f64) -> f64 {
        let (q1, q2) = departures(legs, theta0);
        match self {
            Scheme::MinMax => q1.max(q2),
            Scheme::MinSum => q1 + q2,
        }
    }

    /// How [`solve`] finds the optimum, in words.
    pub fn method(self) -> &'static str {
        match self {
            Scheme::MinMax => "closed form: theta0 = 180 - 180/N - asin(cos^2(90/N)) (q1 = q2)",
            Scheme::MinSum => {
                "root of dD/dtheta0 = -(1 + cos phi) cos(phi + theta0) / (2 sin^2(phi + theta0)) - 2 cos theta0 (bisection; no closed form)"
            }
        }
    }
}

/// A scheme's optimum with its independent numerical confirmation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SchemeSolution {
    /// 1 or 2.
    pub scheme: u8,
    /// Leg count N.
    pub legs: u32,
    /// Optimal theta0 [deg].
    pub theta0_deg: f64,
    /// Phase I departure of C above h per metre of r + r_{1,0} [m/m].
    pub q_max1_m_per_m: f64,
    /// Phase II departure per metre of r + r_{1,0} [m/m].
    pub q_max2_m_per_m: f64,
    /// The minimised objective: max(q1, q2) (Scheme 1) or q1 + q2 (Scheme 2) [m/m].
    pub objective_m_per_m: f64,
    /// How `theta0_deg` is obtained.
    pub method: String,
    /// The minimiser found by direct numerical minimisation of the objective [deg].
    pub numerical_theta0_deg: f64,
    /// The objective there [m/m].
    pub numerical_objective_m_per_m: f64,
    /// The ends of the feasible theta0 interval (lo, hi) for N legs [deg].
    pub theta0_range_deg: [f64; 2],
}

/// Minimises the scheme's objective over the feasible theta0 range by a dense scan (2000
/// points) and a golden-section refinement, independently of the closed form [rad].
pub fn minimise_numerically(scheme: Scheme, legs: u32) -> f64 {
    let (lo, hi) = crate::model::gait::theta0_range_deg(legs);
    let (lo, hi) = (lo.to_radians(), hi.to_radians());
    let f = |t: f64| scheme.objective(legs, t);
    let n = 2000;
    let step = (hi - lo) / n as f64;
    let best = (1..=n)
        .map(|i| lo + step * i as f64)
        .min_by(|a, b| f(*a).total_cmp(&f(*b)))
        .unwrap_or(hi);
    let (mut a, mut b) = ((best - step).max(lo), (best + step).min(hi));
    let golden = 0.5 * (5f64.sqrt() - 1.0);
    let mut c = b - golden * (b - a);
    let mut d = a + golden * (b - a);
    for _ in 0..200 {
        if f(c) < f(d) {
            b = d;
        } else {
            a = c;
        }
        c = b - golden * (b - a);
        d = a + golden * (b - a);
        if b - a < 1e-15 {
            break;
        }
    }
    0.5 * (a + b)
}

/// Solves `scheme` for `legs` legs (2..=1000) and confirms it numerically.
pub fn solve(scheme: Scheme, legs: u32) -> Result<SchemeSolution, ParamError> {
    let opt = match scheme {
        Scheme::MinMax => scheme1(legs),
        Scheme::MinSum => scheme2(legs),
    }?;
    let numeric = minimise_numerically(scheme, legs);
    let (lo, hi) = crate::model::gait::theta0_range_deg(legs);
    Ok(SchemeSolution {
        scheme: scheme.number(),
        legs,
        theta0_deg: opt.theta0_deg,
        q_max1_m_per_m: opt.q_max1_m_per_m,
        q_max2_m_per_m: opt.q_max2_m_per_m,
        objective_m_per_m: scheme.objective(legs, opt.theta0_deg.to_radians()),
        method: scheme.method().to_string(),
        numerical_theta0_deg: numeric.to_degrees(),
        numerical_objective_m_per_m: scheme.objective(legs, numeric),
        theta0_range_deg: [lo, hi],
    })
}
