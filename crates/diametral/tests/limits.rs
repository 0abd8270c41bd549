//! Actuation limits against the closed-form Phase II bound and bracketing simulations.
mod common;

use common::*;
use diametral::limits::{Verdict, actuation_limits, with_parameter};
use diametral::*;

fn verdict(g: &Gait) -> Verdict {
    let m = Model::new(&paper_robot(), g).map_err(|e| e.field)?;
    let sim = simulate(
        &m,
        &SimulationParams {
            cycles: 2,
            sample_rate_hz: 0.0,
            ..SimulationParams::default()
        },
    )
    .map_err(|e| e.field)?;
    match sim.checks.iter().find(|c| !c.ok) {
        Some(c) => Err(c.name().to_string()),
        None if sim.feasible() => Ok(()),
        None => Err(format!("{:?}", sim.outcome.status)),
    }
}

#[test]
fn lower_rate_bound_is_the_corrected_eq5() {
    let g = gait(70.0, 0.25);
    let lim = actuation_limits(&g, 0.01, 20.0, 64, 1e-9, verdict).unwrap();
    // closed form: v_C1- is proportional to the rate; Eq. (5) corrected gives the least rate
    let m = Model::new(&paper_robot(), &g).unwrap();
    let end = m.phase_one.state(m.phase_one.duration_s());
    let speed_per_rate = end.velocity.norm() / 0.25;
    let rho: f64 = 0.3;
    let j = 0.0562 + 5.0 * rho * rho;
    let v_need = (2.0 * 5.0 * 9.81 * rho.powi(3) * (1.0 - 70f64.to_radians().sin()) / j).sqrt()
        / m.geometry.velocity_factor;
    let closed = v_need / speed_per_rate;
    assert_eq!(lim.lower.check, "phase2_energy");
    assert!(
        (lim.lower.value - closed).abs() < 1e-6 * closed,
        "{} vs {closed}",
        lim.lower.value
    );
    // bracketing simulations just inside and just outside
    assert!(verdict(&with_parameter(&g, closed * (1.0 + 1e-6))).is_ok());
    assert_eq!(
        verdict(&with_parameter(&g, closed * (1.0 - 1e-6))),
        Err("phase2_energy".to_string())
    );
    eprintln!("{lim:?}");
}

use diametral::keys::Config;
use diametral::limits::{LimitsSearch, Window, config_limits};
use proptest::prelude::*;

/// The four-legs preset (N = 4, theta0 = 75 deg, the paper's robot and forces).
fn four_legs(theta0: f64, rate: f64) -> Config {
    let mut c = Config {
        robot: paper_robot(),
        gait: gait(theta0, rate),
        ..Config::default()
    };
    c.robot.legs = 4;
    c.forces.model = diametral::ForceModel::Particle;
    c
}

/// Whether `simulate` (the full run with its force checks) calls the config feasible.
fn simulate_feasible(c: &Config) -> bool {
    let Ok(model) = c.validate() else {
        return false;
    };
    let (sim, _) = diametral::simulate_with_forces(&model, &c.simulation, &c.forces).unwrap();
    sim.feasible()
}

fn inside(windows: &[Window], v: f64) -> bool {
    windows
        .iter()
        .any(|w| v >= w.lower.value * (1.0 - 1e-6) && v <= w.upper.value * (1.0 + 1e-6))
}

/// A window narrower than the scan spacing (12 % per step over 0.001..50 m/s): four legs at
/// theta0 = 71.2 deg pass every check only for rates of about 0.1898..0.2095 m/s. The
/// bounds agree with a dense scan of full simulations.
#[test]
fn a_window_between_scan_points_is_found() {
    let c = four_legs(71.2, 0.2);
    assert!(simulate_feasible(&c), "rate 0.2 is feasible");
    let out = config_limits(&c, &LimitsSearch::for_profile(&c.gait.profile), |_| ());
    assert!(out.complete);
    let lim = out.limits.expect("a feasible window");
    assert_eq!(lim.windows.len(), 1, "{lim:?}");
    let w = &lim.windows[0];
    assert!(w.lower.value < 0.2 && 0.2 < w.upper.value, "{w:?}");
    // Dense scan, step 0.0001 m/s: the feasible rates span the window to within a step.
    let feasible: Vec<f64> = (1800..=2200)
        .map(|i| f64::from(i) * 1e-4)
        .filter(|&r| simulate_feasible(&four_legs(71.2, r)))
        .collect();
    let (lo, hi) = (feasible[0], *feasible.last().unwrap());
    assert!(
        (w.lower.value - lo).abs() <= 1e-4,
        "{} vs {lo}",
        w.lower.value
    );
    assert!(
        (w.upper.value - hi).abs() <= 1e-4,
        "{} vs {hi}",
        w.upper.value
    );
    assert_eq!(w.lower.check, "phase2_energy");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 6, ..ProptestConfig::default() })]

    /// Any rate that `simulate` calls feasible lies inside a reported window (checked on a
    /// dense scan of 300 rates over the feasible neighbourhood), and the middle of every
    /// window is feasible. The designs are drawn where windows are narrow.
    #[test]
    fn every_feasible_rate_is_inside_a_reported_window(
        theta0 in 70.0f64..73.5,
        r10 in 0.12f64..0.18,
        inertia in 0.03f64..0.08,
    ) {
        let mut c = four_legs(theta0, 0.2);
        c.gait.r10_m = r10;
        c.robot.core_inertia_kgm2 = Some(inertia);
        let out = config_limits(&c, &LimitsSearch::for_profile(&c.gait.profile), |_| ());
        prop_assert!(out.complete);
        let windows = out.limits.map(|l| l.windows).unwrap_or_default();
        for w in &windows {
            let mid = (w.lower.value * w.upper.value).sqrt();
            let mut d = c.clone();
            d.gait.profile = Profile::ConstantRate { rate_mps: mid };
            prop_assert!(simulate_feasible(&d), "middle {mid} of {w:?} is not feasible");
        }
        for i in 0..300 {
            let rate = 0.05 * (10f64).powf(f64::from(i) / 300.0); // 0.05 .. 0.5 m/s
            let mut d = c.clone();
            d.gait.profile = Profile::ConstantRate { rate_mps: rate };
            if simulate_feasible(&d) {
                prop_assert!(inside(&windows, rate), "feasible rate {rate} outside {windows:?}");
            }
        }
    }
}
