//! Small mathematics: plane vectors and Carlson's elliptic integral R_F.

pub mod elliptic;
pub mod vec2;
