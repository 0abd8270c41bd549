//! The `spline` Phase I profile: equal knots are exactly `constant_rate`, r1 reaches its end
//! value at the closed-form duration, and r1, r1-dot, r1-ddot are continuous and mutually
//! consistent (finite differences of the closed form).

mod common;

use diametral::forces::{ForceConfig, simulate_with_forces};
use diametral::model::spline::MAX_KNOTS;
use diametral::*;

fn spline_gait(theta0: f64, rates: &[f64]) -> Gait {
    Gait {
        profile: Profile::Spline {
            rates_mps: rates.to_vec(),
        },
        ..common::gait(theta0, 0.0)
    }
}

#[test]
fn equal_knots_are_exactly_constant_rate() {
    let robot = common::paper_robot();
    for k in 1..=MAX_KNOTS {
        for rate in [0.08, 0.25, 0.2508, 1.7] {
            let constant = Model::new(&robot, &common::gait(72.0, rate)).unwrap();
            let spline = Model::new(&robot, &spline_gait(72.0, &vec![rate; k])).unwrap();
            let (a, b) = (constant.phase_one.profile, spline.phase_one.profile);
            // Closed form of constant_rate: T = travel / v, r1 = r10 + v t.
            let travel = constant.geometry.max_extension_m - 0.15;
            assert_eq!(b.duration_s, travel / rate);
            assert_eq!(a.duration_s, b.duration_s);
            for i in 0..=64 {
                let t = b.duration_s * i as f64 / 64.0;
                let e = b.at(t);
                assert_eq!(e, a.at(t), "k = {k}, rate {rate}, t = {t}");
                assert_eq!((e.r, e.rate, e.accel), (0.15 + rate * t, rate, 0.0));
            }
            // The whole verdict and every number of the run agree.
            let params = SimulationParams {
                cycles: 2,
                sample_rate_hz: 200.0,
                ..SimulationParams::default()
            };
            let forces = ForceConfig::default();
            let (sa, fa) = simulate_with_forces(&constant, &params, &forces).unwrap();
            let (sb, fb) = simulate_with_forces(&spline, &params, &forces).unwrap();
            assert_eq!(sa.checks, sb.checks);
            assert_eq!(sa.samples.len(), sb.samples.len());
            for (x, y) in sa.samples.iter().zip(&sb.samples) {
                assert_eq!(format!("{x:?}"), format!("{y:?}"));
            }
            assert_eq!(
                fa.map(|f| f.energy.cost_of_transport),
                fb.map(|f| f.energy.cost_of_transport)
            );
        }
    }
}

#[test]
fn phase_one_ends_at_the_closed_form_duration_with_continuous_derivatives() {
    let robot = common::paper_robot();
    let cases: [&[f64]; 4] = [
        &[0.1, 0.4],
        &[0.3, 0.2, 0.45],
        &[0.25, 0.1, 0.1, 0.5, 0.3, 0.2],
        &[
            0.2, 0.6, 0.15, 0.6, 0.15, 0.6, 0.15, 0.6, 0.15, 0.6, 0.15, 0.6,
        ],
    ];
    for rates in cases {
        let model = Model::new(&robot, &spline_gait(75.0, rates)).unwrap();
        let p = model.phase_one.profile;
        let end = p.at(p.duration_s);
        let r_end = model.geometry.max_extension_m;
        assert!(
            (end.r - r_end).abs() < 1e-14,
            "{rates:?}: {} vs {r_end}",
            end.r
        );
        let k = rates.len();
        // Through the knots, at t_i = i T / (K - 1).
        for (i, &v) in rates.iter().enumerate() {
            let t = p.duration_s * i as f64 / (k - 1) as f64;
            assert!((p.at(t).rate - v).abs() < 1e-14);
        }
        // r1-dot = d r1/dt, r1-ddot = d r1-dot/dt (central differences), and continuity
        // across every knot (values just left and right of it agree).
        let h = 1e-6 * p.duration_s;
        for j in 1..400 {
            let t = p.duration_s * j as f64 / 400.0;
            let e = p.at(t);
            let (lo, hi) = (p.at(t - h), p.at(t + h));
            assert!(
                ((hi.r - lo.r) / (2.0 * h) - e.rate).abs() < 1e-7,
                "{rates:?} t {t}"
            );
            let scale = 1.0 + e.accel.abs();
            let fd = (hi.rate - lo.rate) / (2.0 * h);
            assert!(
                (fd - e.accel).abs() < 1e-4 * scale,
                "{rates:?} j {j}: {fd} vs {}",
                e.accel
            );
        }
        for i in 1..k - 1 {
            let t = p.duration_s * i as f64 / (k - 1) as f64;
            let (l, r) = (p.at(t * (1.0 - 1e-12)), p.at(t * (1.0 + 1e-12)));
            assert!((l.rate - r.rate).abs() < 1e-9);
            assert!((l.accel - r.accel).abs() < 1e-6 * (1.0 + l.accel.abs()));
        }
        // The rate stays within the knots' range (positive).
        let lo = rates.iter().copied().fold(f64::INFINITY, f64::min);
        for j in 0..=1000 {
            assert!(p.at(p.duration_s * j as f64 / 1000.0).rate >= lo - 1e-15);
        }
    }
}

#[test]
fn bad_knots_name_the_field() {
    let robot = common::paper_robot();
    let err = Model::new(&robot, &spline_gait(72.0, &[])).unwrap_err();
    assert_eq!(err.field, "gait.profile.rates_mps");
    let err = Model::new(&robot, &spline_gait(72.0, &[0.2; MAX_KNOTS + 1])).unwrap_err();
    assert_eq!(err.field, "gait.profile.rates_mps");
    let err = Model::new(&robot, &spline_gait(72.0, &[0.2, 0.0, 0.3])).unwrap_err();
    assert_eq!(err.field, "gait.profile.rates_mps[1]");
    let err = Model::new(&robot, &spline_gait(72.0, &[0.2, f64::NAN])).unwrap_err();
    assert_eq!(err.field, "gait.profile.rates_mps[1]");
}
