//! Contact impulses at the two transitions: what the ground must deliver so that the robot
//! leaves braking and touchdown in the state the model says it does.
//!
//! The legs are massless (as in the paper's simulations), so an impulse at a leg end passes
//! through its leg to the core unchanged (in the massless leg the contact impulse, the
//! actuator impulse and the bearing impulse balance). The core's momentum balance over the
//! impulsive instant is then (gravity and the finite forces give no impulse):
//!
//! ```text
//! M_d (v+ - v-)      = sum_i J_i                          (linear)
//! I_c (omega+ - omega-) = sum_i (E_i - C) x J_i           (angular, about C)
//! ```
//!
//! with `J_i = (T_i, N_i)` the impulse of the ground on contact end `E_i` (T forward, N up)
//! and `(v, omega)` the centre's velocity and the core's spin just before (`-`) and just after
//! (`+`). Every contact end lies on the ground, `E_i - C = (dz_i, -h)` with h the centre's
//! height, so `(E_i - C) x J_i = dz_i N_i + h T_i`.
//!
//! * **Braking** (Phase I to II, the paper's Eq. 4 at C1): the state before is the end of
//!   Phase I, the state after the rigid rotation about the front contact Q with the
//!   post-braking beta-dot of [`crate::motion::transition::braking`]. Only Q stays on the ground; the
//!   rear end lifts off (its velocity after is `a beta-dot+` upward), so it takes no impulse.
//!   The linear balance gives `J_Q = M_d (v+ - v-)` outright; the angular balance is then the
//!   conservation of angular momentum about Q, which the braking map satisfies (its residual
//!   is reported and is zero to rounding for both impact models).
//! * **Touchdown** (Phase II to I, Eq. 4 at C2, and the speed jump to the next profile): the
//!   state before is the rotation about the old pivot (now the rear contact P), the state
//!   after is the next Phase I's prescribed start state (the profile's rate at theta0): the
//!   plastic impact and the actuators' jump to the profile happen at the same instant, so the
//!   ground delivers their sum (which does not depend on the impact model). Both ends stay on
//!   the ground: four unknowns, three equations. The one free combination is a pair of
//!   opposite impulses along PQ (horizontal: no net force, no moment), so the normal impulses
//!   are determined:
//!
//!   ```text
//!   N_P + N_Q = M_d dv_y
//!   dz_P N_P + dz_Q N_Q = I_c d omega - h M_d dv_z
//!   ```
//!
//!   (determinant dz_Q - dz_P = a, the step length), and only the sum of the tangential
//!   impulses is fixed, `T_P + T_Q = M_d dv_z`. Friction can deliver it iff
//!   `|T_P + T_Q| <= mu (N_P + N_Q)` with both normals non-negative; the split that needs the
//!   least friction coefficient gives each contact the ratio `|sum T| / sum N`.
//!
//! **With leg mass** (a run solved by [`crate::motion::run_legs::solve_with_legs`]) the legs
//! carry momentum, so an impulse at a leg end no longer passes to the core unchanged. The
//! balance is then that of the whole robot (the actuator and bearing impulses are internal):
//! `sum_i J_i` is the change of the linear momentum `M_d v_C + M_r sum_k x_k-dot` and
//! `sum_i (E_i - C) x J_i` the change of the angular momentum about C,
//! `(I_c + N J_r) psi-dot + M_r sum_k (x_k - C) x x_k-dot`, from the state before to the
//! state after with every leg at its planned rate (the states of
//! [`crate::motion::impact_legs`]: braking leaves the rotation about Q at the impact's
//! beta-dot, touchdown leaves the next profile's start). The same equations as above follow
//! with these two changes in place of `M_d dv` and `I_c d omega`. The `rigid_body` braking
//! conserves the angular momentum about Q, so its residual is zero to rounding; the `paper`
//! braking (Eq. 4 for the core) does not, and its residual is what Eq. (4) neglects.
//!
//! The checks (`braking_impulse`, `touchdown_impulse` and their `*_friction`, see
//! [`crate::analysis::check_kind::CheckKind`]) require every normal impulse of a contact
//! that stays on the ground to be >= 0 (the ground cannot pull) and the friction it needs to be
//! at most the available coefficient.

use serde::{Deserialize, Serialize};

use crate::math::vec2::Vec2;
use crate::model::Model;
use crate::model::impact::MassProperties;
use crate::motion::body::{Kinematics, fill_phase_one_with, leg_centres};
use crate::motion::phase_one::PhaseOneState;
use crate::motion::phase_two::PhaseTwoEnd;
use crate::motion::phase_two_legs::LegCycle;
use crate::motion::run::Motion;

/// Which transition.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TransitionKind {
    /// Phase I to Phase II: both contact legs lock, the rear end lifts off.
    Braking,
    /// Phase II to Phase I: the next end lands and the next Phase I profile starts.
    Touchdown,
}

impl TransitionKind {
    /// Snake-case name.
    pub fn name(self) -> &'static str {
        match self {
            TransitionKind::Braking => "braking",
            TransitionKind::Touchdown => "touchdown",
        }
    }
}

/// Velocity of the core: its centre's velocity and its spin (counter-clockwise).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CoreMotion {
    /// Velocity of C (z forward, y up) [m/s].
    pub velocity: Vec2,
    /// Spin of the core, counter-clockwise positive [rad/s].
    pub spin: f64,
}

/// The impulse of the ground on one contact end.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ContactImpulse {
    /// Forward offset of the contact from C [m].
    pub offset_z_m: f64,
    /// Normal (upward) impulse [N s]; negative means the ground would have to pull.
    pub normal_ns: f64,
    /// Tangential (forward) impulse [N s]; with two contacts, the split that needs the least
    /// friction (each contact gets the same ratio).
    pub tangential_ns: f64,
}

/// The contact impulses of one transition.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ContactImpulses {
    /// The rear contact, if it stays on the ground (touchdown: the old pivot).
    pub rear: Option<ContactImpulse>,
    /// The front contact (braking: the pivot Q; touchdown: the end that lands).
    pub front: ContactImpulse,
    /// Total linear impulse on the core, M_d (v+ - v-) [N s].
    pub linear_ns: Vec2,
    /// Angular impulse on the core about C, I_c (omega+ - omega-) [N m s].
    pub angular_nms: f64,
    /// Angular balance the contacts leave unexplained [N m s]: zero for a consistent
    /// transition (only a single contact can leave one).
    pub residual_nms: f64,
    /// Least friction coefficient the tangential impulses need: |sum T| / (sum of the
    /// positive normal impulses); `None` when no normal impulse is positive.
    pub friction_ratio: Option<f64>,
}

impl ContactImpulses {
    /// The least normal impulse over the contacts that stay [N s], and whether it is the
    /// rear one.
    pub fn least_normal(&self) -> (f64, bool) {
        match self.rear {
            Some(r) if r.normal_ns < self.front.normal_ns => (r.normal_ns, true),
            _ => (self.front.normal_ns, false),
        }
    }
}

/// Solves the contact impulses of an instantaneous change of the core's motion from
/// `before` to `after`, with the centre at height `height_m` above the ground and contacts
/// on the ground at forward offsets `front_z_m` and (if it stays) `rear_z_m` from C.
///
/// One contact: its impulse is the linear impulse and the angular balance is left as the
/// residual. Two contacts: the normal impulses from the vertical and angular balances (see
/// the module docs), the tangential ones split in proportion to the normals.
pub fn contact_impulses(
    mass: MassProperties,
    height_m: f64,
    rear_z_m: Option<f64>,
    front_z_m: f64,
    before: CoreMotion,
    after: CoreMotion,
) -> ContactImpulses {
    let linear = (after.velocity - before.velocity) * mass.mass_kg;
    let angular = mass.inertia_kgm2 * (after.spin - before.spin);
    impulses_of_change(linear, angular, height_m, rear_z_m, front_z_m)
}

/// The contact impulses that deliver the change `linear` of the robot's linear momentum
/// [N s] and `angular` of its angular momentum about C [N m s] (see [`contact_impulses`]).
pub fn impulses_of_change(
    linear: Vec2,
    angular: f64,
    height_m: f64,
    rear_z_m: Option<f64>,
    front_z_m: f64,
) -> ContactImpulses {
    // (E - C) x J = dz N + h T for a contact on the ground.
    let moment = |dz: f64, n: f64, t: f64| dz * n + height_m * t;
    match rear_z_m {
        None => {
            let front = ContactImpulse {
                offset_z_m: front_z_m,
                normal_ns: linear.y,
                tangential_ns: linear.z,
            };
            ContactImpulses {
                rear: None,
                front,
                linear_ns: linear,
                angular_nms: angular,
                residual_nms: angular - moment(front_z_m, linear.y, linear.z),
                friction_ratio: friction_ratio(linear.z, [linear.y, 0.0]),
            }
        }
        Some(rear_z) => {
            let span = front_z_m - rear_z;
            let n_front = (angular - height_m * linear.z - rear_z * linear.y) / span;
            let n_rear = linear.y - n_front;
            let ratio = friction_ratio(linear.z, [n_rear, n_front]);
            // Least-friction split: T_i = sum T * N_i / sum N over the positive normals.
            let positive = n_rear.max(0.0) + n_front.max(0.0);
            let share = |n: f64| {
                if positive > 0.0 {
                    linear.z * n.max(0.0) / positive
                } else {
                    0.5 * linear.z
                }
            };
            let rear = ContactImpulse {
                offset_z_m: rear_z,
                normal_ns: n_rear,
                tangential_ns: share(n_rear),
            };
            let front = ContactImpulse {
                offset_z_m: front_z_m,
                normal_ns: n_front,
                tangential_ns: share(n_front),
            };
            let explained = moment(rear_z, n_rear, rear.tangential_ns)
                + moment(front_z_m, n_front, front.tangential_ns);
            ContactImpulses {
                rear: Some(rear),
                front,
                linear_ns: linear,
                angular_nms: angular,
                residual_nms: angular - explained,
                friction_ratio: ratio,
            }
        }
    }
}

fn friction_ratio(tangential: f64, normals: [f64; 2]) -> Option<f64> {
    let positive: f64 = normals.iter().map(|n| n.max(0.0)).sum();
    if positive > 0.0 {
        Some(tangential.abs() / positive)
    } else if tangential == 0.0 && normals.iter().all(|&n| n == 0.0) {
        Some(0.0)
    } else {
        None
    }
}

/// The contact impulses at braking, from the Phase I state at its end `end` (C relative to
/// the rear contact P) and the post-braking beta-dot `beta_rate_after` [rad/s].
pub fn braking_impulses(
    model: &Model,
    end: &PhaseOneState,
    beta_rate_after: f64,
) -> ContactImpulses {
    let q = Vec2::new(model.geometry.step_length_m, 0.0);
    let r_qc = end.center - q;
    // Rotation about Q with core spin -beta-dot: v = omega x (C - Q).
    let spin_after = -beta_rate_after;
    let after = CoreMotion {
        velocity: r_qc.perp() * spin_after,
        spin: spin_after,
    };
    let before = CoreMotion {
        velocity: end.velocity,
        spin: end.theta_rate,
    };
    contact_impulses(model.mass, end.center.y, None, -r_qc.z, before, after)
}

/// The contact impulses at touchdown, from beta-dot just before `beta_rate_before` [rad/s]
/// to the next Phase I's start state `start` (the profile's state at theta0).
pub fn touchdown_impulses(
    model: &Model,
    beta_rate_before: f64,
    start: &PhaseOneState,
) -> ContactImpulses {
    let g = &model.geometry;
    // Just before: C rotates about the old pivot, which is the new rear contact P (the
    // origin), C - P = rho (cos theta0, sin theta0).
    let r_pc = Vec2::polar(g.theta0_rad) * g.pivot_radius_m;
    let spin_before = -beta_rate_before;
    let before = CoreMotion {
        velocity: r_pc.perp() * spin_before,
        spin: spin_before,
    };
    let after = CoreMotion {
        velocity: start.velocity,
        spin: start.theta_rate,
    };
    contact_impulses(
        model.mass,
        r_pc.y,
        Some(-r_pc.z),
        g.step_length_m - r_pc.z,
        before,
        after,
    )
}

/// Linear momentum [N s] and angular momentum about C [N m s] of the core and every leg in
/// state `kin` (each leg a uniform rod of mass M_r turning with the core).
pub fn robot_momentum(model: &Model, kin: &Kinematics) -> (Vec2, f64) {
    let robot = &model.robot;
    let mr = robot.leg_mass_kg;
    let jr = mr * robot.leg_length_m * robot.leg_length_m / 12.0;
    let mut p = kin.velocity * model.mass.mass_kg;
    let mut h = model.mass.inertia_kgm2 * kin.spin;
    for (r, v) in leg_centres(model, kin) {
        p = p + v * mr;
        h += jr * kin.spin + mr * r.cross(v);
    }
    (p, h)
}

/// The contact impulses from the whole robot's state `before` to `after` (same
/// configuration), with the contacts of `before` that stay: one (braking: the pivot, the
/// other end lifting off) or, with `rear_stays`, both the old pivot (rear) and the end that
/// lands one step length ahead of it (touchdown).
fn impulses_with_legs(
    model: &Model,
    before: &Kinematics,
    after: &Kinematics,
    rear_stays: bool,
) -> ContactImpulses {
    let (p0, h0) = robot_momentum(model, before);
    let (p1, h1) = robot_momentum(model, after);
    let pivot = before.contacts[1].map_or(0.0, |c| c.lever.z);
    let (rear, front) = if rear_stays {
        (Some(pivot), pivot + model.geometry.step_length_m)
    } else {
        (None, pivot)
    };
    impulses_of_change(p1 - p0, h1 - h0, before.center.y, rear, front)
}

/// With leg mass: the contact impulses at cycle `c`'s braking and (when it completed) its
/// touchdown, from the momentum of core and legs (their planned sliding rates included)
/// before and after: the Phase I end, the Phase II start (the impact's rate, the legs on
/// their plans), the Phase II end and the next Phase I's prescribed start.
fn leg_transitions(
    sim: &Motion,
    c: u32,
    lc: &LegCycle,
) -> (ContactImpulses, Option<ContactImpulses>) {
    let model = &sim.model;
    let p1 = &model.phase_one;
    let n = model.robot.legs as usize;
    let span = &sim.spans[c as usize];
    let t1 = p1.duration_s();
    let mut before = Kinematics::new(n);
    let mut after = Kinematics::new(n);
    fill_phase_one_with(
        model,
        &sim.schedule,
        c,
        span.t1s,
        t1,
        &p1.state(t1),
        &mut before,
    );
    let sys = lc.phase_two.system();
    sys.fill_kinematics(0.0, &lc.phase_two.state(0.0), &mut after);
    let braking = impulses_with_legs(model, &before, &after, false);
    let touchdown = lc.touchdown.map(|_| {
        let p2 = &lc.phase_two;
        sys.fill_kinematics(p2.duration_s, &p2.end_state, &mut before);
        fill_phase_one_with(
            model,
            &sim.schedule,
            c + 1,
            span.t2e,
            0.0,
            &p1.state(0.0),
            &mut after,
        );
        impulses_with_legs(model, &before, &after, true)
    });
    (braking, touchdown)
}

/// Name of the check on the normal impulse at braking.
pub const BRAKING_IMPULSE: &str = "braking_impulse";
/// Name of the check on the friction the braking impulse needs.
pub const BRAKING_IMPULSE_FRICTION: &str = "braking_impulse_friction";
/// Name of the check on the normal impulses at touchdown.
pub const TOUCHDOWN_IMPULSE: &str = "touchdown_impulse";
/// Name of the check on the friction the touchdown impulses need.
pub const TOUCHDOWN_IMPULSE_FRICTION: &str = "touchdown_impulse_friction";

/// The contact impulses of one transition of a run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TransitionImpulses {
    /// Braking or touchdown.
    pub kind: TransitionKind,
    /// Cycle index (from 0): the cycle that brakes, or whose Phase II ends in this
    /// touchdown.
    pub cycle: u32,
    /// Instant of the transition [s].
    pub time_s: f64,
    /// End number (1-based) of the rear contact that stays (touchdown: the old pivot).
    pub rear_end: Option<u32>,
    /// End number (1-based) of the front contact (braking: the pivot; touchdown: the end
    /// that lands).
    pub front_end: u32,
    /// The impulses.
    pub impulses: ContactImpulses,
}

/// The contact impulses of every transition of `sim`, in time order: the braking of every
/// started cycle and the touchdown of every completed one (with the jump to the profile the
/// next Phase I starts with; after the last cycle too, as if the gait went on).
pub fn transition_impulses(sim: &Motion) -> Vec<TransitionImpulses> {
    let mut out = Vec::with_capacity(2 * sim.spans.len());
    for_each_transition(sim, |t| out.push(t));
    out
}

fn for_each_transition(sim: &Motion, mut f: impl FnMut(TransitionImpulses)) {
    let model = &sim.model;
    let p1 = &model.phase_one;
    let n_ends = model.robot.ends() as u32;
    let end = |c: u32| c % n_ends + 1;
    if sim.spans.is_empty() {
        return;
    }
    let state_end = p1.state(p1.duration_s());
    let state_start = p1.state(0.0);
    for (ci, span) in sim.spans.iter().enumerate() {
        let c = ci as u32;
        if let Some(lc) = sim.leg_cycle(c) {
            let (braking, touchdown) = leg_transitions(sim, c, lc);
            f(TransitionImpulses {
                kind: TransitionKind::Braking,
                cycle: c,
                time_s: span.t1e,
                rear_end: None,
                front_end: end(c + 1),
                impulses: braking,
            });
            if let Some(td) = touchdown {
                f(TransitionImpulses {
                    kind: TransitionKind::Touchdown,
                    cycle: c,
                    time_s: span.t2e,
                    rear_end: Some(end(c + 1)),
                    front_end: end(c + 2),
                    impulses: td,
                });
            }
            continue;
        }
        f(TransitionImpulses {
            kind: TransitionKind::Braking,
            cycle: c,
            time_s: span.t1e,
            rear_end: None,
            front_end: end(c + 1),
            impulses: braking_impulses(model, &state_end, span.phase_two.beta_rate_start),
        });
        if let (true, PhaseTwoEnd::Touchdown { beta_rate, .. }) =
            (span.completed, span.phase_two.end)
        {
            f(TransitionImpulses {
                kind: TransitionKind::Touchdown,
                cycle: c,
                time_s: span.t2e,
                rear_end: Some(end(c + 1)),
                front_end: end(c + 2),
                impulses: touchdown_impulses(model, beta_rate, &state_start),
            });
        }
    }
}

/// Worst values of the impulse checks over a run, per transition kind: the least normal
/// impulse and the least friction margin, each with the transition it occurs at (the first
/// in time when several tie). What the four impulse checks of
/// [`crate::analysis::check_kind::CheckKind`] read.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImpulseMeasure {
    /// Available friction coefficient.
    pub mu_available: f64,
    /// Braking: least normal impulse [N s] and where.
    pub braking_normal: Option<(f64, TransitionImpulses)>,
    /// Braking: least friction margin and where.
    pub braking_friction: Option<(f64, TransitionImpulses)>,
    /// Touchdown: least normal impulse [N s] and where.
    pub touchdown_normal: Option<(f64, TransitionImpulses)>,
    /// Touchdown: least friction margin and where.
    pub touchdown_friction: Option<(f64, TransitionImpulses)>,
}

/// A worst value and the transition it occurs at.
type Worst = Option<(f64, TransitionImpulses)>;

/// The impulse measure of `sim`'s transitions.
pub fn impulse_measure(sim: &Motion) -> ImpulseMeasure {
    let mu = sim.model.robot.friction_coefficient;
    let mut w = [(None, None); 2];
    for_each_transition(sim, |t| {
        let slot: &mut (Worst, Worst) = &mut w[t.kind as usize];
        let n = t.impulses.least_normal().0;
        if slot.0.is_none_or(|(v, _)| n < v) {
            slot.0 = Some((n, t));
        }
        if let Some(ratio) = t.impulses.friction_ratio {
            let m = mu - ratio;
            if slot.1.is_none_or(|(v, _)| m < v) {
                slot.1 = Some((m, t));
            }
        }
    });
    ImpulseMeasure {
        mu_available: mu,
        braking_normal: w[0].0,
        braking_friction: w[0].1,
        touchdown_normal: w[1].0,
        touchdown_friction: w[1].1,
    }
}

fn when(t: &TransitionImpulses) -> String {
    format!(
        "at the {} of cycle {} (t = {:.6} s)",
        t.kind.name(),
        t.cycle,
        t.time_s
    )
}

/// Detail line of the braking normal-impulse check.
pub fn braking_normal_detail(at: &TransitionImpulses) -> String {
    let f = at.impulses.front;
    format!(
        "{} the pivot (end {}) takes a normal impulse of {:.6} N s (tangential {:.6} N s) \
         while the rear end lifts off; must be >= 0 (the ground cannot pull)",
        when(at),
        at.front_end,
        f.normal_ns,
        f.tangential_ns
    )
}

/// Detail line of the braking friction check.
pub fn braking_friction_detail(at: &TransitionImpulses, mu: f64) -> String {
    format!(
        "{} the pivot's (end {}) impulse needs a friction coefficient of {:.6} \
         (|tangential| / normal = {:.6} / {:.6} N s); available {mu}",
        when(at),
        at.front_end,
        at.impulses.friction_ratio.unwrap_or(0.0),
        at.impulses.front.tangential_ns.abs(),
        at.impulses.front.normal_ns
    )
}

/// Detail line of the touchdown normal-impulse check.
pub fn touchdown_normal_detail(at: &TransitionImpulses) -> String {
    let i = &at.impulses;
    let rear = i.rear.map_or(f64::NAN, |r| r.normal_ns);
    let (least, rear_worst) = i.least_normal();
    let culprit = if least >= 0.0 {
        String::new()
    } else if rear_worst {
        format!(
            ": the rear contact (end {}) would need the ground to pull with {:.6} N s",
            at.rear_end.unwrap_or(0),
            -rear
        )
    } else {
        format!(
            ": the front contact (end {}) would need the ground to pull with {:.6} N s",
            at.front_end, -i.front.normal_ns
        )
    };
    format!(
        "{} the plastic impact and the jump to the next profile's start state need \
         normal impulses of {:.6} N s at the rear contact (end {}) and {:.6} N s at \
         the landing front contact (end {}); each must be >= 0{culprit}",
        when(at),
        rear,
        at.rear_end.unwrap_or(0),
        i.front.normal_ns,
        at.front_end
    )
}

/// Detail line of the touchdown friction check.
pub fn touchdown_friction_detail(at: &TransitionImpulses, mu: f64) -> String {
    let i = &at.impulses;
    let normals = i.rear.map_or(0.0, |r| r.normal_ns.max(0.0)) + i.front.normal_ns.max(0.0);
    format!(
        "{} the tangential impulse {:.6} N s on both contacts (ends {} and {}) needs a \
         friction coefficient of {:.6} (|sum T| / sum N = {:.6} / {:.6} N s); available {mu}",
        when(at),
        i.linear_ns.z,
        at.rear_end.unwrap_or(0),
        at.front_end,
        i.friction_ratio.unwrap_or(0.0),
        i.linear_ns.z.abs(),
        normals
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_contacts_balance_linear_and_angular_momentum() {
        let mass = MassProperties {
            mass_kg: 3.0,
            inertia_kgm2: 0.2,
        };
        let before = CoreMotion {
            velocity: Vec2::new(0.4, -0.3),
            spin: -1.5,
        };
        let after = CoreMotion {
            velocity: Vec2::new(0.2, 0.1),
            spin: -0.4,
        };
        let s = contact_impulses(mass, 0.25, Some(-0.1), 0.3, before, after);
        let r = s.rear.unwrap();
        let f = s.front;
        assert!((r.normal_ns + f.normal_ns - s.linear_ns.y).abs() < 1e-14);
        assert!((r.tangential_ns + f.tangential_ns - s.linear_ns.z).abs() < 1e-14);
        let moment = |c: ContactImpulse| {
            Vec2::new(c.offset_z_m, -0.25).cross(Vec2::new(c.tangential_ns, c.normal_ns))
        };
        assert!((moment(r) + moment(f) - s.angular_nms).abs() < 1e-14);
        assert!(s.residual_nms.abs() < 1e-14);
    }
}
