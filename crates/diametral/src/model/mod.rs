//! The static model of one design: the robot, the gait (with its Phase I actuation profile
//! and impact model) and the [`Model`] that binds them with the derived constants.

pub mod gait;
pub mod impact;
pub mod profile;
pub mod robot;
pub mod spline;
pub mod static_model;

pub use static_model::Model;
