//! Taylor series of the Phase II motion with leg mass, the integrator of
//! [`crate::motion::phase_two_legs`].
//!
//! Between two breakpoints of the plans every leg's protrusion is a polynomial in time (a
//! quintic or a constant), so the equation of motion of [`crate::motion::phase_two_legs`],
//!
//! J(t) beta-ddot = h-dot(t) - J-dot(t) beta-dot + g (cos beta S_z(t) + sin beta S_y(t)),
//!
//! has polynomial coefficients J (degree <= 10), J-dot (9), h-dot (3), S_z and S_y (5), and so
//! has the actuator power
//!
//! P = P_a(t) beta-ddot + P_0(t) + P_w(t) beta-dot^2 + P_c(t) cos beta + P_s(t) sin beta
//!
//! (P_a = M_r rho sum d_k-dot v_ky, P_0 = M_r sum d_k-dot d_k-ddot, P_w = M_r sum d_k-dot
//! (rho v_kz - d_k), P_c = M_r g sum d_k-dot v_ky, P_s = -M_r g sum d_k-dot v_kz: the
//! point-wise form in [`crate::motion::phase_two_legs::LegSystem::accel_power`], with
//! C-ddot . u_k and u_k . y written out). The Taylor coefficients of beta(t) and W(t) about
//! an instant then follow order by order from the usual recurrences (sine and cosine of a
//! series, products with the polynomials, the division by J): ~2,000 multiply-adds (~9,000
//! instructions) for order 24, about what one step of Verner's 9(8) pair cost with its 16
//! point-wise right-hand sides, for a step ~3x longer at a tighter tolerance (0.09-0.15 s:
//! two to four per Phase II); the series is also the step's exact dense output. A series
//! whose last two terms are already below the tolerance at the end of its piece stops there
//! (the short remainders after a breakpoint).
//!
//! Hand-written rather than an ODE crate's: the polynomial structure is what makes the
//! series cheap, and no general integrator can use it. The Verner 9(8) pair of the
//! `differential-equations` crate on the point-wise right-hand side is the test oracle
//! (tests/legmass.rs).
//!
//! The step: h = SAFETY min over beta, beta-dot and W of (eps / |c_m|)^(1/m) for the last
//! two orders m of each series (the truncated terms' size; Jorba and Zou's estimate), eps the
//! tolerance times max(1, |value|).

use crate::math::vec2::Vec2;

/// Order of the series of beta (beta-dot to `ORDER - 1`, W to `ORDER`).
pub const ORDER: usize = 24;
/// Coefficients of a series, orders 0..=ORDER.
pub const NT: usize = ORDER + 1;
/// Coefficients of the motion's polynomials (degree <= 10: J holds d_k^2).
const NP: usize = 11;
/// Degree of J (d_k^2); J-dot and P_w have one less.
const DEG_J: usize = 10;
/// Degree of S_z and S_y (d_k).
const DEG_S: usize = 5;
/// Degree of d_k-dot, hence of P_a, P_c and P_s.
const DEG_RATE: usize = 4;
/// Least order at which a series may end early.
const MIN_ORDER: usize = 6;
/// Fraction of the estimated step taken.
const SAFETY: f64 = 0.8;

/// A polynomial in sigma = t - t_a, ascending coefficients.
pub type Poly = [f64; NP];

/// The polynomial coefficients of the equation of motion and of the power about one instant
/// t_a, in sigma = t - t_a [s]. Units: J [kg m^2], the others make beta-ddot J [N m] and P
/// [W] with the angle in rad.
#[derive(Debug, Clone, Copy, Default)]
pub struct MotionPolys {
    /// J, the inertia about the pivot.
    pub j: Poly,
    /// J-dot.
    pub j_dot: Poly,
    /// h-dot.
    pub h_dot: Poly,
    /// g S_z.
    pub g_sz: Poly,
    /// g S_y.
    pub g_sy: Poly,
    /// P_a (coefficient of beta-ddot in P).
    pub p_acc: Poly,
    /// P_0.
    pub p_const: Poly,
    /// P_w (coefficient of beta-dot^2).
    pub p_rate2: Poly,
    /// P_c (coefficient of cos beta).
    pub p_cos: Poly,
    /// P_s (coefficient of sin beta).
    pub p_sin: Poly,
}

/// One leg's protrusion about t_a: d_k(sigma) = sum c_i sigma^i (degree <= 5) [m].
#[derive(Debug, Clone, Copy)]
pub struct LegPoly {
    /// Coefficients of d_k = p_k + r - L/2.
    pub d: [f64; 6],
    /// v_k, the leg's axis in the core frame.
    pub v: Vec2,
    /// a . v_k [m].
    pub a_dot_v: f64,
    /// a x v_k [m].
    pub a_cross_v: f64,
}

/// Taylor coefficients at s_a of the quintic blend b(s) = 10 s^3 - 15 s^4 + 6 s^5
/// (b^(i)(s_a) / i!, i = 0..=5).
pub fn quintic_blend_series(s: f64) -> [f64; 6] {
    let s2 = s * s;
    [
        s2 * s * (10.0 - 15.0 * s + 6.0 * s2),
        30.0 * s2 * (1.0 - 2.0 * s + s2),
        30.0 * s * (1.0 - 3.0 * s + 2.0 * s2),
        10.0 - 60.0 * s + 60.0 * s2,
        -15.0 + 30.0 * s,
        6.0,
    ]
}

impl MotionPolys {
    /// The polynomials of the core and the held legs (constants: `j_const` = J,
    /// `g_sz_const` = g S_z, `g_sy_const` = g S_y), before [`MotionPolys::add_leg`] adds
    /// the moving legs.
    pub fn constant(j_const: f64, g_sz_const: f64, g_sy_const: f64) -> Self {
        let mut m = MotionPolys::default();
        m.j[0] = j_const;
        m.g_sz[0] = g_sz_const;
        m.g_sy[0] = g_sy_const;
        m
    }

    /// Adds a moving leg of mass `mr` [kg] (pivot distance `rho` [m], gravity `g`
    /// [m/s^2]).
    pub fn add_leg(&mut self, leg: &LegPoly, mr: f64, rho: f64, g: f64) {
        let m = self;
        let d = &leg.d;
        // d-dot (degree 4) and d-ddot (degree 3).
        let r: [f64; 5] = std::array::from_fn(|i| (i + 1) as f64 * d[i + 1]);
        let a: [f64; 4] = std::array::from_fn(|i| ((i + 2) * (i + 1)) as f64 * d[i + 2]);
        let (vz, vy) = (leg.v.z, leg.v.y);
        // J: M_r (rho^2 + 2 d a.v + d^2); g S: M_r g (d v - rho e_z).
        m.j[0] += mr * rho * rho;
        m.g_sz[0] -= mr * g * rho;
        for (i, &di) in d.iter().enumerate() {
            m.j[i] += mr * 2.0 * leg.a_dot_v * di;
            m.g_sz[i] += mr * g * vz * di;
            m.g_sy[i] += mr * g * vy * di;
            add_product(&mut m.j[i..], mr * di, d);
        }
        for (i, &ri) in r.iter().enumerate() {
            // J-dot = 2 M_r d-dot (a.v + d); P_w = M_r d-dot (rho v_z - d); P_0 = M_r
            // d-dot d-ddot; P_a, P_c, P_s: M_r d-dot (rho v_y, g v_y, -g v_z).
            m.j_dot[i] += 2.0 * mr * ri * leg.a_dot_v;
            m.p_rate2[i] += mr * ri * rho * vz;
            m.p_acc[i] += mr * rho * vy * ri;
            m.p_cos[i] += mr * g * vy * ri;
            m.p_sin[i] -= mr * g * vz * ri;
            add_product(&mut m.j_dot[i..], 2.0 * mr * ri, d);
            add_product(&mut m.p_rate2[i..], -mr * ri, d);
            add_product(&mut m.p_const[i..], mr * ri, &a);
        }
        // h-dot = M_r d-ddot (a x v).
        for (h, &ak) in m.h_dot.iter_mut().zip(&a) {
            *h += mr * ak * leg.a_cross_v;
        }
    }
}

/// out_k += c p_k (the part of a product of polynomials from one coefficient `c`).
#[inline]
fn add_product(out: &mut [f64], c: f64, p: &[f64]) {
    for (o, &pk) in out.iter_mut().zip(p) {
        *o += c * pk;
    }
}

/// The series of one step about t_a: beta, W (orders 0..=ORDER) and beta-dot (0..ORDER).
#[derive(Debug, Clone, Copy)]
pub struct Series {
    /// beta_i [rad / s^i].
    pub beta: [f64; NT],
    /// W_i [J / s^i].
    pub work: [f64; NT],
    /// The step it supports [s]: the reach if the series ended early, else the estimate
    /// from its last two terms (module docs).
    pub step_s: f64,
}

/// The Taylor coefficients of beta and W about t_a from beta, beta-dot and W there.
/// With `work` false, W's are left zero (trial integrations that need only the events).
pub fn expand(
    m: &MotionPolys,
    (beta, rate, work0): (f64, f64, f64),
    work: bool,
    tol: f64,
    reach_s: f64,
) -> Series {
    let mut x = [0.0; NT];
    let mut w = [0.0; NT];
    // j beta_j (the sine and cosine recurrences' weights), sin and cos of beta, beta-dot,
    // beta-ddot and beta-dot^2, orders 0..ORDER.
    let mut jx = [0.0; ORDER];
    let mut s = [0.0; ORDER];
    let mut c = [0.0; ORDER];
    let mut y = [0.0; ORDER];
    let mut q = [0.0; ORDER];
    let mut y2 = [0.0; ORDER];
    x[0] = beta;
    x[1] = rate;
    w[0] = work0;
    let inv_j0 = 1.0 / m.j[0];
    let eps_b = tol * beta.abs().max(1.0);
    let eps_y = tol * rate.abs().max(1.0);
    let eps_w = tol * work0.abs().max(1.0);
    // The step to `reach_s` (with the safety factor), and its power k + 1.
    let hr = reach_s / SAFETY;
    let mut hk1 = hr;
    for k in 0..ORDER {
        if k == 0 {
            (s[0], c[0]) = beta.sin_cos();
        } else {
            // (sin beta)' = beta' cos beta, (cos beta)' = -beta' sin beta.
            jx[k] = k as f64 * x[k];
            let inv_k = 1.0 / k as f64;
            let (sk, ck) = conv2(&jx[1..=k], &c[..k], &s[..k]);
            s[k] = sk * inv_k;
            c[k] = -ck * inv_k;
        }
        y[k] = (k + 1) as f64 * x[k + 1];
        let num = m.h_dot.get(k).copied().unwrap_or(0.0)
            + conv_pair(&m.g_sz[..=DEG_S], &m.g_sy[..=DEG_S], &c[..=k], &s[..=k])
            - conv(&m.j_dot[..=DEG_J - 1], &y[..=k])
            - conv(&m.j[1..=DEG_J], &q[..k]);
        q[k] = num * inv_j0;
        if k + 2 < NT {
            x[k + 2] = q[k] / ((k + 1) * (k + 2)) as f64;
        }
        if work {
            // The square's coefficient by symmetry: 2 sum_(j < k - j) y_j y_(k-j) (+ the
            // middle term).
            let half = conv(&y[..k.div_ceil(2)], &y[k / 2 + 1..=k]);
            y2[k] = 2.0 * half + if k % 2 == 0 { y[k / 2] * y[k / 2] } else { 0.0 };
            let p = m.p_const.get(k).copied().unwrap_or(0.0)
                + conv(&m.p_acc[..=DEG_RATE], &q[..=k])
                + conv(&m.p_rate2[..=DEG_J - 1], &y2[..=k])
                + conv_pair(
                    &m.p_cos[..=DEG_RATE],
                    &m.p_sin[..=DEG_RATE],
                    &c[..=k],
                    &s[..=k],
                );
            w[k + 1] = p / (k + 1) as f64;
        }
        // Short pieces end early: the last two terms of every series below the tolerance at
        // the reach (the last of beta-dot is (k + 2) beta_(k+2)).
        if k + 2 >= MIN_ORDER && k + 2 < ORDER {
            let hk = hk1 / hr;
            let hk2 = hk1 * hr;
            if x[k + 1].abs() * hk1 <= eps_b
                && x[k + 2].abs() * hk2 <= eps_b
                && y[k].abs() * hk <= eps_y
                && (k + 2) as f64 * x[k + 2].abs() * hk1 <= eps_y
                && (!work || (w[k].abs() * hk <= eps_w && w[k + 1].abs() * hk1 <= eps_w))
            {
                return Series {
                    beta: x,
                    work: w,
                    step_s: reach_s,
                };
            }
        }
        hk1 *= hr;
    }
    let mut sr = Series {
        beta: x,
        work: w,
        step_s: 0.0,
    };
    sr.step_s = step_size(&sr, tol);
    sr
}

/// [`conv`] of one `p` with two series at once: (p * a, p * b).
#[inline]
fn conv2(p: &[f64], a: &[f64], b: &[f64]) -> (f64, f64) {
    p.iter()
        .zip(a.iter().rev().zip(b.iter().rev()))
        .fold((0.0, 0.0), |(sa, sb), (u, (va, vb))| {
            (sa + u * va, sb + u * vb)
        })
}

/// [`conv`] of two polynomials with two series, summed: p * a + q * b.
#[inline]
fn conv_pair(p: &[f64], q: &[f64], a: &[f64], b: &[f64]) -> f64 {
    p.iter()
        .zip(q)
        .zip(a.iter().rev().zip(b.iter().rev()))
        .map(|((u, w), (va, vb))| u * va + w * vb)
        .sum()
}

/// sum_j p_j a_(n-1-j) over j < min(|p|, n), n = |a|: the newest coefficient of a
/// product of series (`a` up to the order sought, `p` from order 0 or a shifted start).
#[inline]
fn conv(p: &[f64], a: &[f64]) -> f64 {
    p.iter().zip(a.iter().rev()).map(|(u, v)| u * v).sum()
}

/// The step [s] the series supports at tolerance `tol` (relative to max(1, |value|)).
fn step_size(sr: &Series, tol: f64) -> f64 {
    let mut h = f64::INFINITY;
    let mut bound = |scale: f64, coef: f64, m: usize| {
        let a = coef.abs();
        if a > 0.0 {
            let eps = tol * scale.abs().max(1.0);
            h = h.min((eps / a).powf(1.0 / m as f64));
        }
    };
    let x = &sr.beta;
    for m in [ORDER - 1, ORDER] {
        bound(x[0], x[m], m);
        bound(sr.work[0], sr.work[m], m);
    }
    for m in [ORDER - 2, ORDER - 1] {
        // beta-dot's coefficient of order m is (m + 1) beta_(m+1).
        bound(x[1], (m + 1) as f64 * x[m + 1], m);
    }
    SAFETY * h
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motion::schedule::quintic_blend;

    /// The blend's series about s_a sums to the blend at s_a + sigma (a quintic: exactly, to
    /// rounding), and its first two coefficients are the blend's slope and half its
    /// curvature (`quintic_blend`, written independently).
    #[test]
    fn the_blend_series_reproduces_the_blend() {
        for &sa in &[0.0, 0.13, 0.5, 0.77, 1.0] {
            let c = quintic_blend_series(sa);
            let (_, db, ddb) = quintic_blend(sa);
            assert!((c[1] - db).abs() < 1e-13 && (2.0 * c[2] - ddb).abs() < 1e-12);
            for &sig in &[-0.3, -0.01, 0.05, 0.2, 0.4] {
                let s = sa + sig;
                let sum = c.iter().rev().fold(0.0, |acc, &ci| acc * sig + ci);
                let b = s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
                assert!(
                    (sum - b).abs() < 1e-13,
                    "s_a {sa}, sigma {sig}: {sum} vs {b}"
                );
            }
        }
    }

    /// A rigid pendulum (constant J and S, no legs moving): the series' second and third
    /// coefficients are beta-ddot / 2 and beta-dddot / 6 from the equation and its time
    /// derivative, J beta-dddot = g beta-dot (-sin beta S_z + cos beta S_y).
    #[test]
    fn a_pendulum_series_has_the_equations_derivatives() {
        let (j, gsz, gsy) = (0.7, -4.1, 1.3);
        let m = MotionPolys::constant(j, gsz, gsy);
        let (b, w) = (1.1, 2.3);
        let sr = expand(&m, (b, w, 0.0), true, 1e-15, 1.0);
        let acc = (gsz * b.cos() + gsy * b.sin()) / j;
        let jerk = w * (-gsz * b.sin() + gsy * b.cos()) / j;
        assert!((2.0 * sr.beta[2] - acc).abs() < 1e-14 * acc.abs());
        assert!((6.0 * sr.beta[3] - jerk).abs() < 1e-14 * jerk.abs());
        assert!(sr.work.iter().all(|&v| v == 0.0), "no legs move: no work");
    }
}
