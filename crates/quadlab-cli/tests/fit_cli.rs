//! `quadlab fit` and `quadlab inertia` end to end (FORMATS §5): JSON keys,
//! the readable table, `--out-params` merging, `--diagnose`, and bad input
//! (exit code non-zero, a short message naming the problem).

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_quadlab");

fn data(rel: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/data/bench")
        .join(rel)
        .to_string_lossy()
        .into_owned()
}

fn run(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().expect("run quadlab")
}

fn ok_json(args: &[&str]) -> Value {
    let out = run(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("{args:?}: {e}: {}", String::from_utf8_lossy(&out.stdout)))
}

fn fails(args: &[&str]) -> String {
    let out = run(args);
    assert!(!out.status.success(), "{args:?} should fail");
    let e = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(e.lines().count() <= 4, "a short message: {e}");
    e
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("quadlab-fit-cli-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn json_has_the_contract_keys_for_every_kind_on_real_files() {
    let a17 = data("rcbenchmark-strawson2018/a1_7.csv");
    let cf = data("crazyflie-bitcraze2021/cf21_stock2.csv");
    for (file, kind, keys) in [
        (&a17, "thrust-pwm", &["kHa", "kHb"][..]),
        (&a17, "thrust-pwm2", &["c2", "c1", "c0"][..]),
        (&a17, "thrust-speed", &["k"][..]),
        (&a17, "drag-power", &["k_D"][..]),
        (&a17, "power", &["c", "P0"][..]),
        (&cf, "thrust-speed", &["k"][..]),
        (&cf, "motor-step", &["K", "T"][..]),
    ] {
        // The Crazyflie log has no time column: motor-step's T (s) needs
        // the sample period.
        let dt: &[&str] = if kind == "motor-step" {
            &["--dt", "0.01"]
        } else {
            &[]
        };
        let v = ok_json(&[&["fit", file.as_str(), "--kind", kind, "--json"][..], dt].concat());
        assert_eq!(v["kind"], kind);
        for k in keys {
            assert!(v["params"][k].is_number(), "{kind} params.{k}: {v}");
            assert!(v["stderr"][k].as_f64().unwrap() > 0.0, "{kind} stderr.{k}");
        }
        assert!(v["rmse"].as_f64().unwrap() > 0.0);
        assert!(v["n"].as_u64().unwrap() >= 5);
    }
    // Per rotor: the Crazyflie's weight is divided by 4.
    let v = ok_json(&["fit", &cf, "--kind", "thrust-speed", "--json"]);
    assert_eq!(v["rotors_per_cell"], 4);
    let k = v["params"]["k"].as_f64().unwrap();
    assert!((1e-8..4e-8).contains(&k), "{k}");
}

#[test]
fn readable_table() {
    let out = run(&[
        "fit",
        &data("rcbenchmark-strawson2018/a1_7.csv"),
        "--kind",
        "thrust-pwm",
    ]);
    assert!(out.status.success());
    let s = String::from_utf8_lossy(&out.stdout);
    for want in [
        "kHa",
        "kHb",
        "±",
        "N/µs",
        "95 % interval",
        "RMSE",
        "R²",
        "n 10",
        "preferred: thrust-pwm2",
    ] {
        assert!(s.contains(want), "missing {want:?} in\n{s}");
    }
}

#[test]
fn out_params_merges_and_keeps_every_key() {
    let dir = tmp("merge");
    let p = dir.join("P.json");
    let ps = p.to_string_lossy().into_owned();
    let a17 = data("rcbenchmark-strawson2018/a1_7.csv");
    // No P.json and no base: refused, nothing written.
    let e = fails(&["fit", &a17, "--kind", "thrust-speed", "--out-params", &ps]);
    assert!(e.contains("--params BASE"), "{e}");
    assert!(!p.exists());
    // Start from a preset.
    let v = ok_json(&[
        "fit",
        &a17,
        "--kind",
        "thrust-speed",
        "--json",
        "--out-params",
        &ps,
        "--params",
        "luukkonen-450",
    ]);
    let k = v["params"]["k"].as_f64().unwrap();
    let mut file: Value = serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
    assert_eq!(file["k"].as_f64().unwrap(), k);
    assert_eq!(file["mass"].as_f64().unwrap(), 0.468);
    // An unknown key survives later merges.
    file["color"] = Value::String("red".into());
    std::fs::write(&p, serde_json::to_string(&file).unwrap()).unwrap();
    let v = ok_json(&[
        "fit",
        &a17,
        "--kind",
        "thrust-pwm",
        "--json",
        "--out-params",
        &ps,
    ]);
    let file: Value = serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
    assert_eq!(file["color"], "red");
    assert_eq!(file["k"].as_f64().unwrap(), k, "k kept");
    assert_eq!(file["pwm"]["kHa"], v["params"]["kHa"]);
    assert_eq!(file["pwm"]["kHb"], v["params"]["kHb"]);
    assert!(file["effects"]["linear_drag"].is_object(), "effects kept");
    // Inertia: one component replaced.
    let h = dir.join("hinge.csv");
    let mut text = String::from("# rig: hinge-y\n# moment: 0.125\nt,pitch\n");
    for i in 0..60 {
        let t = i as f64 * 0.01;
        text.push_str(&format!("{t},{}\n", 0.5 * (0.125 / 0.02) * t * t));
    }
    std::fs::write(&h, text).unwrap();
    ok_json(&[
        "fit",
        &h.to_string_lossy(),
        "--kind",
        "inertia-step",
        "--json",
        "--out-params",
        &ps,
    ]);
    let file: Value = serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
    let i = file["inertia"].as_array().unwrap();
    assert!((i[1].as_f64().unwrap() - 0.02).abs() < 1e-9, "{file}");
    assert_eq!(i[0].as_f64().unwrap(), 4.856e-3);
    // A kind without a key in the parameters file is refused.
    let e = fails(&["fit", &a17, "--kind", "thrust-pwm2", "--out-params", &ps]);
    assert!(e.contains("no key in the parameters file"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn diagnose_reports_what_the_crazyflie_fits_miss() {
    let cf = data("crazyflie-bitcraze2021/cf21_stock2.csv");
    for kind in ["thrust-speed", "thrust-pwm"] {
        let v = ok_json(&["fit", &cf, "--kind", kind, "--json", "--diagnose"]);
        let m = &v["misses"];
        let verdict = m["verdict"].as_str().unwrap();
        let gain = m["gain"].as_f64().unwrap();
        println!(
            "cf21_stock2 {kind}: misses {verdict}, held-out gain {gain:.2}, extended {}",
            m["extended_effects"]
        );
        assert_ne!(verdict, "none");
        assert!(gain > 0.3 && gain < 1.0);
        let (b, e) = (
            m["baseline_error"].as_f64().unwrap(),
            m["extended_error"].as_f64().unwrap(),
        );
        assert!((1.0 - e / b - gain).abs() < 1e-12);
        assert!(m["effects"].as_array().unwrap().len() >= 5);
        assert!(m["metric"].as_str().unwrap().contains("held-out"));
    }
    let out = run(&["fit", &cf, "--kind", "thrust-speed", "--diagnose"]);
    let s = String::from_utf8_lossy(&out.stdout);
    assert!(
        s.contains("what the fit misses") && s.contains("verdict:"),
        "{s}"
    );
}

#[test]
fn motor_constants_and_power_report() {
    let files: Vec<String> = [
        "a1_7", "a1_11", "a2_7", "a2_11", "a5_7", "a5_11", "a8_7", "a8_11",
    ]
    .iter()
    .map(|n| data(&format!("rcbenchmark-strawson2018/{n}.csv")))
    .collect();
    let mut args: Vec<&str> = vec!["fit"];
    args.extend(files.iter().map(String::as_str));
    args.extend(["--kind", "motor-constants", "--json"]);
    let v = ok_json(&args);
    let kv = v["Kv_rpm_per_V"].as_f64().unwrap();
    assert!((2200.0..2700.0).contains(&kv), "{kv}");
    assert!(v["params"]["R"].as_f64().unwrap() > 0.0);
    let e = fails(&["fit", &files[0], &files[1], "--kind", "thrust-speed"]);
    assert!(e.contains("takes one file"), "{e}");
    // Hover report of a 600 g 5-inch quad on a 3S 1300 mAh battery.
    let v = ok_json(&[
        "fit",
        &files[1],
        "--kind",
        "power",
        "--json",
        "--mass",
        "0.6",
        "--prop-diameter",
        "0.127",
        "--battery-mah",
        "1300",
        "--battery-voltage",
        "11.1",
    ]);
    let h = &v["hover"];
    let p = h["electrical_power"].as_f64().unwrap();
    let t = h["flight_time_s"].as_f64().unwrap();
    println!(
        "5-inch hover: {p:.1} W, {:.1} min, v_h {:.2} m/s",
        t / 60.0,
        h["induced_velocity"]
    );
    assert!((40.0..300.0).contains(&p), "{p}");
    assert!((t - 0.8 * 1.3 * 11.1 * 3600.0 / p).abs() < 1e-6 * t);
}

#[test]
fn bad_input_is_a_short_message() {
    let dir = tmp("bad");
    let w = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p.to_string_lossy().into_owned()
    };
    let f = w("nothrust.csv", "pwm,w\n1000,0\n1100,100\n1200,200\n");
    let e = fails(&["fit", &f, "--kind", "thrust-pwm"]);
    assert!(
        e.contains("thrust-pwm needs")
            && e.contains("missing: thrust")
            && e.contains("columns found: pwm, w"),
        "{e}"
    );
    let f = w("text.csv", "pwm,thrust\n1100,1\n1200,x\n");
    let e = fails(&["fit", &f, "--kind", "thrust-pwm"]);
    assert!(e.contains("text.csv:3:2:"), "{e}");
    let f = w("few.csv", "pwm,thrust\n1100,1\n1200,0\n");
    let e = fails(&["fit", &f, "--kind", "thrust-pwm"]);
    assert!(e.contains("too few rows"), "{e}");
    let e = fails(&["fit", &f, "--kind", "thrust"]);
    assert!(
        e.contains("unknown fit kind") && e.contains("thrust-pwm2"),
        "{e}"
    );
    let e = fails(&["fit", "--kind", "thrust-pwm"]);
    assert!(e.contains("missing FILE.csv"), "{e}");
    let e = fails(&["fit", &f]);
    assert!(e.contains("--kind"), "{e}");
    let e = fails(&[
        "fit",
        &dir.join("none.csv").to_string_lossy(),
        "--kind",
        "thrust-pwm",
    ]);
    assert!(e.contains("cannot read"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn inertia_from_parts() {
    let dir = tmp("parts");
    let p = dir.join("PARTS.json");
    let (l, mr, mm) = (0.225, 0.05, 0.06);
    std::fs::write(
        &p,
        format!(
            r#"{{"parts": [
            {{"name": "arm x", "type": "rod", "mass": {mr}, "from": [-{l}, 0, 0], "to": [{l}, 0, 0]}},
            {{"name": "arm y", "type": "rod", "mass": {mr}, "from": [0, -{l}, 0], "to": [0, {l}, 0]}},
            {{"type": "point", "mass": {mm}, "at": [{l}, 0, 0]}}, {{"type": "point", "mass": {mm}, "at": [0, {l}, 0]}},
            {{"type": "point", "mass": {mm}, "at": [-{l}, 0, 0]}}, {{"type": "point", "mass": {mm}, "at": [0, -{l}, 0]}}
            ]}}"#
        ),
    )
    .unwrap();
    let v = ok_json(&["inertia", &p.to_string_lossy(), "--json"]);
    let rod = mr * (2.0 * l) * (2.0 * l) / 12.0;
    let ixx = v["Ixx"].as_f64().unwrap();
    let izz = v["Izz"].as_f64().unwrap();
    assert!((ixx - (rod + 2.0 * mm * l * l)).abs() < 1e-12, "{v}");
    assert!((izz - (2.0 * rod + 4.0 * mm * l * l)).abs() < 1e-12, "{v}");
    assert!((v["mass"].as_f64().unwrap() - 0.34).abs() < 1e-12);
    let out = run(&["inertia", &p.to_string_lossy()]);
    assert!(String::from_utf8_lossy(&out.stdout).contains("Ixx"));
    std::fs::write(
        &p,
        r#"{"parts": [{"type": "box", "mass": 1, "size": [0.1, -0.1, 0.1]}]}"#,
    )
    .unwrap();
    let e = fails(&["inertia", &p.to_string_lossy()]);
    assert!(e.contains("key 'parts[0].size[1]'"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}
