//! The vehicle: parameters, presets, rotor map, frames, equations of motion
//! and the near-hover linear model.

pub mod dynamics;
pub mod frames;
pub mod linear;
pub mod params;
pub mod presets;
pub mod rotor;

pub use dynamics::{AttitudeForm, Command, Model, State};
pub use params::{Layout, Params, PwmLine};
