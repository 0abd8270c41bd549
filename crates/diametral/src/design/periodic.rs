//! Periodic gaits: a smooth Phase I profile whose start rate is the rate the touchdown
//! impact leaves and whose end rate carries Phase II over its apex with a chosen margin, so
//! the gait repeats with no actuator speed jump.
//!
//! Both reset maps and the Phase II energy integral are linear in the rates:
//!
//! * braking: beta-dot+ = g_b * r1-dot(end), g_b from the braking map at theta = beta0;
//! * Phase II: beta-dot at touchdown = beta-dot+ (same height, energy conserved);
//! * touchdown: r1-dot(start) = g_t * beta-dot-, g_t from the touchdown map at theta0.
//!
//! The end rate is set by the apex margin X: 1/2 J beta-dot+^2 = (1 + X) M_d g rho (1 - sin theta0).
//! The fixed point is start rate = g_t g_b * end rate.
//!
//! Return map: with a controller that always blends from the incoming rate to the design
//! end rate over the whole Phase I, the braking state (the end rate at beta0) does not depend
//! on the incoming rate, so the cycle-to-cycle map of the incoming rate is constant: its
//! derivative is 0 (deadbeat). [`return_map`] evaluates that map by simulation so the
//! derivative can be measured, not assumed.

use serde::{Deserialize, Serialize};

use crate::error::{ParamError, non_negative};
use crate::model::Model;
use crate::model::gait::Gait;
use crate::model::profile::Profile;
use crate::model::robot::Robot;
use crate::motion::run::{SimulationParams, Status};
use crate::motion::transition::{braking, touchdown};
use crate::pipeline::simulate::{Simulation, simulate};

/// A periodic gait and its properties.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PeriodicGait {
    /// The gait with the periodic smooth profile.
    pub gait: Gait,
    /// Phase II apex margin X used: kinetic energy after braking / barrier - 1.
    pub apex_margin: f64,
    /// Fixed point: r1-dot at the start of Phase I, equal to what touchdown leaves [m/s].
    pub start_rate_mps: f64,
    /// r1-dot at the end of Phase I [m/s].
    pub end_rate_mps: f64,
    /// Phase I duration [s].
    pub phase1_duration_s: f64,
    /// Cycle period [s].
    pub period_s: f64,
    /// Average forward speed, step length / period [m/s].
    pub average_speed_mps: f64,
    /// Actuator work per cycle (all in Phase I): the kinetic energy gained [J].
    pub work_per_cycle_j: f64,
    /// Kinetic energy lost at braking [J].
    pub braking_loss_j: f64,
    /// Kinetic energy lost at touchdown [J].
    pub touchdown_loss_j: f64,
    /// Derivative of the return map of the incoming rate, measured by central differences.
    pub return_map_derivative: f64,
}

/// Finds the periodic smooth gait of `gait`'s theta0, r_{1,0} and impact model on `robot`.
pub fn periodic_gait(
    robot: &Robot,
    gait: &Gait,
    apex_margin: f64,
) -> Result<PeriodicGait, ParamError> {
    non_negative("apex_margin", apex_margin)?;
    if apex_margin == 0.0 {
        return Err(ParamError::new(
            "apex_margin",
            apex_margin,
            "must be > 0 (0 is the stall boundary)",
        ));
    }
    let base = Model::new(robot, gait)?;
    let g = base.geometry;
    let p1 = &base.phase_one;
    // Linear gains of the reset maps, probed with a unit rate.
    let end_probe = p1.state_from_extension(g.max_extension_m, 1.0, 0.0);
    let gain_brake = braking(gait.impact_model, p1, &end_probe, base.mass).rate_after;
    let td = touchdown(gait.impact_model, p1, 1.0, base.mass);
    let gain_touch = p1.extension_per_theta(g.theta0_rad) * td.rate_after;
    let beta_rate = base.required_beta_rate() * (1.0 + apex_margin).sqrt();
    let end_rate = beta_rate / gain_brake;
    let start_rate = gain_touch * beta_rate;
    let (periodic, model, sim) = smooth_cycle(robot, gait, start_rate, end_rate)?;
    let c = sim.cycles.first().ok_or_else(|| {
        ParamError::new(
            "gait",
            "periodic",
            format!("cannot run: {}", sim.outcome.reason),
        )
    })?;
    let period = c.phase2_end_s.unwrap_or(f64::NAN) - c.phase1_start_s;
    let start = model.phase_one.state(0.0);
    let ke_start = model.mass.kinetic_energy(start.velocity, start.theta_rate);
    let end = model.phase_one.state(model.phase_one.duration_s());
    let ke_end = model.mass.kinetic_energy(end.velocity, end.theta_rate);
    let derivative = {
        let h = 1e-4 * start_rate.max(1e-6);
        (return_map(robot, &periodic, end_rate, start_rate + h)?
            - return_map(robot, &periodic, end_rate, start_rate - h)?)
            / (2.0 * h)
    };
    Ok(PeriodicGait {
        gait: periodic,
        apex_margin,
        start_rate_mps: start_rate,
        end_rate_mps: end_rate,
        phase1_duration_s: model.phase_one.duration_s(),
        period_s: period,
        average_speed_mps: g.step_length_m / period,
        work_per_cycle_j: ke_end - ke_start,
        braking_loss_j: c.braking_loss_j,
        touchdown_loss_j: c.touchdown_loss_j.unwrap_or(f64::NAN),
        return_map_derivative: derivative,
    })
}

/// `gait` with the smooth profile from `start_rate` to `end_rate` over the whole Phase I,
/// its model, and one summary-only cycle of it.
fn smooth_cycle(
    robot: &Robot,
    gait: &Gait,
    start_rate: f64,
    end_rate: f64,
) -> Result<(Gait, Model, Simulation), ParamError> {
    let mut g = gait.clone();
    g.profile = Profile::Smooth {
        start_rate_mps: start_rate,
        end_rate_mps: end_rate,
        duration_s: None,
    };
    let model = Model::new(robot, &g)?;
    let sim = simulate(
        &model,
        &SimulationParams {
            cycles: 1,
            sample_rate_hz: 0.0,
            ..SimulationParams::default()
        },
    )?;
    Ok((g, model, sim))
}

/// One cycle of the no-jump controller: Phase I blends from `incoming_rate` to `end_rate`;
/// returns the rate the touchdown leaves for the next Phase I [m/s].
pub fn return_map(
    robot: &Robot,
    gait: &Gait,
    end_rate: f64,
    incoming_rate: f64,
) -> Result<f64, ParamError> {
    let (_, model, sim) = smooth_cycle(robot, gait, incoming_rate, end_rate)?;
    if sim.outcome.status != Status::Completed {
        return Err(ParamError::new(
            "gait.profile.end_rate_mps",
            end_rate,
            "the cycle does not complete",
        ));
    }
    let c = &sim.cycles[0];
    // r1-dot the touchdown leaves = start rate minus the jump, expressed as a rate.
    let v_after = c.speed_after_touchdown_mps.unwrap_or(f64::NAN);
    let p1 = &model.phase_one;
    let theta0 = model.geometry.theta0_rad;
    Ok(v_after / p1.center_tangent(theta0).norm() * p1.extension_per_theta(theta0).abs())
}
