//! The closed-form instants of the pivot's extremes in a Phase II of massless legs
//! (`forces::pivot`, which the verdict evaluates instead of scanning the mode) against a
//! brute-force search: the loads of the full inverse dynamics (`ForceSolver::solve`) at
//! 2,001 instants uniform in time over the whole Phase II (the rise and the fall or the
//! descent), every local extreme of that series polished by golden-section search in time.
//! Random designs (N = 2..8, theta0 over its range, rates that stall and that go over the
//! top, three force models).

mod common;

use common::{Lcg, golden_max};
use diametral::forces::pivot::{MAX_CANDIDATES, Rise};
use diametral::forces::refine::fill_at_param_with;
use diametral::forces::{ForceSolver, Kinematics, LegForce, kinematics_at};
use diametral::simulation::{Mode, SimulationParams, solve};
use diametral::*;

/// (normal force, friction ratio, |F_m| of the pivot leg) at an instant.
type Loads = (f64, f64, f64);

#[test]
fn the_closed_form_instants_hold_every_extreme_of_the_pivots_loads() {
    let mut rng = Lcg(0x005e_ed0f_9107);
    let mut checked = (0, 0);
    let mut with_interior_mu = 0;
    for case in 0..320u32 {
        let legs = 2 + (case / 2) % 7;
        let (lo, hi) = theta0_range_deg(legs);
        let model = [
            ForceModel::Particle,
            ForceModel::MinNorm,
            ForceModel::MinFriction,
        ][(case / 14) as usize % 3];
        let robot = Robot {
            legs,
            leg_length_m: rng.range(0.8, 1.6),
            core_radius_m: rng.range(0.1, 0.3),
            ..Robot::default()
        };
        let gait = Gait {
            theta0_deg: rng.range(lo, hi),
            // Slow rates stall, fast ones go over the top.
            profile: Profile::ConstantRate {
                rate_mps: if case % 2 == 0 {
                    rng.range(0.02, 0.3)
                } else {
                    rng.range(0.3, 2.0)
                },
            },
            ..Gait::default()
        };
        let Ok(m) = Model::new(&robot, &gait) else {
            continue;
        };
        let params = SimulationParams {
            cycles: 1,
            sample_rate_hz: 0.0,
            check_points_per_mode: 16,
        };
        let sim = solve(&m, &params);
        let Some(span) = sim.spans.first() else {
            continue;
        };
        let dur = span.t2e - span.t1e;
        if dur <= 0.0 {
            continue;
        }
        let g = robot.gravity_mps2;
        let weight = sim.model.mass.mass_kg * g;
        let n = legs as usize;
        let mut solver = ForceSolver::new(&sim.model);
        let (mut kin, mut legs_f) = (Kinematics::new(n), vec![LegForce::default(); n]);
        // The brute force: the full solve at a time of Phase II.
        let mut full = |tau: f64| -> Loads {
            kinematics_at(&sim, Mode::PhaseTwo, 0, tau, &mut kin);
            let f = solver.solve(&kin, model, &mut legs_f);
            let p = f.contacts[1].expect("the pivot");
            (
                p.normal_n,
                p.mu_required,
                legs_f[p.leg as usize - 1].axial_n.abs(),
            )
        };
        let samples: Vec<Loads> = (0..=2000).map(|i| full(dur * i as f64 / 2000.0)).collect();
        // Only where every instant is loaded (the verdict scans the others).
        if samples.iter().any(|s| s.0 <= 1e-3 * weight) {
            continue;
        }
        let quantity = |l: Loads, q: usize| [-l.0, l.1, l.2][q];
        let mut brute = [f64::NEG_INFINITY; 3];
        for (q, b) in brute.iter_mut().enumerate() {
            let vals: Vec<f64> = samples.iter().map(|&l| quantity(l, q)).collect();
            for i in 0..vals.len() {
                let left = if i > 0 {
                    vals[i - 1]
                } else {
                    f64::NEG_INFINITY
                };
                let right = vals.get(i + 1).copied().unwrap_or(f64::NEG_INFINITY);
                if vals[i] < left || vals[i] < right {
                    continue;
                }
                *b = b.max(vals[i]);
                let (a, c) = (i.saturating_sub(1), (i + 1).min(vals.len() - 1));
                if a < c {
                    let v = golden_max(
                        |t| quantity(full(t), q),
                        dur * a as f64 / 2000.0,
                        dur * c as f64 / 2000.0,
                    );
                    *b = b.max(v);
                }
            }
        }
        // The closed form: the loads of the verdict's lean instants at the candidates.
        let rise = Rise::of(&span.phase_two, g).expect("a Phase II with a rise");
        let mut params_n = [0.0; MAX_CANDIDATES];
        let mut params_f = [0.0; MAX_CANDIDATES];
        let (kn, kf) = (
            rise.normal_params(&mut params_n),
            rise.friction_params(&mut params_f),
        );
        let mut lean_solver = ForceSolver::new(&sim.model);
        let mut lean_kin = Kinematics::new(n);
        let mut closed = [f64::NEG_INFINITY; 3];
        let mut mu_at_ends = f64::NEG_INFINITY;
        for (k, &s) in params_n[..kn].iter().chain(&params_f[..kf]).enumerate() {
            assert!((0.0..=0.5).contains(&s), "{s}");
            fill_at_param_with(&sim, 0, Mode::PhaseTwo, s, &mut lean_kin, true);
            let l = lean_solver.contact_loads(&lean_kin, model)[1].expect("the pivot");
            let loads = (l.normal_n, l.mu_required, l.axial_abs_n);
            for (q, c) in closed.iter_mut().enumerate() {
                *c = c.max(quantity(loads, q));
            }
            if k < kn {
                mu_at_ends = mu_at_ends.max(loads.1);
            }
        }
        // The friction ratio's largest value inside, not at an end or the normal's vertex.
        if mu_at_ends < brute[1] * (1.0 - 1e-6) {
            with_interior_mu += 1;
        }
        for q in 0..3 {
            // Forces to 1e-10 of the weight, the friction ratio to 1e-10 relative.
            let scale = if q == 1 {
                brute[q].abs().max(1e-3)
            } else {
                weight
            };
            assert!(
                (closed[q] - brute[q]).abs() <= 1e-10 * scale,
                "case {case} (N {legs}, {:?}, quantity {q}): closed {} brute {}",
                sim.outcome.status,
                closed[q],
                brute[q]
            );
        }
        if span.completed {
            checked.0 += 1;
        } else {
            checked.1 += 1;
        }
    }
    // Both kinds of Phase II were checked, and designs whose largest friction ratio is at
    // an interior root of the quartic.
    eprintln!(
        "over the top {}, stalls {}, largest mu inside {with_interior_mu}",
        checked.0, checked.1
    );
    assert!(checked.0 >= 15 && checked.1 >= 15, "{checked:?}");
    assert!(with_interior_mu >= 3, "{with_interior_mu}");
}

/// Where the pivot unloads (a hop in Phase II) the verdict keeps its scan's rules from the
/// closed forms (`force_measure`: the scan instants with n <= 0 counted, the friction ratio
/// the largest over the loaded scan instants): against the output analysis, which solves every
/// scan instant of the mode in full (`analyze_forces`), for even and odd scan counts, three
/// models, N = 2..8, one and two cycles. The count is exact; the extremes agree in value and
/// instant.
#[test]
fn an_unloading_pivot_gets_the_verdict_of_its_full_scan() {
    use diametral::forces::{ForceConfig, ForceWorkspace, analyze_forces, force_measure};
    let mut rng = Lcg(0x0070_0fa5_7e57);
    let mut hops = 0;
    let mut ws = ForceWorkspace::default();
    for case in 0..120u32 {
        let legs = 2 + case % 7;
        let (lo, hi) = theta0_range_deg(legs);
        let model = [
            ForceModel::Particle,
            ForceModel::MinNorm,
            ForceModel::MinFriction,
        ][(case / 7) as usize % 3];
        let robot = Robot {
            legs,
            leg_length_m: rng.range(0.8, 1.6),
            ..Robot::default()
        };
        let gait = Gait {
            theta0_deg: rng.range(lo, hi),
            profile: Profile::ConstantRate {
                rate_mps: rng.range(0.3, 2.5),
            },
            ..Gait::default()
        };
        let Ok(m) = Model::new(&robot, &gait) else {
            continue;
        };
        let params = SimulationParams {
            cycles: 1 + case % 2,
            sample_rate_hz: 0.0,
            check_points_per_mode: [8, 9, 16, 17, 31, 64][case as usize % 6],
        };
        let sim = solve(&m, &params);
        let config = ForceConfig {
            model,
            ..ForceConfig::default()
        };
        let f = force_measure(&sim, &config, &mut ws);
        let an = analyze_forces(&sim, &config).unwrap();
        let need = an.models.iter().find(|m| m.chosen).unwrap();
        assert_eq!(
            f.nonpositive_normal_instants, need.nonpositive_normal_instants,
            "case {case}"
        );
        let weight = sim.model.mass.mass_kg * robot.gravity_mps2;
        let (a, b) = (f.min_normal_force_n.finalized(), need.min_normal_force_n);
        assert!(
            (a.value - b.value).abs() <= 1e-10 * weight,
            "case {case}: {a:?} {b:?}"
        );
        let (a, b) = (f.max_mu_required.finalized(), need.max_mu_required);
        assert!(
            (a.value - b.value).abs() <= 1e-10 * b.value.abs().max(1.0),
            "case {case}: {a:?} {b:?}"
        );
        assert!(
            (a.time_s.unwrap_or(0.0) - b.time_s.unwrap_or(0.0)).abs() < 1e-9,
            "case {case}: {a:?} {b:?}"
        );
        let (a, b) = (
            f.max_actuator_force_n.finalized(),
            an.run.all.max_actuator_force_n,
        );
        assert!(
            (a.value - b.value).abs() <= 1e-10 * weight,
            "case {case}: {a:?} {b:?}"
        );
        if f.nonpositive_normal_instants > 0 && sim.spans.iter().any(|s| s.t2e > s.t1e) {
            hops += 1;
        }
    }
    assert!(hops >= 30, "{hops}");
}
