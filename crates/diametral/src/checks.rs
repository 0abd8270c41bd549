//! Feasibility checks. Each has a pass/fail, a signed margin (positive = passes by that
//! much, in the check's unit), a one-line reason and, where it varies in time, when it is
//! worst.

use serde::{Deserialize, Serialize};

use crate::model::Model;
use crate::phase_two::{PhaseTwoEnd, g_over};
use crate::schedule::{Segment, quintic_blend};
use crate::simulation::{Mode, Simulation};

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

/// The numbers behind one check, without its detail text: what a design evaluation needs
/// (the detail strings are built only by [`static_checks`] and [`dynamic_checks`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CheckValue {
    /// Stable snake-case name (as in [`Check::name`]).
    pub name: &'static str,
    /// Whether it passes.
    pub ok: bool,
    /// Signed margin (as in [`Check::margin`]).
    pub margin: f64,
}

/// Intermediate numbers of the static checks, shared by the numbers-only and the full form.
struct StaticParts {
    values: [CheckValue; 5],
    lo: f64,
    hi: f64,
    speed: f64,
    need: f64,
}

fn static_parts(model: &Model) -> StaticParts {
    let g = &model.geometry;
    let robot = &model.robot;
    let theta0 = model.gait.theta0_deg;
    let (lo, hi) = g.theta0_range_deg;
    let m_theta = (theta0 - lo).min(hi - theta0);
    let m_r10 = model.gait.r10_m - robot.min_protrusion_m;
    // Lowest C over the gait is h (Phase I: y = R[cos phi - cos(phi + 2 theta)] is least at
    // the ends of [beta0, theta0]; Phase II: y = rho sin beta >= rho sin theta0).
    let m_core = g.transition_height_m - robot.core_radius_m;
    // Contact ends span [r10, max_extension]; the opposite end of a leg protrudes
    // L - 2r - p. Free legs move monotonically between such values.
    let top = robot.max_protrusion_m();
    let m_travel = top - g.max_extension_m;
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
    let v = |name, ok, margin| CheckValue { name, ok, margin };
    StaticParts {
        values: [
            v("theta0_range", theta0 > lo && theta0 <= hi, m_theta),
            v("initial_extension", m_r10 >= 0.0, m_r10),
            v("core_ground_clearance", m_core > 0.0, m_core),
            v(
                "leg_travel",
                m_travel >= 0.0 && m_r10 >= 0.0,
                m_travel.min(m_r10),
            ),
            v(PHASE2_ENERGY, m_energy > 0.0, m_energy),
        ],
        lo,
        hi,
        speed,
        need,
    }
}

/// The static checks as numbers only, in the order of [`static_checks`] (no allocation).
pub fn static_values(model: &Model) -> [CheckValue; 5] {
    static_parts(model).values
}

/// Checks that need no simulation: theta0 range, r_{1,0}, core clearance, leg travel and
/// the Phase II energy condition (the corrected Eq. 5).
pub fn static_checks(model: &Model) -> Vec<Check> {
    let g = &model.geometry;
    let robot = &model.robot;
    let theta0 = model.gait.theta0_deg;
    let StaticParts {
        values,
        lo,
        hi,
        speed,
        need,
    } = static_parts(model);
    let details = [
        format!(
            "theta0 = {theta0} deg must lie in ({lo}, {hi}] for N = {}",
            robot.legs
        ),
        format!(
            "r10 = {} m must be >= least protrusion {} m",
            model.gait.r10_m, robot.min_protrusion_m
        ),
        format!(
            "lowest centre height h = {:.6} m must exceed core radius r = {} m",
            g.transition_height_m, robot.core_radius_m
        ),
        format!(
            "largest extension {:.6} m (2R sin theta0 - r) must be <= L - 2r - least protrusion = {:.6} m",
            g.max_extension_m,
            robot.max_protrusion_m()
        ),
        format!(
            "speed before braking {speed:.6} m/s must exceed {need:.6} m/s for Phase II to pass its apex (Eq. 5 corrected, {} impacts)",
            match model.gait.impact_model {
                crate::transition::ImpactModel::Paper => "paper",
                crate::transition::ImpactModel::RigidBody => "rigid_body",
            }
        ),
    ];
    let units = ["deg", "m", "m", "m", "m/s"];
    values
        .iter()
        .zip(details)
        .zip(units)
        .map(|((v, detail), unit)| Check::new(v.name, v.ok, v.margin, unit, detail))
        .collect()
}

/// Extremes of the dynamic clearance checks over the grid: `(value, time [s], end index
/// from 0)` of the lowest free end (height [m]) and of the least swing-end ratio; `None` when
/// the run has no such end (or did not start).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DynamicExtrema {
    /// Lowest free leg end: height above the ground [m], time, end.
    pub free: Option<(f64, f64, usize)>,
    /// Least ratio of a lifting or landing end's clearance to a locked leg's, time, end.
    pub swing: Option<(f64, f64, usize)>,
}

impl DynamicExtrema {
    /// The dynamic checks as numbers only, in the order of [`dynamic_checks`].
    pub fn values(&self) -> impl Iterator<Item = CheckValue> + use<> {
        let free = self.free.filter(|f| f.0.is_finite()).map(|(h, _, _)| CheckValue {
            name: "free_end_clearance",
            ok: h > 0.0,
            margin: h,
        });
        let swing = self.swing.filter(|s| s.0.is_finite()).map(|(q, _, _)| CheckValue {
            name: "swing_end_clearance",
            ok: q > 0.0,
            margin: q,
        });
        free.into_iter().chain(swing)
    }
}

/// Index of the segment of `segs` active at `t` (the last one starting at or before `t`, as
/// [`crate::LegSchedule::segment`]), starting the search from the previous answer `hint`:
/// the grid's times increase, so this is almost always `hint` or the next one.
#[inline]
fn segment_index(segs: &[Segment], hint: usize, t: f64) -> usize {
    let mut i = hint.min(segs.len() - 1);
    if i > 0 && segs[i].span().0 > t {
        return segs.partition_point(|s| s.span().0 <= t).saturating_sub(1);
    }
    while i + 1 < segs.len() && segs[i + 1].span().0 <= t {
        i += 1;
    }
    i
}

/// The grid of the dynamic checks: `check_points_per_mode` interior instants of every mode,
/// uniform in time in Phase I and uniform in beta in Phase II (the closed-form time of an
/// angle needs no inversion), over the rise and the fall back after a stall. At each
/// instant the height of every leg end that is not in contact is
/// y_C + (r + p) sin(core angle + e phi), with p the end's scheduled protrusion.
///
/// This is the hot loop of a design evaluation: it keeps no per-instant allocation, reads
/// the leg schedule with a moving cursor, evaluates the contact protrusions from the
/// Phase I state it already has, and gets every end's sine from one `sin_cos` of the core
/// angle and a per-design table of sin/cos(e phi).
pub fn dynamic_extrema(sim: &Simulation) -> DynamicExtrema {
    let model = &sim.model;
    let g = &model.geometry;
    let n = model.robot.legs as usize;
    let n_ends = 2 * n;
    let phi = g.phi_rad;
    let r = model.robot.core_radius_m;
    let travel = model.leg_travel_m();
    let x_ref = g.max_extension_m;
    let rho = g.pivot_radius_m;
    let pi = std::f64::consts::PI;
    let pts = sim.params.check_points_per_mode as usize;
    let mut free = (f64::INFINITY, 0.0, 0usize);
    let mut swing = (f64::INFINITY, 0.0, 0usize);
    let mut found = (false, false);
    // Per design: sin/cos of each end's offset, a schedule cursor and a protrusion per leg.
    let rot: Vec<(f64, f64)> = (0..n_ends).map(|e| (e as f64 * phi).sin_cos()).collect();
    let mut cursor = vec![0usize; n];
    let mut prot = vec![0.0; n];
    let legs = &sim.schedule.legs;
    if legs.len() < n {
        return DynamicExtrema {
            free: None,
            swing: None,
        };
    }
    for (ci, span) in sim.spans.iter().enumerate() {
        let c = ci as u32;
        let cf = f64::from(c);
        for mode in [Mode::PhaseOne, Mode::PhaseTwo] {
            let (t0, t1) = match mode {
                Mode::PhaseOne => (span.t1s, span.t1e),
                Mode::PhaseTwo => (span.t1e, span.t2e),
            };
            let contact: [usize; 2] = match mode {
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
            let duration = t1 - t0;
            let p2 = &span.phase_two;
            // Phase II constants of the closed-form time of an angle.
            let (top, a, clock, g_start) = match p2.end {
                PhaseTwoEnd::Touchdown { .. } => {
                    let a = p2.energy - 1.0;
                    let xs = 0.5 * (p2.beta_start - std::f64::consts::FRAC_PI_2);
                    (p2.beta_end, a, (2.0 / p2.k).sqrt(), g_over(xs, a))
                }
                PhaseTwoEnd::Stall { apex_beta, .. } => (apex_beta, 0.0, 0.0, 0.0),
            };
            for i in 0..pts {
                let f = (i as f64 + 0.5) / pts as f64;
                // (time, centre height, core angle, r1, r2) at this instant.
                let (t, y, angle, r1, r2) = match mode {
                    Mode::PhaseOne => {
                        let tau = duration * f;
                        let st = model.phase_one.state(tau);
                        (
                            span.t1s + tau,
                            0.0 + st.center.y,
                            pi + st.theta - cf * phi,
                            st.r1,
                            st.r2,
                        )
                    }
                    Mode::PhaseTwo => {
                        let (falling, u) = match p2.end {
                            PhaseTwoEnd::Touchdown { .. } => (false, f),
                            PhaseTwoEnd::Stall { .. } => {
                                if f < 0.5 {
                                    (false, 2.0 * f)
                                } else {
                                    (true, 2.0 - 2.0 * f)
                                }
                            }
                        };
                        let beta = p2.beta_start + (top - p2.beta_start) * u;
                        let tau = match p2.end {
                            PhaseTwoEnd::Touchdown { .. } => {
                                let x = 0.5 * (beta - std::f64::consts::FRAC_PI_2);
                                clock * (g_over(x, a) - g_start)
                            }
                            PhaseTwoEnd::Stall { .. } => p2.time_at_beta(beta, falling),
                        };
                        (
                            span.t1e + tau,
                            0.0 + beta.sin() * rho,
                            2.0 * pi - beta - (cf + 1.0) * phi,
                            g.max_extension_m,
                            g.min_extension_m,
                        )
                    }
                };
                for (leg, p) in prot.iter_mut().enumerate() {
                    let segs = &legs[leg];
                    let k = segment_index(segs, cursor[leg], t);
                    cursor[leg] = k;
                    *p = match segs[k] {
                        Segment::Hold { p, .. } => p,
                        Segment::Move { t0, t1, p0, p1 } => {
                            let dt = t1 - t0;
                            if dt <= 0.0 {
                                p1
                            } else {
                                let s = ((t - t0) / dt).clamp(0.0, 1.0);
                                p0 + (p1 - p0) * quintic_blend(s).0
                            }
                        }
                        Segment::Contact {
                            end, reference_end, ..
                        } => {
                            let ext = match mode {
                                Mode::PhaseOne if end == c => r1,
                                Mode::PhaseOne if end == c + 1 => r2,
                                Mode::PhaseTwo if end == c + 1 => g.min_extension_m,
                                // The instant an end lands it has its touchdown protrusion.
                                _ => g.max_extension_m,
                            };
                            if reference_end { ext } else { travel - ext }
                        }
                    };
                }
                let (sa, ca) = angle.sin_cos();
                for (e, &(se, ce)) in rot.iter().enumerate() {
                    if e == contact[0] || e == contact[1] {
                        continue;
                    }
                    let p = if e < n { prot[e] } else { travel - prot[e - n] };
                    // sin(angle + e phi)
                    let sin_a = sa * ce + ca * se;
                    let height = y + (r + p) * sin_a;
                    if e == swings[0] || e == swings[1] {
                        let locked = y + (r + x_ref) * sin_a;
                        let ratio = if locked > 0.0 {
                            height / locked
                        } else {
                            height
                        };
                        if ratio < swing.0 {
                            swing = (ratio, t, e);
                            found.1 = true;
                        }
                    } else if height < free.0 {
                        free = (height, t, e);
                        found.0 = true;
                    }
                }
            }
        }
    }
    DynamicExtrema {
        free: found.0.then_some(free),
        swing: found.1.then_some(swing),
    }
}

/// Checks that need the simulated run and the leg schedule: ground clearance of every free
/// leg end, evaluated at `check_points_per_mode` interior instants of every mode (see
/// [`dynamic_extrema`]).
pub fn dynamic_checks(sim: &Simulation) -> Vec<Check> {
    let ext = dynamic_extrema(sim);
    let free = ext
        .free
        .map_or((f64::INFINITY, None, 0), |(h, t, e)| (h, Some(t), e));
    let swing = ext
        .swing
        .map_or((f64::INFINITY, None, 0), |(q, t, e)| (q, Some(t), e));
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::simulation::{Sample, core_state, leg_protrusion, phase_two_sample};
    use crate::{Gait, Model, Profile, Robot, SimulationParams, simulate};

    /// The straightforward form of the grid (full samples, schedule lookups, one `sin` per
    /// end): the optimised loop must find the same extremes.
    fn reference(sim: &Simulation) -> [(f64, f64, usize); 2] {
        let model = &sim.model;
        let n = model.robot.legs as usize;
        let n_ends = 2 * n;
        let phi = model.geometry.phi_rad;
        let r = model.robot.core_radius_m;
        let travel = model.leg_travel_m();
        let x_ref = model.geometry.max_extension_m;
        let pts = sim.params.check_points_per_mode as usize;
        let mut free = (f64::INFINITY, 0.0, 0usize);
        let mut swing = (f64::INFINITY, 0.0, 0usize);
        let grid = |mode, c: u32, duration: f64, f: f64| -> Sample {
            match mode {
                Mode::PhaseOne => core_state(sim, mode, c, duration * f),
                Mode::PhaseTwo => {
                    let p2 = &sim.spans[c as usize].phase_two;
                    let (top, falling, u) = match p2.end {
                        PhaseTwoEnd::Touchdown { .. } => (p2.beta_end, false, f),
                        PhaseTwoEnd::Stall { apex_beta, .. } if f < 0.5 => {
                            (apex_beta, false, 2.0 * f)
                        }
                        PhaseTwoEnd::Stall { apex_beta, .. } => (apex_beta, true, 2.0 - 2.0 * f),
                    };
                    let beta = p2.beta_start + (top - p2.beta_start) * u;
                    let (tau, s) = p2.state_at_beta(beta, falling);
                    phase_two_sample(sim, c, tau, &s)
                }
            }
        };
        for (ci, span) in sim.spans.iter().enumerate() {
            let c = ci as u32;
            for (mode, t0, t1) in [
                (Mode::PhaseOne, span.t1s, span.t1e),
                (Mode::PhaseTwo, span.t1e, span.t2e),
            ] {
                let contact = match mode {
                    Mode::PhaseOne => [ci % n_ends, (ci + 1) % n_ends],
                    Mode::PhaseTwo => [(ci + 1) % n_ends, usize::MAX],
                };
                let swings = match mode {
                    Mode::PhaseOne => [usize::MAX; 2],
                    Mode::PhaseTwo if span.completed => [ci % n_ends, (ci + 2) % n_ends],
                    Mode::PhaseTwo => [ci % n_ends, usize::MAX],
                };
                if t1 <= t0 {
                    continue;
                }
                for i in 0..pts {
                    let s = grid(mode, c, t1 - t0, (i as f64 + 0.5) / pts as f64);
                    let prot: Vec<f64> = (0..n).map(|l| leg_protrusion(sim, l, &s).0).collect();
                    for e in (0..n_ends).filter(|e| !contact.contains(e)) {
                        let p = if e < n { prot[e] } else { travel - prot[e - n] };
                        let sin_a = (s.core_angle_rad + e as f64 * phi).sin();
                        let height = s.center.y + (r + p) * sin_a;
                        if swings.contains(&e) {
                            let locked = s.center.y + (r + x_ref) * sin_a;
                            let q = if locked > 0.0 { height / locked } else { height };
                            if q < swing.0 {
                                swing = (q, s.t_s, e);
                            }
                        } else if height < free.0 {
                            free = (height, s.t_s, e);
                        }
                    }
                }
            }
        }
        [free, swing]
    }

    #[test]
    fn optimised_grid_matches_the_straightforward_one() {
        let mut n_cases = 0;
        for legs in [2u32, 3, 4, 7] {
            let (lo, hi) = crate::theta0_range_deg(legs);
            for frac in [0.15, 0.5, 0.85] {
                for rate in [0.1, 0.25, 2.0] {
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
                        cycles: 5,
                        sample_rate_hz: 0.0,
                        check_points_per_mode: 16,
                    };
                    let sim = simulate(&model, &params).unwrap();
                    if sim.spans.is_empty() {
                        continue;
                    }
                    n_cases += 1;
                    let fast = dynamic_extrema(&sim);
                    let [free, swing] = reference(&sim);
                    let (f, s) = (fast.free.unwrap(), fast.swing.unwrap());
                    assert!((f.0 - free.0).abs() < 1e-12, "{legs} {frac} {rate}: {f:?} {free:?}");
                    assert!((s.0 - swing.0).abs() < 1e-12, "{legs} {frac} {rate}: {s:?} {swing:?}");
                    // Where two ends tie (to rounding) either may be reported; otherwise the
                    // same end at the same instant.
                    for (a, b) in [(f, free), (s, swing)] {
                        if a.2 == b.2 {
                            assert!((a.1 - b.1).abs() < 1e-12, "{a:?} {b:?}");
                        }
                    }
                }
            }
        }
        assert!(n_cases >= 20, "{n_cases}");
    }
}
