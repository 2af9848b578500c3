//! `quadlab fly --monte-carlo N --fit FIT.json` end to end (issue 8): a real
//! bench file fitted with `quadlab fit --json`, its covariance in the fit
//! document, the bands file's columns, bands around the flight of the
//! estimates, and bad options that name what is wrong.

mod common;
use common::*;
use std::path::{Path, PathBuf};

const BENCH: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../tests/data/bench/rcbenchmark-strawson2018/a1_7.csv"
);

/// A thrust-speed fit of a real bench log, as FIT.json.
fn fit(d: &Path) -> PathBuf {
    let o = run(d, &["fit", BENCH, "--kind", "thrust-speed", "--json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let se = v["stderr"]["k"].as_f64().unwrap();
    let cov = v["covariance"][0][0].as_f64().unwrap();
    assert!((cov - se * se).abs() <= 1e-9 * se * se, "{cov} vs {se}²");
    assert_eq!(v["param_order"], serde_json::json!(["k"]));
    let p = d.join("fit.json");
    std::fs::write(&p, &o.stdout).unwrap();
    p
}

#[test]
fn bands_surround_the_flight_of_the_estimates() {
    let d = dir("bands");
    let f = fit(&d);
    let o = run(
        &d,
        &[
            "fly",
            "--params",
            "luukkonen-450",
            "--scenario",
            "step-z",
            "--duration",
            "2",
            "--out",
            "x.csv",
            "--monte-carlo",
            "200",
            "--fit",
            f.to_str().unwrap(),
            "--channels",
            "z,vz,w1",
        ],
    );
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{out}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(out.contains("monte carlo: 200 runs"), "{out}");
    assert!(out.contains("x.bands.csv"), "{out}");
    let (h, bands) = read_csv(&d.join("x.bands.csv"));
    assert_eq!(
        h,
        [
            "t", "z_p05", "z_p50", "z_p95", "vz_p05", "vz_p50", "vz_p95", "w1_p05", "w1_p50",
            "w1_p95"
        ]
    );
    let (fh, flight) = read_csv(&d.join("x.csv"));
    let zc = fh.iter().position(|c| c == "z").unwrap();
    // The grid is every controller update here (1001 of them at 500 Hz).
    assert_eq!(bands.len(), flight.len());
    let mut inside = 0;
    for (b, r) in bands.iter().zip(&flight) {
        assert_eq!(b[0], r[0]);
        assert!(b[1] <= b[2] && b[2] <= b[3]);
        if b[1] <= r[zc] && r[zc] <= b[3] {
            inside += 1;
        }
    }
    assert!(
        inside as f64 > 0.9 * bands.len() as f64,
        "{inside} of {}",
        bands.len()
    );
    // The thrust's uncertainty widens z after the step.
    let width = bands.iter().map(|b| b[3] - b[1]).fold(0.0, f64::max);
    assert!(width > 0.0);
}

#[test]
fn bad_monte_carlo_options_name_the_problem() {
    let d = dir("bad");
    let f = fit(&d);
    let f = f.to_str().unwrap();
    let base = [
        "fly",
        "--params",
        "luukkonen-450",
        "--scenario",
        "hover",
        "--out",
        "x.csv",
    ];
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["--monte-carlo", "10"], "needs --fit"),
        (vec!["--fit", f], "belongs to --monte-carlo"),
        (
            vec!["--monte-carlo", "0", "--fit", f],
            "option --monte-carlo",
        ),
        (
            vec!["--monte-carlo", "ten", "--fit", f],
            "option --monte-carlo",
        ),
        (
            vec!["--monte-carlo", "5", "--fit", f, "--channels", "z,alt"],
            "unknown channel 'alt'",
        ),
        (
            vec!["--monte-carlo", "5", "--fit", f, "--bands", "x.csv"],
            "must differ from --out",
        ),
        (
            vec!["--monte-carlo", "5", "--fit", "nope.json"],
            "nope.json",
        ),
    ];
    for (extra, want) in cases {
        let mut args: Vec<&str> = base.to_vec();
        args.extend(extra.iter());
        let o = run(&d, &args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{args:?} succeeded");
        assert!(err.contains(want), "{args:?}: {err}");
        assert!(err.lines().count() <= 3, "{err}");
    }
    // A fit whose kind does not map onto the flight model.
    let o = run(&d, &["fit", BENCH, "--kind", "thrust-pwm", "--json"]);
    assert!(o.status.success());
    std::fs::write(d.join("pwm.json"), &o.stdout).unwrap();
    let mut args: Vec<&str> = base.to_vec();
    args.extend(["--monte-carlo", "5", "--fit", "pwm.json"]);
    let o = run(&d, &args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("thrust-pwm"), "{err}");
}

#[test]
fn fly_json_carries_the_monte_carlo_summary() {
    let d = dir("mcjson");
    let f = fit(&d);
    let o = run(
        &d,
        &[
            "fly",
            "--params",
            "luukkonen-450",
            "--scenario",
            "step-z",
            "--duration",
            "1.5",
            "--out",
            "x.csv",
            "--monte-carlo",
            "20",
            "--seed",
            "7",
            "--fit",
            f.to_str().unwrap(),
            "--channels",
            "z,w1",
            "--json",
        ],
    );
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).expect("one JSON document on stdout");
    let mc = &v["monte_carlo"];
    assert_eq!(mc["runs"], 20, "{mc}");
    assert_eq!(mc["seed"], 7, "{mc}");
    assert_eq!(mc["channels"], serde_json::json!(["z", "w1"]), "{mc}");
    assert_eq!(mc["bands"], "x.bands.csv", "{mc}");
    assert!(
        mc["widest_band"]["z"]["width"]
            .as_f64()
            .is_some_and(|w| w > 0.0),
        "{mc}"
    );
    let (header, rows) = read_csv(&d.join("x.bands.csv"));
    assert_eq!(header.len(), 7, "{header:?}");
    assert_eq!(mc["times"].as_u64(), Some(rows.len() as u64));
}
