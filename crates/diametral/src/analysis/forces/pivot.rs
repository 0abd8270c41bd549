//! The pivot's loads over a Phase II of massless legs in closed form: where their extremes
//! can lie, so that the verdict evaluates a handful of instants instead of scanning the mode.
//!
//! # Derivation
//!
//! In Phase II the core turns about the pivot Q as the inverted pendulum of Eq. (19):
//! beta-ddot = -k cos(beta), and its energy integral beta-dot^2 = 2 k (e - sin beta)
//! (`PhaseTwo::energy` e, k = M_d g rho / J). The centre is C = Q + rho (-cos, sin)(beta), so
//! C-ddot = rho beta-ddot (sin, cos)(beta) + rho beta-dot^2 (cos, -sin)(beta). With massless
//! legs the pivot alone carries the core (Eq. 20, first two rows): G = M_d (C-ddot - g),
//! g = (0, -g). Writing x = sin(beta) and K = M_d rho k:
//!
//! * normal force  n = M_d g + K (3 x^2 - 2 e x - 1): a quadratic in x;
//! * tangential    t = K cos(beta) (2 e - 3 x);
//! * axial force   F_m = -G . u with the pivot leg's axis u = -+(cos, -sin)(beta):
//!   |F_m| = M_d |rho beta-dot^2 - g x| = M_d |2 rho k e - (2 rho k + g) x|: linear in x;
//! * the pivot leg is held: its speed is zero throughout.
//!
//! Every load depends on beta only through x and |cos beta| (beta-dot enters squared): the
//! loads over the top (beta from theta0 to 180 deg - theta0) and on the fall back after a
//! stall retrace those of the rise, so the extremes over the mode are those over x in
//! [sin theta0, x_top] on the rise (x_top = 1 over the top, e at a stall's apex), and the
//! earliest instant of a tie is on the rise. There x = sin(beta) increases with beta, and
//! beta with the scan's parameter (`refine::phase_two_param`: 0 at the start, 1/2 at the top
//! or the apex).
//!
//! * The least normal force is at an end of the x interval or at the vertex x = e / 3; the
//!   largest at an end.
//! * |F_m| is largest at an end.
//! * mu = |t| / n (n > 0): its square h(x) = K^2 (1 - x^2)(2e - 3x)^2 / n(x)^2 has, where t
//!   and n are non-zero, d ln h / dx = -2x / (1 - x^2) - 6 / (2e - 3x) - 2 n'(x) / n(x), which
//!   vanishes exactly at the roots of the quartic
//!   P(x) = -2x (2e - 3x) n - 6 (1 - x^2) n - 2 (1 - x^2)(2e - 3x) n'
//!   (n scaled by 1 / K: the same roots). Where t = 0 (x = 2e/3, x = 1) mu is 0, a minimum.
//!   So the largest mu is at an end or at a root of P inside.
//!
//! The candidates are these parameters; the verdict evaluates the loads there with the same
//! solver as every other instant (so a value is the scan's value at that instant). Where the
//! normal force reaches zero (its least value, a candidate, is not positive by a margin) the
//! verdict's rules are those of its scan: the scan instants with n <= 0 are counted, and the
//! friction ratio is the largest over the loaded scan instants (not refined: it is unbounded
//! towards the unloading); those instants' n and mu are taken from the closed forms above,
//! and the few where rounding could decide (n within rounding of zero, mu within rounding of
//! the largest) from the solver.

use crate::math::poly::{self, MAX_DEGREE};
use crate::motion::phase_two::{PhaseTwo, PhaseTwoEnd};

/// The most candidates of one kind ([`Rise::normal_params`], [`Rise::friction_params`]).
pub const MAX_CANDIDATES: usize = MAX_DEGREE;

/// The rise of a Phase II of massless legs (from its start to the top or the apex) in the
/// variable x = sin(beta) of the module docs.
#[derive(Debug, Clone, Copy)]
pub struct Rise {
    beta0: f64,
    /// d(parameter) / d(beta) on the rise.
    per_beta: f64,
    /// x at the start and at the top.
    x0: f64,
    x1: f64,
    /// The energy e and n / K at x = 0: g / (rho k) - 1.
    e: f64,
    c0: f64,
}

impl Rise {
    /// The rise of Phase II `p2` (gravity `gravity_mps2`); `None` for a mode of no extent
    /// (no rise: the check scan has no instants either) or of non-finite constants.
    pub fn of(p2: &PhaseTwo, gravity_mps2: f64) -> Option<Rise> {
        let beta0 = p2.beta_start;
        let (top, per_beta) = match p2.end {
            PhaseTwoEnd::Touchdown { .. } => {
                (std::f64::consts::FRAC_PI_2, 1.0 / (p2.beta_end - beta0))
            }
            PhaseTwoEnd::Stall { apex_beta, .. } => (apex_beta, 0.5 / (apex_beta - beta0)),
        };
        let (e, k, rho) = (p2.energy, p2.k, p2.pivot_radius_m);
        let c0 = gravity_mps2 / (rho * k) - 1.0;
        (top > beta0 && per_beta.is_finite() && e.is_finite() && c0.is_finite() && k > 0.0).then(
            || Rise {
                beta0,
                per_beta,
                x0: beta0.sin(),
                x1: top.sin(),
                e,
                c0,
            },
        )
    }

    /// The normal force in units of K = M_d rho k at x = sin(beta): c0 - 2 e x + 3 x^2.
    pub fn normal_per_k(&self, x: f64) -> f64 {
        self.c0 + x * (3.0 * x - 2.0 * self.e)
    }

    /// The tangential force in units of K cos(beta) at x = sin(beta): 2 e - 3 x.
    pub fn tangential_per_k(&self, x: f64) -> f64 {
        2.0 * self.e - 3.0 * x
    }

    /// The size of the terms of [`Rise::normal_per_k`] on the rise (|c0| + 2 |e| + 3): its
    /// rounding, and the solver's, are a few ulps of it.
    pub fn normal_scale(&self) -> f64 {
        self.c0.abs() + 2.0 * self.e.abs() + 3.0
    }

    /// The scan parameter of x on the rise.
    fn param(&self, x: f64) -> f64 {
        ((x.clamp(-1.0, 1.0).asin() - self.beta0) * self.per_beta).clamp(0.0, 0.5)
    }

    /// Where the least and the largest normal force and the largest |F_m| can be: the start
    /// (parameter 0), the vertex x = e / 3 when inside, and the top or apex (1/2),
    /// ascending, written to `out`; returns how many.
    pub fn normal_params(&self, out: &mut [f64; MAX_CANDIDATES]) -> usize {
        let vertex = self.e / 3.0;
        out[0] = 0.0;
        let mut count = 1;
        if vertex > self.x0 && vertex < self.x1 {
            out[count] = self.param(vertex);
            count += 1;
        }
        out[count] = 0.5;
        count + 1
    }

    /// The interior critical points of the friction ratio (the roots of the quartic P of the
    /// module docs strictly inside the rise), ascending, written to `out`; returns how many.
    /// With the ends of [`Rise::normal_params`], the largest friction ratio is at one of
    /// them wherever the normal force is positive.
    pub fn friction_params(&self, out: &mut [f64; MAX_CANDIDATES]) -> usize {
        let e = self.e;
        // n / K = c0 - 2 e x + 3 x^2 and t / (K cos beta) = 2 e - 3 x.
        let n = poly::poly(&[self.c0, -2.0 * e, 3.0]);
        let dn = poly::derivative(&n);
        let t = poly::poly(&[2.0 * e, -3.0]);
        let one_minus_x2 = poly::poly(&[1.0, 0.0, -1.0]);
        let x = poly::poly(&[0.0, 1.0]);
        let quartic = poly::add(
            &poly::add(
                &poly::scale(&poly::mul(&poly::mul(&x, &t), &n), -2.0),
                &poly::scale(&poly::mul(&one_minus_x2, &n), -6.0),
            ),
            &poly::scale(&poly::mul(&poly::mul(&one_minus_x2, &t), &dn), -2.0),
        );
        let mut roots = [0.0; MAX_DEGREE];
        let m = poly::roots_in(&quartic, self.x0, self.x1, &mut roots);
        let mut count = 0;
        for &xv in &roots[..m] {
            if xv > self.x0 && xv < self.x1 {
                out[count] = self.param(xv);
                count += 1;
            }
        }
        count
    }
}
