//! The force model choice and the `[forces]` settings.

use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

use crate::error::{ParamError, positive};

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
