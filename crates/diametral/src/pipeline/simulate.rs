//! The full run: the motion solved and checked, with the output samples, and optionally its
//! force analysis.

use crate::analysis::checks::{self, Check};
use crate::analysis::forces::analysis::{ForceAnalysis, analyze_forces};
use crate::analysis::forces::config::ForceConfig;
use crate::error::ParamError;
use crate::model::Model;
use crate::motion::run::{Motion, SimulationParams, Status, fill_samples, solve};

/// A checked run: the solved [`Motion`] (its fields are reachable through `Deref`) and every
/// check of its verdict.
#[derive(Debug, Clone)]
pub struct Simulation {
    /// The solved motion with its samples.
    pub motion: Motion,
    /// All checks, static and dynamic (and the force checks after
    /// [`simulate_with_forces`]).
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
        self.motion.outcome.status == Status::Completed && self.checks.iter().all(|c| c.ok)
    }
}

/// Runs the hybrid simulation of `model` for `params.cycles` cycles.
pub fn simulate(model: &Model, params: &SimulationParams) -> Result<Simulation, ParamError> {
    params.validate()?;
    let mut checks = checks::static_checks(model);
    // Geometric checks decide whether the robot can take the start pose and perform Phase I
    // at all; the energy check does not: a short Phase II is simulated up to its stall.
    if let Some(failed) = checks
        .iter()
        .find(|c| !c.ok && c.name != checks::PHASE2_ENERGY)
    {
        let mut motion = Motion::empty(model, params);
        motion.outcome.reason = format!("static check `{}` failed: {}", failed.name, failed.detail);
        return Ok(Simulation { motion, checks });
    }
    let mut motion = solve(model, params);
    checks.extend(checks::dynamic_checks(&motion));
    checks.extend(crate::analysis::impulses::impulse_checks(&motion));
    fill_samples(&mut motion);
    Ok(Simulation { motion, checks })
}

/// Simulates `model` and, when the run started, analyses its forces and appends the force
/// checks to the simulation's checks, so [`Simulation::feasible`] is the whole verdict.
pub fn simulate_with_forces(
    model: &Model,
    params: &SimulationParams,
    config: &ForceConfig,
) -> Result<(Simulation, Option<ForceAnalysis>), ParamError> {
    config.validate()?;
    let mut sim = simulate(model, params)?;
    if sim.outcome.status == Status::NotStarted {
        return Ok((sim, None));
    }
    let f = analyze_forces(&sim, config)?;
    sim.checks.extend(f.checks.iter().cloned());
    Ok((sim, Some(f)))
}
