//! `simulate` and the summary evaluation with leg mass: the verdict, the samples, the events,
//! the checks, the forces and the impulses are those of the motion with leg mass
//! (`motion::run_legs::solve_with_legs`), tested against independent computations (the
//! integrated Phase II itself, the momentum of `energy::momentum`, a bisection of the stall).
mod common;

use common::*;
use diametral::energy::momentum;
use diametral::forces::{ForceConfig, Kinematics, kinematics_at};
use diametral::motion::run_legs::solve_with_legs;
use diametral::simulation::{EventKind, Mode};
use diametral::*;

fn robot(leg_mass: f64) -> Robot {
    Robot {
        leg_mass_kg: leg_mass,
        ..paper_robot()
    }
}

fn params(sample_rate_hz: f64) -> SimulationParams {
    SimulationParams {
        cycles: 3,
        sample_rate_hz,
        ..SimulationParams::default()
    }
}

fn model(mr: f64, rate: f64, im: ImpactModel) -> Model {
    let g = Gait {
        impact_model: im,
        ..gait(70.0, rate)
    };
    Model::new(&robot(mr), &g).unwrap()
}

#[test]
fn simulate_runs_the_motion_with_leg_mass() {
    for (mr, rate) in [(0.5, 0.3), (2.0, 0.3), (1.0, 0.25)] {
        let m = model(mr, rate, ImpactModel::Paper);
        let sim = simulate(&m, &params(200.0)).unwrap();
        let run = solve_with_legs(&m, &params(0.0));
        assert_eq!(sim.outcome.status, run.motion.outcome.status, "M_r {mr}");
        assert_eq!(sim.spans.len(), run.cycles.len());
        assert_eq!(sim.legs.len(), run.cycles.len());
        for (c, (span, lc)) in sim.spans.iter().zip(&run.cycles).enumerate() {
            assert!(
                (span.t2e - span.t1e - lc.phase_two.duration_s).abs() < 1e-12,
                "cycle {c}"
            );
            assert_eq!(span.completed, lc.phase_two.completes());
        }
        // Every Phase II sample is the integrated state (beta, beta-dot), not Eq. (19).
        let mut n2 = 0;
        for s in sim.samples.iter().filter(|s| s.mode == Mode::PhaseTwo) {
            let span = &sim.spans[s.cycle as usize];
            let lc = &run.cycles[s.cycle as usize];
            let st = lc.phase_two.state(s.t_s - span.t1e);
            assert!((st.beta - s.beta).abs() < 1e-12, "{} {}", st.beta, s.beta);
            assert!((st.beta_rate - s.beta_rate).abs() < 1e-12);
            n2 += 1;
        }
        assert!(n2 > 20);
        // The stall apex event is the integrated one.
        if sim.outcome.status == Status::Stalled {
            let c = sim.spans.len() - 1;
            let apex = sim
                .samples
                .iter()
                .find(|s| s.event == Some(EventKind::StallApex))
                .expect("stall apex event");
            let PhaseTwoEnd::Stall { apex_time_s, .. } = run.cycles[c].phase_two.end else {
                panic!("not a stall")
            };
            assert!((apex.t_s - (sim.spans[c].t1e + apex_time_s)).abs() < 1e-12);
            assert!(apex.beta_rate.abs() < 1e-9, "{}", apex.beta_rate);
        }
        // The impacts reported are the whole robot's.
        for (rec, lc) in sim.cycles.iter().zip(&run.cycles) {
            assert_eq!(rec.braking_loss_j, lc.braking.loss_j());
            assert_eq!(rec.touchdown_loss_j, lc.touchdown.map(|t| t.loss_j()));
        }
    }
}

#[test]
fn the_residual_couple_vanishes_on_the_motion_with_leg_mass() {
    for mr in [0.5, 2.0] {
        for im in [ImpactModel::Paper, ImpactModel::RigidBody] {
            let m = model(mr, 0.3, im);
            let (sim, an) =
                simulate_with_forces(&m, &params(500.0), &ForceConfig::default()).unwrap();
            assert_eq!(
                sim.outcome.status,
                Status::Completed,
                "{}",
                sim.outcome.reason
            );
            let an = an.unwrap();
            assert!(an.phase2_motion_consistent);
            let peak = an.run.phase2.max_residual_moment_nm.value;
            assert!(peak < 1e-9, "M_r {mr} {im:?}: residual couple {peak} N m");
            let rows = an
                .series
                .samples
                .iter()
                .map(|s| s.residual_moment_nm.abs())
                .fold(0.0, f64::max);
            assert!(rows < 1e-9, "M_r {mr}: rows {rows}");
            // The residual's work vanishes with it.
            for c in &an.energy.cycles {
                assert!(c.phase2_residual_work_j.abs() < 1e-9, "{c:?}");
            }
            // Cross-check of the Phase II motion: the same analysis on the massless motion
            // (the robot with leg mass driven by Eq. 19) leaves a couple.
            let massless = diametral::simulation::solve_with_samples(&m, &params(500.0));
            let a0 = diametral::forces::analyze_forces(&massless, &ForceConfig::default()).unwrap();
            assert!(!a0.phase2_motion_consistent);
            assert!(a0.run.phase2.max_residual_moment_nm.value > 1e-3);
        }
    }
}

/// The transition impulses balance the momentum of core and legs (from `energy::momentum`,
/// an implementation independent of the impulse module's).
#[test]
fn transition_impulses_balance_the_whole_robots_momentum() {
    for im in [ImpactModel::Paper, ImpactModel::RigidBody] {
        let m = model(2.0, 0.3, im);
        let sim = simulate(&m, &params(0.0)).unwrap();
        assert_eq!(sim.outcome.status, Status::Completed);
        let n = 3;
        let p1 = &m.phase_one;
        let mut checked = 0;
        let mut legs_part: f64 = 0.0;
        for t in diametral::impulses::transition_impulses(&sim) {
            let c = t.cycle;
            let span = &sim.spans[c as usize];
            let lc = &sim.legs[c as usize];
            let (mut before, mut after) = (Kinematics::new(n), Kinematics::new(n));
            match t.kind {
                diametral::impulses::TransitionKind::Braking => {
                    kinematics_at(&sim, Mode::PhaseOne, c, span.t1e - span.t1s, &mut before);
                    kinematics_at(&sim, Mode::PhaseTwo, c, 0.0, &mut after);
                }
                diametral::impulses::TransitionKind::Touchdown => {
                    kinematics_at(&sim, Mode::PhaseTwo, c, span.t2e - span.t1e, &mut before);
                    diametral::forces::fill_phase_one(
                        &sim,
                        c + 1,
                        span.t2e,
                        0.0,
                        &p1.state(0.0),
                        &mut after,
                    );
                }
            }
            let (h0, h1) = (momentum(&m, &before), momentum(&m, &after));
            let dp = h1.linear_ns - h0.linear_ns;
            let dh = h1.angular_nms - h0.angular_nms;
            let imp = &t.impulses;
            let contacts: Vec<_> = imp.rear.iter().chain([&imp.front]).collect();
            let sum_n: f64 = contacts.iter().map(|c| c.normal_ns).sum();
            let sum_t: f64 = contacts.iter().map(|c| c.tangential_ns).sum();
            // The impulses take the legs' plans the cycle was integrated with; the run's
            // final schedule (used here) differs by the fixed point's tolerance, 1e-11 s.
            let scale = 1e3 * (1.0 + dp.norm());
            assert!(
                (sum_n - dp.y).abs() < 1e-12 * scale,
                "{} {t:?}",
                sum_n - dp.y
            );
            assert!((sum_t - dp.z).abs() < 1e-12 * scale, "{t:?}");
            let h = before.center.y;
            let moment: f64 = contacts
                .iter()
                .map(|c| c.offset_z_m * c.normal_ns + h * c.tangential_ns)
                .sum();
            // Two contacts explain the whole angular change; braking's one contact leaves
            // the residual, zero for the rigid-body impact (it conserves the angular
            // momentum about Q of core and legs).
            assert!((moment + imp.residual_nms - dh).abs() < 1e-9 * (1.0 + dh.abs()));
            if imp.rear.is_some() || im == ImpactModel::RigidBody {
                assert!(imp.residual_nms.abs() < 1e-12, "{t:?}");
            }
            // The core alone would not balance (somewhere): the legs carry momentum.
            let core = (after.velocity - before.velocity) * m.mass.mass_kg;
            legs_part = legs_part.max((core - dp).norm());
            let _ = lc;
            checked += 1;
        }
        assert_eq!(checked, 6);
        assert!(legs_part > 1e-2, "{legs_part}");
    }
}

fn phase2(mr: f64, im: ImpactModel, cycles: u32, rate: f64) -> (Status, f64, bool) {
    let m = model(mr, rate, im);
    let p = SimulationParams {
        cycles,
        ..params(0.0)
    };
    let (v, _) = evaluate_run(
        &m,
        &p,
        Some(&ForceConfig::default()),
        &RunOptions::default(),
        &mut Workspace::default(),
    )
    .unwrap();
    let c = v
        .values()
        .find(|c| c.kind == CheckKind::Phase2Energy)
        .unwrap();
    (v.status, c.margin, c.ok)
}

/// Bisects the least rate that completes on the outcome; returns (just below, just above).
fn threshold(mr: f64, im: ImpactModel, cycles: u32) -> (f64, f64) {
    let (mut lo, mut hi) = (0.2, 0.4);
    assert_eq!(phase2(mr, im, cycles, lo).0, Status::Stalled);
    assert_eq!(phase2(mr, im, cycles, hi).0, Status::Completed);
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if phase2(mr, im, cycles, mid).0 == Status::Completed {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    (lo, hi)
}

/// The simulated Phase II margin: its sign is the run's outcome, and where the stall is the
/// Phase II's own (one cycle: the plans do not depend on the outcome) it is continuous
/// across it: both sides tend to zero at the least rate found by bisection on the outcome.
#[test]
fn the_phase_two_margin_follows_the_simulated_apex_continuously() {
    let (lo, hi) = threshold(1.0, ImpactModel::RigidBody, 1);
    let (s_lo, m_lo, ok_lo) = phase2(1.0, ImpactModel::RigidBody, 1, lo);
    let (s_hi, m_hi, ok_hi) = phase2(1.0, ImpactModel::RigidBody, 1, hi);
    assert_eq!((s_lo, s_hi), (Status::Stalled, Status::Completed));
    assert!(!ok_lo && ok_hi);
    assert!(m_lo < 0.0 && m_hi > 0.0, "{m_lo} {m_hi}");
    assert!(
        m_lo.abs() < 1e-9 && m_hi.abs() < 1e-9,
        "{m_lo} {m_hi} at {lo}"
    );
    // Away from the threshold the margin grows on both sides, by similar amounts.
    let d = 2e-3;
    let (_, a, _) = phase2(1.0, ImpactModel::RigidBody, 1, hi + d);
    let (_, b, _) = phase2(1.0, ImpactModel::RigidBody, 1, lo - d);
    assert!(a > 0.0 && b < 0.0, "{a} {b}");
    assert!((a / b).abs() > 0.5 && (a / b).abs() < 2.0, "{a} {b}");
}

/// In a run of several cycles the free legs' plans depend on the outcome (a leg aimed at a
/// touchdown that does not happen holds), and the least rate can be a fold of the plans'
/// fixed point: both sides are consistent runs, the margin's sign is the outcome's, and it
/// jumps (documented in `analysis::apex`).
#[test]
fn with_several_cycles_the_stall_is_a_consistent_switch() {
    let (lo, hi) = threshold(1.0, ImpactModel::RigidBody, 3);
    let (s_lo, m_lo, ok_lo) = phase2(1.0, ImpactModel::RigidBody, 3, lo);
    let (s_hi, m_hi, ok_hi) = phase2(1.0, ImpactModel::RigidBody, 3, hi);
    assert_eq!((s_lo, s_hi), (Status::Stalled, Status::Completed));
    assert!(!ok_lo && m_lo < 0.0, "{m_lo}");
    // Just above the fold the fixed point may not converge: then the check fails too.
    assert!(ok_hi == (m_hi > 0.0), "{m_hi}");
    assert!(
        m_lo < -0.01,
        "{m_lo}: the stall below the fold is not marginal"
    );
}

/// The summary evaluation with leg mass is the full simulation's summary.
#[test]
fn summary_only_equals_the_full_simulation_with_leg_mass() {
    let forces = ForceConfig::default();
    for (mr, rate, im) in [
        (0.5, 0.3, ImpactModel::Paper),
        (2.0, 0.3, ImpactModel::RigidBody),
        (1.0, 0.25, ImpactModel::Paper),
        (1.0, 0.6, ImpactModel::RigidBody),
    ] {
        let m = model(mr, rate, im);
        let (sim, an) = simulate_with_forces(&m, &params(0.0), &forces).unwrap();
        let full = DesignSummary::of(&sim, an.as_ref());
        let fast = diametral::evaluate::evaluate_model(&m, &params(0.0), &forces).unwrap();
        assert_eq!(format!("{full:?}"), format!("{fast:?}"));
    }
}

/// `design limits` with leg mass: its least rate agrees with a bisection on `simulate`'s
/// verdict (the full run with its force checks), and the check it names fails just below.
#[test]
fn design_limits_least_rate_with_leg_mass_agrees_with_simulate() {
    use diametral::keys::Config;
    use diametral::limits::{LimitsSearch, Probe, find_limits, probe};
    {
        let im = ImpactModel::RigidBody;
        let mut c = Config {
            robot: robot(2.0),
            gait: Gait {
                impact_model: im,
                ..gait(70.0, 0.3)
            },
            ..Config::default()
        };
        c.forces.model = diametral::ForceModel::MinFriction;
        let run = |rate: f64| {
            let mut c = c.clone();
            c.gait = diametral::limits::with_parameter(&c.gait, rate);
            let model = c.validate().unwrap();
            let params = diametral::limits::evaluation_params(&c);
            simulate_with_forces(&model, &params, &c.forces).unwrap().0
        };
        // A narrow scan around the bound (each evaluation is a full run with leg mass).
        let search = LimitsSearch {
            lo: 0.27,
            hi: 0.32,
            scan_points: 8,
            rel_tol: 1e-7,
            max_evaluations: 400,
        };
        // The design-limits evaluation (`probe`: the summary of a full run with forces), by
        // its verdicts (the margins' window search between scan points is not needed here).
        let out = find_limits(
            &c.gait,
            &search,
            |values| {
                values
                    .iter()
                    .map(|&v| {
                        let mut c = c.clone();
                        c.gait = diametral::limits::with_parameter(&c.gait, v);
                        Probe::verdict_only(probe(&c).verdict)
                    })
                    .collect()
            },
            |_| (),
        );
        assert!(out.complete);
        let lim = out.limits.expect("a feasible window");
        let lower = lim.windows[0].lower.value;
        // Bisection on the verdict of `simulate` from a bracket around the bound.
        let (mut a, mut b) = (0.98 * lower, 1.02 * lower);
        assert!(!run(a).feasible() && run(b).feasible(), "{im:?} {lower}");
        for _ in 0..20 {
            let m = 0.5 * (a + b);
            if run(m).feasible() {
                b = m;
            } else {
                a = m;
            }
        }
        // Within 1e-6: at the fold the plans' fixed point may not converge, and the verdict
        // flickers over ~5e-8 (relative) of rates there (measured).
        assert!((b - lower).abs() < 1e-6 * lower, "{im:?}: {lower} vs {b}");
        let below = run(a);
        let first = below.checks.iter().find(|c| !c.ok).map(|c| c.name());
        let named = lim.windows[0].lower.check.as_str();
        assert!(
            first == Some(named) || (first.is_none() && named == "not_completed"),
            "{im:?}: {first:?} vs {named}"
        );
        eprintln!("M_r 2 kg {im:?}: least rate {lower} ({named})");
    }
}

/// The actuator input from the energy identity (W_I = Delta E over Phase I for the rigid
/// models, W_II the work integrated with the Phase II motion, the speed jump from the
/// whole robot's touchdown) equals the energy table's adaptive quadrature of F_m p-dot,
/// cycle by cycle, with leg mass (completing and stalled runs); for `particle` (no
/// identity) the summary's quadrature of the Phase I work alone (one initial panel, the
/// Phase II work from the motion) equals the table's (four initial panels, Phase II
/// integrated too).
#[test]
fn actuator_input_with_leg_mass_from_the_energy_identity_is_the_quadratures() {
    use diametral::energy::{cycle_input_exact, cycle_input_quadrature, energy_table};
    use diametral::forces::{ForceModel, ForceSolver, LegForce};
    let mut checked = 0;
    let mut quadratures = 0;
    let mut worst: f64 = 0.0;
    for (mr, rate, im) in [
        (0.5, 0.3, ImpactModel::Paper),
        (2.0, 0.3, ImpactModel::RigidBody),
        (1.0, 0.25, ImpactModel::Paper),
        (1.0, 0.6, ImpactModel::RigidBody),
    ] {
        let m = model(mr, rate, im);
        let motion = solve_with_legs(&m, &params(0.0)).motion;
        for fm in [ForceModel::MinFriction, ForceModel::Particle] {
            let table = energy_table(&motion, fm);
            let mut kin = Kinematics::new(m.robot.legs as usize);
            for (c, row) in table.cycles.iter().enumerate() {
                let exact = cycle_input_exact(&motion, c as u32, fm, &mut kin);
                let (w, d) = if fm.is_rigid() {
                    checked += 1;
                    exact.expect("rigid model")
                } else {
                    assert!(exact.is_none());
                    quadratures += 1;
                    let mut solver = ForceSolver::new(&m);
                    let mut legs = vec![LegForce::default(); m.robot.legs as usize];
                    cycle_input_quadrature(&motion, c as u32, fm, &mut kin, &mut solver, &mut legs)
                };
                let scale = row.phase1_work_j.abs() + row.phase2_work_j.abs() + 1.0;
                assert!(
                    (w - row.input_j).abs() < 1e-9 * scale,
                    "M_r {mr} {rate} {im:?} {fm:?} cycle {c}: {w} vs {}",
                    row.input_j
                );
                assert_eq!(d, row.distance_m);
                worst = worst.max((w - row.input_j).abs() / scale);
            }
        }
    }
    assert!(
        checked >= 10 && quadratures >= 10,
        "{checked} {quadratures}"
    );
    eprintln!(
        "identity / summary quadrature vs table: {checked} + {quadratures} cycles, worst \
         {worst:.1e} relative"
    );
}
