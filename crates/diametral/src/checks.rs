//! Feasibility checks. Each has a pass/fail, a signed margin (positive = passes by that
//! much, in the check's unit), a one-line reason and, where it varies in time, when it is
//! worst.

use serde::{Deserialize, Serialize};

use crate::model::Model;
use crate::phase_two::PhaseTwoEnd;
use crate::simulation::{Mode, Sample, Simulation, core_state, leg_protrusion, phase_two_sample};

/// Name of the Phase II energy check (Eq. 5), the one static check that does not stop a run
/// from starting.
pub const PHASE2_ENERGY: &str = "phase2_energy";

/// The verdict of one check.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Check {
    /// Stable snake-case name.
    pub name: String,
    /// Whether it passes.
    pub ok: bool,
    /// Signed margin in `unit`: >= 0 passes (> 0 where the boundary itself fails).
    pub margin: f64,
    /// Unit of the margin.
    pub unit: String,
    /// One line: what was required and what the design has.
    pub detail: String,
    /// Time of the worst instant [s], for checks that vary in time.
    pub worst_time_s: Option<f64>,
}

impl Check {
    fn new(name: &str, ok: bool, margin: f64, unit: &str, detail: String) -> Self {
        Self {
            name: name.to_string(),
            ok,
            margin,
            unit: unit.to_string(),
            detail,
            worst_time_s: None,
        }
    }
}

/// Checks that need no simulation: theta0 range, r_{1,0}, core clearance, leg travel and
/// the Phase II energy condition (the corrected Eq. 5).
pub fn static_checks(model: &Model) -> Vec<Check> {
    let g = &model.geometry;
    let robot = &model.robot;
    let theta0 = model.gait.theta0_deg;
    let (lo, hi) = g.theta0_range_deg;
    let m_theta = (theta0 - lo).min(hi - theta0);
    let mut out = vec![Check::new(
        "theta0_range",
        theta0 > lo && theta0 <= hi,
        m_theta,
        "deg",
        format!(
            "theta0 = {theta0} deg must lie in ({lo}, {hi}] for N = {}",
            robot.legs
        ),
    )];
    let m_r10 = model.gait.r10_m - robot.min_protrusion_m;
    out.push(Check::new(
        "initial_extension",
        m_r10 >= 0.0,
        m_r10,
        "m",
        format!(
            "r10 = {} m must be >= least protrusion {} m",
            model.gait.r10_m, robot.min_protrusion_m
        ),
    ));
    // Lowest C over the gait is h (Phase I: y = R[cos phi - cos(phi + 2 theta)] is least at
    // the ends of [beta0, theta0]; Phase II: y = rho sin beta >= rho sin theta0).
    let m_core = g.transition_height_m - robot.core_radius_m;
    out.push(Check::new(
        "core_ground_clearance",
        m_core > 0.0,
        m_core,
        "m",
        format!(
            "lowest centre height h = {:.6} m must exceed core radius r = {} m",
            g.transition_height_m, robot.core_radius_m
        ),
    ));
    // Contact ends span [r10, max_extension]; the opposite end of a leg protrudes
    // L - 2r - p. Free legs move monotonically between such values.
    let top = robot.max_protrusion_m();
    let m_travel = top - g.max_extension_m;
    out.push(Check::new(
        "leg_travel",
        m_travel >= 0.0 && m_r10 >= 0.0,
        m_travel.min(m_r10),
        "m",
        format!(
            "largest extension {:.6} m (2R sin theta0 - r) must be <= L - 2r - least protrusion = {:.6} m",
            g.max_extension_m, top
        ),
    ));
    // Eq. (5), corrected: 1/2 J beta-dot+^2 >= M_d g rho (1 - sin theta0) with beta-dot+ from
    // the impact model, expressed as the least speed of C before braking.
    let p1 = &model.phase_one;
    let end = p1.state(p1.duration_s());
    let speed = end.velocity.norm();
    let probe = p1.state_from_extension(g.max_extension_m, 1.0, 0.0);
    let gain = crate::transition::braking(model.gait.impact_model, p1, &probe, model.mass)
        .rate_after
        / probe.velocity.norm();
    let need = model.required_beta_rate() / gain;
    let m_energy = speed - need;
    out.push(Check::new(
        PHASE2_ENERGY,
        m_energy > 0.0,
        m_energy,
        "m/s",
        format!(
            "speed before braking {speed:.6} m/s must exceed {need:.6} m/s for Phase II to pass its apex (Eq. 5 corrected, {} impacts)",
            match model.gait.impact_model {
                crate::transition::ImpactModel::Paper => "paper",
                crate::transition::ImpactModel::RigidBody => "rigid_body",
            }
        ),
    ));
    out
}

/// State at fraction `f` of a mode: uniform in time in Phase I, uniform in beta in Phase II
/// (the closed-form time of an angle needs no inversion), over the rise and the fall back
/// after a stall.
fn grid_state(sim: &Simulation, mode: Mode, c: u32, duration: f64, f: f64) -> Sample {
    match mode {
        Mode::PhaseOne => core_state(sim, mode, c, duration * f),
        Mode::PhaseTwo => {
            let p2 = &sim.spans[c as usize].phase_two;
            let (top, falling, u) = match p2.end {
                PhaseTwoEnd::Touchdown { .. } => (p2.beta_end, false, f),
                PhaseTwoEnd::Stall { apex_beta, .. } => {
                    if f < 0.5 {
                        (apex_beta, false, 2.0 * f)
                    } else {
                        (apex_beta, true, 2.0 - 2.0 * f)
                    }
                }
            };
            let beta = p2.beta_start + (top - p2.beta_start) * u;
            let (tau, s) = p2.state_at_beta(beta, falling);
            phase_two_sample(sim, c, tau, &s)
        }
    }
}

/// Checks that need the simulated run and the leg schedule: ground clearance of every free
/// leg end, evaluated at `check_points_per_mode` interior instants of every mode.
pub fn dynamic_checks(sim: &Simulation) -> Vec<Check> {
    let model = &sim.model;
    let n = model.robot.legs as usize;
    let n_ends = 2 * n;
    let phi = model.geometry.phi_rad;
    let r = model.robot.core_radius_m;
    let travel = model.leg_travel_m();
    let x_ref = model.geometry.max_extension_m;
    let pts = sim.params.check_points_per_mode as usize;
    let mut free = (f64::INFINITY, None, 0usize);
    let mut swing = (f64::INFINITY, None, 0usize);
    let mut prot = vec![0.0; n];
    for (ci, span) in sim.spans.iter().enumerate() {
        let c = ci as u32;
        for (mode, t0, t1) in [
            (Mode::PhaseOne, span.t1s, span.t1e),
            (Mode::PhaseTwo, span.t1e, span.t2e),
        ] {
            let contact: &[usize] = &match mode {
                Mode::PhaseOne => [ci % n_ends, (ci + 1) % n_ends],
                Mode::PhaseTwo => [(ci + 1) % n_ends, usize::MAX],
            };
            let swings: [usize; 2] = match mode {
                Mode::PhaseOne => [usize::MAX; 2],
                Mode::PhaseTwo if span.completed => [ci % n_ends, (ci + 2) % n_ends],
                Mode::PhaseTwo => [ci % n_ends, usize::MAX],
            };
            if t1 <= t0 {
                continue;
            }
            for i in 0..pts {
                let f = (i as f64 + 0.5) / pts as f64;
                let s = grid_state(sim, mode, c, t1 - t0, f);
                for (leg, p) in prot.iter_mut().enumerate() {
                    *p = leg_protrusion(sim, leg, &s).0;
                }
                for e in 0..n_ends {
                    if contact.contains(&e) {
                        continue;
                    }
                    let p = if e < n { prot[e] } else { travel - prot[e - n] };
                    let sin_a = (s.core_angle_rad + e as f64 * phi).sin();
                    let height = s.center.y + (r + p) * sin_a;
                    if swings.contains(&e) {
                        let locked = s.center.y + (r + x_ref) * sin_a;
                        let ratio = if locked > 0.0 {
                            height / locked
                        } else {
                            height
                        };
                        if ratio < swing.0 {
                            swing = (ratio, Some(s.t_s), e);
                        }
                    } else if height < free.0 {
                        free = (height, Some(s.t_s), e);
                    }
                }
            }
        }
    }
    let mut out = Vec::new();
    if free.0.is_finite() {
        let mut c = Check::new(
            "free_end_clearance",
            free.0 > 0.0,
            free.0,
            "m",
            format!(
                "lowest free leg end (end {}) is {:.6} m above the ground at t = {:.6} s; must be > 0",
                free.2 + 1,
                free.0,
                free.1.unwrap_or(0.0)
            ),
        );
        c.worst_time_s = free.1;
        out.push(c);
    }
    if swing.0.is_finite() {
        let mut c = Check::new(
            "swing_end_clearance",
            swing.0 > 0.0,
            swing.0,
            "ratio",
            format!(
                "the lifting or landing end {} in Phase II keeps {:.4} of the clearance a locked leg would have at t = {:.6} s; must be > 0",
                swing.2 + 1,
                swing.0,
                swing.1.unwrap_or(0.0)
            ),
        );
        c.worst_time_s = swing.1;
        out.push(c);
    }
    out
}
