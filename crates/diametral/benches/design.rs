//! Summary-only design evaluations, the unit of a sweep: `evaluate_design` on the paper's
//! robot (N = 3) with 1 and 3 cycles at the default 64 check points per mode, and on a
//! six-legged robot; plus `simulate` with no samples for comparison.
use criterion::{Criterion, criterion_group, criterion_main};
use diametral::forces::ForceConfig;
use diametral::*;
use std::hint::black_box;

fn robot(legs: u32) -> Robot {
    Robot {
        legs,
        core_inertia_kgm2: Some(0.0562),
        leg_length_m: 1.0,
        ..Robot::default()
    }
}

fn gait(theta0_deg: f64) -> Gait {
    Gait {
        theta0_deg,
        profile: Profile::ConstantRate { rate_mps: 0.3 },
        ..Gait::default()
    }
}

fn params(cycles: u32) -> SimulationParams {
    SimulationParams {
        cycles,
        sample_rate_hz: 0.0,
        ..SimulationParams::default()
    }
}

fn bench(c: &mut Criterion) {
    let (r3, g3) = (robot(3), gait(72.0));
    let s = evaluate_design(&r3, &g3, &params(3), &ForceConfig::default()).unwrap();
    // A completed run (its front leg lifts off near braking, so it is not feasible).
    assert_eq!(s.status, Status::Completed, "{s:?}");
    c.bench_function("evaluate_design_n3_1_cycle", |b| {
        b.iter(|| {
            evaluate_design(
                black_box(&r3),
                black_box(&g3),
                &params(1),
                &ForceConfig::default(),
            )
            .unwrap()
        })
    });
    c.bench_function("evaluate_design_n3_3_cycles", |b| {
        b.iter(|| {
            evaluate_design(
                black_box(&r3),
                black_box(&g3),
                &params(3),
                &ForceConfig::default(),
            )
            .unwrap()
        })
    });
    let (r6, g6) = (robot(6), gait(80.0));
    c.bench_function("evaluate_design_n6_3_cycles", |b| {
        b.iter(|| {
            evaluate_design(
                black_box(&r6),
                black_box(&g6),
                &params(3),
                &ForceConfig::default(),
            )
            .unwrap()
        })
    });
    let m3 = Model::new(&r3, &g3).unwrap();
    c.bench_function("simulate_summary_only_n3_3_cycles", |b| {
        b.iter(|| simulate(black_box(&m3), &params(3)).unwrap())
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
