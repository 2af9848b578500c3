//! A damaged propeller in a log that measures no roll or pitch (issue 13
//! item 7), as the CrazyPAD Crazyflies log their flights: position,
//! velocity and yaw of an onboard estimate, and the commanded rotor speeds.
//!
//! There the hover balance decides the rotor, and the log's yaw decides
//! the form: a damaged propeller loses drag torque with its thrust
//! (`motor_imbalance` with `motor_imbalance_torque`), so the controller
//! turns the other three rotors alike; a thrust-only change (the
//! contract's `motor_imbalance`) raises the two neighbours instead. Each
//! is named in its own form, with its rotor and deficit; a change within
//! the spread of a healthy vehicle's rotors (`ROTOR_SPREAD`) is none. Two
//! damaged propellers opposite each other are named as the pair: their
//! lost drag torque turns the vehicle in yaw, which a wrong k does not.

#![cfg(not(target_arch = "wasm32"))]

use quadlab_core::diagnosis::candidates::ROTOR_SPREAD;
use quadlab_core::diagnosis::log::Log;
use quadlab_core::diagnosis::synth::{controlled_flight_log, Noise, SynthOptions};
use quadlab_core::diagnosis::{self, Options, Report};
use quadlab_core::effects::MotorImbalance;
use quadlab_core::Params;

const E9: &str = include_str!("../../../tests/data/flight/crazypad-masalimov2024/params_E9.json");

fn e9() -> Params {
    Params::from_json_str(E9, "params_E9.json").unwrap()
}

/// The vehicle with rotor 3 at 1 + `delta` of its thrust.
fn damaged(nominal: &Params, delta: f64, torque: bool) -> Params {
    let mut p = nominal.clone();
    let mut m = MotorImbalance::one(3, delta);
    m.torque = torque;
    p.effects.motor_imbalance = Some(m);
    p
}

/// The vehicle with rotors 1 and 3, opposite each other, damaged
/// propellers at 1 + `delta` of their thrust and drag torque.
fn opposite_pair(nominal: &Params, delta: f64) -> Params {
    let mut p = nominal.clone();
    let mut m = MotorImbalance::one(1, delta);
    (m.motor_2, m.delta_2, m.torque) = (3, delta, true);
    p.effects.motor_imbalance = Some(m);
    p
}

/// 20 s at 100 Hz flown by quadlab's controller: x, y, z, vx, vy, vz and
/// yaw with an estimate's noise, the commands; no roll or pitch.
fn diagnose_flight(plant: &Params, nominal: &Params, seed: u64) -> Report {
    let mut o = SynthOptions::new(100.0, 20.0, Noise::TYPICAL, seed);
    o.channels = vec!["x", "y", "z", "vx", "vy", "vz", "yaw"];
    let text = controlled_flight_log(plant, nominal, &o).unwrap();
    let log = Log::read(&text, "cf_no_tilt.csv", None).unwrap();
    diagnosis::diagnose(&log, nominal, Options::default()).unwrap()
}

/// Rotor 3 at δ −0.2 in `torque`'s form, flown with `seed`, must be named
/// as that rotor, in that form, with δ within 0.03.
fn rotor_3_is_named(torque: bool, seed: u64) {
    let nominal = e9();
    let r = diagnose_flight(&damaged(&nominal, -0.2, torque), &nominal, seed);
    assert_eq!(r.verdict, "motor_imbalance", "{}", r.explanation);
    let p = &r.effects[0].params;
    let named = (
        p["motor"].as_u64().unwrap(),
        p.get("torque").and_then(|t| t.as_bool()).unwrap_or(false),
    );
    assert_eq!(named, (3, torque), "{}", r.explanation);
    let delta = p["delta"].as_f64().unwrap();
    assert!((delta + 0.2).abs() < 0.03, "δ {delta}: {}", r.explanation);
}

#[test]
fn a_damaged_propeller_is_named_with_its_rotor_its_deficit_and_its_torque() {
    for seed in [1, 2] {
        rotor_3_is_named(true, seed);
    }
}

#[test]
fn a_thrust_only_weak_rotor_is_named_in_the_contracts_form() {
    rotor_3_is_named(false, 3);
}

#[test]
fn a_rotor_within_the_spread_of_healthy_rotors_is_no_defect() {
    let nominal = e9();
    let r = diagnose_flight(&damaged(&nominal, -0.5 * ROTOR_SPREAD, true), &nominal, 4);
    assert_eq!(r.verdict, "none", "{}", r.explanation);
    for e in r.effects.iter().filter(|e| e.name == "motor_imbalance") {
        assert!(
            e.within_spread || e.gain <= 0.02,
            "a rotor {} off is reported as beyond the spread: {e:?}",
            0.5 * ROTOR_SPREAD
        );
    }
}

#[test]
fn two_opposite_damaged_propellers_are_named_as_the_pair() {
    let nominal = e9();
    let r = diagnose_flight(&opposite_pair(&nominal, -0.2), &nominal, 5);
    assert_eq!(r.verdict, "motor_imbalance", "{}", r.explanation);
    let p = &r.effects[0].params;
    let mut rotors = [p["motor"].as_u64(), p["motor_2"].as_u64()];
    rotors.sort();
    assert_eq!(rotors, [Some(1), Some(3)], "{}", r.explanation);
    assert_eq!(p["torque"].as_bool(), Some(true), "{}", r.explanation);
    for key in ["delta", "delta_2"] {
        let d = p[key].as_f64().unwrap();
        assert!((d + 0.2).abs() < 0.03, "{key} {d}: {}", r.explanation);
    }
}
