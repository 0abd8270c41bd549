//! The rate spline of the `spline` Phase I profile: the rear leg's extension rate r1-dot as a
//! monotone piecewise cubic (PCHIP, Fritsch-Carlson shape preserving) through K knots
//! equispaced in normalised time tau = t / T over Phase I (tau_i = i / (K - 1); one knot is a
//! constant rate).
//!
//! Why time and not extension: with the rate given over normalised time, everything is
//! closed form. With v(tau) the spline, r1(t) = r_{1,0} + T * integral_0^tau v, and Phase I
//! ends when r1 reaches its end value, so its duration is exactly
//! T = (r_end - r_{1,0}) / integral_0^1 v (no root finding, no quadrature); r1-dot = v(tau),
//! r1-ddot = v'(tau) / T. The piecewise cubic is C1, so r1, r1-dot and r1-ddot are continuous
//! over the whole Phase I (r1-ddot is what the force and energy analyses differentiate).
//!
//! Positivity: on each interval a PCHIP is monotone between its two knot values, so the rate
//! never leaves [min knot, max knot]; knots > 0 give a rate > 0 everywhere.
//!
//! Exactness of the constant case: the spline is stored as v_0 + w(tau), with the integrals
//! of w accumulated per interval. Equal knots give w = 0 identically (every slope is 0), so
//! r1 = r_{1,0} + v_0 t, r1-dot = v_0, r1-ddot = 0 and T = travel / v_0, bit for bit the
//! `constant_rate` profile.

/// Most knots a spline profile may have.
pub const MAX_KNOTS: usize = 12;

/// A rate spline over normalised time [0, 1] (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RateSpline {
    n: usize,
    /// Knot rates v_i [m/s].
    v: [f64; MAX_KNOTS],
    /// Slopes dv/dtau at the knots [m/s per unit tau].
    d: [f64; MAX_KNOTS],
    /// Cumulative integral of (v - v_0) from 0 to tau_i.
    c: [f64; MAX_KNOTS],
}

/// Rate, its tau-derivative, and the integral of (rate - first knot) from 0, at one tau.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SplinePoint {
    /// v(tau).
    pub rate: f64,
    /// dv/dtau.
    pub slope: f64,
    /// integral_0^tau (v - v_0) dtau'.
    pub excess: f64,
}

impl RateSpline {
    /// The PCHIP through `rates` (1..=[`MAX_KNOTS`] values; the caller validates them).
    pub fn new(rates: &[f64]) -> Self {
        let n = rates.len().clamp(1, MAX_KNOTS);
        let mut v = [0.0; MAX_KNOTS];
        v[..n].copy_from_slice(&rates[..n]);
        let mut d = [0.0; MAX_KNOTS];
        if n >= 2 {
            let h = 1.0 / (n - 1) as f64;
            let delta = |k: usize| (v[k + 1] - v[k]) / h;
            if n == 2 {
                d[0] = delta(0);
                d[1] = delta(0);
            } else {
                // Interior: the weighted harmonic mean of the neighbouring secants (equal
                // spacing: the plain harmonic mean), 0 at a local extremum (Fritsch-Butland,
                // as SciPy's PchipInterpolator).
                for (k, dk) in d.iter_mut().enumerate().take(n - 1).skip(1) {
                    let (a, b) = (delta(k - 1), delta(k));
                    *dk = if a * b <= 0.0 {
                        0.0
                    } else {
                        2.0 / (1.0 / a + 1.0 / b)
                    };
                }
                // Ends: the one-sided three-point formula, kept shape preserving.
                d[0] = end_slope(delta(0), delta(1));
                d[n - 1] = end_slope(delta(n - 2), delta(n - 3));
            }
        }
        let mut s = Self {
            n,
            v,
            d,
            c: [0.0; MAX_KNOTS],
        };
        for i in 0..n.saturating_sub(1) {
            s.c[i + 1] = s.c[i] + s.interval_excess(i, 1.0);
        }
        s
    }

    /// Number of knots.
    pub fn knots(&self) -> usize {
        self.n
    }

    /// The knot rates.
    pub fn rates(&self) -> &[f64] {
        &self.v[..self.n]
    }

    /// integral_0^1 v dtau: the mean rate over Phase I [m/s].
    pub fn mean_rate(&self) -> f64 {
        self.v[0] + self.c[self.n - 1]
    }

    fn h(&self) -> f64 {
        1.0 / (self.n - 1) as f64
    }

    /// integral of (v - v_0) over interval `i` from its start to local coordinate `s`.
    fn interval_excess(&self, i: usize, s: f64) -> f64 {
        let h = self.h();
        let (vi, dv) = (self.v[i], self.v[i + 1] - self.v[i]);
        let (s2, s3, s4) = (s * s, s * s * s, s * s * s * s);
        h * ((vi - self.v[0]) * s
            + dv * (s3 - 0.5 * s4)
            + h * self.d[i] * (0.25 * s4 - 2.0 / 3.0 * s3 + 0.5 * s2)
            + h * self.d[i + 1] * (0.25 * s4 - s3 / 3.0))
    }

    /// The spline at normalised time `tau`; outside [0, 1] the end rates continue
    /// unchanged (slope 0). At exactly 0 and 1 the slope is the spline's own one-sided
    /// slope (the start and the braking instant belong to Phase I: its r1-ddot there is the
    /// limit from inside, not the zero of the continuation).
    pub fn at(&self, tau: f64) -> SplinePoint {
        let n = self.n;
        if n == 1 || tau < 0.0 {
            return SplinePoint {
                rate: self.v[0],
                slope: 0.0,
                excess: 0.0,
            };
        }
        // (Within rounding of 1, as at the braking instant t = T computed as a sum, the
        // spline's own end.)
        if tau > 1.0 + 4.0 * f64::EPSILON {
            return SplinePoint {
                rate: self.v[n - 1],
                slope: 0.0,
                excess: self.c[n - 1] + (self.v[n - 1] - self.v[0]) * (tau - 1.0),
            };
        }
        let h = self.h();
        let i = ((tau / h) as usize).min(n - 2);
        let s = (tau - i as f64 * h) / h;
        let (vi, dv) = (self.v[i], self.v[i + 1] - self.v[i]);
        let (di, dj) = (self.d[i], self.d[i + 1]);
        let s2 = s * s;
        let s3 = s2 * s;
        let rate =
            vi + dv * (3.0 * s2 - 2.0 * s3) + h * di * (s - 2.0 * s2 + s3) + h * dj * (s3 - s2);
        let slope = dv * (6.0 * s - 6.0 * s2) / h
            + di * (1.0 - 4.0 * s + 3.0 * s2)
            + dj * (3.0 * s2 - 2.0 * s);
        SplinePoint {
            rate,
            slope,
            excess: self.c[i] + self.interval_excess(i, s),
        }
    }
}

/// Shape-preserving one-sided end slope from the first secant `d0` and the next `d1`.
fn end_slope(d0: f64, d1: f64) -> f64 {
    let d = 0.5 * (3.0 * d0 - d1);
    if d * d0 <= 0.0 {
        0.0
    } else if d0 * d1 < 0.0 && d.abs() > 3.0 * d0.abs() {
        3.0 * d0
    } else {
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Deterministic pseudo-random numbers in [0, 1) (SplitMix64).
    fn rng(seed: u64) -> impl FnMut() -> f64 {
        let mut x = seed;
        move || {
            x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = x;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    #[test]
    fn interpolates_stays_between_knots_and_integrates() {
        let mut r = rng(7);
        for case in 0..300 {
            let n = 1 + case % MAX_KNOTS;
            let rates: Vec<f64> = (0..n).map(|_| 0.05 + r()).collect();
            let s = RateSpline::new(&rates);
            // Through the knots.
            for (i, &v) in rates.iter().enumerate() {
                let tau = if n == 1 {
                    0.5
                } else {
                    i as f64 / (n - 1) as f64
                };
                assert!((s.at(tau).rate - v).abs() < 1e-14, "{case} knot {i}");
            }
            // Between neighbouring knots (monotone pieces), derivative and integral by
            // independent finite differences and composite Gauss-Legendre quadrature.
            let m = 400;
            for k in 0..m {
                let tau = (k as f64 + 0.37) / m as f64;
                let p = s.at(tau);
                if n >= 2 {
                    let i = ((tau * (n - 1) as f64) as usize).min(n - 2);
                    let (lo, hi) = (rates[i].min(rates[i + 1]), rates[i].max(rates[i + 1]));
                    assert!(p.rate >= lo - 1e-15 && p.rate <= hi + 1e-15, "{case} {tau}");
                }
                let e = 1e-6;
                let fd = (s.at(tau + e).rate - s.at(tau - e).rate) / (2.0 * e);
                assert!(
                    (fd - p.slope).abs() < 1e-6 * (1.0 + p.slope.abs()),
                    "{case}"
                );
            }
            let gauss = |a: f64, b: f64| {
                let x = [-0.774_596_669_241_483_4, 0.0, 0.774_596_669_241_483_4];
                let w = [5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0];
                let (c, hw) = (0.5 * (a + b), 0.5 * (b - a));
                (0..3)
                    .map(|j| w[j] * hw * (s.at(c + hw * x[j]).rate - rates[0]))
                    .sum::<f64>()
            };
            // Exact for cubics on each piece: split at the knots.
            let tau_end = 0.813;
            let mut cuts: Vec<f64> = (0..n).map(|i| i as f64 / (n.max(2) - 1) as f64).collect();
            cuts.retain(|&c| c < tau_end);
            cuts.push(tau_end);
            let q: f64 = cuts.windows(2).map(|w| gauss(w[0], w[1])).sum();
            assert!((q - s.at(tau_end).excess).abs() < 1e-14, "{case}");
            let q1: f64 = (0..n.max(2) - 1)
                .map(|i| {
                    gauss(
                        i as f64 / (n.max(2) - 1) as f64,
                        (i + 1) as f64 / (n.max(2) - 1) as f64,
                    )
                })
                .sum();
            assert!((q1 + rates[0] - s.mean_rate()).abs() < 1e-14, "{case}");
        }
    }

    #[test]
    fn equal_knots_are_exactly_constant() {
        for n in 1..=MAX_KNOTS {
            let s = RateSpline::new(&vec![0.1234; n]);
            assert_eq!(s.mean_rate(), 0.1234);
            for k in 0..=100 {
                let p = s.at(k as f64 / 100.0);
                assert_eq!((p.rate, p.slope, p.excess), (0.1234, 0.0, 0.0));
            }
        }
    }

    #[test]
    fn monotone_data_gives_a_monotone_rate() {
        let s = RateSpline::new(&[0.1, 0.1, 0.3, 0.31, 0.9]);
        let mut prev = 0.0;
        for k in 0..=1000 {
            let v = s.at(k as f64 / 1000.0).rate;
            assert!(v >= prev - 1e-15);
            prev = v;
        }
    }
}
