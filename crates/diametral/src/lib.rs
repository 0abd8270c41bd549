//! `diametral`: kinematics, dynamics and gait design of circular robots with N equispaced
//! diametral legs that translate along their axes, after "Locomotion of circular robots with
//! diametrically translating legs" (equation numbers below refer to that paper).
//!
//! The library is layered; each layer uses only the layers below it:
//!
//! * [`math`]: plane vectors, Carlson's elliptic integral.
//! * [`model`]: the static description of a design ([`Robot`], [`Gait`], [`Profile`],
//!   [`ImpactModel`], [`Model`]).
//! * [`motion`]: the closed-form [`Geometry`], the two modes [`PhaseOne`] and [`PhaseTwo`],
//!   the two reset maps [`braking`] and [`touchdown`], the leg schedule and the hybrid run
//!   ([`motion::run::Motion`]).
//! * [`analysis`]: the checks, the inverse dynamics and force checks, the transition
//!   impulses, the energy table.
//! * [`pipeline`]: the one run ([`simulate`], [`simulate_with_forces`]) and its summary-only
//!   form ([`evaluate_design`]), and the size of a run before it runs ([`budget`]).
//! * [`design`]: the config and its one key table ([`keys`]), design sweeps ([`sweep`]),
//!   Schemes 1 and 2, actuation limits, periodic gaits, the gait optimiser.
//!
//! The modules of the former flat layout (`diametral::forces`, `diametral::simulation`, ...)
//! remain as re-exports of their new places.
#![warn(missing_docs)]

pub mod analysis;
pub mod design;
pub mod error;
pub mod math;
pub mod model;
pub mod motion;
pub mod pipeline;

// The former flat module paths.
pub use analysis::{checks, energy, impulses};
pub use design::{keys, limits, optimize, periodic, sweep};
pub use math::{elliptic, vec2};
pub use model::{gait, profile, robot, spline};
pub use motion::{geometry, phase_one, phase_two, schedule, transition};
pub use pipeline::{budget, evaluate};

/// Inverse dynamics (former path: now [`analysis::forces`], with
/// [`pipeline::simulate::simulate_with_forces`]).
pub mod forces {
    pub use crate::analysis::forces::*;
    pub use crate::pipeline::simulate::simulate_with_forces;
}

/// The hybrid run and its records (former path: now [`motion::run`], with the checked
/// [`pipeline::simulate::Simulation`]).
pub mod simulation {
    pub use crate::motion::run::*;
    pub use crate::pipeline::simulate::{Simulation, simulate};
}

pub use analysis::check_kind::{Check, CheckKind, CheckValue};
pub use analysis::energy::{CycleEnergy, EnergyState, EnergyTable};
pub use analysis::forces::{
    ForceAnalysis, ForceConfig, ForceModel, ForceSeries, analyze_forces, force_series,
};
pub use error::ParamError;
pub use evaluate::{DesignSummary, evaluate_design};
pub use math::vec2::Vec2;
pub use model::Model;
pub use model::gait::{Gait, theta0_range_deg};
pub use model::impact::ImpactModel;
pub use model::profile::Profile;
pub use model::robot::Robot;
pub use motion::geometry::Geometry;
pub use motion::phase_one::{PhaseOne, PhaseOneState};
pub use motion::phase_two::{PhaseTwo, PhaseTwoEnd, PhaseTwoState};
pub use motion::run::{Motion, SimulationParams, Status};
pub use motion::schedule::LegSchedule;
pub use motion::transition::{braking, touchdown};
pub use pipeline::evaluate::{RunOptions, Verdict, Workspace, evaluate_design_with, evaluate_run};
pub use pipeline::simulate::{Simulation, run, simulate, simulate_with_forces};
