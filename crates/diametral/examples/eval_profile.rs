//! A fixed number of summary evaluations with every check (the `design` benchmark's N = 3,
//! K = 3 design), for instruction counting: `valgrind --tool=callgrind
//! target/release/examples/eval_profile [ITERATIONS] [LEGS] [CYCLES] [LEG_MASS_KG]
//! [FORCE_MODEL]` (with a leg mass > 0: the motion of the whole robot, `motion::run_legs`;
//! the force model by name, default the library's).
use diametral::forces::ForceConfig;
use diametral::*;

fn main() {
    let mut args = std::env::args().skip(1);
    let iterations: u32 = args.next().and_then(|a| a.parse().ok()).unwrap_or(200);
    let legs: u32 = args.next().and_then(|a| a.parse().ok()).unwrap_or(3);
    let cycles: u32 = args.next().and_then(|a| a.parse().ok()).unwrap_or(3);
    let leg_mass_kg: f64 = args.next().and_then(|a| a.parse().ok()).unwrap_or(0.0);
    let model = match args.next() {
        None => ForceConfig::default().model,
        Some(name) => name.parse().unwrap_or_else(|_| {
            eprintln!(
                "eval_profile: FORCE_MODEL is {name:?}; allowed: particle, min_norm, min_friction"
            );
            std::process::exit(2)
        }),
    };
    let forces = ForceConfig {
        model,
        ..ForceConfig::default()
    };
    let robot = Robot {
        legs,
        leg_mass_kg,
        core_inertia_kgm2: Some(0.0562),
        leg_length_m: 1.0,
        ..Robot::default()
    };
    let theta0_deg = match legs {
        3 => 72.0,
        6 => 80.0,
        _ => 85.0,
    };
    let gait = Gait {
        theta0_deg,
        profile: Profile::ConstantRate { rate_mps: 0.3 },
        ..Gait::default()
    };
    let params = SimulationParams {
        cycles,
        sample_rate_hz: 0.0,
        ..SimulationParams::default()
    };
    let mut ws = Workspace::default();
    let mut feasible = 0;
    let start = std::time::Instant::now();
    for _ in 0..iterations {
        let s =
            evaluate_design_with(&robot, &gait, &params, &forces, &mut ws).expect("valid design");
        feasible += usize::from(s.feasible);
    }
    let per = start.elapsed().as_secs_f64() / f64::from(iterations);
    println!(
        "{iterations} evaluations, {:.2} us each, {feasible} feasible",
        per * 1e6
    );
}
