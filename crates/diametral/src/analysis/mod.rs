//! The analysis of a solved motion: the feasibility checks, the inverse dynamics (forces and
//! force checks) and the work and energy of every cycle.

pub mod check_kind;
pub mod checks;
pub mod energy;
pub mod forces;
