//! Contact impulses at braking and touchdown against two computations made here:
//!
//! * the constraint-Jacobian (KKT) form of the plastic impact: generalised coordinates
//!   q = (C_z, C_y, psi), one velocity constraint per staying contact end (end velocity = 0,
//!   with the leg rates the new mode prescribes), M (q-dot+ - q-dot-) = J^T lambda, solved
//!   by linear algebra for the post-impact state and the impulses together (nothing of the
//!   library's Phase I kinematics or momentum bookkeeping is used, only the pose and the leg
//!   rates);
//! * a regularised compliant-contact simulation of the impulsive instant: very stiff,
//!   heavily damped bilateral springs at the contact ends, integrated by RK4 through the
//!   transition, whose integrated forces converge to the rigid impulses.
//!
//! And the verdicts the issue asks for: `four-legs` at 0.145 m/s fails the touchdown check
//! at its rear contact (MuJoCo measured about -0.6 N s there); the feasible example stays
//! feasible.
#![allow(clippy::needless_range_loop)] // linear algebra written with explicit indices
mod common;

use common::*;
use diametral::forces::{ForceConfig, ForceModel, simulate_with_forces};
use diametral::impulses::*;
use diametral::*;
use proptest::prelude::*;

/// Solves the dense system `a x = b` by Gaussian elimination with partial pivoting.
#[allow(clippy::needless_range_loop)] // the textbook index form of the elimination
fn solve<const K: usize>(mut a: [[f64; K]; K], mut b: [f64; K]) -> [f64; K] {
    for col in 0..K {
        let p = (col..K)
            .max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))
            .unwrap();
        a.swap(col, p);
        b.swap(col, p);
        for row in col + 1..K {
            let f = a[row][col] / a[col][col];
            for k in col..K {
                a[row][k] -= f * a[col][k];
            }
            b[row] -= f * b[col];
        }
    }
    let mut x = [0.0; K];
    for row in (0..K).rev() {
        let s: f64 = (row + 1..K).map(|k| a[row][k] * x[k]).sum();
        x[row] = (b[row] - s) / a[row][row];
    }
    x
}

/// A contact end for the KKT form: its position relative to C and the rate at which its
/// leg extends along C -> end after the transition.
struct End {
    d: Vec2,
    rate: f64,
}

/// Rows of the end-velocity constraint: v + omega perp(d) + rate u = 0, per component.
fn rows(e: &End) -> ([[f64; 3]; 2], [f64; 2]) {
    let u = e.d * (1.0 / e.d.norm());
    // perp(d) = (-d_y, d_z)
    (
        [[1.0, 0.0, -e.d.y], [0.0, 1.0, e.d.z]],
        [-e.rate * u.z, -e.rate * u.y],
    )
}

/// KKT solution with one staying contact: [M -J^T; J 0] [q-dot+; lambda] = [M q-dot-; b].
fn kkt_one(m: f64, ic: f64, before: [f64; 3], e: &End) -> ([f64; 3], [f64; 2]) {
    let (j, b) = rows(e);
    let mass = [m, m, ic];
    let mut a = [[0.0; 5]; 5];
    let mut rhs = [0.0; 5];
    for i in 0..3 {
        a[i][i] = mass[i];
        rhs[i] = mass[i] * before[i];
        for k in 0..2 {
            a[i][3 + k] = -j[k][i];
            a[3 + k][i] = j[k][i];
        }
    }
    rhs[3] = b[0];
    rhs[4] = b[1];
    let x = solve(a, rhs);
    ([x[0], x[1], x[2]], [x[3], x[4]])
}

/// KKT solution with two staying contacts: four consistent constraints fix q-dot+ (least
/// squares, J^T J q = J^T b, exact when consistent); the impulses are the minimum-norm
/// solution of J^T lambda = M (q-dot+ - q-dot-) (the normal ones do not depend on that
/// choice).
fn kkt_two(m: f64, ic: f64, before: [f64; 3], e: [&End; 2]) -> ([f64; 3], [f64; 4], f64) {
    let mut j = [[0.0; 3]; 4];
    let mut b = [0.0; 4];
    for (k, end) in e.iter().enumerate() {
        let (jr, br) = rows(end);
        j[2 * k] = jr[0];
        j[2 * k + 1] = jr[1];
        b[2 * k] = br[0];
        b[2 * k + 1] = br[1];
    }
    let mut jtj = [[0.0; 3]; 3];
    let mut jtb = [0.0; 3];
    for r in 0..3 {
        for c in 0..3 {
            jtj[r][c] = (0..4).map(|k| j[k][r] * j[k][c]).sum();
        }
        jtb[r] = (0..4).map(|k| j[k][r] * b[k]).sum();
    }
    let q = solve(jtj, jtb);
    let consistency: f64 = (0..4)
        .map(|k| ((0..3).map(|c| j[k][c] * q[c]).sum::<f64>() - b[k]).abs())
        .fold(0.0, f64::max);
    let mass = [m, m, ic];
    let f: [f64; 3] = std::array::from_fn(|i| mass[i] * (q[i] - before[i]));
    let y = solve(jtj, f);
    let lambda: [f64; 4] = std::array::from_fn(|k| (0..3).map(|c| j[k][c] * y[c]).sum());
    (q, lambda, consistency)
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
}

fn arb_model() -> impl Strategy<Value = Model> {
    (
        2u32..=8,
        0.05f64..0.95,
        0.05f64..0.3,
        0.1f64..1.0,
        0.05f64..2.0,
        0.1f64..3.0,
        any::<bool>(),
    )
        .prop_map(|(n, frac, r, r10f, rate, inertia_scale, rigid)| {
            let (lo, hi) = theta0_range_deg(n);
            let robot = Robot {
                legs: n,
                core_radius_m: r,
                leg_length_m: 20.0,
                core_inertia_kgm2: Some(inertia_scale * 5.0 * r * r),
                ..Robot::default()
            };
            let gait = Gait {
                theta0_deg: lo + (hi - lo) * frac,
                r10_m: r * r10f,
                profile: Profile::ConstantRate { rate_mps: rate },
                impact_model: if rigid {
                    ImpactModel::RigidBody
                } else {
                    ImpactModel::Paper
                },
            };
            Model::new(&robot, &gait).unwrap()
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

    /// Braking: the KKT form with only the pivot Q pinned (legs locked) gives the braking
    /// map's post-impact motion and the library's impulse at Q, for both impact models.
    #[test]
    fn braking_matches_the_constraint_jacobian_form(m in arb_model()) {
        let p1 = &m.phase_one;
        let end = p1.state(p1.duration_s());
        let q = Vec2::new(m.geometry.step_length_m, 0.0);
        let before = [end.velocity.z, end.velocity.y, end.theta_rate];
        let pivot = End { d: q - end.center, rate: 0.0 };
        let (after, lambda) = kkt_one(m.mass.mass_kg, m.mass.inertia_kgm2, before, &pivot);
        let imp = braking(m.gait.impact_model, p1, &end, m.mass);
        let lib = braking_impulses(&m, &end, imp.rate_after);
        prop_assert!(close(after[2], -imp.rate_after, 1e-10), "{after:?} {}", imp.rate_after);
        prop_assert!(close(lambda[0], lib.front.tangential_ns, 1e-10), "{lambda:?} {lib:?}");
        prop_assert!(close(lambda[1], lib.front.normal_ns, 1e-10), "{lambda:?} {lib:?}");
        prop_assert!(lib.residual_nms.abs() < 1e-10 * (1.0 + lib.linear_ns.norm()));
        prop_assert!(lib.rear.is_none());
    }

    /// Touchdown with the jump to the profile: the KKT form with both ends pinned and the
    /// legs moving at the profile's start rates gives the profile's start state (so the
    /// plastic impact and the jump are one impulsive event) and the library's normal
    /// impulses and total tangential impulse.
    #[test]
    fn touchdown_matches_the_constraint_jacobian_form(m in arb_model(), w in 0.1f64..6.0) {
        let g = m.geometry;
        let p1 = &m.phase_one;
        let start = p1.state(0.0);
        // Just before: rotation about the old pivot P = origin, spin -w.
        let c = Vec2::polar(g.theta0_rad) * g.pivot_radius_m;
        let v = Vec2::new(-c.y, c.z) * (-w);
        let before = [v.z, v.y, -w];
        let rear = End { d: Vec2::new(0.0, 0.0) - c, rate: start.r1_rate };
        let front = End { d: Vec2::new(g.step_length_m, 0.0) - c, rate: start.r2_rate };
        let (after, lambda, consistency) =
            kkt_two(m.mass.mass_kg, m.mass.inertia_kgm2, before, [&rear, &front]);
        prop_assert!(consistency < 1e-10 * (1.0 + start.velocity.norm()), "{consistency}");
        prop_assert!(close(after[0], start.velocity.z, 1e-9));
        prop_assert!(close(after[1], start.velocity.y, 1e-9));
        prop_assert!(close(after[2], start.theta_rate, 1e-9));
        let lib = touchdown_impulses(&m, w, &start);
        let r = lib.rear.unwrap();
        prop_assert!(close(lambda[1], r.normal_ns, 1e-9), "{lambda:?} {lib:?}");
        prop_assert!(close(lambda[3], lib.front.normal_ns, 1e-9), "{lambda:?} {lib:?}");
        prop_assert!(close(lambda[0] + lambda[2], r.tangential_ns + lib.front.tangential_ns, 1e-9));
        prop_assert!(lib.residual_nms.abs() < 1e-10 * (1.0 + lib.linear_ns.norm()));
        // the least-friction split gives both contacts the same ratio when both push
        if r.normal_ns > 0.0 && lib.front.normal_ns > 0.0 {
            let ratio = lib.friction_ratio.unwrap();
            prop_assert!(close(r.tangential_ns.abs(), ratio * r.normal_ns, 1e-12));
            prop_assert!(close(lib.front.tangential_ns.abs(), ratio * lib.front.normal_ns, 1e-12));
        }
    }
}

/// A contact for the compliant simulation: ground anchor A, the end's direction offset
/// from the core angle, its distance |E - C| at the start and its leg's extension rate.
struct Spring {
    anchor: Vec2,
    offset: f64,
    dist0: f64,
    rate: f64,
}

/// Integrates the core (no gravity) with stiff bilateral spring-dampers at `springs` from
/// the state `(C, v, omega)` and returns the impulse (forward, upward) of each spring,
/// extrapolated from the windows `duration` and twice that.
fn compliant(
    mass: f64,
    inertia: f64,
    c0: Vec2,
    v0: Vec2,
    w0: f64,
    springs: &[Spring],
    duration: f64,
) -> Vec<Vec2> {
    // Once the impulsive transient has settled, the integral grows by the finite contact
    // forces of the new mode: I(T) = J + F T + O(T^2), so J = 2 I(T) - I(2T) + O(T^2).
    let a = integrate(mass, inertia, c0, v0, w0, springs, duration);
    let b = integrate(mass, inertia, c0, v0, w0, springs, 2.0 * duration);
    a.iter().zip(&b).map(|(&x, &y)| x * 2.0 - y).collect()
}

fn integrate(
    mass: f64,
    inertia: f64,
    c0: Vec2,
    v0: Vec2,
    w0: f64,
    springs: &[Spring],
    duration: f64,
) -> Vec<Vec2> {
    const K: f64 = 1e11;
    const D: f64 = 1e6;
    let n = springs.len();
    // state: z, y, psi, vz, vy, w, then (Iz, Iy) per spring
    let dim = 6 + 2 * n;
    let deriv = |t: f64, s: &[f64], out: &mut [f64]| {
        let c = Vec2::new(s[0], s[1]);
        let v = Vec2::new(s[3], s[4]);
        let (psi, w) = (s[2], s[5]);
        let mut force = Vec2::new(0.0, 0.0);
        let mut torque = 0.0;
        for (i, sp) in springs.iter().enumerate() {
            let u = Vec2::polar(psi + sp.offset);
            let d = u * (sp.dist0 + sp.rate * t);
            let e = c + d;
            let e_dot = v + d.perp() * w + u * sp.rate;
            let f = (e - sp.anchor) * (-K) - e_dot * D;
            force = force + f;
            torque += d.cross(f);
            out[6 + 2 * i] = f.z;
            out[7 + 2 * i] = f.y;
        }
        out[0] = v.z;
        out[1] = v.y;
        out[2] = w;
        out[3] = force.z / mass;
        out[4] = force.y / mass;
        out[5] = torque / inertia;
    };
    let mut s = vec![0.0; dim];
    s[0] = c0.z;
    s[1] = c0.y;
    s[3] = v0.z;
    s[4] = v0.y;
    s[5] = w0;
    let dt = 1e-8;
    let steps = (duration / dt).round() as usize;
    let (mut k1, mut k2, mut k3, mut k4, mut tmp) = (
        vec![0.0; dim],
        vec![0.0; dim],
        vec![0.0; dim],
        vec![0.0; dim],
        vec![0.0; dim],
    );
    for step in 0..steps {
        let t = step as f64 * dt;
        deriv(t, &s, &mut k1);
        for i in 0..dim {
            tmp[i] = s[i] + 0.5 * dt * k1[i];
        }
        deriv(t + 0.5 * dt, &tmp, &mut k2);
        for i in 0..dim {
            tmp[i] = s[i] + 0.5 * dt * k2[i];
        }
        deriv(t + 0.5 * dt, &tmp, &mut k3);
        for i in 0..dim {
            tmp[i] = s[i] + dt * k3[i];
        }
        deriv(t + dt, &tmp, &mut k4);
        for i in 0..dim {
            s[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
    (0..n)
        .map(|i| Vec2::new(s[6 + 2 * i], s[7 + 2 * i]))
        .collect()
}

fn four_legs(rate: f64) -> (Robot, Gait) {
    let mut robot = paper_robot();
    robot.legs = 4;
    (robot, gait(75.0, rate))
}

fn feasible_72() -> (Robot, Gait) {
    (paper_robot(), gait(72.0, 0.22))
}

/// The compliant-contact simulation of both transitions converges to the rigid impulses
/// (within 2e-3 N s: the slowest contact mode settles in about 0.2 ms; the finite forces
/// of the new mode are extrapolated out).
#[test]
fn compliant_contact_simulation_gives_the_rigid_impulses() {
    for (robot, gait) in [four_legs(0.145), feasible_72(), four_legs(0.3)] {
        let m = Model::new(&robot, &gait).unwrap();
        let g = m.geometry;
        let p1 = &m.phase_one;
        let (mass, ic) = (m.mass.mass_kg, m.mass.inertia_kgm2);
        let window = 3e-4;
        let tol = 2e-3;
        // Braking: the pivot Q pinned, legs locked, the rear end free.
        let end = p1.state(p1.duration_s());
        let imp = braking(m.gait.impact_model, p1, &end, m.mass);
        let lib = braking_impulses(&m, &end, imp.rate_after);
        let q = Vec2::new(g.step_length_m, 0.0);
        let d = q - end.center;
        let got = compliant(
            mass,
            ic,
            end.center,
            end.velocity,
            end.theta_rate,
            &[Spring {
                anchor: q,
                offset: d.y.atan2(d.z),
                dist0: d.norm(),
                rate: 0.0,
            }],
            window,
        );
        assert!(
            (got[0].y - lib.front.normal_ns).abs() < tol
                && (got[0].z - lib.front.tangential_ns).abs() < tol,
            "braking {got:?} {lib:?}"
        );
        // Touchdown: both ends pinned, the legs start at the profile's rates.
        let PhaseTwoEnd::Touchdown { beta_rate, .. } = m.phase_two(imp.rate_after).end else {
            panic!("{gait:?} stalls");
        };
        let start = p1.state(0.0);
        let lib = touchdown_impulses(&m, beta_rate, &start);
        let c = Vec2::polar(g.theta0_rad) * g.pivot_radius_m;
        let spring = |anchor: Vec2, rate: f64| {
            let d = anchor - c;
            Spring {
                anchor,
                offset: d.y.atan2(d.z),
                dist0: d.norm(),
                rate,
            }
        };
        let got = compliant(
            mass,
            ic,
            c,
            c.perp() * (-beta_rate),
            -beta_rate,
            &[
                spring(Vec2::new(0.0, 0.0), start.r1_rate),
                spring(q, start.r2_rate),
            ],
            window,
        );
        let r = lib.rear.unwrap();
        assert!(
            (got[0].y - r.normal_ns).abs() < tol && (got[1].y - lib.front.normal_ns).abs() < tol,
            "touchdown {got:?} {lib:?}"
        );
        assert!(((got[0].z + got[1].z) - lib.linear_ns.z).abs() < tol);
    }
}

fn check<'a>(sim: &'a Simulation, name: &str) -> &'a diametral::Check {
    sim.checks
        .iter()
        .find(|c| c.name() == name)
        .unwrap_or_else(|| panic!("no {name} in {:?}", sim.checks))
}

/// `four-legs` at 0.145 m/s passes every other check but its touchdown needs the ground to
/// pull at the rear contact: -0.609 N s (MuJoCo: about -0.6 N s).
#[test]
fn four_legs_at_0145_fails_the_touchdown_impulse_check() {
    let (robot, gait) = four_legs(0.145);
    let model = Model::new(&robot, &gait).unwrap();
    let forces = ForceConfig {
        model: ForceModel::Particle,
        ..ForceConfig::default()
    };
    let params = SimulationParams::default();
    let (sim, _) = simulate_with_forces(&model, &params, &forces).unwrap();
    let failed: Vec<&str> = sim
        .checks
        .iter()
        .filter(|c| !c.ok)
        .map(|c| c.name())
        .collect();
    assert_eq!(failed, [TOUCHDOWN_IMPULSE], "{:#?}", sim.checks);
    let c = check(&sim, TOUCHDOWN_IMPULSE);
    assert!((c.margin + 0.609).abs() < 0.005, "{c:?}");
    assert!(c.detail.contains("rear contact (end 2)"), "{}", c.detail);
    assert!(c.detail.contains("-0.60"), "{}", c.detail);
    assert!(c.detail.contains("cycle 0"), "{}", c.detail);
    assert_eq!(c.worst_time_s, sim.spans[0].t2e.into());
    // the summary-only evaluation (sweep, limits, periodic) reports the same
    let summary = evaluate_design(&robot, &gait, &params, &forces).unwrap();
    assert!(!summary.feasible);
    assert_eq!(summary.first_failed_check, Some(TOUCHDOWN_IMPULSE));
    assert_eq!(summary.first_failed_margin, Some(c.margin));
}

/// docs/examples/feasible-72.toml (theta0 = 72 deg, 0.22 m/s, min_norm forces) stays
/// feasible, with positive impulses at both contacts.
#[test]
fn feasible_72_passes_the_impulse_checks() {
    let (robot, gait) = feasible_72();
    let model = Model::new(&robot, &gait).unwrap();
    let params = SimulationParams::default();
    let (sim, _) = simulate_with_forces(&model, &params, &ForceConfig::default()).unwrap();
    assert!(sim.feasible(), "{:#?}", sim.checks);
    for name in [
        BRAKING_IMPULSE,
        BRAKING_IMPULSE_FRICTION,
        TOUCHDOWN_IMPULSE,
        TOUCHDOWN_IMPULSE_FRICTION,
    ] {
        let c = check(&sim, name);
        assert!(c.ok && c.margin > 0.0, "{c:?}");
    }
    // three cycles: three brakings and three touchdowns, every one the same
    let all = transition_impulses(&sim);
    assert_eq!(all.len(), 6);
    assert!(all.windows(2).all(|w| w[0].time_s < w[1].time_s));
}

/// A stalled run has its braking checked and no touchdown; a run that does not start has
/// no transition at all.
#[test]
fn only_transitions_that_happen_are_checked() {
    let sim = simulate(
        &Model::new(&paper_robot(), &gait(70.0, 0.25)).unwrap(),
        &SimulationParams::default(),
    )
    .unwrap();
    assert_eq!(sim.outcome.status, Status::Stalled);
    let all = transition_impulses(&sim);
    assert_eq!(all.len(), 1);
    assert_eq!(all[0].kind, TransitionKind::Braking);
    assert!(
        sim.checks
            .iter()
            .all(|c| !c.name().starts_with("touchdown_impulse"))
    );
    let sim = simulate(
        &Model::new(&paper_robot(), &gait(80.0, 0.25)).unwrap(),
        &SimulationParams::default(),
    )
    .unwrap();
    assert_eq!(sim.outcome.status, Status::NotStarted);
    assert!(transition_impulses(&sim).is_empty());
}
