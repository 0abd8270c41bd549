//! The motion: the closed-form geometry, the two modes (Phase I, Phase II), the two reset
//! maps (braking, touchdown), the leg schedule and the hybrid run over K cycles.

pub mod body;
pub mod geometry;
pub mod impact_legs;
pub mod phase_one;
pub mod phase_two;
pub mod phase_two_legs;
pub mod phase_two_taylor;
pub mod run;
pub mod run_legs;
pub mod schedule;
pub mod transition;
