//! Braking and touchdown with leg mass: perfectly plastic impacts of the whole system (core
//! and every leg), in the kinetic-energy metric of the full mass matrix.
//!
//! A velocity state of the robot at one configuration is the set of body velocities: the
//! core (v_C, psi-dot) and every leg (its centre's velocity, spin psi-dot). The kinetic
//! energy is the quadratic form <v, v>_M / 2 with
//!
//! <a, b>_M = M_d v_C^a . v_C^b + (I_c + N J_r) psi-dot^a psi-dot^b + M_r sum_k x_k-dot^a . x_k-dot^b.
//!
//! After the impact the robot is in the new mode with one free coordinate s and every leg
//! that is not a contact leg locked to its planned rate at that instant (the actuators hold
//! the plan): v+ = s-dot J + b, with J the new mode's motion per unit s-dot (contact legs
//! sliding as the mode's geometry requires, planned legs still) and b the planned legs'
//! sliding alone. The constraint impulses (ground, bearings, actuators) do no work on J, so
//!
//! s-dot+ = <J, v- - b>_M / <J, J>_M.
//!
//! * Braking (Phase I to II): J is the rotation about Q with every leg locked (beta-dot = 1,
//!   psi-dot = -1); the rear leg's free motion starts at rest and the pivot leg is locked, so
//!   b holds only the other free legs' planned rates. Because J is a rigid rotation about Q,
//!   <J, v>_M is the angular momentum about Q: the rule conserves it (the only external
//!   impulse acts at Q; the actuator impulses are internal).
//! * Touchdown (Phase II to I): J is the two-contact Phase I motion at theta = theta0
//!   (theta-dot = 1, the rear and front contact legs sliding by dr1/dtheta, dr2/dtheta); the
//!   landing leg's move ends at rest, b holds the other free legs' planned rates.
//!
//! With M_r = 0 these are [`crate::transition`]'s `rigid_body` impacts. The `paper` model
//! keeps Eq. (4) for the core (the centre's speed times cos(theta0 + phi - 90)) and neglects
//! the legs in the impact: their momentum is not part of the rule, so the losses it reports
//! (the drop of the full kinetic energy across it) are not those of a plastic impact of the
//! real robot, and can even be negative.

use serde::{Deserialize, Serialize};

use crate::math::vec2::Vec2;
use crate::model::Model;
use crate::model::impact::ImpactModel;
use crate::motion::body::{Kinematics, Mode, leg_centres};

/// One impact of the robot with leg mass.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LegImpact {
    /// Rate of the new mode's coordinate just after (beta-dot for braking, theta-dot for
    /// touchdown) [rad/s].
    pub rate_after: f64,
    /// Speed of C just before [m/s].
    pub speed_before_mps: f64,
    /// Speed of C just after [m/s].
    pub speed_after_mps: f64,
    /// Kinetic energy of core and legs just before [J].
    pub kinetic_before_j: f64,
    /// Kinetic energy of core and legs just after [J].
    pub kinetic_after_j: f64,
}

impl LegImpact {
    /// Kinetic energy lost in the impact [J].
    pub fn loss_j(&self) -> f64 {
        self.kinetic_before_j - self.kinetic_after_j
    }
}

/// <a, b>_M of two velocity states at the same configuration (core and legs).
pub fn kinetic_inner(model: &Model, a: &Kinematics, b: &Kinematics) -> f64 {
    let robot = &model.robot;
    let n = robot.legs as f64;
    let mr = robot.leg_mass_kg;
    let jr = mr * robot.leg_length_m * robot.leg_length_m / 12.0;
    let mut s = model.mass.mass_kg * a.velocity.dot(b.velocity)
        + (model.mass.inertia_kgm2 + n * jr) * a.spin * b.spin;
    if mr > 0.0 {
        for ((_, va), (_, vb)) in leg_centres(model, a).zip(leg_centres(model, b)) {
            s += mr * va.dot(vb);
        }
    }
    s
}

/// v+ = s-dot `unit` + `drift`: the velocity state after an impact with rate `rate`.
pub fn combine(unit: &Kinematics, drift: &Kinematics, rate: f64, out: &mut Kinematics) {
    out.clone_from(unit);
    out.velocity = unit.velocity * rate + drift.velocity;
    out.spin = unit.spin * rate + drift.spin;
    for ((o, u), d) in out.legs.iter_mut().zip(&unit.legs).zip(&drift.legs) {
        o.rate_mps = u.rate_mps * rate + d.rate_mps;
    }
}

/// The plastic impact: s-dot+ = (<J, v->_M - <J, b>_M) / <J, J>_M (or `rate_after` as a
/// rule gives it) and the kinetic energies before and after. The inner products of
/// [`kinetic_inner`], term by term in its order (so bit for bit its values), with each
/// leg's axis computed once for all of them (the states share one configuration).
fn impact(
    model: &Model,
    before: &Kinematics,
    unit: &Kinematics,
    drift: &Kinematics,
    rate_after: Option<f64>,
) -> LegImpact {
    let robot = &model.robot;
    let n = robot.legs as f64;
    let mr = robot.leg_mass_kg;
    let jr = mr * robot.leg_length_m * robot.leg_length_m / 12.0;
    let (md, spin_inertia) = (model.mass.mass_kg, model.mass.inertia_kgm2 + n * jr);
    let core = |a: &Kinematics, b: &Kinematics| {
        md * a.velocity.dot(b.velocity) + spin_inertia * a.spin * b.spin
    };
    let off = robot.core_radius_m - 0.5 * robot.leg_length_m;
    let phi = model.geometry.phi_rad;
    // Leg k's centre velocity in state `a`: C-dot + p-dot u + d psi-dot perp(u)
    // (`leg_centres`).
    let centre = |a: &Kinematics, u: Vec2, d: f64, k: usize| {
        a.velocity + u * a.legs[k].rate_mps + u.perp() * (d * a.spin)
    };
    let axis = |k: usize| {
        (
            Vec2::polar(before.angle_rad + k as f64 * phi),
            before.legs[k].protrusion_m + off,
        )
    };
    let rate = rate_after.unwrap_or_else(|| {
        let (mut jv, mut jb, mut jj) = (core(unit, before), core(unit, drift), core(unit, unit));
        if mr > 0.0 {
            for k in 0..before.legs.len() {
                let (u, d) = axis(k);
                let vj = centre(unit, u, d, k);
                jv += mr * vj.dot(centre(before, u, d, k));
                jb += mr * vj.dot(centre(drift, u, d, k));
                jj += mr * vj.dot(vj);
            }
        }
        (jv - jb) / jj
    });
    let mut after = before.clone();
    combine(unit, drift, rate, &mut after);
    let (mut kb, mut ka) = (core(before, before), core(&after, &after));
    if mr > 0.0 {
        for k in 0..before.legs.len() {
            let (u, d) = axis(k);
            let (vb, va) = (centre(before, u, d, k), centre(&after, u, d, k));
            kb += mr * vb.dot(vb);
            ka += mr * va.dot(va);
        }
    }
    LegImpact {
        rate_after: rate,
        speed_before_mps: before.velocity.norm(),
        speed_after_mps: after.velocity.norm(),
        kinetic_before_j: 0.5 * kb,
        kinetic_after_j: 0.5 * ka,
    }
}

/// The contact legs' indices (rear, front) of a two-contact state.
fn contact_legs(kin: &Kinematics) -> [Option<usize>; 2] {
    [
        kin.contacts[0].map(|c| c.leg),
        kin.contacts[1].map(|c| c.leg),
    ]
}

/// The allowed motion of Phase II at the configuration of `before` (per unit beta-dot) and
/// the planned legs' part, given that the legs in `locked` start at rest.
pub fn phase_two_basis(before: &Kinematics, locked: &[usize]) -> (Kinematics, Kinematics) {
    let q = before.contacts[1].map_or(before.center, |c| before.center + c.lever);
    let mut unit = before.clone();
    // beta-dot = 1: psi-dot = -1 and C turns about Q.
    unit.spin = -1.0;
    unit.velocity = -(before.center - q).perp();
    let mut drift = before.clone();
    drift.velocity = Vec2::default();
    drift.spin = 0.0;
    for (k, (u, d)) in unit.legs.iter_mut().zip(drift.legs.iter_mut()).enumerate() {
        u.rate_mps = 0.0;
        if locked.contains(&k) {
            d.rate_mps = 0.0;
        }
    }
    (unit, drift)
}

/// Braking with leg mass: `before` is the Phase I state at its end (both contacts, every
/// leg at its planned rate). The contact legs lock (the rear leg starts its free move at
/// rest) and the robot turns about the front contact.
pub fn braking_with_legs(
    model: &Model,
    impact_model: ImpactModel,
    before: &Kinematics,
) -> LegImpact {
    let locked: Vec<usize> = contact_legs(before).into_iter().flatten().collect();
    let (unit, drift) = phase_two_basis(before, &locked);
    let rate = match impact_model {
        // Eq. (4) for the core: |v_C+| = cos(theta0 + phi - 90) |v_C-|, rho beta-dot+ = |v_C+|.
        ImpactModel::Paper => Some(
            model.geometry.velocity_factor * before.velocity.norm() / model.geometry.pivot_radius_m,
        ),
        ImpactModel::RigidBody => None,
    };
    impact(model, before, &unit, &drift, rate)
}

/// Touchdown with leg mass: `before` is the Phase II state at beta = 180 - theta0 and
/// `next_unit` the next Phase I's state at theta = theta0 with theta-dot = 1 (its contact
/// legs sliding by their geometric rates, every other leg's rate zero, same configuration).
/// Returns the impact with theta-dot+ as `rate_after`.
pub fn touchdown_with_legs(
    model: &Model,
    impact_model: ImpactModel,
    before: &Kinematics,
    next_unit: &Kinematics,
) -> LegImpact {
    let contacts: Vec<usize> = contact_legs(next_unit).into_iter().flatten().collect();
    let mut drift = before.clone();
    drift.velocity = Vec2::default();
    drift.spin = 0.0;
    for (k, d) in drift.legs.iter_mut().enumerate() {
        if contacts.contains(&k) {
            d.rate_mps = 0.0;
        }
    }
    let rate = match impact_model {
        // Eq. (4) for the core: |v_C+| = cos(theta0 + phi - 90) |v_C-| along dC/dtheta
        // (theta decreases in Phase I).
        ImpactModel::Paper => Some(
            -model.geometry.velocity_factor * before.velocity.norm() / next_unit.velocity.norm(),
        ),
        ImpactModel::RigidBody => None,
    };
    impact(model, before, next_unit, &drift, rate)
}

/// The next Phase I's motion per unit theta-dot at the touchdown configuration of `before`
/// (the Phase II state of cycle `cycle` at beta = 180 - theta0): the old pivot becomes the
/// rear contact, the landing end the front contact, every other leg's rate zero.
pub fn phase_one_unit(model: &Model, before: &Kinematics, cycle: u32) -> Kinematics {
    let g = &model.geometry;
    let n = model.robot.legs as usize;
    let p1 = &model.phase_one;
    let theta0 = g.theta0_rad;
    let s = p1.state_from_extension(g.min_extension_m, p1.extension_per_theta(theta0), 0.0);
    let rear = (cycle as usize + 1) % (2 * n);
    let front = (cycle as usize + 2) % (2 * n);
    let p = before.contacts[1].map_or(before.center, |c| before.center + c.lever);
    let q = p + Vec2::new(g.step_length_m, 0.0);
    let mut unit = before.clone();
    unit.mode = Mode::PhaseOne;
    unit.cycle = cycle + 1;
    unit.velocity = s.velocity;
    unit.spin = s.theta_rate;
    let contact = |end: usize, x: Vec2| crate::motion::body::ContactPoint {
        end,
        leg: end % n,
        reference_end: end < n,
        lever: x - before.center,
    };
    unit.contacts = [Some(contact(rear, p)), Some(contact(front, q))];
    for lm in unit.legs.iter_mut() {
        lm.rate_mps = 0.0;
    }
    let sign = |end: usize| if end < n { 1.0 } else { -1.0 };
    unit.legs[rear % n].rate_mps = sign(rear) * s.r1_rate;
    unit.legs[front % n].rate_mps = sign(front) * s.r2_rate;
    unit
}
