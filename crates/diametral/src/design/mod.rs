//! Design tools on top of the pipeline: the config and its one key table ([`keys`]), design
//! sweeps ([`sweep`]), the paper's Schemes 1 and 2, the actuation limits and the periodic
//! (jump-free) gait, and the smallest single change that passes a failed static check
//! ([`suggest`]).

pub mod keys;
pub mod limits;
pub mod optimize;
pub mod periodic;
pub mod schemes;
pub mod suggest;
pub mod sweep;

pub use schemes::{
    Scheme, SchemeOptimum, SchemeSolution, departures, minimise_numerically, scheme1, scheme2,
    solve,
};
