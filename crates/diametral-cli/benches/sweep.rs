//! Sweep throughput: the designs of a 64 x 64 grid (theta0 x rate, the `four-legs` preset:
//! N = 4, 3 cycles, 64 check points per mode) evaluated by the sweep machinery on 1 and on
//! 2 worker threads. Criterion reports designs per second ("elem/s").
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use diametral_cli::config;
use diametral_cli::sweep::{plan, run_plan};

fn bench(c: &mut Criterion) {
    let loaded = config::load(None, Some("four-legs"), None).unwrap();
    let vary = [
        "gait.theta0_deg=72:80:0.125".to_string(),
        "gait.profile.rate_mps=0.2:1.0:0.0125".to_string(),
    ];
    let plan = plan(loaded, &vary).unwrap();
    assert_eq!(plan.designs, 65 * 65);
    let mut group = c.benchmark_group("sweep");
    group.throughput(Throughput::Elements(plan.designs));
    group.sample_size(10);
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        group.bench_function(format!("grid_65x65_{threads}_threads"), |b| {
            b.iter(|| pool.install(|| run_plan(&plan, |_| ())))
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
