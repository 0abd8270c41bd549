//! Carlson's symmetric elliptic integral R_F and the incomplete integral of the first kind,
//! used for the closed-form time of the Phase II pendulum motion.

/// Carlson's R_F(x, y, z) for x, y, z >= 0 with at most one of them zero
/// (B. C. Carlson, Numer. Algorithms 10 (1995), duplication algorithm). The truncation
/// error is below 1e-16 relative.
pub fn carlson_rf(x: f64, y: f64, z: f64) -> f64 {
    const ERRTOL: f64 = 0.0025;
    let (mut x, mut y, mut z) = (x, y, z);
    // Each step divides the spread by about 4: 200 steps cover any finite input (a NaN
    // input gives NaN instead of looping forever).
    for _ in 0..200 {
        let (sx, sy, sz) = (x.sqrt(), y.sqrt(), z.sqrt());
        let lambda = sx * (sy + sz) + sy * sz;
        x = 0.25 * (x + lambda);
        y = 0.25 * (y + lambda);
        z = 0.25 * (z + lambda);
        let mean = (x + y + z) / 3.0;
        // max |mean - v| / mean < ERRTOL, without a division per iteration.
        let spread = (mean - x).abs().max((mean - y).abs()).max((mean - z).abs());
        if spread < ERRTOL * mean {
            let inv = 1.0 / mean;
            let dx = (mean - x) * inv;
            let dy = (mean - y) * inv;
            let dz = (mean - z) * inv;
            let e2 = dx * dy - dz * dz;
            let e3 = dx * dy * dz;
            return (1.0 + (e2 / 24.0 - 0.1 - 3.0 * e3 / 44.0) * e2 + e3 / 14.0) / mean.sqrt();
        }
    }
    f64::NAN
}

/// Incomplete elliptic integral of the first kind, F(phi | m) = integral over [0, phi] of
/// 1/sqrt(1 - m sin^2), for |phi| <= 90 deg and m < 1 (m may be negative).
pub fn ellip_f(phi: f64, m: f64) -> f64 {
    let (s, c) = phi.sin_cos();
    s * carlson_rf(c * c, 1.0 - m * s * s, 1.0)
}

/// Inverse of [`ellip_f`] on [0, 90 deg]: the amplitude phi with F(phi | m) = u, for
/// 0 <= u <= K(m). Safeguarded Newton (F is increasing with F' = 1/sqrt(1 - m sin^2)).
pub fn ellip_f_inverse(u: f64, m: f64) -> f64 {
    let half_pi = std::f64::consts::FRAC_PI_2;
    let (mut lo, mut hi) = (0.0, half_pi);
    if u <= 0.0 {
        return 0.0;
    }
    let mut phi = u.min(half_pi);
    for _ in 0..200 {
        let g = ellip_f(phi, m) - u;
        if g < 0.0 {
            lo = phi;
        } else if g > 0.0 {
            hi = phi;
        } else {
            return phi;
        }
        let s = phi.sin();
        let newton = phi - g * (1.0 - m * s * s).sqrt();
        let next = if newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
        if (next - phi).abs() <= 2.0 * f64::EPSILON || hi - lo <= 2.0 * f64::EPSILON {
            return next;
        }
        phi = next;
    }
    phi
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Composite Gauss-Legendre (5 points) on many panels: an independent quadrature.
    fn quad(f: impl Fn(f64) -> f64, a: f64, b: f64) -> f64 {
        let nodes = [
            (0.0, 128.0 / 225.0),
            (0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
            (-0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
            (0.906_179_845_938_664, 0.236_926_885_056_189_1),
            (-0.906_179_845_938_664, 0.236_926_885_056_189_1),
        ];
        let panels = 2000;
        let h = (b - a) / panels as f64;
        let mut sum = 0.0;
        for i in 0..panels {
            let mid = a + (i as f64 + 0.5) * h;
            for (x, w) in nodes {
                sum += w * f(mid + 0.5 * h * x);
            }
        }
        sum * 0.5 * h
    }

    #[test]
    fn ellip_f_matches_quadrature() {
        for &m in &[-20.0, -1.0, 0.0, 0.3, 0.9, 0.999] {
            for &phi in &[0.1, 0.7, 1.2, std::f64::consts::FRAC_PI_2 - 1e-3] {
                let q = quad(|t| 1.0 / (1.0 - m * t.sin().powi(2)).sqrt(), 0.0, phi);
                let f = ellip_f(phi, m);
                assert!(
                    (f - q).abs() < 1e-13 * q.max(1.0),
                    "m={m} phi={phi}: {f} vs {q}"
                );
            }
        }
    }

    #[test]
    fn complete_integral_known_value() {
        // K(m = 1/2) = Gamma(1/4)^2 / (4 sqrt(pi)) = 1.854074677301372 (DLMF 19.6.E1).
        let k = ellip_f(std::f64::consts::FRAC_PI_2, 0.5);
        assert!((k - 1.854_074_677_301_372).abs() < 1e-14);
    }

    #[test]
    fn inverse_roundtrips() {
        for &m in &[-5.0, 0.0, 0.5, 0.99] {
            for &phi in &[0.0, 0.2, 0.9, 1.5] {
                let u = ellip_f(phi, m);
                assert!((ellip_f_inverse(u, m) - phi).abs() < 1e-13);
            }
        }
    }
}
