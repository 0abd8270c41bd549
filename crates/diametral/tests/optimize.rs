//! The gait optimiser against independent computations: the constant-rate family (one knot)
//! against the bisected feasibility limit and a fine scan, full re-runs of every returned
//! design, the periodic condition against the simulated touchdown, determinism across
//! thread counts, and its errors.

mod common;

use diametral::analysis::check_kind::CheckKind;
use diametral::design::optimize::{
    self, Design, FreeKey, Margins, Objective, Optimum, Options, check_scale, evaluate,
};
use diametral::forces::{ForceConfig, ForceModel, simulate_with_forces};
use diametral::limits::actuation_limits;
use diametral::*;

/// docs/examples/feasible-72.toml (four-legs, used here before, has no feasible constant
/// rate since the touchdown impulse check: its touchdown needs the ground to pull).
fn feasible_72() -> Design {
    Design {
        robot: common::paper_robot(),
        gait: common::gait(72.0, 0.22),
        simulation: SimulationParams::default(),
        forces: ForceConfig {
            model: ForceModel::MinNorm,
            ..ForceConfig::default()
        },
    }
}

fn paper_min_friction() -> Design {
    Design {
        robot: common::paper_robot(),
        gait: common::gait(70.0, 0.25),
        simulation: SimulationParams::default(),
        forces: ForceConfig {
            model: ForceModel::MinFriction,
            ..ForceConfig::default()
        },
    }
}

/// The free keys through the library's key table, as the CLI and the Python package set them.
fn set_key(d: &mut Design, key: &str, v: f64) -> Result<(), String> {
    optimize::set_key(d, key, v)
}

fn run(d: &Design, o: &Options) -> Optimum {
    optimize::optimize(d, o, &set_key, &|_| {}).unwrap()
}

fn small(objective: Objective, knots: usize) -> Options {
    Options {
        objective,
        knots,
        starts: 3,
        max_evaluations: 150,
        ..Options::default()
    }
}

/// A full run with output samples: feasible, and every required margin met.
fn assert_passes_simulate(d: &Design, margins: &Margins) {
    let model = Model::new(&d.robot, &d.gait).unwrap();
    let (sim, _) = simulate_with_forces(&model, &d.simulation, &d.forces).unwrap();
    assert!(sim.feasible(), "{:?}", sim.checks);
    let e = evaluate(d, margins).unwrap();
    assert!(e.feasible, "{:?}", e.checks);
    for c in &sim.checks {
        let m = e.checks.iter().find(|m| m.kind == c.kind).unwrap();
        assert_eq!(
            m.margin,
            c.margin,
            "{}: the verdict depends on the sample rate",
            c.name()
        );
        assert!(c.margin >= m.required, "{}", c.name());
    }
}

#[test]
fn one_knot_recovers_the_bisected_speed_optimum() {
    // With a constant rate the average speed rises with the rate (shorter Phase I, faster
    // Phase II), so its optimum is the upper feasibility limit, found independently by
    // bisection of the verdict.
    let d = feasible_72();
    let r = run(&d, &small(Objective::AverageSpeed, 1));
    assert!(r.feasible);
    let limits = actuation_limits(&d.gait, 0.01, 3.0, 400, 1e-10, |g| {
        let s = evaluate_design(&d.robot, g, &d.simulation, &d.forces).unwrap();
        if s.feasible {
            Ok(())
        } else {
            Err(s.first_failed_check.unwrap_or("?").to_string())
        }
    })
    .unwrap();
    let rate = r.best.variables[0].value;
    assert!(
        (rate - limits.upper.value).abs() < 1e-6 * limits.upper.value,
        "{rate} vs limit {}",
        limits.upper.value
    );
    // And a fine scan of the feasible band finds nothing faster.
    let (lo, hi) = (limits.lower.value, limits.upper.value);
    let best_scan = (0..=2000)
        .map(|i| lo + (hi - lo) * i as f64 / 2000.0)
        .filter_map(|v| {
            let s = evaluate_design(&d.robot, &common::gait(72.0, v), &d.simulation, &d.forces)
                .unwrap();
            s.feasible.then_some(s.average_speed_mps.unwrap())
        })
        .fold(f64::NEG_INFINITY, f64::max);
    let v = r.best.value.unwrap();
    assert!(
        (v - best_scan).abs() < 1e-6 * best_scan,
        "{v} vs scan {best_scan}"
    );
    assert_eq!(r.improvement, Some(0.0));
    assert_passes_simulate(&r.best.design, &Margins::default());
}

#[test]
fn one_knot_cost_of_transport_matches_a_fine_scan() {
    let d = paper_min_friction();
    let r = run(&d, &small(Objective::CostOfTransport, 1));
    assert!(r.feasible);
    // Scan the feasible band on a fine geometric grid.
    let scan: Vec<(f64, f64)> = (0..=3000)
        .map(|i| 0.2 * (0.8f64 / 0.2).powf(i as f64 / 3000.0))
        .filter_map(|v| {
            let s = evaluate_design(&d.robot, &common::gait(70.0, v), &d.simulation, &d.forces)
                .unwrap();
            s.feasible.then(|| (v, s.cost_of_transport.unwrap()))
        })
        .collect();
    assert!(scan.len() > 10);
    let (best_rate, best) = scan
        .iter()
        .copied()
        .fold((0.0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a });
    let v = r.best.value.unwrap();
    let rate = r.best.variables[0].value;
    assert!(
        v <= best * (1.0 + 1e-6),
        "{v} (rate {rate}) > scan {best} (rate {best_rate})"
    );
    // The scan's best is its lowest feasible rate: the minimum sits on the lower
    // feasibility limit (the Phase II energy), found independently by bisection.
    assert_eq!(best_rate, scan[0].0);
    let limits = actuation_limits(&d.gait, 0.01, 3.0, 400, 1e-10, |g| {
        let s = evaluate_design(&d.robot, g, &d.simulation, &d.forces).unwrap();
        if s.feasible {
            Ok(())
        } else {
            Err(s.first_failed_check.unwrap_or("?").to_string())
        }
    })
    .unwrap();
    assert_eq!(limits.lower.check, "phase2_energy");
    assert!(
        (rate - limits.lower.value).abs() < 1e-6 * rate,
        "{rate} vs {}",
        limits.lower.value
    );
    assert_passes_simulate(&r.best.design, &Margins::default());
}

#[test]
fn splines_beat_or_match_the_best_constant_rate_and_pass_simulate() {
    for (d, objective) in [
        (feasible_72(), Objective::AverageSpeed),
        (paper_min_friction(), Objective::AverageSpeed),
        (paper_min_friction(), Objective::Robustness),
        (feasible_72(), Objective::PeakActuatorForce),
    ] {
        let r = run(&d, &small(objective, 3));
        assert!(r.feasible, "{objective:?}");
        let constant = r.constant_rate.as_ref().unwrap();
        let (b, c) = (r.best.value.unwrap(), constant.value.unwrap());
        assert!(
            !objective.better(c, b),
            "{objective:?}: {b} worse than constant {c}"
        );
        assert!(r.improvement.unwrap() >= 0.0);
        // The constant-rate design is a real design with all knots equal.
        assert_passes_simulate(&constant.design, &Margins::default());
        assert_passes_simulate(&r.best.design, &Margins::default());
        // The reported value is the design's.
        let e = evaluate(&r.best.design, &Margins::default()).unwrap();
        assert_eq!(objective.of(&e), r.best.value);
    }
}

#[test]
fn extra_margins_are_kept_and_free_keys_stay_in_bounds() {
    let d = paper_min_friction();
    let margins = Margins {
        checks: vec![(CheckKind::NormalForce, 2.0), (CheckKind::Friction, 0.05)],
        apex_margin: Some(0.1),
    };
    let o = Options {
        margins: margins.clone(),
        free: vec![FreeKey {
            key: "gait.theta0_deg".into(),
            lower: 68.0,
            upper: 74.0,
            start: Some(70.0),
        }],
        ..small(Objective::AverageSpeed, 3)
    };
    let r = run(&d, &o);
    assert!(r.feasible);
    assert_passes_simulate(&r.best.design, &margins);
    let theta0 = r.best.design.gait.theta0_deg;
    assert!((68.0..=74.0).contains(&theta0));
    let e = evaluate(&r.best.design, &margins).unwrap();
    let get = |k: CheckKind| e.checks.iter().find(|c| c.kind == k).unwrap().clone();
    assert!(get(CheckKind::NormalForce).margin >= 2.0);
    assert!(get(CheckKind::Friction).margin >= 0.05);
    // Apex margin X: kinetic energy after braking >= (1 + X) barrier, as a speed margin.
    let p2 = get(CheckKind::Phase2Energy);
    assert!((p2.required - p2.scale * (1.1f64.sqrt() - 1.0)).abs() < 1e-12);
    assert!(p2.margin >= p2.required);
}

#[test]
fn periodic_optimum_starts_at_the_rate_the_touchdown_leaves() {
    let d = feasible_72();
    let o = Options {
        periodic: true,
        ..small(Objective::AverageSpeed, 3)
    };
    let r = run(&d, &o);
    assert!(r.feasible);
    assert_passes_simulate(&r.best.design, &Margins::default());
    let Profile::Spline { rates_mps } = &r.best.design.gait.profile else {
        panic!("not a spline");
    };
    // The touchdown of the simulated run, as an extension rate (as periodic::return_map).
    let model = Model::new(&d.robot, &r.best.design.gait).unwrap();
    let params = SimulationParams {
        cycles: 1,
        sample_rate_hz: 0.0,
        ..SimulationParams::default()
    };
    let sim = simulate(&model, &params).unwrap();
    let v_after = sim.cycles[0].speed_after_touchdown_mps.unwrap();
    let p1 = &model.phase_one;
    let theta0 = model.geometry.theta0_rad;
    let leaves = v_after / p1.center_tangent(theta0).norm() * p1.extension_per_theta(theta0).abs();
    assert!(
        (leaves - rates_mps[0]).abs() < 1e-9 * rates_mps[0],
        "{leaves} vs {}",
        rates_mps[0]
    );
    assert!(r.best.variables[0].lower.is_none());
}

/// With leg mass the periodic first knot is what the whole robot's touchdown leaves on the
/// periodic orbit: a long simulated run of the returned design has no speed jump at its
/// middle touchdowns (simulate's own impact, on its own fixed point over the finite run's
/// schedule), while the massless gain would leave one.
#[test]
fn periodic_optimum_with_leg_mass_starts_at_the_rate_the_touchdown_leaves() {
    let mut d = feasible_72();
    d.robot.leg_mass_kg = 0.5;
    d.robot.leg_length_m = 0.7;
    d.gait.impact_model = ImpactModel::RigidBody;
    let o = Options {
        periodic: true,
        starts: 1,
        max_evaluations: 12,
        ..small(Objective::AverageSpeed, 3)
    };
    let r = run(&d, &o);
    let Profile::Spline { rates_mps } = &r.best.design.gait.profile else {
        panic!("not a spline");
    };
    let model = Model::new(&d.robot, &r.best.design.gait).unwrap();
    let params = SimulationParams {
        cycles: 25,
        sample_rate_hz: 0.0,
        ..SimulationParams::default()
    };
    let sim = simulate(&model, &params).unwrap();
    assert_eq!(sim.outcome.status, Status::Completed);
    for c in &sim.cycles[11..14] {
        let jump = c.touchdown_speed_jump_mps.unwrap();
        assert!(jump.abs() < 1e-9, "cycle {}: jump {jump}", c.index);
    }
    let massless = optimize::touchdown_rate_gain(&model) * rates_mps[rates_mps.len() - 1];
    assert!(
        (massless - rates_mps[0]).abs() > 1e-4,
        "{massless} vs {}",
        rates_mps[0]
    );
}

#[test]
fn deterministic_whatever_the_thread_count() {
    let d = feasible_72();
    let o = small(Objective::AverageSpeed, 3);
    let pool = |n| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
    };
    let a = pool(1).install(|| run(&d, &o));
    let b = pool(2).install(|| run(&d, &o));
    let c = pool(2).install(|| run(&d, &o));
    assert_eq!(format!("{a:?}"), format!("{b:?}"));
    assert_eq!(format!("{b:?}"), format!("{c:?}"));
}

#[test]
fn no_feasible_design_returns_the_least_infeasible_with_its_failing_checks() {
    // The paper's Simulation 2 cannot start: the rear leg would protrude more than it can,
    // whatever the rate.
    let mut d = paper_min_friction();
    d.gait.theta0_deg = 80.0;
    let r = run(&d, &small(Objective::AverageSpeed, 2));
    assert!(!r.feasible);
    assert!(r.improvement.is_none() && r.constant_rate.is_none());
    let failing: Vec<_> = r.best.evaluation.failing().map(|c| c.kind).collect();
    assert!(failing.contains(&CheckKind::LegTravel), "{failing:?}");
}

#[test]
fn bad_options_are_one_clear_error() {
    let d = feasible_72();
    let err = |o: Options| optimize::optimize(&d, &o, &set_key, &|_| {}).unwrap_err();
    let base = small(Objective::AverageSpeed, 2);
    let free = |key: &str, lower, upper| Options {
        free: vec![FreeKey {
            key: key.into(),
            lower,
            upper,
            start: None,
        }],
        ..base.clone()
    };
    assert_eq!(
        err(free("robot.nonsense", 1.0, 2.0)).field,
        "free.robot.nonsense"
    );
    let e = err(free("gait.theta0_deg", 75.0, 75.0));
    assert!(e.allowed.contains("LO < HI"), "{e}");
    let e = err(free("gait.theta0_deg", 70.0, 95.0));
    assert!(e.to_string().contains("gait.theta0_deg"), "{e}");
    assert_eq!(
        err(Options {
            knots: 13,
            ..base.clone()
        })
        .field,
        "knots"
    );
    assert_eq!(
        err(Options {
            periodic: true,
            knots: 1,
            ..base.clone()
        })
        .field,
        "knots"
    );
    assert_eq!(
        err(Options {
            rate_bounds: (0.3, 0.2),
            ..base.clone()
        })
        .field,
        "rate_bounds"
    );
    let e = err(Options {
        margins: Margins {
            checks: vec![(CheckKind::Friction, -1.0)],
            apex_margin: None,
        },
        ..base.clone()
    });
    assert_eq!(e.field, "margin.friction");
    assert!("speed".parse::<CheckKind>().is_err());
    let e = err(Options {
        margins: Margins {
            checks: vec![(CheckKind::ActuatorForceLimit, 1.0)],
            apex_margin: None,
        },
        ..base.clone()
    });
    assert!(
        e.allowed.contains("not part of this config's verdict"),
        "{e}"
    );
    assert!("fastest".parse::<Objective>().is_err());
    assert_eq!(
        "cost-of-transport".parse::<Objective>().unwrap(),
        Objective::CostOfTransport
    );
}

#[test]
fn check_scales_are_the_documented_ones() {
    let d = paper_min_friction();
    let model = Model::new(&d.robot, &d.gait).unwrap();
    let f = &d.forces;
    assert_eq!(
        check_scale(CheckKind::NormalForce, &model, f, 1.0),
        5.0 * 9.81
    );
    assert_eq!(check_scale(CheckKind::Friction, &model, f, 1.0), 0.8);
    assert_eq!(check_scale(CheckKind::Theta0Range, &model, f, 1.0), 30.0);
    assert_eq!(check_scale(CheckKind::LegTravel, &model, f, 1.0), 0.3);
    assert_eq!(
        check_scale(CheckKind::CoreGroundClearance, &model, f, 1.0),
        0.15
    );
    assert_eq!(check_scale(CheckKind::Phase2Energy, &model, f, 0.7), 0.7);
    // The phase2_energy scale is the need: margin / scale + 1 = speed / need.
    let e = evaluate(&d, &Margins::default()).unwrap();
    let p2 = e
        .checks
        .iter()
        .find(|c| c.kind == CheckKind::Phase2Energy)
        .unwrap();
    let need = p2.scale;
    let sim = simulate(&model, &SimulationParams::default()).unwrap();
    let speed = sim.cycles[0].speed_before_braking_mps;
    assert!(
        (speed - need - p2.margin).abs() < 1e-12,
        "{speed} {need} {}",
        p2.margin
    );
    assert_eq!(
        e.robustness,
        e.checks
            .iter()
            .map(|c| c.normalised)
            .fold(f64::INFINITY, f64::min)
    );
}

#[test]
fn free_keys_are_set_through_the_key_table() {
    use diametral::keys::{self, Config};
    let d = paper_min_friction();
    let mut n = 0;
    for spec in keys::numeric_keys("constant_rate") {
        if spec.path.starts_with("gait.profile") || spec.path.starts_with("simulation.") {
            continue;
        }
        let Some(v) = keys::get_key(&Config::from(d.clone()), spec.path) else {
            continue;
        };
        let target = if spec.path == "robot.legs" {
            4.0
        } else {
            v * 1.01
        };
        let mut e = d.clone();
        set_key(&mut e, spec.path, target).unwrap();
        assert_eq!(
            keys::get_key(&Config::from(e.clone()), spec.path),
            Some(target),
            "{}",
            spec.path
        );
        // Only that key changed.
        let mut c = Config::from(d.clone());
        keys::set_key(&mut c, spec.path, target).unwrap();
        assert_eq!(Design::from(c), e, "{}", spec.path);
        n += 1;
    }
    assert!(n >= 10, "{n} keys");
    // Unknown keys and keys of another profile kind: the key table's messages.
    let mut e = d.clone();
    let err = set_key(&mut e, "robot.wheels", 1.0).unwrap_err();
    let mut c = Config::from(d.clone());
    assert_eq!(
        err,
        keys::set_key(&mut c, "robot.wheels", 1.0)
            .unwrap_err()
            .to_string()
    );
    assert!(err.contains("robot.wheels"), "{err}");
    let err = set_key(&mut e, "gait.profile.acceleration_mps2", 1.0).unwrap_err();
    assert!(err.contains("constant_rate"), "{err}");
    assert_eq!(e, d, "a refused key leaves the design as it was");
}
