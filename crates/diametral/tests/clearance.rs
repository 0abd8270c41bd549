//! Clearance checks against a brute-force scan of densely sampled output rows (every sample
//! at 20 kHz plus every event instant, heights from the output's centre, core angle and leg
//! protrusions): the checks see the exact event instants and the true minima between their
//! check points, so they agree with the dense scan to its resolution and are never higher.
mod common;

use common::*;
use diametral::simulation::{EventKind, Mode};
use diametral::*;
use proptest::prelude::*;

/// (lowest free-end height, least swing ratio) over the output rows of `sim`.
fn dense_scan(sim: &Simulation) -> (f64, f64) {
    let model = &sim.model;
    let n = model.robot.legs as usize;
    let n_ends = 2 * n;
    let r = model.robot.core_radius_m;
    let phi = model.geometry.phi_rad;
    let travel = model.leg_travel_m();
    let x_ref = model.geometry.max_extension_m;
    let (mut free, mut swing) = (f64::INFINITY, f64::INFINITY);
    for (i, s) in sim.samples.iter().enumerate() {
        let c = s.cycle as usize;
        let completed = sim.spans[c].completed;
        let legs = sim.legs_at(i);
        for e in 0..n_ends {
            let j = (e + n_ends - c % n_ends) % n_ends;
            let is_swing = match s.mode {
                Mode::PhaseOne if j <= 1 => continue,
                Mode::PhaseOne => false,
                Mode::PhaseTwo if j == 1 => continue,
                Mode::PhaseTwo => j == 0 || (completed && j == 2 % n_ends),
            };
            // On the ground by definition at these instants.
            let first_of_phase2 = s.mode == Mode::PhaseTwo && s.event == Some(EventKind::Braking);
            let touchdown_row = s.mode == Mode::PhaseTwo
                && matches!(s.event, Some(EventKind::Touchdown | EventKind::End))
                && completed;
            let fall_back = s.mode == Mode::PhaseTwo && s.event == Some(EventKind::FallBack);
            if (j == 0 && (first_of_phase2 || fall_back))
                || (j == 2 % n_ends && touchdown_row && is_swing)
            {
                continue;
            }
            let p = if e < n { legs[e] } else { travel - legs[e - n] };
            let sin_a = (s.core_angle_rad + e as f64 * phi).sin();
            let h = s.center.y + (r + p) * sin_a;
            if is_swing {
                let locked = s.center.y + (r + x_ref) * sin_a;
                swing = swing.min(if locked > 0.0 { h / locked } else { h });
            } else {
                free = free.min(h);
            }
        }
    }
    (free, swing)
}

fn margin(sim: &Simulation, name: &str) -> f64 {
    sim.checks.iter().find(|c| c.name() == name).unwrap().margin
}

fn run(robot: &Robot, gait: &Gait, points: u32) -> Simulation {
    let model = Model::new(robot, gait).unwrap();
    let params = SimulationParams {
        cycles: 3,
        sample_rate_hz: 20_000.0,
        check_points_per_mode: points,
    };
    simulate(&model, &params).unwrap()
}

/// feasible-72: the lowest free end is at the braking instant, 0.2055 m (the interior grid
/// alone reported 0.2083 m).
#[test]
fn feasible_72_free_end_clearance_is_taken_at_the_braking_instant() {
    let sim = run(&paper_robot(), &gait(72.0, 0.22), 64);
    let c = sim
        .checks
        .iter()
        .find(|c| c.name() == "free_end_clearance")
        .unwrap();
    let (free, _) = dense_scan(&sim);
    assert!((c.margin - free).abs() < 1e-9, "{c:?} dense {free}");
    assert!((c.margin - 0.2055).abs() < 5e-5, "{c:?}");
    let braking = sim.spans.iter().map(|s| s.t1e).collect::<Vec<_>>();
    assert!(
        braking.contains(&c.worst_time_s.unwrap()),
        "{c:?} {braking:?}"
    );
}

/// paper-sim1 stalls and falls back onto its rear end: that end is on the ground then, not
/// short of clearance.
#[test]
fn a_stalled_run_falls_back_onto_its_rear_end_without_a_clearance_failure() {
    let sim = run(&paper_robot(), &gait(70.0, 0.25), 64);
    assert_eq!(sim.outcome.status, Status::Stalled);
    let (free, swing) = dense_scan(&sim);
    let s = margin(&sim, "swing_end_clearance");
    assert!(
        s > 0.0 && s <= swing + 1e-9 && s >= swing - 1e-5,
        "{s} {swing}"
    );
    let f = margin(&sim, "free_end_clearance");
    assert!(f <= free + 1e-9 && f >= free - 1e-6, "{f} {free}");
}

fn arb_design() -> impl Strategy<Value = (Robot, Gait, u32)> {
    (2u32..=7, 0.1f64..0.9, 0.02f64..1.5, 8u32..=40).prop_map(|(legs, frac, rate, pts)| {
        let (lo, hi) = theta0_range_deg(legs);
        let robot = Robot {
            legs,
            leg_length_m: 1.2,
            ..paper_robot()
        };
        (robot, gait(lo + (hi - lo) * frac, rate), pts)
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// With few check points too, the checks match the dense scan: never higher (every
    /// candidate minimum between check points is refined), and lower only by what the
    /// scan's 50 us spacing misses.
    #[test]
    fn clearance_checks_match_a_dense_scan((robot, gait, pts) in arb_design()) {
        let sim = run(&robot, &gait, pts);
        prop_assume!(!sim.spans.is_empty());
        let (free, swing) = dense_scan(&sim);
        let f = margin(&sim, "free_end_clearance");
        let s = margin(&sim, "swing_end_clearance");
        prop_assert!(f <= free + 1e-9 && f >= free - 1e-6, "free {f} dense {free}");
        prop_assert!(s <= swing + 1e-9 && s >= swing - 1e-5, "swing {s} dense {swing}");
    }
}
