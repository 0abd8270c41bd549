//! The force checks' worst values against a dense brute-force scan: every mode of every
//! cycle of the full run sampled at 20,000 instants uniform in *time* (the checks scan
//! Phase II uniformly in beta, and solve only the distinct cycles), then the best dense
//! sample refined by a plain golden-section search between its neighbours (the dense
//! optimum). The verdict's refined extremes must be within 1e-9 (relative) of the dense
//! optimum and never less extreme than any dense sample.

use diametral::forces::{ForceSolver, Kinematics, LegForce, analyze_forces, kinematics_at};
use diametral::simulation::{Mode, Motion, solve};
use diametral::*;

mod common;
use common::{Lcg, golden_max};

const DENSE: usize = 20_000;

/// The four quantities of the force checks at one instant, as numbers to maximise: the
/// least normal force negated, the largest friction ratio (contacts with n > 0), the largest
/// |F_m| and the largest |p-dot|.
#[allow(clippy::too_many_arguments)]
fn quantities(
    m: &Motion,
    solver: &mut ForceSolver,
    model: ForceModel,
    mode: Mode,
    c: u32,
    tau: f64,
    kin: &mut Kinematics,
    legs: &mut [LegForce],
) -> [f64; 4] {
    kinematics_at(m, mode, c, tau, kin);
    let f = solver.solve(kin, model, legs);
    let mut q = [f64::NEG_INFINITY; 4];
    for ct in f.contacts.iter().flatten() {
        q[0] = q[0].max(-ct.normal_n);
        if ct.normal_n > 0.0 {
            q[1] = q[1].max(ct.mu_required);
        }
    }
    for (l, lm) in legs.iter().zip(&kin.legs) {
        q[2] = q[2].max(l.axial_n.abs());
        q[3] = q[3].max(lm.rate_mps.abs());
    }
    q
}

/// Per quantity: (largest dense sample, dense optimum).
fn dense(m: &Motion, model: ForceModel) -> [(f64, f64); 4] {
    let n = m.model.robot.legs as usize;
    let mut kin = Kinematics::new(n);
    let mut legs = vec![LegForce::default(); n];
    let mut solver = ForceSolver::new(&m.model);
    // Per quantity: best value and where (cycle, mode, tau, step).
    let mut best = [(f64::NEG_INFINITY, 0u32, Mode::PhaseOne, 0.0f64, 0.0f64); 4];
    for (ci, span) in m.spans.iter().enumerate() {
        let c = ci as u32;
        for (mode, dur) in [
            (Mode::PhaseOne, span.t1e - span.t1s),
            (Mode::PhaseTwo, span.t2e - span.t1e),
        ] {
            if dur <= 0.0 {
                continue;
            }
            let h = dur / DENSE as f64;
            for i in 0..=DENSE {
                let tau = if i == DENSE { dur } else { i as f64 * h };
                let q = quantities(m, &mut solver, model, mode, c, tau, &mut kin, &mut legs);
                for k in 0..4 {
                    if q[k] > best[k].0 {
                        best[k] = (q[k], c, mode, tau, h);
                    }
                }
            }
        }
    }
    let mut out = [(0.0, 0.0); 4];
    for k in 0..4 {
        let (v, c, mode, tau, h) = best[k];
        let span = m.spans[c as usize];
        let dur = match mode {
            Mode::PhaseOne => span.t1e - span.t1s,
            Mode::PhaseTwo => span.t2e - span.t1e,
        };
        // Golden section on the aggregate between the neighbouring dense samples.
        let f = |x: f64| quantities(m, &mut solver, model, mode, c, x, &mut kin, &mut legs)[k];
        let (a, b) = ((tau - h).max(0.0), (tau + h).min(dur));
        out[k] = (v, v.max(golden_max(f, a, b)));
    }
    out
}

#[test]
fn refined_force_extremes_equal_the_dense_optimum() {
    let mut rng = Lcg(0x5eed_f0c3);
    let models = [
        ForceModel::Particle,
        ForceModel::MinNorm,
        ForceModel::MinFriction,
    ];
    let mut cases = 0;
    let mut attempts = 0;
    while cases < 14 && attempts < 200 {
        attempts += 1;
        let legs = 2 + (rng.next() * 5.0) as u32;
        let (lo, hi) = theta0_range_deg(legs);
        let rate = rng.range(0.15, 0.7);
        let profile = match (rng.next() * 4.0) as u32 {
            0 => Profile::ConstantRate { rate_mps: rate },
            1 => Profile::Smooth {
                start_rate_mps: rng.range(0.0, 1.0) * rate,
                end_rate_mps: rate,
                duration_s: None,
            },
            2 => Profile::ConstantAcceleration {
                start_rate_mps: rate,
                acceleration_mps2: rng.range(-0.3, 2.0) * rate,
            },
            _ => Profile::Spline {
                rates_mps: (0..4).map(|_| rng.range(0.5, 1.5) * rate).collect(),
            },
        };
        let robot = Robot {
            legs,
            leg_length_m: rng.range(0.9, 1.4),
            core_inertia_kgm2: Some(rng.range(0.02, 0.1)),
            leg_mass_kg: if rng.next() < 0.3 {
                rng.range(0.05, 0.4)
            } else {
                0.0
            },
            ..Robot::default()
        };
        let gait = Gait {
            theta0_deg: rng.range(lo + 0.1 * (hi - lo), hi - 0.1 * (hi - lo)),
            profile,
            ..Gait::default()
        };
        let Ok(model) = Model::new(&robot, &gait) else {
            continue;
        };
        let params = SimulationParams {
            cycles: 2 + (rng.next() * 2.0) as u32,
            sample_rate_hz: 0.0,
            check_points_per_mode: 64,
        };
        let config = ForceConfig {
            model: models[cases % 3],
            max_actuator_force_n: Some(1e6),
            max_actuator_speed_mps: Some(1e6),
        };
        let (verdict, Some(_)) = evaluate_run(
            &model,
            &params,
            Some(&config),
            &RunOptions::default(),
            &mut Workspace::default(),
        )
        .unwrap() else {
            continue;
        };
        let f = verdict.forces.unwrap();
        // Every cycle of the run (with leg mass: the motion solved with the legs' inertia).
        let full = if robot.leg_mass_kg > 0.0 {
            diametral::motion::run_legs::solve_with_legs(&model, &params).motion
        } else {
            solve(&model, &params)
        };
        let d = dense(&full, config.model);
        let got = [
            -f.min_normal_force_n.value,
            f.max_mu_required.value,
            f.max_actuator_force_n.value,
            f.max_actuator_speed_mps.value,
        ];
        let label = format!("{robot:?} {gait:?} {params:?} {:?}", config.model);
        for k in 0..4 {
            // The friction ratio is unbounded where a normal force reaches zero: compared
            // only when every contact stays loaded.
            if k == 1 && (d[0].1 > -1e-3 || f.nonpositive_normal_instants > 0) {
                continue;
            }
            let (sample, optimum) = d[k];
            let scale = optimum.abs().max(1e-3);
            assert!(
                got[k] >= sample - 1e-12 * scale,
                "quantity {k}: {} below a dense sample {sample}: {label}",
                got[k]
            );
            assert!(
                (got[k] - optimum).abs() <= 1e-9 * scale,
                "quantity {k}: {} vs dense optimum {optimum} ({:e}): {label}",
                got[k],
                (got[k] - optimum) / scale
            );
        }
        cases += 1;
    }
    assert_eq!(
        cases, 14,
        "only {cases} runs started in {attempts} attempts"
    );
}

/// The peaks of every mode of every cycle, per component (each leg's largest |F_m|) and per
/// quantity (least normal force, largest friction ratio, largest |p-dot|), from the force
/// analysis, which refines every bracket of its scan (the mode ends included: an end is
/// searched only where the quantity rises into the mode from it), against a dense scan of
/// that mode uniform in time, refined around its best sample: within 1e-9 and never below
/// a dense sample.
#[test]
fn every_modes_refined_peaks_equal_a_dense_scan_of_the_mode() {
    const PER_MODE: usize = 3_000;
    let mut rng = Lcg(0xd15c_0bed);
    let mut cases = 0;
    let mut attempts = 0;
    while cases < 8 && attempts < 200 {
        attempts += 1;
        let legs = 2 + (rng.next() * 6.0) as u32;
        let (lo, hi) = theta0_range_deg(legs);
        let rate = rng.range(0.15, 0.7);
        let profile = if rng.next() < 0.5 {
            Profile::ConstantRate { rate_mps: rate }
        } else {
            Profile::Smooth {
                start_rate_mps: rng.range(0.0, 1.0) * rate,
                end_rate_mps: rate,
                duration_s: None,
            }
        };
        let robot = Robot {
            legs,
            leg_length_m: rng.range(0.9, 1.4),
            core_inertia_kgm2: Some(rng.range(0.02, 0.1)),
            ..Robot::default()
        };
        let gait = Gait {
            theta0_deg: rng.range(lo + 0.1 * (hi - lo), hi - 0.1 * (hi - lo)),
            profile,
            ..Gait::default()
        };
        let Ok(model) = Model::new(&robot, &gait) else {
            continue;
        };
        let params = SimulationParams {
            cycles: 2,
            sample_rate_hz: 0.0,
            check_points_per_mode: 64,
        };
        let sim = solve(&model, &params);
        if sim.spans.is_empty() {
            continue;
        }
        let fm = [
            ForceModel::Particle,
            ForceModel::MinNorm,
            ForceModel::MinFriction,
        ][cases % 3];
        let config = ForceConfig {
            model: fm,
            ..ForceConfig::default()
        };
        let an = analyze_forces(&sim, &config).unwrap();
        let n = legs as usize;
        let mut kin = Kinematics::new(n);
        let mut lf = vec![LegForce::default(); n];
        let mut solver = ForceSolver::new(&sim.model);
        let label = format!("{robot:?} {gait:?} {fm:?}");
        for (ci, span) in sim.spans.iter().enumerate() {
            let c = ci as u32;
            for (mode, dur, peaks) in [
                (Mode::PhaseOne, span.t1e - span.t1s, &an.cycles[ci].phase1),
                (Mode::PhaseTwo, span.t2e - span.t1e, &an.cycles[ci].phase2),
            ] {
                if dur <= 0.0 {
                    continue;
                }
                // Components: least normal (negated), largest mu, largest speed, then each
                // leg's |F_m|.
                let mut comps = |tau: f64| -> Vec<f64> {
                    kinematics_at(&sim, mode, c, tau, &mut kin);
                    let f = solver.solve(&kin, fm, &mut lf);
                    let mut v = vec![f64::NEG_INFINITY; 3 + n];
                    for ct in f.contacts.iter().flatten() {
                        v[0] = v[0].max(-ct.normal_n);
                        if ct.normal_n > 0.0 {
                            v[1] = v[1].max(ct.mu_required);
                        }
                    }
                    for (k, (l, lm)) in lf.iter().zip(&kin.legs).enumerate() {
                        v[2] = v[2].max(lm.rate_mps.abs());
                        v[3 + k] = l.axial_n.abs();
                    }
                    v
                };
                let h = dur / PER_MODE as f64;
                let mut best = vec![(f64::NEG_INFINITY, 0.0f64); 3 + n];
                for i in 0..=PER_MODE {
                    let tau = if i == PER_MODE { dur } else { i as f64 * h };
                    for (b, v) in best.iter_mut().zip(comps(tau)) {
                        if v > b.0 {
                            *b = (v, tau);
                        }
                    }
                }
                let got: Vec<f64> = [
                    -peaks.min_normal_force_n.value,
                    peaks.max_mu_required.value,
                    peaks.max_actuator_speed_mps.value,
                ]
                .into_iter()
                .chain(peaks.actuator_force_by_leg_n.iter().copied())
                .collect();
                for (k, &(sample, tau)) in best.iter().enumerate() {
                    // The friction ratio only where every contact stays loaded.
                    if k == 1 && (best[0].0 > -1e-3 || !sample.is_finite()) {
                        continue;
                    }
                    let optimum = sample.max(golden_max(
                        |x| comps(x)[k],
                        (tau - h).max(0.0),
                        (tau + h).min(dur),
                    ));
                    let scale = optimum.abs().max(1e-3);
                    assert!(
                        got[k] >= sample - 1e-12 * scale,
                        "cycle {c} {mode:?} component {k}: {} below a dense sample {sample}: {label}",
                        got[k]
                    );
                    assert!(
                        (got[k] - optimum).abs() <= 1e-9 * scale,
                        "cycle {c} {mode:?} component {k}: {} vs dense optimum {optimum} ({:e}): {label}",
                        got[k],
                        (got[k] - optimum) / scale
                    );
                }
            }
        }
        cases += 1;
    }
    assert_eq!(cases, 8, "only {cases} runs started in {attempts} attempts");
}

/// The instant reported for a smooth refined peak is the true arg-max, to far better than a
/// value search can locate it (~1e-8 of the mode, the square root of the rounding): the
/// largest |F_m| of feasible-72 (docs/examples/feasible-72.toml, in Phase II of cycle 0)
/// against an independent location, Richardson's extrapolation (h -> 0) of the vertices of
/// parabolas through |F_m| at t - h, t, t + h (h = 4e-4, 2e-4 s) from the full inverse
/// dynamics in time. The reported instant agrees within 1e-10 s, and so does the verdict's.
#[test]
fn a_refined_peak_is_reported_at_its_true_instant() {
    let robot = Robot {
        friction_coefficient: 0.8,
        ..common::paper_robot()
    };
    let gait = common::gait(72.0, 0.22);
    let model = Model::new(&robot, &gait).unwrap();
    let params = SimulationParams {
        cycles: 1,
        sample_rate_hz: 0.0,
        check_points_per_mode: 64,
    };
    let config = ForceConfig {
        model: ForceModel::MinNorm,
        max_actuator_force_n: Some(1e6),
        max_actuator_speed_mps: None,
    };
    let sim = solve(&model, &params);
    let an = analyze_forces(&sim, &config).unwrap();
    let peak = an.run.all.max_actuator_force_n;
    let (t_peak, leg) = (peak.time_s.unwrap(), peak.index.unwrap() as usize - 1);
    let span = sim.spans[0];
    assert!(
        t_peak > span.t1e && t_peak < span.t2e,
        "a Phase II peak: {peak:?}"
    );
    let mut solver = ForceSolver::new(&sim.model);
    let mut kin = Kinematics::new(3);
    let mut legs = vec![LegForce::default(); 3];
    let mut force = |t: f64| {
        kinematics_at(&sim, Mode::PhaseTwo, 0, t - span.t1e, &mut kin);
        solver.solve(&kin, config.model, &mut legs);
        legs[leg].axial_n.abs()
    };
    let mut vertex = |t: f64, h: f64| {
        let (l, m, r) = (force(t - h), force(t), force(t + h));
        t + 0.5 * h * (l - r) / (l + r - 2.0 * m)
    };
    // Two rounds: the second centred on the first's estimate.
    let mut t = t_peak;
    for _ in 0..2 {
        let (v1, v2) = (vertex(t, 4e-4), vertex(t, 2e-4));
        t = (4.0 * v2 - v1) / 3.0;
    }
    assert!(
        (t_peak - t).abs() <= 1e-10,
        "reported {t_peak} vs {t}: {:e} s",
        t_peak - t
    );
    let (verdict, _) = evaluate_run(
        &model,
        &params,
        Some(&config),
        &RunOptions::default(),
        &mut Workspace::default(),
    )
    .unwrap();
    let v = verdict.forces.unwrap().max_actuator_force_n;
    assert_eq!(v.index, peak.index);
    let tv = v.time_s.unwrap();
    assert!(
        (tv - t).abs() <= 1e-10,
        "verdict {tv} vs {t}: {:e} s",
        tv - t
    );
}
