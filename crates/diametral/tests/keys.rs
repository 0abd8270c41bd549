//! The key table against the evaluation: every key marked as changing a result does change
//! one (so no key is documented as unused while it is used, or the reverse), every
//! output-only key changes none, and the sweep grid agrees with a direct evaluation.

use diametral::Profile;
use diametral::forces::simulate_with_forces;
use diametral::keys::{self, Config, Effect, KEYS};
use diametral::sweep::{Axis, Row, SweepGrid};

/// The feasible design of docs/examples/feasible-72.toml.
fn feasible_72() -> Config {
    let mut c = Config::default();
    c.robot.core_inertia_kgm2 = Some(0.0562);
    c.gait.theta0_deg = 72.0;
    c.gait.profile = Profile::ConstantRate { rate_mps: 0.22 };
    c
}

/// Everything a run decides: the status, the cycles, every check's name, verdict and
/// margin, and the summary's numbers (as text, so NaN compares equal to NaN).
fn fingerprint(c: &Config) -> String {
    let model = c.validate().expect("valid config");
    let (sim, forces) = simulate_with_forces(&model, &c.simulation, &c.forces).unwrap();
    let summary = diametral::DesignSummary::of(&sim, forces.as_ref());
    let checks: Vec<String> = sim
        .checks
        .iter()
        .map(|k| format!("{} {} {:e}", k.name(), k.ok, k.margin))
        .collect();
    format!("{summary:?} {checks:?}")
}

/// A value of the key different from `v` and inside its range (and that keeps the design
/// running).
fn other_value(path: &str, v: Option<f64>) -> f64 {
    match path {
        "robot.legs" => 4.0,
        "gait.theta0_deg" => 74.0,
        "robot.leg_length_m" => 0.7,
        "robot.core_inertia_kgm2" => 0.03,
        "robot.min_protrusion_m" => 0.01,
        "robot.leg_mass_kg" => 0.2,
        "simulation.cycles" => 5.0,
        "simulation.check_points_per_mode" => 9.0,
        "simulation.sample_rate_hz" => 0.0,
        "forces.max_actuator_force_n" => 10.0,
        "forces.max_actuator_speed_mps" => 0.1,
        "robot.friction_coefficient" => 0.3,
        _ => v.expect("a set key") * 1.1,
    }
}

#[test]
fn every_result_key_changes_the_evaluation_and_output_keys_do_not() {
    let base = feasible_72();
    let before = fingerprint(&base);
    let mut checked = 0;
    for spec in KEYS.iter().filter(|k| k.numeric()) {
        let kind = if spec.applies_to_profile("constant_rate") {
            "constant_rate"
        } else if spec.applies_to_profile("smooth") {
            "smooth"
        } else {
            "constant_acceleration"
        };
        let mut c = base.clone();
        c.gait.profile = match kind {
            "constant_rate" => c.gait.profile,
            "smooth" => Profile::Smooth {
                start_rate_mps: 0.1,
                end_rate_mps: 0.3,
                duration_s: Some(0.2),
            },
            _ => Profile::ConstantAcceleration {
                start_rate_mps: 0.1,
                acceleration_mps2: 1.0,
            },
        };
        let reference = fingerprint(&c);
        let v = other_value(spec.path, keys::get_key(&c, spec.path));
        keys::set_key(&mut c, spec.path, v).unwrap();
        let after = fingerprint(&c);
        // The check scan only brackets the extremes, which are then refined to the true
        // ones: on feasible-72 nine points per mode bracket the same extremes as 64, so the
        // evaluation is the same (it is a result key because a scan too coarse to bracket an
        // extreme, or the clearance refinement's worst instant, can change).
        if spec.path == "simulation.check_points_per_mode" {
            assert_eq!(
                after, reference,
                "feasible-72 depends on the scan's density"
            );
            checked += 1;
            continue;
        }
        match spec.effect {
            Effect::Result => assert_ne!(after, reference, "{} = {v} changes nothing", spec.path),
            Effect::OutputOnly => assert_eq!(after, reference, "{} changes a result", spec.path),
        }
        checked += 1;
    }
    assert_eq!(checked, KEYS.iter().filter(|k| k.numeric()).count());
    assert_eq!(fingerprint(&base), before);
}

/// Every row of a grid equals the evaluation of the config built by hand.
#[test]
fn grid_rows_equal_hand_built_designs() {
    let base = feasible_72();
    let axes = vec![
        Axis::stepped("gait.theta0_deg", 70.0, 74.0, 2.0, "constant_rate").unwrap(),
        Axis::new(
            "gait.profile.rate_mps",
            vec![0.2, 0.22, 0.3],
            "constant_rate",
        )
        .unwrap(),
        Axis::new("robot.legs", vec![3.0, 5.0], "constant_rate").unwrap(),
    ];
    let grid = SweepGrid::new(base.clone(), axes).unwrap();
    assert_eq!(grid.len(), 18);
    let mut index = 0;
    for theta0 in [70.0, 72.0, 74.0] {
        for rate in [0.2, 0.22, 0.3] {
            for legs in [3, 5] {
                let mut c = base.clone();
                c.gait.theta0_deg = theta0;
                c.gait.profile = Profile::ConstantRate { rate_mps: rate };
                c.robot.legs = legs;
                let expected =
                    match diametral::evaluate_design(&c.robot, &c.gait, &c.simulation, &c.forces) {
                        Ok(s) => Row::Done(s),
                        Err(e) => Row::Invalid(e.to_string()),
                    };
                assert_eq!(grid.evaluate(index), expected, "index {index}");
                index += 1;
            }
        }
    }
}
