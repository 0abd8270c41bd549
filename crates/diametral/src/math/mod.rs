//! Small mathematics: plane vectors, Carlson's elliptic integral R_F, one-dimensional
//! minimisation (Brent's method) and band matrices.

pub mod band;
pub mod elliptic;
#[cfg(test)]
pub(crate) mod lcg;
pub mod minimize;
pub mod poly;
pub mod vec2;
