//! The impact model of the transitions and the core's mass properties (what the reset maps
//! of `crate::motion::transition` need).

use serde::{Deserialize, Serialize};

use crate::math::vec2::Vec2;

/// Impact model of both transitions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ImpactModel {
    /// Eq. (4): the centre's speed is multiplied by cos(theta0 + phi - 90) at each
    /// transition, whatever the core's inertia; the spin follows from the new mode.
    #[default]
    Paper,
    /// Plastic impact of the rigid core with its inertia I_c (projection in the
    /// kinetic-energy metric); equals `paper` when I_c = 0.
    RigidBody,
}

impl ImpactModel {
    /// Snake-case name, as serialised (`paper`, `rigid_body`).
    pub fn name(self) -> &'static str {
        match self {
            ImpactModel::Paper => "paper",
            ImpactModel::RigidBody => "rigid_body",
        }
    }
}

/// Mass properties the impacts need.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassProperties {
    /// Core mass M_d [kg].
    pub mass_kg: f64,
    /// Core inertia I_c about C [kg m^2].
    pub inertia_kgm2: f64,
}

impl MassProperties {
    /// Kinetic energy of a core moving with centre velocity `v` and spin `omega` [J].
    pub fn kinetic_energy(&self, v: Vec2, omega: f64) -> f64 {
        0.5 * self.mass_kg * v.norm2() + 0.5 * self.inertia_kgm2 * omega * omega
    }
}
