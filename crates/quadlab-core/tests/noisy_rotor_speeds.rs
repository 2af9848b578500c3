//! Measured rotor speeds with noise, as a lab's rotor-speed sensing logs
//! them (issue 13's unseen vehicle with measured speeds and motion capture
//! at 500 Hz): the speeds drive the model, their noise drives its
//! predictions, and a law that shrinks the rotors' moments — a shorter
//! arm, more inertia — predicts the held-out windows better than the true
//! model by answering less to it (errors in variables: the fit is
//! attenuated). Such a gain is no property of the vehicle, and is named
//! as what it is (`input_noise`), never as the verdict; a cause of the
//! vehicle keeps its name, at its value corrected for the noise
//! (`diagnosis/job/input_noise.rs`).
//!
//! The plant is luukkonen-450 flown by quadlab's controller for 20 s at
//! 500 Hz, every channel measured with motion capture's noise and the
//! rotor speeds to 1 % (≈ 6 rad/s at hover); the horizon is the shortest
//! the diagnosis tries, 0.05 s, where the speeds' noise is most of the
//! error (at the default the diagnosis chooses a longer one, where it
//! is not: `measured_rotor_speeds.rs`).

#![cfg(not(target_arch = "wasm32"))]

use quadlab_core::diagnosis::log::Log;
use quadlab_core::diagnosis::synth::{controlled_flight_log, Noise, SynthOptions};
use quadlab_core::diagnosis::{self, Options, Report};
use quadlab_core::effects::MotorImbalance;
use quadlab_core::Params;

fn nominal() -> Params {
    Params::preset("luukkonen-450").unwrap()
}

fn diagnose_flight(plant: &Params, seed: u64) -> Report {
    let mut o = SynthOptions::new(500.0, 20.0, Noise::MOCAP, seed);
    o.measured_speeds = Some(0.01);
    let text = controlled_flight_log(plant, &nominal(), &o).unwrap();
    let log = Log::read(&text, "wm.csv", None).unwrap();
    let opts = Options {
        horizon: Some(0.05),
        ..Options::default()
    };
    diagnosis::diagnose(&log, &nominal(), opts).unwrap()
}

fn value(r: &Report, name: &str, key: &str) -> Option<f64> {
    let e = r.effects.iter().find(|e| e.name == name)?;
    e.params[key].as_f64()
}

#[test]
fn a_healthy_vehicle_with_noisy_measured_speeds_gives_none_and_names_the_noise() {
    let p = nominal();
    for seed in [1, 2] {
        let r = diagnose_flight(&p, seed);
        assert_eq!(r.verdict, "none", "seed {seed}: {}", r.explanation);
        assert!(r.extended_effects.is_empty(), "{:?}", r.extended_effects);
        // The attenuation, as errors in variables predicts it: the arm
        // fitted to the noisy speeds is shorter than the vehicle's, and
        // that gain is named as the speeds' noise.
        let arm = r.effects.iter().find(|e| e.name == "arm").unwrap();
        assert!(arm.input_noise, "seed {seed}: {arm:?}");
        assert!(value(&r, "arm", "arm").unwrap() < p.arm, "{arm:?}");
        assert!(
            r.dropped
                .iter()
                .any(|(n, why)| n == "arm" && why.contains("noise of the measured rotor speeds")),
            "{:?}",
            r.dropped
        );
        assert!(r.explanation.contains("noise of the measured rotor speeds"));
    }
}

#[test]
fn a_weak_rotor_with_noisy_measured_speeds_is_named_alone() {
    let mut plant = nominal();
    plant.effects.motor_imbalance = Some(MotorImbalance::one(3, -0.1));
    let r = diagnose_flight(&plant, 1);
    assert_eq!(
        r.extended_effects,
        vec!["motor_imbalance"],
        "{}",
        r.explanation
    );
    assert_eq!(value(&r, "motor_imbalance", "motor"), Some(3.0));
    let delta = value(&r, "motor_imbalance", "delta").unwrap();
    assert!((delta + 0.1).abs() < 0.01, "delta {delta}");
}

#[test]
fn a_shorter_arm_is_still_named_where_the_speeds_are_noisy() {
    let mut plant = nominal();
    plant.arm *= 0.9;
    let r = diagnose_flight(&plant, 1);
    assert_eq!(r.verdict, "arm", "{}", r.explanation);
    // Alone: the model goes on from the corrected arm, so no further law
    // is fitted to the noise that the fit's own arm would leave.
    assert_eq!(r.extended_effects, vec!["arm"], "{}", r.explanation);
    let top = &r.effects[0];
    assert!(!top.input_noise && !top.at_bound, "{top:?}");
    // The fit to the noisy speeds is attenuated (shorter still than the
    // vehicle's, by about a tenth here); the value named is corrected for
    // the noise by SIMEX and comes back to the vehicle's own.
    let arm = value(&r, "arm", "arm").unwrap();
    assert!(
        (arm / plant.arm - 1.0).abs() < 0.05,
        "arm {arm} against the plant's {}",
        plant.arm
    );
    assert!(r.explanation.contains("SIMEX"), "{}", r.explanation);
}
