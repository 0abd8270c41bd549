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

pub mod analysis;
pub mod config;
pub mod kinematics;
pub mod peaks;
pub mod pivot;
pub mod refine;
pub mod series;
pub mod solver;

pub use analysis::*;
pub use config::*;
pub use kinematics::*;
pub use peaks::*;
pub use series::*;
pub use solver::*;
