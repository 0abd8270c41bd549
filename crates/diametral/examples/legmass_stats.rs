//! Fixed-point statistics of `motion::run_legs::solve_with_legs` (sweeps, integrations,
//! steps per integration, final change) for the paper robot at a rate and leg mass:
//! `legmass_stats RATE LEG_MASS_KG CYCLES [rigid|paper] [THETA0_DEG] [LEG_LENGTH_M]`.
use diametral::motion::run_legs::solve_with_legs;
use diametral::*;

fn main() {
    let mut args = std::env::args().skip(1);
    let rate: f64 = args.next().and_then(|a| a.parse().ok()).unwrap_or(0.3);
    let mr: f64 = args.next().and_then(|a| a.parse().ok()).unwrap_or(1.0);
    let cycles: u32 = args.next().and_then(|a| a.parse().ok()).unwrap_or(3);
    let im = match args.next().as_deref() {
        Some("paper") => ImpactModel::Paper,
        _ => ImpactModel::RigidBody,
    };
    let theta0_deg: f64 = args.next().and_then(|a| a.parse().ok()).unwrap_or(70.0);
    let leg: Option<f64> = args.next().and_then(|a| a.parse().ok());
    let mut robot = Robot {
        core_inertia_kgm2: Some(0.0562),
        leg_mass_kg: mr,
        ..Robot::default()
    };
    if let Some(l) = leg {
        robot.leg_length_m = l;
    }
    let gait = Gait {
        theta0_deg,
        impact_model: im,
        profile: Profile::ConstantRate { rate_mps: rate },
        ..Gait::default()
    };
    let model = Model::new(&robot, &gait).unwrap();
    let params = SimulationParams {
        cycles,
        sample_rate_hz: 0.0,
        ..SimulationParams::default()
    };
    let start = std::time::Instant::now();
    let run = solve_with_legs(&model, &params);
    let el = start.elapsed().as_secs_f64();
    println!(
        "{:?} sweeps {} newton {} integrations {} change {:.3e} consistent {} ({:.1} us)",
        run.motion.outcome.status,
        run.sweeps,
        run.newton_iterations,
        run.integrations,
        run.fixed_point_change_s,
        run.consistent,
        el * 1e6
    );
    for (c, cyc) in run.cycles.iter().enumerate() {
        let p = &cyc.phase_two;
        println!(
            "cycle {c}: T2 {:.15} steps {} completes {}",
            p.duration_s,
            p.accepted_steps,
            p.completes()
        );
    }
}
