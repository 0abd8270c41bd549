//! Summary-only design evaluations with every check (forces included), the unit of a sweep:
//! `evaluate_design_with` (one reused workspace, as a sweep worker) on the paper's robot
//! (N = 3) with 1, 3 and 300 cycles at the default 64 check points per mode, and on 6- and
//! 12-legged robots; plus `simulate` with no samples for comparison.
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
    let mut ws = Workspace::default();
    let mut eval = |name: &str, r: &Robot, g: &Gait, cycles: u32| {
        c.bench_function(name, |b| {
            b.iter(|| {
                evaluate_design_with(
                    black_box(r),
                    black_box(g),
                    &params(cycles),
                    &ForceConfig::default(),
                    &mut ws,
                )
                .unwrap()
            })
        });
    };
    eval("evaluate_design_n3_1_cycle", &r3, &g3, 1);
    eval("evaluate_design_n3_3_cycles", &r3, &g3, 3);
    eval("evaluate_design_n3_300_cycles", &r3, &g3, 300);
    let (r6, g6) = (robot(6), gait(80.0));
    eval("evaluate_design_n6_3_cycles", &r6, &g6, 3);
    let (r12, g12) = (robot(12), gait(85.0));
    eval("evaluate_design_n12_3_cycles", &r12, &g12, 3);
    let m3 = Model::new(&r3, &g3).unwrap();
    c.bench_function("simulate_summary_only_n3_3_cycles", |b| {
        b.iter(|| simulate(black_box(&m3), &params(3)).unwrap())
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
