//! The full kinematic state of core and legs at one instant (the inverse dynamics' input),
//! from the closed-form motion and the leg schedule.

use serde::{Deserialize, Serialize};

use crate::math::vec2::Vec2;
use crate::motion::phase_one::PhaseOneState;
use crate::motion::phase_two::{PhaseTwo, PhaseTwoState};
use crate::motion::run::{Mode, Motion};
use crate::motion::schedule::{Segment, quintic_blend};

/// Protrusion of a leg's reference end and its first two time derivatives.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct LegMotion {
    /// p [m].
    pub protrusion_m: f64,
    /// p-dot [m/s].
    pub rate_mps: f64,
    /// p-ddot [m/s^2].
    pub accel_mps2: f64,
}

/// A leg tip on the ground.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ContactPoint {
    /// Contact end, 0-based (modulo 2N).
    pub end: usize,
    /// Its leg, 0-based.
    pub leg: usize,
    /// Whether the contact end is the leg's reference end (end < N).
    pub reference_end: bool,
    /// X - C: from the centre to the ground point, exact ground geometry (its y is -C_y) [m].
    pub lever: Vec2,
}

/// Full kinematic state of core and legs at one instant, with every acceleration the
/// inverse dynamics needs (the closed forms of Eqs. 3, 18, 19, 21 and the leg schedule).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Kinematics {
    /// Time [s].
    pub t_s: f64,
    /// Phase.
    pub mode: Mode,
    /// Cycle index.
    pub cycle: u32,
    /// Centre C [m].
    pub center: Vec2,
    /// C-dot [m/s].
    pub velocity: Vec2,
    /// C-ddot [m/s^2].
    pub acceleration: Vec2,
    /// Core angle psi: direction of end 1 [rad] (as `Sample::core_angle_rad`).
    pub angle_rad: f64,
    /// psi-dot [rad/s].
    pub spin: f64,
    /// psi-ddot [rad/s^2].
    pub spin_accel: f64,
    /// Contact 1 (rear, Phase I only) and contact 2 (front / pivot).
    pub contacts: [Option<ContactPoint>; 2],
    /// Every leg's reference-end motion, `N` entries.
    pub legs: Vec<LegMotion>,
}

impl Kinematics {
    /// An empty state for `legs` legs, to be filled by [`kinematics_at`].
    pub fn new(legs: usize) -> Self {
        Self {
            t_s: 0.0,
            mode: Mode::PhaseOne,
            cycle: 0,
            center: Vec2::default(),
            velocity: Vec2::default(),
            acceleration: Vec2::default(),
            angle_rad: 0.0,
            spin: 0.0,
            spin_accel: 0.0,
            contacts: [None, None],
            legs: vec![LegMotion::default(); legs],
        }
    }
}

fn reference(ext: LegMotion, reference_end: bool, travel: f64) -> LegMotion {
    if reference_end {
        ext
    } else {
        LegMotion {
            protrusion_m: travel - ext.protrusion_m,
            rate_mps: -ext.rate_mps,
            accel_mps2: -ext.accel_mps2,
        }
    }
}

/// Motion of a free leg from its schedule at time `t`: the quintic of a `Move` (with its
/// second derivative), or a `Hold`. At a touchdown instant the leg's `Move` is used (it
/// ends at rest with the touchdown protrusion).
pub fn free_leg_motion(
    segments: &[Segment],
    t: f64,
    travel: f64,
    landing_extension: f64,
) -> LegMotion {
    let i = segments
        .partition_point(|s| s.span().0 <= t)
        .saturating_sub(1);
    let mut seg = &segments[i];
    if matches!(seg, Segment::Contact { .. })
        && i > 0
        && segments[i - 1].span().1 >= t
        && !matches!(segments[i - 1], Segment::Contact { .. })
    {
        seg = &segments[i - 1];
    }
    match *seg {
        Segment::Hold { p, .. } => LegMotion {
            protrusion_m: p,
            rate_mps: 0.0,
            accel_mps2: 0.0,
        },
        Segment::Move { t0, t1, p0, p1 } => {
            let dt = t1 - t0;
            if dt <= 0.0 {
                return LegMotion {
                    protrusion_m: p1,
                    rate_mps: 0.0,
                    accel_mps2: 0.0,
                };
            }
            let s = ((t - t0) / dt).clamp(0.0, 1.0);
            let (b, db, ddb) = quintic_blend(s);
            LegMotion {
                protrusion_m: p0 + (p1 - p0) * b,
                rate_mps: (p1 - p0) * db / dt,
                accel_mps2: (p1 - p0) * ddb / (dt * dt),
            }
        }
        // Only reached if the caller mislabels a contact leg as free.
        Segment::Contact { reference_end, .. } => reference(
            LegMotion {
                protrusion_m: landing_extension,
                rate_mps: 0.0,
                accel_mps2: 0.0,
            },
            reference_end,
            travel,
        ),
    }
}

/// Fills `out` with the Phase I state `s` of cycle `cycle`, which started at `t1s`, at local
/// time `tau`. `s` may be any Phase I state (e.g. the one a touchdown impact leaves).
pub fn fill_phase_one(
    sim: &Motion,
    cycle: u32,
    t1s: f64,
    tau: f64,
    s: &PhaseOneState,
    out: &mut Kinematics,
) {
    let model = &sim.model;
    let g = &model.geometry;
    let n = model.robot.legs as usize;
    let n_ends = 2 * n;
    let travel = model.leg_travel_m();
    let cf = f64::from(cycle);
    let t = t1s + tau;
    out.t_s = t;
    out.mode = Mode::PhaseOne;
    out.cycle = cycle;
    out.center = Vec2::new(cf * g.step_length_m, 0.0) + s.center;
    out.velocity = s.velocity;
    out.acceleration = s.acceleration;
    out.angle_rad = std::f64::consts::PI + s.theta - cf * g.phi_rad;
    out.spin = s.theta_rate;
    out.spin_accel = s.theta_accel;
    let rear = cycle as usize % n_ends;
    let front = (cycle as usize + 1) % n_ends;
    let cp = |end: usize, lever: Vec2| ContactPoint {
        end,
        leg: end % n,
        reference_end: end < n,
        lever,
    };
    out.contacts = [
        Some(cp(rear, -s.center)),
        Some(cp(front, Vec2::new(g.step_length_m, 0.0) - s.center)),
    ];
    for (leg, lm) in out.legs.iter_mut().enumerate() {
        *lm = if leg == rear % n {
            let e = LegMotion {
                protrusion_m: s.r1,
                rate_mps: s.r1_rate,
                accel_mps2: s.r1_accel,
            };
            reference(e, rear < n, travel)
        } else if leg == front % n {
            let e = LegMotion {
                protrusion_m: s.r2,
                rate_mps: s.r2_rate,
                accel_mps2: s.r2_accel,
            };
            reference(e, front < n, travel)
        } else {
            free_leg_motion(&sim.schedule.legs[leg], t, travel, g.max_extension_m)
        };
    }
}

/// Fills `out` with the Phase II state of cycle `cycle` (solution `p2`, started at `t1e`)
/// at local time `tau` (Eqs. 19, 21).
pub fn fill_phase_two(
    sim: &Motion,
    cycle: u32,
    t1e: f64,
    p2: &PhaseTwo,
    tau: f64,
    out: &mut Kinematics,
) {
    fill_phase_two_state(sim, cycle, t1e, tau, &p2.state(tau), out);
}

/// [`fill_phase_two`] for a pendulum state `st` already known at local time `tau`.
pub fn fill_phase_two_state(
    sim: &Motion,
    cycle: u32,
    t1e: f64,
    tau: f64,
    st: &PhaseTwoState,
    out: &mut Kinematics,
) {
    let model = &sim.model;
    let g = &model.geometry;
    let n = model.robot.legs as usize;
    let travel = model.leg_travel_m();
    let rho = g.pivot_radius_m;
    let (sb, cb) = st.beta.sin_cos();
    let cf = f64::from(cycle);
    let q = Vec2::new((cf + 1.0) * g.step_length_m, 0.0);
    let t = t1e + tau;
    out.t_s = t;
    out.mode = Mode::PhaseTwo;
    out.cycle = cycle;
    out.center = q + Vec2::new(-cb, sb) * rho;
    out.velocity = Vec2::new(sb, cb) * (rho * st.beta_rate);
    out.acceleration = Vec2::new(sb, cb) * (rho * st.beta_accel)
        + Vec2::new(cb, -sb) * (rho * st.beta_rate * st.beta_rate);
    out.angle_rad = 2.0 * std::f64::consts::PI - st.beta - (cf + 1.0) * g.phi_rad;
    out.spin = -st.beta_rate;
    out.spin_accel = -st.beta_accel;
    let pivot = (cycle as usize + 1) % (2 * n);
    out.contacts = [
        None,
        Some(ContactPoint {
            end: pivot,
            leg: pivot % n,
            reference_end: pivot < n,
            lever: Vec2::new(cb, -sb) * rho,
        }),
    ];
    for (leg, lm) in out.legs.iter_mut().enumerate() {
        *lm = if leg == pivot % n {
            let e = LegMotion {
                protrusion_m: g.min_extension_m,
                rate_mps: 0.0,
                accel_mps2: 0.0,
            };
            reference(e, pivot < n, travel)
        } else {
            free_leg_motion(&sim.schedule.legs[leg], t, travel, g.max_extension_m)
        };
    }
}

/// Fills `out` with the state at local time `tau` into `mode` of cycle `cycle` (which must
/// be a started cycle of `sim`).
pub fn kinematics_at(sim: &Motion, mode: Mode, cycle: u32, tau: f64, out: &mut Kinematics) {
    let span = &sim.spans[cycle as usize];
    match mode {
        Mode::PhaseOne => {
            let s = sim.model.phase_one.state(tau);
            fill_phase_one(sim, cycle, span.t1s, tau, &s, out);
        }
        Mode::PhaseTwo => fill_phase_two(sim, cycle, span.t1e, &span.phase_two, tau, out),
    }
}

/// Local time of sample `i` of `sim` within its mode [s].
pub fn sample_local_time(sim: &Motion, i: usize) -> f64 {
    let s = &sim.samples[i];
    let span = &sim.spans[s.cycle as usize];
    match s.mode {
        Mode::PhaseOne => s.t_s - span.t1s,
        Mode::PhaseTwo => s.t_s - span.t1e,
    }
}
