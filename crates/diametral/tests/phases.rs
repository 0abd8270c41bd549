//! Phase I and Phase II against independent computations: coordinates, finite differences
//! of the trajectory, and an adaptive Dormand-Prince 8(5,3) integration of Eq. (19).
mod common;

use common::*;
use diametral::*;
use ode_solvers::{Dop853, OutputType, System, Vector2 as V2};
use proptest::prelude::*;

/// 4th-order central difference of `f` at `t` with step `h`.
fn d1(f: &impl Fn(f64) -> f64, t: f64, h: f64) -> f64 {
    (-f(t + 2.0 * h) + 8.0 * f(t + h) - 8.0 * f(t - h) + f(t - 2.0 * h)) / (12.0 * h)
}

fn arb_model() -> impl Strategy<Value = Model> {
    (
        2u32..=8,
        0.02f64..0.98,
        0.05f64..0.4,
        0.0f64..1.0,
        0.05f64..2.0,
        0usize..3,
        0.0f64..1.0,
    )
        .prop_map(|(n, frac, r, r10f, rate, kind, x)| {
            let (lo, hi) = theta0_range_deg(n);
            let profile = match kind {
                0 => Profile::ConstantRate { rate_mps: rate },
                1 => Profile::ConstantAcceleration {
                    start_rate_mps: rate,
                    acceleration_mps2: 4.0 * x,
                },
                _ => Profile::Smooth {
                    start_rate_mps: rate,
                    end_rate_mps: rate * (0.2 + 2.0 * x),
                    duration_s: None,
                },
            };
            let robot = Robot {
                legs: n,
                core_radius_m: r,
                leg_length_m: 20.0,
                ..Robot::default()
            };
            let gait = Gait {
                theta0_deg: lo + (hi - lo) * frac,
                r10_m: r * r10f,
                profile,
                impact_model: ImpactModel::Paper,
            };
            Model::new(&robot, &gait).unwrap()
        })
}

proptest! {
    /// Eq. (1) holds along Phase I: both contact ends stay on P and Q, the angle PCQ stays
    /// phi, and the rear protrusion follows the prescribed profile.
    #[test]
    fn eq1_holds_along_phase_one(m in arb_model(), f in 0.0f64..=1.0) {
        let p1 = &m.phase_one;
        let g = m.geometry;
        let t = f * p1.duration_s();
        let s = p1.state(t);
        let r = m.robot.core_radius_m;
        let p = Vec2::new(0.0, 0.0);
        let q = Vec2::new(g.step_length_m, 0.0);
        prop_assert!(((s.center - p).norm() - (r + s.r1)).abs() < 1e-12);
        prop_assert!(((s.center - q).norm() - (r + s.r2)).abs() < 1e-12);
        prop_assert!((angle_at(p, s.center, q) - g.phi_rad).abs() < 1e-9);
        // the rear leg's direction from C points at P: theta is the angle of PC
        prop_assert!((s.center.y.atan2(s.center.z) - s.theta).abs() < 1e-12);
        prop_assert!(s.theta <= g.theta0_rad + 1e-12 && s.theta >= g.beta0_rad - 1e-12);
    }

    /// Velocities and accelerations of Phase I equal finite differences of the positions.
    #[test]
    fn phase_one_derivatives_match_finite_differences(m in arb_model(), f in 0.1f64..0.9) {
        let p1 = &m.phase_one;
        let t = f * p1.duration_s();
        let h = 1e-4 * p1.duration_s();
        let s = p1.state(t);
        let scale = s.velocity.norm().max(1e-3);
        let vz = d1(&|t| p1.state(t).center.z, t, h);
        let vy = d1(&|t| p1.state(t).center.y, t, h);
        prop_assert!((vz - s.velocity.z).abs() < 1e-7 * scale.max(1.0));
        prop_assert!((vy - s.velocity.y).abs() < 1e-7 * scale.max(1.0));
        let az = d1(&|t| p1.state(t).velocity.z, t, h);
        let ay = d1(&|t| p1.state(t).velocity.y, t, h);
        let ascale = s.acceleration.norm().max(1.0);
        prop_assert!((az - s.acceleration.z).abs() < 1e-6 * ascale, "{az} {}", s.acceleration.z);
        prop_assert!((ay - s.acceleration.y).abs() < 1e-6 * ascale);
        let th = d1(&|t| p1.state(t).theta, t, h);
        prop_assert!((th - s.theta_rate).abs() < 1e-7 * s.theta_rate.abs().max(1.0));
        let thd = d1(&|t| p1.state(t).theta_rate, t, h);
        prop_assert!((thd - s.theta_accel).abs() < 1e-6 * s.theta_accel.abs().max(1.0));
        let r2 = d1(&|t| p1.state(t).r2, t, h);
        prop_assert!((r2 - s.r2_rate).abs() < 1e-7 * s.r2_rate.abs().max(1.0));
    }

    /// Phase II conserves energy along the closed-form motion, for random robots and start
    /// rates (completing or stalling): beta-dot from finite differences of beta(t), not the
    /// energy integral.
    #[test]
    fn phase_two_energy_is_conserved(m in arb_model(), w_scale in 0.3f64..3.0, f in 0.05f64..0.95) {
        let p2 = m.phase_two(w_scale * m.required_beta_rate());
        let t_end = p2.end_time_s();
        prop_assume!(t_end.is_finite() && t_end > 1e-3);
        let t = f * t_end;
        let h = 1e-4 * t_end;
        let rate = d1(&|t| p2.state(t).beta, t, h);
        let beta = p2.state(t).beta;
        let e = |b: f64, w: f64| 0.5 * w * w + p2.k * b.sin();
        let e0 = e(p2.beta_start, p2.beta_rate_start);
        prop_assert!(((e(beta, rate) - e0) / e0).abs() < 1e-9, "drift {}", (e(beta, rate) - e0) / e0);
    }

    /// Phase I ends exactly where r1 reaches the largest extension, i.e. theta = beta0.
    #[test]
    fn phase_one_ends_at_beta0(m in arb_model()) {
        let p1 = &m.phase_one;
        let s = p1.state(p1.duration_s());
        prop_assert!((s.r1 - m.geometry.max_extension_m).abs() < 1e-12);
        prop_assert!((s.theta - m.geometry.beta0_rad).abs() < 1e-6);
        prop_assert!((s.r2 - m.gait.r10_m).abs() < 1e-11);
    }
}

/// Eq. (19) as a first-order system for the independent integrator.
struct Pendulum {
    k: f64,
}
impl System<f64, V2<f64>> for Pendulum {
    fn system(&self, _t: f64, y: &V2<f64>, dy: &mut V2<f64>) {
        dy[0] = y[1];
        dy[1] = -self.k * y[0].cos();
    }
}

fn integrate(k: f64, beta0: f64, rate0: f64, t_end: f64) -> (f64, f64) {
    // Sparse output: the accepted steps themselves, the last one landing on t_end.
    let mut solver = Dop853::from_param(
        Pendulum { k },
        0.0,
        t_end,
        t_end,
        V2::new(beta0, rate0),
        1e-13,
        1e-13,
        0.9,
        0.0,
        0.333,
        6.0,
        t_end,
        0.0,
        1_000_000,
        1000,
        OutputType::Sparse,
    );
    solver.integrate().unwrap();
    let x = *solver.x_out().last().unwrap();
    let y = *solver.y_out().last().unwrap();
    assert!(
        (x - t_end).abs() <= 1e-12 * t_end.max(1.0),
        "integrator stopped at {x}, not {t_end}"
    );
    (y[0], y[1])
}

#[test]
fn phase_two_matches_independent_integration_and_conserves_energy() {
    let m = Model::new(&paper_robot(), &gait(70.0, 0.3)).unwrap();
    let p2 = m.phase_two(2.3);
    let PhaseTwoEnd::Touchdown {
        duration_s,
        beta_rate,
    } = p2.end
    else {
        panic!("expected touchdown")
    };
    // Event time: integrate to the closed-form touchdown time; beta must be 180 - theta0
    // there to within (1e-9 s) * beta-dot.
    let (beta_end, rate_end) = integrate(p2.k, p2.beta_start, p2.beta_rate_start, duration_s);
    let time_error = (beta_end - p2.beta_end).abs() / rate_end;
    assert!(time_error < 1e-9, "touchdown time off by {time_error} s");
    assert!((rate_end - beta_rate).abs() < 1e-9);
    // Trajectory and energy: beta(t) against the integrator, beta-dot by finite differences
    // of the closed-form beta(t) (not the energy integral it was built from).
    let e0 = 0.5 * p2.beta_rate_start.powi(2) - p2.k * (1.0 - p2.beta_start.sin());
    let h = 1e-4;
    for i in 1..200 {
        let t = duration_s * f64::from(i) / 200.0;
        let (b_ode, _) = integrate(p2.k, p2.beta_start, p2.beta_rate_start, t);
        let s = p2.state(t);
        assert!(
            (s.beta - b_ode).abs() < 1e-10,
            "t={t}: {} vs {b_ode}",
            s.beta
        );
        let rate = d1(&|t| p2.state(t).beta, t, h);
        let e = 0.5 * rate * rate - p2.k * (1.0 - s.beta.sin());
        assert!(
            ((e - e0) / e0).abs() < 1e-9,
            "energy drift {} at t={t}",
            (e - e0) / e0
        );
    }
}

#[test]
fn phase_two_stall_apex_and_fall_back() {
    let m = Model::new(&paper_robot(), &gait(70.0, 0.25)).unwrap();
    let need = m.required_beta_rate();
    let p2 = m.phase_two(0.9 * need);
    let PhaseTwoEnd::Stall {
        apex_beta,
        apex_time_s,
    } = p2.end
    else {
        panic!("expected stall")
    };
    // Apex from energy alone: 1/2 w0^2 = k (sin apex - sin theta0).
    let expected = (p2.beta_start.sin() + 0.5 * p2.beta_rate_start.powi(2) / p2.k).asin();
    assert!((apex_beta - expected).abs() < 1e-13);
    // The integrator reaches beta-dot = 0 at the apex time: beta-dot there is ~0 and the
    // angle is the apex; a small time error dt gives |beta-dot| = k cos(apex) dt.
    let (b, w) = integrate(p2.k, p2.beta_start, p2.beta_rate_start, apex_time_s);
    let dt = w.abs() / (p2.k * apex_beta.cos());
    assert!(dt < 1e-9, "apex time off by {dt} s");
    assert!((b - apex_beta).abs() < 1e-9);
    // Falls back to theta0 at twice the apex time, with the opposite rate.
    let (b2, w2) = integrate(p2.k, p2.beta_start, p2.beta_rate_start, 2.0 * apex_time_s);
    assert!((b2 - p2.beta_start).abs() < 1e-9);
    assert!((w2 + p2.beta_rate_start).abs() < 1e-8);
    let s = p2.state(2.0 * apex_time_s);
    assert!((s.beta - b2).abs() < 1e-9 && s.beta_rate < 0.0);
    // before the apex the state agrees with the integrator too
    for f in [0.1, 0.5, 0.9, 1.3, 1.7] {
        let (bi, wi) = integrate(p2.k, p2.beta_start, p2.beta_rate_start, f * apex_time_s);
        let s = p2.state(f * apex_time_s);
        assert!((s.beta - bi).abs() < 1e-9, "f={f}");
        assert!(
            (s.beta_rate - wi).abs() < 1e-7,
            "f={f}: {} vs {wi}",
            s.beta_rate
        );
    }
}

#[test]
fn required_rate_is_the_stall_boundary() {
    // Just above the corrected Eq. (5) bound Phase II completes, just below it stalls.
    let m = Model::new(&paper_robot(), &gait(70.0, 0.25)).unwrap();
    let need = m.required_beta_rate();
    assert!(m.phase_two(need * (1.0 + 1e-9)).completes());
    assert!(!m.phase_two(need * (1.0 - 1e-9)).completes());
}

#[test]
fn state_at_beta_inverts_state_at_time() {
    let m = Model::new(&paper_robot(), &gait(70.0, 0.25)).unwrap();
    let need = m.required_beta_rate();
    for (w, falling) in [(1.3 * need, false), (0.8 * need, false), (0.8 * need, true)] {
        let p2 = m.phase_two(w);
        let top = match p2.end {
            PhaseTwoEnd::Touchdown { .. } => p2.beta_end,
            PhaseTwoEnd::Stall { apex_beta, .. } => apex_beta,
        };
        for i in 1..50 {
            let beta = p2.beta_start + (top - p2.beta_start) * f64::from(i) / 50.0;
            let (t, s) = p2.state_at_beta(beta, falling);
            let back = p2.state(t);
            assert!(
                (back.beta - beta).abs() < 1e-10,
                "beta {beta}: {}",
                back.beta
            );
            assert!((back.beta_rate - s.beta_rate).abs() < 1e-8);
        }
    }
}

#[test]
fn time_at_beta_matches_independent_integration() {
    // The closed-form time of an angle (over the top, and the rise and fall of a stall):
    // an independent integration of Eq. (19) for that long must arrive at the angle, to
    // within (1e-9 s) * beta-dot.
    let m = Model::new(&paper_robot(), &gait(70.0, 0.25)).unwrap();
    let need = m.required_beta_rate();
    for (w, falling) in [(1.3 * need, false), (0.8 * need, false), (0.8 * need, true)] {
        let p2 = m.phase_two(w);
        let top = match p2.end {
            PhaseTwoEnd::Touchdown { .. } => p2.beta_end,
            PhaseTwoEnd::Stall { apex_beta, .. } => apex_beta,
        };
        for i in 1..10 {
            let beta = p2.beta_start + (top - p2.beta_start) * f64::from(i) / 10.0;
            let t = p2.time_at_beta(beta, falling);
            let (b, rate) = integrate(p2.k, p2.beta_start, p2.beta_rate_start, t);
            let time_error = (b - beta).abs() / rate.abs();
            assert!(
                time_error < 1e-9,
                "w {w}, falling {falling}, beta {beta}: time off by {time_error} s"
            );
        }
    }
}
