//! Small mathematics: plane vectors, Carlson's elliptic integral R_F, one-dimensional
//! minimisation (Brent's method) and band matrices.

pub mod band;
pub mod elliptic;
pub mod minimize;
pub mod poly;
pub mod vec2;
