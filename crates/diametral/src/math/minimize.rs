//! One-dimensional minimisation: Brent's method (parabolic interpolation safeguarded by
//! golden-section steps; R. P. Brent, *Algorithms for Minimization without Derivatives*,
//! 1973, ch. 5), the one search behind every refined extremum of the analysis (the
//! clearance minima, the force extremes, the least Phase II rate with leg mass).
//!
//! The search works on an open bracket (a, b) that holds a minimum and never evaluates `f`
//! at its ends (they are scan points or mode boundaries, evaluated elsewhere). It stops when
//! the minimum is located to `rel * |x| + abs` (the interval left is at most four times
//! that). Non-finite values of `f` are treated as worse than any finite value, so a bracket
//! partly outside the function's domain still finds the finite minimum (golden-section
//! steps are taken until the parabola is safe).

/// The tolerance on the argument: `rel * |x| + abs`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerance {
    /// Relative part.
    pub rel: f64,
    /// Absolute part (keep it positive near x = 0).
    pub abs: f64,
}

/// The result of a search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Minimum {
    /// Argument of the least value evaluated.
    pub x: f64,
    /// That value.
    pub f: f64,
    /// How many times `f` was evaluated (the start value, when given, not counted).
    pub evaluations: u32,
}

/// The golden-section fraction (3 - sqrt 5) / 2.
const CGOLD: f64 = 0.381_966_011_250_105_1;

/// Most iterations; golden-section steps alone shrink the bracket by 0.618 each, so 200 of
/// them reach any tolerance above 1e-40 of the bracket.
const MAX_ITER: u32 = 200;

/// Brent's method for the least value of `f` on the open interval (a, b), started at `x0`
/// strictly inside with `f(x0) = f0` (or, with `start` `None`, at the golden-section point
/// from `a`, evaluated). Returns the best point evaluated: never worse than the start.
pub fn brent_min(
    mut f: impl FnMut(f64) -> f64,
    a: f64,
    b: f64,
    start: Option<(f64, f64)>,
    tol: Tolerance,
) -> Minimum {
    let (mut a, mut b) = if a <= b { (a, b) } else { (b, a) };
    let mut evaluations = 0;
    let mut eval = |x: f64, n: &mut u32| {
        *n += 1;
        let v = f(x);
        if v.is_nan() { f64::INFINITY } else { v }
    };
    let (x0, f0) = match start {
        Some((x, v)) => (x, if v.is_nan() { f64::INFINITY } else { v }),
        None => {
            let x = a + CGOLD * (b - a);
            (x, eval(x, &mut evaluations))
        }
    };
    let (mut x, mut w, mut v) = (x0, x0, x0);
    let (mut fx, mut fw, mut fv) = (f0, f0, f0);
    let (mut d, mut e) = (0.0f64, 0.0f64);
    for _ in 0..MAX_ITER {
        let xm = 0.5 * (a + b);
        let tol1 = tol.rel * x.abs() + tol.abs;
        let tol2 = 2.0 * tol1;
        if (x - xm).abs() <= tol2 - 0.5 * (b - a) {
            break;
        }
        let mut golden = true;
        if e.abs() > tol1 {
            // Parabola through x, w, v.
            let r = (x - w) * (fx - fv);
            let mut q = (x - v) * (fx - fw);
            let mut p = (x - v) * q - (x - w) * r;
            q = 2.0 * (q - r);
            if q > 0.0 {
                p = -p;
            }
            q = q.abs();
            let etemp = e;
            e = d;
            if p.is_finite()
                && q.is_finite()
                && p.abs() < (0.5 * q * etemp).abs()
                && p > q * (a - x)
                && p < q * (b - x)
            {
                d = p / q;
                let u = x + d;
                if u - a < tol2 || b - u < tol2 {
                    d = tol1.copysign(xm - x);
                }
                golden = false;
            }
        }
        if golden {
            e = if x >= xm { a - x } else { b - x };
            d = CGOLD * e;
        }
        let u = if d.abs() >= tol1 {
            x + d
        } else {
            x + tol1.copysign(d)
        };
        let fu = eval(u, &mut evaluations);
        if fu <= fx {
            if u >= x {
                a = x;
            } else {
                b = x;
            }
            v = w;
            fv = fw;
            w = x;
            fw = fx;
            x = u;
            fx = fu;
        } else {
            if u < x {
                a = u;
            } else {
                b = u;
            }
            if fu <= fw || w == x {
                v = w;
                fv = fw;
                w = u;
                fw = fu;
            } else if fu <= fv || v == x || v == w {
                v = u;
                fv = fu;
            }
        }
    }
    Minimum {
        x,
        f: fx,
        evaluations,
    }
}

/// [`brent_min`] for the largest value: the maximum of `f` as `Minimum { f: max, .. }`.
pub fn brent_max(
    mut f: impl FnMut(f64) -> f64,
    a: f64,
    b: f64,
    start: Option<(f64, f64)>,
    tol: Tolerance,
) -> Minimum {
    let m = brent_min(|x| -f(x), a, b, start.map(|(x, v)| (x, -v)), tol);
    Minimum { f: -m.f, ..m }
}

/// Locates the smooth interior minimum that a search found (`m`, inside (a, b)) to far
/// better than the search's tolerance, and reproducibly: the vertex of the parabola through
/// x - h, x and x + h, where the value is then evaluated. Near a smooth minimum a value
/// search locates its argument only to about the square root of the rounding (the values
/// there differ by rounding alone), and where it stops depends on the rounding of every
/// value it saw; the vertex depends on two differences of values 2h apart instead: with f
/// = f* + c (x - x*)^2 + d (x - x*)^3 it is x* - (d / 2c) h^2 (a fixed offset for a given
/// h; plus ~(d / c) |x - x*|^2 from where the search stopped) to within ~eps |f| / (c h)
/// from rounding. So with a search tolerance well below `h`, and `h` well below the
/// function's scale, the location is the same whatever the rounding (to ~1e-10 of the
/// bracket) and closer to x* than the search's, and its value is the minimum to rounding.
/// Where the vertex
/// cannot be trusted it says why ([`Untrusted`]), and the caller decides.
pub fn vertex_min(
    mut f: impl FnMut(f64) -> f64,
    m: Minimum,
    h: f64,
    a: f64,
    b: f64,
) -> Result<Minimum, Untrusted> {
    let (x, fx) = (m.x, m.f);
    if !(x - h > a.min(b) && x + h < a.max(b) && fx.is_finite()) {
        return Err(Untrusted::NotInterior);
    }
    let (fl, fr) = (f(x - h), f(x + h));
    let d2 = fl + fr - 2.0 * fx;
    if !(fl.is_finite() && fr.is_finite()) {
        return Err(Untrusted::NotParabolic);
    }
    // fl, fr and fx are finite here, so d2 is.
    if d2 <= 0.0 {
        return Err(Untrusted::Flat);
    }
    let shift = 0.5 * h * (fl - fr) / d2;
    if !shift.is_finite() || shift.abs() > h {
        return Err(Untrusted::NotParabolic);
    }
    let v = x + shift;
    let fv = f(v);
    if fv.is_nan() || fv > fx + 1e-13 * fx.abs() {
        return Err(Untrusted::NotParabolic);
    }
    Ok(Minimum {
        x: v,
        f: fv,
        evaluations: m.evaluations + 3,
    })
}

/// Why [`vertex_min`] did not locate a minimum.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Untrusted {
    /// The search's result lies within the step of an end of the interval (the minimum is
    /// at the end, or the search is crawling towards it).
    NotInterior,
    /// The values either side are not above the middle one: a plateau, or a maximum (no
    /// minimum to locate better at this scale; the search's value stands).
    Flat,
    /// Curved, but not a parabola at the scale of the step (the vertex falls outside it, or
    /// is higher than the search's point): a tighter search is needed for the value.
    NotParabolic,
}

/// [`vertex_min`] for a maximum (`m` from [`brent_max`]).
pub fn vertex_max(
    mut f: impl FnMut(f64) -> f64,
    m: Minimum,
    h: f64,
    a: f64,
    b: f64,
) -> Result<Minimum, Untrusted> {
    let neg = Minimum { f: -m.f, ..m };
    vertex_min(|x| -f(x), neg, h, a, b).map(|v| Minimum { f: -v.f, ..v })
}

/// Whether a bracket reaching the end of a scanned interval (a mode's end) cannot hold a
/// value below the end's, so that a search there would only crawl to the end (whose value
/// the scan has): `b` the value at the end, and the values `fq`, `f0`, `f1` a quarter, a half and one and a
/// half grid steps in (the last two are the scan's points next to the end; for a maximum,
/// pass the values negated). A NaN `b` (no
/// value there) is never monotone.
///
/// With the four values rising away from the end (`b < fq < f0 < f1`, `b` below `fq` by
/// more than rounding), a point of the bracket below `b` needs, somewhere in the bracket, a
/// second derivative of at least
/// `min(gq / (h/4), (fq + f0 - 2 b) / (h/4)^2, (f0 + f1 - 2 b) / h^2)`, gq = (fq - b) / (h/4):
/// by the mean value theorem, a dip below `b` within the first quarter step turns the slope
/// from negative to at least gq within h/4, and a dip between two of the later points falls
/// by more than the first's height above `b` and rises by more than the second's within
/// their distance. The four values measure the second derivative twice (the parabolas
/// through the first three and the last three); the bracket is skipped when the needed
/// curvature is more than 32 times the larger measured one: the margin of the interior
/// brackets' pruning (a dip of four second differences against a parabola's eighth). The
/// quarter point keeps a curvature that changes sign between the check points (a dip hard
/// by the end, whose three-point curvature cancels) from passing as a straight rise.
pub fn end_bracket_is_monotone(b: f64, fq: f64, f0: f64, f1: f64) -> bool {
    if !(b.is_finite() && fq - b > 1e-12 * b.abs() && f0 > fq && f1 > f0) {
        return false;
    }
    // In units of the grid step h = 1: points at 0, 1/4, 1/2, 3/2.
    let (sq, s1) = ((fq - b) / 0.25, (f0 - fq) / 0.25);
    let s2 = f1 - f0;
    let near = ((s1 - sq) / 0.25).abs();
    let far = ((s2 - s1) / 0.625).abs();
    let needed = (sq / 0.25)
        .min((fq + f0 - 2.0 * b) / 0.0625)
        .min(f0 + f1 - 2.0 * b);
    needed > 32.0 * near.max(far)
}

/// Whether [`end_bracket_is_monotone`] can hold, before the quarter point is computed.
#[inline]
pub fn end_bracket_may_be_monotone(b: f64, f0: f64, f1: f64) -> bool {
    b.is_finite() && f0 - b > 1e-12 * b.abs() && f1 > f0
}

/// For a bracket from a mode's end to the first check point (half a grid step h) whose
/// [`end_bracket_is_monotone`] failed (the curvature is too large at the grid's scale),
/// the same proof one scale closer to the end: `b`, `fq`, `f0`, `f1` the values at 0, h/4,
/// h/2 and 3h/2 as there, and `z` those at h/16, h/8 and 3h/8. True when nothing in
/// [0, h/2] can be below `b`:
///
/// * on [0, 3h/8], by [`end_bracket_is_monotone`] at the step h/4 (on `b`, `z`);
/// * on (3h/8, h/2), whose ends are above `b` by d1 = z[2] - b and d2 = f0 - b at distance
///   h/8: a point there below `b` needs, by the mean value theorem (a slope below -d1 / s
///   and one above d2 / (h/8 - s) within h/8), a second derivative of at least
///   (d1 + d2) / (h/8)^2, which must exceed 32 times the largest one the second divided
///   differences of the seven points measure (the margin of [`end_bracket_is_monotone`]).
pub fn end_half_step_is_monotone(b: f64, fq: f64, f0: f64, f1: f64, z: [f64; 3]) -> bool {
    if !end_bracket_is_monotone(b, z[0], z[1], z[2]) {
        return false;
    }
    let (d1, d2) = (z[2] - b, f0 - b);
    if !(d1 > 0.0 && d2 > 0.0) {
        return false;
    }
    // In units of h.
    let x = [0.0, 0.0625, 0.125, 0.25, 0.375, 0.5, 1.5];
    let f = [b, z[0], z[1], fq, z[2], f0, f1];
    let mut curvature = 0.0f64;
    for i in 0..5 {
        let s1 = (f[i + 1] - f[i]) / (x[i + 1] - x[i]);
        let s2 = (f[i + 2] - f[i + 1]) / (x[i + 2] - x[i + 1]);
        curvature = curvature.max((2.0 * (s2 - s1) / (x[i + 2] - x[i])).abs());
    }
    // NaN anywhere fails the comparison.
    (d1 + d2) / (0.125 * 0.125) > 32.0 * curvature
}

#[cfg(test)]
mod tests {
    use super::*;

    const TIGHT: Tolerance = Tolerance {
        rel: 1e-10,
        abs: 1e-14,
    };

    /// Evaluations a golden-section search needs to shrink (a, b) to `4 tol` around x.
    fn golden_count(a: f64, b: f64, tol: f64) -> u32 {
        ((b - a) / (4.0 * tol))
            .ln()
            .div_euclid(1.618_033_988_749_895f64.ln()) as u32
            + 2
    }

    #[test]
    fn parabola_beats_golden_section() {
        // The minimum of (x - 0.3)^2 + 2 is at 0.3: parabolic interpolation is exact, so the
        // search needs far fewer evaluations than golden-section steps would.
        for tol in [
            TIGHT,
            Tolerance {
                rel: 1e-6,
                abs: 1e-9,
            },
        ] {
            let m = brent_min(|x| (x - 0.3).powi(2) + 2.0, 0.0, 1.0, None, tol);
            let t = tol.rel * 0.3 + tol.abs;
            assert!((m.x - 0.3).abs() <= 4.0 * t, "{m:?}");
            assert!((m.f - 2.0).abs() < 1e-15, "{m:?}");
            assert!(
                m.evaluations < golden_count(0.0, 1.0, t),
                "{m:?} {}",
                golden_count(0.0, 1.0, t)
            );
        }
    }

    /// (function, a, b, argument of the minimum, least value): cos on (2, 4): pi. x ln x on
    /// (0.1, 1): 1/e, value -1/e. x^4 - 3x on (0, 2): (3/4)^(1/3).
    type Case = (fn(f64) -> f64, f64, f64, f64, f64);

    fn closed_form_minima() -> [Case; 3] {
        [
            (f64::cos, 2.0, 4.0, std::f64::consts::PI, -1.0),
            (|x| x * x.ln(), 0.1, 1.0, (-1.0f64).exp(), -(-1.0f64).exp()),
            (|x| x.powi(4) - 3.0 * x, 0.0, 2.0, 0.75f64.cbrt(), {
                let x = 0.75f64.cbrt();
                x.powi(4) - 3.0 * x
            }),
        ]
    }

    #[test]
    fn the_vertex_locates_a_smooth_minimum_reproducibly() {
        for (f, a, b, x_true, f_true) in closed_form_minima() {
            let w = b - a;
            let tol = Tolerance {
                rel: 0.0,
                abs: 1e-6 * w,
            };
            let m = brent_min(f, a, b, None, tol);
            // The search alone: its tolerance, no better.
            assert!((m.x - x_true).abs() <= 4e-6 * w, "{m:?} vs {x_true}");
            let h = 4e-5 * w;
            let v = vertex_min(f, m, h, a, b).expect("a smooth interior minimum");
            // Within the cubic term's bias, |f''' / f''| h^2 / 2 (at most 1.4 h^2 here; a
            // fixed offset for a given h, not a function of the rounding).
            assert!(
                (v.x - x_true).abs() <= 1.4 * h * h + 1e-12 * w,
                "{v:?} vs {x_true}"
            );
            assert!(
                (v.f - f_true).abs() <= 4.0 * f64::EPSILON * f_true.abs(),
                "{v:?}"
            );
            // Wherever the search stopped within its tolerance, and with every value
            // perturbed by a few units of rounding, the same instant to 1e-10 of the bracket
            // (a search's own argument moves by ~1e-8 under such perturbations).
            for (k, dx) in [-3e-6, -1e-6, 0.0, 2e-6, 3.5e-6].into_iter().enumerate() {
                let noisy =
                    |x: f64| f(x) * (1.0 + 3.0 * f64::EPSILON * ((k as f64 + 7.0 * x).sin()));
                let start = Minimum {
                    x: x_true + dx * w,
                    f: noisy(x_true + dx * w),
                    evaluations: 0,
                };
                let u = vertex_min(noisy, start, 4e-5 * w, a, b).expect("near the minimum");
                assert!((u.x - v.x).abs() <= 1e-10 * w, "{dx}: {u:?} vs {v:?}");
            }
        }
        // Where it cannot be trusted it says so: at an end of the interval (a monotone
        // function) and on a maximum.
        let m = brent_min(
            |x| x,
            0.0,
            1.0,
            None,
            Tolerance {
                rel: 0.0,
                abs: 1e-6,
            },
        );
        assert_eq!(
            vertex_min(|x| x, m, 4e-5, 0.0, 1.0),
            Err(Untrusted::NotInterior)
        );
        let top = Minimum {
            x: 0.5,
            f: -0.25,
            evaluations: 0,
        };
        assert_eq!(
            vertex_min(|x| -(x - 0.5).powi(2) - 0.25, top, 1e-3, 0.0, 1.0),
            Err(Untrusted::Flat)
        );
        // Curved, but the vertex farther than its step from the search's point: not trusted.
        let off = Minimum {
            x: 0.5,
            f: 1e-6,
            evaluations: 0,
        };
        assert_eq!(
            vertex_min(|x| (x - 0.501).powi(2), off, 1e-5, 0.0, 1.0),
            Err(Untrusted::NotParabolic)
        );
    }

    #[test]
    fn smooth_minima_against_closed_forms() {
        for (f, a, b, x_true, f_true) in closed_form_minima() {
            for tol in [
                TIGHT,
                Tolerance {
                    rel: 1e-6,
                    abs: 1e-9,
                },
            ] {
                let m = brent_min(f, a, b, None, tol);
                // The argument to the tolerance asked for (a smooth minimum is located to
                // about the square root of the rounding, 1e-8, at best).
                let allowed = (4.0 * (tol.rel * x_true.abs() + tol.abs)).max(2e-8);
                assert!((m.x - x_true).abs() <= allowed, "{m:?} vs {x_true}");
                assert!((m.f - f_true).abs() <= 1e-12, "{m:?} vs {f_true}");
                let t = tol.rel * x_true.abs() + tol.abs;
                assert!(m.evaluations <= golden_count(a, b, t) + 5, "{m:?}");
            }
        }
    }

    /// Over random quadratics, sinusoids and cubics (curvature varying over the bracket)
    /// and dips within the first half step as wide as the closer proof's points resolve
    /// (0.3 to 1 of their step h/4; narrower ones no sampling can see): whenever the closer proof passes, a dense scan of the first half step
    /// finds nothing below the end's value; and it passes for many brackets whose
    /// grid-scale test fails.
    #[test]
    fn the_half_step_proof_never_hides_a_lower_point() {
        let mut x = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = move || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut passed, mut rescued, mut kept_with_dip) = (0, 0, 0);
        for k in 0..20_000 {
            let (a, b, c, d) = (
                next() - 0.5,
                2.0 * next() - 1.0,
                4.0 * next() - 2.0,
                2.0 * next() - 1.0,
            );
            let (w, p) = (3.0 * next(), 6.3 * next());
            let f = move |s: f64| match k % 5 {
                0 => a + b * s + c * s * s,
                1 => a + b * s + c * (w * s + p).sin(),
                2 => a + b * s + c * s * s + d * s * s * s,
                // A dip between the last two points of the closer proof (3/8 to 1/2 of the
                // step) on a rising line, as wide as the closer points resolve (0.3 to 1 of
                // their step h/4).
                3 => {
                    let width = 0.075 + 0.175 * next_unit(w);
                    let at = 0.375 + 0.125 * (p / 6.3);
                    a + b.abs() * s - 0.05 * c * c * (-((s - at) / width).powi(2)).exp()
                }
                // A dip within the first half step on a rising line, as wide as the closer
                // points resolve.
                _ => {
                    let width = 0.075 + 0.175 * next_unit(w);
                    a + b.abs() * s - 0.05 * c * c * (-((s - w / 6.0) / width).powi(2)).exp()
                }
            };
            let (e, fq, f0, f1) = (f(0.0), f(0.25), f(0.5), f(1.5));
            let z = [f(0.0625), f(0.125), f(0.375)];
            let low = (0..=5_000)
                .map(|i| f(0.5 * f64::from(i) / 5_000.0))
                .fold(f64::INFINITY, f64::min);
            if end_half_step_is_monotone(e, fq, f0, f1, z) {
                passed += 1;
                if !end_bracket_is_monotone(e, fq, f0, f1) {
                    rescued += 1;
                }
                assert!(
                    low >= e - 1e-12,
                    "case {k}: passed, but {low} < {e} (a {a} b {b} c {c} d {d} w {w} p {p})"
                );
            } else if low < e - 1e-9 {
                kept_with_dip += 1;
            }
        }
        assert!(passed > 800, "{passed} {rescued} {kept_with_dip}");
        assert!(rescued > 300, "{rescued}");
        assert!(kept_with_dip > 5_000, "{kept_with_dip}");
    }

    /// w in [0, 3) to [0, 1).
    fn next_unit(w: f64) -> f64 {
        w / 3.0
    }

    #[test]
    fn looser_tolerance_needs_fewer_evaluations() {
        let f = |x: f64| (3.0 * (x - 0.3137)).cos() + x * x;
        let tight = brent_max(f, 0.0, 0.6, None, TIGHT);
        let loose = brent_max(
            f,
            0.0,
            0.6,
            None,
            Tolerance {
                rel: 1e-4,
                abs: 1e-6,
            },
        );
        assert!(loose.evaluations < tight.evaluations, "{loose:?} {tight:?}");
        // Brent's bound on the work: at most a golden-section search's evaluations plus a
        // few (here the bracket 0.6 to 4e-4 takes 16 golden steps).
        assert!(loose.evaluations <= 20, "{loose:?}");
        assert!((loose.f - tight.f).abs() <= 1e-6, "{loose:?} {tight:?}");
    }

    #[test]
    fn kinks_ends_and_undefined_parts() {
        // A tent: no parabola helps; golden-section steps still converge.
        let tent = |s: f64| (s - 0.61).abs();
        let m = brent_min(tent, 0.5, 0.7, Some((0.55, tent(0.55))), TIGHT);
        assert!((m.x - 0.61).abs() < 1e-8 && m.f < 1e-8, "{m:?}");
        // The minimum at the bracket's end: approached, never evaluated there.
        let mut seen_end = false;
        let m = brent_min(
            |x| {
                seen_end |= x <= 0.0 || x >= 1.0;
                x
            },
            0.0,
            1.0,
            None,
            TIGHT,
        );
        assert!(!seen_end && m.x > 0.0 && m.x < 1e-9, "{m:?}");
        // Undefined (NaN) and unbounded (inf) on part of the bracket.
        let part = |s: f64| {
            if s < 0.45 {
                f64::NAN
            } else if s > 0.58 {
                f64::INFINITY
            } else {
                (s - 0.5).powi(2)
            }
        };
        let m = brent_min(part, 0.4, 0.6, Some((0.55, part(0.55))), TIGHT);
        assert!((m.x - 0.5).abs() < 1e-8 && m.f < 1e-15, "{m:?}");
        // Never worse than the start.
        let m = brent_min(|x| x * x, -1.0, 1.0, Some((0.0, 0.0)), TIGHT);
        assert_eq!(m.f, 0.0);
    }
}

#[cfg(test)]
mod end_bracket_tests {
    use super::end_bracket_is_monotone;

    use crate::math::lcg::Lcg;

    /// The least of `f` over the bracket [0, 1.5] (grid step 1), by a dense scan.
    fn dense_min(f: impl Fn(f64) -> f64) -> f64 {
        (0..=3_000)
            .map(|i| f(1.5 * f64::from(i) / 3_000.0))
            .fold(f64::INFINITY, f64::min)
    }

    /// Over random quadratics and sinusoids (whose curvature varies little over the bracket)
    /// and functions with a dip near the mode's end as wide as the grid can resolve: whenever the rule skips a bracket, a
    /// dense scan finds nothing below the end's value.
    #[test]
    fn an_end_bracket_is_skipped_only_when_nothing_in_it_is_lower() {
        let mut rng = Lcg(20261216);
        let (mut skipped, mut kept_with_dip) = (0, 0);
        for k in 0..6_000 {
            let (a, b, c) = (
                rng.next() - 0.5,
                2.0 * rng.next() - 1.0,
                2.0 * rng.next() - 1.0,
            );
            let (w, p) = (0.6 * rng.next(), 6.3 * rng.next());
            let f = move |s: f64| match k % 3 {
                0 => a + b * s + c * s * s,
                1 => a + b * s + c * (w * s + p).sin(),
                // A dip of depth c^2 / 10 at s = w / 2, as wide as the grid resolves (a
                // width of 0.3 to 1 grid step), on a rising line.
                _ => {
                    let width = 0.3 + 1.1 * w;
                    a + b.abs() * s - 0.1 * c * c * (-((s - 0.5 * w) / width).powi(2)).exp()
                }
            };
            let (e, fq, f0, f1) = (f(0.0), f(0.25), f(0.5), f(1.5));
            let low = dense_min(f);
            if end_bracket_is_monotone(e, fq, f0, f1) {
                skipped += 1;
                assert!(
                    low >= e - 1e-12,
                    "case {k}: skipped, but {low} < {e} (a {a} b {b} c {c} w {w} p {p}; f0 {f0} f1 {f1})"
                );
            } else if low < e - 1e-9 {
                kept_with_dip += 1;
            }
        }
        // Both branches are exercised.
        assert!(skipped > 500, "{skipped}");
        assert!(kept_with_dip > 500, "{kept_with_dip}");
    }

    #[test]
    fn a_rising_line_is_skipped_and_a_missing_end_value_is_not() {
        assert!(end_bracket_is_monotone(0.0, 0.25, 0.5, 1.5));
        assert!(!end_bracket_is_monotone(f64::NAN, 0.25, 0.5, 1.5));
        // Falling toward the check points: the minimum may be inside.
        assert!(!end_bracket_is_monotone(0.5, 0.2, 0.0, 1.0));
        // Rising, but curved enough to hide a dip: searched.
        assert!(!end_bracket_is_monotone(0.0, 1e-4, 1e-3, 1.0));
    }
}
