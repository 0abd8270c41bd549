//! Small mathematics: plane vectors, Carlson's elliptic integral R_F and one-dimensional
//! minimisation (Brent's method).

pub mod elliptic;
pub mod minimize;
pub mod poly;
pub mod vec2;
