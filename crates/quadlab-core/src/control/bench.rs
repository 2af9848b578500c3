//! A flight on a bench rig (gimbal, hinge-x, hinge-y; see [`crate::rigs`]):
//! what a free-flight scenario means when the vehicle is held.
//!
//! On a bench the pivot stands at (0, 0, 1) m and nothing translates, so
//! - the flight starts there, with the scenario's angles and body rates
//!   that the rig leaves free (the rest of its initial state is the pivot's);
//! - a position setpoint becomes a level attitude hold at its heading, an
//!   attitude setpoint keeps its angles, a manual one its tilts and yaw
//!   rate; the height held is the one measured (the pivot's), and the climb
//!   rate is zero. Open-loop rotor speeds are flown as they are.
//!
//! The room is not flown on a bench: there is nothing to touch.

use super::controller::Setpoint;
use super::metrics::StepSpec;
use super::scenario::{step_specs, Scenario};
use crate::integrator::Init;
use crate::rigs::Rig;

/// Where the pivot of a bench stands (m).
pub const PIVOT_Z: f64 = 1.0;

/// The initial state of a flight on `rig`: free flight starts at `init`;
/// a bench at its pivot, with `init`'s free angles and rates.
pub fn initial(init: &Init, rig: Rig) -> Init {
    if rig == Rig::Free {
        return init.clone();
    }
    let mut on = Init::default();
    for key in ["roll", "pitch", "yaw", "p", "q", "r"] {
        if rig.allows(key) {
            if let Some(v) = init.get(key) {
                on.set(key, v);
            }
        }
    }
    on.set("z", PIVOT_Z);
    on
}

/// What `sp` asks of the controller on `rig`, the measured height being
/// `z` (m): `sp` itself in free flight.
pub fn setpoint(sp: Setpoint, rig: Rig, z: f64) -> Setpoint {
    if rig == Rig::Free {
        return sp;
    }
    match sp {
        Setpoint::Position { yaw, .. } => Setpoint::Attitude {
            roll: 0.0,
            pitch: 0.0,
            yaw,
            z,
        },
        Setpoint::Attitude {
            roll, pitch, yaw, ..
        } => Setpoint::Attitude {
            roll,
            pitch,
            yaw,
            z,
        },
        Setpoint::Manual {
            roll,
            pitch,
            yaw_rate,
            ..
        } => Setpoint::Manual {
            roll,
            pitch,
            yaw_rate,
            climb_rate: 0.0,
        },
        other => other,
    }
}

/// The steps whose response a flight of `sc` on `rig` measures: in free
/// flight the position and heading steps ([`Scenario::steps`]); on a bench
/// the attitude steps ([`step_specs`]) of the angles the rig leaves free.
pub fn steps(sc: &Scenario, rig: Rig) -> Vec<StepSpec> {
    if rig == Rig::Free {
        return sc.steps();
    }
    step_specs(sc)
        .into_iter()
        .filter(|s| {
            ["roll", "pitch", "yaw"].contains(&s.channel.as_str()) && rig.allows(&s.channel)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn a_bench_starts_at_its_pivot_with_only_the_free_angles() {
        let mut init = Init::default();
        for (k, v) in [
            ("x", 2.0),
            ("z", 3.0),
            ("roll", 0.1),
            ("pitch", 0.2),
            ("w1", 400.0),
        ] {
            init.set(k, v);
        }
        let on = initial(&init, Rig::HingeX);
        assert_eq!(on.get("roll"), Some(0.1));
        assert_eq!(on.get("pitch"), None);
        assert_eq!(
            (on.get("x"), on.get("z"), on.get("w1")),
            (None, Some(PIVOT_Z), None)
        );
        assert_eq!(initial(&init, Rig::Free), init);
    }

    #[test]
    fn a_position_setpoint_on_a_bench_is_a_level_hold_at_its_heading() {
        let sp = Setpoint::Position {
            pos: [1.0, 2.0, 3.0],
            yaw: 0.5,
        };
        assert_eq!(
            setpoint(sp, Rig::Gimbal, 1.0),
            Setpoint::Attitude {
                roll: 0.0,
                pitch: 0.0,
                yaw: 0.5,
                z: 1.0
            }
        );
        assert_eq!(setpoint(sp, Rig::Free, 1.0), sp);
    }

    #[test]
    fn a_bench_measures_the_steps_of_the_angles_it_leaves_free() {
        let roll = Scenario::builtin("step-roll").unwrap();
        let on = |rig| steps(&roll, rig).len();
        assert_eq!(
            (on(Rig::HingeX), on(Rig::Gimbal), on(Rig::HingeY)),
            (2, 2, 0)
        );
        assert!(
            steps(&roll, Rig::Free).is_empty(),
            "free flight: position steps"
        );
        let z = Scenario::builtin("step-z").unwrap();
        assert!(steps(&z, Rig::Gimbal).is_empty());
    }
}
