//! Inverse dynamics: actuator, bearing and ground forces along a simulated run (the paper's
//! Eqs. 15-21 and Fig. 8), the force checks and the peaks. The derivation is in
//! `docs/forces.md`; the conventions are repeated here.
//!
//! # Bodies and conventions
//!
//! Frame z forward, y up, moments and angles counter-clockwise positive, g = (0, -g).
//! The core (mass M_d, inertia I_c about its centre C) has angle psi (the direction of end 1,
//! `core_angle_rad`). Leg k (0-based) is a uniform rod of mass M_r and length L through C
//! along u_k = (cos, sin)(psi + k phi), phi = 180/N; its reference end (end k+1, 1-based)
//! protrudes p_k beyond the core surface, so its centre is x_k = C + d_k u_k with
//! d_k = p_k + r - L/2, its tips are L/2 from the centre, and its inertia about the centre is
//! J_r = M_r L^2 / 12. Legs turn with the core and slide along their axes.
//!
//! Leg k acts on the core through its prismatic bearing. Reduced to C (which lies on every
//! leg's axis) that action is a force B_k and a couple T_k:
//!
//! * `axial_n` F_m = -B_k . u_k: the actuator force. Positive = the leg pushes the core away
//!   from its reference end, i.e. the actuator drives the reference end outwards; the
//!   actuator's power is F_m p_k-dot.
//! * `transverse_n` F_t = B_k . perp(u_k) (perp = +90 deg).
//! * `torque_nm` T_k: the bearing couple on the core.
//!
//! The ground acts on a contact tip X_j with G_j = (t_j, n_j): tangential along +z, normal
//! along +y. mu_required = |t|/n for n > 0 and +inf for n <= 0 (that leg lifts off in
//! Phase I, the robot hops in Phase II); mu_signed = t/n (positive: the ground pushes the
//! robot forward), +-inf for n <= 0.
//!
//! Contact 1 is the rear contact P of Phase I (end `cycle mod 2N`, 0-based; absent in
//! Phase II), contact 2 the front contact Q, which is the pivot of Phase II. For a contact,
//! `compression_n` is the axial force with the sign of the paper's F_m1, F_m2 (positive =
//! pushing the core away from the ground), `transverse_n` is B . perp(w) with w the
//! direction of the contact end from C: the paper's F_t1 for contact 1 and -F_t2 for
//! contact 2 (Fig. 6 mirrors leg 2), and likewise T_1 = T, T_2 = -T.
//!
//! # Equations (derived in docs/forces.md)
//!
//! Each leg: M_r x_k-ddot = G_k + M_r g - B_k and, about its centre,
//! J_r psi-ddot = (X_k - x_k) x G_k + (x_k - C) x B_k - T_k (Eqs. 16, 17 with the leg's
//! sliding); the core: M_d C-ddot = sum B_k + M_d g, I_c psi-ddot = sum T_k (Eq. 15, 20).
//! Free legs (G = 0) give their B_k, T_k directly. Eliminating them leaves, for the contact
//! legs' bearing forces, sum_j B_j = F_B and sum_j (X_j - C) x B_j = M_B: three equations.
//!
//! * Phase I (two contacts, four unknowns): both tips are on the ground, so the one free
//!   direction is the squeeze (B_P, B_Q) += lambda ((1, 0), (-1, 0)), which changes no
//!   normal force: the normal forces of a rigid core are unique, and only the split of the
//!   tangential force is open. `min_norm` takes the Moore-Penrose (minimum-norm) solution in
//!   the paper's unknowns (F_m, F_t of both contact legs): equal tangential components.
//!   `min_friction` minimises max_j |t_j| / n_j: by the mediant inequality the optimum is
//!   t_j = t_total n_j / (n_P + n_Q), with value |t_total| / (n_P + n_Q), exact and unique
//!   (no sampling, no solver needed). `particle` drops the angular equation and makes the
//!   contact legs two-force members (F_t = 0): the paper's Eq. 15 first two rows, solved by
//!   Cramer's rule, which gives its unique F_m1, F_m2.
//! * Phase II (one contact, two unknowns, three equations): linear momentum gives B_Q (Eq.
//!   20's first two rows) for every model. The angular equation is then a consistency
//!   condition: its residual is the couple a motion would need that the simulation's
//!   closed-form Eq. (19) does not provide. It vanishes identically for massless legs; with
//!   leg mass (M_r > 0) the legs' inertia and sliding change the true Phase II motion, which
//!   this library does not re-integrate: the residual is reported (`residual_moment_nm`,
//!   applied to the core), not hidden.

use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

use crate::checks::Check;
use crate::energy::{self, EnergyTable};
use crate::error::{ParamError, positive};
use crate::model::Model;
use crate::phase_one::PhaseOneState;
use crate::phase_two::PhaseTwo;
use crate::schedule::{Segment, quintic_blend};
use crate::simulation::{Mode, Simulation};
use crate::vec2::Vec2;

/// How the forces of the two-contact Phase I are resolved.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ForceModel {
    /// The paper's computation: the core as a particle (its rotational equation and I_c
    /// dropped), the contact legs as two-force members (F_t = 0); unique actuator forces.
    Particle,
    /// Rigid core with its inertia; the minimum-norm (pseudo-inverse) solution in the
    /// contact legs' bearing forces (F_m, F_t). The default.
    #[default]
    MinNorm,
    /// Rigid core with its inertia; the force distribution with non-negative normal forces
    /// that minimises the largest required friction ratio over the contacts.
    MinFriction,
}

impl ForceModel {
    /// All models, in the order the summary lists them.
    pub const ALL: [ForceModel; 3] = [
        ForceModel::Particle,
        ForceModel::MinNorm,
        ForceModel::MinFriction,
    ];

    /// Snake-case name (the config and serde spelling).
    pub fn name(self) -> &'static str {
        match self {
            ForceModel::Particle => "particle",
            ForceModel::MinNorm => "min_norm",
            ForceModel::MinFriction => "min_friction",
        }
    }

    /// Whether the model keeps the core's rotational equation (and so satisfies every
    /// Newton-Euler equation of the rigid system).
    pub fn is_rigid(self) -> bool {
        !matches!(self, ForceModel::Particle)
    }
}

impl fmt::Display for ForceModel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for ForceModel {
    type Err = ParamError;
    /// Accepts `particle`, `min_norm` / `min-norm`, `min_friction` / `min-friction`.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().replace('-', "_").as_str() {
            "particle" => Ok(ForceModel::Particle),
            "min_norm" => Ok(ForceModel::MinNorm),
            "min_friction" => Ok(ForceModel::MinFriction),
            _ => Err(ParamError::new(
                "forces.model",
                s,
                "must be one of particle, min_norm (min-norm), min_friction (min-friction)",
            )),
        }
    }
}

/// Force analysis settings (a `[forces]` config section; every field optional).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct ForceConfig {
    /// Force model deciding the force checks. Default `min_norm`.
    pub model: ForceModel,
    /// Largest |F_m| any actuator may exert [N]; `None` (default) skips the check.
    pub max_actuator_force_n: Option<f64>,
    /// Largest |p-dot| any actuator may move at [m/s]; `None` (default) skips the check.
    pub max_actuator_speed_mps: Option<f64>,
}

impl ForceConfig {
    /// Validates the limits (each must be a finite number > 0 when set).
    pub fn validate(&self) -> Result<(), ParamError> {
        if let Some(f) = self.max_actuator_force_n {
            positive("forces.max_actuator_force_n", f)?;
        }
        if let Some(v) = self.max_actuator_speed_mps {
            positive("forces.max_actuator_speed_mps", v)?;
        }
        Ok(())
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

/// Forces of one leg at one instant (conventions in the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct LegForce {
    /// Actuator force F_m = -B . u_k [N] (positive drives the reference end outwards).
    pub axial_n: f64,
    /// Transverse bearing force F_t = B . perp(u_k) [N].
    pub transverse_n: f64,
    /// Bearing couple on the core T [N m].
    pub torque_nm: f64,
    /// Actuator power F_m p-dot [W].
    pub power_w: f64,
}

/// Ground reaction and contact-leg forces at one contact.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ContactForce {
    /// Contact end, 1-based (1..=2N).
    pub end: u32,
    /// Its leg, 1-based (1..=N): the `leg{k}` column carrying this contact.
    pub leg: u32,
    /// Ground force along +z [N].
    pub tangential_n: f64,
    /// Ground force along +y [N].
    pub normal_n: f64,
    /// |t| / n, or +inf when n <= 0.
    pub mu_required: f64,
    /// t / n, or +-inf when n <= 0 (the sign of t; +inf when t = 0).
    pub mu_signed: f64,
    /// Actuator force of the contact leg, positive = pushing the core away from the
    /// ground (the paper's F_m1 / F_m2) [N].
    pub compression_n: f64,
    /// Transverse bearing force B . perp(w), w = direction of the contact end [N].
    pub transverse_n: f64,
    /// Bearing couple on the core [N m].
    pub torque_nm: f64,
}

impl ContactForce {
    fn new(
        end: usize,
        leg: usize,
        g: Vec2,
        compression: f64,
        transverse: f64,
        torque: f64,
    ) -> Self {
        let (t, n) = (g.z + 0.0, g.y + 0.0);
        let (mu_required, mu_signed) = if n > 0.0 {
            (t.abs() / n, t / n)
        } else {
            (
                f64::INFINITY,
                if t < 0.0 {
                    f64::NEG_INFINITY
                } else {
                    f64::INFINITY
                },
            )
        };
        Self {
            end: end as u32 + 1,
            leg: leg as u32 + 1,
            tangential_n: t,
            normal_n: n,
            mu_required,
            mu_signed,
            compression_n: compression + 0.0,
            transverse_n: transverse + 0.0,
            torque_nm: torque + 0.0,
        }
    }
}

/// Contact forces and the Phase II residual at one instant; the per-leg forces go into a
/// caller-provided slice.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct InstantForces {
    /// Contact 1 (rear, Phase I only) and contact 2 (front / pivot).
    pub contacts: [Option<ContactForce>; 2],
    /// Couple on the core the simulated motion needs beyond the legs' and the ground's
    /// [N m]: zero in Phase I; in Phase II zero (to rounding) for massless legs, nonzero
    /// with leg mass because the closed-form Eq. (19) ignores the legs.
    pub residual_moment_nm: f64,
}

#[derive(Debug, Clone, Copy, Default)]
struct LegScratch {
    u: Vec2,
    b: Vec2,
    t: f64,
}

/// Reusable inverse-dynamics solver (no allocation per instant).
#[derive(Debug, Clone)]
pub struct ForceSolver {
    md: f64,
    ic: f64,
    mr: f64,
    jr: f64,
    half_len: f64,
    offset: f64,
    gravity: Vec2,
    phi: f64,
    skip_massless: bool,
    scratch: Vec<LegScratch>,
    // prepared per instant
    f_b: Vec2,
    m_b: f64,
    m_contact: [Vec2; 2],
}

impl ForceSolver {
    /// A solver for `model`'s masses and geometry.
    pub fn new(model: &Model) -> Self {
        let robot = &model.robot;
        let mr = robot.leg_mass_kg;
        let l = robot.leg_length_m;
        Self {
            md: model.mass.mass_kg,
            ic: model.mass.inertia_kgm2,
            mr,
            jr: mr * l * l / 12.0,
            half_len: 0.5 * l,
            offset: robot.core_radius_m - 0.5 * l,
            gravity: Vec2::new(0.0, -robot.gravity_mps2),
            phi: model.geometry.phi_rad,
            skip_massless: mr == 0.0,
            scratch: vec![LegScratch::default(); robot.legs as usize],
            f_b: Vec2::default(),
            m_b: 0.0,
            m_contact: [Vec2::default(); 2],
        }
    }

    /// Turns off the massless shortcut. With M_r = 0 the solver skips the leg-mass terms,
    /// which are then exact zeros; this makes it run through the full leg-mass arithmetic
    /// anyway (for validation: the results are the same bit for bit).
    pub fn with_leg_dynamics(mut self) -> Self {
        self.skip_massless = false;
        self
    }

    /// Solves the forces of `kin` under `model`, writing every leg's forces into `legs`
    /// (length N).
    pub fn solve(
        &mut self,
        kin: &Kinematics,
        model: ForceModel,
        legs: &mut [LegForce],
    ) -> InstantForces {
        self.prepare(kin);
        self.finish(kin, model, legs)
    }

    /// First half of [`ForceSolver::solve`]: the model-independent part (free legs, the
    /// required force and moment). Call [`ForceSolver::finish`] for each model after it.
    pub fn prepare(&mut self, kin: &Kinematics) {
        let w = kin.spin;
        let al = kin.spin_accel;
        let g = self.gravity;
        // Core: M_d (C-ddot - g) = sum B, I_c psi-ddot = sum T (Eqs. 15, 20).
        let mut f_b = (kin.acceleration - g) * self.md;
        let mut m_b = self.ic * al;
        let contact_leg = |j: usize| kin.contacts[j].map(|c| c.leg);
        let (c0, c1) = (contact_leg(0), contact_leg(1));
        if self.skip_massless {
            // Massless legs: free legs carry nothing, and only the contact legs' axes are
            // needed (the leg-mass terms below would all be exact zeros).
            for c in kin.contacts.iter().flatten() {
                self.scratch[c.leg].u = Vec2::polar(kin.angle_rad + c.leg as f64 * self.phi);
            }
        } else {
            for (k, (s, lm)) in self.scratch.iter_mut().zip(&kin.legs).enumerate() {
                s.u = Vec2::polar(kin.angle_rad + k as f64 * self.phi);
                s.b = Vec2::default();
                s.t = 0.0;
                // Leg centre x = C + d u:
                // x-ddot = C-ddot + (p-ddot - d w^2) u + (2 p-dot w + d al) perp(u).
                let d = lm.protrusion_m + self.offset;
                let acc = kin.acceleration
                    + s.u * (lm.accel_mps2 - d * w * w)
                    + s.u.perp() * (2.0 * lm.rate_mps * w + d * al);
                let m = (acc - g) * self.mr;
                if Some(k) == c0 || Some(k) == c1 {
                    let j = if Some(k) == c0 { 0 } else { 1 };
                    self.m_contact[j] = m;
                    continue;
                }
                // Free leg (no ground force): B = -M_r (x-ddot - g), T = (x - C) x B - J_r al.
                s.b = -m;
                s.t = (s.u * d).cross(s.b) - self.jr * al;
                f_b = f_b - s.b;
                m_b -= s.t;
            }
        }
        for j in 0..2 {
            match kin.contacts[j] {
                Some(c) if !self.skip_massless => {
                    // T_j = (X - C) x B + (X - x) x m - J_r al; move the known part to M_B.
                    let tip = self.contact_dir(&c) * self.half_len;
                    m_b -= tip.cross(self.m_contact[j]) - self.jr * al;
                }
                _ => self.m_contact[j] = Vec2::default(),
            }
        }
        self.f_b = f_b;
        self.m_b = m_b;
    }

    fn contact_dir(&self, c: &ContactPoint) -> Vec2 {
        let u = self.scratch[c.leg].u;
        if c.reference_end { u } else { -u }
    }

    /// Second half of [`ForceSolver::solve`], after [`ForceSolver::prepare`] on the same
    /// `kin`.
    pub fn finish(
        &self,
        kin: &Kinematics,
        model: ForceModel,
        legs: &mut [LegForce],
    ) -> InstantForces {
        let al = kin.spin_accel;
        for ((out, s), lm) in legs.iter_mut().zip(&self.scratch).zip(&kin.legs) {
            let axial = -s.b.dot(s.u) + 0.0;
            *out = LegForce {
                axial_n: axial,
                transverse_n: s.b.dot(s.u.perp()) + 0.0,
                torque_nm: s.t + 0.0,
                power_w: axial * lm.rate_mps + 0.0,
            };
        }
        let (b, residual) = match kin.contacts {
            [Some(p), Some(q)] => (self.two_contacts(model, &p, &q), 0.0),
            [None, Some(q)] => (
                [Vec2::default(), self.f_b],
                self.m_b - q.lever.cross(self.f_b),
            ),
            // Not produced by the simulation (contact 1 exists only with contact 2).
            _ => ([Vec2::default(); 2], self.m_b),
        };
        let mut contacts = [None, None];
        for j in 0..2 {
            let Some(c) = kin.contacts[j] else { continue };
            let bj = b[j];
            let m = self.m_contact[j];
            let wdir = self.contact_dir(&c);
            let torque = if self.skip_massless {
                c.lever.cross(bj)
            } else {
                c.lever.cross(bj) + (wdir * self.half_len).cross(m) - self.jr * al
            };
            let g = bj + m;
            let u = self.scratch[c.leg].u;
            let axial = -bj.dot(u) + 0.0;
            legs[c.leg] = LegForce {
                axial_n: axial,
                transverse_n: bj.dot(u.perp()) + 0.0,
                torque_nm: torque + 0.0,
                power_w: axial * kin.legs[c.leg].rate_mps + 0.0,
            };
            contacts[j] = Some(ContactForce::new(
                c.end,
                c.leg,
                g,
                -bj.dot(wdir),
                bj.dot(wdir.perp()),
                torque,
            ));
        }
        InstantForces {
            contacts,
            residual_moment_nm: residual + 0.0,
        }
    }

    /// Bearing forces (B_P, B_Q) of the two contact legs of Phase I.
    fn two_contacts(&self, model: ForceModel, p: &ContactPoint, q: &ContactPoint) -> [Vec2; 2] {
        let f = self.f_b;
        let (sp, sq) = (p.lever, q.lever);
        let [mp, mq] = self.m_contact;
        if model == ForceModel::Particle {
            // B_j = f_j e_j along each leg towards C (e_j = -w_j); Cramer's rule on
            // f_P e_P + f_Q e_Q = F_B (Eq. 15, first two rows, F_t = 0).
            let ep = -self.contact_dir(p);
            let eq = -self.contact_dir(q);
            let det = ep.cross(eq);
            let fp = f.cross(eq) / det;
            let fq = ep.cross(f) / det;
            return [ep * fp, eq * fq];
        }
        // Both levers have y = -C_y (tips on the ground): the moment equation
        // sP_z B_Py + sQ_z B_Qy + (-sigma)(B_Pz + B_Qz) = M_B, sigma = s_y, fixes the normals.
        let sigma = sp.y;
        let rhs = self.m_b + sigma * f.z;
        let a = sq.z - sp.z;
        let byp = (sq.z * f.y - rhs) / a;
        let byq = (rhs - sp.z * f.y) / a;
        let (bzp, bzq) = match model {
            ForceModel::MinFriction => {
                // Ground normals n_j = B_jy + m_jy are fixed; the optimum makes t_j
                // proportional to n_j (only the non-negative parts when a contact lifts).
                let np = (byp + mp.y).max(0.0);
                let nq = (byq + mq.y).max(0.0);
                let t_total = f.z + mp.z + mq.z;
                if np + nq > 0.0 {
                    let tp = t_total * (np / (np + nq));
                    let tq = t_total * (nq / (np + nq));
                    (tp - mp.z, tq - mq.z)
                } else {
                    (0.5 * f.z, 0.5 * f.z)
                }
            }
            _ => (0.5 * f.z, 0.5 * f.z),
        };
        [Vec2::new(bzp, byp), Vec2::new(bzq, byq)]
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
    sim: &Simulation,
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
    sim: &Simulation,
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
    sim: &Simulation,
    cycle: u32,
    t1e: f64,
    tau: f64,
    st: &crate::phase_two::PhaseTwoState,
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
pub fn kinematics_at(sim: &Simulation, mode: Mode, cycle: u32, tau: f64, out: &mut Kinematics) {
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
pub fn sample_local_time(sim: &Simulation, i: usize) -> f64 {
    let s = &sim.samples[i];
    let span = &sim.spans[s.cycle as usize];
    match s.mode {
        Mode::PhaseOne => s.t_s - span.t1s,
        Mode::PhaseTwo => s.t_s - span.t1e,
    }
}

/// One row of the force table.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ForceSample {
    /// Time [s].
    pub t_s: f64,
    /// Phase.
    pub mode: Mode,
    /// Cycle index.
    pub cycle: u32,
    /// Contact 1 (rear, Phase I only) and contact 2 (front / pivot).
    pub contacts: [Option<ContactForce>; 2],
    /// Phase II couple the simulated motion would need (see [`InstantForces`]) [N m].
    pub residual_moment_nm: f64,
}

/// Forces at every sample of a simulation (one row per `Simulation::samples` entry).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ForceSeries {
    /// The force model.
    pub model: ForceModel,
    /// Number of legs N.
    pub legs: u32,
    /// One row per sample.
    pub samples: Vec<ForceSample>,
    /// Leg forces, `samples.len() * N` values, row-major.
    pub leg_forces: Vec<LegForce>,
}

impl ForceSeries {
    /// The forces of all legs at row `i`.
    pub fn legs_at(&self, i: usize) -> &[LegForce] {
        let n = self.legs as usize;
        &self.leg_forces[i * n..(i + 1) * n]
    }

    /// Column names of `forces.csv`: `t_s`, `leg{k}_force_N` (k = 1..=N, F_m), then for
    /// j = 1, 2: `contact{j}_tangential_N`, `contact{j}_normal_N`, `contact{j}_mu_required`;
    /// then the extras `phase`, `cycle`, `contact{j}_leg`, `contact{j}_mu_signed`,
    /// `residual_moment_Nm`, and per leg the bearing's `leg{k}_transverse_N` (F_t),
    /// `leg{k}_torque_Nm` (T) and the actuator power `leg{k}_power_W`.
    pub fn columns(&self) -> Vec<String> {
        let mut c = vec!["t_s".to_string()];
        c.extend((1..=self.legs).map(|k| format!("leg{k}_force_N")));
        for j in 1..=2 {
            c.push(format!("contact{j}_tangential_N"));
            c.push(format!("contact{j}_normal_N"));
            c.push(format!("contact{j}_mu_required"));
        }
        c.push("phase".into());
        c.push("cycle".into());
        for j in 1..=2 {
            c.push(format!("contact{j}_leg"));
        }
        for j in 1..=2 {
            c.push(format!("contact{j}_mu_signed"));
        }
        c.push("residual_moment_Nm".into());
        c.extend((1..=self.legs).map(|k| format!("leg{k}_transverse_N")));
        c.extend((1..=self.legs).map(|k| format!("leg{k}_torque_Nm")));
        c.extend((1..=self.legs).map(|k| format!("leg{k}_power_W")));
        c
    }

    /// Values of row `i` in the order of [`ForceSeries::columns`], written into `out`
    /// (cleared first); `None` where a contact is absent (contact 1 in Phase II). The
    /// friction ratios may be +-inf (normal force <= 0).
    pub fn row(&self, i: usize, out: &mut Vec<Option<f64>>) {
        out.clear();
        let s = &self.samples[i];
        out.push(Some(s.t_s));
        out.extend(self.legs_at(i).iter().map(|l| Some(l.axial_n)));
        for c in &s.contacts {
            out.push(c.map(|c| c.tangential_n));
            out.push(c.map(|c| c.normal_n));
            out.push(c.map(|c| c.mu_required));
        }
        out.push(Some(f64::from(s.mode.number())));
        out.push(Some(f64::from(s.cycle)));
        for c in &s.contacts {
            out.push(c.map(|c| f64::from(c.leg)));
        }
        for c in &s.contacts {
            out.push(c.map(|c| c.mu_signed));
        }
        out.push(Some(s.residual_moment_nm));
        out.extend(self.legs_at(i).iter().map(|l| Some(l.transverse_n)));
        out.extend(self.legs_at(i).iter().map(|l| Some(l.torque_nm)));
        out.extend(self.legs_at(i).iter().map(|l| Some(l.power_w)));
    }
}

/// Forces at every sample of `sim` under `model`.
pub fn force_series(sim: &Simulation, model: ForceModel) -> ForceSeries {
    let n = sim.model.robot.legs as usize;
    let mut series = ForceSeries {
        model,
        legs: n as u32,
        samples: Vec::with_capacity(sim.samples.len()),
        leg_forces: vec![LegForce::default(); sim.samples.len() * n],
    };
    if sim.spans.is_empty() {
        series.leg_forces.clear();
        return series;
    }
    let mut kin = Kinematics::new(n);
    let mut solver = ForceSolver::new(&sim.model);
    for i in 0..sim.samples.len() {
        let s = &sim.samples[i];
        kinematics_at(sim, s.mode, s.cycle, sample_local_time(sim, i), &mut kin);
        kin.t_s = s.t_s;
        let f = solver.solve(&kin, model, &mut series.leg_forces[i * n..(i + 1) * n]);
        series.samples.push(ForceSample {
            t_s: s.t_s,
            mode: s.mode,
            cycle: s.cycle,
            contacts: f.contacts,
            residual_moment_nm: f.residual_moment_nm,
        });
    }
    series
}

/// An extreme value over time: the value, when it occurs and where (a 1-based leg or
/// contact index, by field). `time_s` is `None` when nothing qualified (value 0 then).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Extreme {
    /// The value.
    pub value: f64,
    /// When [s].
    pub time_s: Option<f64>,
    /// Leg (1..=N) or contact (1 rear, 2 front / pivot), per field; `None` if not
    /// applicable.
    pub index: Option<u32>,
}

impl Extreme {
    fn max() -> Self {
        Self {
            value: f64::NEG_INFINITY,
            time_s: None,
            index: None,
        }
    }
    fn min() -> Self {
        Self {
            value: f64::INFINITY,
            time_s: None,
            index: None,
        }
    }
    fn up(&mut self, v: f64, t: f64, i: Option<u32>) -> bool {
        let better = v > self.value || self.time_s.is_none();
        if better {
            *self = Self {
                value: v,
                time_s: Some(t),
                index: i,
            };
        }
        better
    }
    fn down(&mut self, v: f64, t: f64, i: Option<u32>) -> bool {
        let better = v < self.value || self.time_s.is_none();
        if better {
            *self = Self {
                value: v,
                time_s: Some(t),
                index: i,
            };
        }
        better
    }
    fn merge_max(&mut self, o: &Self) {
        if let Some(t) = o.time_s {
            self.up(o.value, t, o.index);
        }
    }
    fn merge_min(&mut self, o: &Self) {
        if let Some(t) = o.time_s {
            self.down(o.value, t, o.index);
        }
    }
    fn finalize(&mut self) {
        if self.time_s.is_none() {
            self.value = 0.0;
        }
    }
}

/// Peaks over one phase, one cycle or the run, under one force model, evaluated at every
/// output sample and at `check_points_per_mode` interior instants of every mode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PhasePeaks {
    /// Largest |F_m| over all legs [N] (index: leg).
    pub max_actuator_force_n: Extreme,
    /// Largest |F_m| of each leg [N].
    pub actuator_force_by_leg_n: Vec<f64>,
    /// Largest |F_t| [N] (index: leg).
    pub max_transverse_force_n: Extreme,
    /// Largest |T| [N m] (index: leg).
    pub max_bearing_torque_nm: Extreme,
    /// Largest |p-dot| of any actuator [m/s] (index: leg).
    pub max_actuator_speed_mps: Extreme,
    /// Largest |F_m p-dot| [W] (index: leg).
    pub max_actuator_power_w: Extreme,
    /// Least normal force [N] (index: contact).
    pub min_normal_force_n: Extreme,
    /// Largest normal force [N] (index: contact).
    pub max_normal_force_n: Extreme,
    /// Largest |tangential force| [N] (index: contact).
    pub max_tangential_force_n: Extreme,
    /// Largest required friction ratio over instants with n > 0 (index: contact).
    pub max_mu_required: Extreme,
    /// Number of evaluated contact instants with n <= 0.
    pub nonpositive_normal_instants: u32,
    /// Largest |residual moment| [N m] (Phase II with leg mass; 0 otherwise).
    pub max_residual_moment_nm: Extreme,
}

impl PhasePeaks {
    fn new(legs: usize) -> Self {
        Self {
            max_actuator_force_n: Extreme::max(),
            actuator_force_by_leg_n: vec![0.0; legs],
            max_transverse_force_n: Extreme::max(),
            max_bearing_torque_nm: Extreme::max(),
            max_actuator_speed_mps: Extreme::max(),
            max_actuator_power_w: Extreme::max(),
            min_normal_force_n: Extreme::min(),
            max_normal_force_n: Extreme::max(),
            max_tangential_force_n: Extreme::max(),
            max_mu_required: Extreme::max(),
            nonpositive_normal_instants: 0,
            max_residual_moment_nm: Extreme::max(),
        }
    }

    fn add(&mut self, t: f64, kin: &Kinematics, legs: &[LegForce], f: &InstantForces) {
        for (k, (l, m)) in legs.iter().zip(&kin.legs).enumerate() {
            let i = Some(k as u32 + 1);
            let a = l.axial_n.abs();
            self.max_actuator_force_n.up(a, t, i);
            if a > self.actuator_force_by_leg_n[k] {
                self.actuator_force_by_leg_n[k] = a;
            }
            self.max_transverse_force_n.up(l.transverse_n.abs(), t, i);
            self.max_bearing_torque_nm.up(l.torque_nm.abs(), t, i);
            self.max_actuator_speed_mps.up(m.rate_mps.abs(), t, i);
            self.max_actuator_power_w.up(l.power_w.abs(), t, i);
        }
        for (j, c) in f.contacts.iter().enumerate() {
            let Some(c) = c else { continue };
            let i = Some(j as u32 + 1);
            self.min_normal_force_n.down(c.normal_n, t, i);
            self.max_normal_force_n.up(c.normal_n, t, i);
            self.max_tangential_force_n.up(c.tangential_n.abs(), t, i);
            if c.normal_n > 0.0 {
                self.max_mu_required.up(c.mu_required, t, i);
            } else {
                self.nonpositive_normal_instants += 1;
            }
        }
        self.max_residual_moment_nm
            .up(f.residual_moment_nm.abs(), t, None);
    }

    fn merge(&mut self, o: &Self) {
        self.max_actuator_force_n.merge_max(&o.max_actuator_force_n);
        for (a, b) in self
            .actuator_force_by_leg_n
            .iter_mut()
            .zip(&o.actuator_force_by_leg_n)
        {
            *a = a.max(*b);
        }
        self.max_transverse_force_n
            .merge_max(&o.max_transverse_force_n);
        self.max_bearing_torque_nm
            .merge_max(&o.max_bearing_torque_nm);
        self.max_actuator_speed_mps
            .merge_max(&o.max_actuator_speed_mps);
        self.max_actuator_power_w.merge_max(&o.max_actuator_power_w);
        self.min_normal_force_n.merge_min(&o.min_normal_force_n);
        self.max_normal_force_n.merge_max(&o.max_normal_force_n);
        self.max_tangential_force_n
            .merge_max(&o.max_tangential_force_n);
        self.max_mu_required.merge_max(&o.max_mu_required);
        self.nonpositive_normal_instants += o.nonpositive_normal_instants;
        self.max_residual_moment_nm
            .merge_max(&o.max_residual_moment_nm);
    }

    fn finalize(&mut self) {
        for e in [
            &mut self.max_actuator_force_n,
            &mut self.max_transverse_force_n,
            &mut self.max_bearing_torque_nm,
            &mut self.max_actuator_speed_mps,
            &mut self.max_actuator_power_w,
            &mut self.min_normal_force_n,
            &mut self.max_normal_force_n,
            &mut self.max_tangential_force_n,
            &mut self.max_mu_required,
            &mut self.max_residual_moment_nm,
        ] {
            e.finalize();
        }
    }
}

/// Peaks of one cycle under the chosen model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CyclePeaks {
    /// Cycle index.
    pub index: u32,
    /// Phase I.
    pub phase1: PhasePeaks,
    /// Phase II.
    pub phase2: PhasePeaks,
    /// The whole cycle.
    pub cycle: PhasePeaks,
}

/// Peaks of the whole run under the chosen model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunPeaks {
    /// Every Phase I.
    pub phase1: PhasePeaks,
    /// Every Phase II.
    pub phase2: PhasePeaks,
    /// Everything.
    pub all: PhasePeaks,
}

/// What one force model would need over the run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelNeeds {
    /// The model.
    pub model: ForceModel,
    /// Whether this is the model the checks use.
    pub chosen: bool,
    /// Largest required friction ratio over instants with n > 0 (index: contact).
    pub max_mu_required: Extreme,
    /// Least normal force [N] (index: contact).
    pub min_normal_force_n: Extreme,
    /// Largest |F_m| [N] (index: leg).
    pub max_actuator_force_n: Extreme,
    /// Whether every normal force is >= 0.
    pub normal_ok: bool,
    /// Whether the required friction stays within the available coefficient at every
    /// instant with n > 0 (lift-off is `normal_ok`'s business).
    pub friction_ok: bool,
    /// Number of evaluated contact instants with n <= 0.
    pub nonpositive_normal_instants: u32,
}

/// Everything the force analysis of one run produces.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ForceAnalysis {
    /// The settings used.
    pub config: ForceConfig,
    /// Leg mass M_r used [kg].
    pub leg_mass_kg: f64,
    /// Forces at every output sample (the rows of `forces.csv`); not serialised.
    #[serde(skip)]
    pub series: ForceSeries,
    /// Peaks per cycle and phase.
    pub cycles: Vec<CyclePeaks>,
    /// Peaks over the run.
    pub run: RunPeaks,
    /// The force checks: `normal_force`, `friction`, and `actuator_force_limit`,
    /// `actuator_speed_limit` when the limits are set.
    pub checks: Vec<Check>,
    /// What each of the three models needs (the chosen one flagged).
    pub models: Vec<ModelNeeds>,
    /// Work and energy of every cycle.
    pub energy: EnergyTable,
    /// Whether the simulated Phase II motion is consistent with the dynamics (true for
    /// massless legs; with leg mass see `run.phase2.max_residual_moment_nm`).
    pub phase2_motion_consistent: bool,
}

/// Normal-force check name.
pub const NORMAL_FORCE: &str = "normal_force";
/// Friction check name.
pub const FRICTION: &str = "friction";
/// Actuator force limit check name.
pub const ACTUATOR_FORCE_LIMIT: &str = "actuator_force_limit";
/// Actuator speed limit check name.
pub const ACTUATOR_SPEED_LIMIT: &str = "actuator_speed_limit";

fn phase_name(mode: Mode) -> &'static str {
    match mode {
        Mode::PhaseOne => "Phase I",
        Mode::PhaseTwo => "Phase II",
    }
}

/// Runs the force analysis of `sim` under `config`: forces at every sample (for
/// `forces.csv`), peaks per phase and cycle, the force checks, what every model would
/// need, and the energy table. Pure; cost is linear in the samples and cycles.
/// Simulates `model` and, when the run started, analyses its forces and appends the force
/// checks to the simulation's checks, so [`Simulation::feasible`] is the whole verdict.
pub fn simulate_with_forces(
    model: &crate::model::Model,
    params: &crate::simulation::SimulationParams,
    config: &ForceConfig,
) -> Result<(Simulation, Option<ForceAnalysis>), ParamError> {
    config.validate()?;
    let mut sim = crate::simulation::simulate(model, params)?;
    if sim.outcome.status == crate::simulation::Status::NotStarted {
        return Ok((sim, None));
    }
    let f = analyze_forces(&sim, config)?;
    sim.checks.extend(f.checks.iter().cloned());
    Ok((sim, Some(f)))
}

/// Analyses the forces of every started cycle of `sim` under `config`.
pub fn analyze_forces(sim: &Simulation, config: &ForceConfig) -> Result<ForceAnalysis, ParamError> {
    config.validate()?;
    let n = sim.model.robot.legs as usize;
    let chosen = config.model;
    let mut series = ForceSeries {
        model: chosen,
        legs: n as u32,
        samples: Vec::with_capacity(sim.samples.len()),
        leg_forces: Vec::with_capacity(sim.samples.len() * n),
    };
    let mut kin = Kinematics::new(n);
    let mut solver = ForceSolver::new(&sim.model);
    let mut legs = vec![LegForce::default(); n];
    let mut cycles: Vec<CyclePeaks> = Vec::with_capacity(sim.spans.len());
    // Per model: (min normal, max mu, max |F_m|, lifted instants).
    let mut needs = [(Extreme::min(), Extreme::max(), Extreme::max(), 0u32); 3];
    let mut where_min_normal: Option<(Mode, u32, u32)> = None;
    let mut where_max_mu: Option<(Mode, u32, u32)> = None;
    let chosen_idx = ForceModel::ALL
        .iter()
        .position(|m| *m == chosen)
        .unwrap_or(1);
    let pts = sim.params.check_points_per_mode as usize;
    let mut sample_i = 0usize;
    for (ci, span) in sim.spans.iter().enumerate() {
        let c = ci as u32;
        let mut phase_peaks = [PhasePeaks::new(n), PhasePeaks::new(n)];
        for (pi, mode, t0, t1) in [
            (0, Mode::PhaseOne, span.t1s, span.t1e),
            (1, Mode::PhaseTwo, span.t1e, span.t2e),
        ] {
            // Output samples of this mode feed forces.csv only; the checks, needs and peaks
            // are evaluated at the mode's two ends and its interior check points, so the
            // verdict does not depend on the output sample rate (as for the clearance checks).
            let mut taus_from_samples = 0usize;
            while sample_i < sim.samples.len()
                && sim.samples[sample_i].cycle == c
                && sim.samples[sample_i].mode == mode
            {
                taus_from_samples += 1;
                sample_i += 1;
            }
            let first = sample_i - taus_from_samples;
            for k in 0..(taus_from_samples + pts + 2) {
                let (tau, row) = if k < taus_from_samples {
                    (sample_local_time(sim, first + k), true)
                } else {
                    let i = k - taus_from_samples;
                    let tau = if i < pts {
                        (t1 - t0) * (i as f64 + 0.5) / pts as f64
                    } else if i == pts {
                        0.0
                    } else {
                        t1 - t0
                    };
                    (tau, false)
                };
                if !row && t1 <= t0 {
                    continue;
                }
                match (mode, row, k - taus_from_samples.min(k)) {
                    // Interior Phase II check points: uniform in beta, with the closed-form
                    // time of each angle (no inversion), as the clearance checks do.
                    (Mode::PhaseTwo, false, i) if i < pts => {
                        let p2 = &span.phase_two;
                        let (top, falling, u) = match p2.end {
                            crate::phase_two::PhaseTwoEnd::Touchdown { .. } => {
                                (p2.beta_end, false, (i as f64 + 0.5) / pts as f64)
                            }
                            crate::phase_two::PhaseTwoEnd::Stall { apex_beta, .. } => {
                                let f = (i as f64 + 0.5) / pts as f64;
                                if f < 0.5 {
                                    (apex_beta, false, 2.0 * f)
                                } else {
                                    (apex_beta, true, 2.0 - 2.0 * f)
                                }
                            }
                        };
                        let beta = p2.beta_start + (top - p2.beta_start) * u;
                        let (tau_b, st) = p2.state_at_beta(beta, falling);
                        fill_phase_two_state(sim, c, span.t1e, tau_b, &st, &mut kin);
                    }
                    _ => kinematics_at(sim, mode, c, tau, &mut kin),
                }
                if row {
                    kin.t_s = sim.samples[first + k].t_s;
                }
                let t = kin.t_s;
                solver.prepare(&kin);
                if row {
                    let f = solver.finish(&kin, chosen, &mut legs);
                    series.leg_forces.extend_from_slice(&legs);
                    series.samples.push(ForceSample {
                        t_s: t,
                        mode,
                        cycle: c,
                        contacts: f.contacts,
                        residual_moment_nm: f.residual_moment_nm,
                    });
                    continue;
                }
                for (mi, m) in ForceModel::ALL.iter().enumerate() {
                    if mi == chosen_idx {
                        continue;
                    }
                    let f = solver.finish(&kin, *m, &mut legs);
                    accumulate_needs(&mut needs[mi], t, &legs, &f);
                }
                let f = solver.finish(&kin, chosen, &mut legs);
                let (new_min, new_mu) = accumulate_needs(&mut needs[chosen_idx], t, &legs, &f);
                let nd = &needs[chosen_idx];
                if new_min {
                    where_min_normal = Some((mode, c, nd.0.index.unwrap_or(0)));
                }
                if new_mu {
                    where_max_mu = Some((mode, c, nd.1.index.unwrap_or(0)));
                }
                phase_peaks[pi].add(t, &kin, &legs, &f);
            }
        }
        let [mut p1, mut p2] = phase_peaks;
        let mut whole = p1.clone();
        whole.merge(&p2);
        p1.finalize();
        p2.finalize();
        whole.finalize();
        cycles.push(CyclePeaks {
            index: c,
            phase1: p1,
            phase2: p2,
            cycle: whole,
        });
    }
    let mut run = RunPeaks {
        phase1: PhasePeaks::new(n),
        phase2: PhasePeaks::new(n),
        all: PhasePeaks::new(n),
    };
    for cp in &cycles {
        run.phase1.merge(&cp.phase1);
        run.phase2.merge(&cp.phase2);
        run.all.merge(&cp.cycle);
    }
    run.phase1.finalize();
    run.phase2.finalize();
    run.all.finalize();

    let mu_avail = sim.model.robot.friction_coefficient;
    let models: Vec<ModelNeeds> = ForceModel::ALL
        .iter()
        .zip(needs.iter())
        .map(|(m, (nmin, mu, fm, lifted))| {
            let mut nmin = *nmin;
            let mut mu = *mu;
            let mut fm = *fm;
            nmin.finalize();
            mu.finalize();
            fm.finalize();
            ModelNeeds {
                model: *m,
                chosen: *m == chosen,
                max_mu_required: mu,
                min_normal_force_n: nmin,
                max_actuator_force_n: fm,
                normal_ok: nmin.time_s.is_none() || nmin.value >= 0.0,
                friction_ok: mu.value <= mu_avail,
                nonpositive_normal_instants: *lifted,
            }
        })
        .collect();

    let mut checks = Vec::new();
    if !sim.spans.is_empty() {
        let nd = &models[chosen_idx];
        let lifted = needs[chosen_idx].3;
        let e = nd.min_normal_force_n;
        let loc = |w: Option<(Mode, u32, u32)>| match w {
            Some((mode, c, j)) => format!("contact {j} in {} of cycle {c}", phase_name(mode)),
            None => "no contact".to_string(),
        };
        checks.push(Check {
            name: NORMAL_FORCE.into(),
            ok: nd.normal_ok,
            margin: e.value,
            unit: "N".into(),
            detail: format!(
                "least normal force {:.6} N at {} at t = {:.6} s ({} model); must be >= 0, else the leg lifts off (Phase I) or the robot hops (Phase II)",
                e.value,
                loc(where_min_normal),
                e.time_s.unwrap_or(0.0),
                chosen
            ),
            worst_time_s: e.time_s,
        });
        let mu = nd.max_mu_required;
        let extra = if lifted > 0 {
            format!(
                "; {lifted} evaluated contact instants with normal force <= 0 are excluded (see normal_force)"
            )
        } else {
            String::new()
        };
        checks.push(Check {
            name: FRICTION.into(),
            ok: nd.friction_ok,
            margin: mu_avail - mu.value,
            unit: "ratio".into(),
            detail: format!(
                "largest required friction ratio {:.6} at {} at t = {:.6} s ({} model) must be <= available {mu_avail}{extra}",
                mu.value,
                loc(where_max_mu),
                mu.time_s.unwrap_or(0.0),
                chosen
            ),
            worst_time_s: mu.time_s,
        });
        if let Some(limit) = config.max_actuator_force_n {
            let e = run.all.max_actuator_force_n;
            checks.push(Check {
                name: ACTUATOR_FORCE_LIMIT.into(),
                ok: e.value <= limit,
                margin: limit - e.value,
                unit: "N".into(),
                detail: format!(
                    "largest actuator force |F_m| = {:.6} N (leg {}) at t = {:.6} s ({} model) must be <= {limit} N",
                    e.value,
                    e.index.unwrap_or(0),
                    e.time_s.unwrap_or(0.0),
                    chosen
                ),
                worst_time_s: e.time_s,
            });
        }
        if let Some(limit) = config.max_actuator_speed_mps {
            let e = run.all.max_actuator_speed_mps;
            checks.push(Check {
                name: ACTUATOR_SPEED_LIMIT.into(),
                ok: e.value <= limit,
                margin: limit - e.value,
                unit: "m/s".into(),
                detail: format!(
                    "largest actuator speed |p-dot| = {:.6} m/s (leg {}) at t = {:.6} s must be <= {limit} m/s",
                    e.value,
                    e.index.unwrap_or(0),
                    e.time_s.unwrap_or(0.0)
                ),
                worst_time_s: e.time_s,
            });
        }
    }
    let energy = energy::energy_table(sim, chosen);
    Ok(ForceAnalysis {
        config: config.clone(),
        leg_mass_kg: sim.model.robot.leg_mass_kg,
        series,
        cycles,
        run,
        checks,
        models,
        energy,
        phase2_motion_consistent: sim.model.robot.leg_mass_kg == 0.0,
    })
}

/// Folds one instant into (min normal, max mu, max |F_m|, lifted count); returns whether
/// the min normal and the max mu moved.
fn accumulate_needs(
    acc: &mut (Extreme, Extreme, Extreme, u32),
    t: f64,
    legs: &[LegForce],
    f: &InstantForces,
) -> (bool, bool) {
    let (mut new_min, mut new_mu) = (false, false);
    for (j, c) in f.contacts.iter().enumerate() {
        let Some(c) = c else { continue };
        let i = Some(j as u32 + 1);
        new_min |= acc.0.down(c.normal_n, t, i);
        if c.normal_n > 0.0 {
            new_mu |= acc.1.up(c.mu_required, t, i);
        } else {
            acc.3 += 1;
        }
    }
    for (k, l) in legs.iter().enumerate() {
        acc.2.up(l.axial_n.abs(), t, Some(k as u32 + 1));
    }
    (new_min, new_mu)
}
