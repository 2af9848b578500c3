//! Scenarios: what a flight does, as data (`scenarios/*.json`, built in by
//! name, or a user's file).
//!
//! ```json
//! {
//!   "name": "step-z",
//!   "description": "...",
//!   "duration": 10,
//!   "init": {"z": 1},
//!   "room": false,
//!   "continue_on_collision": false,
//!   "wind": [0, 0.3, 0],
//!   "setpoints": [
//!     {"t": 0, "x": 0, "y": 0, "z": 1, "yaw": 0},
//!     {"t": 1, "z": 2}
//!   ]
//! }
//! ```
//! - `duration` (s, required): the flight's length (for `waypoints`, the
//!   time allowed to finish the tour).
//! - `init`: the initial state, any subset of the trajectory columns (and
//!   `w1..w4` with `motor_lag`); default: at rest, level, at (0, 0, 1).
//! - `room`: `true` (default: the VRML room of [`crate::control::room`]),
//!   `false` (open space), or an object `{"min", "max", "obstacles"}`.
//! - `continue_on_collision`: record contacts and fly on (default: stop at
//!   the first contact).
//! - `wind`: a constant force (N, inertial) added to the plant, unknown to
//!   the controller.
//! - exactly one of
//!   - `setpoints`: entries held from their `t` (s, increasing) to the next
//!     one. `mode` is `position` (default; keys `x, y, z, yaw`), `attitude`
//!     (`roll, pitch, yaw, z`: angles with the height held), `manual`
//!     (`roll, pitch, yaw_rate, climb_rate`), or `rotors` (`w`: four speeds
//!     in rad/s, or `w_rel`: four factors of the controller model's hover
//!     speeds; open loop). Position, yaw and height not given keep their
//!     last value (at first the initial state's); roll, pitch and the rates
//!     default to 0.
//!   - `waypoints`: `[{"x", "y", "z", "yaw", "hold"}]` flown in order (keys
//!     not given keep the previous waypoint's); the next one is taken once
//!     the body centre is within `tolerance` (m, default 0.1) of this one
//!     and `hold` seconds (default 0) have passed there. The flight ends
//!     when the last is reached and held.
//!
//! Every error names the file and the key (`s.json: key 'setpoints[1].z': ...`).
//!
//! Here the types and the built-in list; `read.rs` reads a file (checked
//! as it is read), `validate.rs` checks a scenario built in code,
//! `steps.rs` finds the steps whose response is measured, `progress.rs`
//! follows the plan in flight.

mod progress;
mod read;
mod steps;
mod validate;

pub use progress::Progress;
pub use steps::step_specs;

use super::controller::Setpoint;
use super::room::Room;
use crate::error::{Error, Result};
use crate::integrator::Init;

/// The built-in scenarios: (name, JSON text), `quadlab fly`'s and the
/// page's; the attitude steps are flown on the bench rigs too.
pub const BUILTIN: [(&str, &str); 9] = [
    ("hover", include_str!("../../../scenarios/hover.json")),
    ("step-z", include_str!("../../../scenarios/step-z.json")),
    ("step-xy", include_str!("../../../scenarios/step-xy.json")),
    (
        "vrml-sequence",
        include_str!("../../../scenarios/vrml-sequence.json"),
    ),
    (
        "room-tour",
        include_str!("../../../scenarios/room-tour.json"),
    ),
    ("manual", include_str!("../../../scenarios/manual.json")),
    (
        "step-roll",
        include_str!("../../../scenarios/step-roll.json"),
    ),
    (
        "step-pitch",
        include_str!("../../../scenarios/step-pitch.json"),
    ),
    ("step-yaw", include_str!("../../../scenarios/step-yaw.json")),
];

/// Names of the built-in scenarios.
pub fn names() -> Vec<&'static str> {
    BUILTIN.iter().map(|(n, _)| *n).collect()
}

/// One entry of a schedule.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Target {
    /// A setpoint as it is.
    Fixed(Setpoint),
    /// Open-loop rotor speeds as factors of the controller model's hover speeds.
    RotorsRelative([f64; 4]),
}

impl Target {
    /// The setpoint, with relative rotor speeds resolved against `hover`.
    pub fn resolve(&self, hover: [f64; 4]) -> Setpoint {
        match *self {
            Target::Fixed(sp) => sp,
            Target::RotorsRelative(f) => Setpoint::Rotors {
                w: std::array::from_fn(|i| f[i] * hover[i]),
            },
        }
    }
}

/// A waypoint of a tour.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Waypoint {
    pub pos: [f64; 3],
    pub yaw: f64,
    /// Time to stay within tolerance before going on (s).
    pub hold: f64,
}

/// What the flight follows.
#[derive(Clone, Debug, PartialEq)]
pub enum Plan {
    /// Targets held from their times (s, increasing, the first at 0).
    Schedule(Vec<(f64, Target)>),
    /// Waypoints flown in order.
    Waypoints {
        points: Vec<Waypoint>,
        tolerance: f64,
    },
}

/// A scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    pub name: String,
    pub description: String,
    /// s
    pub duration: f64,
    pub init: Init,
    /// The room, or `None` for open space.
    pub room: Option<Room>,
    pub continue_on_collision: bool,
    /// A constant force added to the plant (N).
    pub wind: Option<[f64; 3]>,
    pub plan: Plan,
}

/// A scenario is shown by its name.
impl std::fmt::Display for Scenario {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.name)
    }
}

/// The longest scenario accepted (s).
pub const MAX_DURATION: f64 = 3600.0;

impl Scenario {
    /// A built-in scenario by name; the error lists the names.
    pub fn builtin(name: &str) -> Result<Scenario> {
        match BUILTIN.iter().find(|(n, _)| *n == name) {
            Some((n, text)) => Scenario::from_json_str(text, &format!("scenario {n}")),
            None => Err(Error::msg(format!(
                "unknown scenario '{name}' (built-in scenarios: {})",
                names().join(", ")
            ))),
        }
    }

    /// Hold `pos` at heading 0 for `duration` seconds, starting there at rest
    /// (in the room if `room`).
    pub fn hold(pos: [f64; 3], duration: f64, room: bool) -> Scenario {
        let mut init = Init::default();
        init.set("x", pos[0]);
        init.set("y", pos[1]);
        init.set("z", pos[2]);
        Scenario {
            name: "hold".into(),
            description: format!("hold ({}, {}, {}) m", pos[0], pos[1], pos[2]),
            duration,
            init,
            room: room.then(Room::vrml),
            continue_on_collision: false,
            wind: None,
            plan: Plan::Schedule(vec![(
                0.0,
                Target::Fixed(Setpoint::Position { pos, yaw: 0.0 }),
            )]),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::metrics::StepSpec;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;
    #[test]
    fn every_builtin_loads_and_is_named_after_itself() {
        for n in names() {
            let s = Scenario::builtin(n).unwrap();
            assert_eq!(s.name, n);
            assert!(!s.description.is_empty());
        }
        let e = Scenario::builtin("hoover").unwrap_err().to_string();
        assert!(
            e.contains("unknown scenario 'hoover'")
                && e.contains("room-tour")
                && e.contains("vrml-sequence"),
            "{e}"
        );
    }

    #[test]
    fn the_contracts_scenarios() {
        let hover = Scenario::builtin("hover").unwrap();
        assert_eq!(hover.duration, 10.0);
        assert_eq!(
            (
                hover.init.get("x"),
                hover.init.get("y"),
                hover.init.get("z")
            ),
            (Some(0.0), Some(0.0), Some(1.0))
        );
        assert_eq!(
            hover.plan,
            Plan::Schedule(vec![(
                0.0,
                Target::Fixed(Setpoint::Position {
                    pos: [0.0, 0.0, 1.0],
                    yaw: 0.0
                })
            )])
        );
        let sz = Scenario::builtin("step-z").unwrap();
        assert_eq!(sz.duration, 10.0);
        assert_eq!(
            sz.steps(),
            vec![StepSpec {
                channel: "z".into(),
                t_step: 1.0,
                from: 1.0,
                to: 2.0,
                t_end: 10.0
            }]
        );
        let sxy = Scenario::builtin("step-xy").unwrap();
        assert_eq!(
            sxy.steps(),
            vec![StepSpec {
                channel: "x".into(),
                t_step: 1.0,
                from: 0.0,
                to: 1.0,
                t_end: sxy.duration
            }]
        );
        let tour = Scenario::builtin("room-tour").unwrap();
        assert!(matches!(tour.plan, Plan::Waypoints { .. }) && tour.room.is_some());
        assert!(tour.steps().is_empty());
    }
}
