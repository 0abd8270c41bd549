//! Periodic gaits: the fixed point of the return map, confirmed over 50 simulated cycles.
mod common;

use common::*;
use diametral::motion::body::Mode;
use diametral::motion::run::Sample;
use diametral::periodic::{periodic_gait, return_map};
use diametral::*;

fn long_legs() -> Robot {
    Robot {
        leg_length_m: 1.0,
        ..paper_robot()
    }
}

#[test]
fn periodic_gait_repeats_for_50_cycles_without_jumps() {
    for model in [ImpactModel::Paper, ImpactModel::RigidBody] {
        for theta0 in [66.0, 70.0, 75.0, 85.0] {
            let mut g = gait(theta0, 0.25);
            g.impact_model = model;
            let p = periodic_gait(&long_legs(), &g, 0.2).unwrap();
            // the fixed point of the return map
            let next = return_map(&long_legs(), &p.gait, p.end_rate_mps, p.start_rate_mps).unwrap();
            assert!(
                (next - p.start_rate_mps).abs() < 1e-12 * p.start_rate_mps,
                "{next} vs {}",
                p.start_rate_mps
            );
            assert!(p.return_map_derivative.abs() < 1e-6);
            let m = Model::new(&long_legs(), &p.gait).unwrap();
            let sim = simulate(
                &m,
                &SimulationParams {
                    cycles: 50,
                    sample_rate_hz: 0.0,
                    ..SimulationParams::default()
                },
            )
            .unwrap();
            assert_eq!(sim.outcome.status, Status::Completed, "theta0 = {theta0}");
            let first = &sim.cycles[0];
            let period = first.phase2_end_s.unwrap() - first.phase1_start_s;
            for c in &sim.cycles {
                assert!(
                    c.touchdown_speed_jump_mps.unwrap().abs() < 1e-9,
                    "jump {:?}",
                    c.touchdown_speed_jump_mps
                );
                let pc = c.phase2_end_s.unwrap() - c.phase1_start_s;
                assert!((pc - period).abs() < 1e-9);
                assert!((c.speed_before_braking_mps - first.speed_before_braking_mps).abs() < 1e-9);
            }
            // the apex margin: kinetic energy after braking is (1 + X) times the barrier
            let rho = 0.3;
            let j = 0.0562 + 5.0 * rho * rho;
            let w = first.speed_after_braking_mps / rho;
            let barrier = 5.0 * 9.81 * rho * (1.0 - theta0.to_radians().sin());
            assert!((0.5 * j * w * w / barrier - 1.2).abs() < 1e-9);
            // energy per cycle: the work in equals the two impact losses
            let losses = p.braking_loss_j + p.touchdown_loss_j;
            assert!((p.work_per_cycle_j - losses).abs() < 1e-9 * losses);
        }
    }
}

/// The metric <a, b>_M of the whole robot's kinetic energy, from body velocities computed
/// here from two sample rows at the same configuration (`a`, `b`): the core (M_d, I_c) and
/// every leg as a uniform rod (M_r, M_r L^2/12) spinning with the core, its centre at
/// C + (p + r - L/2) u, u the direction of its reference end (end 1 along the core angle,
/// end k + 1 a further k 180/N deg). `slide_a[k]`, `slide_b[k]`: leg k's slide rate in each.
fn metric(
    robot: &Robot,
    a: &Sample,
    b: &Sample,
    prot: &[f64],
    slide_a: &[f64],
    slide_b: &[f64],
) -> f64 {
    let n = robot.legs as usize;
    let phi = std::f64::consts::PI / n as f64;
    let md = robot.core_mass_kg;
    let ic = robot.core_inertia_kgm2.unwrap();
    let mr = robot.leg_mass_kg;
    let jr = mr * robot.leg_length_m * robot.leg_length_m / 12.0;
    let mut m = md * a.velocity.dot(b.velocity) + (ic + n as f64 * jr) * a.core_spin * b.core_spin;
    for k in 0..n {
        let u = Vec2::polar(a.core_angle_rad + k as f64 * phi);
        let d = prot[k] + robot.core_radius_m - 0.5 * robot.leg_length_m;
        let va = a.velocity + u.perp() * (d * a.core_spin) + u * slide_a[k];
        let vb = b.velocity + u.perp() * (d * b.core_spin) + u * slide_b[k];
        m += mr * va.dot(vb);
    }
    m
}

/// Slide rate of leg `leg`'s reference end when its end `end` (0-based) rests on the ground:
/// the end's velocity C-dot + q-dot u + (r + q) omega perp(u) is zero, so q-dot = -C-dot . u.
fn contact_slide(robot: &Robot, s: &Sample, end: u32) -> f64 {
    let n = robot.legs;
    let phi = std::f64::consts::PI / f64::from(n);
    let u = Vec2::polar(s.core_angle_rad + f64::from(end) * phi);
    let q_dot = -s.velocity.dot(u);
    if end < n { q_dot } else { -q_dot }
}

/// With leg mass the periodic gait is the periodic orbit of the whole robot: in the middle of
/// a long simulated run (away from the first and last cycles, where legs that have not
/// landed or will not land hold) the Phase I starts exactly in the state the touchdown
/// impact leaves. Checked from simulate's samples alone at each middle touchdown: for
/// `rigid_body` the profile's start state v+ minus the state before v- does no work on the
/// new mode's motion (v+ without the free legs' slides), in the whole robot's metric
/// computed here; for `paper` |v_C+| = cos(theta0 + phi - 90) |v_C-| (Eq. 4). Also simulate's
/// own speed jump, the apex margin (least beta-dot over Phase II = sqrt(X) times the
/// massless barrier rate, from the samples) and the energy per cycle.
#[test]
fn periodic_gait_with_leg_mass_starts_at_what_the_touchdown_leaves() {
    let x = 0.2;
    for (mr, theta0) in [(1.0, 70.0), (0.5, 75.0)] {
        for model in [ImpactModel::RigidBody, ImpactModel::Paper] {
            let robot = Robot {
                leg_mass_kg: mr,
                ..long_legs()
            };
            let mut g = gait(theta0, 0.25);
            g.impact_model = model;
            let p = periodic_gait(&robot, &g, x).unwrap();
            // With `rigid_body` impacts the massless design would jump on this robot: the
            // legs' inertia changes the impact maps. (With `paper` impacts it would not:
            // Eq. (4) ignores the legs, and the steady Phase II is symmetric in time, the
            // lifted leg's plan the mirror image of the landing leg's, so beta-dot returns
            // to its braking value; only the apex margin moves the end rate.)
            let massless = periodic_gait(&long_legs(), &g, x).unwrap();
            let ml = simulate(
                &Model::new(&robot, &massless.gait).unwrap(),
                &SimulationParams {
                    cycles: 9,
                    sample_rate_hz: 0.0,
                    ..SimulationParams::default()
                },
            )
            .unwrap();
            let jump = ml.cycles[4].touchdown_speed_jump_mps.unwrap();
            if model == ImpactModel::RigidBody {
                assert!(
                    jump.abs() > 1e-3,
                    "massless design on {mr} kg legs: jump {jump}"
                );
            }
            let m = Model::new(&robot, &p.gait).unwrap();
            let k = 27;
            let sim = simulate(
                &m,
                &SimulationParams {
                    cycles: k,
                    sample_rate_hz: 2000.0,
                    ..SimulationParams::default()
                },
            )
            .unwrap();
            assert_eq!(sim.outcome.status, Status::Completed);
            let motion = &sim.motion;
            let samples = &motion.samples;
            let n = robot.legs;
            let phi = std::f64::consts::PI / f64::from(n);
            let rho = robot.core_radius_m + 0.15;
            let ic = 0.0562;
            let w_star = (2.0 * 5.0 * 9.81 * rho * (1.0 - theta0.to_radians().sin())
                / (ic + 5.0 * rho * rho))
                .sqrt();
            for c in 12..15u32 {
                let rec = &sim.cycles[c as usize];
                assert!(
                    rec.touchdown_speed_jump_mps.unwrap().abs() < 1e-9,
                    "mr {mr} {model:?} cycle {c}: jump {:?}",
                    rec.touchdown_speed_jump_mps
                );
                let i = samples
                    .iter()
                    .rposition(|s| s.cycle == c && s.mode == Mode::PhaseTwo)
                    .unwrap();
                let j = i + 1;
                let (before, after) = (&samples[i], &samples[j]);
                assert_eq!(after.mode, Mode::PhaseOne);
                assert_eq!(after.cycle, c + 1);
                assert_eq!(before.t_s, after.t_s);
                let prot = motion.legs_at(i).to_vec();
                for (a, b) in prot.iter().zip(motion.legs_at(j)) {
                    assert!((a - b).abs() < 1e-12, "protrusions jump");
                }
                match model {
                    ImpactModel::Paper => {
                        let factor =
                            (theta0.to_radians() + phi - std::f64::consts::FRAC_PI_2).cos();
                        let ratio = after.velocity.norm() / before.velocity.norm();
                        assert!((ratio - factor).abs() < 1e-9, "{ratio} vs {factor}");
                    }
                    ImpactModel::RigidBody => {
                        // Slides: the contact legs' from their ends resting on the ground after
                        // (the pivot's before, too); the landing leg's move ends at rest; the
                        // free legs' slides are left out of both (they are the same on both
                        // sides and not part of the new mode's motion).
                        let [rear, front] = touchdown_ends(c, n);
                        let mut mode_after = vec![0.0; n as usize];
                        mode_after[(rear % n) as usize] = contact_slide(&robot, after, rear);
                        mode_after[(front % n) as usize] = contact_slide(&robot, after, front);
                        let mut diff = mode_after.clone();
                        diff[(rear % n) as usize] -= contact_slide(&robot, before, rear);
                        let mut dv = *after;
                        dv.velocity = after.velocity - before.velocity;
                        dv.core_spin = after.core_spin - before.core_spin;
                        let work = metric(&robot, after, &dv, &prot, &mode_after, &diff);
                        let norm = metric(&robot, after, after, &prot, &mode_after, &mode_after);
                        assert!(
                            work.abs() < 1e-9 * norm,
                            "mr {mr} cycle {c}: <J, v+ - v-> = {work} (|J|^2 {norm})"
                        );
                    }
                }
                // The apex margin: the least beta-dot of the Phase II, sampled at 2 kHz.
                let least = samples
                    .iter()
                    .filter(|s| s.cycle == c && s.mode == Mode::PhaseTwo)
                    .map(|s| s.beta_rate)
                    .fold(f64::INFINITY, f64::min);
                let want = x.sqrt() * w_star;
                assert!(
                    least >= want - 1e-9 && least < want + 1e-5,
                    "{least} vs {want}"
                );
            }
            // Energy per cycle: the actuators' work (Phase I and the free legs in Phase II)
            // is what the two impacts lose.
            let losses = p.braking_loss_j + p.touchdown_loss_j;
            assert!((p.work_per_cycle_j - losses).abs() < 1e-8 * losses);
            // The fixed point of the return map (on the steady cycle).
            let next = return_map(&robot, &p.gait, p.end_rate_mps, p.start_rate_mps).unwrap();
            assert!((next - p.start_rate_mps).abs() < 1e-9 * p.start_rate_mps);
        }
    }
}

/// The ends (0-based, modulo 2N) in contact after the touchdown that ends cycle `c`: the old
/// pivot (end c + 1) becomes the rear contact, the landing end (c + 2) the front.
fn touchdown_ends(c: u32, n: u32) -> [u32; 2] {
    [(c + 1) % (2 * n), (c + 2) % (2 * n)]
}
