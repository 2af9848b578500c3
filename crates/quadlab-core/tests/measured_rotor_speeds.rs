//! A vehicle whose log measures its rotor speeds (FORMATS v2 §3.3: `wm1..wm4`
//! beside the commands `w1..w4`), as a lab with motion capture at 500 Hz
//! and rotor-speed sensing logs a small quadrotor (issue 13 item 7: "another
//! lab's vehicle with measured rotor speeds").
//!
//! The plant is the CrazyPAD Crazyflie E9 of tests/data with the two effects
//! a real Crazyflie has: a motor lag (τ = 50 ms, so that the commands are
//! not the speeds) and rotor drag, of a size that at hover speed equals a
//! linear drag of 0.012 kg/s per axis (Σᵢ k_d·ωᵢ = 4·k_d·ω_hover; the
//! figure an independent regression gives for a real Crazyflie flying a
//! figure eight). The log has the positions and angles of motion capture.
//!
//! Physics: with the speeds measured, the lag is already in them, so
//! `motor_lag` is not a candidate (naming it would be absurd); what is
//! left is the drag, named as rotor drag or as the linear drag it equals,
//! and its size, for this 33 g vehicle, must be the one hidden (a drag
//! several times too strong would halt it in a fraction of a second).

use quadlab_core::diagnosis::log::Log;
use quadlab_core::diagnosis::synth::{controlled_flight_log, Noise, SynthOptions};
use quadlab_core::diagnosis::{self, Options};
use quadlab_core::effects::{MotorLag, RotorDrag};
use quadlab_core::Params;

const E9: &str = include_str!("../../../tests/data/flight/crazypad-masalimov2024/params_E9.json");
/// The hidden drag, as the linear drag it equals at hover speed (kg/s).
const DRAG: f64 = 0.012;

fn e9() -> Params {
    Params::from_json_str(E9, "params_E9.json").unwrap()
}

fn hover_speed(p: &Params) -> f64 {
    (p.mass * p.g / (4.0 * p.k)).sqrt()
}

/// 30 s at 500 Hz: positions and angles (0.5 mm, 0.004 rad of noise), the
/// commands, and the rotor speeds measured to 0.5 %.
fn measured_speed_log(plant: &Params, nominal: &Params) -> String {
    let noise = Noise {
        pos: 0.0005,
        vel: 0.0,
        ang: 0.004,
        rate: 0.0,
    };
    let mut o = SynthOptions::new(500.0, 30.0, noise, 11);
    o.channels = vec!["x", "y", "z", "roll", "pitch", "yaw"];
    o.measured_speeds = Some(0.005);
    controlled_flight_log(plant, nominal, &o).unwrap()
}

/// The drag a report names, as a linear drag at hover speed (kg/s).
fn named_drag(r: &diagnosis::Report, nominal: &Params) -> f64 {
    let top = &r.effects[0];
    assert_eq!(r.verdict, top.name);
    assert!(!top.at_bound, "{top:?}");
    let value = |key: &str, i: Option<usize>| {
        let v = &top.params[key];
        i.map_or(v, |i| &v[i]).as_f64().unwrap()
    };
    match r.verdict.as_str() {
        "rotor_drag" => 4.0 * hover_speed(nominal) * value("k_d", None),
        "linear_drag" => (value("A", Some(0)) + value("A", Some(1))) / 2.0,
        other => panic!("verdict {other}, not the drag: {}", r.explanation),
    }
}

#[test]
fn a_crazyflie_with_measured_rotor_speeds_shows_its_drag_and_not_its_lag_at_every_horizon() {
    let nominal = e9();
    let mut plant = nominal.clone();
    let k_d = DRAG / (4.0 * hover_speed(&nominal));
    plant.effects.rotor_drag = Some(RotorDrag { k_d, k_z: 0.0 });
    plant.effects.motor_lag = Some(MotorLag { tau_m: 0.05 });
    let text = measured_speed_log(&plant, &nominal);
    let log = Log::read(&text, "cf_wm.csv", None).unwrap();
    assert!(
        log.wm.is_some(),
        "the log's wm1..wm4 are read as measured speeds"
    );
    // The horizon the diagnosis chooses, and two a user might pick.
    for horizon in [None, Some(0.2), Some(0.5)] {
        let opts = Options {
            horizon,
            ..Options::default()
        };
        let r = diagnosis::diagnose(&log, &nominal, opts).unwrap();
        assert!(
            r.skipped
                .iter()
                .any(|(n, why)| n == "motor_lag" && why.contains("wm1")),
            "motor_lag is not tried where the speeds are measured: {:?}",
            r.skipped
        );
        let drag = named_drag(&r, &nominal);
        assert!(
            (drag / DRAG - 1.0).abs() < 0.15,
            "horizon {horizon:?}: drag {drag:.4} kg/s against the hidden {DRAG} kg/s: {}",
            r.explanation
        );
        assert!(
            r.gain > 0.1,
            "horizon {horizon:?}: held-out gain {}",
            r.gain
        );
    }
}
