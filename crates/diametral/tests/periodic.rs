//! Periodic gaits: the fixed point of the return map, confirmed over 50 simulated cycles.
mod common;

use common::*;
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
