//! The full kinematic state of core and legs at one instant (positions, velocities and
//! accelerations of the core and every leg's slide), the legs' planned slides from the
//! schedule, and each leg centre's position and velocity: shared by the motion with leg
//! mass (its impacts), the inverse dynamics and the energy.

use serde::{Deserialize, Serialize};

use crate::math::vec2::Vec2;
use crate::model::Model;
use crate::motion::phase_one::PhaseOneState;
use crate::motion::schedule::{LegSchedule, Segment, quintic_blend};

/// Phase of a sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Mode {
    /// Two-point contact.
    PhaseOne,
    /// One-point contact.
    PhaseTwo,
}

impl Mode {
    /// 1 or 2.
    pub fn number(self) -> u8 {
        match self {
            Mode::PhaseOne => 1,
            Mode::PhaseTwo => 2,
        }
    }
}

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

impl ContactPoint {
    /// The unit vector u of the contact's leg (along its reference end, the module docs'
    /// (cos, sin)(psi + k phi)), from the lever: the contact end lies on the leg's axis, so
    /// u = lever / |lever| for the reference end and its negative for the other end. One
    /// square root and no trigonometry (tests/contact_axes.rs: equal to the trigonometric
    /// axis to 1e-15).
    pub fn leg_axis(&self) -> Vec2 {
        // A lever is a leg's reach (~0.1 to 10 m): its squared length neither overflows nor
        // underflows, so the plain square root (not hypot's scaling) is exact to rounding.
        let w = self.lever * (1.0 / self.lever.norm2().sqrt());
        if self.reference_end { w } else { -w }
    }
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
    /// An empty state for `legs` legs, to be filled by `analysis::forces::kinematics::kinematics_at`.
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

pub(crate) fn reference(ext: LegMotion, reference_end: bool, travel: f64) -> LegMotion {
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

/// Each leg's centre relative to C and its velocity: the leg centre is at
/// (p_k + r - L/2) u_k, and it slides along u_k while turning with the core.
pub fn leg_centres<'a>(
    model: &'a Model,
    kin: &'a Kinematics,
) -> impl Iterator<Item = (Vec2, Vec2)> + 'a {
    let robot = &model.robot;
    let off = robot.core_radius_m - 0.5 * robot.leg_length_m;
    let phi = model.geometry.phi_rad;
    kin.legs.iter().enumerate().map(move |(k, lm)| {
        let u = Vec2::polar(kin.angle_rad + k as f64 * phi);
        let d = lm.protrusion_m + off;
        (
            u * d,
            kin.velocity + u * lm.rate_mps + u.perp() * (d * kin.spin),
        )
    })
}

/// Fills `out` with the Phase I state `s` of cycle `cycle`, which started at `t1s`, at local
/// time `tau`, the free legs on `schedule`. `s` may be any Phase I state (e.g. the one a
/// touchdown impact leaves).
#[allow(clippy::too_many_arguments)]
pub fn fill_phase_one_with(
    model: &Model,
    schedule: &LegSchedule,
    cycle: u32,
    t1s: f64,
    tau: f64,
    s: &PhaseOneState,
    out: &mut Kinematics,
) {
    fill_phase_one_inner(model, Some(schedule), cycle, t1s, tau, s, out);
}

/// [`fill_phase_one_with`] without the free legs (their entries of `out.legs` are left as
/// they were): all the inverse dynamics of massless legs needs.
pub fn fill_phase_one_contacts(
    model: &Model,
    cycle: u32,
    t1s: f64,
    tau: f64,
    s: &PhaseOneState,
    out: &mut Kinematics,
) {
    fill_phase_one_inner(model, None, cycle, t1s, tau, s, out);
}

fn fill_phase_one_inner(
    model: &Model,
    schedule: Option<&LegSchedule>,
    cycle: u32,
    t1s: f64,
    tau: f64,
    s: &PhaseOneState,
    out: &mut Kinematics,
) {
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
    let rear_leg = LegMotion {
        protrusion_m: s.r1,
        rate_mps: s.r1_rate,
        accel_mps2: s.r1_accel,
    };
    let front_leg = LegMotion {
        protrusion_m: s.r2,
        rate_mps: s.r2_rate,
        accel_mps2: s.r2_accel,
    };
    out.legs[rear % n] = reference(rear_leg, rear < n, travel);
    out.legs[front % n] = reference(front_leg, front < n, travel);
    if let Some(schedule) = schedule {
        for (leg, lm) in out.legs.iter_mut().enumerate() {
            if leg != rear % n && leg != front % n {
                *lm = free_leg_motion(&schedule.legs[leg], t, travel, g.max_extension_m);
            }
        }
    }
}
