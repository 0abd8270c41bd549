//! The analysis of a solved motion: the feasibility checks, the inverse dynamics (forces and
//! force checks), the contact impulses of the transitions and the work and energy of every
//! cycle.

pub mod apex;
pub mod boundary;
pub mod check_kind;
pub mod checks;
pub mod energy;
pub mod forces;
pub mod impulses;
