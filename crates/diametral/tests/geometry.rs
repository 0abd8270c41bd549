//! Closed-form geometry against constructions from coordinates and the paper's numbers.
mod common;

use approx::assert_relative_eq;
use common::*;
use diametral::design::{departures, scheme1, scheme2};
use diametral::*;
use proptest::prelude::*;

#[test]
fn paper_sim1_golden_values() {
    let m = Model::new(&paper_robot(), &gait(70.0, 0.25)).unwrap();
    let g = m.geometry;
    // The paper: beta0 = 50 deg and h = 0.282 m (Simulation 1).
    assert_relative_eq!(g.beta0_deg(), 50.0, epsilon = 1e-12);
    assert!((g.transition_height_m - 0.282).abs() < 5e-4);
    // Eq. (2) for N = 3: a = sqrt(3) R.
    assert_relative_eq!(
        g.step_length_m,
        3f64.sqrt() * g.circle_radius_m,
        max_relative = 1e-14
    );
    // Phase rotations quoted in the text: 20 deg (Phase I) and 40 deg (Phase II) at 70 deg,
    // and 40 / 20 deg at 80 deg.
    assert_relative_eq!(g.phase1_rotation_rad.to_degrees(), 20.0, epsilon = 1e-12);
    assert_relative_eq!(g.phase2_rotation_rad.to_degrees(), 40.0, epsilon = 1e-12);
    let g2 = Model::new(&paper_robot(), &gait(80.0, 0.25))
        .unwrap()
        .geometry;
    assert_relative_eq!(g2.phase1_rotation_rad.to_degrees(), 40.0, epsilon = 1e-12);
    assert_relative_eq!(g2.phase2_rotation_rad.to_degrees(), 20.0, epsilon = 1e-12);
    // Eq. (4) factor for N = 3 is cos(theta0 - 30).
    assert_relative_eq!(
        g.velocity_factor,
        40f64.to_radians().cos(),
        max_relative = 1e-14
    );
}

#[test]
fn schemes_golden_values_n3() {
    let s1 = scheme1(3).unwrap();
    let s2 = scheme2(3).unwrap();
    assert!((s1.theta0_deg - 71.41).abs() < 0.005, "{}", s1.theta0_deg);
    assert!((s2.theta0_deg - 68.08).abs() < 0.005, "{}", s2.theta0_deg);
    assert_relative_eq!(s1.q_max1_m_per_m, s1.q_max2_m_per_m, max_relative = 1e-12);
}

#[test]
fn schemes_match_brute_force_for_many_n() {
    for legs in 2..=12 {
        let (lo, hi) = theta0_range_deg(legs);
        let n = 200_000;
        let (mut best1, mut arg1) = (f64::INFINITY, 0.0);
        let (mut best2, mut arg2) = (f64::INFINITY, 0.0);
        for i in 1..=n {
            let t = lo + (hi - lo) * i as f64 / n as f64;
            let (q1, q2) = departures(legs, t.to_radians());
            if q1.max(q2) < best1 {
                best1 = q1.max(q2);
                arg1 = t;
            }
            if q1 + q2 < best2 {
                best2 = q1 + q2;
                arg2 = t;
            }
        }
        let step = (hi - lo) / n as f64;
        let s1 = scheme1(legs).unwrap();
        let s2 = scheme2(legs).unwrap();
        assert!(
            (s1.theta0_deg - arg1).abs() <= 2.0 * step,
            "N={legs}: {} vs {arg1}",
            s1.theta0_deg
        );
        assert!(
            (s2.theta0_deg - arg2).abs() <= 2.0 * step + 1e-6,
            "N={legs}: {} vs {arg2}",
            s2.theta0_deg
        );
        assert!(s1.q_max1_m_per_m.max(s1.q_max2_m_per_m) <= best1 + 1e-12);
        assert!(s2.q_max1_m_per_m + s2.q_max2_m_per_m <= best2 + 1e-12);
    }
}

fn arb_design() -> impl Strategy<Value = (u32, f64, f64, f64)> {
    (2u32..=9, 0.01f64..1.0, 0.05f64..0.5, 0.0f64..1.0).prop_map(|(n, frac, r, r10f)| {
        let (lo, hi) = theta0_range_deg(n);
        (n, lo + (hi - lo) * frac, r, r * r10f)
    })
}

proptest! {
    /// The closed forms against a construction from coordinates: put P and Q on the ground
    /// a apart, place C from P with |CP| = r + r10 at angle theta0, and measure.
    #[test]
    fn geometry_from_coordinates((n, theta0, r, r10) in arb_design()) {
        let g = Geometry::from_parts(n, r, theta0.to_radians(), r10);
        let p = Vec2::new(0.0, 0.0);
        let q = Vec2::new(g.step_length_m, 0.0);
        let c = Vec2::polar(theta0.to_radians()) * (r + r10);
        let phi = std::f64::consts::PI / f64::from(n);
        // angle PCQ is the end spacing; the angle at Q is beta0
        prop_assert!((angle_at(p, c, q) - phi).abs() < 1e-9);
        prop_assert!((angle_at(p, q, c) - g.beta0_rad).abs() < 1e-9);
        // h, and |CQ| = the largest extension + r
        prop_assert!((c.y - g.transition_height_m).abs() < 1e-12);
        prop_assert!(((c - q).norm() - (g.max_extension_m + r)).abs() < 1e-12);
        // circumradius of PCQ (abc / 4 area)
        let (ab, bc, ca) = ((c - p).norm(), (q - c).norm(), (p - q).norm());
        let area = 0.5 * (c - p).cross(q - p).abs();
        prop_assert!((ab * bc * ca / (4.0 * area) - g.circle_radius_m).abs() < 1e-9 * g.circle_radius_m);
        // top of the Phase I circle: centre height R cos(phi) (inscribed angle < 90) plus R
        prop_assert!((g.phase1_apex_height_m - g.circle_radius_m * (1.0 + phi.cos())).abs() < 1e-12);
        // feasible range: Phase I shrinks the angle theta from theta0 to beta0 <= theta0,
        // Phase II rotates by 180 - 2 theta0 >= 0
        prop_assert!(g.phase1_rotation_rad > 0.0 && g.phase2_rotation_rad >= -1e-15);
    }

    /// The Eq. (4) factor is the cosine of the angle between the Phase I tangent and the
    /// Phase II direction, both constructed independently from coordinates.
    #[test]
    fn velocity_factor_is_the_angle_between_paths((n, theta0, r, r10) in arb_design()) {
        let robot = Robot { legs: n, core_radius_m: r, leg_length_m: 10.0, ..Robot::default() };
        let gait = Gait { theta0_deg: theta0, r10_m: r10, ..Gait::default() };
        let m = Model::new(&robot, &gait).unwrap();
        let g = m.geometry;
        // Phase I end: C from P at angle beta0 with |CP| = 2R sin(theta0); tangent by finite
        // difference of the circle through P, Q, C.
        let big_r = g.circle_radius_m;
        let o = Vec2::new(0.5 * g.step_length_m, big_r * (std::f64::consts::PI / f64::from(n)).cos());
        let c_end = Vec2::polar(g.beta0_rad) * (2.0 * big_r * g.theta0_rad.sin());
        prop_assert!(((c_end - o).norm() - big_r).abs() < 1e-9);
        let tangent = (c_end - o).perp();
        let q = Vec2::new(g.step_length_m, 0.0);
        let phase2_dir = (c_end - q).perp();
        let cos = (tangent.dot(phase2_dir) / (tangent.norm() * phase2_dir.norm())).abs();
        prop_assert!((cos - g.velocity_factor).abs() < 1e-9);
    }
}
