//! The diagnosis on real flights (issue 13 item 7): Crazyflie 2.1 vehicles
//! of the CrazyPAD dataset with defects made on purpose
//! (tests/data/flight/crazypad-masalimov2024, README there). Each log is
//! diagnosed against its vehicle's baseline as a user would, and the
//! verdicts are checked against the physics of the condition:
//! - a propeller of M3 cut short, with a thrust deficit (from the hover
//!   balance) below −0.15, beyond what normal flights scatter: the cause is
//!   `motor_imbalance` of rotor 3 with δ < 0, or nothing — never another
//!   rotor, never a stronger rotor;
//! - normal flights: no rotor and no parameter of the baseline named; a
//!   centre-of-mass offset only where the hover balance shows one (normal
//!   flights scatter by up to a millimetre there);
//! - a weight taped near a motor: if a rotor is named it is weak and on the
//!   side of the weight; if a centre-of-mass offset, it points toward the
//!   weight;
//! - no fitted value at a bound of its plausible range is ever the verdict.
//!
//! The table per condition is printed (`cargo test --release -p
//! quadlab-core --test real_flights -- --nocapture`).

#![cfg(not(target_arch = "wasm32"))]

use quadlab_core::diagnosis::log::Log;
use quadlab_core::diagnosis::{diagnose, Options, Report};
use quadlab_core::io::file_text;
use quadlab_core::Params;
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::PathBuf;

fn dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/flight/crazypad-masalimov2024")
}

fn read(name: &str) -> String {
    let p = dir().join(name);
    let bytes = std::fs::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    file_text(&bytes, name).unwrap()
}

fn run(file: &str, params: &Params) -> Report {
    let log = Log::read_for(&read(file), file, None, Some(params)).unwrap();
    diagnose(&log, params, Options::default()).unwrap_or_else(|e| panic!("{file}: {e}"))
}

/// The verdict's parameters.
fn verdict_params(r: &Report) -> Option<&serde_json::Map<String, Value>> {
    r.effects
        .iter()
        .find(|e| e.name == r.verdict)
        .map(|e| &e.params)
}

/// The unit vector toward a weight "near M3", "near M4" or "near M3_M4" in
/// the body frame (contract rotors: M3 is rotor 3 at (−1, −1)/√2, M4 is
/// rotor 2 at (−1, 1)/√2).
fn toward(condition: &str) -> Option<[f64; 2]> {
    let s = std::f64::consts::FRAC_1_SQRT_2;
    if condition.ends_with("M3_M4") {
        Some([-1.0, 0.0])
    } else if condition.ends_with("M3") {
        Some([-s, -s])
    } else if condition.ends_with("M4") {
        Some([-s, s])
    } else {
        None
    }
}

#[test]
fn real_crazyflie_flights_are_diagnosed_as_their_physics_says() {
    let truth: Value = serde_json::from_str(&read("truth.json")).unwrap();
    let logs = truth["logs"].as_object().unwrap();
    let e8 = Params::from_json_str(&read("params_E8.json"), "params_E8.json").unwrap();
    let e9 = Params::from_json_str(&read("params_E9.json"), "params_E9.json").unwrap();
    let mut table: BTreeMap<String, BTreeMap<String, usize>> = BTreeMap::new();
    let mut wrong = Vec::new();
    let (mut cuts, mut cuts_named) = (0, 0);
    for (file, info) in logs {
        let params = if info["vehicle"] == "E8" { &e8 } else { &e9 };
        let r = run(file, params);
        let family = info["family"].as_str().unwrap();
        let condition = info["condition"].as_str().unwrap();
        *table
            .entry(family.to_string())
            .or_default()
            .entry(r.verdict.clone())
            .or_default() += 1;
        if let Some(e) = r.effects.iter().find(|e| e.name == r.verdict) {
            if e.at_bound {
                wrong.push(format!("{file}: the verdict {} is at a bound", r.verdict));
            }
        }
        // Where the error is beyond the noise, the report does not say the
        // model explains the log to within it.
        if r.baseline_error >= 3.0 && r.explanation.contains("within its noise") {
            wrong.push(format!(
                "{file}: error {:.1} times the noise, yet: {}",
                r.baseline_error, r.explanation
            ));
        }
        let p = verdict_params(&r);
        let rotor = p.and_then(|p| Some((p.get("motor")?.as_u64()?, p.get("delta")?.as_f64()?)));
        match family {
            "cut_M3" => {
                cuts += 1;
                // One propeller is cut (these flights' deficits are beyond
                // 1.5 times the healthy spread): rotor 3 alone is a cause,
                // and a pair would add a healthy neighbour whose change
                // stays within the scatter of healthy rotors (FORMATS §5).
                if let Some(m2) = p.and_then(|p| p.get("motor_2")) {
                    wrong.push(format!("{file} ({condition}): a second rotor {m2} named"));
                }
                match (r.verdict.as_str(), rotor) {
                    ("motor_imbalance", Some((3, d))) if d < 0.0 => cuts_named += 1,
                    ("motor_imbalance", other) => {
                        wrong.push(format!("{file} ({condition}): rotor {other:?}"))
                    }
                    _ => {}
                }
            }
            "normal" => {
                if ["motor_imbalance", "mass", "k", "b", "inertia", "arm"]
                    .contains(&r.verdict.as_str())
                {
                    wrong.push(format!("{file}: a normal flight gives {}", r.verdict));
                }
                // Normal flights scatter in their hover balance (a thrust
                // centroid up to a millimetre off): a centre-of-mass offset
                // named there must be the one the balance shows.
                if r.verdict == "com_offset" {
                    let rc = p.unwrap()["r_c"].as_array().unwrap();
                    let c = info["reference"]["thrust_centroid_m"].as_array().unwrap();
                    let d = (0..2)
                        .map(|i| (rc[i].as_f64().unwrap() - c[i].as_f64().unwrap()).powi(2))
                        .sum::<f64>()
                        .sqrt();
                    if d > 5e-4 {
                        wrong.push(format!("{file}: r_c {rc:?} against the balance's {c:?}"));
                    }
                }
            }
            "add_weight" => {
                let dir = toward(condition).unwrap();
                match (r.verdict.as_str(), rotor) {
                    ("motor_imbalance", Some((m, d))) => {
                        let s = std::f64::consts::FRAC_1_SQRT_2;
                        let pos = [[s, s], [-s, s], [-s, -s], [s, -s]][m as usize - 1];
                        let along = pos[0] * dir[0] + pos[1] * dir[1];
                        if d >= 0.0 || along <= 0.0 {
                            wrong.push(format!("{file} ({condition}): rotor {m} δ {d}"));
                        }
                    }
                    ("com_offset", _) => {
                        let rc = p.unwrap()["r_c"].as_array().unwrap();
                        let (dx, dy) = (rc[0].as_f64().unwrap(), rc[1].as_f64().unwrap());
                        if dx * dir[0] + dy * dir[1] <= 0.0 {
                            wrong.push(format!("{file} ({condition}): r_c = [{dx}, {dy}]"));
                        }
                    }
                    _ => {}
                }
            }
            _ => {}
        }
    }
    println!("verdicts per condition (CrazyPAD, {} logs):", logs.len());
    for (family, verdicts) in &table {
        let v: Vec<String> = verdicts.iter().map(|(k, n)| format!("{k} {n}")).collect();
        println!("  {family:<12} {}", v.join(", "));
    }
    println!("cut M3, deficit < -0.15: rotor 3 named weak in {cuts_named} of {cuts}");
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
    // A deficit beyond 1.5 times the spread of healthy rotors is named on
    // three flights of four at least: a cut propeller loses its drag
    // torque with its thrust, and the commands' yaw balance shows it.
    assert!(
        4 * cuts_named >= 3 * cuts,
        "a weak rotor must keep being found: rotor 3 in {cuts_named} of {cuts}"
    );
}

/// The thrust per unit mass, k/m (N·s²/kg), that a report on a log
/// flown with `file` implies: the file's, with the named parameter
/// corrected. Near hover a log without roll or pitch sees only this
/// ratio, so a wrong k and a wrong mass are one cause to it.
fn implied_k_over_m(r: &Report, file: &Params) -> Option<f64> {
    let value = |key: &str| verdict_params(r)?.get(key)?.as_f64();
    match r.verdict.as_str() {
        "k" => Some(value("k")? / file.mass),
        "mass" => Some(file.k / value("mass")?),
        _ => None,
    }
}

/// A thrust coefficient off in the parameters file, the commonest reason
/// a simulation and a vehicle disagree (issue 13 item 3: 11 % too low was
/// reported as "wind"), tried on the normal flights with the file's k
/// 11 % low and 10 % high. The cause named is a parameter of the file on
/// most flights and never an effect; and the k/m it implies is the
/// flight's own: the same whichever way the file was off, to within the
/// scatter of the vehicles' hover balance between flights (0.76 g of
/// 32.8 g, 2.3 %, params_E8.json's sources).
#[test]
fn a_thrust_coefficient_off_in_the_file_is_named_as_a_parameter_with_the_flights_own_k_over_m() {
    let truth: Value = serde_json::from_str(&read("truth.json")).unwrap();
    let e8 = Params::from_json_str(&read("params_E8.json"), "params_E8.json").unwrap();
    let e9 = Params::from_json_str(&read("params_E9.json"), "params_E9.json").unwrap();
    let normal: Vec<(&String, &Value)> = truth["logs"]
        .as_object()
        .unwrap()
        .iter()
        .filter(|(_, v)| v["family"] == "normal")
        .collect();
    let mut wrong = Vec::new();
    let mut named = [0usize; 2];
    for (file, info) in &normal {
        let base = if info["vehicle"] == "E8" { &e8 } else { &e9 };
        let mut ratios = Vec::new();
        for (j, scale) in [0.89, 1.10].into_iter().enumerate() {
            let mut off = base.clone();
            off.k *= scale;
            let r = run(file, &off);
            let ratio = implied_k_over_m(&r, &off).map(|km| km / (base.k / base.mass));
            let shown = ratio.map_or(String::new(), |x| format!(", k/m {x:.4} of the file's"));
            println!("{file}: k × {scale}: {}{shown}", r.verdict);
            match (r.verdict.as_str(), ratio) {
                ("k" | "mass", Some(x)) => {
                    named[j] += 1;
                    ratios.push(x);
                }
                ("none", _) => {}
                (v, _) => wrong.push(format!("{file}: k × {scale} named {v}: {}", r.explanation)),
            }
        }
        if let [a, b] = ratios[..] {
            if (a / b - 1.0).abs() > 0.023 {
                wrong.push(format!("{file}: k/m {a:.4} and {b:.4} of the file's"));
            }
        }
    }
    println!(
        "a parameter named: k × 0.89 on {} of {}, k × 1.10 on {} of {}",
        named[0],
        normal.len(),
        named[1],
        normal.len()
    );
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
    for n in named {
        assert!(
            2 * n > normal.len(),
            "a parameter named on {n} of {} flights",
            normal.len()
        );
    }
}

/// Two damaged rotors `a` and `b`, emulated on the normal flights: their
/// logged commands raised by 1/√(1+δ), δ = −0.2, so that each of them
/// gives (1+δ) of the thrust and the drag torque its command implies, as
/// a propeller cut short does. Without roll or pitch in the log the hover
/// balance is the evidence: the mean moment of two rotors side by side
/// points between them, and two opposite ones leave a yaw moment that a
/// wrong k does not; the total thrust falls by what two such rotors make
/// up. No rotor other than `a` or `b`, and no stronger rotor, is ever
/// named (as `motor`, or as the second rotor `motor_2` of a pair); no
/// wind carries the thrust deficit; and a damaged rotor is named on most
/// flights, both of them (a pair, `motor_2`) on most too.
fn two_emulated_damaged_rotors_are_named(a: usize, b: usize) {
    let truth: Value = serde_json::from_str(&read("truth.json")).unwrap();
    let e8 = Params::from_json_str(&read("params_E8.json"), "params_E8.json").unwrap();
    let e9 = Params::from_json_str(&read("params_E9.json"), "params_E9.json").unwrap();
    let delta: f64 = -0.2;
    let raise = (1.0 + delta).powf(-0.5);
    let mut wrong = Vec::new();
    let (mut flights, mut named, mut both) = (0, 0, 0);
    for (file, info) in truth["logs"].as_object().unwrap() {
        if info["family"] != "normal" {
            continue;
        }
        let params = if info["vehicle"] == "E8" { &e8 } else { &e9 };
        let mut log = Log::read_for(&read(file), file, None, Some(params)).unwrap();
        for w in &mut log.w {
            w[a - 1] *= raise;
            w[b - 1] *= raise;
        }
        let r = diagnose(&log, params, Options::default()).unwrap();
        flights += 1;
        let p = verdict_params(&r);
        let rotor_of =
            |m: &str, d: &str| p.and_then(|p| Some((p.get(m)?.as_u64()?, p.get(d)?.as_f64()?)));
        let rotor = rotor_of("motor", "delta");
        let second = rotor_of("motor_2", "delta_2");
        println!(
            "{file} with rotors {a} and {b} at δ = {delta}: {} {rotor:?} {second:?}",
            r.verdict
        );
        let weak = |x: Option<(u64, f64)>| matches!(x, Some((m, d)) if (m == a as u64 || m == b as u64) && d < 0.0);
        match r.verdict.as_str() {
            "motor_imbalance" if weak(rotor) && (second.is_none() || weak(second)) => {
                named += 1;
                both += usize::from(second.is_some());
            }
            "motor_imbalance" => wrong.push(format!("{file}: rotors {rotor:?} {second:?}")),
            "wind" => wrong.push(format!("{file}: wind: {}", r.explanation)),
            _ => {}
        }
    }
    println!("a damaged rotor named on {named} of {flights}, both on {both}");
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
    assert!(
        2 * named > flights,
        "a damaged rotor named on {named} of {flights}"
    );
    assert!(
        2 * both > flights,
        "both damaged rotors named on {both} of {flights}"
    );
}

/// Rotors 1 and 4 (CrazyPAD's M1 and M2), side by side.
#[test]
fn two_weak_rotors_emulated_on_real_flights_are_named_as_them_not_as_wind() {
    two_emulated_damaged_rotors_are_named(1, 4);
}

/// Rotors 1 and 3 (CrazyPAD's M1 and M3, as the dataset's taped pair),
/// opposite each other.
#[test]
fn two_opposite_damaged_rotors_emulated_on_real_flights_are_named_as_them() {
    two_emulated_damaged_rotors_are_named(1, 3);
}
