//! The one evaluation path of a run: its verdict ([`Verdict`]: every check's numbers, the
//! outcome, the numbers a design comparison needs), from the distinct solved cycles
//! ([`crate::motion::run::solve_distinct`]), so its cost does not grow with the cycle count.
//!
//! [`evaluate_design`] returns the [`DesignSummary`] of a design (the unit of a sweep and of
//! the limits); [`crate::pipeline::simulate::simulate_with_forces`] takes the checks of
//! its outputs from the same [`Verdict`], so the two cannot disagree. Only the deciding
//! force model is solved here; the outputs' tables of all three models are made by
//! [`crate::analysis::forces::analysis::analyze_forces`] when a full run asks for them.

use serde::{Deserialize, Serialize};

use crate::analysis::check_kind::{
    Check, CheckKind, CheckValue, DynamicExtrema, ForceMeasure, Measurements, StaticMeasure,
};
use crate::analysis::checks::{ClearanceScratch, dynamic_extrema_with, static_measure};
use crate::analysis::energy::{cycle_input_exact, cycle_input_quadrature, energy_table};
use crate::analysis::forces::analysis::{ForceWorkspace, force_measure};
use crate::analysis::forces::config::ForceConfig;
use crate::error::ParamError;
use crate::model::Model;
use crate::model::gait::Gait;
use crate::model::robot::Robot;
use crate::motion::run::{Motion, SimulationParams, Status, solve_distinct};

/// Name reported as the first failing check of a run that did not complete although every
/// check passed (possible only within rounding of the `phase2_energy` boundary).
pub const NOT_COMPLETED: &str = "not_completed";

/// How a run treats its checks.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct RunOptions {
    /// Static checks whose failure does not stop the run: the motion is solved and
    /// analysed anyway, and the verdict stays infeasible (the check still fails).
    pub allowed: Vec<CheckKind>,
}

/// Buffers of one worker, handed to every evaluation (no hidden per-thread state): the
/// clearance grid and the force evaluation. Reusing one across designs avoids allocation.
#[derive(Debug, Clone, Default)]
pub struct Workspace {
    clearance: ClearanceScratch,
    forces: ForceWorkspace,
}

/// The verdict of a run: what every check reads, the outcome, and the numbers of a design
/// comparison. Every output of a run takes its checks from here.
#[derive(Debug, Clone, PartialEq)]
pub struct Verdict {
    /// The static numbers.
    pub statics: StaticMeasure,
    /// The clearance extremes (`None` when the run did not start).
    pub clearance: Option<DynamicExtrema>,
    /// The deciding force model's extremes (`None` without the force analysis or when the
    /// run did not start).
    pub forces: Option<ForceMeasure>,
    /// The transitions' contact impulses (`None` when the run did not start).
    pub impulses: Option<crate::analysis::impulses::ImpulseMeasure>,
    /// How the run ended.
    pub status: Status,
    /// Cycles that reached their touchdown.
    pub cycles_completed: u32,
    /// Step length a [m].
    pub step_length_m: f64,
    /// Cycle period [s] (`None` unless the first cycle completed).
    pub period_s: Option<f64>,
    /// Actuator input per unit weight and distance over the completed cycles (with the
    /// force analysis) [-].
    pub cost_of_transport: Option<f64>,
    /// Why the run did not start (the first stopping static check), if it did not.
    pub not_started_by: Option<CheckKind>,
    /// The failing static checks the run's options allowed ([`RunOptions::allowed`]): they
    /// still fail (the verdict is infeasible), but did not stop the run.
    pub allowed: Vec<CheckKind>,
}

impl Verdict {
    /// What the checks read.
    pub fn measurements(&self) -> Measurements<'_> {
        Measurements {
            statics: Some(&self.statics),
            clearance: self.clearance.as_ref(),
            forces: self.forces.as_ref(),
            impulses: self.impulses.as_ref(),
        }
    }

    /// Every applicable check's numbers, in output order.
    pub fn values(&self) -> impl Iterator<Item = CheckValue> + '_ {
        CheckKind::ALL
            .into_iter()
            .filter_map(move |k| k.value(&self.measurements()))
    }

    /// Every applicable check with its detail, in output order.
    pub fn checks(&self) -> Vec<Check> {
        self.measurements().checks()
    }

    /// The first failing check.
    pub fn first_failed(&self) -> Option<CheckValue> {
        self.values().find(|c| !c.ok)
    }

    /// Every check passed and every cycle completed.
    pub fn feasible(&self) -> bool {
        self.status == Status::Completed && self.first_failed().is_none()
    }
}

/// What a design comparison needs to know about one design.
///
/// The force fields come from the deciding force model; they are `None` when the run did
/// not start (or the value is not finite).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DesignSummary {
    /// Every check passed and every cycle completed.
    pub feasible: bool,
    /// How the run ended.
    pub status: Status,
    /// Cycles that reached their touchdown.
    pub cycles_completed: u32,
    /// Name of the first failing check, in the order of [`CheckKind::ALL`] (static,
    /// clearance, impulse, then force checks); [`NOT_COMPLETED`] if none failed but the run did not
    /// complete; `None` for a feasible design.
    pub first_failed_check: Option<&'static str>,
    /// Signed margin of that check, in its unit (`None` with it).
    pub first_failed_margin: Option<f64>,
    /// Step length a: forward travel of C per cycle [m].
    pub step_length_m: f64,
    /// Cycle period, touchdown time minus start of the first cycle [s]; `None` unless the
    /// first cycle completed.
    pub period_s: Option<f64>,
    /// Average forward speed, step length / period [m/s]; `None` with the period.
    pub average_speed_mps: Option<f64>,
    /// Largest actuator force abs(F_m) over the run [N].
    pub peak_actuator_force_n: Option<f64>,
    /// Largest friction ratio the contacts need, over instants with a positive normal
    /// force [-].
    pub max_mu_required: Option<f64>,
    /// Actuator input per unit weight and distance over the completed cycles [-].
    pub cost_of_transport: Option<f64>,
}

impl DesignSummary {
    /// The summary of a run's verdict.
    pub fn from_verdict(v: &Verdict) -> Self {
        let first = match (v.first_failed(), v.status) {
            (None, Status::Completed) => None,
            (None, _) => Some((NOT_COMPLETED, f64::NAN)),
            (Some(c), _) => Some((c.kind.name(), c.margin)),
        };
        let finite = |x: f64| x.is_finite().then_some(x);
        let forces = v.forces.as_ref();
        Self {
            feasible: v.status == Status::Completed && first.is_none(),
            status: v.status,
            cycles_completed: v.cycles_completed,
            first_failed_check: first.map(|f| f.0),
            first_failed_margin: first.and_then(|f| finite(f.1)),
            step_length_m: v.step_length_m,
            period_s: v.period_s,
            average_speed_mps: v.period_s.map(|p| v.step_length_m / p),
            peak_actuator_force_n: forces
                .and_then(|f| finite(f.max_actuator_force_n.finalized().value)),
            max_mu_required: forces.and_then(|f| finite(f.max_mu_required.finalized().value)),
            cost_of_transport: v.cost_of_transport.and_then(finite),
        }
    }
}

/// The verdict of `model` run for `params.cycles` cycles: the static checks, then (when
/// the robot can start, or `options` allows the failing static checks) the distinct cycles
/// solved, their clearance extremes and, with `forces`, the deciding force model's extremes
/// and the cost of transport. Returns the distinct motion too (`None` when not started).
pub fn evaluate_run(
    model: &Model,
    params: &SimulationParams,
    forces: Option<&ForceConfig>,
    options: &RunOptions,
    ws: &mut Workspace,
) -> Result<(Verdict, Option<Motion>), ParamError> {
    params.validate()?;
    if let Some(f) = forces {
        f.validate()?;
    }
    let statics = static_measure(model);
    let mut verdict = Verdict {
        statics,
        clearance: None,
        forces: None,
        impulses: None,
        status: Status::NotStarted,
        cycles_completed: 0,
        step_length_m: model.geometry.step_length_m,
        period_s: None,
        cost_of_transport: None,
        not_started_by: None,
        allowed: Vec::new(),
    };
    // A failing geometric check stops the run before it starts, unless allowed.
    let stop = verdict
        .values()
        .find(|c| !c.ok && c.kind.stops_run() && !options.allowed.contains(&c.kind))
        .map(|c| c.kind);
    verdict.not_started_by = stop;
    verdict.allowed = verdict
        .values()
        .filter(|c| !c.ok && c.kind.stops_run() && options.allowed.contains(&c.kind))
        .map(|c| c.kind)
        .collect();
    if verdict.not_started_by.is_some() {
        return Ok((verdict, None));
    }
    // With leg mass every cycle is solved with the whole robot (cycles differ).
    let motion = if model.robot.leg_mass_kg > 0.0 {
        crate::motion::run_legs::solve_with_legs(model, params).motion
    } else {
        solve_distinct(model, params)
    };
    verdict.statics.simulated_apex = crate::analysis::apex::simulated_apex(&motion);
    let clearance = dynamic_extrema_with(&motion, &mut ws.clearance);
    verdict.clearance = Some(clearance);
    verdict.impulses = Some(crate::analysis::impulses::impulse_measure(&motion));
    verdict.status = motion.outcome.status;
    verdict.cycles_completed = motion.outcome.cycles_completed;
    verdict.period_s = motion
        .cycles
        .first()
        .and_then(|c| c.phase2_end_s.map(|t| t - c.phase1_start_s));
    if let Some(config) = forces {
        verdict.forces = Some(force_measure(&motion, config, &mut ws.forces));
        verdict.cost_of_transport = cost_of_transport(&motion, config, &mut ws.forces);
    }
    Ok((verdict, Some(motion)))
}

/// Input per unit weight and distance over the completed cycles, from the exact energy
/// identity (see [`cycle_input_exact`]) cycle by solved cycle, each counted as often as it
/// repeats.
fn cost_of_transport(
    motion: &Motion,
    config: &ForceConfig,
    ws: &mut ForceWorkspace,
) -> Option<f64> {
    let model = &motion.model;
    let robot = &model.robot;
    let weight =
        (model.mass.mass_kg + robot.leg_mass_kg * f64::from(robot.legs)) * robot.gravity_mps2;
    let rep = motion.repetition;
    let (mut input, mut distance) = (0.0, 0.0);
    // The quadrature only where the identity has no exact form (`particle` with leg mass):
    // of the Phase I work alone (the Phase II work comes with the motion).
    let mut table = None;
    for c in 0..motion.spans.len() as u32 {
        let (w, dist) = match cycle_input_exact(motion, c, config.model, ws.kinematics(model)) {
            Some(x) => x,
            None if motion.leg_cycle(c).is_some() => {
                let (kin, solver, legs) = ws.parts(model);
                cycle_input_quadrature(motion, c, config.model, kin, solver, legs)
            }
            None => {
                let t = table.get_or_insert_with(|| energy_table(motion, config.model));
                (
                    t.cycles[c as usize].input_j,
                    t.cycles[c as usize].distance_m,
                )
            }
        };
        let m = f64::from(rep.multiplicity(c));
        input += m * w;
        distance += m * dist;
    }
    (distance > 0.0).then(|| input / (weight * distance))
}

/// Evaluates one design summary-only: validates `robot` and `gait` (failing with the
/// offending field like [`Model::new`]) and `params`, runs every check, and returns the
/// [`DesignSummary`]. `params.sample_rate_hz` is ignored (no samples are made).
pub fn evaluate_design(
    robot: &Robot,
    gait: &Gait,
    params: &SimulationParams,
    forces: &ForceConfig,
) -> Result<DesignSummary, ParamError> {
    evaluate_design_with(robot, gait, params, forces, &mut Workspace::default())
}

/// [`evaluate_design`] with a caller-owned workspace (one per worker).
pub fn evaluate_design_with(
    robot: &Robot,
    gait: &Gait,
    params: &SimulationParams,
    forces: &ForceConfig,
    ws: &mut Workspace,
) -> Result<DesignSummary, ParamError> {
    let model = Model::new(robot, gait)?;
    evaluate_model_with(&model, params, forces, ws)
}

/// [`evaluate_design`] for an already built model.
pub fn evaluate_model(
    model: &Model,
    params: &SimulationParams,
    forces: &ForceConfig,
) -> Result<DesignSummary, ParamError> {
    evaluate_model_with(model, params, forces, &mut Workspace::default())
}

/// [`evaluate_model`] with a caller-owned workspace.
pub fn evaluate_model_with(
    model: &Model,
    params: &SimulationParams,
    forces: &ForceConfig,
    ws: &mut Workspace,
) -> Result<DesignSummary, ParamError> {
    let (verdict, _) = evaluate_run(model, params, Some(forces), &RunOptions::default(), ws)?;
    Ok(DesignSummary::from_verdict(&verdict))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The verdict from the distinct cycles equals the one of every cycle solved and
    /// analysed (the full run, its clearance scan, the force analysis of all models), and
    /// the cost of transport from the energy identity equals the quadrature's.
    #[test]
    fn distinct_cycles_give_the_verdict_of_every_cycle() {
        use crate::analysis::checks::dynamic_extrema;
        use crate::analysis::forces::analysis::analyze_forces;
        use crate::analysis::forces::config::ForceModel;
        let mut ws = Workspace::default();
        let mut compressed = 0;
        for legs in [2u32, 3, 4, 5, 7] {
            let (lo, hi) = crate::theta0_range_deg(legs);
            for cycles in [1u32, 2, 3, 5, 8, 13] {
                for (frac, rate, fm) in [
                    (0.3, 0.2, ForceModel::MinNorm),
                    (0.6, 0.5, ForceModel::Particle),
                    (0.8, 1.5, ForceModel::MinFriction),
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
                    let model = Model::new(&robot, &gait).unwrap();
                    let params = SimulationParams {
                        cycles,
                        sample_rate_hz: 0.0,
                        check_points_per_mode: 16,
                    };
                    let config = ForceConfig {
                        model: fm,
                        max_actuator_force_n: Some(30.0),
                        max_actuator_speed_mps: Some(1.0),
                    };
                    let (v, distinct) = evaluate_run(
                        &model,
                        &params,
                        Some(&config),
                        &RunOptions::default(),
                        &mut ws,
                    )
                    .unwrap();
                    let Some(distinct) = distinct else { continue };
                    if distinct.repetition.solved < cycles {
                        compressed += 1;
                    }
                    let full = crate::motion::run::solve(&model, &params);
                    assert_eq!(v.status, full.outcome.status);
                    assert_eq!(v.cycles_completed, full.outcome.cycles_completed);
                    let tol = |a: f64, b: f64| (a - b).abs() <= 1e-9 * (1.0 + a.abs().max(b.abs()));
                    let ext = dynamic_extrema(&full);
                    let got = v.clearance.unwrap();
                    for (a, b) in [(got.free, ext.free), (got.swing, ext.swing)] {
                        match (a, b) {
                            (Some(a), Some(b)) => {
                                assert!(tol(a.0, b.0), "{legs} {cycles}: {a:?} {b:?}");
                                // Equal extremes of different cycles tie to rounding, and so
                                // do the braking and touchdown poses of a massless Phase II
                                // (symmetric about its apex): either may be reported; else
                                // the same end is at the same instant of its cycle.
                                if a.2 == b.2 && (a.0 - b.0).abs() > 1e-12 * b.0.abs().max(1.0) {
                                    let period = full.spans[0].t2e - full.spans[0].t1s;
                                    let dp = (a.1 - b.1).rem_euclid(period);
                                    assert!(
                                        dp < 1e-9 || (dp - period).abs() < 1e-9,
                                        "{legs} {cycles} {frac}: {a:?} {b:?} period {period}"
                                    );
                                }
                            }
                            (a, b) => assert_eq!(a.is_some(), b.is_some(), "{a:?} {b:?}"),
                        }
                    }
                    let an = analyze_forces(&full, &config).unwrap();
                    let f = v.forces.unwrap();
                    let need = an.models.iter().find(|m| m.chosen).unwrap();
                    assert!(tol(
                        f.min_normal_force_n.finalized().value,
                        need.min_normal_force_n.value
                    ));
                    assert!(tol(
                        f.max_mu_required.finalized().value,
                        need.max_mu_required.value
                    ));
                    assert!(tol(
                        f.max_actuator_force_n.finalized().value,
                        an.run.all.max_actuator_force_n.value
                    ));
                    assert!(tol(
                        f.max_actuator_speed_mps.finalized().value,
                        an.run.all.max_actuator_speed_mps.value
                    ));
                    assert_eq!(
                        f.nonpositive_normal_instants,
                        need.nonpositive_normal_instants
                    );
                    // Every cycle repeats the same motion, so equal extremes of different cycles
                    // tie to rounding: the instant agrees within the cycle.
                    let (t0, t1) = (f.min_normal_force_n.time_s, need.min_normal_force_n.time_s);
                    let period = full.spans[0].t2e - full.spans[0].t1s;
                    let phase = |t: Option<f64>| t.unwrap_or(0.0).rem_euclid(period);
                    let dp = (phase(t0) - phase(t1)).abs();
                    assert!(dp < 1e-9 || (dp - period).abs() < 1e-9, "{t0:?} {t1:?}");
                    // Energy identity against the adaptive quadrature of F_m p-dot.
                    match (v.cost_of_transport, an.energy.cost_of_transport) {
                        (Some(a), Some(b)) => {
                            assert!(
                                (a - b).abs() <= 1e-9 * b.abs(),
                                "{legs} {cycles} {fm:?}: {a} {b}"
                            )
                        }
                        (a, b) => assert_eq!(a, b),
                    }
                    // The checks of the outputs are the verdict's.
                    let names: Vec<_> = v.checks().iter().map(|c| c.name()).collect();
                    let full_checks: Vec<_> = crate::analysis::checks::static_checks(&model)
                        .iter()
                        .map(|c| c.name())
                        .chain(an.checks.iter().map(|c| c.name()))
                        .collect();
                    for n in full_checks {
                        assert!(names.contains(&n), "{n} missing from {names:?}");
                    }
                }
            }
        }
        assert!(compressed >= 10, "{compressed}");
    }

    #[test]
    fn an_allowed_static_failure_runs_the_motion_and_stays_infeasible() {
        // paper-sim2: the leg is too short (leg_travel fails), so the run does not start...
        let robot = Robot {
            core_inertia_kgm2: Some(0.0562),
            ..Robot::default()
        };
        let gait = Gait {
            theta0_deg: 80.0,
            ..Gait::default()
        };
        let model = Model::new(&robot, &gait).unwrap();
        let params = SimulationParams::default();
        let config = ForceConfig::default();
        let mut ws = Workspace::default();
        let (v, m) = evaluate_run(
            &model,
            &params,
            Some(&config),
            &RunOptions::default(),
            &mut ws,
        )
        .unwrap();
        assert_eq!(v.status, Status::NotStarted);
        assert_eq!(v.not_started_by, Some(CheckKind::LegTravel));
        assert!(v.allowed.is_empty());
        assert!(m.is_none());
        // ... unless allowed: the motion runs, the check still fails.
        let options = RunOptions {
            allowed: vec![CheckKind::LegTravel],
        };
        let (v, m) = evaluate_run(&model, &params, Some(&config), &options, &mut ws).unwrap();
        assert!(m.is_some());
        assert_ne!(v.status, Status::NotStarted);
        assert!(v.clearance.is_some() && v.forces.is_some());
        assert_eq!(v.first_failed().map(|c| c.kind), Some(CheckKind::LegTravel));
        assert!(!v.feasible());
        assert_eq!(v.allowed, vec![CheckKind::LegTravel]);
        assert_eq!(v.not_started_by, None);
    }

    use crate::model::impact::ImpactModel;
    use crate::model::profile::Profile;

    #[test]
    fn summary_only_equals_the_full_simulation() {
        let mut kinds = std::collections::BTreeSet::new();
        for legs in [2u32, 3, 5] {
            let (lo, hi) = crate::theta0_range_deg(legs);
            for frac in [0.05, 0.4, 0.7, 0.99] {
                for rate in [0.05, 0.3, 3.0] {
                    for (length, kind) in [(0.6, 0), (1.0, 0), (1.0, 1), (1.0, 2)] {
                        let robot = Robot {
                            legs,
                            leg_length_m: length,
                            ..Robot::default()
                        };
                        let (profile, impact_model) = match kind {
                            0 => (Profile::ConstantRate { rate_mps: rate }, ImpactModel::Paper),
                            1 => (
                                Profile::Smooth {
                                    start_rate_mps: 0.5 * rate,
                                    end_rate_mps: rate,
                                    duration_s: None,
                                },
                                ImpactModel::RigidBody,
                            ),
                            _ => (
                                Profile::ConstantAcceleration {
                                    start_rate_mps: rate,
                                    acceleration_mps2: 2.0 * rate,
                                },
                                ImpactModel::Paper,
                            ),
                        };
                        let gait = Gait {
                            theta0_deg: lo + (hi - lo) * frac,
                            profile,
                            impact_model,
                            ..Gait::default()
                        };
                        let params = SimulationParams {
                            cycles: 3,
                            sample_rate_hz: 0.0,
                            check_points_per_mode: 16,
                        };
                        let model = Model::new(&robot, &gait).unwrap();
                        let forces = ForceConfig::default();
                        let (sim, analysis) = crate::pipeline::simulate::simulate_with_forces(
                            &model, &params, &forces,
                        )
                        .unwrap();
                        let full = DesignSummary::of(&sim, analysis.as_ref());
                        let fast = evaluate_design(&robot, &gait, &params, &forces).unwrap();
                        assert_eq!(format!("{full:?}"), format!("{fast:?}"));
                        kinds.insert(format!("{:?} {:?}", fast.status, fast.first_failed_check));
                    }
                }
            }
        }
        // The cases cover feasible, stalled and not-started designs.
        assert!(kinds.len() >= 3, "{kinds:?}");
    }
}
