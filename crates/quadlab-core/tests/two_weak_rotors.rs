//! Two weak rotors side by side in a log that measures roll and pitch
//! (issue 13's unseen condition of two damaged rotors at once, on a vehicle
//! logged by motion capture): named as the pair, with both deficits, and
//! not as the centre-of-mass offset and thrust change that take its place
//! at hover; and the other way round, a weight near a motor (more mass, the
//! centre of mass toward it) is not named as two weak rotors beside it.
//!
//! At hover the two are the same: each raises the commands of the rotors
//! on one side and of all four. They part where the rotors' speeds part
//! from each other: an offset's moment follows the total thrust, a pair's
//! its own two rotors (`diagnosis/job/pairs.rs`).

#![cfg(not(target_arch = "wasm32"))]

use quadlab_core::diagnosis::log::Log;
use quadlab_core::diagnosis::synth::{controlled_flight_log, Noise, SynthOptions};
use quadlab_core::diagnosis::{self, Options, Report};
use quadlab_core::effects::{ComOffset, MotorImbalance};
use quadlab_core::Params;

fn nominal() -> Params {
    Params::preset("luukkonen-450").unwrap()
}

/// 20 s at 200 Hz flown by quadlab's controller, every channel measured
/// with motion capture's noise.
fn diagnose_flight(plant: &Params, seed: u64) -> Report {
    let o = SynthOptions::new(200.0, 20.0, Noise::MOCAP, seed);
    let text = controlled_flight_log(plant, &nominal(), &o).unwrap();
    let log = Log::read(&text, "mocap.csv", None).unwrap();
    diagnosis::diagnose(&log, &nominal(), Options::default()).unwrap()
}

#[test]
fn two_weak_rotors_side_by_side_are_named_as_the_pair_where_the_angles_are_measured() {
    let mut p = nominal();
    let mut m = MotorImbalance::one(2, -0.1);
    (m.motor_2, m.delta_2) = (3, -0.2);
    p.effects.motor_imbalance = Some(m);
    let r = diagnose_flight(&p, 1);
    assert_eq!(r.verdict, "motor_imbalance", "{}", r.explanation);
    let q = &r.effects[0].params;
    let mut named = [
        (q["motor"].as_u64(), q["delta"].as_f64().unwrap()),
        (q["motor_2"].as_u64(), q["delta_2"].as_f64().unwrap()),
    ];
    named.sort_by_key(|n| n.0);
    assert_eq!(
        [named[0].0, named[1].0],
        [Some(2), Some(3)],
        "{}",
        r.explanation
    );
    assert!((named[0].1 + 0.1).abs() < 0.03, "{named:?}");
    assert!((named[1].1 + 0.2).abs() < 0.03, "{named:?}");
    // The causes it replaced are said to be replaced, in the explanation
    // and under `dropped`.
    assert!(
        r.explanation.contains("take their place"),
        "{}",
        r.explanation
    );
    assert!(
        r.dropped
            .iter()
            .any(|(n, why)| n == "com_offset" && why.contains("takes their place")),
        "{:?}",
        r.dropped
    );
}

#[test]
fn a_weight_near_a_motor_is_more_mass_and_an_offset_toward_it_not_two_weak_rotors() {
    let mut p = nominal();
    p.mass *= 1.1;
    p.effects.com_offset = Some(ComOffset {
        r_c: [-0.01, -0.01],
    });
    let r = diagnose_flight(&p, 2);
    assert_eq!(r.verdict, "com_offset", "{}", r.explanation);
    assert!(
        r.extended_effects.iter().any(|e| e == "mass" || e == "k"),
        "{:?}: {}",
        r.extended_effects,
        r.explanation
    );
    assert!(!r.extended_effects.iter().any(|e| e == "motor_imbalance"));
    // The pair was weighed against them, and lost.
    let weighed = r.dropped.iter().any(|(n, why)| {
        n.starts_with("motor_imbalance (rotors") && why.contains("weighed against")
    });
    assert!(weighed, "{:?}", r.dropped);
}
