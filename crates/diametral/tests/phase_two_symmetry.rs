//! The premise of the verdict's mirrored Phase II force scan (massless legs: only the first
//! half of Phase II is solved, `forces::force_measure`): the pivot's loads at time tau and
//! at T - tau of a Phase II of duration T are equal, under every force model, over the top
//! (beta and 180 deg - beta are mirror images) and after a stall (the fall back retraces the
//! rise). Checked on the solved motion through the time parameterisation and the full
//! inverse dynamics (`ForceSolver::solve`), not the scan's beta grid and lean loads.

use diametral::forces::{ForceSolver, Kinematics, LegForce, kinematics_at};
use diametral::simulation::{Mode, SimulationParams, solve};
use diametral::*;

#[test]
fn phase_two_loads_are_symmetric_about_its_middle() {
    let mut checked = (0, 0);
    for legs in 2u32..=8 {
        let (lo, hi) = theta0_range_deg(legs);
        for frac in [0.1, 0.5, 0.9] {
            // Slow rates stall, fast ones go over the top.
            for rate in [0.02, 0.3, 1.5] {
                for model in [
                    ForceModel::Particle,
                    ForceModel::MinNorm,
                    ForceModel::MinFriction,
                ] {
                    let robot = Robot {
                        legs,
                        leg_length_m: 1.2,
                        ..Robot::default()
                    };
                    let gait = Gait {
                        theta0_deg: lo + (hi - lo) * frac,
                        profile: Profile::ConstantRate { rate_mps: rate },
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
                    let stalled = !span.completed;
                    let n = legs as usize;
                    let mut solver = ForceSolver::new(&sim.model);
                    let (mut kin, mut legs_f) = (Kinematics::new(n), vec![LegForce::default(); n]);
                    let weight = sim.model.mass.mass_kg * robot.gravity_mps2;
                    let mut loads = |tau: f64| {
                        kinematics_at(&sim, Mode::PhaseTwo, 0, tau, &mut kin);
                        let f = solver.solve(&kin, model, &mut legs_f);
                        assert!(f.contacts[0].is_none());
                        let p = f.contacts[1].expect("the pivot");
                        let axial = legs_f[p.leg as usize - 1].axial_n.abs();
                        (p.normal_n, p.mu_required, axial, p.tangential_n)
                    };
                    for i in 0..=16 {
                        let tau = dur * i as f64 / 32.0;
                        let (a, b) = (loads(tau), loads(dur - tau));
                        // The time inversion of Eq. (19) carries ~1e-12 s; the loads are
                        // smooth in time, so equal to ~1e-10 of the weight.
                        let tol = 1e-9 * weight;
                        assert!(
                            (a.0 - b.0).abs() <= tol,
                            "{legs} {frac} {rate}: {a:?} {b:?}"
                        );
                        assert!(
                            (a.2 - b.2).abs() <= tol,
                            "{legs} {frac} {rate}: {a:?} {b:?}"
                        );
                        if stalled {
                            assert!((a.3 - b.3).abs() <= tol, "{a:?} {b:?}");
                        } else {
                            // Mirror image: the tangential force changes sign.
                            assert!((a.3 + b.3).abs() <= tol, "{a:?} {b:?}");
                        }
                        if a.0 > 1e-3 * weight {
                            assert!(
                                (a.1 - b.1).abs() <= 1e-9 * (1.0 + a.1.abs()) * weight / a.0,
                                "{legs} {frac} {rate}: {a:?} {b:?}"
                            );
                        }
                    }
                    if stalled {
                        checked.1 += 1;
                    } else {
                        checked.0 += 1;
                    }
                }
            }
        }
    }
    // Both kinds of Phase II were checked.
    assert!(checked.0 >= 20 && checked.1 >= 20, "{checked:?}");
}
