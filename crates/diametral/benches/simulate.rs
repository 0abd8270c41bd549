//! One gait cycle with 1 kHz samples, and one with no samples (summary only).
use criterion::{Criterion, criterion_group, criterion_main};
use diametral::*;
use std::hint::black_box;

fn design() -> Model {
    let robot = Robot {
        core_inertia_kgm2: Some(0.0562),
        ..Robot::default()
    };
    let gait = Gait {
        theta0_deg: 72.0,
        profile: Profile::ConstantRate { rate_mps: 0.3 },
        ..Gait::default()
    };
    Model::new(&robot, &gait).unwrap()
}

fn bench(c: &mut Criterion) {
    let model = design();
    let dense = SimulationParams {
        cycles: 1,
        sample_rate_hz: 1000.0,
        ..SimulationParams::default()
    };
    let summary = SimulationParams {
        cycles: 1,
        sample_rate_hz: 0.0,
        ..SimulationParams::default()
    };
    assert_eq!(
        simulate(&model, &dense).unwrap().outcome.status,
        Status::Completed
    );
    c.bench_function("one_cycle_1khz_samples", |b| {
        b.iter(|| simulate(black_box(&model), &dense).unwrap())
    });
    c.bench_function("one_cycle_summary_only", |b| {
        b.iter(|| simulate(black_box(&model), &summary).unwrap())
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
