//! The motion with leg mass (`motion::run_legs::solve_with_legs`): every cycle's braking,
//! Phase II integration with events and touchdown, solved as a fixed point over the leg
//! schedule, on the paper's robot (N = 3, theta0 = 70 deg, 0.3 m/s, K = 3 cycles) at
//! M_r = 0.5, 1 and 2 kg; the summary evaluation with every check (the `design` bench's
//! evaluation, forces included) at 1 kg, under the default force model and under
//! `particle`; and one Phase II integration alone.
use criterion::{Criterion, criterion_group, criterion_main};
use diametral::motion::phase_two_legs::{LegPhaseTwo, LegPhaseTwoSetup};
use diametral::motion::run::solve;
use diametral::motion::run_legs::solve_with_legs;
use diametral::*;
use std::hint::black_box;

fn model(mr: f64) -> Model {
    let robot = Robot {
        core_inertia_kgm2: Some(0.0562),
        leg_mass_kg: mr,
        ..Robot::default()
    };
    let gait = Gait {
        profile: Profile::ConstantRate { rate_mps: 0.3 },
        ..Gait::default()
    };
    Model::new(&robot, &gait).unwrap()
}

fn bench(c: &mut Criterion) {
    let params = SimulationParams {
        cycles: 3,
        sample_rate_hz: 0.0,
        ..SimulationParams::default()
    };
    for mr in [0.5, 1.0, 2.0] {
        let m = model(mr);
        let run = solve_with_legs(&m, &params);
        assert_eq!(run.motion.outcome.status, Status::Completed);
        c.bench_function(&format!("solve_with_legs_n3_3_cycles_mr{mr}"), |b| {
            b.iter(|| solve_with_legs(black_box(&m), &params))
        });
    }
    let m = model(1.0);
    let mut ws = Workspace::default();
    // The default model, and the paper presets' `particle`, whose cost of transport has no
    // energy identity with leg mass (its Phase I work is integrated).
    for (suffix, model) in [
        ("", forces::ForceConfig::default().model),
        ("_particle", forces::ForceModel::Particle),
    ] {
        let forces = forces::ForceConfig {
            model,
            ..forces::ForceConfig::default()
        };
        c.bench_function(
            &format!("evaluate_design_with_legs_n3_3_cycles_mr1{suffix}"),
            |b| {
                b.iter(|| {
                    evaluate_design_with(
                        black_box(&m.robot),
                        black_box(&m.gait),
                        &params,
                        &forces,
                        &mut ws,
                    )
                    .unwrap()
                })
            },
        );
    }
    let massless = solve(&m, &params);
    let span = massless.spans[1];
    let setup = LegPhaseTwoSetup::for_cycle(
        &m,
        &massless.schedule,
        1,
        span.t1e,
        span.phase_two.beta_rate_start,
    );
    c.bench_function("phase_two_with_legs_one_integration_mr1", |b| {
        b.iter(|| LegPhaseTwo::solve(black_box(setup.clone())))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
