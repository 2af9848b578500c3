//! `quadlab diagnose` as FORMATS §5 describes it: the JSON's keys, the
//! extended parameters file, and the answers to bad input.

mod common;
use common::*;
use quadlab_core::diagnosis::synth::{bench_log, controlled_flight_log, Noise, SynthOptions};
use quadlab_core::effects::{MotorLag, PendulumOffset};
use quadlab_core::{Params, Rig};
use serde_json::Value;

#[test]
fn json_names_the_hidden_effect_and_out_params_extends_the_model() {
    let d = dir("json");
    let base = Params::preset("luukkonen-450-nodrag").unwrap();
    let mut plant = base.clone();
    plant.effects.motor_lag = Some(MotorLag { tau_m: 0.05 });
    let log = controlled_flight_log(
        &plant,
        &base,
        &SynthOptions::new(200.0, 24.0, Noise::TYPICAL, 5),
    )
    .unwrap();
    let log_path = d.join("flight.csv");
    std::fs::write(&log_path, log).unwrap();
    let ext = d.join("extended.json");
    let (code, out, err) = quadlab(&[
        "diagnose",
        log_path.to_str().unwrap(),
        "--params",
        "luukkonen-450-nodrag",
        "--json",
        "--out-params",
        ext.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let j: Value = serde_json::from_str(&out).expect("JSON on stdout");
    assert_eq!(j["verdict"], "motor_lag", "{out}");
    let gain = j["gain"].as_f64().unwrap();
    let (b, e) = (
        j["baseline_error"].as_f64().unwrap(),
        j["extended_error"].as_f64().unwrap(),
    );
    assert!(
        gain > 0.0 && (gain - (1.0 - e / b)).abs() < 1e-9,
        "gain = 1 − extended/baseline"
    );
    let effects = j["effects"].as_array().unwrap();
    assert_eq!(effects[0]["name"], "motor_lag");
    let tau = effects[0]["params"]["tau_m"].as_f64().unwrap();
    assert!((tau - 0.05).abs() < 0.005, "tau_m = {tau}");
    for e in effects {
        assert!(e["gain"].is_number() && e["score"].is_number() && e["params"].is_object());
    }
    assert!(effects.len() >= 8, "every candidate tried is listed");
    assert!(j["explanation"].as_str().unwrap().contains("lag"));
    assert!(j["metric"].is_string());
    assert_eq!(j["extended_effects"][0], "motor_lag");
    // The extended model loads as a parameters file and holds the effect.
    let p = Params::from_json_str(&std::fs::read_to_string(&ext).unwrap(), "ext").unwrap();
    assert!((p.effects.motor_lag.unwrap().tau_m - tau).abs() < 1e-12);
    // The readable report says the same.
    let (code, out, _) = quadlab(&[
        "diagnose",
        log_path.to_str().unwrap(),
        "--params",
        "luukkonen-450-nodrag",
    ]);
    assert_eq!(code, 0);
    assert!(out.starts_with("verdict: motor_lag"), "{out}");
}

#[test]
fn a_bench_log_without_an_effect_gives_none() {
    let d = dir("none");
    let base = Params::preset("testbench-1200").unwrap();
    let log = bench_log(
        &base,
        &base,
        Rig::HingeX,
        &SynthOptions::new(250.0, 20.0, Noise::TYPICAL, 9),
    );
    let path = d.join("hinge.csv");
    std::fs::write(&path, log).unwrap();
    let (code, out, err) = quadlab(&[
        "diagnose",
        path.to_str().unwrap(),
        "--params",
        "testbench-1200",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let j: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(j["verdict"], "none");
    assert_eq!(j["gain"].as_f64(), Some(0.0));
    assert_eq!(j["extended_error"], j["baseline_error"]);
    assert!(
        !j["effects"].as_array().unwrap().is_empty(),
        "the candidates tried are listed"
    );
    // With a hidden pendulum offset and --rig overriding the file's rig.
    let mut plant = base.clone();
    plant.effects.pendulum_offset = Some(PendulumOffset { d: 0.02 });
    let log = bench_log(
        &plant,
        &base,
        Rig::HingeY,
        &SynthOptions::new(250.0, 20.0, Noise::TYPICAL, 9),
    );
    let log = log.replace("# rig: hinge-y\n", "# rig: free\n");
    std::fs::write(&path, log).unwrap();
    let (code, out, err) = quadlab(&[
        "diagnose",
        path.to_str().unwrap(),
        "--params",
        "testbench-1200",
        "--json",
        "--rig",
        "hinge-y",
    ]);
    assert_eq!(code, 0, "{err}");
    let j: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(j["verdict"], "pendulum_offset", "{out}");
}

#[test]
fn bad_logs_and_parameters_are_explained_without_panic() {
    let d = dir("bad");
    let good_rows = |header: &str, row: &dyn Fn(f64) -> String| {
        let mut s = format!("{header}\n");
        for i in 0..200 {
            s.push_str(&row(i as f64 * 0.01));
            s.push('\n');
        }
        s
    };
    let cases: Vec<(&str, String, Vec<&str>, &str)> = vec![
        (
            "noinput.csv",
            good_rows("t,roll,p", &|t| format!("{t},0,0")),
            vec![],
            "no inputs",
        ),
        (
            "nomeas.csv",
            good_rows("t,w1,w2,w3,w4", &|t| format!("{t},1,1,1,1")),
            vec![],
            "no measured column",
        ),
        (
            "rig.csv",
            good_rows("t,mx,pitch", &|t| format!("{t},0,0")),
            vec!["--rig", "hinge-x"],
            "rig hinge-x",
        ),
        (
            "cell.csv",
            good_rows("t,mx,roll", &|t| {
                format!(
                    "{t},0,{}",
                    if t == 0.01 {
                        "zz".to_string()
                    } else {
                        "0".to_string()
                    }
                )
            }),
            vec![],
            "cell.csv:3:3:",
        ),
        (
            "short.csv",
            good_rows("t,mx,roll", &|t| format!("{t},0,0"))
                .lines()
                .take(5)
                .collect::<Vec<_>>()
                .join("\n"),
            vec![],
            "data rows",
        ),
        (
            "rigname.csv",
            format!(
                "# rig: trampoline\n{}",
                good_rows("t,mx,roll", &|t| format!("{t},0,0"))
            ),
            vec![],
            "unknown rig",
        ),
    ];
    for (name, text, extra, want) in cases {
        let path = d.join(name);
        std::fs::write(&path, text).unwrap();
        let mut args = vec![
            "diagnose",
            path.to_str().unwrap(),
            "--params",
            "testbench-1200",
        ];
        args.extend(extra);
        let (code, _, err) = quadlab(&args);
        assert_ne!(code, 0, "{name}");
        assert!(!err.contains("panicked"), "{name}: {err}");
        assert!(err.contains(want), "{name}: {err:?} should say {want:?}");
        assert!(err.trim_end().lines().count() <= 3, "{name}: {err}");
    }
    let p = d.join("p.json");
    std::fs::write(&p, r#"{"mass":0,"arm":1,"k":1,"b":1,"inertia":[1,1,1]}"#).unwrap();
    let (code, _, err) = quadlab(&[
        "diagnose",
        d.join("cell.csv").to_str().unwrap(),
        "--params",
        p.to_str().unwrap(),
    ]);
    assert_ne!(code, 0);
    assert!(err.contains("key 'mass'"), "{err}");
}
