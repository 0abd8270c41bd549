//! The static model: robot, gait and everything derived from them before any simulation
//! (MuJoCo's "model", as opposed to the simulated data in [`crate::motion::run`]).

use crate::error::ParamError;
use crate::model::gait::Gait;
use crate::model::impact::MassProperties;
use crate::model::robot::Robot;
use crate::motion::geometry::Geometry;
use crate::motion::phase_one::PhaseOne;
use crate::motion::phase_two::PhaseTwo;

/// Robot, gait and derived constants of one design.
#[derive(Debug, Clone)]
pub struct Model {
    /// The robot.
    pub robot: Robot,
    /// The gait.
    pub gait: Gait,
    /// Closed-form geometry.
    pub geometry: Geometry,
    /// The Phase I mode (identical in every cycle).
    pub phase_one: PhaseOne,
    /// Core mass properties.
    pub mass: MassProperties,
}

impl Model {
    /// Validates `robot` and `gait`, derives the geometry and binds the Phase I profile
    /// from r_{1,0} to the largest extension (failing if it never gets there).
    pub fn new(robot: &Robot, gait: &Gait) -> Result<Self, ParamError> {
        let geometry = Geometry::new(robot, gait)?;
        let profile = gait.profile.bind(gait.r10_m, geometry.max_extension_m)?;
        Ok(Self {
            robot: robot.clone(),
            gait: gait.clone(),
            geometry,
            phase_one: PhaseOne::new(geometry, profile, robot.core_radius_m),
            mass: MassProperties {
                mass_kg: robot.core_mass_kg,
                inertia_kgm2: robot.core_inertia(),
            },
        })
    }

    /// Phase II inertia about the pivot, I_c + M_d (r + r_{1,0})^2 (Eq. 19) [kg m^2].
    pub fn pivot_inertia(&self) -> f64 {
        let rho = self.geometry.pivot_radius_m;
        self.mass.inertia_kgm2 + self.mass.mass_kg * rho * rho
    }

    /// Solves Phase II from the post-braking rate `beta_rate` [rad/s] (Eq. 19).
    pub fn phase_two(&self, beta_rate: f64) -> PhaseTwo {
        PhaseTwo::new(
            self.geometry.pivot_radius_m,
            self.mass.mass_kg,
            self.pivot_inertia(),
            self.robot.gravity_mps2,
            self.geometry.theta0_rad,
            beta_rate,
        )
    }

    /// The least beta-dot after braking for which Phase II reaches its touchdown:
    /// 1/2 J beta-dot^2 >= M_d g rho (1 - sin theta0) (the corrected Eq. 5) [rad/s].
    pub fn required_beta_rate(&self) -> f64 {
        let rho = self.geometry.pivot_radius_m;
        let w = self.mass.mass_kg
            * self.robot.gravity_mps2
            * rho
            * (1.0 - self.geometry.theta0_rad.sin());
        (2.0 * w / self.pivot_inertia()).sqrt()
    }

    /// Sum of the protrusions of a leg's two ends, L - 2r [m].
    pub fn leg_travel_m(&self) -> f64 {
        self.robot.leg_travel_m()
    }
}
