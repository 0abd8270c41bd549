//! The run-size estimate against the run itself: the sample count of `simulate`.

mod common;

use common::{gait, paper_robot};
use diametral::budget::estimate;
use diametral::{Model, Robot, SimulationParams, Status, simulate};
use proptest::prelude::*;

fn check(robot: Robot, theta0: f64, rate: f64, cycles: u32, hz: f64) {
    let Ok(model) = Model::new(&robot, &gait(theta0, rate)) else {
        return;
    };
    let params = SimulationParams {
        cycles,
        sample_rate_hz: hz,
        ..SimulationParams::default()
    };
    let est = estimate(&model, &params).unwrap();
    let sim = simulate(&model, &params).unwrap();
    let n = sim.samples.len() as u64;
    let stalls = u64::from(sim.outcome.status == Status::Stalled);
    assert!(
        est.samples >= n && est.samples <= n + stalls,
        "estimate {} vs {} samples (theta0 {theta0}, rate {rate}, {cycles} cycles, {hz} Hz)",
        est.samples,
        n
    );
    assert_eq!(est.started, sim.outcome.status != Status::NotStarted);
    assert_eq!(est.duration_s, sim.end_time_s);
    assert_eq!(est.modes, 2 * sim.spans.len() as u64);
}

#[test]
fn paper_simulations() {
    // Stalls (paper-sim1), completes, does not start (theta0 = 80).
    check(paper_robot(), 70.0, 0.25, 3, 1000.0);
    check(paper_robot(), 72.0, 0.22, 4, 1000.0);
    check(paper_robot(), 80.0, 0.25, 3, 1000.0);
    check(paper_robot(), 72.0, 0.22, 2, 0.0);
    check(paper_robot(), 72.0, 0.22, 1, 33_333.3);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]
    #[test]
    fn estimate_is_the_sample_count(
        theta0 in 62.0f64..88.0,
        rate in 0.05f64..2.0,
        cycles in 1u32..6,
        hz in prop_oneof![Just(0.0), 1.0f64..3000.0],
    ) {
        check(paper_robot(), theta0, rate, cycles, hz);
    }
}
