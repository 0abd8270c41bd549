//! The inverse-dynamics solver: bearing, actuator and ground forces at one instant.

use serde::{Deserialize, Serialize};

use super::config::ForceModel;
use super::kinematics::{ContactPoint, Kinematics};
use crate::math::vec2::Vec2;
use crate::model::Model;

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
    pub(crate) fn new(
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

/// The loads of one contact that the force checks read ([`ForceSolver::contact_loads`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactLoad {
    /// Ground force along +y [N] (`ContactForce::normal_n`).
    pub normal_n: f64,
    /// |t| / n, or +inf when n <= 0 (`ContactForce::mu_required`).
    pub mu_required: f64,
    /// |F_m| of the contact leg [N] (|`LegForce::axial_n`|).
    pub axial_abs_n: f64,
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
    /// (cos, sin)(k phi) for each leg k: leg k's axis is the first leg's rotated by it.
    leg_turn: Vec<Vec2>,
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
            leg_turn: (0..robot.legs)
                .map(|k| Vec2::polar(f64::from(k) * model.geometry.phi_rad))
                .collect(),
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
                self.scratch[c.leg].u = self.axis(kin, c.leg);
            }
        } else {
            // With leg mass one sine and cosine per instant: leg k's axis is leg 0's turned
            // by k phi. With M_r = 0 (`with_leg_dynamics`) the massless branch's axes, bit
            // for bit (tests/forces.rs; the outputs' rounding-level transverse forces and
            // couples, whose instants are arbitrary, stay as they were).
            let u0 = Vec2::polar(kin.angle_rad);
            let turned = self.mr > 0.0;
            let phi = self.phi;
            for (k, ((s, lm), &turn)) in self
                .scratch
                .iter_mut()
                .zip(&kin.legs)
                .zip(&self.leg_turn)
                .enumerate()
            {
                s.u = if turned {
                    u0.rotated(turn)
                } else {
                    Vec2::polar(kin.angle_rad + k as f64 * phi)
                };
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

    /// The axis u_k of leg `k` at `kin` (the module docs' psi + k phi).
    fn axis(&self, kin: &Kinematics, k: usize) -> Vec2 {
        Vec2::polar(kin.angle_rad + k as f64 * self.phi)
    }

    fn contact_dir(&self, c: &ContactPoint) -> Vec2 {
        let u = self.scratch[c.leg].u;
        if c.reference_end { u } else { -u }
    }

    /// What the force checks read at an instant of massless legs, per contact (0 rear, 1
    /// front / pivot; `None` where absent): [`ForceSolver::solve`]'s `normal_n`,
    /// `mu_required` and the contact leg's |`axial_n`|, without the free legs, the couples,
    /// the transverse forces and the powers, and with the contact legs' axes from their
    /// levers ([`ContactPoint::leg_axis`]: no trigonometry; equal to the trigonometric
    /// axes of `solve` to ~1e-15, tests/contact_axes.rs). `kin` needs only its
    /// accelerations and contacts (the lean fills). Massless legs only (M_r = 0, not
    /// [`ForceSolver::with_leg_dynamics`]).
    pub fn contact_loads(
        &mut self,
        kin: &Kinematics,
        model: ForceModel,
    ) -> [Option<ContactLoad>; 2] {
        debug_assert!(self.skip_massless, "contact_loads is for massless legs");
        // `prepare`'s massless branch: no free leg and no leg-mass term.
        self.f_b = (kin.acceleration - self.gravity) * self.md;
        self.m_b = self.ic * kin.spin_accel;
        self.m_contact = [Vec2::default(); 2];
        for c in kin.contacts.iter().flatten() {
            self.scratch[c.leg].u = c.leg_axis();
        }
        let b = match kin.contacts {
            [Some(p), Some(q)] => self.two_contacts(model, &p, &q),
            [None, Some(_)] => [Vec2::default(), self.f_b],
            _ => [Vec2::default(); 2],
        };
        let mut out = [None, None];
        for (j, o) in out.iter_mut().enumerate() {
            let Some(c) = kin.contacts[j] else { continue };
            let bj = b[j];
            let g = bj + self.m_contact[j];
            let (t, n) = (g.z + 0.0, g.y + 0.0);
            *o = Some(ContactLoad {
                normal_n: n,
                mu_required: if n > 0.0 { t.abs() / n } else { f64::INFINITY },
                axial_abs_n: (-bj.dot(self.scratch[c.leg].u) + 0.0).abs(),
            });
        }
        out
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
