//! `quadlab fly` end to end (FORMATS §5): output columns, summary, the log
//! replayed by `quadlab simulate`, and bad input that names what is wrong.

mod common;
use common::*;

#[test]
fn step_z_writes_the_trajectory_with_commands_and_prints_metrics() {
    let d = dir("stepz");
    let o = run(
        &d,
        &[
            "fly",
            "--params",
            "luukkonen-450",
            "--scenario",
            "step-z",
            "--out",
            "z.csv",
        ],
    );
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    assert!(
        out.contains("10.000 s flown") && out.contains("5001 rows"),
        "{out}"
    );
    assert!(
        out.contains("step z 1 -> 2 at t = 1 s")
            && out.contains("overshoot")
            && out.contains("settling (2 %)"),
        "{out}"
    );
    assert!(out.contains("room: none"), "{out}");
    let (h, rows) = read_csv(&d.join("z.csv"));
    let want = [
        "t", "x", "y", "z", "vx", "vy", "vz", "roll", "pitch", "yaw", "p", "q", "r", "w1", "w2",
        "w3", "w4",
    ];
    assert_eq!(h, want);
    assert_eq!(rows.len(), 5001);
    assert!((rows[0][3] - 1.0).abs() < 1e-12 && (rows[5000][3] - 2.0).abs() < 0.01);
    assert!((rows[5000][0] - 10.0).abs() < 1e-9);
    let w_max = (2.0_f64 * 0.468 * 9.81 / (4.0 * 2.98e-6)).sqrt();
    for r in &rows {
        for w in &r[13..17] {
            assert!((0.0..=w_max + 1e-9).contains(w), "{w}");
        }
    }
}

#[test]
fn the_log_replayed_by_simulate_gives_the_same_flight() {
    // The w1..w4 columns are the commands held to the next row: fed to
    // `simulate` as an inputs file (extra columns are ignored) from the same
    // initial state, they fly the same trajectory.
    let d = dir("replay");
    let o = run(
        &d,
        &[
            "fly",
            "--params",
            "luukkonen-450",
            "--scenario",
            "step-xy",
            "--duration",
            "3",
            "--out",
            "f.csv",
        ],
    );
    assert!(o.status.success(), "{}", text(&o).1);
    std::fs::write(d.join("init.json"), r#"{"z": 1}"#).unwrap();
    let o = run(
        &d,
        &[
            "simulate",
            "--params",
            "luukkonen-450",
            "--inputs",
            "f.csv",
            "--init",
            "init.json",
            "--out",
            "s.csv",
        ],
    );
    assert!(o.status.success(), "{}", text(&o).1);
    let (_, fly) = read_csv(&d.join("f.csv"));
    let (_, sim) = read_csv(&d.join("s.csv"));
    assert_eq!(fly.len(), sim.len());
    for (a, b) in fly.iter().zip(&sim) {
        for j in 0..13 {
            assert!(
                (a[j] - b[j]).abs() < 1e-9,
                "column {j}: {} vs {}",
                a[j],
                b[j]
            );
        }
    }
    assert!(fly.last().unwrap()[1] > 0.9, "it flew the step");
}

#[test]
fn room_tour_and_the_other_scenarios_fly() {
    let d = dir("tour");
    let o = run(
        &d,
        &[
            "fly",
            "--params",
            "luukkonen-450",
            "--scenario",
            "room-tour",
            "--out",
            "t.csv",
        ],
    );
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    assert!(
        out.contains("all 9 waypoints reached")
            && out.contains("collisions: none")
            && out.contains("min clearance"),
        "{out}"
    );
    for sc in ["hover", "step-xy", "vrml-sequence"] {
        let o = run(
            &d,
            &[
                "fly",
                "--params",
                "testbench-1200",
                "--scenario",
                sc,
                "--out",
                "o.csv",
            ],
        );
        let (out, err) = text(&o);
        assert!(
            o.status.success() && out.contains("collisions: none"),
            "{sc}: {out} {err}"
        );
    }
}

#[test]
fn wind_pushes_only_the_plant_and_the_integral_holds_it() {
    let d = dir("wind");
    let o = run(
        &d,
        &[
            "fly",
            "--params",
            "luukkonen-450",
            "--scenario",
            "hover",
            "--wind",
            "0,0.3,0",
            "--out",
            "w.csv",
        ],
    );
    assert!(o.status.success(), "{}", text(&o).1);
    let (_, rows) = read_csv(&d.join("w.csv"));
    let peak = rows.iter().map(|r| r[2].abs()).fold(0.0, f64::max);
    let after = rows
        .iter()
        .filter(|r| r[0] >= 5.0)
        .map(|r| (r[1].powi(2) + r[2].powi(2) + (r[3] - 1.0).powi(2)).sqrt())
        .fold(0.0, f64::max);
    assert!(
        peak > 0.03 && after < 0.02,
        "peak {peak}, after 5 s {after}"
    );
}

#[test]
fn a_scenario_file_a_controller_file_and_a_collision() {
    let d = dir("files");
    std::fs::write(
        d.join("wall.json"),
        r#"{"name": "into-the-wall", "duration": 6, "init": {"z": 1}, "setpoints": [{"t": 0, "x": 3}]}"#,
    )
    .unwrap();
    std::fs::write(d.join("slow.json"), r#"{"position": {"max_speed": 0.5}}"#).unwrap();
    let o = run(
        &d,
        &[
            "fly",
            "--params",
            "luukkonen-450",
            "--scenario",
            "wall.json",
            "--controller",
            "slow.json",
            "--out",
            "c.csv",
            "--save-controller",
            "used.json",
        ],
    );
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    assert!(
        out.contains("scenario into-the-wall")
            && out.contains("end: collision at t = ")
            && out.contains("the wall at x+"),
        "{out}"
    );
    let (_, rows) = read_csv(&d.join("c.csv"));
    // The speed asked is limited to 0.5 m/s (the speed flown may run up to a
    // third over it while the integral makes up the lag of getting going;
    // with the default 1 m/s it would reach more than 1 m/s).
    let vmax = rows.iter().map(|r| r[4]).fold(0.0, f64::max);
    assert!(
        vmax > 0.45 && vmax < 0.7,
        "the controller file's speed limit: {vmax}"
    );
    let used = std::fs::read_to_string(d.join("used.json")).unwrap();
    assert!(used.contains("\"max_speed\": 0.5"), "{used}");
    // The saved file reads back.
    let o = run(
        &d,
        &[
            "fly",
            "--params",
            "luukkonen-450",
            "--scenario",
            "hover",
            "--controller",
            "used.json",
            "--duration",
            "0.5",
            "--out",
            "h.csv",
        ],
    );
    assert!(o.status.success(), "{}", text(&o).1);
    // Flying on through the wall.
    let o = run(
        &d,
        &[
            "fly",
            "--params",
            "luukkonen-450",
            "--scenario",
            "wall.json",
            "--continue",
            "--out",
            "c.csv",
        ],
    );
    let (out, _) = text(&o);
    assert!(
        o.status.success()
            && out.contains("end: duration reached")
            && out.contains("collisions: 1"),
        "{out}"
    );
}

#[test]
fn bad_input_is_a_short_message_naming_the_problem() {
    let d = dir("bad");
    std::fs::write(
        d.join("s1.json"),
        r#"{"duration": 5, "setpoints": [{"t": 0, "z": "high"}]}"#,
    )
    .unwrap();
    std::fs::write(
        d.join("s2.json"),
        "{\"duration\": 5,\n \"waypoints\": [{\"x\": 1,}]}",
    )
    .unwrap();
    std::fs::write(d.join("c1.json"), r#"{"attitude": {"roll": {"kp": -3}}}"#).unwrap();
    std::fs::write(d.join("c2.json"), r#"{"attitude": {"yaw": {"kd": 1e999}}}"#).unwrap();
    std::fs::write(d.join("c3.json"), r#"{"position": {"ki": "NaN"}}"#).unwrap();
    std::fs::write(d.join("c4.json"), r#"{"altitude": {"gain": 2}}"#).unwrap();
    let base = ["fly", "--params", "luukkonen-450", "--out", "x.csv"];
    // A bad file is bad input (exit 1); a bad option is a usage error (2).
    let cases: Vec<(Vec<&str>, i32, &str)> = vec![
        (vec!["--scenario", "hoover"], 2, "unknown scenario 'hoover' (built-in scenarios: hover, step-z, step-xy, vrml-sequence, room-tour, manual"),
        (vec!["--scenario", "s1.json"], 1, "s1.json: key 'setpoints[0].z': expected a finite number"),
        (vec!["--scenario", "s2.json"], 1, "s2.json:2:"),
        (vec!["--scenario", "hover", "--controller", "c1.json"], 1, "c1.json: key 'attitude.roll.kp': must be finite and >= 0, found -3"),
        (vec!["--scenario", "hover", "--controller", "c2.json"], 1, "key 'attitude.yaw.kd'"),
        (vec!["--scenario", "hover", "--controller", "c3.json"], 1, "c3.json: key 'position.ki': expected a finite number"),
        (vec!["--scenario", "hover", "--controller", "c4.json"], 1, "c4.json: key 'altitude.gain': unknown key"),
        (vec!["--scenario", "hover", "--controller", "none.json"], 1, "none.json: cannot read"),
        (vec!["--scenario", "hover", "--wind", "0,0.3"], 2, "option --wind"),
        (vec!["--scenario", "hover", "--wind", "a,b,c"], 2, "option --wind"),
        (vec!["--scenario", "hover", "--rate", "1"], 2, "option --rate"),
        (vec!["--scenario", "hover", "--duration", "0"], 2, "option --duration"),
        (vec!["--scenario", "hover", "--speed", "2"], 2, "unknown option --speed"),
        (vec![], 2, "missing required option --scenario"),
    ];
    for (extra, code, want) in cases {
        let mut args: Vec<&str> = base.to_vec();
        args.extend(extra.iter());
        let o = run(&d, &args);
        let (out, err) = text(&o);
        assert_eq!(o.status.code(), Some(code), "{args:?}: {out} {err}");
        assert!(err.contains(want), "{args:?}: {err} / {want}");
        assert!(
            err.lines().count() <= 3 && !err.contains("panicked"),
            "{err}"
        );
    }
    assert!(!d.join("x.csv").exists(), "nothing written on bad input");
}

#[test]
fn a_roll_step_on_the_hinge_x_bench_settles_and_nothing_else_moves() {
    let d = dir("rig");
    // `fly --params luukkonen-450 ARGS --json`.
    let fly_with = |args: &[&str]| {
        let mut all = vec!["fly", "--params", "luukkonen-450", "--json"];
        all.extend_from_slice(args);
        run(&d, &all)
    };
    let fly = |rig: &str, out: &str| {
        let o = fly_with(&["--scenario", "step-roll", "--rig", rig, "--out", out]);
        let (stdout, err) = text(&o);
        assert!(o.status.success(), "{err}");
        serde_json::from_str::<serde_json::Value>(&stdout).expect("JSON on stdout")
    };
    let j = fly("hinge-x", "x.csv");
    assert_eq!(j["rig"], "hinge-x");
    assert_eq!(j["room"], false, "a bench flies no room");
    assert_eq!(j["end"]["reason"], "duration");
    let steps = j["steps"].as_array().unwrap();
    assert_eq!(steps.len(), 2, "{steps:?}");
    for (s, to) in steps.iter().zip([0.3, 0.0]) {
        assert_eq!(
            (s["channel"].as_str(), s["to"].as_f64()),
            (Some("roll"), Some(to))
        );
        assert!(s["settling_time"].as_f64().is_some_and(|t| t < 2.0), "{s}");
        assert!(
            s["steady_state_error"].as_f64().unwrap().abs() < 0.01,
            "{s}"
        );
    }
    let (h, rows) = read_csv(&d.join("x.csv"));
    assert_eq!(h[7], "roll");
    assert_eq!(rows.len(), 4001);
    let at = |t: f64| rows.iter().find(|r| r[0] >= t - 1e-9).unwrap();
    assert!(
        (at(3.9)[7] - 0.3).abs() < 0.01,
        "roll held at 0.3: {}",
        at(3.9)[7]
    );
    // The pivot at (0, 0, 1), level in pitch, no heading: exactly.
    for r in &rows {
        assert_eq!(&r[1..7], &[0.0, 0.0, 1.0, 0.0, 0.0, 0.0]);
        for j in [8, 9, 11, 12] {
            assert!(r[j].abs() < 1e-12, "column {}: {}", h[j], r[j]);
        }
    }
    // On hinge-y roll is held: no roll step to measure, and no roll.
    let j = fly("hinge-y", "y.csv");
    assert_eq!(j["steps"].as_array().map(Vec::len), Some(0), "{j}");
    let (_, rows) = read_csv(&d.join("y.csv"));
    assert!(rows.iter().all(|r| r[7] == 0.0));
    // Free flight says nothing of a rig (the contract's JSON).
    let o = fly_with(&["--scenario", "hover", "--duration", "0.1", "--out", "f.csv"]);
    let j: serde_json::Value = serde_json::from_str(&text(&o).0).unwrap();
    assert!(j.get("rig").is_none(), "{j}");
    // The Monte Carlo flies free flight only.
    let o = fly_with(&[
        "--scenario",
        "hover",
        "--rig",
        "gimbal",
        "--out",
        "g.csv",
        "--monte-carlo",
        "4",
        "--fit",
        "k.json",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).1.contains("option --rig"), "{}", text(&o).1);
}
