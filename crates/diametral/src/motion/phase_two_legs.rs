//! Phase II with leg mass: the core turns about the pivot contact Q while every leg slides
//! along its diameter by its planned motion (the pivot leg locked with its contact end on Q,
//! the free legs on their scheduled rest-to-rest quintics). One degree of freedom, beta.
//!
//! # Equation of motion (Lagrange; derivation in docs/model.md, "Phase II with leg mass")
//!
//! In the frame that turns with the core, with Q at the origin and the pivot end along +z,
//! the centre is at a = (-rho, 0) and leg k's centre at w_k = a + d_k(t) v_k, where
//! v_k = (cos, sin)(alpha_k), alpha_k = (k - j_p) phi (j_p the pivot end, 0-based),
//! d_k = p_k + r - L/2 and p_k the planned protrusion of leg k's reference end. The frame
//! turns at Omega = psi-dot = -beta-dot. With x = Q + Rot(-beta) w:
//!
//! T = 1/2 J(t) beta-dot^2 - h(t) beta-dot + 1/2 M_r sum d_k-dot^2,
//! V = g (-sin beta S_z(t) + cos beta S_y(t)),
//!
//! J = I_c + N J_r + M_d rho^2 + M_r sum |w_k|^2 (J_r = M_r L^2/12),
//! h = M_r sum d_k-dot (a x v_k), S = M_d a + M_r sum w_k (first mass moment about Q).
//!
//! The actuators and the bearings are ideal rheonomic constraints (no virtual work at fixed
//! t) and Q does not move, so Lagrange's equation has no generalised force:
//!
//! J beta-ddot + J-dot beta-dot - h-dot - g (cos beta S_z + sin beta S_y) = 0,
//!
//! J-dot = 2 M_r sum d_k-dot (a . v_k + d_k), h-dot = M_r sum d_k-ddot (a x v_k). With
//! M_r = 0 this is Eq. (19). The sliding rates enter through J-dot beta-dot (a Coriolis
//! term) and h-dot (the reaction to accelerating a leg off the pivot's radius).
//!
//! There is no energy first integral: the actuators do work at the rate
//! P = sum_k F_k d_k-dot, F_k = M_r (x_k-ddot - g) . u_k (Newton on each free leg), which is
//! integrated with the motion. E(t) - E(0) - W(t) = 0 is the energy balance.
//!
//! # Integration and events
//!
//! The state (beta, beta-dot, W) is integrated by Taylor series
//! ([`crate::motion::phase_two_taylor`]: between two breakpoints of the plans the equation
//! has polynomial coefficients in time, so the series follow order by order from
//! recurrences), order 24, each step as long as its truncated terms stay below [`TOL`], in
//! pieces between the plans' breakpoints ([`LegSystem::breakpoints`]: where a quintic starts
//! or ends the right-hand side is only C2). Two or three steps cover a Phase II. A step's
//! series is its exact dense output and is kept for evaluation at any instant afterwards.
//! Events are sought on four sub-intervals of every step and located on the series to
//! 1e-13 s: touchdown (beta = 180 deg - theta0, upward) and the fall back after a stall
//! (beta = theta0, downward) by safeguarded Newton with the series' beta-dot as slope
//! (bracket kept) and the stall apex (beta-dot = 0, downward) by bracketed Illinois false
//! position; the first ground contact of the core or of any non-pivot leg end (height below
//! -1e-12 m) on demand, [`LegPhaseTwo::ground_contact`]. (Until session 11 the integrator was Verner's 9(8) pair of the
//! `differential-equations` crate on the point-wise right-hand side; it is now the tests'
//! independent oracle, tests/legmass.rs.)

use serde::{Deserialize, Serialize};

use crate::math::vec2::Vec2;
use crate::model::Model;
use crate::motion::body::{ContactPoint, Kinematics, LegMotion, Mode, free_leg_motion};
use crate::motion::phase_two::{PhaseTwoEnd, PhaseTwoState};
use crate::motion::phase_two_taylor::{
    LegPoly, MotionPolys, NT, ORDER, Series, expand, quintic_blend_series,
};
use crate::motion::schedule::{LegSchedule, Segment, quintic_blend};

/// Local tolerance of the Phase II integration: each step's last two Taylor terms of beta,
/// beta-dot and W below this times max(1, |value|), i.e. truncation at rounding level.
/// Against a Verner 9(8) integration of the point-wise equation at rtol 1e-13
/// (tests/legmass.rs, 40 random cycles): beta within 1.2e-12 rad, beta-dot within 2.1e-14
/// rad/s, the work within 8.5e-17 of the energy scale; with M_r = 0 against the closed form
/// within the test's 1e-10. 1e-13 saved only ~3 % of the leg-mass evaluation.
pub const TOL: f64 = 1e-15;
/// Tolerance of a coarse trial ([`LegPhaseTwo::solve_coarse`]): durations within 5.8e-12 s
/// of [`TOL`]'s (tests/legmass.rs, 60 random cycles), ~0.75 of its expansions.
pub const COARSE_TOL: f64 = 1e-8;
/// Event times are located to this many seconds on the dense output.
pub const EVENT_TOL_S: f64 = 1e-13;
/// A ground contact is an end (or the core) below this height [m] (negative: rounding at
/// the lifting and landing instants, where an end is exactly on the ground, is not one).
pub const GROUND_TOL_M: f64 = -1e-12;
/// A plan's breakpoint closer than this to the current start of a piece of the
/// integration is not split at [s].
const BREAK_MIN_S: f64 = 1e-12;
/// Longest Phase II the integration follows [s] (a stall that balances almost exactly on
/// the upright can take arbitrarily long).
pub const MAX_DURATION_S: f64 = 60.0;

/// Mass and geometry of core and legs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LegBody {
    /// Core mass M_d [kg].
    pub core_mass_kg: f64,
    /// Core inertia about C, I_c [kg m^2].
    pub core_inertia_kgm2: f64,
    /// Mass of each leg M_r [kg].
    pub leg_mass_kg: f64,
    /// Inertia of each leg about its centre, J_r = M_r L^2 / 12 [kg m^2].
    pub leg_inertia_kgm2: f64,
    /// Core radius r [m].
    pub core_radius_m: f64,
    /// Leg length L [m].
    pub leg_length_m: f64,
    /// g [m/s^2].
    pub gravity_mps2: f64,
    /// Number of legs N.
    pub legs: usize,
    /// phi = 180/N [rad].
    pub phi_rad: f64,
}

impl LegBody {
    /// The body of `model`'s robot.
    pub fn from_model(model: &Model) -> Self {
        let r = &model.robot;
        Self {
            core_mass_kg: model.mass.mass_kg,
            core_inertia_kgm2: model.mass.inertia_kgm2,
            leg_mass_kg: r.leg_mass_kg,
            leg_inertia_kgm2: r.leg_mass_kg * r.leg_length_m * r.leg_length_m / 12.0,
            core_radius_m: r.core_radius_m,
            leg_length_m: r.leg_length_m,
            gravity_mps2: r.gravity_mps2,
            legs: r.legs as usize,
            phi_rad: model.geometry.phi_rad,
        }
    }

    /// Total mass M_d + N M_r [kg].
    pub fn total_mass_kg(&self) -> f64 {
        self.core_mass_kg + self.legs as f64 * self.leg_mass_kg
    }

    /// Sum of the protrusions of one leg's two ends, L - 2r [m].
    pub fn travel_m(&self) -> f64 {
        self.leg_length_m - 2.0 * self.core_radius_m
    }
}

/// Everything one Phase II needs: the body, the pivot, the start and each leg's plan.
#[derive(Debug, Clone, PartialEq)]
pub struct LegPhaseTwoSetup {
    /// Mass and geometry.
    pub body: LegBody,
    /// Pivot distance rho = |CQ| = r + r_{1,0} [m].
    pub pivot_radius_m: f64,
    /// theta0 [rad]: beta at the start; touchdown at 180 deg - theta0.
    pub theta0_rad: f64,
    /// Pivot end j_p, 0-based modulo 2N (end j points along psi + j phi).
    pub pivot_end: usize,
    /// Cycle index (positions: Q is at z = (cycle + 1) a).
    pub cycle: u32,
    /// Step length a [m].
    pub step_length_m: f64,
    /// Absolute time of the braking instant, the clock of the plans [s].
    pub t_start_s: f64,
    /// beta-dot just after braking [rad/s].
    pub beta_rate_start: f64,
    /// Protrusion plan of each leg's reference end (`legs` entries, absolute times): a
    /// `Hold` or a `Move` (a rest-to-rest quintic, held at its end values outside its span).
    /// The pivot leg's entry must hold its contact protrusion.
    pub plans: Vec<Segment>,
}

impl LegPhaseTwoSetup {
    /// The setup of cycle `cycle`'s Phase II in `model`, braking at absolute time `t_start_s`
    /// with post-braking rate `beta_rate_start`, the free legs on `schedule` (each leg's
    /// segment active just after braking; the pivot leg locked at r_{1,0}).
    pub fn for_cycle(
        model: &Model,
        schedule: &LegSchedule,
        cycle: u32,
        t_start_s: f64,
        beta_rate_start: f64,
    ) -> Self {
        let n = model.robot.legs as usize;
        let g = &model.geometry;
        let pivot_end = (cycle as usize + 1) % (2 * n);
        let travel = model.leg_travel_m();
        let plans = (0..n)
            .map(|k| {
                if k == pivot_end % n {
                    let p = if pivot_end < n {
                        g.min_extension_m
                    } else {
                        travel - g.min_extension_m
                    };
                    Segment::Hold {
                        t0: t_start_s,
                        t1: t_start_s,
                        p,
                    }
                } else if schedule.legs.len() == n {
                    *schedule.segment(k, t_start_s)
                } else {
                    Segment::Hold {
                        t0: t_start_s,
                        t1: t_start_s,
                        p: 0.5 * travel,
                    }
                }
            })
            .collect();
        Self {
            body: LegBody::from_model(model),
            pivot_radius_m: g.pivot_radius_m,
            theta0_rad: g.theta0_rad,
            pivot_end,
            cycle,
            step_length_m: g.step_length_m,
            t_start_s,
            beta_rate_start,
            plans,
        }
    }
}

/// A leg end or the core touching the ground during Phase II.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GroundContact {
    /// Time since the start of Phase II [s].
    pub time_s: f64,
    /// The end (0-based, modulo 2N), or `None` for the core.
    pub end: Option<u32>,
}

/// Precomputed per-leg constants of one Phase II.
#[derive(Debug, Clone, Copy)]
struct LegConst {
    /// v_k = (cos, sin)(alpha_k).
    v: Vec2,
    /// a . v_k = -rho v_z.
    a_dot_v: f64,
    /// a x v_k = -rho v_y.
    a_cross_v: f64,
}

/// A leg's plan over one Phase II, decoded once (the right-hand side evaluates it at every
/// stage): the same arithmetic as [`free_leg_motion`] on its single segment.
#[derive(Debug, Clone, Copy)]
enum Plan {
    /// Held at this protrusion (also a move of zero duration, at its end value).
    Hold(f64),
    /// The rest-to-rest quintic from p0 at t0 to p1 at t0 + dt (absolute times).
    Move { t0: f64, dt: f64, p0: f64, p1: f64 },
    /// Anything else: evaluated by [`free_leg_motion`].
    Other(Segment),
}

impl Plan {
    fn of(seg: &Segment) -> Self {
        match *seg {
            Segment::Hold { p, .. } => Plan::Hold(p),
            Segment::Move { t0, t1, p0, p1 } => {
                let dt = t1 - t0;
                if dt <= 0.0 {
                    Plan::Hold(p1)
                } else {
                    Plan::Move { t0, dt, p0, p1 }
                }
            }
            Segment::Contact { .. } => Plan::Other(*seg),
        }
    }

    fn at(&self, t: f64, travel: f64) -> LegMotion {
        match *self {
            Plan::Hold(p) => LegMotion {
                protrusion_m: p,
                rate_mps: 0.0,
                accel_mps2: 0.0,
            },
            Plan::Move { t0, dt, p0, p1 } => {
                let s = ((t - t0) / dt).clamp(0.0, 1.0);
                let (b, db, ddb) = quintic_blend(s);
                LegMotion {
                    protrusion_m: p0 + (p1 - p0) * b,
                    rate_mps: (p1 - p0) * db / dt,
                    accel_mps2: (p1 - p0) * ddb / (dt * dt),
                }
            }
            Plan::Other(seg) => free_leg_motion(std::slice::from_ref(&seg), t, travel, 0.0),
        }
    }
}

/// The Phase II system with leg mass (the ODE right-hand side and its helpers).
#[derive(Debug, Clone)]
pub struct LegSystem {
    setup: LegPhaseTwoSetup,
    consts: Vec<LegConst>,
    plans: Vec<Plan>,
    offset: f64,
    travel: f64,
    j0: f64,
    /// The legs whose plan is not a hold (the right-hand side evaluates only these).
    moving: Vec<usize>,
    /// The held legs' constant parts of the sums of |w_k|^2, S_z and S_y (without M_r).
    held: (f64, f64, f64),
}

impl LegSystem {
    /// Prepares `setup`.
    pub fn new(setup: LegPhaseTwoSetup) -> Self {
        let b = &setup.body;
        let rho = setup.pivot_radius_m;
        let consts = (0..b.legs)
            .map(|k| {
                let v = Vec2::polar((k as f64 - setup.pivot_end as f64) * b.phi_rad);
                LegConst {
                    v,
                    a_dot_v: -rho * v.z,
                    a_cross_v: -rho * v.y,
                }
            })
            .collect::<Vec<LegConst>>();
        let plans: Vec<Plan> = setup.plans.iter().map(Plan::of).collect();
        let offset = b.core_radius_m - 0.5 * b.leg_length_m;
        let mut held = (0.0, 0.0, 0.0);
        let mut moving = Vec::new();
        for (k, (plan, c)) in plans.iter().zip(&consts).enumerate() {
            match *plan {
                Plan::Hold(p) => {
                    let d = p + offset;
                    held.0 += rho * rho + 2.0 * d * c.a_dot_v + d * d;
                    held.1 += -rho + d * c.v.z;
                    held.2 += d * c.v.y;
                }
                _ => moving.push(k),
            }
        }
        Self {
            plans,
            offset,
            travel: b.travel_m(),
            j0: b.core_inertia_kgm2
                + b.legs as f64 * b.leg_inertia_kgm2
                + b.core_mass_kg * rho * rho,
            consts,
            moving,
            held,
            setup,
        }
    }

    /// The setup.
    pub fn setup(&self) -> &LegPhaseTwoSetup {
        &self.setup
    }

    /// Local times in (0, [`MAX_DURATION_S`]) where a leg's quintic starts or ends (the
    /// right-hand side is not smooth there), ascending.
    pub fn breakpoints(&self) -> Vec<f64> {
        let t0 = self.setup.t_start_s;
        let mut out: Vec<f64> = self
            .plans
            .iter()
            .flat_map(|p| match *p {
                Plan::Move { t0: a, dt, .. } => [a - t0, a + dt - t0],
                _ => [f64::NAN; 2],
            })
            .filter(|&t| t > 0.0 && t < MAX_DURATION_S)
            .collect();
        out.sort_by(f64::total_cmp);
        out.dedup();
        out
    }

    /// Planned motion of leg `k`'s reference end at local time `tau`.
    pub fn leg_motion(&self, k: usize, tau: f64) -> LegMotion {
        self.plans[k].at(self.setup.t_start_s + tau, self.travel)
    }

    /// The polynomials of the equation of motion and the power about local time `tau`, in
    /// sigma = t - tau, on the piece between two breakpoints that holds local time `mid`
    /// (which decides whether a move is on its quintic or held at an end: no step crosses a
    /// breakpoint).
    pub fn polys(&self, tau: f64, mid: f64) -> MotionPolys {
        let b = &self.setup.body;
        let rho = self.setup.pivot_radius_m;
        let (mr, g) = (b.leg_mass_kg, b.gravity_mps2);
        let t = self.setup.t_start_s + tau;
        let t_mid = self.setup.t_start_s + mid;
        let mut m = MotionPolys::constant(
            self.j0 + mr * self.held.0,
            g * (-b.core_mass_kg * rho + mr * self.held.1),
            g * mr * self.held.2,
        );
        if mr == 0.0 {
            return m;
        }
        for &k in &self.moving {
            let c = &self.consts[k];
            let mut d = [0.0; 6];
            match self.plans[k] {
                Plan::Move { t0, dt, p0, p1 } if t_mid > t0 && t_mid < t0 + dt => {
                    let bs = quintic_blend_series((t - t0) / dt);
                    let mut scale = p1 - p0;
                    for (di, bi) in d.iter_mut().zip(bs) {
                        *di = scale * bi;
                        scale /= dt;
                    }
                    d[0] += p0;
                }
                Plan::Move { t0, p0, p1, .. } => d[0] = if t_mid <= t0 { p0 } else { p1 },
                Plan::Hold(p) => d[0] = p,
                Plan::Other(_) => {
                    // A segment the schedule does not give a free leg in Phase II: its
                    // point-wise motion to second order.
                    let lm = self.plans[k].at(t, self.travel);
                    d[0] = lm.protrusion_m;
                    d[1] = lm.rate_mps;
                    d[2] = 0.5 * lm.accel_mps2;
                }
            }
            d[0] += self.offset;
            let leg = LegPoly {
                d,
                v: c.v,
                a_dot_v: c.a_dot_v,
                a_cross_v: c.a_cross_v,
            };
            m.add_leg(&leg, mr, rho, g);
        }
        m
    }

    /// beta-ddot and the actuator power at local time `tau` and state (beta, beta-dot).
    pub fn accel_power(&self, tau: f64, beta: f64, rate: f64) -> (f64, f64) {
        let b = &self.setup.body;
        let rho = self.setup.pivot_radius_m;
        let mr = b.leg_mass_kg;
        let g = b.gravity_mps2;
        let (sb, cb) = beta.sin_cos();
        if mr == 0.0 {
            // Eq. (19) exactly.
            let j = self.j0;
            return (-g * b.core_mass_kg * rho * cb / j, 0.0);
        }
        // One pass over the legs: the sums of J, J-dot, h-dot and S, and the actuator power
        // P = sum M_r (x_k-ddot - g) . u_k d_k-dot, which is affine in beta-ddot:
        // x_k-ddot . u_k = C-ddot . u_k + d_k-ddot - d_k beta-dot^2 with
        // C-ddot = rho beta-ddot (sin, cos)(beta) + rho beta-dot^2 (cos, -sin)(beta), so
        // P = beta-ddot P1 + P0 (P1, P0 summed here with the rest).
        // The held legs' terms are constant (summed once); the moving legs' here.
        let (mut jl, mut sz, mut sy) = self.held;
        let (mut jdot, mut hdot) = (0.0, 0.0);
        let (mut p1, mut p0) = (0.0, 0.0);
        let ca = Vec2::new(sb, cb) * rho;
        let cb2 = Vec2::new(cb, -sb) * (rho * rate * rate);
        let t = self.setup.t_start_s + tau;
        for &k in &self.moving {
            let c = &self.consts[k];
            let lm = self.plans[k].at(t, self.travel);
            let d = lm.protrusion_m + self.offset;
            jl += rho * rho + 2.0 * d * c.a_dot_v + d * d;
            jdot += lm.rate_mps * (c.a_dot_v + d);
            hdot += lm.accel_mps2 * c.a_cross_v;
            sz += -rho + d * c.v.z;
            sy += d * c.v.y;
            if lm.rate_mps != 0.0 {
                // u_k = Rot(-beta) v_k.
                let u = Vec2::new(c.v.z * cb + c.v.y * sb, c.v.y * cb - c.v.z * sb);
                p1 += lm.rate_mps * ca.dot(u);
                p0 += lm.rate_mps * (cb2.dot(u) + lm.accel_mps2 - d * rate * rate + g * u.y);
            }
        }
        let j = self.j0 + mr * jl;
        let sz = -b.core_mass_kg * rho + mr * sz;
        let sy = mr * sy;
        let acc = (mr * hdot - 2.0 * mr * jdot * rate + g * (cb * sz + sb * sy)) / j;
        let p = mr * (acc * p1 + p0);
        (acc, p)
    }

    /// Mechanical energy (kinetic, potential) at local time `tau` and state (beta, beta-dot),
    /// potential zero at ground level [J].
    pub fn energy(&self, tau: f64, beta: f64, rate: f64) -> (f64, f64) {
        let b = &self.setup.body;
        let rho = self.setup.pivot_radius_m;
        let mr = b.leg_mass_kg;
        let (sb, cb) = beta.sin_cos();
        let (mut jl, mut h, mut slide, mut sz, mut sy) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for (k, c) in self.consts.iter().enumerate() {
            let lm = self.leg_motion(k, tau);
            let d = lm.protrusion_m + self.offset;
            jl += rho * rho + 2.0 * d * c.a_dot_v + d * d;
            h += lm.rate_mps * c.a_cross_v;
            slide += lm.rate_mps * lm.rate_mps;
            sz += -rho + d * c.v.z;
            sy += d * c.v.y;
        }
        let j = self.j0 + mr * jl;
        let kinetic = 0.5 * j * rate * rate - mr * h * rate + 0.5 * mr * slide;
        let sz = -b.core_mass_kg * rho + mr * sz;
        let potential = b.gravity_mps2 * (-sb * sz + cb * mr * sy);
        (kinetic, potential)
    }

    /// Lowest height over the core's bottom and every non-pivot leg end, and which it is
    /// (`None`: the core) [m].
    pub fn lowest_point(&self, tau: f64, beta: f64) -> (f64, Option<u32>) {
        let b = &self.setup.body;
        let rho = self.setup.pivot_radius_m;
        let n = b.legs;
        let (sb, cb) = beta.sin_cos();
        let yc = rho * sb;
        let mut best = (yc - b.core_radius_m, None);
        for (k, c) in self.consts.iter().enumerate() {
            let p = self.leg_motion(k, tau).protrusion_m;
            // u_k . y = sin(alpha_k - beta).
            let uy = c.v.y * cb - c.v.z * sb;
            for (end, prot, sy) in [(k, p, uy), (k + n, self.travel - p, -uy)] {
                if end == self.setup.pivot_end {
                    continue;
                }
                let y = yc + (b.core_radius_m + prot) * sy;
                if y < best.0 {
                    best = (y, Some(end as u32));
                }
            }
        }
        best
    }

    /// Fills `out` with the full kinematic state at local time `tau` for the pendulum state
    /// `st` (positions in the run's frame: Q at z = (cycle + 1) a).
    pub fn fill_kinematics(&self, tau: f64, st: &PhaseTwoState, out: &mut Kinematics) {
        let s = &self.setup;
        let n = s.body.legs;
        let rho = s.pivot_radius_m;
        let (sb, cb) = st.beta.sin_cos();
        let q = Vec2::new((f64::from(s.cycle) + 1.0) * s.step_length_m, 0.0);
        out.t_s = s.t_start_s + tau;
        out.mode = Mode::PhaseTwo;
        out.cycle = s.cycle;
        out.center = q + Vec2::new(-cb, sb) * rho;
        out.velocity = Vec2::new(sb, cb) * (rho * st.beta_rate);
        out.acceleration = Vec2::new(sb, cb) * (rho * st.beta_accel)
            + Vec2::new(cb, -sb) * (rho * st.beta_rate * st.beta_rate);
        out.angle_rad = 2.0 * std::f64::consts::PI - st.beta - s.pivot_end as f64 * s.body.phi_rad;
        out.spin = -st.beta_rate;
        out.spin_accel = -st.beta_accel;
        out.contacts = [
            None,
            Some(ContactPoint {
                end: s.pivot_end,
                leg: s.pivot_end % n,
                reference_end: s.pivot_end < n,
                lever: Vec2::new(cb, -sb) * rho,
            }),
        ];
        out.legs.resize(n, LegMotion::default());
        for (k, lm) in out.legs.iter_mut().enumerate() {
            *lm = self.leg_motion(k, tau);
        }
    }
}

/// Sub-intervals of a step on which the events are sought (the step's series is evaluated
/// at their ends; a sign change of beta - target or beta-dot between two of them is located
/// on the series).
const EVENT_SAMPLES: usize = 4;
/// Uniform sub-intervals of a step on which beta-dot is sampled for its least value.
const RATE_SAMPLES: usize = 16;
/// Uniform sub-intervals of a step on which the lowest height is sampled for the first
/// ground contact.
pub const GROUND_SAMPLES: usize = 16;
/// Most steps of one integration.
const MAX_STEPS: usize = 1_000_000;

/// One accepted step: the Taylor series of beta and W about its start, in s = (t - t0)/h
/// (coefficient i times h^i, so that s runs over [0, 1]); it is the step's exact dense
/// output.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Step {
    t0: f64,
    h: f64,
    beta: [f64; NT],
    work: [f64; NT],
}

impl Step {
    fn new(t0: f64, h: f64, sr: &Series) -> Self {
        let (mut beta, mut work) = (sr.beta, sr.work);
        let mut hp = 1.0;
        for (b, w) in beta.iter_mut().zip(work.iter_mut()) {
            *b *= hp;
            *w *= hp;
            hp *= h;
        }
        Self { t0, h, beta, work }
    }

    /// (beta, beta-dot, W) at local time `t` (Horner, with the derivative).
    fn at(&self, t: f64) -> [f64; 3] {
        let s = (t - self.t0) / self.h;
        let (mut b, mut db, mut w) = (self.beta[ORDER], 0.0, self.work[ORDER]);
        for i in (0..ORDER).rev() {
            db = db * s + b;
            b = b * s + self.beta[i];
            w = w * s + self.work[i];
        }
        [b, db / self.h, w]
    }

    /// (beta, beta-dot) at local time `t`, without W.
    fn motion(&self, t: f64) -> (f64, f64) {
        let s = (t - self.t0) / self.h;
        let (mut b, mut db) = (self.beta[ORDER], 0.0);
        for i in (0..ORDER).rev() {
            db = db * s + b;
            b = b * s + self.beta[i];
        }
        (b, db / self.h)
    }

    /// beta at local time `t`.
    fn beta(&self, t: f64) -> f64 {
        let s = (t - self.t0) / self.h;
        self.beta.iter().rev().fold(0.0, |b, &c| b * s + c)
    }

    fn eval(&self, t: f64, c: usize) -> f64 {
        match c {
            0 => self.beta(t),
            1 => self.motion(t).1,
            _ => self.at(t)[c],
        }
    }
}

/// The solved Phase II with leg mass.
#[derive(Debug, Clone)]
pub struct LegPhaseTwo {
    system: LegSystem,
    steps: Vec<Step>,
    /// How the phase ends (touchdown, or the apex of a stall).
    pub end: PhaseTwoEnd,
    /// Duration until the mode ends [s]: touchdown, or the fall back to beta = theta0
    /// after a stall (or [`MAX_DURATION_S`] if neither happens).
    pub duration_s: f64,
    /// State at the end of the mode.
    pub end_state: PhaseTwoState,
    /// Actuator work over the mode [J].
    pub work_j: f64,
    /// Accepted integration steps.
    pub accepted_steps: usize,
    stored: bool,
    tolerance: f64,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Found {
    Touchdown,
    FallBack,
}

/// The event search over the steps, sub-interval by sub-interval, in time order.
struct Events {
    beta_end: f64,
    beta_start: f64,
    apex: Option<(f64, [f64; 3])>,
    done: Option<(Found, f64, [f64; 3])>,
}

/// Root of g on [a, b] with g(a) and g(b) of opposite signs (or g(b) = 0), where `g`
/// returns g and an estimate of its slope: safeguarded Newton from the secant point, the
/// bracket kept, a bisection wherever a Newton point would leave it or not halve it; done
/// when a Newton step is below [`EVENT_TOL_S`] (the slope is the series' beta-dot, the
/// derivative of its beta) or the bracket is narrower than that. Three or four evaluations
/// where [`locate`] takes about nine.
fn locate_newton(
    mut a: f64,
    mut b: f64,
    mut fa: f64,
    fb: f64,
    g: &mut impl FnMut(f64) -> (f64, f64),
) -> f64 {
    if fb == 0.0 {
        return b;
    }
    let mut t = (a * fb - b * fa) / (fb - fa);
    if !(t > a.min(b) && t < a.max(b)) {
        t = 0.5 * (a + b);
    }
    for _ in 0..200 {
        let (f, slope) = g(t);
        if f == 0.0 {
            return t;
        }
        if (f > 0.0) == (fa > 0.0) {
            a = t;
            fa = f;
        } else {
            b = t;
        }
        if (b - a).abs() <= EVENT_TOL_S {
            return b;
        }
        let step = -f / slope;
        let next = t + step;
        if next > a.min(b) && next < a.max(b) && step.abs() <= 0.5 * (b - a).abs() {
            if step.abs() <= EVENT_TOL_S {
                return next;
            }
            t = next;
        } else {
            t = 0.5 * (a + b);
        }
    }
    b
}

/// The first instant at which `g` is at or below zero, from its values at `times`
/// (increasing): the first time if `g` starts there; else the first sample at or below
/// zero, or the first local minimum of the samples whose true minimum (Brent's method
/// between its neighbouring samples) is, brackets the crossing, located by Illinois false
/// position from the nearer sample before it. A dip between two samples that reaches zero
/// is found; one that no local minimum of the samples brackets is not (as in the clearance
/// check).
fn first_crossing(times: &[f64], g: impl Fn(f64) -> f64) -> Option<f64> {
    let samples: Vec<(f64, f64)> = times.iter().map(|&t| (t, g(t))).collect();
    let &(t0, g0) = samples.first()?;
    if g0 <= 0.0 {
        return Some(t0);
    }
    let tol = crate::math::minimize::Tolerance {
        rel: 0.0,
        abs: 1e-12,
    };
    for i in 1..samples.len() {
        let (tp, gp) = samples[i - 1];
        let (tc, gc) = samples[i];
        if gc <= 0.0 {
            return Some(locate(tp, tc, gp, gc, &mut |t| g(t)));
        }
        if let Some(&(tn, gn)) = samples.get(i + 1)
            && gc < gp
            && gc <= gn
        {
            let m = crate::math::minimize::brent_min(&g, tp, tn, Some((tc, gc)), tol);
            if m.f <= 0.0 {
                let (ta, ga) = if m.x > tc { (tc, gc) } else { (tp, gp) };
                return Some(locate(ta, m.x, ga, m.f, &mut |t| g(t)));
            }
        }
    }
    None
}

/// Root of g on [a, b] with g(a) > 0 >= g(b) (or the reverse), by Illinois false position.
fn locate(mut a: f64, mut b: f64, mut fa: f64, mut fb: f64, g: &mut impl FnMut(f64) -> f64) -> f64 {
    if fb == 0.0 {
        return b;
    }
    let mut side = 0i8;
    for _ in 0..200 {
        if (b - a).abs() <= EVENT_TOL_S {
            break;
        }
        let mut c = (a * fb - b * fa) / (fb - fa);
        if !(c > a.min(b) && c < a.max(b)) {
            c = 0.5 * (a + b);
        }
        let fc = g(c);
        if fc == 0.0 {
            return c;
        }
        if (fc > 0.0) == (fa > 0.0) {
            a = c;
            fa = fc;
            if side == -1 {
                fb *= 0.5;
            }
            side = -1;
        } else {
            b = c;
            fb = fc;
            if side == 1 {
                fa *= 0.5;
            }
            side = 1;
        }
    }
    b
}

impl Events {
    /// The events on [t_prev, t_curr] within `step` (states `y_prev`, `y_curr` there):
    /// the stall apex (recorded), then touchdown or the fall back after the apex; true when
    /// the phase ends.
    fn scan(
        &mut self,
        step: &Step,
        t_prev: f64,
        t_curr: f64,
        y_prev: &[f64; 3],
        y_curr: &[f64; 3],
    ) -> bool {
        let at = |t: f64| step.at(t);
        // Stall apex: beta-dot falls through zero before touchdown.
        let mut from = (t_prev, *y_prev);
        if self.apex.is_none() && y_prev[1] > 0.0 && y_curr[1] <= 0.0 {
            let mut g = |t: f64| step.motion(t).1;
            let ta = locate(t_prev, t_curr, y_prev[1], y_curr[1], &mut g);
            let ya = at(ta);
            // Unless touchdown comes first in this interval.
            if ya[0] < self.beta_end {
                self.apex = Some((ta, ya));
                from = (ta, ya);
            }
        }
        // Touchdown: beta rises through 180 - theta0; the fall back after a stall: beta
        // returns to theta0.
        let (t_a, y_a) = from;
        let crossing = if y_a[0] < self.beta_end && y_curr[0] >= self.beta_end {
            Some((Found::Touchdown, self.beta_end))
        } else if self.apex.is_some() && y_a[0] > self.beta_start && y_curr[0] <= self.beta_start {
            Some((Found::FallBack, self.beta_start))
        } else {
            None
        };
        let Some((found, target)) = crossing else {
            return false;
        };
        let mut g = |t: f64| {
            let (b, rate) = step.motion(t);
            (b - target, rate)
        };
        let te = locate_newton(t_a, t_curr, y_a[0] - target, y_curr[0] - target, &mut g);
        let mut y = at(te);
        y[0] = target;
        self.done = Some((found, te, y));
        true
    }
}

impl LegPhaseTwo {
    /// Integrates Phase II of `setup` to its touchdown, or through its stall apex to the fall
    /// back.
    pub fn solve(setup: LegPhaseTwoSetup) -> Self {
        Self::solve_with_tolerance(setup, TOL)
    }

    /// [`LegPhaseTwo::solve`] at local tolerance `tol` (relative to max(1, |value|) of
    /// beta, beta-dot and W).
    pub fn solve_with_tolerance(setup: LegPhaseTwoSetup, tol: f64) -> Self {
        Self::solve_inner(setup, tol, (true, true))
    }

    /// [`LegPhaseTwo::solve`] at the coarse tolerance [`COARSE_TOL`] and without the
    /// actuator work (`work_j` is 0): the fixed point's trials far from it. Not for
    /// [`LegPhaseTwo::with_steps`], which would keep that tolerance.
    pub fn solve_coarse(setup: LegPhaseTwoSetup) -> Self {
        Self::solve_inner(setup, COARSE_TOL, (false, false))
    }

    /// Whether the steps were kept (always, except after [`LegPhaseTwo::solve_coarse`]).
    pub fn has_steps(&self) -> bool {
        self.stored
    }

    /// This phase with its steps (integrated again if they were not kept).
    pub fn with_steps(self) -> Self {
        if self.stored {
            self
        } else {
            Self::solve_inner(self.system.setup, self.tolerance, (true, true))
        }
    }

    fn solve_inner(setup: LegPhaseTwoSetup, tol: f64, (store, work): (bool, bool)) -> Self {
        let system = LegSystem::new(setup);
        let s = system.setup();
        let beta_start = s.theta0_rad;
        let beta_end = std::f64::consts::PI - s.theta0_rad;
        let w0 = s.beta_rate_start;
        let y0 = [beta_start, w0, 0.0];
        let mut ev = Events {
            beta_end,
            beta_start,
            apex: None,
            done: None,
        };
        let mut steps = Vec::new();
        let mut accepted = 0;
        let mut last = (0.0, y0);
        if beta_end > beta_start {
            let (acc0, _) = system.accel_power(0.0, beta_start, w0);
            if w0 < 0.0 || (w0 == 0.0 && acc0 <= 0.0) {
                // At rest and pulled back (or already falling): the start is the apex and
                // the robot falls back at once.
                ev.apex = Some((0.0, y0));
                ev.done = Some((Found::FallBack, 0.0, y0));
            } else {
                // Piecewise between the plans' breakpoints, where every protrusion is one
                // polynomial (a quintic starts or ends at a breakpoint, and its third
                // derivative jumps there): no step crosses one.
                let (mut t0, mut y) = (0.0f64, y0);
                let ends = system.breakpoints();
                'pieces: for &te in ends.iter().chain(std::iter::once(&MAX_DURATION_S)) {
                    if te <= t0 + BREAK_MIN_S {
                        continue;
                    }
                    let mid = 0.5 * (t0 + te);
                    while t0 < te {
                        let polys = system.polys(t0, mid);
                        let sr = expand(&polys, (y[0], y[1], y[2]), work, tol, te - t0);
                        let mut h = sr.step_s;
                        if h.is_nan() || h <= 0.0 || accepted >= MAX_STEPS {
                            break 'pieces;
                        }
                        if t0 + h >= te - BREAK_MIN_S {
                            h = te - t0;
                        }
                        let t1 = if h == te - t0 { te } else { t0 + h };
                        let step = Step::new(t0, h, &sr);
                        accepted += 1;
                        let (mut tp, mut yp) = (t0, y);
                        let mut ended = false;
                        for i in 1..=EVENT_SAMPLES {
                            let tc = if i == EVENT_SAMPLES {
                                t1
                            } else {
                                t0 + h * (i as f64 / EVENT_SAMPLES as f64)
                            };
                            let yc = step.at(tc);
                            if !yc.iter().all(|v| v.is_finite()) {
                                break 'pieces;
                            }
                            if ev.scan(&step, tp, tc, &yp, &yc) {
                                ended = true;
                                break;
                            }
                            (tp, yp) = (tc, yc);
                        }
                        if store {
                            steps.push(step);
                        }
                        if ended {
                            break 'pieces;
                        }
                        last = (t1, yp);
                        (t0, y) = (t1, yp);
                    }
                }
            }
        } else {
            ev.done = Some((Found::Touchdown, 0.0, y0));
        }
        let (found, t_end, y_end) = ev.done.unwrap_or((Found::FallBack, last.0, last.1));
        let (acc_end, _) = system.accel_power(t_end, y_end[0], y_end[1]);
        let end = match (found, ev.apex) {
            (Found::Touchdown, _) => PhaseTwoEnd::Touchdown {
                duration_s: t_end,
                beta_rate: y_end[1],
            },
            (Found::FallBack, Some((ta, ya))) => PhaseTwoEnd::Stall {
                apex_beta: ya[0],
                apex_time_s: ta,
            },
            (Found::FallBack, None) => PhaseTwoEnd::Stall {
                apex_beta: y_end[0],
                apex_time_s: f64::INFINITY,
            },
        };
        Self {
            steps,
            end,
            duration_s: t_end,
            end_state: PhaseTwoState {
                beta: y_end[0],
                beta_rate: y_end[1],
                beta_accel: acc_end,
            },
            work_j: y_end[2],
            accepted_steps: accepted,
            system,
            stored: store,
            tolerance: tol,
        }
    }

    /// The first contact of the core or a non-pivot leg end with the ground before the end
    /// of the phase (a height below [`GROUND_TOL_M`]; at 0 when one is below the ground
    /// from the start), if any: the lowest height sampled at
    /// [`GROUND_SAMPLES`] uniform sub-intervals of every step up to the phase's end; a
    /// sample below the ground, or a local minimum of the samples whose true minimum
    /// (refined by Brent's method between its neighbouring samples, [`crate::math::minimize`])
    /// is, brackets the contact, located by Illinois false position on the series
    /// (`first_crossing`). So a touch-and-go between two samples is found, as the clearance
    /// check finds its minima.
    /// Computed on demand: the verdict is the clearance check's, over the whole motion.
    /// Needs the steps ([`LegPhaseTwo::has_steps`]); `None` without them.
    pub fn ground_contact(&self) -> Option<GroundContact> {
        let sys = &self.system;
        let end = self.duration_s;
        let low = |t: f64| sys.lowest_point(t, self.beta_at(t)).0 - GROUND_TOL_M;
        let contact = |t: f64| {
            (t < end).then(|| GroundContact {
                time_s: t,
                end: sys.lowest_point(t, self.beta_at(t)).1,
            })
        };
        let mut times = vec![0.0];
        let ds = 1.0 / GROUND_SAMPLES as f64;
        'steps: for st in &self.steps {
            for i in 1..=GROUND_SAMPLES {
                let t = st.t0 + (i as f64 * ds) * st.h;
                if t >= end {
                    break 'steps;
                }
                times.push(t);
            }
        }
        if !self.steps.is_empty() {
            times.push(end);
        }
        first_crossing(&times, low).and_then(contact)
    }

    /// The system (EOM, energy, leg plans).
    pub fn system(&self) -> &LegSystem {
        &self.system
    }

    /// Whether the phase reaches its touchdown.
    pub fn completes(&self) -> bool {
        matches!(self.end, PhaseTwoEnd::Touchdown { .. })
    }

    fn step_at(&self, tau: f64) -> Option<&Step> {
        if self.steps.is_empty() {
            return None;
        }
        let i = self.steps.partition_point(|s| s.t0 + s.h < tau);
        Some(&self.steps[i.min(self.steps.len() - 1)])
    }

    /// State at local time `tau` (clamped to [0, duration]).
    pub fn state(&self, tau: f64) -> PhaseTwoState {
        let s = self.system.setup();
        if tau >= self.duration_s {
            return self.end_state;
        }
        let tau = tau.max(0.0);
        let (beta, rate) = match self.step_at(tau) {
            Some(st) if tau > 0.0 => st.motion(tau),
            _ => (s.theta0_rad, s.beta_rate_start),
        };
        let (acc, _) = self.system.accel_power(tau, beta, rate);
        PhaseTwoState {
            beta,
            beta_rate: rate,
            beta_accel: acc,
        }
    }

    /// beta at local time `tau` (clamped to [0, duration]): [`LegPhaseTwo::state`]'s, bit
    /// for bit, without the acceleration.
    pub fn beta_at(&self, tau: f64) -> f64 {
        if tau >= self.duration_s {
            return self.end_state.beta;
        }
        match self.step_at(tau.max(0.0)) {
            Some(st) if tau > 0.0 => st.beta(tau),
            _ => self.system.setup().theta0_rad,
        }
    }

    /// beta-dot at local time `tau`: [`LegPhaseTwo::state`]'s, bit for bit, without the
    /// acceleration.
    fn rate_at(&self, tau: f64) -> f64 {
        if tau >= self.duration_s {
            return self.end_state.beta_rate;
        }
        match self.step_at(tau.max(0.0)) {
            Some(st) if tau > 0.0 => st.motion(tau).1,
            _ => self.system.setup().beta_rate_start,
        }
    }

    /// Actuator work from the start to local time `tau` [J].
    pub fn work_until(&self, tau: f64) -> f64 {
        if tau >= self.duration_s {
            return self.work_j;
        }
        match self.step_at(tau) {
            Some(st) if tau > 0.0 => st.eval(tau, 2),
            _ => 0.0,
        }
    }

    /// Mechanical energy (kinetic + potential) at local time `tau` [J].
    pub fn energy(&self, tau: f64) -> f64 {
        let st = self.state(tau);
        let (k, p) = self
            .system
            .energy(tau.clamp(0.0, self.duration_s), st.beta, st.beta_rate);
        k + p
    }

    /// The least beta-dot over the phase and its local time, (tau, beta-dot): each step's
    /// series sampled at 16 uniform sub-intervals up to the phase's end (a few
    /// milliseconds apart, where beta-dot varies on the pendulum's and the plans' time
    /// scales of tenths of a second), and the end state, then the least refined by Brent's
    /// method ([`crate::math::minimize`]) between its neighbouring samples (to ~1e-12 s of
    /// the series' minimum).
    pub fn least_rate(&self) -> (f64, f64) {
        let mut best = (0.0, self.system.setup().beta_rate_start);
        let mut at: Option<(f64, f64)> = None;
        let ds = 1.0 / RATE_SAMPLES as f64;
        let end = self.duration_s;
        // The last step runs past the event that ends the phase: its series beyond is not
        // this phase's motion (the end state is compared below).
        'steps: for st in &self.steps {
            for i in 1..=RATE_SAMPLES {
                let t = st.t0 + (i as f64 * ds) * st.h;
                if t >= end {
                    break 'steps;
                }
                let v = st.motion(t).1;
                if v < best.1 {
                    best = (t, v);
                    at = Some((t - ds * st.h, (t + ds * st.h).min(end)));
                }
            }
        }
        if self.end_state.beta_rate < best.1 {
            return (self.duration_s, self.end_state.beta_rate);
        }
        let Some((a, b)) = at else {
            return best;
        };
        let tol = crate::math::minimize::Tolerance {
            rel: 0.0,
            abs: 2.5e-13,
        };
        let m = crate::math::minimize::brent_min(|t| self.rate_at(t), a, b, None, tol);
        let x = (m.x, m.f);
        if x.1 < best.1 { x } else { best }
    }

    /// Apex time (the stall's) or, over the top, the time of beta = 90 deg [s].
    pub fn apex_time_s(&self) -> Option<f64> {
        match self.end {
            PhaseTwoEnd::Stall { apex_time_s, .. } => {
                apex_time_s.is_finite().then_some(apex_time_s)
            }
            PhaseTwoEnd::Touchdown { .. } => {
                let target = std::f64::consts::FRAC_PI_2;
                let s = self.system.setup();
                if s.theta0_rad >= target {
                    return Some(0.0);
                }
                let i = self
                    .steps
                    .partition_point(|st| st.eval(st.t0 + st.h, 0) < target);
                let st = self.steps.get(i)?;
                let mut g = |t: f64| st.eval(t, 0) - target;
                let (a, b) = (st.t0, st.t0 + st.h);
                Some(locate(a, b, g(a), g(b), &mut g))
            }
        }
    }
}

/// One cycle solved with leg mass: its braking, Phase II and touchdown.
#[derive(Debug, Clone)]
pub struct LegCycle {
    /// The braking impact.
    pub braking: crate::motion::impact_legs::LegImpact,
    /// Phase II.
    pub phase_two: LegPhaseTwo,
    /// The touchdown impact (`None` after a stall).
    pub touchdown: Option<crate::motion::impact_legs::LegImpact>,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Both locators against roots known in closed form (t = asin(v), rising and falling
    /// brackets), Newton with an exact, a slightly wrong (1e-10 relative, as the interpolated
    /// beta-dot) and a useless slope (the bisection fallback), counting evaluations.
    #[test]
    fn the_locators_find_known_roots_within_the_event_tolerance() {
        for &v in &[0.05, 0.3, 0.5, 0.77, 0.95] {
            let root = f64::asin(v);
            for &(a, b) in &[(0.0, 1.5), (1e-3, root + 1e-3), (root - 0.2, 1.4)] {
                let (fa, fb) = (a.sin() - v, b.sin() - v);
                let mut illinois = 0;
                let mut g = |t: f64| {
                    illinois += 1;
                    t.sin() - v
                };
                let t = locate(a, b, fa, fb, &mut g);
                assert!((t - root).abs() <= EVENT_TOL_S, "Illinois {t} vs {root}");
                for (slope_error, most) in [(0.0, 8), (1e-10, 8), (f64::NAN, 200)] {
                    let mut calls = 0;
                    let mut g = |t: f64| {
                        calls += 1;
                        (t.sin() - v, t.cos() * (1.0 + slope_error))
                    };
                    let t = locate_newton(a, b, fa, fb, &mut g);
                    assert!((t - root).abs() <= EVENT_TOL_S, "Newton {t} vs {root}");
                    assert!(calls <= most, "{calls} evaluations");
                    // With a usable slope, no more evaluations than false position takes.
                    assert!(
                        slope_error.is_nan() || calls <= illinois,
                        "{calls} evaluations, Illinois {illinois}"
                    );
                    // Falling: the same root of the negated function.
                    let mut h = |t: f64| (v - t.sin(), -t.cos() * (1.0 + slope_error));
                    let t = locate_newton(a, b, -fa, -fb, &mut h);
                    assert!((t - root).abs() <= EVENT_TOL_S, "falling {t} vs {root}");
                }
            }
        }
    }

    /// `first_crossing` on functions with known crossings: a plain fall through zero, a
    /// narrow dip between two samples that reaches below zero (a touch-and-go: no sample is
    /// below), a dip that stays above, a start below, and a shallow dip before a deep one.
    #[test]
    fn the_first_crossing_finds_dips_between_samples() {
        let times: Vec<f64> = (0..=16).map(|i| i as f64 / 16.0).collect();
        // g(t) = 0.3 - t: the root at 0.3.
        let t = first_crossing(&times, |t| 0.3 - t).unwrap();
        assert!((t - 0.3).abs() < 1e-12, "{t}");
        // A parabolic dip of half-width 0.01 centred between samples 4 and 5, reaching
        // -0.05: g = 0.1 - 0.15 (1 - ((t - c) / w)^2) inside, 0.1 outside; its first root at
        // c - w sqrt(1/3).
        let (c, w) = (0.281, 0.01);
        let dip = |depth: f64, c: f64| {
            move |t: f64| {
                let u = (t - c) / w;
                0.1 - (0.1 + depth) * (1.0 - u * u).max(0.0) + 1e-3 * (t - c).abs()
            }
        };
        assert!(
            times.iter().all(|&t| dip(0.05, c)(t) > 0.0),
            "no sample below"
        );
        let t = first_crossing(&times, dip(0.05, c)).expect("the dip is found");
        let root = c - w * (0.05f64 / 0.15).sqrt();
        assert!((t - root).abs() < 1e-4, "{t} vs about {root}");
        assert!(dip(0.05, c)(t).abs() < 1e-9, "on the ground at {t}");
        // Not reaching zero (lowest 0.1 - 0.1 - ... > 0 with depth -0.02): nothing.
        assert_eq!(first_crossing(&times, dip(-0.02, c)), None);
        // Below from the start.
        assert_eq!(first_crossing(&times, |t| t - 0.5), Some(0.0));
        // A shallow dip at 0.281 (not reaching) and a deep one at 0.657: the deep one's.
        let two = |t: f64| dip(-0.02, 0.281)(t).min(dip(0.05, 0.657)(t));
        let t = first_crossing(&times, two).expect("the second dip");
        assert!(t > 0.6 && t < 0.657 && two(t).abs() < 1e-9, "{t}");
    }
}
