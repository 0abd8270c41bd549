//! Tests of the inverse dynamics (forces.rs) and the energy table (energy.rs).
//!
//! The references here are independent of the library's own accelerations and solver:
//! finite differences of the sampled trajectory, hand transcriptions of the paper's
//! Eqs. 3, 15, 18-21 (typos corrected), a literal pseudo-inverse, and brute force.

use diametral::forces::{
    ContactForce, ForceSolver, Kinematics, LegForce, kinematics_at, sample_local_time,
};
use diametral::simulation::{Mode, Status};
use diametral::*;
use proptest::prelude::*;

const G: f64 = 9.81;

fn build(robot: Robot, gait: Gait, rate_hz: f64, cycles: u32) -> Simulation {
    let model = Model::new(&robot, &gait).expect("valid design");
    let params = SimulationParams {
        cycles,
        sample_rate_hz: rate_hz,
        ..SimulationParams::default()
    };
    simulate(&model, &params).expect("valid params")
}

/// A design: legs, theta0 [deg], r10, constant rate, I_c, M_r.
fn design(n: u32, theta0: f64, r10: f64, rate: f64, ic: f64, mr: f64, rate_hz: f64) -> Simulation {
    let robot = Robot {
        legs: n,
        core_inertia_kgm2: Some(ic),
        leg_mass_kg: mr,
        ..Robot::default()
    };
    let gait = Gait {
        theta0_deg: theta0,
        r10_m: r10,
        profile: Profile::ConstantRate { rate_mps: rate },
        ..Gait::default()
    };
    build(robot, gait, rate_hz, 3)
}

/// paper-sim1 with r1-dot = 0.3 m/s (completes; the preset's 0.25 stalls).
fn paper_fast(mr: f64, rate_hz: f64) -> Simulation {
    design(3, 70.0, 0.15, 0.3, 0.0562, mr, rate_hz)
}

fn analysis(sim: &Simulation, model: ForceModel) -> ForceAnalysis {
    analyze_forces(
        sim,
        &ForceConfig {
            model,
            ..ForceConfig::default()
        },
    )
    .expect("valid config")
}

fn polar(a: f64) -> Vec2 {
    Vec2::new(a.cos(), a.sin())
}

/// Ground point of a contact at sample `s` (exact gait geometry: P = (c a, 0), Q = P + (a, 0)).
fn ground_point(sim: &Simulation, cycle: u32, j: usize) -> Vec2 {
    let a = sim.model.geometry.step_length_m;
    let c = f64::from(cycle);
    Vec2::new(if j == 0 { c * a } else { (c + 1.0) * a }, 0.0)
}

/// 4th-order central second difference.
fn d2(f: [f64; 5], h: f64) -> f64 {
    (-f[0] + 16.0 * f[1] - 30.0 * f[2] + 16.0 * f[3] - f[4]) / (12.0 * h * h)
}

/// Newton-Euler residuals of every body at every interior sample, with accelerations from
/// finite differences of the sampled positions. Returns the largest residual force / weight
/// and moment / (weight * rho), and the largest core angular residual (reported apart, so
/// that the particle model can be shown to drop it).
fn newton_euler(sim: &Simulation, an: &ForceAnalysis) -> (f64, f64, f64) {
    let m = &sim.model;
    let r = &m.robot;
    let n = r.legs as usize;
    let h = 1.0 / sim.params.sample_rate_hz;
    let md = r.core_mass_kg;
    let ic = r.core_inertia();
    let mr = r.leg_mass_kg;
    let l = r.leg_length_m;
    let jr = mr * l * l / 12.0;
    let phi = m.geometry.phi_rad;
    let weight = (md + n as f64 * mr) * G;
    let scale_m = weight * m.geometry.pivot_radius_m;
    let g = Vec2::new(0.0, -G);
    let s = &sim.samples;
    let leg_center = |i: usize, k: usize| {
        let p = sim.legs_at(i)[k];
        let d = p + r.core_radius_m - 0.5 * l;
        s[i].center + polar(s[i].core_angle_rad + k as f64 * phi) * d
    };
    let (mut worst_f, mut worst_m, mut worst_core) = (0.0f64, 0.0f64, 0.0f64);
    let mut checked = 0;
    for i in 2..s.len().saturating_sub(2) {
        let w: Vec<usize> = (i - 2..=i + 2).collect();
        if w.iter()
            .any(|&j| s[j].event.is_some() || s[j].mode != s[i].mode || s[j].cycle != s[i].cycle)
        {
            continue;
        }
        if w.iter()
            .enumerate()
            .any(|(k, &j)| ((s[j].t_s - s[i].t_s) - (k as f64 - 2.0) * h).abs() > 1e-9 * h)
        {
            continue;
        }
        checked += 1;
        let acc = |f: &dyn Fn(usize) -> f64| d2([f(w[0]), f(w[1]), f(w[2]), f(w[3]), f(w[4])], h);
        let a_c = Vec2::new(acc(&|j| s[j].center.z), acc(&|j| s[j].center.y));
        let psi_dd = acc(&|j| s[j].core_angle_rad);
        let psi = s[i].core_angle_rad;
        let c = s[i].center;
        let row = &an.series.samples[i];
        assert_eq!(row.t_s, s[i].t_s);
        let legs = an.series.legs_at(i);
        let mut sum_b = Vec2::default();
        let mut sum_t = 0.0;
        for (k, lf) in legs.iter().enumerate() {
            let u = polar(psi + k as f64 * phi);
            let b = u * (-lf.axial_n) + u.perp() * lf.transverse_n;
            sum_b = sum_b + b;
            sum_t += lf.torque_nm;
            // The leg's ground force, if it is a contact leg.
            let mut gk = Vec2::default();
            let mut xk = Vec2::default();
            for (j, cf) in row.contacts.iter().enumerate() {
                if let Some(cf) = cf
                    && cf.leg as usize == k + 1
                {
                    gk = Vec2::new(cf.tangential_n, cf.normal_n);
                    xk = ground_point(sim, s[i].cycle, j);
                }
            }
            let x = leg_center(i, k);
            let a_leg = Vec2::new(acc(&|j| leg_center(j, k).z), acc(&|j| leg_center(j, k).y));
            let lin = a_leg * mr - gk - g * mr + b;
            let ang = jr * psi_dd
                - (xk - x).cross(gk) * f64::from(u8::from(gk != Vec2::default()))
                - (x - c).cross(b)
                + lf.torque_nm;
            worst_f = worst_f.max(lin.norm() / weight);
            worst_m = worst_m.max(ang.abs() / scale_m);
        }
        let lin = a_c * md - sum_b - g * md;
        worst_f = worst_f.max(lin.norm() / weight);
        let ang = ic * psi_dd - sum_t - row.residual_moment_nm;
        worst_core = worst_core.max(ang.abs() / scale_m);
    }
    assert!(checked > 100, "only {checked} interior samples checked");
    (worst_f, worst_m, worst_core)
}

#[test]
fn newton_euler_residuals_from_finite_differences() {
    let cases = [
        paper_fast(0.0, 2000.0),
        paper_fast(0.3, 2000.0),
        design(4, 75.0, 0.1, 0.3, 0.03, 0.2, 2000.0),
        design(2, 60.0, 0.1, 0.3, 0.03, 0.25, 2000.0), // stalls: Phase II falls back
        design(3, 72.0, 0.15, 0.25, 0.0562, 0.0, 2000.0),
    ];
    for sim in &cases {
        for model in [
            ForceModel::MinNorm,
            ForceModel::MinFriction,
            ForceModel::Particle,
        ] {
            let an = analysis(sim, model);
            let (f, m, core) = newton_euler(sim, &an);
            let tag = format!(
                "N={} M_r={} {model}",
                sim.model.robot.legs, sim.model.robot.leg_mass_kg
            );
            assert!(f < 1e-6, "{tag}: force residual {f:e} of the weight");
            assert!(m < 1e-6, "{tag}: leg moment residual {m:e}");
            if model.is_rigid() {
                assert!(core < 1e-6, "{tag}: core moment residual {core:e}");
            } else if sim.model.mass.inertia_kgm2 > 0.0 {
                // The particle model drops I_c psi-ddot: its core moment equation fails.
                assert!(
                    core > 1e-3,
                    "{tag}: particle core residual {core:e} should be visible"
                );
            }
        }
    }
}

/// Eq. (3) solved for theta-dot and theta-ddot (N = 3, printed form with 120 - theta).
fn paper_rates(big_r: f64, theta: f64, r1_rate: f64, r1_accel: f64) -> (f64, f64) {
    let x = 120f64.to_radians() - theta;
    let theta_rate = -r1_rate / (2.0 * big_r * x.cos());
    let theta_accel = -(r1_accel / (2.0 * big_r) + theta_rate * theta_rate * x.sin()) / x.cos();
    (theta_rate, theta_accel)
}

/// Eq. (18) with its typos corrected: C-ddot relative to P, (z, y).
fn paper_center_accel(
    r: f64,
    r1: f64,
    r1_rate: f64,
    r1_accel: f64,
    th: f64,
    thd: f64,
    thdd: f64,
) -> Vec2 {
    let (s, c) = th.sin_cos();
    let rho = r + r1;
    let y = r1_accel * s + 2.0 * r1_rate * thd * c + rho * (c * thdd - s * thd * thd);
    let z = r1_accel * c - 2.0 * r1_rate * thd * s - rho * (s * thdd + c * thd * thd);
    Vec2::new(z, y)
}

fn rel(a: f64, b: f64, scale: f64) -> f64 {
    (a - b).abs() / scale
}

#[test]
fn particle_model_matches_paper_closed_form() {
    // r1-ddot = 0 (the paper's simulations): Eq. 15 with F_t = 0 by Cramer's rule.
    for (theta0, rate) in [(70.0, 0.3), (72.0, 0.25), (80.0, 0.25)] {
        let robot = Robot {
            core_inertia_kgm2: Some(0.0562),
            leg_length_m: 0.8,
            ..Robot::default()
        };
        let gait = Gait {
            theta0_deg: theta0,
            profile: Profile::ConstantRate { rate_mps: rate },
            ..Gait::default()
        };
        let sim = build(robot, gait, 500.0, 2);
        let an = analysis(&sim, ForceModel::Particle);
        let (r, md) = (sim.model.robot.core_radius_m, sim.model.robot.core_mass_kg);
        let theta0r = f64::to_radians(theta0);
        let big_r = (r + 0.15) / (2.0 * (120f64.to_radians() - theta0r).sin()); // Eq. 2
        let w = md * G;
        let mut n = 0;
        for (i, s) in sim.samples.iter().enumerate() {
            if s.mode != Mode::PhaseOne {
                continue;
            }
            let th = s.theta;
            let beta = 120f64.to_radians() - th;
            let (thd, thdd) = paper_rates(big_r, th, rate, 0.0);
            let a = paper_center_accel(r, s.r1, rate, 0.0, th, thd, thdd);
            // [sin th, sin beta; cos th, -cos beta] [F1; F2] = [M (y'' + g); M z'']
            let (by, bz) = (md * (a.y + G), md * a.z);
            let det = -th.sin() * beta.cos() - beta.sin() * th.cos();
            let f1 = (by * -beta.cos() - beta.sin() * bz) / det;
            let f2 = (th.sin() * bz - th.cos() * by) / det;
            let row = &an.series.samples[i];
            let c1 = row.contacts[0].expect("rear contact");
            let c2 = row.contacts[1].expect("front contact");
            assert!(
                rel(c1.compression_n, f1, w) < 1e-9,
                "F_m1 {} vs {f1}",
                c1.compression_n
            );
            assert!(
                rel(c2.compression_n, f2, w) < 1e-9,
                "F_m2 {} vs {f2}",
                c2.compression_n
            );
            assert!(rel(c1.tangential_n, f1 * th.cos(), w) < 1e-9);
            assert!(rel(c1.normal_n, f1 * th.sin(), w) < 1e-9);
            assert!(rel(c2.tangential_n, -f2 * beta.cos(), w) < 1e-9);
            assert!(rel(c2.normal_n, f2 * beta.sin(), w) < 1e-9);
            // Two-force members: no transverse force, no bearing couple; mu = cot(angle).
            for c in [c1, c2] {
                assert!(c.transverse_n.abs() < 1e-12 * w && c.torque_nm.abs() < 1e-12 * w);
            }
            if f1 > 0.0 {
                assert!((c1.mu_required - 1.0 / th.tan()).abs() < 1e-9);
            }
            n += 1;
        }
        assert!(n > 50);
    }
}

/// Solves the 3x3 system m x = b by Cramer's rule.
fn solve3(m: [[f64; 3]; 3], b: [f64; 3]) -> [f64; 3] {
    let det = |m: [[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(m);
    let mut x = [0.0; 3];
    for (k, xk) in x.iter_mut().enumerate() {
        let mut mk = m;
        for i in 0..3 {
            mk[i][k] = b[i];
        }
        *xk = det(mk) / d;
    }
    x
}

#[test]
fn massless_min_norm_is_the_pseudo_inverse_of_eq15() {
    // The paper's unknowns x = (F_m1, F_m2, F_t1, F_t2), with T_j = (r + r_j) F_tj from the
    // massless Eqs. 16-17: Eq. 15 is A x = b (3 x 4); min-norm x = A^T (A A^T)^-1 b.
    for (theta0, start, accel) in [(70.0, 0.3, 0.0), (72.0, 0.2, 0.4), (75.0, 0.35, -0.2)] {
        let robot = Robot {
            core_inertia_kgm2: Some(0.0562),
            leg_length_m: 0.8,
            ..Robot::default()
        };
        let gait = Gait {
            theta0_deg: theta0,
            profile: Profile::ConstantAcceleration {
                start_rate_mps: start,
                acceleration_mps2: accel,
            },
            ..Gait::default()
        };
        let sim = build(robot, gait, 500.0, 2);
        let an = analysis(&sim, ForceModel::MinNorm);
        let rb = &sim.model.robot;
        let (r, md, ic) = (rb.core_radius_m, rb.core_mass_kg, rb.core_inertia());
        let big_r = (r + 0.15) / (2.0 * (120f64.to_radians() - theta0.to_radians()).sin());
        let w = md * G;
        for (i, s) in sim.samples.iter().enumerate() {
            let row = &an.series.samples[i];
            let tau = s.t_s - sim.cycles[s.cycle as usize].phase1_start_s;
            if s.mode == Mode::PhaseOne {
                let th = s.theta;
                let beta = 120f64.to_radians() - th;
                let r1_rate = start + accel * tau;
                let (thd, thdd) = paper_rates(big_r, th, r1_rate, accel);
                let a = paper_center_accel(r, s.r1, r1_rate, accel, th, thd, thdd);
                let (l1, l2) = (r + s.r1, r + s.r2);
                let (st, ct, sb, cb) = (th.sin(), th.cos(), beta.sin(), beta.cos());
                let am = [[st, sb, -ct, -cb], [ct, -cb, st, -sb], [0.0, 0.0, l1, -l2]];
                let b = [md * (a.y + G), md * a.z, ic * thdd];
                let mut aat = [[0.0; 3]; 3];
                for p in 0..3 {
                    for q in 0..3 {
                        aat[p][q] = (0..4).map(|k| am[p][k] * am[q][k]).sum();
                    }
                }
                let y = solve3(aat, b);
                let x: Vec<f64> = (0..4)
                    .map(|k| (0..3).map(|p| am[p][k] * y[p]).sum())
                    .collect();
                let c1 = row.contacts[0].expect("rear");
                let c2 = row.contacts[1].expect("front");
                // Fig. 6 mirrors leg 2: F_t2 = -transverse, T_2 = -torque.
                assert!(rel(c1.compression_n, x[0], w) < 1e-9, "F_m1");
                assert!(rel(c2.compression_n, x[1], w) < 1e-9, "F_m2");
                assert!(rel(c1.transverse_n, x[2], w) < 1e-9, "F_t1");
                assert!(rel(-c2.transverse_n, x[3], w) < 1e-9, "F_t2");
                assert!(rel(c1.torque_nm, l1 * x[2], w) < 1e-9, "T_1");
                assert!(rel(-c2.torque_nm, l2 * x[3], w) < 1e-9, "T_2");
            } else {
                // Phase II, Eqs. 19-21: rows 1-2 of Eq. 20 give F_m2, F_t2; row 3 must hold.
                let rho = sim.model.geometry.pivot_radius_m;
                let (be, bd) = (s.beta, s.beta_rate);
                let bdd = -md * G * rho * be.cos() / (ic + md * rho * rho);
                let ydd = rho * (be.cos() * bdd - be.sin() * bd * bd);
                let zdd = rho * (be.sin() * bdd + be.cos() * bd * bd);
                // [sin b, -cos b; -cos b, -sin b] [F_m2; F_t2] = [M (y'' + g); M z'']
                let (p, q) = (md * (ydd + G), md * zdd);
                let fm2 = be.sin() * p - be.cos() * q;
                let ft2 = -be.cos() * p - be.sin() * q;
                let c2 = row.contacts[1].expect("pivot");
                assert!(row.contacts[0].is_none());
                assert!(
                    rel(c2.compression_n, fm2, w) < 1e-9,
                    "Phase II F_m2 {} vs {fm2}",
                    c2.compression_n
                );
                assert!(rel(-c2.transverse_n, ft2, w) < 1e-9, "Phase II F_t2");
                assert!(
                    rel(-c2.torque_nm, ic * bdd, w) < 1e-9,
                    "Phase II T_2 = I_c beta-ddot"
                );
                assert!(
                    rel(-c2.torque_nm, rho * ft2, w) < 1e-9,
                    "Phase II T_2 = rho F_t2"
                );
                assert!(row.residual_moment_nm.abs() < 1e-9 * w * rho);
            }
        }
    }
}

fn ratio(t: f64, n: f64) -> f64 {
    if n > 0.0 { t.abs() / n } else { f64::INFINITY }
}

fn max_mu(cs: &[Option<ContactForce>; 2]) -> f64 {
    cs.iter()
        .flatten()
        .map(|c| c.mu_required)
        .fold(0.0, f64::max)
}

/// Checks min_friction against min_norm and against a brute-force search of the squeeze.
fn check_min_friction(sim: &Simulation, dense: usize) -> usize {
    let mn = analysis(sim, ForceModel::MinNorm);
    let mf = analysis(sim, ForceModel::MinFriction);
    let w = (sim.model.robot.core_mass_kg
        + sim.model.robot.legs as f64 * sim.model.robot.leg_mass_kg)
        * G;
    let mut feasible = 0;
    for (a, b) in mn.series.samples.iter().zip(&mf.series.samples) {
        let [Some(p0), Some(q0)] = a.contacts else {
            assert_eq!(a.contacts, b.contacts, "Phase II is model independent");
            continue;
        };
        let [Some(p1), Some(q1)] = b.contacts else {
            panic!("two contacts")
        };
        // Same equations: same normals (unique for a rigid core) and same total tangential.
        assert!(
            (p0.normal_n - p1.normal_n).abs() < 1e-9 * w
                && (q0.normal_n - q1.normal_n).abs() < 1e-9 * w
        );
        let tt = p0.tangential_n + q0.tangential_n;
        assert!((tt - (p1.tangential_n + q1.tangential_n)).abs() < 1e-9 * w);
        if p0.normal_n < 0.0 || q0.normal_n < 0.0 {
            continue;
        }
        feasible += 1;
        let ours = max_mu(&b.contacts);
        assert!(
            ours <= max_mu(&a.contacts) + 1e-12,
            "min_friction {ours} > min_norm {}",
            max_mu(&a.contacts)
        );
        // Brute force over the squeeze t_P = lambda, t_Q = tt - lambda.
        let f = |lam: f64| ratio(lam, p0.normal_n).max(ratio(tt - lam, q0.normal_n));
        let span = 2.0 * tt.abs() + 1.0;
        let (mut best, mut best_l) = (f64::INFINITY, 0.0);
        for k in 0..=dense {
            let lam = -span + 2.0 * span * k as f64 / dense as f64;
            let v = f(lam);
            if v < best {
                best = v;
                best_l = lam;
            }
        }
        // Refine around the best grid point by ternary search (the max is quasi-convex).
        let (mut lo, mut hi) = (
            best_l - 2.0 * span / dense as f64,
            best_l + 2.0 * span / dense as f64,
        );
        for _ in 0..200 {
            let (m1, m2) = (lo + (hi - lo) / 3.0, hi - (hi - lo) / 3.0);
            if f(m1) < f(m2) { hi = m2 } else { lo = m1 }
        }
        best = best.min(f(0.5 * (lo + hi)));
        assert!(
            best >= ours - 1e-12,
            "brute force {best} beats min_friction {ours}"
        );
    }
    feasible
}

#[test]
fn min_friction_is_optimal_and_never_worse_than_min_norm() {
    let mut feasible = 0;
    for sim in [
        paper_fast(0.0, 500.0),
        paper_fast(0.3, 500.0),
        design(3, 72.0, 0.15, 0.25, 0.0562, 0.0, 500.0),
        design(4, 75.0, 0.1, 0.3, 0.03, 0.2, 500.0),
        design(2, 60.0, 0.1, 0.3, 0.03, 0.0, 500.0),
    ] {
        feasible += check_min_friction(&sim, 20_000);
    }
    assert!(feasible > 500);
}

fn all_instants(sim: &Simulation, mut f: impl FnMut(&Kinematics)) {
    let mut kin = Kinematics::new(sim.model.robot.legs as usize);
    for (i, s) in sim.samples.iter().enumerate() {
        kinematics_at(sim, s.mode, s.cycle, sample_local_time(sim, i), &mut kin);
        f(&kin);
    }
}

#[test]
fn zero_leg_mass_equals_massless_bit_for_bit() {
    for sim in [
        paper_fast(0.0, 500.0),
        design(4, 75.0, 0.1, 0.3, 0.03, 0.0, 500.0),
        design(2, 60.0, 0.1, 0.3, 0.03, 0.0, 500.0),
    ] {
        let n = sim.model.robot.legs as usize;
        let mut fast = ForceSolver::new(&sim.model);
        let mut full = ForceSolver::new(&sim.model).with_leg_dynamics();
        let (mut a, mut b) = (vec![LegForce::default(); n], vec![LegForce::default(); n]);
        all_instants(&sim, |kin| {
            for m in ForceModel::ALL {
                let fa = fast.solve(kin, m, &mut a);
                let fb = full.solve(kin, m, &mut b);
                assert_eq!(fa, fb);
                assert_eq!(a, b);
            }
        });
    }
}

/// The lean solve of the force checks (`contact_loads`) gives `solve`'s normal forces,
/// friction ratios and contact legs' |F_m| under every model, to rounding: it takes the
/// contact legs' axes from the levers, `solve` from the trigonometry of the pose (the two
/// agree within a few 1e-15, tests/contact_axes.rs), and nothing else differs.
#[test]
fn contact_loads_equal_the_full_solve_to_rounding() {
    let (mut compared, mut differing) = (0usize, 0usize);
    for sim in [
        paper_fast(0.0, 500.0),
        design(4, 75.0, 0.1, 0.3, 0.03, 0.0, 500.0),
        design(2, 60.0, 0.1, 0.3, 0.03, 0.0, 500.0),
        design(6, 80.0, 0.12, 0.6, 0.08, 0.0, 500.0),
    ] {
        let n = sim.model.robot.legs as usize;
        let weight = sim.model.mass.mass_kg * sim.model.robot.gravity_mps2;
        let mut full = ForceSolver::new(&sim.model);
        let mut lean = ForceSolver::new(&sim.model);
        let mut legs = vec![LegForce::default(); n];
        all_instants(&sim, |kin| {
            for m in ForceModel::ALL {
                let f = full.solve(kin, m, &mut legs);
                let loads = lean.contact_loads(kin, m);
                for ((fc, l), kc) in f.contacts.iter().zip(&loads).zip(&kin.contacts) {
                    assert_eq!(fc.is_some(), l.is_some());
                    let (Some(c), Some(l), Some(kc)) = (fc, l, kc) else {
                        continue;
                    };
                    let leg = kc.leg;
                    let tol = 1e-12 * weight;
                    assert!((c.normal_n - l.normal_n).abs() <= tol, "{c:?} {l:?}");
                    let axial = legs[leg].axial_n.abs();
                    assert!((axial - l.axial_abs_n).abs() <= tol, "{axial} {l:?}");
                    if c.normal_n > 1e-3 * weight {
                        let mu_tol = 1e-12 * (1.0 + c.mu_required) * weight / c.normal_n;
                        assert!(
                            (c.mu_required - l.mu_required).abs() <= mu_tol,
                            "{c:?} {l:?}"
                        );
                    }
                    compared += 1;
                    differing += usize::from(c.normal_n != l.normal_n || axial != l.axial_abs_n);
                }
            }
        });
    }
    // Not vacuous: many instants, and the two computations are not the same arithmetic.
    assert!(compared > 5_000 && differing > 0, "{compared} {differing}");
}

#[test]
fn leg_mass_is_continuous_at_zero() {
    let base = paper_fast(0.0, 500.0);
    let tiny = paper_fast(1e-9, 500.0);
    let w = 5.0 * G;
    for m in ForceModel::ALL {
        let (a, b) = (analysis(&base, m), analysis(&tiny, m));
        for (i, (ra, rb)) in a.series.samples.iter().zip(&b.series.samples).enumerate() {
            for (x, y) in a.series.legs_at(i).iter().zip(b.series.legs_at(i)) {
                assert!((x.axial_n - y.axial_n).abs() < 1e-6 * w);
                assert!((x.torque_nm - y.torque_nm).abs() < 1e-6 * w);
            }
            for (x, y) in ra.contacts.iter().zip(&rb.contacts) {
                assert_eq!(x.is_some(), y.is_some());
                let (Some(x), Some(y)) = (x, y) else { continue };
                assert!((x.normal_n - y.normal_n).abs() < 1e-6 * w);
                assert!((x.tangential_n - y.tangential_n).abs() < 1e-6 * w);
            }
        }
    }
}

#[test]
fn free_massless_legs_carry_nothing_and_phase_two_is_consistent() {
    let sim = paper_fast(0.0, 1000.0);
    let an = analysis(&sim, ForceModel::MinNorm);
    let rho = sim.model.geometry.pivot_radius_m;
    for (i, row) in an.series.samples.iter().enumerate() {
        let contact_legs: Vec<u32> = row.contacts.iter().flatten().map(|c| c.leg).collect();
        for (k, lf) in an.series.legs_at(i).iter().enumerate() {
            if !contact_legs.contains(&(k as u32 + 1)) {
                assert_eq!(*lf, LegForce::default());
            }
        }
        assert!(row.residual_moment_nm.abs() < 1e-12 * 5.0 * G * rho);
    }
    assert!(an.phase2_motion_consistent);
    // With leg mass the simulation integrates the Phase II of the whole robot: no couple.
    let heavy_sim = paper_fast(0.3, 1000.0);
    let heavy = analysis(&heavy_sim, ForceModel::MinNorm);
    assert!(heavy.phase2_motion_consistent);
    assert!(heavy.run.phase2.max_residual_moment_nm.value < 1e-9);
    assert_eq!(heavy.run.phase1.max_residual_moment_nm.value, 0.0);
    // The closed-form (massless) Phase II of the same robot needs a couple, and the
    // analysis says so.
    let closed = diametral::simulation::solve_with_samples(&heavy_sim.model, &heavy_sim.params);
    let heavy = analyze_forces(&closed, &ForceConfig::default()).unwrap();
    assert!(!heavy.phase2_motion_consistent);
    assert!(heavy.run.phase2.max_residual_moment_nm.value > 1e-3);
}

fn scale(e: &CycleEnergy) -> f64 {
    e.phase1_work_j.abs()
        + e.braking_loss_j.abs()
        + e.touchdown_loss_j.unwrap_or(0.0).abs()
        + e.speed_jump_energy_j.unwrap_or(0.0).abs()
}

#[test]
fn energy_balance_closes() {
    let smooth = {
        let robot = Robot {
            core_inertia_kgm2: Some(0.0562),
            leg_length_m: 0.8,
            leg_mass_kg: 0.2,
            ..Robot::default()
        };
        let gait = Gait {
            theta0_deg: 72.0,
            profile: Profile::Smooth {
                start_rate_mps: 0.2,
                end_rate_mps: 0.4,
                duration_s: Some(0.1),
            },
            ..Gait::default()
        };
        build(robot, gait, 200.0, 4)
    };
    let rigid_impacts = {
        let robot = Robot {
            core_inertia_kgm2: Some(0.0562),
            ..Robot::default()
        };
        let gait = Gait {
            theta0_deg: 72.0,
            impact_model: ImpactModel::RigidBody,
            ..Gait::default()
        };
        build(robot, gait, 200.0, 3)
    };
    let cases = [
        paper_fast(0.0, 200.0),
        paper_fast(0.3, 200.0),
        // Near-massless legs: the Phase II work is ~1e-9 of the energy scale.
        paper_fast(1e-9, 200.0),
        design(3, 72.0, 0.15, 0.25, 0.0562, 0.0, 200.0),
        design(4, 75.0, 0.1, 0.3, 0.03, 0.2, 200.0),
        design(2, 60.0, 0.1, 0.3, 0.03, 0.1, 200.0),
        smooth,
        rigid_impacts,
    ];
    for sim in &cases {
        let mr = sim.model.robot.leg_mass_kg;
        for model in [ForceModel::MinNorm, ForceModel::MinFriction] {
            let t = analysis(sim, model).energy;
            assert_eq!(t.cycles.len(), sim.spans.len());
            for (e, rec) in t.cycles.iter().zip(&sim.cycles) {
                let s = scale(e);
                assert!(
                    e.balance_residual_j.abs() <= 1e-9 * s,
                    "balance {:e} of {s}",
                    e.balance_residual_j
                );
                assert!(
                    (e.phase1_work_j - e.phase1_energy_change_j).abs()
                        <= 1e-9 * e.phase1_work_j.abs()
                );
                let sum: f64 = e.phase1_work_by_leg_j.iter().sum();
                assert!((sum - e.phase1_work_j).abs() <= 1e-12 * s);
                // Phase II: the legs' and the residual couple's work is the energy change.
                let d2 = e.phase2_end.total_j - e.phase2_start.total_j;
                assert!(
                    (d2 - e.phase2_work_j - e.phase2_residual_work_j).abs() <= 1e-9 * s,
                    "Phase II {d2:e}"
                );
                if mr == 0.0 {
                    assert_eq!(e.phase2_work_j, 0.0);
                    assert!(d2.abs() <= 1e-12 * s);
                    // Impact losses and the jump agree with the library's impacts.
                    assert!((e.braking_loss_j - rec.braking_loss_j).abs() <= 1e-9 * s);
                    if let Some(l) = rec.touchdown_loss_j {
                        assert!((e.touchdown_loss_j.unwrap() - l).abs() <= 1e-9 * s);
                        assert!(
                            (e.speed_jump_energy_j.unwrap() - rec.speed_jump_energy_j.unwrap())
                                .abs()
                                <= 1e-9 * s
                        );
                        let imp = rec.speed_jump_impulse_ns.unwrap();
                        assert!(
                            (e.speed_jump_impulse_ns.unwrap() - imp).abs() <= 1e-9 * (1.0 + imp)
                        );
                        let ang = rec.speed_jump_angular_impulse_nms.unwrap();
                        assert!(
                            (e.speed_jump_angular_impulse_nms.unwrap() - ang).abs()
                                <= 1e-9 * (1.0 + ang)
                        );
                    }
                }
                if rec.phase2_end_s.is_some() {
                    let cot = e.cost_of_transport.unwrap();
                    let expect = e.input_j / (t.weight_n * sim.model.geometry.step_length_m);
                    assert!((cot - expect).abs() <= 1e-12 * expect.abs());
                } else {
                    assert!(e.cost_of_transport.is_none() && e.touchdown_loss_j.is_none());
                }
            }
        }
    }
}

/// The energy table is continuous in the leg mass: at M_r = 1e-9 kg (found by the fuzz
/// run, where the adaptive quadrature used to refine the tiny Phase II work through its
/// own rounding noise up to the panel budget, ~1 s per table) every cycle's work and
/// losses equal the massless table's to 1e-7 of the energy scale M g L.
#[test]
fn energy_table_is_continuous_at_vanishing_leg_mass() {
    let (a, b) = (paper_fast(0.0, 200.0), paper_fast(1e-9, 200.0));
    for model in [ForceModel::MinNorm, ForceModel::MinFriction] {
        let (ta, tb) = (analysis(&a, model).energy, analysis(&b, model).energy);
        let s = ta.weight_n * a.model.robot.leg_length_m;
        assert_eq!(ta.cycles.len(), tb.cycles.len());
        for (x, y) in ta.cycles.iter().zip(&tb.cycles) {
            for (what, u, v) in [
                ("phase1_work_j", x.phase1_work_j, y.phase1_work_j),
                ("phase2_work_j", x.phase2_work_j, y.phase2_work_j),
                ("braking_loss_j", x.braking_loss_j, y.braking_loss_j),
                ("input_j", x.input_j, y.input_j),
            ] {
                assert!((u - v).abs() <= 1e-7 * s, "{what}: {u:e} vs {v:e}");
            }
        }
    }
}

#[test]
fn particle_work_misses_exactly_the_spin_energy() {
    let sim = paper_fast(0.0, 200.0);
    let t = analysis(&sim, ForceModel::Particle).energy;
    let p1 = &sim.model.phase_one;
    let (ws, we) = (
        p1.state(0.0).theta_rate,
        p1.state(p1.duration_s()).theta_rate,
    );
    let spin = 0.5 * sim.model.mass.inertia_kgm2 * (we * we - ws * ws);
    for e in &t.cycles {
        assert!(
            (e.balance_residual_j + spin).abs() <= 1e-9 * scale(e),
            "{} vs {}",
            e.balance_residual_j,
            -spin
        );
    }
}

#[test]
fn checks_margins_and_limits() {
    let sim = design(3, 72.0, 0.15, 0.25, 0.0562, 0.0, 500.0);
    let base = analysis(&sim, ForceModel::MinFriction);
    let names: Vec<&str> = base.checks.iter().map(|c| c.name()).collect();
    assert_eq!(names, ["normal_force", "friction"]);
    for c in &base.checks {
        assert_eq!(c.ok, c.margin >= 0.0, "{c:?}");
        assert!(c.worst_time_s.is_some());
    }
    let fmax = base.run.all.max_actuator_force_n.value;
    let vmax = base.run.all.max_actuator_speed_mps.value;
    assert!(fmax > 0.0 && vmax > 0.0);
    for (f, v, ok) in [
        (fmax * 1.01, vmax * 1.01, true),
        (fmax * 0.99, vmax * 0.99, false),
    ] {
        let an = analyze_forces(
            &sim,
            &ForceConfig {
                model: ForceModel::MinFriction,
                max_actuator_force_n: Some(f),
                max_actuator_speed_mps: Some(v),
            },
        )
        .unwrap();
        let lim: Vec<&Check> = an
            .checks
            .iter()
            .filter(|c| c.name().starts_with("actuator_"))
            .collect();
        assert_eq!(lim.len(), 2);
        for c in lim {
            assert_eq!(c.ok, ok, "{c:?}");
            assert_eq!(c.ok, c.margin >= 0.0);
        }
    }
    // The models table: every model once, the chosen one flagged; the rigid ones share the
    // normal forces, and min_friction needs the least friction of the two.
    assert_eq!(base.models.len(), 3);
    assert_eq!(base.models.iter().filter(|m| m.chosen).count(), 1);
    let get = |m: ForceModel| base.models.iter().find(|x| x.model == m).unwrap();
    let (mn, mf) = (get(ForceModel::MinNorm), get(ForceModel::MinFriction));
    assert!((mn.min_normal_force_n.value - mf.min_normal_force_n.value).abs() < 1e-9);
    assert!(mf.max_mu_required.value <= mn.max_mu_required.value + 1e-12);
    let nc = base
        .checks
        .iter()
        .find(|c| c.name() == "normal_force")
        .unwrap();
    assert_eq!(nc.margin, mf.min_normal_force_n.value);
    // Per-cycle peaks merge into the run peaks.
    let worst_cycle = base
        .cycles
        .iter()
        .map(|c| c.cycle.max_actuator_force_n.value)
        .fold(0.0, f64::max);
    assert_eq!(worst_cycle, fmax);
    for c in &base.cycles {
        assert!(c.cycle.max_mu_required.value >= c.phase1.max_mu_required.value);
        assert!(c.cycle.min_normal_force_n.value <= c.phase2.min_normal_force_n.value);
    }
    // Bad limits are rejected with the field name.
    let err = analyze_forces(
        &sim,
        &ForceConfig {
            max_actuator_force_n: Some(-1.0),
            ..ForceConfig::default()
        },
    )
    .unwrap_err();
    assert_eq!(err.field, "forces.max_actuator_force_n");
}

#[test]
fn lift_off_is_reported() {
    // paper-sim1 at 0.3 m/s: the front leg unloads at the end of Phase I.
    let sim = paper_fast(0.0, 1000.0);
    let an = analysis(&sim, ForceModel::MinNorm);
    let nc = an
        .checks
        .iter()
        .find(|c| c.name() == "normal_force")
        .unwrap();
    assert!(!nc.ok && nc.margin < 0.0);
    let t = nc.worst_time_s.unwrap();
    assert!(
        (t - sim.spans[0].t1e).abs() < 1e-9,
        "worst at braking, got {t}"
    );
    assert!(an.run.phase1.nonpositive_normal_instants > 0);
}

#[test]
fn rows_match_samples_and_columns() {
    let sim = design(4, 75.0, 0.1, 0.3, 0.03, 0.2, 300.0);
    let an = analysis(&sim, ForceModel::MinNorm);
    let series = &an.series;
    assert_eq!(series.samples.len(), sim.samples.len());
    assert_eq!(series.leg_forces.len(), sim.samples.len() * 4);
    let cols = series.columns();
    assert_eq!(cols[0], "t_s");
    assert_eq!(cols[1], "leg1_force_N");
    assert_eq!(cols[5], "contact1_tangential_N");
    assert_eq!(cols[10], "contact2_mu_required");
    let mut row = Vec::new();
    for (i, s) in sim.samples.iter().enumerate() {
        series.row(i, &mut row);
        assert_eq!(row.len(), cols.len());
        assert_eq!(row[0], Some(s.t_s));
        assert_eq!(series.samples[i].mode, s.mode);
        assert_eq!(row[5].is_some(), s.mode == Mode::PhaseOne);
        // Contact-to-leg mapping: contact 1 is end (cycle mod 2N) + 1, contact 2 the next.
        let c2 = series.samples[i].contacts[1].unwrap();
        assert_eq!(c2.end, (s.cycle + 1) % 8 + 1);
        assert_eq!(c2.leg, (c2.end - 1) % 4 + 1);
        // leg{k}_force_N carries the contact's compression with the reference-end sign.
        let sign = if c2.end <= 4 { 1.0 } else { -1.0 };
        assert!(
            (series.legs_at(i)[c2.leg as usize - 1].axial_n - sign * c2.compression_n).abs()
                < 1e-12
        );
    }
    // The same series from force_series.
    assert_eq!(force_series(&sim, ForceModel::MinNorm), an.series);
}

#[test]
fn config_and_model_names() {
    for (s, m) in [
        ("particle", ForceModel::Particle),
        ("min-norm", ForceModel::MinNorm),
        ("min_norm", ForceModel::MinNorm),
        ("min-friction", ForceModel::MinFriction),
        ("MIN_FRICTION", ForceModel::MinFriction),
    ] {
        assert_eq!(s.parse::<ForceModel>().unwrap(), m);
        assert_eq!(m.name().parse::<ForceModel>().unwrap(), m);
    }
    assert!("pseudo".parse::<ForceModel>().is_err());
    assert_eq!(ForceModel::default(), ForceModel::MinNorm);
    let c: ForceConfig =
        serde_json::from_str(r#"{"model": "min_friction", "max_actuator_force_n": 50}"#).unwrap();
    assert_eq!(c.model, ForceModel::MinFriction);
    assert_eq!(c.max_actuator_force_n, Some(50.0));
    assert_eq!(c.max_actuator_speed_mps, None);
    let d: ForceConfig = serde_json::from_str("{}").unwrap();
    assert_eq!(d, ForceConfig::default());
    assert!(serde_json::from_str::<ForceConfig>(r#"{"modle": "particle"}"#).is_err());
    // The analysis serialises (the summary), without the per-sample series.
    let sim = paper_fast(0.1, 100.0);
    let an = analysis(&sim, ForceModel::MinNorm);
    let json = serde_json::to_string(&an).unwrap();
    assert!(json.contains("\"energy\"") && !json.contains("\"series\""));
    let back: ForceAnalysis = serde_json::from_str(&json).unwrap();
    assert_eq!(back.checks.len(), an.checks.len());
    assert_eq!(back.energy.cycles.len(), an.energy.cycles.len());
    assert_eq!(back.config, an.config);
}

#[test]
fn not_started_gives_empty_analysis() {
    let robot = Robot::default();
    let gait = Gait {
        theta0_deg: 85.0,
        ..Gait::default()
    };
    let sim = build(robot, gait, 100.0, 1);
    assert_eq!(sim.outcome.status, Status::NotStarted);
    let an = analysis(&sim, ForceModel::MinNorm);
    assert!(an.series.samples.is_empty() && an.checks.is_empty() && an.energy.cycles.is_empty());
}

fn random_design() -> impl Strategy<Value = (u32, f64, f64, f64, f64, f64, bool)> {
    (
        2u32..=6,
        0.02f64..0.98,
        0.1f64..0.25,
        0.1f64..0.6,
        0.0f64..0.1,
        0.0f64..0.5,
        any::<bool>(),
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn random_designs((n, s, r10, rate, ic, mr, massless) in random_design()) {
        let (lo, hi) = theta0_range_deg(n);
        let theta0 = lo + 0.5 + s * (hi - lo - 1.0);
        let mr = if massless { 0.0 } else { mr };
        let geo = Geometry::from_parts(n, 0.15, theta0.to_radians(), r10);
        let robot = Robot {
            legs: n,
            core_inertia_kgm2: Some(ic),
            leg_mass_kg: mr,
            leg_length_m: 0.3 + geo.max_extension_m + 0.05,
            ..Robot::default()
        };
        let gait = Gait { theta0_deg: theta0, r10_m: r10, profile: Profile::ConstantRate { rate_mps: rate }, ..Gait::default() };
        let sim = build(robot, gait, 200.0, 2);
        prop_assume!(sim.outcome.status != Status::NotStarted);
        check_min_friction(&sim, 2_000);
        let an = analysis(&sim, ForceModel::MinNorm);
        for e in &an.energy.cycles {
            prop_assert!(e.balance_residual_j.abs() <= 1e-9 * scale(e), "balance {:e}", e.balance_residual_j);
        }
        let w = (sim.model.robot.core_mass_kg + n as f64 * mr) * G;
        if mr == 0.0 {
            prop_assert!(an.run.phase2.max_residual_moment_nm.value <= 1e-10 * w * sim.model.geometry.pivot_radius_m);
        }
        for c in &an.checks {
            prop_assert_eq!(c.ok, c.margin >= 0.0);
        }
    }
}
