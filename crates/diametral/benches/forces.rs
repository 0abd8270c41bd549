//! Cost of the inverse dynamics per sample.

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use diametral::forces::{ForceSolver, Kinematics, LegForce, kinematics_at, sample_local_time};
use diametral::*;

fn sim(legs: u32, leg_mass: f64) -> Simulation {
    let robot = Robot {
        legs,
        core_inertia_kgm2: Some(0.0562),
        leg_mass_kg: leg_mass,
        leg_length_m: 0.8,
        ..Robot::default()
    };
    let gait = Gait {
        theta0_deg: if legs == 3 { 70.0 } else { 80.0 },
        profile: Profile::ConstantRate { rate_mps: 0.3 },
        ..Gait::default()
    };
    let model = Model::new(&robot, &gait).unwrap();
    simulate(&model, &SimulationParams::default()).unwrap()
}

fn bench(c: &mut Criterion) {
    for (legs, mr) in [(3, 0.0), (3, 0.3), (6, 0.3)] {
        let s = sim(legs, mr);
        let n = s.samples.len() as u64;
        let mut g = c.benchmark_group(format!("forces/N{legs}_Mr{mr}"));
        g.throughput(Throughput::Elements(n));
        g.bench_function("force_series_per_sample", |b| {
            b.iter(|| force_series(black_box(&s), ForceModel::MinFriction))
        });
        // Solver alone (kinematics precomputed): the cost of the force model per sample.
        let mut kins = Vec::with_capacity(s.samples.len());
        for (i, sm) in s.samples.iter().enumerate() {
            let mut k = Kinematics::new(legs as usize);
            kinematics_at(&s, sm.mode, sm.cycle, sample_local_time(&s, i), &mut k);
            kins.push(k);
        }
        let mut solver = ForceSolver::new(&s.model);
        let mut out = vec![LegForce::default(); legs as usize];
        g.bench_function("solver_only_per_sample", |b| {
            b.iter(|| {
                let mut acc = 0.0;
                for k in &kins {
                    acc += solver
                        .solve(black_box(k), ForceModel::MinFriction, &mut out)
                        .residual_moment_nm;
                }
                acc
            })
        });
        g.finish();
        let mut g = c.benchmark_group(format!("analysis/N{legs}_Mr{mr}"));
        g.sample_size(20);
        g.bench_function("analyze_forces_run", |b| {
            b.iter(|| analyze_forces(black_box(&s), &ForceConfig::default()).unwrap())
        });
        g.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
