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

use quadlab_core::control::{fly, ControllerConfig, FlyOptions, Scenario};
use quadlab_core::diagnosis::engine::Engine;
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
    let mut o = SynthOptions::new(500.0, 30.0, Noise::MOCAP, 11);
    o.channels = vec!["x", "y", "z", "roll", "pitch", "yaw"];
    o.measured_speeds = Some(0.005);
    controlled_flight_log(plant, nominal, &o).unwrap()
}

/// The plant: `nominal` with a motor lag of 50 ms and the rotor drag of
/// [`DRAG`] at hover speed.
fn lagging_and_dragging(nominal: &Params) -> Params {
    let mut plant = nominal.clone();
    let k_d = DRAG / (4.0 * hover_speed(nominal));
    plant.effects.rotor_drag = Some(RotorDrag { k_d, k_z: 0.0 });
    plant.effects.motor_lag = Some(MotorLag { tau_m: 0.05 });
    plant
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
    let text = measured_speed_log(&lagging_and_dragging(&nominal), &nominal);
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

/// `text` without its command columns `w1..w4`.
fn without_commands(text: &str) -> String {
    let mut keep: Vec<bool> = Vec::new();
    let mut out = String::new();
    for line in text.lines() {
        if line.starts_with('#') {
            out.push_str(line);
        } else {
            let cells: Vec<&str> = line.split(',').collect();
            if keep.is_empty() {
                keep = cells
                    .iter()
                    .map(|c| !["w1", "w2", "w3", "w4"].contains(c))
                    .collect();
            }
            let kept: Vec<&str> = cells
                .iter()
                .zip(&keep)
                .filter(|(_, k)| **k)
                .map(|(c, _)| *c)
                .collect();
            out.push_str(&kept.join(","));
        }
        out.push('\n');
    }
    out
}

#[test]
fn a_log_with_measured_rotor_speeds_and_no_commands_is_diagnosed_as_with_them() {
    let nominal = e9();
    let text = measured_speed_log(&lagging_and_dragging(&nominal), &nominal);
    let bare = without_commands(&text);
    assert!(!bare.contains(",w1,") && bare.contains(",wm1,"));
    let both = Log::read(&text, "cf_wm.csv", None).unwrap();
    let alone = Log::read(&bare, "cf_wm_only.csv", None).unwrap();
    // The speeds stand for the commands; the model is driven by them in both.
    assert_eq!(alone.w, *alone.wm.as_ref().unwrap());
    assert_eq!(alone.wm, both.wm);
    let a = diagnosis::diagnose(&both, &nominal, Options::default()).unwrap();
    let b = diagnosis::diagnose(&alone, &nominal, Options::default()).unwrap();
    assert_eq!(a.verdict, b.verdict);
    assert_eq!(
        a.gain.to_bits(),
        b.gain.to_bits(),
        "{} against {}",
        a.gain,
        b.gain
    );
    let drag = named_drag(&b, &nominal);
    assert!(
        (drag / DRAG - 1.0).abs() < 0.15,
        "drag {drag:.4} kg/s: {}",
        b.explanation
    );
}

/// The fitted value of the cause `name` in a report (its one number).
fn fitted(r: &diagnosis::Report, name: &str) -> f64 {
    let e = r
        .effects
        .iter()
        .find(|e| e.name == name)
        .unwrap_or_else(|| {
            panic!("{name} not tried: {:?}", r.dropped);
        });
    e.params[name].as_f64().unwrap()
}

/// The room tour flown by quadlab's controller with `plant`, logged as
/// motion capture logs it: positions and angles with [`Noise::MOCAP`]'s noise
/// (a fixed seed), the commands as inputs.
fn room_tour_log(plant: &Params, nominal: &Params) -> Log {
    let scenario = Scenario::builtin("room-tour").unwrap();
    let gains = ControllerConfig::for_vehicle(nominal);
    let r = fly(plant, nominal, &gains, &scenario, &FlyOptions::default()).unwrap();
    let text = r.csv();
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let keep = [
        "t", "x", "y", "z", "roll", "pitch", "yaw", "w1", "w2", "w3", "w4",
    ];
    let idx: Vec<usize> = keep
        .iter()
        .map(|k| head.iter().position(|h| h == k).unwrap())
        .collect();
    let mut seed = 7u64;
    let mut uniform = move || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((seed >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    };
    let mut out = keep.join(",") + "\n";
    for line in lines {
        let f: Vec<f64> = line.split(',').map(|v| v.parse().unwrap()).collect();
        let row: Vec<String> = keep
            .iter()
            .zip(&idx)
            .map(|(k, &i)| {
                let sigma = match *k {
                    "x" | "y" | "z" => Noise::MOCAP.pos,
                    "roll" | "pitch" | "yaw" => Noise::MOCAP.ang,
                    _ => 0.0,
                };
                // Box–Muller.
                let n = (-2.0 * uniform().ln()).sqrt() * (std::f64::consts::TAU * uniform()).cos();
                format!("{}", f[i] + sigma * n)
            })
            .collect();
        out.push_str(&row.join(","));
        out.push('\n');
    }
    Log::read(&out, "room_tour.csv", None).unwrap()
}

/// `p` with the rotor drag a real Crazyflie has, without a lag (the room
/// tour's plant: its rotor speeds are its commands).
fn with_rotor_drag(p: &Params) -> Params {
    let mut plant = p.clone();
    plant.effects.rotor_drag = Some(RotorDrag {
        k_d: DRAG / (4.0 * hover_speed(p)),
        k_z: 0.0,
    });
    plant
}

/// The equation error compares the model's accelerations with ones
/// estimated by smoothing the measured angles and positions; on the room
/// tour the attitude loop moves the rotors' moments faster than that
/// smoothing passes. Then the true model must still leave no residual along
/// its own thrust coefficient (which scales both the thrust and the
/// moments): the least-squares k of the equation error, linear in k, is the
/// plant's. Read through the smoothed accelerations without passing the
/// model's inputs through the same smoothing, it came out at 57 %.
#[test]
fn the_equation_error_of_the_true_model_has_no_component_along_its_thrust_coefficient() {
    let p = e9();
    let eng = Engine::new(room_tour_log(&p, &p), &p, None, 3);
    let r0 = eng.eq_residuals(&p, None);
    let mut q = p.clone();
    q.k *= 1.01;
    let j: Vec<f64> = eng
        .eq_residuals(&q, None)
        .iter()
        .zip(&r0)
        .map(|(a, b)| (a - b) / 0.01)
        .collect();
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
    let scale = 1.0 - dot(&r0, &j) / dot(&j, &j);
    println!("least-squares k / true k = {scale:.4}");
    assert!((scale - 1.0).abs() < 0.02, "{scale}");
}

/// A thrust coefficient or a mass 10 % off either way in the parameters
/// file of the same vehicle (issue 13 item 3), flying the room tour with
/// its rotor drag. With the angles measured, k shows twice, in the thrust
/// and in the rotors' moments, and the mass once, in the thrust: the
/// verdict must be the one that is wrong (not the other, which gives the
/// same k/m), its fitted value the plant's, and the k/m it implies the
/// plant's. An equation-error fit of k read through smoothed angular
/// accelerations, with the model's moments not smoothed alike, once ended
/// at 57 % of it here; then the verdict followed the sign of the k/m error.
#[test]
fn a_wrong_k_or_mass_in_the_file_is_fitted_back_to_the_vehicles_own() {
    let nominal = e9();
    let plant = with_rotor_drag(&nominal);
    let log = room_tour_log(&plant, &nominal);
    let ratio = nominal.k / nominal.mass;
    for (what, k, mass) in [
        ("k", nominal.k * 1.1, nominal.mass),
        ("mass", nominal.k, nominal.mass * 0.9),
        ("k", nominal.k * 0.9, nominal.mass),
        ("mass", nominal.k, nominal.mass * 1.1),
    ] {
        let mut file = nominal.clone();
        file.k = k;
        file.mass = mass;
        let r = diagnosis::diagnose(&log, &file, Options::default()).unwrap();
        let k_fit = fitted(&r, "k");
        let m_fit = fitted(&r, "mass");
        println!(
            "{what} off: verdict {}, k {k_fit:.4e}, mass {m_fit:.5}",
            r.verdict
        );
        let (value, truth) = if what == "k" {
            (k_fit, nominal.k)
        } else {
            (m_fit, nominal.mass)
        };
        assert!(
            (value / truth - 1.0).abs() < 0.02,
            "{what}: {value} against {truth}"
        );
        assert_eq!(r.verdict, what, "{}", r.explanation);
        let implied = match r.verdict.as_str() {
            "k" => k_fit / file.mass,
            _ => file.k / m_fit,
        };
        assert!(
            (implied / ratio - 1.0).abs() < 0.02,
            "k/m {implied} against {ratio}"
        );
    }
}

/// The arm and the inertia set the roll and pitch response together: the
/// rotors' moment k·(l/√2)·Σ±ωᵢ² (x layout, FORMATS §4) over I_xx or I_yy.
/// On the room tour, with its angles measured, an arm 10 % off in the file
/// must come back as the arm, at the plant's. An inertia 30 % off changes
/// I_zz too, which a tour with little yaw hardly shows, so the log tells
/// the inertia from an arm with the same l/I only through the gyroscopic
/// terms: the verdict may be either (the report then says the two predict
/// alike), but the l/I_xx it implies must be the plant's.
#[test]
fn a_wrong_arm_is_named_and_a_wrong_inertia_comes_back_as_the_plants_arm_over_inertia() {
    let nominal = e9();
    let plant = with_rotor_drag(&nominal);
    let log = room_tour_log(&plant, &nominal);
    let ratio = plant.arm / plant.inertia[0];
    // The file has the plant's drag: one value is wrong at a time.
    let mut file = plant.clone();
    file.arm *= 1.1;
    let r = diagnosis::diagnose(&log, &file, Options::default()).unwrap();
    let arm = fitted(&r, "arm");
    println!("arm off: verdict {}, arm {arm:.5}", r.verdict);
    assert_eq!(r.verdict, "arm", "{}", r.explanation);
    assert!((arm / nominal.arm - 1.0).abs() < 0.02, "arm {arm}");

    let mut file = plant.clone();
    file.inertia = plant.inertia.map(|v| v * 1.3);
    let r = diagnosis::diagnose(&log, &file, Options::default()).unwrap();
    let implied = match r.verdict.as_str() {
        "arm" => fitted(&r, "arm") / file.inertia[0],
        "inertia" => {
            let e = r.effects.iter().find(|e| e.name == "inertia").unwrap();
            file.arm / e.params["inertia"][0].as_f64().unwrap()
        }
        v => panic!("inertia off named {v}: {}", r.explanation),
    };
    println!(
        "inertia off: verdict {}, l/I_xx {implied:.1} against {ratio:.1}",
        r.verdict
    );
    assert!(
        (implied / ratio - 1.0).abs() < 0.02,
        "l/I_xx {implied} against {ratio}"
    );
}
