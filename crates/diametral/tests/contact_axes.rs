//! The contact legs' axes of the inverse dynamics, taken from the levers (the contact point
//! minus the centre over its length; `ContactPoint::leg_axis`), against the trigonometric
//! axes of the pose (u_k = (cos, sin)(psi + k phi), phi = 180/N): an independent
//! computation, over random robots (2 to 12 legs), gaits and instants of both modes, to a
//! few ulps of the trigonometric argument (about 1e-15).

use diametral::forces::{Kinematics, kinematics_at};
use diametral::simulation::{Mode, solve};
use diametral::*;

mod common;
use common::Lcg;

#[test]
fn contact_axes_from_the_levers_equal_the_trigonometric_axes() {
    let mut rng = Lcg(0xa4e5_1e7e);
    let (mut cases, mut instants, mut worst) = (0, 0, 0.0f64);
    let mut attempts = 0;
    while cases < 40 && attempts < 400 {
        attempts += 1;
        let legs = 2 + (rng.next() * 11.0) as u32;
        let (lo, hi) = theta0_range_deg(legs);
        let robot = Robot {
            legs,
            leg_length_m: rng.range(0.9, 1.4),
            ..Robot::default()
        };
        let gait = Gait {
            theta0_deg: rng.range(lo + 0.1 * (hi - lo), hi - 0.1 * (hi - lo)),
            profile: Profile::ConstantRate {
                rate_mps: rng.range(0.15, 0.7),
            },
            ..Gait::default()
        };
        let Ok(model) = Model::new(&robot, &gait) else {
            continue;
        };
        let params = SimulationParams {
            cycles: 2 + (rng.next() * 6.0) as u32,
            sample_rate_hz: 0.0,
            ..SimulationParams::default()
        };
        let m = solve(&model, &params);
        if m.spans.is_empty() {
            continue;
        }
        cases += 1;
        let phi = std::f64::consts::PI / f64::from(legs);
        let mut kin = Kinematics::new(legs as usize);
        for _ in 0..50 {
            let c = (rng.next() * m.spans.len() as f64) as u32;
            let span = &m.spans[c as usize];
            let (mode, len) = if rng.next() < 0.5 {
                (Mode::PhaseOne, span.t1e - span.t1s)
            } else {
                (Mode::PhaseTwo, span.t2e - span.t1e)
            };
            if len <= 0.0 {
                continue;
            }
            kinematics_at(&m, mode, c, rng.next() * len, &mut kin);
            for ct in kin.contacts.iter().flatten() {
                let a = kin.angle_rad + ct.leg as f64 * phi;
                let (s, co) = a.sin_cos();
                let u = ct.leg_axis();
                let e = (u.z - co).abs().max((u.y - s).abs());
                // The trigonometric axis carries the rounding of its argument (psi is
                // pi + theta - c phi, then + k phi: three roundings of up to eps/2 |a|),
                // the lever axis a few eps (its components, one square root, one division).
                let tol = 2.0 * f64::EPSILON * (2.0 + a.abs());
                worst = worst.max(e / (f64::EPSILON * (2.0 + a.abs())));
                assert!(
                    e <= tol,
                    "N {legs}, cycle {c}, {mode:?}, leg {}: lever axis ({}, {}) vs trigonometric ({co}, {s}): {e:e}",
                    ct.leg,
                    u.z,
                    u.y
                );
                instants += 1;
            }
        }
    }
    assert!(
        cases >= 30 && instants >= 2000,
        "{cases} cases, {instants} contact instants"
    );
    eprintln!("{cases} cases, {instants} contact instants, worst {worst:.3} eps (2 + |a|)");
}
