//! Design tools on top of the pipeline: the paper's Schemes 1 and 2, the actuation limits and
//! the periodic (jump-free) gait, and the gait optimiser.

pub mod limits;
pub mod optimize;
pub mod periodic;
pub mod schemes;

pub use schemes::{SchemeOptimum, departures, scheme1, scheme2};
