//! Flight control, the room and scripted scenarios (issue 3): what
//! `quadlab fly` and the page's flight run on.
//!
//! - [`mixer`]: rotor speeds from (T, τx, τy, τz) by inverting FORMATS §1's
//!   map, saturated to [0, ω_max] with roll and pitch kept first.
//! - [`pid`]: one loop, PD with rate damping and a rate limit, integral with
//!   anti-windup (the PID paper's law).
//! - [`attitude`]: roll, pitch, yaw → moments.
//! - [`position`]: position → acceleration → attitude setpoints and the
//!   tilt-compensated thrust T = m·(g + a_z)/(cosφ·cosθ).
//! - [`controller`]: the controller file (gains, limits, per-vehicle
//!   defaults), the setpoints, one update.
//! - [`room`]: the VRML paper's room, its obstacles, the 26 body points and
//!   collision detection.
//! - [`scenario`]: scenarios as data (built-in: `hover`, `step-z`,
//!   `step-xy`, `vrml-sequence`, `room-tour`, `manual`, and the attitude
//!   steps `step-roll`, `step-pitch`, `step-yaw` for the benches too), the
//!   steps whose response is measured ([`scenario::step_specs`]).
//! - [`fly`]: the closed loop, in free flight or on a bench rig:
//!   [`fly::fly`] for a whole scenario, [`fly::Flight`] to step it frame by
//!   frame.
//! - [`bench`]: what a scenario means on a bench rig (the pivot, level
//!   holds for position setpoints).
//! - [`metrics`]: step-response metrics of any channel.
//! - [`json_key`]: key paths in JSON syntax errors.

pub mod attitude;
pub mod bench;
pub mod controller;
pub mod fly;
pub mod json_key;
pub mod metrics;
pub mod mixer;
pub mod pid;
pub mod position;
pub mod room;
pub mod scenario;

pub use controller::{ControlOutput, Controller, ControllerConfig, Setpoint};
pub use fly::{fly, Flight, FlightLog, FlightResult, FlyOptions, StopReason};
pub use metrics::{step_metrics, trajectory_step_metrics, StepMetrics, StepSpec};
pub use mixer::{Mix, Mixer};
pub use room::{Body, Clearance, Contact, Room, Surface};
pub use scenario::{Plan, Scenario, Target, Waypoint};
