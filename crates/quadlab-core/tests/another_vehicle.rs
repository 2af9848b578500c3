//! A vehicle of another class than the Crazyflie, logged as another lab
//! would log it (issue 13 item 7: "another lab's vehicle with measured
//! rotor speeds and motion capture at 500 Hz"): the 450-class vehicle of
//! Luukkonen's notes (0.468 kg, 0.225 m arms, the VRML paper's Table 1),
//! here in the x layout, flying quadlab's closed loop for 30 s; positions
//! and angles with motion capture's noise, the rotor speeds measured to
//! 0.5 % (`wm1..wm4`, FORMATS v2 §3.3).
//!
//! The plant has the two effects any real vehicle has: a motor lag
//! (τ = 30 ms, already in the measured speeds, so never a candidate) and
//! rotor drag, of a size that at hover speed equals a linear drag of
//! 0.1 kg/s per axis (Σᵢ k_d·ωᵢ = 4·k_d·ω_hover; Luukkonen's own figure for
//! this frame is 0.25 kg/s). Each test changes one thing between the plant
//! and the parameters file and checks that the diagnosis names that thing,
//! at the plant's value, as it does for the 33 g Crazyflie of
//! tests/measured_rotor_speeds.rs: nothing when the file is right, the drag
//! when the file lacks it, a wrong k or mass as itself, a weak rotor as
//! that rotor with its deficit.

#![cfg(not(target_arch = "wasm32"))]

use quadlab_core::diagnosis::log::Log;
use quadlab_core::diagnosis::synth::{controlled_flight_log, Noise, SynthOptions};
use quadlab_core::diagnosis::{self, Options, Report};
use quadlab_core::effects::{MotorImbalance, MotorLag, RotorDrag};
use quadlab_core::model::Layout;
use quadlab_core::Params;

/// The hidden drag, as the linear drag it equals at hover speed (kg/s).
const DRAG: f64 = 0.1;

/// The vehicle as its parameters file describes it, when the file is right.
fn vehicle() -> Params {
    let mut v = Params::preset("luukkonen-450-nodrag").unwrap();
    v.layout = Layout::X;
    let w_hover = (v.mass * v.g / (4.0 * v.k)).sqrt();
    v.effects.rotor_drag = Some(RotorDrag {
        k_d: DRAG / (4.0 * w_hover),
        k_z: 0.0,
    });
    v
}

/// The plant: the vehicle with its motors' lag.
fn plant_of(v: &Params) -> Params {
    let mut p = v.clone();
    p.effects.motor_lag = Some(MotorLag { tau_m: 0.03 });
    p
}

/// 30 s at 500 Hz of `plant` flown by the controller of `file`, diagnosed
/// against `file`.
fn diagnose(plant: &Params, file: &Params) -> Report {
    let mut o = SynthOptions::new(500.0, 30.0, Noise::MOCAP, 1);
    o.channels = vec!["x", "y", "z", "roll", "pitch", "yaw"];
    o.measured_speeds = Some(0.005);
    let text = controlled_flight_log(plant, file, &o).unwrap();
    let log = Log::read(&text, "x450.csv", None).unwrap();
    let r = diagnosis::diagnose(&log, file, Options::default()).unwrap();
    println!(
        "verdict {}: {:?}",
        r.verdict,
        r.effects.first().map(|e| (&e.params, e.gain))
    );
    r
}

fn top_value(r: &Report, key: &str) -> f64 {
    let e = &r.effects[0];
    assert_eq!(r.verdict, e.name, "{}", r.explanation);
    assert!(!e.at_bound, "{e:?}");
    e.params[key].as_f64().unwrap()
}

#[test]
fn a_450_class_vehicle_whose_file_is_right_has_nothing_named() {
    let v = vehicle();
    let r = diagnose(&plant_of(&v), &v);
    assert_eq!(r.verdict, "none", "{}", r.explanation);
}

#[test]
fn its_rotor_drag_missing_from_the_file_is_named_at_the_plants_size() {
    let v = vehicle();
    let mut file = v.clone();
    file.effects.rotor_drag = None;
    let r = diagnose(&plant_of(&v), &file);
    assert_eq!(r.verdict, "rotor_drag", "{}", r.explanation);
    let k_d = top_value(&r, "k_d");
    let truth = v.effects.rotor_drag.as_ref().unwrap().k_d;
    assert!(
        (k_d / truth - 1.0).abs() < 0.05,
        "k_d {k_d} against {truth}"
    );
}

#[test]
fn its_k_or_mass_ten_percent_off_is_named_as_itself_at_the_plants_value() {
    let v = vehicle();
    let plant = plant_of(&v);
    let mut file = v.clone();
    file.k *= 0.9;
    let k = top_value(&diagnose(&plant, &file), "k");
    assert!((k / v.k - 1.0).abs() < 0.01, "k {k} against {}", v.k);
    let mut file = v.clone();
    file.mass *= 1.1;
    let m = top_value(&diagnose(&plant, &file), "mass");
    assert!(
        (m / v.mass - 1.0).abs() < 0.01,
        "mass {m} against {}",
        v.mass
    );
}

#[test]
fn its_weak_rotor_is_named_with_the_deficit_it_has() {
    let v = vehicle();
    let mut plant = plant_of(&v);
    plant.effects.motor_imbalance = Some(MotorImbalance::one(2, -0.1));
    let r = diagnose(&plant, &v);
    let delta = top_value(&r, "delta");
    assert_eq!(r.effects[0].params["motor"].as_u64(), Some(2));
    assert!((delta + 0.1).abs() < 0.01, "delta {delta}");
}
