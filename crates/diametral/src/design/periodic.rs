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
//!
//! With leg mass (`robot.leg_mass_kg` > 0) nothing above is linear: the maps are the whole
//! robot's (braking and touchdown of core and legs, Phase II integrated with the free legs'
//! slides doing work) on the periodic orbit of an unbounded run, the steady cycle of
//! [`crate::motion::run_legs::steady_cycle`]. The start rate is the fixed point of the rate
//! its touchdown leaves ([`touchdown_fixed_point`]), the end rate the root of the apex
//! margin's surplus (see `periodic_gait_legs`), the return map T(s) that steady cycle's
//! touchdown rate when every cycle starts at s. docs/model.md, "Periodic gaits".

use serde::{Deserialize, Serialize};

use crate::analysis::apex::cycle_surplus;
use crate::analysis::energy::mechanical_energy;
use crate::error::{ParamError, non_negative};
use crate::model::Model;
use crate::model::gait::Gait;
use crate::model::profile::Profile;
use crate::model::robot::Robot;
use crate::motion::run::{SimulationParams, Status};
use crate::motion::run_legs::{SteadyCycle, steady_cycle};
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
    /// Actuator work per cycle: the kinetic energy gained in Phase I (with leg mass: the
    /// whole robot's energy change over Phase I plus the free legs' work in Phase II) [J].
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
    if robot.leg_mass_kg > 0.0 {
        return periodic_gait_legs(robot, gait, &base, apex_margin);
    }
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

/// `gait` with the smooth profile from `start_rate` to `end_rate` over the whole Phase I.
fn smooth_gait(gait: &Gait, start_rate: f64, end_rate: f64) -> Gait {
    let mut g = gait.clone();
    g.profile = Profile::Smooth {
        start_rate_mps: start_rate,
        end_rate_mps: end_rate,
        duration_s: None,
    };
    g
}

/// The steady cycle (with leg mass) of the smooth profile from `start_rate` to `end_rate`,
/// its gait and model.
fn steady_of(
    robot: &Robot,
    gait: &Gait,
    start_rate: f64,
    end_rate: f64,
) -> Result<(Gait, Model, SteadyCycle), ParamError> {
    let g = smooth_gait(gait, start_rate, end_rate);
    let model = Model::new(robot, &g)?;
    let steady = steady_cycle(&model);
    Ok((g, model, steady))
}

/// The rate the steady cycle's touchdown leaves, or an error naming the end rate when its
/// Phase II stalls.
fn steady_touchdown_rate(
    model: &Model,
    steady: &SteadyCycle,
    end_rate: f64,
) -> Result<f64, ParamError> {
    steady.touchdown_rate_mps(model).ok_or_else(|| {
        ParamError::new(
            "gait.profile.end_rate_mps",
            end_rate,
            "the steady cycle's Phase II (with leg mass) stalls",
        )
    })
}

/// The start rate `s` with s = T(s) (with leg mass), T the rate the steady cycle's
/// touchdown leaves ([`steady_cycle`], [`SteadyCycle::touchdown_rate_mps`]) when Phase I
/// runs the profile of `make(s)` (a gait whose Phase I starts at rate s), by the secant
/// method from `s0`. T depends on s only through the Phase I motion's timing and the free
/// legs' plans that follow from it: weakly. A steady cycle that stalls is returned at
/// once, with `s0`. Returns s, its gait, model and steady cycle.
pub fn touchdown_fixed_point(
    robot: &Robot,
    s0: f64,
    make: impl Fn(f64) -> Gait,
) -> Result<(f64, Gait, Model, SteadyCycle), ParamError> {
    let mut s = s0;
    let mut prev: Option<(f64, f64)> = None;
    for _ in 0..40 {
        let g = make(s);
        let model = Model::new(robot, &g)?;
        let steady = steady_cycle(&model);
        let Some(t) = steady.touchdown_rate_mps(&model) else {
            // A stall: the caller decides (a periodic gait raises the end rate).
            return Ok((s, g, model, steady));
        };
        let r = t - s;
        if r.abs() <= START_RATE_TOL * s.abs().max(1e-9) {
            return Ok((s, g, model, steady));
        }
        let next = match prev {
            Some((sp, rp)) if rp != r => s - r * (s - sp) / (r - rp),
            _ => s + r,
        };
        prev = Some((s, r));
        s = if next > 0.0 { next } else { 0.5 * s };
    }
    Err(ParamError::new(
        "gait.profile.start_rate_mps",
        s,
        "the rate the touchdown leaves does not converge to the start rate (with leg mass)",
    ))
}

/// Relative tolerance of the leg-mass fixed point of the start rate.
pub const START_RATE_TOL: f64 = 1e-10;
/// Relative tolerance of the leg-mass end rate's apex surplus.
pub const SURPLUS_TOL: f64 = 1e-8;

/// The periodic gait with leg mass (see [`periodic_gait`]): every map is that of the whole
/// robot on the steady cycle ([`steady_cycle`]). The apex margin generalises the massless
/// one: the bottleneck surplus s (the least beta-dot^2 over Phase II,
/// [`crate::analysis::apex::cycle_surplus`]) is X w*^2, w* the massless barrier rate
/// ([`Model::required_beta_rate`]); for the pendulum s = w+^2 - w*^2, so this is the
/// massless definition 1/2 J w+^2 = (1 + X) M_d g rho (1 - sin theta0) exactly. The end rate
/// is the root of s(end) = X w*^2 (secant from the massless design), the start rate at each
/// the fixed point of the steady touchdown.
fn periodic_gait_legs(
    robot: &Robot,
    gait: &Gait,
    base: &Model,
    apex_margin: f64,
) -> Result<PeriodicGait, ParamError> {
    let g = base.geometry;
    let w_star = base.required_beta_rate();
    let target = apex_margin * w_star * w_star;
    // First guess: the massless design.
    let massless = Robot {
        leg_mass_kg: 0.0,
        ..robot.clone()
    };
    let guess = periodic_gait(&massless, gait, apex_margin)?;
    let mut s = guess.start_rate_mps;
    let mut e = guess.end_rate_mps;
    let mut prev: Option<(f64, f64)> = None;
    let mut found = None;
    for _ in 0..40 {
        let (s1, pg, model, steady) = touchdown_fixed_point(robot, s, |x| smooth_gait(gait, x, e))?;
        s = s1;
        let r = cycle_surplus(&steady.cycle).0 - target;
        if r.abs() <= SURPLUS_TOL * target {
            found = Some((pg, model, steady));
            break;
        }
        let next = match prev {
            Some((ep, rp)) if rp != r => e - r * (e - ep) / (r - rp),
            // s grows like end^2: a first step from the ratio.
            _ => e * ((target / (r + target)).max(0.25)).sqrt().min(2.0),
        };
        prev = Some((e, r));
        e = if next > 0.0 { next } else { 0.5 * e };
    }
    let (periodic, model, steady) = found.ok_or_else(|| {
        ParamError::new(
            "apex_margin",
            apex_margin,
            "no end rate gives this Phase II surplus with leg mass (the secant did not converge)",
        )
    })?;
    let cyc = &steady.cycle;
    let t1 = model.phase_one.duration_s();
    let period = t1 + steady.phase_two_s;
    let e_start = mechanical_energy(&model, &steady.phase_one_kinematics(&model, 0.0)).total_j;
    let e_end = mechanical_energy(&model, &steady.phase_one_kinematics(&model, t1)).total_j;
    let derivative = {
        let h = 1e-4 * s.max(1e-6);
        let t = |x: f64| -> Result<f64, ParamError> {
            let (_, m, st) = steady_of(robot, gait, x, e)?;
            steady_touchdown_rate(&m, &st, e)
        };
        (t(s + h)? - t(s - h)?) / (2.0 * h)
    };
    Ok(PeriodicGait {
        gait: periodic,
        apex_margin,
        start_rate_mps: s,
        end_rate_mps: e,
        phase1_duration_s: t1,
        period_s: period,
        average_speed_mps: g.step_length_m / period,
        work_per_cycle_j: e_end - e_start + cyc.phase_two.work_j,
        braking_loss_j: cyc.braking.loss_j(),
        touchdown_loss_j: cyc.touchdown.map_or(f64::NAN, |t| t.loss_j()),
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
    let g = smooth_gait(gait, start_rate, end_rate);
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
    if robot.leg_mass_kg > 0.0 {
        let (_, model, steady) = steady_of(robot, gait, incoming_rate, end_rate)?;
        return steady_touchdown_rate(&model, &steady, end_rate);
    }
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

// ---------------------------------------------------------------------------------------
// The periodic-gait report: the gait, its fixed point, energy and a long confirmation run.

/// Cycles simulated to confirm a periodic gait.
pub const CONFIRM_CYCLES: u32 = 50;
/// Largest cycle-to-cycle state difference accepted as "repeats".
pub const REPEAT_TOL: f64 = 1e-9;
/// Cycles at each end of a confirming run with leg mass that are left out of its
/// repetition test (the paper's robot with 1 kg legs: the difference from the periodic
/// orbit falls ~12x per cycle, from ~1e-2 m/s at the ends).
pub const EDGE_CYCLES: u32 = 12;

/// The fixed point of the cycle-to-cycle map.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FixedPointRecord {
    /// r1-dot at the start of Phase I, equal to the rate the touchdown leaves [m/s].
    pub start_rate_mps: f64,
    /// r1-dot at the end of Phase I [m/s].
    pub end_rate_mps: f64,
    /// Speed of C at the start of Phase I (= the speed the touchdown impact leaves) [m/s].
    pub start_speed_mps: f64,
    /// Speed of C just before braking [m/s].
    pub speed_before_braking_mps: f64,
    /// Speed of C just after braking [m/s].
    pub speed_after_braking_mps: f64,
    /// Speed of C just before touchdown [m/s].
    pub speed_before_touchdown_mps: f64,
    /// The return map evaluated at the fixed point, minus the fixed point [m/s].
    pub return_map_residual_mps: f64,
}

/// Energy per cycle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EnergyRecord {
    /// Actuator work per cycle (with leg mass including the free legs' work in Phase II) [J].
    pub work_j: f64,
    /// Kinetic energy lost at braking [J].
    pub braking_loss_j: f64,
    /// Kinetic energy lost at touchdown [J].
    pub touchdown_loss_j: f64,
    /// Work / ((M_d + N M_r) g step length): the mechanical cost of transport [-].
    pub work_per_weight_distance: f64,
}

/// The confirming run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ConfirmationRecord {
    /// Cycles simulated.
    pub cycles: u32,
    /// Cycles that completed.
    pub cycles_completed: u32,
    /// Largest magnitude of the touchdown speed jump over the run [m/s].
    pub max_speed_jump_mps: f64,
    /// Largest difference between consecutive cycles of: speeds before and after braking
    /// and touchdown [m/s], cycle duration [s] and forward travel [m].
    pub max_cycle_difference: f64,
    /// `max_cycle_difference <= 1e-9` and every cycle completed.
    pub repeats: bool,
    /// Cycles at each end of the run left out of `max_speed_jump_mps`,
    /// `max_cycle_difference` and `repeats`: 0 with massless legs; with leg mass
    /// [`EDGE_CYCLES`], because a finite run's first cycles (legs that have not landed yet
    /// hold) and last ones (legs whose next touchdown lies outside the run hold) differ from
    /// the periodic orbit by an amount that decays geometrically towards the middle.
    pub edge_cycles: u32,
    /// Largest magnitude of the touchdown speed jump in those edge cycles [m/s] (0 without
    /// edge cycles).
    pub edge_max_speed_jump_mps: f64,
    /// Whether the 50-cycle run passes every check.
    pub feasible: bool,
    /// First failing check of that run (`null` if none).
    pub first_failed_check: Option<String>,
}

/// Everything `design periodic` reports (the library's answer; a front end adds its source
/// and formatting).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PeriodicReport {
    /// Phase II apex margin X.
    pub apex_margin: f64,
    /// Whether a periodic gait was found and runs (`false`: see `reason`).
    pub found: bool,
    /// Why not (`None` when found).
    pub reason: Option<String>,
    /// The fixed point.
    pub fixed_point: Option<FixedPointRecord>,
    /// Phase I duration [s].
    pub phase1_duration_s: Option<f64>,
    /// Cycle period [s].
    pub period_s: Option<f64>,
    /// Average forward speed [m/s].
    pub average_speed_mps: Option<f64>,
    /// Step length [m].
    pub step_length_m: Option<f64>,
    /// Energy per cycle.
    pub energy_per_cycle: Option<EnergyRecord>,
    /// Derivative of the cycle-to-cycle return map of the incoming rate at the fixed point.
    pub return_map_derivative: Option<f64>,
    /// `|return_map_derivative| < 1`.
    pub stable: Option<bool>,
    /// The 50-cycle confirmation.
    pub confirmation: Option<ConfirmationRecord>,
    /// The periodic profile (`None` when none was found).
    #[serde(skip)]
    pub profile: Option<Profile>,
}

fn confirm(
    robot: &Robot,
    p: &PeriodicGait,
    points: u32,
    forces: &crate::analysis::forces::ForceConfig,
) -> Result<ConfirmationRecord, String> {
    let model = Model::new(robot, &p.gait).map_err(|e| e.to_string())?;
    let (sim, analysis) = crate::pipeline::simulate::simulate_with_forces(
        &model,
        &SimulationParams {
            cycles: CONFIRM_CYCLES,
            sample_rate_hz: 0.0,
            check_points_per_mode: points,
        },
        forces,
    )
    .map_err(|e| e.to_string())?;
    let summary = crate::pipeline::evaluate::DesignSummary::of(&sim, analysis.as_ref());
    let mut jump: f64 = 0.0;
    let mut diff: f64 = 0.0;
    let key = |c: &crate::motion::run::CycleRecord| {
        [
            c.speed_before_braking_mps,
            c.speed_after_braking_mps,
            c.speed_before_touchdown_mps.unwrap_or(f64::NAN),
            c.speed_after_touchdown_mps.unwrap_or(f64::NAN),
            c.phase2_end_s.unwrap_or(f64::NAN) - c.phase1_start_s,
            c.end_z_m.unwrap_or(f64::NAN) - c.start_z_m,
        ]
    };
    let edge = if robot.leg_mass_kg > 0.0 {
        EDGE_CYCLES
    } else {
        0
    };
    let k = sim.cycles.len();
    let inner = (edge as usize).min(k / 2)..k.saturating_sub(edge as usize);
    let mut edge_jump: f64 = 0.0;
    for (i, c) in sim.cycles.iter().enumerate() {
        let j = c.touchdown_speed_jump_mps.unwrap_or(f64::INFINITY).abs();
        if inner.contains(&i) {
            jump = jump.max(j);
        } else {
            edge_jump = edge_jump.max(j);
        }
    }
    let steady = &sim.cycles[inner.start..inner.end.max(inner.start)];
    for w in steady.windows(2) {
        for (a, b) in key(&w[0]).iter().zip(key(&w[1])) {
            let d = (a - b).abs();
            diff = if d.is_nan() {
                f64::INFINITY
            } else {
                diff.max(d)
            };
        }
    }
    let completed = sim.outcome.status == Status::Completed;
    Ok(ConfirmationRecord {
        cycles: CONFIRM_CYCLES,
        cycles_completed: sim.outcome.cycles_completed,
        max_speed_jump_mps: jump,
        max_cycle_difference: diff,
        repeats: completed && diff <= REPEAT_TOL,
        edge_cycles: edge,
        edge_max_speed_jump_mps: edge_jump,
        feasible: summary.feasible,
        first_failed_check: summary.first_failed_check.map(str::to_string),
    })
}

/// The periodic gait of `config` (its robot, theta0, r_{1,0}, impact model and force
/// settings; the profile is replaced) with apex margin X = `apex_margin`: the fixed point,
/// the energy per cycle, the return-map derivative and a [`CONFIRM_CYCLES`]-cycle run that
/// confirms it repeats. The config must be valid ([`crate::keys::Config::validate`]); a
/// config with no periodic gait is a report with `found = false` and the reason.
pub fn periodic_report(
    config: &crate::design::keys::Config,
    apex_margin: f64,
) -> Result<PeriodicReport, ParamError> {
    let valid = config.validate()?;
    let c = config;
    let mut rec = PeriodicReport {
        apex_margin,
        found: false,
        reason: None,
        fixed_point: None,
        phase1_duration_s: None,
        period_s: None,
        average_speed_mps: None,
        step_length_m: None,
        energy_per_cycle: None,
        return_map_derivative: None,
        stable: None,
        confirmation: None,
        profile: None,
    };
    let p = match periodic_gait(&c.robot, &c.gait, apex_margin) {
        Ok(p) => p,
        Err(e) => {
            rec.reason = Some(format!("no periodic gait: {e}"));
            return Ok(rec);
        }
    };
    let points = c.simulation.check_points_per_mode;
    let next = return_map(&c.robot, &p.gait, p.end_rate_mps, p.start_rate_mps)
        .map_or(f64::NAN, |n| n - p.start_rate_mps);
    let confirmation = confirm(&c.robot, &p, points, &c.forces);
    let model = Model::new(&c.robot, &p.gait).ok();
    let first = model.as_ref().and_then(|m| {
        simulate(
            m,
            &SimulationParams {
                cycles: 1,
                sample_rate_hz: 0.0,
                check_points_per_mode: points,
            },
        )
        .ok()
    });
    let cycle0 = first.as_ref().and_then(|s| s.cycles.first().cloned());
    let step = valid.geometry.step_length_m;
    let weight = (c.robot.core_mass_kg + f64::from(c.robot.legs) * c.robot.leg_mass_kg)
        * c.robot.gravity_mps2;
    rec.found = true;
    if c.robot.leg_mass_kg > 0.0 {
        // The first cycle of a run differs with leg mass: the steady cycle's speeds.
        let steady = steady_of(&c.robot, &p.gait, p.start_rate_mps, p.end_rate_mps)?;
        let (_, m, st) = &steady;
        let cyc = &st.cycle;
        rec.fixed_point = Some(FixedPointRecord {
            start_rate_mps: p.start_rate_mps,
            end_rate_mps: p.end_rate_mps,
            start_speed_mps: m.phase_one.state(0.0).velocity.norm(),
            speed_before_braking_mps: cyc.braking.speed_before_mps,
            speed_after_braking_mps: cyc.braking.speed_after_mps,
            speed_before_touchdown_mps: cyc.touchdown.map_or(f64::NAN, |t| t.speed_before_mps),
            return_map_residual_mps: next,
        });
    } else {
        rec.fixed_point = Some(FixedPointRecord {
            start_rate_mps: p.start_rate_mps,
            end_rate_mps: p.end_rate_mps,
            start_speed_mps: cycle0
                .as_ref()
                .and_then(|c| c.profile_start_speed_mps)
                .unwrap_or(f64::NAN),
            speed_before_braking_mps: cycle0
                .as_ref()
                .map_or(f64::NAN, |c| c.speed_before_braking_mps),
            speed_after_braking_mps: cycle0
                .as_ref()
                .map_or(f64::NAN, |c| c.speed_after_braking_mps),
            speed_before_touchdown_mps: cycle0
                .as_ref()
                .and_then(|c| c.speed_before_touchdown_mps)
                .unwrap_or(f64::NAN),
            return_map_residual_mps: next,
        });
    }
    rec.phase1_duration_s = Some(p.phase1_duration_s);
    rec.period_s = Some(p.period_s);
    rec.average_speed_mps = Some(p.average_speed_mps);
    rec.step_length_m = Some(step);
    rec.energy_per_cycle = Some(EnergyRecord {
        work_j: p.work_per_cycle_j,
        braking_loss_j: p.braking_loss_j,
        touchdown_loss_j: p.touchdown_loss_j,
        work_per_weight_distance: p.work_per_cycle_j / (weight * step),
    });
    rec.return_map_derivative = Some(p.return_map_derivative);
    rec.stable = Some(p.return_map_derivative.abs() < 1.0);
    rec.profile = Some(p.gait.profile.clone());
    match confirmation {
        Ok(conf) => rec.confirmation = Some(conf),
        Err(e) => {
            rec.found = false;
            rec.reason = Some(format!("the periodic gait does not run: {e}"));
        }
    }
    Ok(rec)
}
