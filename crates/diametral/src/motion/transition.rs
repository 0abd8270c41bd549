//! Reset maps of the hybrid system: braking (Phase I to II) and touchdown (Phase II to I).
//!
//! Both are perfectly plastic impacts. The state is q = (C_z, C_y, psi) with the kinetic-energy
//! metric M = diag(M_d, M_d, I_c) (massless legs). Each new mode allows a single direction of
//! motion J = dq/ds; the post-impact rate is the M-orthogonal projection
//!
//! s-dot+ = J^T M q-dot- / (J^T M J),
//!
//! i.e. the constraint impulses do no work on the allowed motion. For braking the new mode is
//! rigid rotation about Q, so this is conservation of angular momentum about Q. With I_c = 0
//! it keeps only the component of v_C along the new path, which is Eq. (4): the angle between
//! the Phase I circle's tangent and the normal to QC is 90 - beta0 = theta0 + phi - 90 deg,
//! so v+ = cos(theta0 + phi - 90) v- (cos(theta0 - 30) for N = 3).

use serde::{Deserialize, Serialize};

use crate::math::vec2::Vec2;
pub use crate::model::impact::{ImpactModel, MassProperties};
use crate::motion::phase_one::{PhaseOne, PhaseOneState};

/// The result of one impact.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Impact {
    /// Speed of C just before [m/s].
    pub speed_before_mps: f64,
    /// Speed of C just after [m/s].
    pub speed_after_mps: f64,
    /// Rate of the new mode's coordinate just after (beta-dot for braking, theta-dot for
    /// touchdown) [rad/s].
    pub rate_after: f64,
    /// Kinetic energy just before [J].
    pub kinetic_before_j: f64,
    /// Kinetic energy just after [J].
    pub kinetic_after_j: f64,
}

impl Impact {
    /// Kinetic energy lost in the impact [J].
    pub fn loss_j(&self) -> f64 {
        self.kinetic_before_j - self.kinetic_after_j
    }
}

/// Braking: both contact legs lock, the rear end lifts off and the robot starts to rotate
/// rigidly about Q. `end` is the Phase I state at its end (C relative to P).
pub fn braking(
    model: ImpactModel,
    phase: &PhaseOne,
    end: &PhaseOneState,
    mass: MassProperties,
) -> Impact {
    let g = &phase.geometry;
    let q = Vec2::new(g.step_length_m, 0.0);
    let r_qc = end.center - q;
    let rho2 = r_qc.norm2();
    let omega = end.theta_rate;
    let speed_before = end.velocity.norm();
    let beta_rate = match model {
        ImpactModel::Paper => g.velocity_factor * speed_before / rho2.sqrt(),
        ImpactModel::RigidBody => {
            let h_q = mass.inertia_kgm2 * omega + mass.mass_kg * r_qc.cross(end.velocity);
            // core spin is -beta-dot in Phase II
            -h_q / (mass.inertia_kgm2 + mass.mass_kg * rho2)
        }
    };
    let speed_after = beta_rate.abs() * rho2.sqrt();
    Impact {
        speed_before_mps: speed_before,
        speed_after_mps: speed_after,
        rate_after: beta_rate,
        kinetic_before_j: mass.kinetic_energy(end.velocity, omega),
        kinetic_after_j: 0.5 * (mass.inertia_kgm2 + mass.mass_kg * rho2) * beta_rate * beta_rate,
    }
}

/// Touchdown: the next end lands at beta = 180 - theta0 and the robot enters the next
/// Phase I at theta = theta0, with the old pivot as its rear contact.
pub fn touchdown(
    model: ImpactModel,
    next: &PhaseOne,
    beta_rate_before: f64,
    mass: MassProperties,
) -> Impact {
    let g = &next.geometry;
    let theta0 = g.theta0_rad;
    let rho = g.pivot_radius_m;
    // Just before: C rotates about the old pivot (the new P), C - P = rho (cos, sin)(theta0).
    let r_pc = Vec2::polar(theta0) * rho;
    let omega_before = -beta_rate_before;
    let v_before = r_pc.perp() * omega_before;
    let j_c = next.center_tangent(theta0);
    let theta_rate = match model {
        ImpactModel::Paper => -g.velocity_factor * v_before.norm() / j_c.norm(),
        ImpactModel::RigidBody => {
            (mass.mass_kg * j_c.dot(v_before) + mass.inertia_kgm2 * omega_before)
                / (mass.mass_kg * j_c.norm2() + mass.inertia_kgm2)
        }
    };
    let v_after = j_c * theta_rate;
    Impact {
        speed_before_mps: v_before.norm(),
        speed_after_mps: v_after.norm(),
        rate_after: theta_rate,
        kinetic_before_j: mass.kinetic_energy(v_before, omega_before),
        kinetic_after_j: mass.kinetic_energy(v_after, theta_rate),
    }
}
