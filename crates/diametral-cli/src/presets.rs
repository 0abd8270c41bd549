//! Built-in configs: the paper's two simulations and two variants.
//!
//! The paper's simulations use r_{1,0} = 0.15 m, r = 0.15 m, M_d = 5 kg, L = 0.6 m, N = 3,
//! massless legs, g = 9.81 m/s^2 and a constant extension rate of 0.25 m/s. The paper writes
//! I_c = M_d r^2 but prints I_c = 0.0562 kg m^2, which is 1/2 M_d r^2 (a uniform disc); the
//! presets use the printed number.

use diametral::forces::{ForceConfig, ForceModel};
use diametral::{Gait, ImpactModel, Profile, Robot, SimulationParams};

use crate::error::InputError;
use diametral::keys::Config;

/// The preset `simulate` runs when given no config.
pub const DEFAULT_PRESET: &str = "paper-sim1";

/// The paper's printed core inertia [kg m^2] (= 1/2 M_d r^2 for M_d = 5 kg, r = 0.15 m).
pub const PAPER_CORE_INERTIA_KGM2: f64 = 0.0562;

/// Note on the paper's inertia, repeated in descriptions and `show-config` output.
pub const INERTIA_NOTE: &str = "I_c = 0.0562 kg m^2 as printed in the paper (= 1/2 M_d r^2; \
                                the paper's text writes I_c = M_d r^2)";

/// A named built-in config.
#[derive(Debug, Clone, Copy)]
pub struct Preset {
    /// Name given to `--preset`.
    pub name: &'static str,
    /// One-line description.
    pub description: &'static str,
    build: fn() -> Config,
}

impl Preset {
    /// The preset's full config.
    pub fn config(&self) -> Config {
        (self.build)()
    }
}

/// Every preset, in listing order.
pub const PRESETS: &[Preset] = &[
    Preset {
        name: "paper-sim1",
        description: "The paper's simulation 1: N = 3, theta0 = 70 deg, r10 = 0.15 m, constant rate 0.25 m/s, \
                      paper impacts, particle forces, I_c = 0.0562 kg m^2 as printed (= 1/2 M_d r^2; the text says M_d r^2)",
        build: paper_sim1,
    },
    Preset {
        name: "paper-sim2",
        description: "The paper's simulation 2: as paper-sim1 with theta0 = 80 deg",
        build: paper_sim2,
    },
    Preset {
        name: "rigid-sim1",
        description: "paper-sim1 with rigid-body impacts (plastic impact of the core with inertia I_c)",
        build: rigid_sim1,
    },
    Preset {
        name: "four-legs",
        description: "Four legs: as paper-sim1 with N = 4 and theta0 = 75 deg",
        build: four_legs,
    },
];

/// The preset called `name`, or an input error listing the available ones.
pub fn find(name: &str) -> Result<&'static Preset, InputError> {
    PRESETS.iter().find(|p| p.name == name).ok_or_else(|| {
        let names: Vec<_> = PRESETS.iter().map(|p| p.name).collect();
        InputError::new(format!(
            "unknown preset `{name}`: available presets are {}",
            names.join(", ")
        ))
    })
}

/// The paper's simulation 1 (theta0 = 70 deg).
fn paper_sim1() -> Config {
    Config {
        robot: Robot {
            core_radius_m: 0.15,
            legs: 3,
            leg_length_m: 0.6,
            core_mass_kg: 5.0,
            core_inertia_kgm2: Some(PAPER_CORE_INERTIA_KGM2),
            gravity_mps2: 9.81,
            min_protrusion_m: 0.0,
            friction_coefficient: 0.8,
            leg_mass_kg: 0.0,
        },
        gait: Gait {
            theta0_deg: 70.0,
            r10_m: 0.15,
            profile: Profile::ConstantRate { rate_mps: 0.25 },
            impact_model: ImpactModel::Paper,
        },
        simulation: SimulationParams {
            cycles: 3,
            sample_rate_hz: 1000.0,
            check_points_per_mode: 64,
        },
        // The paper computes its Fig. 8 forces with the core as a particle.
        forces: ForceConfig {
            model: ForceModel::Particle,
            ..ForceConfig::default()
        },
    }
}

/// The paper's simulation 2 (theta0 = 80 deg).
fn paper_sim2() -> Config {
    let mut c = paper_sim1();
    c.gait.theta0_deg = 80.0;
    c
}

/// paper-sim1 with rigid-body impacts.
fn rigid_sim1() -> Config {
    let mut c = paper_sim1();
    c.gait.impact_model = ImpactModel::RigidBody;
    c.forces.model = ForceModel::MinNorm;
    c
}

/// Four legs, theta0 = 75 deg.
fn four_legs() -> Config {
    let mut c = paper_sim1();
    c.robot.legs = 4;
    c.gait.theta0_deg = 75.0;
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_and_found() {
        for (i, p) in PRESETS.iter().enumerate() {
            assert!(PRESETS[..i].iter().all(|q| q.name != p.name));
            assert_eq!(find(p.name).unwrap().name, p.name);
        }
        assert!(find(DEFAULT_PRESET).is_ok());
        let e = find("paper-sim3").unwrap_err();
        assert!(e.message().contains("paper-sim1, paper-sim2"), "{e}");
    }

    #[test]
    fn presets_are_valid_models() {
        for p in PRESETS {
            let c = p.config();
            diametral::Model::new(&c.robot, &c.gait).unwrap();
            c.simulation.validate().unwrap();
        }
    }

    #[test]
    fn printed_inertia_is_half_mr2() {
        let c = paper_sim1();
        let half = 0.5 * c.robot.core_mass_kg * c.robot.core_radius_m.powi(2);
        assert!((half - PAPER_CORE_INERTIA_KGM2).abs() < 1e-4);
    }
}
