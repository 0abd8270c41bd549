//! The motion: the closed-form geometry, the two modes (Phase I, Phase II), the two reset
//! maps (braking, touchdown), the leg schedule and the hybrid run over K cycles.

pub mod geometry;
pub mod phase_one;
pub mod phase_two;
pub mod run;
pub mod schedule;
pub mod transition;
