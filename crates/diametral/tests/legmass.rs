//! Phase II with leg mass against independent computations: the massless closed form
//! (Carlson R_F), the rigid pendulum with the total inertia about the pivot when the legs
//! are held, a Newton-Euler integration of every body (not the Lagrangian) when they move,
//! and the energy balance with the energy of `energy::mechanical_energy`.
#![allow(clippy::needless_range_loop)]
mod common;

use common::*;
use diametral::energy::mechanical_energy;
use diametral::forces::Kinematics;
use diametral::motion::phase_two_legs::{LegPhaseTwo, LegPhaseTwoSetup, LegSystem};
use diametral::schedule::Segment;
use diametral::*;

fn robot(leg_mass: f64) -> Robot {
    Robot {
        leg_mass_kg: leg_mass,
        ..paper_robot()
    }
}

/// Cycle 1's Phase II of a run of `model` (its schedule has every free leg moving),
/// started at the massless braking rate scaled by `rate_scale`.
fn cycle_one_setup(model: &Model, rate_scale: f64) -> LegPhaseTwoSetup {
    let params = SimulationParams {
        cycles: 3,
        sample_rate_hz: 0.0,
        ..SimulationParams::default()
    };
    let sim = simulate(model, &params).unwrap();
    assert_eq!(sim.spans.len(), 3, "{}", sim.outcome.reason);
    let span = &sim.spans[1];
    LegPhaseTwoSetup::for_cycle(
        model,
        &sim.schedule,
        1,
        span.t1e,
        span.phase_two.beta_rate_start * rate_scale,
    )
}

#[test]
fn massless_legs_equal_the_closed_form() {
    // Over the top (0.26 m/s) and a stall (paper-sim1, 0.25 m/s).
    for rate in [0.26, 0.25, 0.4] {
        let model = Model::new(&robot(0.0), &gait(70.0, rate)).unwrap();
        let setup = cycle_one_setup_or_first(&model);
        let closed = model.phase_two(setup.beta_rate_start);
        let ode = LegPhaseTwo::solve(setup);
        assert_eq!(ode.completes(), closed.completes(), "rate {rate}");
        match (ode.end, closed.end) {
            (
                PhaseTwoEnd::Touchdown {
                    duration_s: a,
                    beta_rate: wa,
                },
                PhaseTwoEnd::Touchdown {
                    duration_s: b,
                    beta_rate: wb,
                },
            ) => {
                assert!((a - b).abs() < 1e-10, "touchdown {a} vs {b}");
                assert!((wa - wb).abs() < 1e-10, "rate {wa} vs {wb}");
            }
            (
                PhaseTwoEnd::Stall {
                    apex_beta: a,
                    apex_time_s: ta,
                },
                PhaseTwoEnd::Stall {
                    apex_beta: b,
                    apex_time_s: tb,
                },
            ) => {
                assert!((ta - tb).abs() < 1e-10, "apex time {ta} vs {tb}");
                // The apex angle is flat in time: beta - beta_apex ~ t^2.
                assert!((a - b).abs() < 1e-10, "apex {a} vs {b}");
                assert!((ode.duration_s - closed.end_time_s()).abs() < 1e-10);
            }
            other => panic!("different ends: {other:?}"),
        }
        let t_end = ode.duration_s;
        for i in 0..=200 {
            let t = t_end * f64::from(i) / 200.0;
            let a = ode.state(t);
            let b = closed.state(t);
            assert!(
                (a.beta - b.beta).abs() < 1e-10,
                "beta at {t}: {} vs {}",
                a.beta,
                b.beta
            );
            assert!(
                (a.beta_rate - b.beta_rate).abs() < 1e-9,
                "beta-dot at {t}: {} vs {}",
                a.beta_rate,
                b.beta_rate
            );
        }
        assert_eq!(ode.work_j, 0.0);
    }
}

/// Cycle 1 when the run gets there, else cycle 0 (a stall ends the run in cycle 0).
fn cycle_one_setup_or_first(model: &Model) -> LegPhaseTwoSetup {
    let params = SimulationParams {
        cycles: 3,
        sample_rate_hz: 0.0,
        ..SimulationParams::default()
    };
    let sim = simulate(model, &params).unwrap();
    let c = (sim.spans.len() - 1).min(1);
    let span = &sim.spans[c];
    LegPhaseTwoSetup::for_cycle(
        model,
        &sim.schedule,
        c as u32,
        span.t1e,
        span.phase_two.beta_rate_start,
    )
}

/// Time of the pendulum J gamma-ddot + g |S| cos(gamma) = 0 from gamma0 to gamma1 over
/// the top (Carlson R_F), independent of the library's Phase II code.
fn pendulum_time(k: f64, g0: f64, w0: f64, g1: f64) -> f64 {
    let e = g0.sin() + w0 * w0 / (2.0 * k);
    let a = e - 1.0;
    assert!(a > 0.0);
    let big_g = |x: f64| {
        let (s, c) = x.sin_cos();
        s * carlson_rf(a * c * c, a + 2.0 * s * s, a)
    };
    let x = |g: f64| 0.5 * (g - std::f64::consts::FRAC_PI_2);
    (2.0 / k).sqrt() * (big_g(x(g1)) - big_g(x(g0)))
}

use diametral::elliptic::carlson_rf;

#[test]
fn held_legs_are_a_rigid_pendulum_about_the_pivot() {
    for (mr, n, prot) in [(1.0, 3, [0.05, 0.2, 0.11]), (2.0, 3, [0.15, 0.0, 0.3])] {
        let mut r = robot(mr);
        r.legs = n;
        let model = Model::new(&r, &gait(70.0, 0.3)).unwrap();
        let mut setup = cycle_one_setup(&Model::new(&robot(0.0), &gait(70.0, 0.3)).unwrap(), 1.0);
        setup.body = diametral::motion::phase_two_legs::LegBody::from_model(&model);
        let pivot_leg = setup.pivot_end % 3;
        let travel = r.leg_travel_m();
        let pivot_p = if setup.pivot_end < 3 {
            model.geometry.min_extension_m
        } else {
            travel - model.geometry.min_extension_m
        };
        for (k, plan) in setup.plans.iter_mut().enumerate() {
            let p = if k == pivot_leg { pivot_p } else { prot[k] };
            *plan = Segment::Hold {
                t0: 0.0,
                t1: 1e9,
                p,
            };
        }
        setup.beta_rate_start = 3.0;
        // Independent closed form: the first mass moment S and inertia J about Q from the
        // bodies' positions at beta = 0 (Q at the origin, C at (-rho, 0), pivot end +z).
        let rho = setup.pivot_radius_m;
        let phi = model.geometry.phi_rad;
        let md = r.core_mass_kg;
        let jr = mr * r.leg_length_m * r.leg_length_m / 12.0;
        let mut s = Vec2::new(-md * rho, 0.0);
        let mut j = r.core_inertia() + md * rho * rho;
        for k in 0..3 {
            let p = if k == pivot_leg { pivot_p } else { prot[k] };
            let d = p + r.core_radius_m - 0.5 * r.leg_length_m;
            let u = Vec2::polar((k as f64 - setup.pivot_end as f64) * phi);
            let x = Vec2::new(-rho, 0.0) + u * d;
            s = s + x * mr;
            j += jr + mr * x.norm2();
        }
        // Rotating by -beta, the mass centre's height times the mass is
        // -sin(beta) S_z + cos(beta) S_y = |S| sin(beta + delta), delta = atan2(S_y, -S_z):
        // a pendulum in gamma = beta + delta.
        let delta = s.y.atan2(-s.z);
        let k = r.gravity_mps2 * s.norm() / j;
        let g0 = setup.theta0_rad + delta;
        let g1 = std::f64::consts::PI - setup.theta0_rad + delta;
        let expect = pendulum_time(k, g0, setup.beta_rate_start, g1);
        let ode = LegPhaseTwo::solve(setup);
        let PhaseTwoEnd::Touchdown {
            duration_s,
            beta_rate,
        } = ode.end
        else {
            panic!("stalled: {:?}", ode.end)
        };
        assert!(
            (duration_s - expect).abs() < 1e-10,
            "touchdown {duration_s} vs closed form {expect}"
        );
        // Energy integral of the rigid pendulum.
        let w1 = (9.0 + 2.0 * k * (g0.sin() - g1.sin())).sqrt();
        assert!((beta_rate - w1).abs() < 1e-9, "{beta_rate} vs {w1}");
        assert!(ode.work_j.abs() < 1e-12);
    }
}

/// Newton-Euler equations of the core and every leg at one instant, solved for beta-ddot
/// together with every bearing force B_k, couple T_k and the ground force G at the pivot
/// (3N + 3 unknowns, 3N + 3 equations), by Gaussian elimination.
fn newton_euler_accel(sys: &LegSystem, model: &Model, tau: f64, beta: f64, rate: f64) -> f64 {
    let s = sys.setup();
    let n = s.body.legs;
    let r = &model.robot;
    let (md, ic, mr) = (r.core_mass_kg, r.core_inertia(), r.leg_mass_kg);
    let jr = mr * r.leg_length_m * r.leg_length_m / 12.0;
    let g = Vec2::new(0.0, -r.gravity_mps2);
    let rho = s.pivot_radius_m;
    let (sb, cb) = beta.sin_cos();
    let c = Vec2::new(-cb, sb) * rho; // Q at the origin
    let a_c = Vec2::new(sb, cb) * rho; // C-ddot per unit beta-ddot
    let b_c = Vec2::new(cb, -sb) * (rho * rate * rate);
    let psi = -beta - s.pivot_end as f64 * s.body.phi_rad;
    let m = 3 * n + 3;
    let mut a = vec![vec![0.0; m + 1]; m];
    let ib = |k: usize| 1 + 3 * k; // B_k z, y at ib, ib+1; T_k at ib+2
    let ig = 3 * n + 1;
    // Core: M_d C-ddot - sum B = M_d g; I_c psi-ddot - sum T = 0 (psi-ddot = -beta-ddot).
    for comp in 0..2 {
        let row = comp;
        a[row][0] = md * [a_c.z, a_c.y][comp];
        for k in 0..n {
            a[row][ib(k) + comp] = -1.0;
        }
        a[row][m] = md * ([g.z, g.y][comp] - [b_c.z, b_c.y][comp]);
    }
    a[2][0] = -ic;
    for k in 0..n {
        a[2][ib(k) + 2] = -1.0;
    }
    for k in 0..n {
        let lm = sys.leg_motion(k, tau);
        let d = lm.protrusion_m + r.core_radius_m - 0.5 * r.leg_length_m;
        let u = Vec2::polar(psi + k as f64 * s.body.phi_rad);
        let x = c + u * d;
        // x-ddot = C-ddot + (d-ddot - d psi-dot^2) u + (2 d-dot psi-dot + d psi-ddot) perp(u).
        let a_x = a_c - u.perp() * d;
        let b_x =
            b_c + u * (lm.accel_mps2 - d * rate * rate) - u.perp() * (2.0 * lm.rate_mps * rate);
        let pivot = k == s.pivot_end % n;
        for comp in 0..2 {
            let row = 3 + 3 * k + comp;
            a[row][0] = mr * [a_x.z, a_x.y][comp];
            a[row][ib(k) + comp] = 1.0;
            if pivot {
                a[row][ig + comp] = -1.0;
            }
            a[row][m] = mr * ([g.z, g.y][comp] - [b_x.z, b_x.y][comp]);
        }
        // J_r psi-ddot = (x - C) x B - T + (X - x) x G.
        let row = 3 + 3 * k + 2;
        let l = u * d;
        a[row][0] = -jr;
        a[row][ib(k)] = l.y; // -(l x B) = -(l_z B_y - l_y B_z)
        a[row][ib(k) + 1] = -l.z;
        a[row][ib(k) + 2] = 1.0;
        if pivot {
            let lx = -x; // X - x with X = Q = 0
            a[row][ig] = lx.y;
            a[row][ig + 1] = -lx.z;
        }
    }
    // Gaussian elimination with partial pivoting.
    for col in 0..m {
        let p = (col..m)
            .max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))
            .unwrap();
        a.swap(col, p);
        let piv = a[col][col];
        assert!(piv.abs() > 1e-14, "singular Newton-Euler system");
        for i in 0..m {
            if i != col {
                let f = a[i][col] / piv;
                if f != 0.0 {
                    for j in col..=m {
                        a[i][j] -= f * a[col][j];
                    }
                }
            }
        }
    }
    a[0][m] / a[0][0]
}

/// Classical Runge-Kutta 4 on the Newton-Euler beta-ddot with a fixed step `h` (an
/// integrator independent of the library's): the states at t = 0, h, 2h, ... up to `t_end`.
fn rk4_newton_euler(
    sys: &LegSystem,
    model: &Model,
    y0: [f64; 2],
    h: f64,
    t_end: f64,
) -> (Vec<f64>, Vec<[f64; 2]>) {
    let f = |t: f64, y: [f64; 2]| [y[1], newton_euler_accel(sys, model, t, y[0], y[1])];
    let (mut ts, mut ys) = (vec![0.0], vec![y0]);
    let mut y = y0;
    let mut i = 0u32;
    while ts[ts.len() - 1] < t_end {
        let t = h * f64::from(i);
        let k1 = f(t, y);
        let k2 = f(
            t + 0.5 * h,
            [y[0] + 0.5 * h * k1[0], y[1] + 0.5 * h * k1[1]],
        );
        let k3 = f(
            t + 0.5 * h,
            [y[0] + 0.5 * h * k2[0], y[1] + 0.5 * h * k2[1]],
        );
        let k4 = f(t + h, [y[0] + h * k3[0], y[1] + h * k3[1]]);
        for c in 0..2 {
            y[c] += h / 6.0 * (k1[c] + 2.0 * k2[c] + 2.0 * k3[c] + k4[c]);
        }
        i += 1;
        ts.push(h * f64::from(i));
        ys.push(y);
    }
    (ts, ys)
}

#[test]
fn moving_legs_agree_with_a_newton_euler_integration() {
    for (mr, rate, scale) in [(1.0, 0.3, 1.3), (2.0, 0.25, 1.6), (0.5, 0.26, 1.0)] {
        let model = Model::new(&robot(mr), &gait(70.0, rate)).unwrap();
        let setup = cycle_one_setup(&Model::new(&robot(mr), &gait(70.0, 0.3)).unwrap(), scale);
        let moving = setup
            .plans
            .iter()
            .filter(|p| matches!(p, Segment::Move { .. }))
            .count();
        assert_eq!(moving, 2, "both free legs move in cycle 1");
        let ode = LegPhaseTwo::solve(setup.clone());
        let sys = ode.system().clone();
        for tau in [0.0, 0.1, 0.2] {
            let st = ode.state(tau);
            let ne = newton_euler_accel(&sys, &model, tau, st.beta, st.beta_rate);
            assert!(
                (ne - st.beta_accel).abs() < 1e-9 * (1.0 + ne.abs()),
                "beta-ddot at {tau}: Newton-Euler {ne} vs Lagrange {}",
                st.beta_accel
            );
        }
        let t_end = ode.duration_s;
        assert!(t_end > 0.05);
        let dt = 1e-4;
        let (ts, ys) = rk4_newton_euler(
            &sys,
            &model,
            [setup.theta0_rad, setup.beta_rate_start],
            dt,
            t_end + 2.0 * dt,
        );
        let (ts, ys) = (&ts, &ys);
        let mut max_err: f64 = 0.0;
        for (t, y) in ts.iter().zip(ys) {
            if *t > t_end {
                break;
            }
            let st = ode.state(*t);
            max_err = max_err
                .max((st.beta - y[0]).abs())
                .max((st.beta_rate - y[1]).abs());
        }
        println!(
            "M_r {mr}: max deviation {max_err:e}, {} steps",
            ode.accepted_steps
        );
        assert!(max_err < 1e-8, "M_r {mr}: max deviation {max_err:e}");
        // The event time of the Newton-Euler run: beta = 180 - theta0 on its cubic Hermite.
        if let PhaseTwoEnd::Touchdown { duration_s, .. } = ode.end {
            let target = std::f64::consts::PI - setup.theta0_rad;
            let i = ys.iter().position(|y| y[0] >= target).unwrap();
            let (t0, t1) = (ts[i - 1], ts[i]);
            let h = t1 - t0;
            let (y0, y1) = (ys[i - 1], ys[i]);
            let herm = |t: f64| {
                let s = (t - t0) / h;
                let (h00, h10) = (
                    2.0 * s * s * s - 3.0 * s * s + 1.0,
                    s * s * s - 2.0 * s * s + s,
                );
                let (h01, h11) = (-2.0 * s * s * s + 3.0 * s * s, s * s * s - s * s);
                h00 * y0[0] + h10 * h * y0[1] + h01 * y1[0] + h11 * h * y1[1] - target
            };
            let (mut lo, mut hi) = (t0, t1);
            for _ in 0..100 {
                let mid = 0.5 * (lo + hi);
                if herm(mid) < 0.0 { lo = mid } else { hi = mid }
            }
            assert!(
                (duration_s - lo).abs() < 1e-9,
                "touchdown {duration_s} vs Newton-Euler {lo}"
            );
        } else {
            panic!("expected a touchdown for M_r {mr}");
        }
    }
}

#[test]
fn energy_balance_closes_with_the_independent_energy() {
    for (mr, scale) in [(1.0, 1.3), (2.0, 1.6), (0.5, 0.9)] {
        let model = Model::new(&robot(mr), &gait(70.0, 0.3)).unwrap();
        let setup = cycle_one_setup(&model, scale);
        let ode = LegPhaseTwo::solve(setup);
        let sys = ode.system();
        let mut kin = Kinematics::new(3);
        let energy_at = |t: f64, kin: &mut Kinematics| {
            sys.fill_kinematics(t, &ode.state(t), kin);
            mechanical_energy(&model, kin).total_j
        };
        let e0 = energy_at(0.0, &mut kin);
        let t_end = ode.duration_s;
        let mut worst: f64 = 0.0;
        for i in 0..=100 {
            let t = t_end * f64::from(i) / 100.0;
            let e = energy_at(t, &mut kin);
            let (k, p) = sys.energy(t, ode.state(t).beta, ode.state(t).beta_rate);
            assert!(
                (k + p - e).abs() <= 1e-12 * e0,
                "energy formulas differ at {t}"
            );
            worst = worst.max((e - e0 - ode.work_until(t)).abs() / e0);
        }
        assert!(
            worst < 1e-8,
            "M_r {mr}: energy balance off by {worst:e} relative"
        );
        assert!(
            ode.work_j.abs() > 1e-4,
            "the actuators do work ({})",
            ode.work_j
        );
        println!(
            "M_r {mr}: {:?}, {} steps, W = {} J",
            ode.end, ode.accepted_steps, ode.work_j
        );
    }
}

mod impacts {
    use super::*;
    use diametral::energy::momentum;
    use diametral::forces::kinematics_at;
    use diametral::motion::impact_legs::{
        braking_with_legs, combine, phase_one_unit, phase_two_basis, touchdown_with_legs,
    };
    use diametral::simulation::Mode;
    use diametral::transition::{braking, touchdown};

    fn run(mr: f64, rate: f64) -> Simulation {
        let model = Model::new(&robot(mr), &gait(70.0, rate)).unwrap();
        let params = SimulationParams {
            cycles: 3,
            sample_rate_hz: 0.0,
            ..SimulationParams::default()
        };
        simulate(&model, &params).unwrap()
    }

    fn ends(sim: &Simulation, c: u32) -> (Kinematics, Kinematics) {
        let span = &sim.spans[c as usize];
        let mut b = Kinematics::new(3);
        let mut t = Kinematics::new(3);
        kinematics_at(sim, Mode::PhaseOne, c, span.t1e - span.t1s, &mut b);
        kinematics_at(sim, Mode::PhaseTwo, c, span.t2e - span.t1e, &mut t);
        (b, t)
    }

    #[test]
    fn massless_legs_give_the_rigid_body_impacts() {
        let sim = run(0.0, 0.3);
        let model = &sim.model;
        let (before_brake, before_td) = ends(&sim, 1);
        let end1 = model.phase_one.state(model.phase_one.duration_s());
        for im in [ImpactModel::RigidBody, ImpactModel::Paper] {
            let a = braking_with_legs(model, im, &before_brake);
            let b = braking(im, &model.phase_one, &end1, model.mass);
            assert!((a.rate_after - b.rate_after).abs() < 1e-12 * b.rate_after.abs());
            assert!((a.loss_j() - b.loss_j()).abs() < 1e-12);
            let unit = phase_one_unit(model, &before_td, 1);
            let a = touchdown_with_legs(model, im, &before_td, &unit);
            let w = sim.spans[1]
                .phase_two
                .state(sim.spans[1].t2e - sim.spans[1].t1e)
                .beta_rate;
            let b = touchdown(im, &model.phase_one, w, model.mass);
            assert!(
                (a.rate_after - b.rate_after).abs() < 1e-12 * b.rate_after.abs(),
                "{im:?}: {} vs {}",
                a.rate_after,
                b.rate_after
            );
            assert!((a.loss_j() - b.loss_j()).abs() < 1e-12, "{im:?}");
        }
    }

    #[test]
    fn braking_conserves_the_angular_momentum_about_the_pivot() {
        for mr in [0.5, 1.0, 2.0] {
            let sim = run(mr, 0.3);
            let model = &sim.model;
            let (before, _) = ends(&sim, 1);
            let imp = braking_with_legs(model, ImpactModel::RigidBody, &before);
            let locked: Vec<usize> = before.contacts.iter().flatten().map(|c| c.leg).collect();
            let (unit, drift) = phase_two_basis(&before, &locked);
            let mut after = before.clone();
            combine(&unit, &drift, imp.rate_after, &mut after);
            let q = before.center + before.contacts[1].unwrap().lever;
            let h_q = |k: &Kinematics| {
                let m = momentum(model, k);
                m.angular_nms + (k.center - q).cross(m.linear_ns)
            };
            let (h0, h1) = (h_q(&before), h_q(&after));
            assert!((h0 - h1).abs() < 1e-12 * h0.abs(), "H_Q {h0} -> {h1}");
            assert!(imp.loss_j() > 0.0);
            // Heavier legs: the braking loses more than the massless rule says.
            println!(
                "M_r {mr}: braking loss {} J, beta-dot+ {}",
                imp.loss_j(),
                imp.rate_after
            );
        }
    }

    #[test]
    fn touchdown_is_the_kinetic_energy_projection() {
        for mr in [0.5, 2.0] {
            let sim = run(mr, 0.3);
            let model = &sim.model;
            let (_, before) = ends(&sim, 1);
            let unit = phase_one_unit(model, &before, 1);
            let imp = touchdown_with_legs(model, ImpactModel::RigidBody, &before, &unit);
            // The distance |v(s) - v-|_M^2 (from mechanical_energy of the difference state)
            // is stationary at the impact's rate.
            let mut drift = before.clone();
            drift.velocity = Vec2::default();
            drift.spin = 0.0;
            for c in unit.contacts.iter().flatten() {
                drift.legs[c.leg].rate_mps = 0.0;
            }
            let dist = |s: f64| {
                let mut v = before.clone();
                combine(&unit, &drift, s, &mut v);
                v.velocity = v.velocity - before.velocity;
                v.spin -= before.spin;
                for (l, b) in v.legs.iter_mut().zip(&before.legs) {
                    l.rate_mps -= b.rate_mps;
                }
                mechanical_energy(model, &v).kinetic_j
            };
            let s = imp.rate_after;
            let d = 1e-4 * s.abs();
            let slope = (dist(s + d) - dist(s - d)) / (2.0 * d);
            assert!(slope.abs() < 1e-8, "slope {slope}");
            assert!(dist(s + d) > dist(s) && dist(s - d) > dist(s));
            let paper = touchdown_with_legs(model, ImpactModel::Paper, &before, &unit);
            println!(
                "M_r {mr}: touchdown loss rigid_body {} J, paper {} J",
                imp.loss_j(),
                paper.loss_j()
            );
        }
    }
}

mod runs {
    use super::*;
    use diametral::motion::run::{build_schedule, solve};
    use diametral::motion::run_legs::solve_with_legs;

    fn params() -> SimulationParams {
        SimulationParams {
            cycles: 3,
            sample_rate_hz: 0.0,
            ..SimulationParams::default()
        }
    }

    #[test]
    fn massless_legs_give_the_massless_run() {
        for rate in [0.25, 0.3] {
            let model = Model::new(&robot(0.0), &gait(70.0, rate)).unwrap();
            let a = solve(&model, &params());
            let b = solve_with_legs(&model, &params());
            assert!(b.consistent);
            assert_eq!(a.outcome.status, b.motion.outcome.status);
            assert_eq!(a.spans.len(), b.motion.spans.len());
            for (x, y) in a.spans.iter().zip(&b.motion.spans) {
                assert!((x.t2e - y.t2e).abs() < 1e-10, "{} vs {}", x.t2e, y.t2e);
                assert_eq!(x.completed, y.completed);
            }
            for (x, y) in a.cycles.iter().zip(&b.motion.cycles) {
                assert!((x.phase2_apex_deg - y.phase2_apex_deg).abs() < 1e-8);
                assert!((x.braking_loss_j - y.braking_loss_j).abs() < 1e-12);
                if let (Some(p), Some(q)) = (x.touchdown_loss_j, y.touchdown_loss_j) {
                    assert!((p - q).abs() < 1e-10);
                }
            }
        }
    }

    #[test]
    fn the_run_is_integrated_on_the_schedule_its_events_give() {
        for mr in [0.5, 2.0] {
            let model = Model::new(&robot(mr), &gait(70.0, 0.3)).unwrap();
            let run = solve_with_legs(&model, &params());
            assert!(
                run.consistent,
                "M_r {mr}: change {}",
                run.fixed_point_change_s
            );
            assert_eq!(run.motion.outcome.status, Status::Completed);
            // The schedule rebuilt from the run's own events is the one it reports ...
            assert_eq!(build_schedule(&run.motion), run.motion.schedule);
            // ... and solving every cycle again on it gives back every duration.
            for (c, span) in run.motion.spans.iter().enumerate() {
                let cyc = &run.cycles[c];
                let setup = LegPhaseTwoSetup::for_cycle(
                    &model,
                    &run.motion.schedule,
                    c as u32,
                    span.t1e,
                    cyc.braking.rate_after,
                );
                let again = LegPhaseTwo::solve(setup);
                assert!(
                    (again.duration_s - (span.t2e - span.t1e)).abs() < 1e-10,
                    "M_r {mr} cycle {c}"
                );
            }
            // Cycles differ with leg mass (the first holds a leg that has not landed yet).
            let d: Vec<f64> = run.motion.spans.iter().map(|s| s.t2e - s.t1e).collect();
            assert!((d[0] - d[2]).abs() > 1e-6, "{d:?}");
        }
    }

    /// Every cycle re-simulated from scratch on the run's reported schedule (Phase I to
    /// the braking instant with the free legs on it, the braking impact, the Phase II
    /// integration): the largest |F_c - T2_c| over the cycles, F_c the re-simulated
    /// duration and T2_c the reported one.
    fn fixed_point_residual(model: &Model, run: &diametral::motion::run_legs::LegRun) -> f64 {
        use diametral::motion::body::{Kinematics as Kin, fill_phase_one_with};
        use diametral::motion::impact_legs::braking_with_legs;
        let p1 = &model.phase_one;
        let t1 = p1.duration_s();
        let mut worst: f64 = 0.0;
        for (c, span) in run.motion.spans.iter().enumerate() {
            let mut before = Kin::new(model.robot.legs as usize);
            let sched = &run.motion.schedule;
            fill_phase_one_with(
                model,
                sched,
                c as u32,
                span.t1s,
                t1,
                &p1.state(t1),
                &mut before,
            );
            let brake = braking_with_legs(model, model.gait.impact_model, &before);
            let setup =
                LegPhaseTwoSetup::for_cycle(model, sched, c as u32, span.t1e, brake.rate_after);
            let again = LegPhaseTwo::solve(setup);
            assert!(again.completes(), "cycle {c}");
            worst = worst.max((again.duration_s - (span.t2e - span.t1e)).abs());
        }
        worst
    }

    /// Just above the least rate that completes (paper robot, 1 kg, `rigid_body`, 3
    /// cycles), where the schedule's fixed point is nearly singular (a fold of the
    /// completing plans): the former Gauss-Seidel sweeps contracted by ~0.6 per sweep and
    /// at 0.2732915084 m/s stopped at their cap of 30 sweeps unconverged (change 1.02e-11 s,
    /// reported inconsistent). The quasi-Newton iteration converges there, and its run
    /// satisfies the fixed-point equation: every cycle re-simulated on the reported schedule
    /// lasts what the schedule says, to the tolerance.
    #[test]
    fn the_fixed_point_converges_next_to_the_least_rate() {
        use diametral::motion::run_legs::FIXED_POINT_TOL_S;
        for rate in [0.2732915084, 0.27329151, 0.3] {
            let g = Gait {
                impact_model: ImpactModel::RigidBody,
                ..gait(70.0, rate)
            };
            let model = Model::new(&robot(1.0), &g).unwrap();
            let run = solve_with_legs(&model, &params());
            assert!(
                run.consistent,
                "{rate}: change {}",
                run.fixed_point_change_s
            );
            assert_eq!(run.motion.outcome.status, Status::Completed, "{rate}");
            assert!(run.fixed_point_change_s <= FIXED_POINT_TOL_S);
            assert_eq!(build_schedule(&run.motion), run.motion.schedule);
            let r = fixed_point_residual(&model, &run);
            assert!(
                r <= 2.0 * FIXED_POINT_TOL_S,
                "{rate}: re-simulated residual {r:e}"
            );
            eprintln!(
                "{rate}: {} quasi-Newton steps, {} sweeps, {} integrations, re-simulated \
                 residual {r:.1e} s",
                run.newton_iterations, run.sweeps, run.integrations
            );
        }
    }

    /// Runs longer than the dense Jacobian's reach (16 cycles) take the band matrix and
    /// Schubert's update: for N = 3 (band 1) over 60 cycles and N = 5 (band 3) over 40 the
    /// iteration converges, every cycle re-simulated from scratch on the reported schedule
    /// lasts what the schedule says, and the integrations grow linearly with the cycles
    /// (before, the dense Jacobian and a copy of every other cycle per column made a
    /// 10,000-cycle run take >600 s and 1.6 GB).
    #[test]
    fn long_runs_solve_the_fixed_point_in_a_band() {
        use diametral::motion::run_legs::FIXED_POINT_TOL_S;
        for (legs, theta0, k) in [(3, 70.0, 60u32), (5, 80.0, 40)] {
            let r = Robot { legs, ..robot(1.0) };
            let model = Model::new(&r, &gait(theta0, 0.3)).unwrap();
            let params = SimulationParams {
                cycles: k,
                ..params()
            };
            let run = solve_with_legs(&model, &params);
            assert!(
                run.consistent && run.sweeps == 0,
                "N {legs}: change {}, {} sweeps",
                run.fixed_point_change_s,
                run.sweeps
            );
            assert_eq!(run.motion.outcome.status, Status::Completed, "N {legs}");
            assert_eq!(run.motion.spans.len(), k as usize);
            assert_eq!(build_schedule(&run.motion), run.motion.schedule);
            let res = fixed_point_residual(&model, &run);
            assert!(
                res <= 2.0 * FIXED_POINT_TOL_S,
                "N {legs}: re-simulated residual {res:e}"
            );
            // Guess, 2 band + 1 column groups of at most every cycle, a few steps.
            let band = legs as usize - 2;
            let bound = (1 + (2 * band + 1) + 6) * k as usize;
            assert!(
                run.integrations <= bound,
                "N {legs}: {} integrations for {k} cycles",
                run.integrations
            );
            eprintln!(
                "N {legs}, {k} cycles: {} quasi-Newton steps, {} integrations, re-simulated \
                 residual {res:.1e} s",
                run.newton_iterations, run.integrations
            );
        }
    }
}

/// The first ground contact of a Phase II with leg mass (`LegPhaseTwo::ground_contact`,
/// 16 samples per step and the samples' local minima refined) against a brute-force scan
/// of the lowest height at 4,000 instants, over random cycles: a contact it reports is on
/// the ground (to 1e-9 m; or below it at the start) and no scanned instant before it is; a
/// contact the scan sees is reported, no later than the scan's first instant below the
/// ground.
#[test]
fn the_first_ground_contact_matches_a_brute_force_search() {
    use diametral::motion::phase_two_legs::GROUND_TOL_M;
    let (mut cases, mut contacts, mut falling) = (0, 0, 0);
    for p2 in &random_phase_twos(20261224, 60) {
        let d = p2.duration_s;
        let sys = p2.system();
        let low = |t: f64| sys.lowest_point(t, p2.beta_at(t)).0 - GROUND_TOL_M;
        let n = 4000;
        let first_below = (0..n)
            .map(|i| d * i as f64 / n as f64)
            .find(|&t| low(t) <= 0.0);
        let found = p2.ground_contact();
        if let Some(c) = found {
            contacts += 1;
            falling += usize::from(c.time_s > 0.0);
            assert!(c.time_s >= 0.0 && c.time_s < d, "{c:?} in [0, {d})");
            // On the ground where it comes down; below it if it starts there.
            let h = low(c.time_s);
            assert!(
                h.abs() <= 1e-9 || (c.time_s == 0.0 && h <= 0.0),
                "{c:?}: height {h}"
            );
            assert_eq!(c.end, sys.lowest_point(c.time_s, p2.beta_at(c.time_s)).1);
            if let Some(tb) = first_below {
                assert!(tb >= c.time_s - 1e-9, "{c:?} after the scan's {tb}");
            }
        }
        if let Some(tb) = first_below {
            let c = found.unwrap_or_else(|| {
                panic!(
                    "the scan finds a contact at {tb}: height {} of {:?}, duration {d}, {:?}",
                    low(tb),
                    sys.lowest_point(tb, p2.beta_at(tb)).1,
                    p2.end
                )
            });
            assert!(c.time_s <= tb, "{c:?} after the scan's {tb}");
        }
        cases += 1;
    }
    assert!(falling > 0, "no random cycle came down onto the ground");
    eprintln!("{contacts} ground contacts in {cases} cycles, {falling} after the start");
}

/// Random valid robots with leg mass (N = 3..6, 0.1-2.5 kg, legs 0.8-1.6 m, theta0 inside
/// its range, rates 0.15-1.2 m/s: completions and stalls) and their 3-cycle runs, from
/// `seed`, endless.
fn random_leg_runs(
    seed: u64,
) -> impl Iterator<Item = (Robot, diametral::motion::run_legs::LegRun)> {
    let mut rng = Lcg(seed);
    std::iter::from_fn(move || {
        loop {
            let legs = 3 + (rng.next() * 4.0) as u32;
            let (lo, hi) = theta0_range_deg(legs);
            let robot = Robot {
                legs,
                leg_mass_kg: rng.range(0.1, 2.5),
                leg_length_m: rng.range(0.8, 1.6),
                ..paper_robot()
            };
            let g = gait(
                rng.range(lo + 0.1 * (hi - lo), hi - 0.1 * (hi - lo)),
                rng.range(0.15, 1.2),
            );
            let Ok(model) = Model::new(&robot, &g) else {
                continue;
            };
            let params = SimulationParams {
                cycles: 3,
                sample_rate_hz: 0.0,
                ..SimulationParams::default()
            };
            return Some((
                robot,
                diametral::motion::run_legs::solve_with_legs(&model, &params),
            ));
        }
    })
}

/// The first `count` Phase IIs of positive duration of [`random_leg_runs`]`(seed)`.
fn random_phase_twos(seed: u64, count: usize) -> Vec<LegPhaseTwo> {
    random_leg_runs(seed)
        .flat_map(|(_, run)| run.cycles.into_iter().map(|c| c.phase_two))
        .filter(|p2| p2.duration_s > 0.0)
        .take(count)
        .collect()
}

/// The fixed point's coarse trials (`solve_coarse`, used while the residual is above
/// 2e-7 s) end where the integration at the full tolerance ends: the same outcome and
/// durations within 2e-11 s (documented: within 5.8e-12 s, a thirtieth of the ~2e-10 s
/// residual the next step leaves), over random robots, gaits and leg masses, completing and
/// stalling; with fewer series expansions in all.
#[test]
fn coarse_trials_end_where_the_full_integration_ends() {
    let (mut worst, mut evals, mut cases, mut stalls) = (0.0f64, (0usize, 0usize), 0, 0);
    for (robot, run) in random_leg_runs(20261221) {
        if cases >= 60 {
            break;
        }
        let legs = robot.legs;
        for cyc in &run.cycles {
            let setup = cyc.phase_two.system().setup().clone();
            // The lean trial: the stored integration's duration bit for bit (tested above).
            let full = LegPhaseTwo::solve(setup.clone());
            let coarse = LegPhaseTwo::solve_coarse(setup);
            assert_eq!(full.completes(), coarse.completes());
            assert!(!coarse.has_steps());
            let d = (full.duration_s - coarse.duration_s).abs();
            assert!(
                d <= 2e-11,
                "{legs} legs: {} vs {}",
                full.duration_s,
                coarse.duration_s
            );
            worst = worst.max(d);
            evals.0 += full.accepted_steps;
            evals.1 += coarse.accepted_steps;
            stalls += usize::from(!full.completes());
            cases += 1;
        }
    }
    assert!(stalls > 0 && stalls < cases, "{stalls} of {cases} stall");
    assert!(evals.1 < evals.0, "{evals:?}");
    eprintln!("coarse trials: worst {worst:.2e} s, steps {evals:?}");
}

/// The Taylor-series integration against an independent one: Verner's 9(8) pair of the
/// `differential-equations` crate on the point-wise right-hand side
/// (`LegSystem::accel_power`, not the series' polynomials), at rtol 1e-13, in pieces between
/// the plans' breakpoints, over random robots, gaits and leg masses (completions and
/// stalls): beta, beta-dot and the work at 12 instants and at the end agree within 1e-11
/// rad, 1e-10 rad/s and 1e-10 of the energy scale, so the event times (beta at its target
/// at the series' end instant) are within ~1e-11 s.
#[test]
fn taylor_series_agree_with_a_verner_integration_of_the_pointwise_equation() {
    use differential_equations::methods::ExplicitRungeKutta;
    use differential_equations::ode::{ODE, solve_ode};
    use differential_equations::solout::DefaultSolout;

    struct Pointwise<'a>(&'a LegSystem);
    impl ODE<f64, [f64; 3]> for Pointwise<'_> {
        fn diff(&self, t: f64, y: &[f64; 3], dydt: &mut [f64; 3]) {
            let (acc, p) = self.0.accel_power(t, y[0], y[1]);
            *dydt = [y[1], acc, p];
        }
    }

    let (mut worst, mut cases, mut stalls) = ([0.0f64; 3], 0, 0);
    for (robot, run) in random_leg_runs(20261222) {
        if cases >= 40 {
            break;
        }
        let legs = robot.legs;
        for cyc in &run.cycles {
            let ode = &cyc.phase_two;
            let sys = ode.system();
            let t_end = ode.duration_s;
            if t_end <= 0.0 {
                continue;
            }
            let scale = {
                let (k, p) = sys.energy(0.0, sys.setup().theta0_rad, sys.setup().beta_rate_start);
                k.abs() + p.abs()
            };
            // The instants compared, with the breakpoints the pieces end at.
            let mut stops: Vec<(f64, bool)> = (1..=12)
                .map(|i| (t_end * f64::from(i) / 12.0, true))
                .chain(
                    sys.breakpoints()
                        .into_iter()
                        .filter(|&b| b < t_end)
                        .map(|b| (b, false)),
                )
                .collect();
            stops.sort_by(|a, b| a.0.total_cmp(&b.0));
            let (mut t, mut y) = (
                0.0,
                [sys.setup().theta0_rad, sys.setup().beta_rate_start, 0.0],
            );
            for (stop, compare) in stops {
                if stop > t {
                    let mut method = ExplicitRungeKutta::rkv988e().rtol(1e-13).atol(1e-15);
                    let sol = solve_ode(
                        &mut method,
                        &Pointwise(sys),
                        t,
                        stop,
                        &y,
                        &mut DefaultSolout::new(),
                    )
                    .expect("Verner integration");
                    (t, y) = (stop, *sol.y.last().unwrap());
                }
                if compare {
                    let st = ode.state(stop);
                    let w = ode.work_until(stop);
                    let d = [
                        (st.beta - y[0]).abs(),
                        (st.beta_rate - y[1]).abs(),
                        (w - y[2]).abs() / scale,
                    ];
                    for i in 0..3 {
                        worst[i] = worst[i].max(d[i]);
                    }
                    assert!(
                        d[0] <= 1e-11 && d[1] <= 1e-10 && d[2] <= 1e-10,
                        "{legs} legs, M_r {}: at {stop} of {t_end} s: {d:?}",
                        robot.leg_mass_kg
                    );
                }
            }
            stalls += usize::from(!ode.completes());
            cases += 1;
        }
    }
    assert!(stalls > 0 && stalls < cases, "{stalls} of {cases} stall");
    eprintln!(
        "Taylor vs Verner: worst beta {:.1e} rad, beta-dot {:.1e} rad/s, work {:.1e}",
        worst[0], worst[1], worst[2]
    );
}

/// The least beta-dot of a Phase II (the energy check's simulated apex) against a brute-force
/// search: 4,000 uniform instants of `state` over the phase, then a golden-section refinement
/// around the best, over random cycles; `least_rate` is never above the brute force's value
/// (it does not miss the minimum) and never below it by more than rounding.
#[test]
fn the_least_rate_is_the_minimum_of_a_brute_force_search() {
    for p2 in &random_phase_twos(20261223, 40) {
        let d = p2.duration_s;
        let rate = |t: f64| p2.state(t).beta_rate;
        let n = 4000;
        let (mut ib, mut vb) = (0, f64::INFINITY);
        for i in 0..=n {
            let v = rate(d * i as f64 / n as f64);
            if v < vb {
                (ib, vb) = (i, v);
            }
        }
        // Golden section on the two neighbouring intervals.
        let (mut a, mut b) = (
            d * (ib.max(1) - 1) as f64 / n as f64,
            d * (ib + 1).min(n) as f64 / n as f64,
        );
        let r = 0.5 * (5f64.sqrt() - 1.0);
        for _ in 0..80 {
            let (x1, x2) = (b - r * (b - a), a + r * (b - a));
            if rate(x1) < rate(x2) {
                b = x2;
            } else {
                a = x1;
            }
        }
        let brute = vb.min(rate(0.5 * (a + b)));
        let (tau, least) = p2.least_rate();
        assert!(
            least <= brute + 1e-12 && least >= brute - 1e-9,
            "least {least} at {tau} vs brute force {brute}"
        );
        assert!((rate(tau) - least).abs() <= 1e-12);
    }
}
