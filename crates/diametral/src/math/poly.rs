//! Real polynomials of low degree (at most [`MAX_DEGREE`]), coefficients lowest degree first:
//! products, derivatives and every real root inside an interval.
//!
//! The roots are isolated by the roots of the derivative (recursively): between two
//! consecutive critical points a polynomial is monotone, so it has a root there exactly
//! when its values at the two points differ in sign, and bisection finds it to the last
//! bit. No root is missed, whatever the spacing of the roots (a double root, where the
//! polynomial touches zero without changing sign, is found as a root of the derivative at
//! which the polynomial is zero to rounding only if it is exactly zero there; see
//! [`roots_in`]). Hand-written: a few dozen lines on fixed-size arrays, no allocation, which
//! a general polynomial crate (companion-matrix eigenvalues) would not give.

/// The highest degree handled.
pub const MAX_DEGREE: usize = 8;

/// A polynomial of degree at most [`MAX_DEGREE`]: `c[i]` multiplies x^i.
pub type Poly = [f64; MAX_DEGREE + 1];

/// The polynomial with coefficients `c` (lowest degree first; at most MAX_DEGREE + 1).
pub fn poly(c: &[f64]) -> Poly {
    let mut p = [0.0; MAX_DEGREE + 1];
    p[..c.len()].copy_from_slice(c);
    p
}

/// The degree of `p` (0 for a constant, also for the zero polynomial).
pub fn degree(p: &Poly) -> usize {
    p.iter().rposition(|&c| c != 0.0).unwrap_or(0)
}

/// p(x) by Horner's rule.
pub fn eval(p: &Poly, x: f64) -> f64 {
    p[..=degree(p)]
        .iter()
        .rev()
        .fold(0.0, |acc, &c| acc * x + c)
}

/// p + q.
pub fn add(p: &Poly, q: &Poly) -> Poly {
    std::array::from_fn(|i| p[i] + q[i])
}

/// k p.
pub fn scale(p: &Poly, k: f64) -> Poly {
    p.map(|c| k * c)
}

/// p q (the degrees must sum to at most [`MAX_DEGREE`]).
pub fn mul(p: &Poly, q: &Poly) -> Poly {
    let (dp, dq) = (degree(p), degree(q));
    assert!(
        dp + dq <= MAX_DEGREE,
        "product of degree {} > {MAX_DEGREE}",
        dp + dq
    );
    let mut out = [0.0; MAX_DEGREE + 1];
    for i in 0..=dp {
        for j in 0..=dq {
            out[i + j] += p[i] * q[j];
        }
    }
    out
}

/// p'.
pub fn derivative(p: &Poly) -> Poly {
    std::array::from_fn(|i| {
        if i < MAX_DEGREE {
            (i + 1) as f64 * p[i + 1]
        } else {
            0.0
        }
    })
}

/// The roots of `p` in the closed interval [lo, hi], ascending, written to `out`; returns how
/// many (at most [`MAX_DEGREE`]). A root is located to the last bit where `p` changes
/// sign, or where `p` is exactly zero at a critical point or an end. A root of even
/// multiplicity at which the computed `p` does not reach zero exactly is not reported (the
/// values there are within rounding of zero; callers that need such touching points take
/// the critical points of `p` themselves), nor are two roots so close that the rounding of
/// `p` hides its sign between them (a double root to rounding). The zero polynomial has no
/// reported roots.
pub fn roots_in(p: &Poly, lo: f64, hi: f64, out: &mut [f64; MAX_DEGREE]) -> usize {
    let d = degree(p);
    if d == 0 || lo > hi || lo.is_nan() || hi.is_nan() {
        return 0;
    }
    if d == 1 {
        let x = -p[0] / p[1];
        if (lo..=hi).contains(&x) {
            out[0] = x;
            return 1;
        }
        return 0;
    }
    // The monotone pieces: between lo, the derivative's roots inside, and hi.
    let mut crit = [0.0; MAX_DEGREE];
    let m = roots_in(&derivative(p), lo, hi, &mut crit);
    let mut count = 0;
    let mut push = |x: f64, count: &mut usize| {
        if *count == 0 || out[*count - 1] != x {
            out[*count] = x;
            *count += 1;
        }
    };
    let mut a = lo;
    let mut fa = eval(p, a);
    if fa == 0.0 {
        push(a, &mut count);
    }
    for &b in crit[..m].iter().chain(std::iter::once(&hi)) {
        let fb = eval(p, b);
        if fb == 0.0 {
            push(b, &mut count);
        } else if fa != 0.0 && (fa < 0.0) != (fb < 0.0) {
            push(bisect(p, a, fa, b), &mut count);
        }
        a = b;
        fa = fb;
    }
    count
}

/// The root of `p` in (a, b), where `p` is monotone and `p(a) = fa` and `p(b)` differ in
/// sign: Newton's method safeguarded by bisection (a step that leaves the bracket, or does
/// not halve it, is replaced by the midpoint), until the bracket is two adjacent floats or
/// a step no longer moves the iterate.
fn bisect(p: &Poly, mut a: f64, fa: f64, mut b: f64) -> f64 {
    let dp = derivative(p);
    let neg_at_a = fa < 0.0;
    let mut x = 0.5 * (a + b);
    let mut width = (b - a).abs();
    loop {
        let fx = eval(p, x);
        if fx == 0.0 {
            return x;
        }
        if (fx < 0.0) == neg_at_a {
            a = x;
        } else {
            b = x;
        }
        let (lo, hi) = (a.min(b), a.max(b));
        let mid = 0.5 * (a + b);
        if mid <= lo || mid >= hi {
            return x;
        }
        let newton = x - fx / eval(&dp, x);
        let next = if newton > lo && newton < hi && (hi - lo) < 0.5 * width {
            newton
        } else {
            mid
        };
        width = hi - lo;
        if next == x {
            return x;
        }
        x = next;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The polynomial with the given roots (and leading coefficient `lead`).
    fn from_roots(roots: &[f64], lead: f64) -> Poly {
        roots
            .iter()
            .fold(poly(&[lead]), |acc, &r| mul(&acc, &poly(&[-r, 1.0])))
    }

    #[test]
    fn every_simple_root_inside_is_found_to_rounding() {
        let mut x = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64
        };
        for case in 0..2000 {
            let deg = 1 + case % 6;
            // Roots in [-1, 2], some close together (a pair 1e-6 apart among others of a
            // sextic is, in coefficient form, a double root to rounding: see roots_in).
            let mut roots: Vec<f64> = (0..deg).map(|_| 3.0 * next() - 1.0).collect();
            if case % 5 == 0 && deg >= 2 {
                roots[1] = roots[0] + if deg <= 3 { 1e-6 } else { 1e-3 };
            }
            roots.sort_by(f64::total_cmp);
            let lead = if case % 2 == 0 { 1.0 } else { -2.5 };
            let p = from_roots(&roots, lead);
            let mut out = [0.0; MAX_DEGREE];
            let n = roots_in(&p, 0.0, 1.0, &mut out);
            let inside: Vec<f64> = roots
                .iter()
                .copied()
                .filter(|r| (1e-9..=1.0 - 1e-9).contains(r))
                .collect();
            assert_eq!(n, inside.len(), "case {case}: {roots:?} -> {:?}", &out[..n]);
            for (got, want) in out[..n].iter().zip(&inside) {
                // Within the root's condition: the rounding of p near it (a few ulps of
                // sum |c_i x^i|) over the slope there (small for a root with a neighbour
                // close).
                let size: f64 = p
                    .iter()
                    .enumerate()
                    .map(|(i, c)| (c * want.powi(i as i32)).abs())
                    .sum();
                let slope = eval(&derivative(&p), *want).abs();
                let bound = 1e-14 + 64.0 * f64::EPSILON * size / slope;
                assert!(
                    (got - want).abs() <= bound,
                    "case {case}: {got} vs {want} ({bound:e})"
                );
            }
        }
    }

    #[test]
    fn a_root_is_bracketed_by_a_sign_change_of_the_value() {
        // x^4 - 10 x^2 + 9 = (x^2 - 1)(x^2 - 9): roots -3, -1, 1, 3.
        let p = poly(&[9.0, 0.0, -10.0, 0.0, 1.0]);
        let mut out = [0.0; MAX_DEGREE];
        let n = roots_in(&p, -5.0, 5.0, &mut out);
        assert_eq!(&out[..n], &[-3.0, -1.0, 1.0, 3.0]);
        for r in &out[..n] {
            assert_eq!(eval(&p, *r), 0.0);
        }
        // The critical point x = 0 (a maximum of value 9) is not a root.
        let n = roots_in(&p, -0.5, 0.5, &mut out);
        assert_eq!(n, 0);
        // An exact double root at an end and inside.
        let q = from_roots(&[0.5, 0.5, 2.0], 1.0);
        let n = roots_in(&q, 0.0, 1.0, &mut out);
        assert_eq!(&out[..n], &[0.5]);
    }

    #[test]
    fn products_and_derivatives_match_their_closed_forms() {
        let p = poly(&[1.0, -2.0, 3.0]);
        let q = poly(&[0.5, 4.0]);
        let pq = mul(&p, &q);
        assert_eq!(&pq[..4], &[0.5, 3.0, -6.5, 12.0]);
        assert_eq!(&derivative(&pq)[..3], &[3.0, -13.0, 36.0]);
        assert_eq!(degree(&pq), 3);
        for x in [-1.5, 0.0, 0.3, 2.0] {
            assert!((eval(&pq, x) - eval(&p, x) * eval(&q, x)).abs() < 1e-12);
            assert!(
                (eval(&add(&p, &scale(&q, 2.0)), x) - (eval(&p, x) + 2.0 * eval(&q, x))).abs()
                    < 1e-12
            );
        }
    }
}
