//! Summary-only design evaluation: the unit of a design sweep and of the feasibility limits.
//!
//! [`evaluate_design`] runs the same hybrid simulation and the same checks as
//! [`crate::simulate`], on the same grid and with the same arithmetic, but keeps only the
//! numbers a design comparison needs: no samples, no leg tables, no detail strings. Its
//! [`DesignSummary`] therefore equals [`DesignSummary::of`] a full simulation of the same
//! design, field for field and bit for bit (a test holds the two together; a check added
//! to [`crate::simulate`] must be added here too).

use serde::{Deserialize, Serialize};

use crate::analysis::checks::{self, CheckValue, PHASE2_ENERGY};
use crate::analysis::forces::analysis::{ForceAnalysis, analyze_forces};
use crate::analysis::forces::config::ForceConfig;
use crate::error::ParamError;
use crate::model::Model;
use crate::model::gait::Gait;
use crate::model::robot::Robot;
use crate::motion::run::{SimulationParams, Status, solve};
use crate::pipeline::simulate::Simulation;

/// Name reported as the first failing check of a run that did not complete although every
/// check passed (possible only within rounding of the `phase2_energy` boundary).
pub const NOT_COMPLETED: &str = "not_completed";

/// What a design comparison needs to know about one design.
///
/// The force fields come from the force analysis under the configured force model
/// ([`crate::analysis::forces::analyze_forces`]); they are `None` when the run did not start (or the
/// value is not finite).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DesignSummary {
    /// Every check passed and every cycle completed.
    pub feasible: bool,
    /// How the run ended.
    pub status: Status,
    /// Cycles that reached their touchdown.
    pub cycles_completed: u32,
    /// Name of the first failing check, in the order of [`crate::Simulation::checks`]
    /// (static, dynamic, impulse, then force checks); [`NOT_COMPLETED`] if none failed but the run did not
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
    /// The summary of a full simulation (what [`evaluate_design`] computes without one).
    /// `sim.checks` must hold every check of the verdict (as
    /// [`crate::pipeline::simulate::simulate_with_forces`] leaves them); `forces` gives the peaks.
    pub fn of(sim: &Simulation, forces: Option<&ForceAnalysis>) -> Self {
        let first = sim
            .checks
            .iter()
            .find(|c| !c.ok)
            .map(|c| (static_name(&c.name), c.margin));
        let period = sim
            .cycles
            .first()
            .and_then(|c| c.phase2_end_s.map(|t| t - c.phase1_start_s));
        let mut s = Self::assemble(
            sim.outcome.status,
            sim.outcome.cycles_completed,
            first,
            sim.model.geometry.step_length_m,
            period,
        );
        s.set_forces(forces);
        s
    }

    fn set_forces(&mut self, forces: Option<&ForceAnalysis>) {
        let Some(f) = forces else { return };
        let finite = |v: f64| v.is_finite().then_some(v);
        self.peak_actuator_force_n = finite(f.run.all.max_actuator_force_n.value);
        self.max_mu_required = finite(f.run.all.max_mu_required.value);
        self.cost_of_transport = f.energy.cost_of_transport.and_then(finite);
    }

    fn assemble(
        status: Status,
        cycles_completed: u32,
        first: Option<(&'static str, f64)>,
        step_length_m: f64,
        period_s: Option<f64>,
    ) -> Self {
        let first = match (first, status) {
            (None, Status::Completed) => None,
            (None, _) => Some((NOT_COMPLETED, f64::NAN)),
            (f, _) => f,
        };
        Self {
            feasible: status == Status::Completed && first.is_none(),
            status,
            cycles_completed,
            first_failed_check: first.map(|f| f.0),
            first_failed_margin: first.and_then(|f| f.1.is_finite().then_some(f.1)),
            step_length_m,
            period_s,
            average_speed_mps: period_s.map(|p| step_length_m / p),
            peak_actuator_force_n: None,
            max_mu_required: None,
            cost_of_transport: None,
        }
    }
}

/// The `'static` name of a check by its name (check names are a fixed set: a check added
/// to the library is added here too, or it reads `unknown_check` and the test comparing
/// [`evaluate_design`] with [`crate::simulate`] fails).
fn static_name(name: &str) -> &'static str {
    const NAMES: &[&str] = &[
        "theta0_range",
        "initial_extension",
        "core_ground_clearance",
        "leg_travel",
        PHASE2_ENERGY,
        "free_end_clearance",
        "swing_end_clearance",
        crate::analysis::impulses::BRAKING_IMPULSE,
        crate::analysis::impulses::BRAKING_IMPULSE_FRICTION,
        crate::analysis::impulses::TOUCHDOWN_IMPULSE,
        crate::analysis::impulses::TOUCHDOWN_IMPULSE_FRICTION,
        crate::analysis::forces::analysis::NORMAL_FORCE,
        crate::analysis::forces::analysis::FRICTION,
        crate::analysis::forces::analysis::ACTUATOR_FORCE_LIMIT,
        crate::analysis::forces::analysis::ACTUATOR_SPEED_LIMIT,
    ];
    NAMES
        .iter()
        .copied()
        .find(|n| *n == name)
        .unwrap_or("unknown_check")
}

/// Evaluates one design summary-only: validates `robot` and `gait` (failing with the
/// offending field like [`Model::new`]) and `params`, runs `params.cycles` cycles and every
/// check, and returns the [`DesignSummary`]. `params.sample_rate_hz` is ignored (no
/// samples are made).
pub fn evaluate_design(
    robot: &Robot,
    gait: &Gait,
    params: &SimulationParams,
    forces: &ForceConfig,
) -> Result<DesignSummary, ParamError> {
    let model = Model::new(robot, gait)?;
    evaluate_model(&model, params, forces)
}

/// [`evaluate_design`] for an already built model.
pub fn evaluate_model(
    model: &Model,
    params: &SimulationParams,
    forces: &ForceConfig,
) -> Result<DesignSummary, ParamError> {
    params.validate()?;
    forces.validate()?;
    let statics = checks::static_values(model);
    let first_static = statics.iter().find(|c| !c.ok).copied();
    let step = model.geometry.step_length_m;
    let as_pair = |c: CheckValue| (c.name, c.margin);
    // A geometric check stops the run before it starts (as in `simulate`).
    if statics.iter().any(|c| !c.ok && c.name != PHASE2_ENERGY) {
        return Ok(DesignSummary::assemble(
            Status::NotStarted,
            0,
            first_static.map(as_pair),
            step,
            None,
        ));
    }
    let sim = solve(model, params);
    let dynamic = checks::dynamic_extrema(&sim);
    let analysis = analyze_forces(&sim, forces)?;
    let first = first_static
        .or_else(|| dynamic.values().find(|c| !c.ok))
        .or_else(|| crate::analysis::impulses::impulse_values(&sim).find(|c| !c.ok))
        .map(as_pair)
        .or_else(|| {
            analysis
                .checks
                .iter()
                .find(|c| !c.ok)
                .map(|c| (static_name(&c.name), c.margin))
        });
    let period = sim
        .cycles
        .first()
        .and_then(|c| c.phase2_end_s.map(|t| t - c.phase1_start_s));
    let mut s = DesignSummary::assemble(
        sim.outcome.status,
        sim.outcome.cycles_completed,
        first,
        step,
        period,
    );
    s.set_forces(Some(&analysis));
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;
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
