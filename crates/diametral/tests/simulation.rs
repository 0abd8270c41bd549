//! The hybrid run: cycle geometry, event timing, the leg schedule and the paper presets.
mod common;

use common::*;
use diametral::simulation::{EventKind, Mode};
use diametral::*;
use proptest::prelude::*;

fn arb_run() -> impl Strategy<Value = (Robot, Gait)> {
    (
        2u32..=7,
        0.05f64..0.95,
        0.08f64..0.3,
        0.2f64..1.0,
        0.5f64..3.0,
        0.0f64..0.5,
        0usize..2,
    )
        .prop_map(|(n, frac, r, r10f, rate, pmin_f, model)| {
            let (lo, hi) = theta0_range_deg(n);
            let theta0 = lo + (hi - lo) * frac;
            let r10 = r * r10f;
            let g = Geometry::from_parts(n, r, theta0.to_radians(), r10);
            // leg long enough for the largest extension, with a least protrusion below r10
            let pmin = pmin_f * r10;
            let robot = Robot {
                legs: n,
                core_radius_m: r,
                leg_length_m: 2.0 * r + g.max_extension_m + pmin + 0.05,
                min_protrusion_m: pmin,
                core_inertia_kgm2: Some(0.5 * 5.0 * r * r),
                ..Robot::default()
            };
            let gait = Gait {
                theta0_deg: theta0,
                r10_m: r10,
                profile: Profile::ConstantRate { rate_mps: rate },
                impact_model: if model == 0 {
                    ImpactModel::Paper
                } else {
                    ImpactModel::RigidBody
                },
            };
            (robot, gait)
        })
}

fn run(robot: &Robot, gait: &Gait, cycles: u32, rate: f64) -> Simulation {
    let m = Model::new(robot, gait).unwrap();
    simulate(
        &m,
        &SimulationParams {
            cycles,
            sample_rate_hz: rate,
            check_points_per_mode: 64,
        },
    )
    .unwrap()
}

/// World position of end `e` (0-based) at sample `i`, from the core angle and the schedule.
fn end_position(sim: &Simulation, i: usize, e: usize) -> Vec2 {
    let n = sim.model.robot.legs as usize;
    let s = &sim.samples[i];
    let legs = sim.legs_at(i);
    let p = if e < n {
        legs[e]
    } else {
        sim.model.leg_travel_m() - legs[e - n]
    };
    let phi = std::f64::consts::PI / n as f64;
    s.center + Vec2::polar(s.core_angle_rad + e as f64 * phi) * (sim.model.robot.core_radius_m + p)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// Every completed cycle moves C forward by exactly the step length and returns it to
    /// height h; the contact ends sit exactly on their ground points.
    #[test]
    fn cycles_advance_by_step_length((robot, gait) in arb_run()) {
        let sim = run(&robot, &gait, 3, 200.0);
        prop_assume!(sim.outcome.status == Status::Completed);
        let g = sim.model.geometry;
        let n_ends = robot.ends();
        let touchdowns: Vec<&diametral::simulation::Sample> = sim
            .samples
            .iter()
            .filter(|s| s.mode == Mode::PhaseTwo && matches!(s.event, Some(EventKind::Touchdown | EventKind::End)))
            .collect();
        prop_assert_eq!(touchdowns.len(), 3);
        let start = &sim.samples[0];
        prop_assert!((start.center.y - g.transition_height_m).abs() < 1e-12);
        for (k, s) in touchdowns.iter().enumerate() {
            let dz = s.center.z - start.center.z;
            prop_assert!((dz - (k as f64 + 1.0) * g.step_length_m).abs() < 1e-9 * (1.0 + dz));
            prop_assert!((s.center.y - g.transition_height_m).abs() < 1e-10);
        }
        // contact ends on the ground at their contact points, at every sample
        for (i, s) in sim.samples.iter().enumerate() {
            let c = s.cycle as usize;
            let contacts: Vec<(usize, f64)> = match s.mode {
                Mode::PhaseOne => vec![(c % n_ends, c as f64 * g.step_length_m), ((c + 1) % n_ends, (c + 1) as f64 * g.step_length_m)],
                Mode::PhaseTwo => vec![((c + 1) % n_ends, (c + 1) as f64 * g.step_length_m)],
            };
            for (e, z) in contacts {
                let p = end_position(&sim, i, e);
                prop_assert!(p.y.abs() < 1e-9 && (p.z - z).abs() < 1e-9, "t={} end {} at {:?}", s.t_s, e + 1, p);
            }
        }
    }

    /// A run of K cycles is the first K cycles of a longer run: every sample before its end
    /// (the core and every leg, the last Phase II included, where a free leg aims at a
    /// touchdown after the run) equals the longer run's at the same instant.
    #[test]
    fn a_shorter_run_is_the_prefix_of_a_longer_one((robot, gait) in arb_run(), k in 1u32..4) {
        let short = run(&robot, &gait, k, 400.0);
        prop_assume!(short.outcome.status == Status::Completed);
        let long = run(&robot, &gait, k + robot.legs, 400.0);
        let n = robot.legs as usize;
        let t_end = short.samples.last().unwrap().t_s;
        let upto = short.samples.iter().position(|s| s.t_s >= t_end - 1e-12).unwrap();
        prop_assert!(upto > 0);
        for i in 0..upto {
            let (a, b) = (&short.samples[i], &long.samples[i]);
            prop_assert!((a.t_s - b.t_s).abs() <= 1e-12, "sample {i}: t {} vs {}", a.t_s, b.t_s);
            prop_assert!((a.center - b.center).norm() <= 1e-12);
            for leg in 0..n {
                let (pa, pb) = (short.legs_at(i)[leg], long.legs_at(i)[leg]);
                prop_assert!((pa - pb).abs() <= 1e-12, "t = {}: leg {} at {pa} vs {pb}", a.t_s, leg + 1);
                let (ra, rb) = (short.leg_rate_mps[i * n + leg], long.leg_rate_mps[i * n + leg]);
                prop_assert!((ra - rb).abs() <= 1e-9 * (1.0 + rb.abs()), "t = {}: leg {} rate {ra} vs {rb}", a.t_s, leg + 1);
            }
        }
        // The last instant: the same pose, whatever event the longer run has there.
        let last = short.samples.len() - 1;
        let j = long.samples.iter().position(|s| (s.t_s - t_end).abs() <= 1e-12).unwrap();
        for leg in 0..n {
            prop_assert!((short.legs_at(last)[leg] - long.legs_at(j)[leg]).abs() <= 1e-12);
        }
    }

    /// The leg schedule keeps every end within [least protrusion, L - 2r - least protrusion]
    /// and every non-contact end above the ground, checked here on the output samples; it is
    /// continuous in time.
    #[test]
    fn schedule_respects_leg_length_and_ground((robot, gait) in arb_run()) {
        let sim = run(&robot, &gait, 4, 500.0);
        prop_assume!(sim.outcome.status != Status::NotStarted);
        let n = robot.legs as usize;
        let lo = robot.min_protrusion_m;
        let hi = robot.leg_travel_m() - robot.min_protrusion_m;
        let clearance_ok = sim.checks.iter().filter(|c| c.name().ends_with("clearance")).all(|c| c.ok);
        for i in 0..sim.samples.len() {
            for &p in sim.legs_at(i) {
                prop_assert!(p >= lo - 1e-12 && p <= hi + 1e-12, "protrusion {p} outside [{lo}, {hi}]");
            }
            if clearance_ok {
                for e in 0..2 * n {
                    prop_assert!(end_position(&sim, i, e).y > -1e-9);
                }
            }
            if i > 0 {
                let dt = sim.samples[i].t_s - sim.samples[i - 1].t_s;
                prop_assert!(dt >= 0.0);
                for leg in 0..n {
                    let jump = (sim.legs_at(i)[leg] - sim.legs_at(i - 1)[leg]).abs();
                    let rate = sim.leg_rate_mps[i * n + leg].abs().max(sim.leg_rate_mps[(i - 1) * n + leg].abs());
                    prop_assert!(jump <= 2.0 * (rate + 1.0) * dt + 1e-12, "leg {} jumps {jump} in {dt}", leg + 1);
                }
            }
        }
    }
}

#[test]
fn paper_sim1_stalls_by_the_corrected_eq5() {
    // Independent numbers: rho = 0.3, J = 0.0562 + 5 * 0.09; braking speed from Eq. (3) at
    // theta = 50 deg with r1-dot = 0.25; Eq. (5) with the cosine dividing.
    let sim = run(&paper_robot(), &gait(70.0, 0.25), 3, 100.0);
    let big_r = 0.3 / (2.0 * 130f64.to_radians().sin());
    let theta_rate = 0.25 / (2.0 * big_r * 110f64.to_radians().cos());
    let rho_p = 2.0 * big_r * 70f64.to_radians().sin();
    let v_minus = (0.25f64.powi(2) + (rho_p * theta_rate).powi(2)).sqrt();
    let j = 0.0562 + 5.0 * 0.09;
    let v_need = (2.0 * 5.0 * 9.81 * 0.3f64.powi(3) * (1.0 - 70f64.to_radians().sin()) / j).sqrt()
        / 40f64.to_radians().cos();
    let check = sim
        .checks
        .iter()
        .find(|c| c.name() == "phase2_energy")
        .unwrap();
    assert!(!check.ok);
    assert!(
        (check.margin - (v_minus - v_need)).abs() < 1e-12,
        "{} vs {}",
        check.margin,
        v_minus - v_need
    );
    assert!((check.margin + 0.002357).abs() < 1e-6);
    assert_eq!(sim.outcome.status, Status::Stalled);
    assert!(!sim.feasible());
    let c0 = &sim.cycles[0];
    assert!((c0.speed_before_braking_mps - v_minus).abs() < 1e-12);
    assert!(c0.phase2_end_s.is_none());
    // apex from energy: 1/2 J w^2 = M g rho (sin apex - sin theta0), w = cos(40) v- / rho
    let w = 40f64.to_radians().cos() * v_minus / 0.3;
    let apex = (70f64.to_radians().sin() + 0.5 * j * w * w / (5.0 * 9.81 * 0.3)).asin();
    assert!((c0.phase2_apex_deg - apex.to_degrees()).abs() < 1e-9);
    // the run ends with the fall back, and samples carry the stall apex event
    assert!(
        sim.samples
            .iter()
            .any(|s| s.event == Some(EventKind::StallApex))
    );
    assert_eq!(sim.samples.last().unwrap().event, Some(EventKind::FallBack));
}

#[test]
fn paper_sim2_cannot_start_leg_too_short() {
    let sim = run(&paper_robot(), &gait(80.0, 0.25), 3, 100.0);
    assert_eq!(sim.outcome.status, Status::NotStarted);
    let check = sim
        .checks
        .iter()
        .find(|c| c.name() == "leg_travel")
        .unwrap();
    // largest extension 2R sin(80) - r with R = 0.3 / (2 sin 140); L - 2r = 0.3
    let big_r = 0.3 / (2.0 * 140f64.to_radians().sin());
    let need = 2.0 * big_r * 80f64.to_radians().sin() - 0.15;
    assert!((check.margin - (0.3 - need)).abs() < 1e-12);
    assert!(check.margin < -0.009);
    assert!(sim.samples.is_empty());
}

#[test]
fn events_are_sampled_at_their_exact_times() {
    let sim = run(&paper_robot(), &gait(72.0, 0.3), 3, 1000.0);
    assert_eq!(sim.outcome.status, Status::Completed);
    for c in &sim.cycles {
        let brakes: Vec<_> = sim
            .samples
            .iter()
            .filter(|s| s.event == Some(EventKind::Braking) && s.cycle == c.index)
            .collect();
        assert_eq!(brakes.len(), 2);
        assert!(brakes.iter().all(|s| s.t_s == c.phase1_end_s));
        assert_eq!(brakes[0].mode, Mode::PhaseOne);
        assert_eq!(brakes[1].mode, Mode::PhaseTwo);
        // continuity of position across the reset, jump of velocity
        assert!((brakes[0].center - brakes[1].center).norm() < 1e-12);
        assert!((brakes[1].velocity.norm() - c.speed_after_braking_mps).abs() < 1e-12);
    }
    // regular samples fall on the 1 kHz grid
    let grid = sim
        .samples
        .iter()
        .filter(|s| s.event.is_none())
        .all(|s| ((s.t_s * 1000.0).round() - s.t_s * 1000.0).abs() < 1e-9);
    assert!(grid);
}

#[test]
fn core_clearance_margin_is_the_lowest_sampled_height() {
    let sim = run(&paper_robot(), &gait(72.0, 0.3), 2, 2000.0);
    let min_y = sim
        .samples
        .iter()
        .map(|s| s.center.y)
        .fold(f64::INFINITY, f64::min);
    let check = sim
        .checks
        .iter()
        .find(|c| c.name() == "core_ground_clearance")
        .unwrap();
    assert!((check.margin - (min_y - 0.15)).abs() < 1e-12);
}

#[test]
fn speed_jump_reported_every_cycle_and_matches_momentum() {
    let sim = run(&paper_robot(), &gait(72.0, 0.3), 3, 0.0);
    for c in &sim.cycles {
        let after = c.speed_after_touchdown_mps.unwrap();
        let start = c.profile_start_speed_mps.unwrap();
        let jump = c.touchdown_speed_jump_mps.unwrap();
        assert!(
            (jump - (start - after)).abs() < 1e-12,
            "collinear velocities: the jump is the speed difference"
        );
        assert!((c.speed_jump_impulse_ns.unwrap() - 5.0 * jump.abs()).abs() < 1e-12);
    }
}

#[test]
fn actuator_rates_at_events_belong_to_the_mode_that_ends() {
    // At the braking row that ends Phase I the rear leg is still extending at the profile
    // rate; at the row that starts Phase II it is braked (free and at rest).
    let sim = run(&paper_robot(), &gait(72.0, 0.3), 2, 100.0);
    let n = 3;
    for (i, s) in sim.samples.iter().enumerate() {
        if s.event == Some(EventKind::Braking) {
            let rear_leg = (s.cycle as usize) % n;
            let sign = if (s.cycle as usize) % (2 * n) < n {
                1.0
            } else {
                -1.0
            };
            let rate = sim.leg_rate_mps[i * n + rear_leg];
            match s.mode {
                Mode::PhaseOne => assert!((rate - sign * 0.3).abs() < 1e-12, "rate {rate}"),
                Mode::PhaseTwo => assert_eq!(rate, 0.0),
            }
        }
    }
}

#[test]
fn verdict_does_not_depend_on_the_output_sample_rate() {
    // Clearance and force checks use the mode ends and the check points, not the samples.
    use diametral::forces::{ForceConfig, simulate_with_forces};
    for (theta0, rate) in [(72.0, 0.22), (72.0, 0.3), (70.0, 0.25)] {
        let m = Model::new(&paper_robot(), &gait(theta0, rate)).unwrap();
        let run = |hz: f64| {
            let p = SimulationParams {
                cycles: 2,
                sample_rate_hz: hz,
                check_points_per_mode: 32,
            };
            simulate_with_forces(&m, &p, &ForceConfig::default())
                .unwrap()
                .0
                .checks
        };
        let (a, b) = (run(0.0), run(997.0));
        assert_eq!(a.len(), b.len());
        for (x, y) in a.iter().zip(&b) {
            assert_eq!((x.name(), x.ok), (y.name(), y.ok));
            assert!(
                (x.margin - y.margin).abs() <= 1e-12 * (1.0 + x.margin.abs()),
                "{}",
                x.name()
            );
        }
        assert!(a.iter().any(|c| c.name() == "normal_force"));
    }
}

/// The names the outputs print are the serialised names (serde's `snake_case` derive, an
/// independent spelling), for every status and impact model.
#[test]
fn status_and_impact_model_names_are_their_serialised_names() {
    use diametral::simulation::Status;
    for s in [Status::Completed, Status::Stalled, Status::NotStarted] {
        assert_eq!(
            serde_json::to_string(&s).unwrap(),
            format!("\"{}\"", s.name())
        );
    }
    for m in [ImpactModel::Paper, ImpactModel::RigidBody] {
        assert_eq!(
            serde_json::to_string(&m).unwrap(),
            format!("\"{}\"", m.name())
        );
    }
}
