//! The static description of the robot: a circular core with N equispaced diametral legs.
//!
//! Each diametral leg has two ends, so the robot has 2N ends spaced 180/N degrees apart.
//! Ends are numbered 1..=2N counter-clockwise; end k and end k+N belong to leg k, and their
//! protrusions beyond the core surface always sum to `L - 2r`.

use serde::{Deserialize, Serialize};

use crate::error::{ParamError, non_negative, positive};

/// Robot parameters (the "model" in MuJoCo's sense: nothing here changes during a run).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Robot {
    /// Core radius r [m]. Default 0.15.
    pub core_radius_m: f64,
    /// Number of diametral legs N (>= 2). Default 3.
    pub legs: u32,
    /// Total length L of each leg [m], >= 2r. Default 0.6.
    pub leg_length_m: f64,
    /// Core mass M_d [kg]. Default 5.
    pub core_mass_kg: f64,
    /// Core moment of inertia I_c about its centre C [kg m^2]; `None` means 1/2 M_d r^2
    /// (a uniform disc). Default `None`.
    pub core_inertia_kgm2: Option<f64>,
    /// Gravitational acceleration g [m/s^2]. Default 9.81.
    pub gravity_mps2: f64,
    /// Least protrusion of any leg end beyond the core surface [m]. Default 0.
    pub min_protrusion_m: f64,
    /// Available Coulomb friction coefficient at the ground contacts (used by the force
    /// checks). Default 0.8.
    pub friction_coefficient: f64,
    /// Mass M_r of each leg [kg] (uniform rod). Default 0 (the paper's massless legs).
    pub leg_mass_kg: f64,
}

impl Default for Robot {
    fn default() -> Self {
        Self {
            core_radius_m: 0.15,
            legs: 3,
            leg_length_m: 0.6,
            core_mass_kg: 5.0,
            core_inertia_kgm2: None,
            gravity_mps2: 9.81,
            min_protrusion_m: 0.0,
            friction_coefficient: 0.8,
            leg_mass_kg: 0.0,
        }
    }
}

impl Robot {
    /// Core inertia I_c about C [kg m^2], with the uniform-disc default.
    pub fn core_inertia(&self) -> f64 {
        self.core_inertia_kgm2
            .unwrap_or(0.5 * self.core_mass_kg * self.core_radius_m * self.core_radius_m)
    }

    /// Angle between neighbouring leg ends, phi = pi / N [rad].
    pub fn end_spacing_rad(&self) -> f64 {
        std::f64::consts::PI / f64::from(self.legs)
    }

    /// Number of leg ends, 2N.
    pub fn ends(&self) -> usize {
        2 * self.legs as usize
    }

    /// Sum of the protrusions of the two ends of one leg, L - 2r [m].
    pub fn leg_travel_m(&self) -> f64 {
        self.leg_length_m - 2.0 * self.core_radius_m
    }

    /// Largest protrusion any end may have, L - 2r - least protrusion [m].
    pub fn max_protrusion_m(&self) -> f64 {
        self.leg_travel_m() - self.min_protrusion_m
    }

    /// Validates every field, naming the first offending one.
    pub fn validate(&self) -> Result<(), ParamError> {
        positive("robot.core_radius_m", self.core_radius_m)?;
        if self.legs < 2 {
            return Err(ParamError::new(
                "robot.legs",
                self.legs,
                "must be an integer >= 2",
            ));
        }
        if self.legs > 1000 {
            return Err(ParamError::new("robot.legs", self.legs, "must be <= 1000"));
        }
        positive("robot.leg_length_m", self.leg_length_m)?;
        if self.leg_length_m < 2.0 * self.core_radius_m {
            return Err(ParamError::new(
                "robot.leg_length_m",
                self.leg_length_m,
                format!(
                    "must be >= 2 * robot.core_radius_m = {} (a leg spans the core)",
                    2.0 * self.core_radius_m
                ),
            ));
        }
        positive("robot.core_mass_kg", self.core_mass_kg)?;
        if let Some(i) = self.core_inertia_kgm2 {
            non_negative("robot.core_inertia_kgm2", i)?;
        }
        positive("robot.gravity_mps2", self.gravity_mps2)?;
        non_negative("robot.min_protrusion_m", self.min_protrusion_m)?;
        if 2.0 * self.min_protrusion_m > self.leg_travel_m() {
            return Err(ParamError::new(
                "robot.min_protrusion_m",
                self.min_protrusion_m,
                format!(
                    "must be <= (robot.leg_length_m - 2 * robot.core_radius_m) / 2 = {}",
                    0.5 * self.leg_travel_m()
                ),
            ));
        }
        non_negative("robot.friction_coefficient", self.friction_coefficient)?;
        non_negative("robot.leg_mass_kg", self.leg_mass_kg)?;
        Ok(())
    }
}
