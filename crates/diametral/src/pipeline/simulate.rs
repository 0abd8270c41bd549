//! The full run: the verdict of [`crate::pipeline::evaluate::evaluate_run`] (the same path
//! as the summary evaluation) plus the outputs: the motion of all K cycles with its samples
//! and, with forces, the force tables of every model and the energy table.

use crate::analysis::check_kind::Check;
use crate::analysis::forces::analysis::{ForceAnalysis, analyze_forces, force_checks};
use crate::analysis::forces::config::ForceConfig;
use crate::error::ParamError;
use crate::model::Model;
use crate::motion::run::{Motion, SimulationParams, fill_samples, solve_with_samples};
use crate::pipeline::evaluate::{DesignSummary, RunOptions, Verdict, Workspace, evaluate_run};

/// A checked run: the solved [`Motion`] of every cycle with its samples (its fields are
/// reachable through `Deref`), its verdict and every check of it, built in one go.
#[derive(Debug, Clone)]
pub struct Simulation {
    /// The solved motion with its samples.
    pub motion: Motion,
    /// The verdict (the numbers of every check).
    pub verdict: Verdict,
    /// All checks of the verdict with their details, in output order: static, clearance
    /// (and the force checks after [`simulate_with_forces`]).
    pub checks: Vec<Check>,
}

impl std::ops::Deref for Simulation {
    type Target = Motion;
    fn deref(&self) -> &Motion {
        &self.motion
    }
}

impl Simulation {
    /// Whether every check passed and every cycle completed.
    pub fn feasible(&self) -> bool {
        self.verdict.feasible()
    }
}

/// Runs the hybrid simulation of `model` for `params.cycles` cycles, with the static and
/// clearance checks (no force analysis).
pub fn simulate(model: &Model, params: &SimulationParams) -> Result<Simulation, ParamError> {
    let (sim, _) = run(
        model,
        params,
        None,
        &RunOptions::default(),
        &mut Workspace::default(),
    )?;
    Ok(sim)
}

/// Simulates `model` and, when the run started, analyses its forces: the verdict holds the
/// force checks, so [`Simulation::feasible`] is the whole verdict.
pub fn simulate_with_forces(
    model: &Model,
    params: &SimulationParams,
    config: &ForceConfig,
) -> Result<(Simulation, Option<ForceAnalysis>), ParamError> {
    run(
        model,
        params,
        Some(config),
        &RunOptions::default(),
        &mut Workspace::default(),
    )
}

/// The full run: the verdict (as [`evaluate_run`]), then the outputs: the motion of every
/// cycle with samples and, with `forces`, the force analysis of the outputs (every model's
/// needs, the forces at every sample, the energy table), whose checks are the verdict's.
pub fn run(
    model: &Model,
    params: &SimulationParams,
    forces: Option<&ForceConfig>,
    options: &RunOptions,
    ws: &mut Workspace,
) -> Result<(Simulation, Option<ForceAnalysis>), ParamError> {
    let (verdict, distinct) = evaluate_run(model, params, forces, options, ws)?;
    let checks = verdict.checks();
    let Some(distinct) = distinct else {
        let mut motion = Motion::empty(model, params);
        if let Some(c) = checks
            .iter()
            .find(|c| Some(c.kind) == verdict.not_started_by)
        {
            motion.outcome.reason = format!("static check `{}` failed: {}", c.name(), c.detail);
        }
        let sim = Simulation {
            motion,
            verdict,
            checks,
        };
        return Ok((sim, None));
    };
    // The outputs: every cycle (the same closed forms, laid out over the K cycles) and its
    // samples.
    let motion = if distinct.legs.is_empty() {
        drop(distinct);
        solve_with_samples(model, params)
    } else {
        // With leg mass the verdict's motion is every cycle solved: sample it.
        let mut m = distinct;
        fill_samples(&mut m);
        m
    };
    let analysis = match forces {
        Some(config) => {
            let mut a = analyze_forces(&motion, config)?;
            // One source for what the verdict and the outputs share: the checks, and the
            // run's cost of transport (the exact energy identity; the table's per-cycle
            // quadrature agrees with it to ~1e-12 and stays its oracle).
            a.checks = verdict
                .forces
                .as_ref()
                .map(force_checks)
                .unwrap_or_default();
            a.energy.cost_of_transport = verdict.cost_of_transport;
            Some(a)
        }
        None => None,
    };
    Ok((
        Simulation {
            motion,
            verdict,
            checks,
        },
        analysis,
    ))
}

impl DesignSummary {
    /// The summary of a full simulation: its verdict's (`_forces` is not needed: the
    /// verdict of [`crate::pipeline::simulate::simulate_with_forces`] holds the force
    /// checks; kept for the callers of the former signature).
    pub fn of(sim: &Simulation, _forces: Option<&ForceAnalysis>) -> Self {
        Self::from_verdict(&sim.verdict)
    }
}
