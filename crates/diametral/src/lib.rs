//! `diametral`: kinematics, dynamics and gait design of circular robots with N equispaced
//! diametral legs that translate along their axes, after "Locomotion of circular robots with
//! diametrically translating legs" (equation numbers below refer to that paper).
//!
//! The static description ([`Robot`], [`Gait`], [`Geometry`], [`Model`]) is kept apart from
//! the simulated data ([`Simulation`]). The hybrid system has two modes, [`PhaseOne`] and
//! [`PhaseTwo`], and two reset maps, [`braking`] and [`touchdown`].
#![warn(missing_docs)]

pub mod checks;
pub mod design;
pub mod elliptic;
pub mod energy;
pub mod error;
pub mod evaluate;
pub mod forces;
pub mod gait;
pub mod geometry;
pub mod impulses;
pub mod limits;
pub mod model;
pub mod periodic;
pub mod phase_one;
pub mod phase_two;
pub mod profile;
pub mod robot;
pub mod schedule;
pub mod simulation;
pub mod transition;
pub mod vec2;

pub use checks::Check;
pub use energy::{CycleEnergy, EnergyState, EnergyTable};
pub use error::ParamError;
pub use evaluate::{DesignSummary, evaluate_design};
pub use forces::{
    ForceAnalysis, ForceConfig, ForceModel, ForceSeries, analyze_forces, force_series,
};
pub use gait::{Gait, theta0_range_deg};
pub use geometry::Geometry;
pub use model::Model;
pub use phase_one::{PhaseOne, PhaseOneState};
pub use phase_two::{PhaseTwo, PhaseTwoEnd, PhaseTwoState};
pub use profile::Profile;
pub use robot::Robot;
pub use schedule::LegSchedule;
pub use simulation::{Simulation, SimulationParams, Status, simulate};
pub use transition::{ImpactModel, braking, touchdown};
pub use vec2::Vec2;
