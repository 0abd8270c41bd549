//! Timed example of the gait optimiser (the speed figure): the `four-legs` robot
//! (N = 4, theta0 = 75 deg, particle forces), average speed over a 6-knot spline plus
//! theta0 and r10 free: 8 decision variables.
//!
//!     cargo run --release -p diametral --example optimize_timing
//!
//! Prints the wall time of one design evaluation and of the whole optimisation.

use std::time::Instant;

use diametral::design::optimize::{self, Design, FreeKey, Margins, Options};
use diametral::forces::{ForceConfig, ForceModel};
use diametral::{Gait, ImpactModel, Profile, Robot, SimulationParams};

fn main() {
    let design = Design {
        robot: Robot {
            legs: 4,
            core_inertia_kgm2: Some(0.0562),
            ..Robot::default()
        },
        gait: Gait {
            theta0_deg: 75.0,
            r10_m: 0.15,
            profile: Profile::ConstantRate { rate_mps: 0.15 },
            impact_model: ImpactModel::Paper,
        },
        simulation: SimulationParams::default(),
        forces: ForceConfig {
            model: ForceModel::Particle,
            ..ForceConfig::default()
        },
    };
    let n = 200;
    let t = Instant::now();
    for _ in 0..n {
        optimize::evaluate(&design, &Margins::default()).unwrap();
    }
    let per = t.elapsed().as_secs_f64() / n as f64;
    println!(
        "one design evaluation (every check, forces): {:.1} us",
        per * 1e6
    );
    let t = Instant::now();
    for _ in 0..n {
        diametral::evaluate_design(
            &design.robot,
            &design.gait,
            &design.simulation,
            &design.forces,
        )
        .unwrap();
    }
    let per = t.elapsed().as_secs_f64() / n as f64;
    println!(
        "evaluate_design (first failing check only): {:.1} us",
        per * 1e6
    );
    let opts = Options {
        knots: 6,
        free: vec![
            FreeKey {
                key: "gait.theta0_deg".into(),
                lower: 72.0,
                upper: 80.0,
                start: Some(75.0),
            },
            FreeKey {
                key: "gait.r10_m".into(),
                lower: 0.1,
                upper: 0.2,
                start: Some(0.15),
            },
        ],
        ..Options::default()
    };
    let t = Instant::now();
    let r = optimize::optimize(&design, &opts, &optimize::set_key, &|_| {}).unwrap();
    let value = |v: Option<f64>| v.map_or("none feasible".to_string(), |v| format!("{v:.6} m/s"));
    println!(
        "optimisation over 8 variables on {} threads: {:.2} s, {} evaluations; average speed {} (best constant rate {})",
        rayon::current_num_threads(),
        t.elapsed().as_secs_f64(),
        r.evaluations,
        value(r.best.value),
        value(r.constant_rate.and_then(|c| c.value))
    );
}
