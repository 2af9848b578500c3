//! What a new user meets first (issue 15): `quadlab help`, each command's
//! `--help` and `-h` with every option, its unit and default and an example,
//! `--version`, the exit codes (0 success, 2 usage error, 1 bad input or
//! failed work), messages on stderr and data on stdout, and an option's
//! value that never swallows a following `--flag`.

mod common;
use common::*;

/// Every command and the options its help must list.
const COMMANDS: [(&str, &[&str]); 6] = [
    (
        "simulate",
        &["--params", "--inputs", "--out", "--rig", "--dt", "--init"],
    ),
    (
        "fly",
        &[
            "--params",
            "--scenario",
            "--out",
            "--controller",
            "--wind",
            "--rate",
            "--duration",
            "--continue",
            "--save-controller",
            "--json",
            "--monte-carlo",
            "--fit",
            "--bands",
            "--seed",
            "--channels",
        ],
    ),
    (
        "fit",
        &[
            "--kind",
            "--json",
            "--diagnose",
            "--out-params",
            "--params",
            "--moment",
            "--axis",
            "--dt",
            "--eta",
            "--mass",
            "--prop-diameter",
            "--rho",
            "--g",
            "--rotors",
            "--usable",
            "--battery-wh",
            "--battery-mah",
            "--battery-voltage",
        ],
    ),
    (
        "diagnose",
        &[
            "--params",
            "--rig",
            "--json",
            "--out-params",
            "--horizon",
            "--folds",
        ],
    ),
    ("inertia", &["--json"]),
    ("presets", &[]),
];

#[test]
fn help_lists_every_command_on_stdout_and_exits_0() {
    for args in [&["help"][..], &["--help"], &["-h"]] {
        let (code, out, err) = quadlab(args);
        assert_eq!(code, 0, "{args:?}: {err}");
        assert!(err.is_empty(), "{args:?}: {err}");
        for (cmd, _) in COMMANDS {
            assert!(
                out.contains(&format!("  {cmd} ")),
                "{args:?}: {cmd} in {out}"
            );
        }
        assert!(out.contains("Exit codes"), "{out}");
    }
}

#[test]
fn each_commands_help_lists_every_option_with_an_example() {
    for (cmd, opts) in COMMANDS {
        for args in [vec![cmd, "--help"], vec![cmd, "-h"], vec!["help", cmd]] {
            let (code, out, err) = quadlab(&args);
            assert_eq!(code, 0, "{args:?}: {err}");
            assert!(out.contains(&format!("quadlab {cmd}")), "{args:?}: {out}");
            assert!(out.contains("Example"), "{args:?}: {out}");
            for o in opts {
                assert!(out.contains(&format!("{o} ")), "{args:?}: {o} in {out}");
            }
        }
    }
}

#[test]
fn help_gives_the_units_and_defaults_of_the_options() {
    let (_, out, _) = quadlab(&["simulate", "--help"]);
    assert!(
        out.contains("Integration step, s") && out.contains("[default: 0.001]"),
        "{out}"
    );
    assert!(out.contains("[default: free]"), "{out}");
    let (_, out, _) = quadlab(&["fly", "--help"]);
    assert!(
        out.contains("--wind <Fx,Fy,Fz>") && out.contains("N, inertial frame"),
        "{out}"
    );
    assert!(
        out.contains("Controller rate, Hz") && out.contains("[default: 500"),
        "{out}"
    );
    let (_, out, _) = quadlab(&["fit", "--help"]);
    assert!(out.contains("N·m") && out.contains("thrust-speed"), "{out}");
}

#[test]
fn version_prints_the_packages_version() {
    for flag in ["--version", "-V"] {
        let (code, out, _) = quadlab(&[flag]);
        assert_eq!(code, 0);
        assert_eq!(out.trim(), format!("quadlab {}", env!("CARGO_PKG_VERSION")));
    }
}

#[test]
fn a_bare_quadlab_prints_the_usage_on_stderr_and_exits_2() {
    let (code, out, err) = quadlab(&[]);
    assert_eq!(code, 2);
    assert!(out.is_empty(), "{out}");
    assert!(
        err.contains("Usage: quadlab") && err.contains("simulate"),
        "{err}"
    );
}

/// Exit code `code` and a message of one to three lines on stderr that
/// contains `want`, nothing on stdout.
#[test]
fn quadlab_app_says_the_window_is_the_pages_own_binary() {
    fails_with(&["app"], 1, "cargo run --release --features desktop");
}

fn fails_with(args: &[&str], code: i32, want: &str) {
    // A directory of its own per call: the tests run in parallel, and one
    // that removed another's directory made its run fail with NotFound.
    static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let n = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let d = dir(&format!("fails-{n}"));
    let (c, out, err) = quadlab_in(&d, args);
    assert_eq!(c, code, "{args:?}: {err}");
    assert!(err.contains(want), "{args:?}: {want:?} in {err}");
    assert!((1..=3).contains(&err.lines().count()), "{args:?}: {err}");
    assert!(
        out.is_empty() && !err.contains("panicked"),
        "{args:?}: {out}{err}"
    );
}

#[test]
fn usage_errors_exit_2_with_a_message_naming_the_option() {
    let fly = ["fly", "--params", "luukkonen-450", "--scenario", "hover"];
    let with = |extra: &[&'static str]| -> Vec<&'static str> {
        fly.iter().chain(extra).copied().collect()
    };
    fails_with(&["teleport"], 2, "unknown command 'teleport'");
    fails_with(
        &with(&["--out", "x.csv", "--sped", "2"]),
        2,
        "fly: unknown option --sped",
    );
    fails_with(&with(&[]), 2, "fly: missing required option --out");
    fails_with(
        &with(&["--out", "x.csv", "--duration", "soon"]),
        2,
        "option --duration: 'soon' is not a finite number",
    );
    fails_with(
        &with(&["--out", "x.csv", "--seed", "-3"]),
        2,
        "option --seed: expected a whole number >= 0, found '-3'",
    );
    fails_with(
        &with(&["--out", "x.csv", "--monte-carlo", "0"]),
        2,
        "option --monte-carlo: expected a number of runs",
    );
    fails_with(
        &with(&["--out", "x.csv", "--json=yes"]),
        2,
        "option --json takes no value",
    );
    fails_with(
        &with(&["--out", "x.csv", "--out", "y.csv"]),
        2,
        "option --out given twice",
    );
    fails_with(
        &[
            "simulate", "--params", "p.json", "--inputs", "u.csv", "--out", "x.csv", "--rig",
            "moon",
        ],
        2,
        "option --rig: unknown rig 'moon'",
    );
    fails_with(
        &["fit", "a.csv", "--kind", "thrust-pwm", "--rotors", "two"],
        2,
        "option --rotors: must be a whole number >= 1, found 'two'",
    );
    fails_with(
        &[
            "diagnose",
            "log.csv",
            "--params",
            "luukkonen-450",
            "--folds",
            "1",
        ],
        2,
        "option --folds: must be a whole number from 2 to 10",
    );
    fails_with(&["presets", "all"], 2, "presets: unexpected argument 'all'");
}

#[test]
fn bad_input_exits_1_with_the_files_message() {
    fails_with(
        &[
            "simulate",
            "--params",
            "luukkonen-450",
            "--inputs",
            "missing.csv",
            "--out",
            "x.csv",
        ],
        1,
        "missing.csv: cannot read",
    );
    fails_with(
        &[
            "fly",
            "--params",
            "nope.json",
            "--scenario",
            "hover",
            "--out",
            "x.csv",
        ],
        1,
        "nope.json: no such file, and no preset of that name",
    );
    fails_with(&["inertia", "parts.json"], 1, "parts.json: cannot read");
}

#[test]
fn an_option_that_takes_a_value_does_not_swallow_a_following_flag() {
    let d = dir("swallow");
    let (code, out, err) = quadlab_in(
        &d,
        &[
            "fly",
            "--params",
            "luukkonen-450",
            "--scenario",
            "hover",
            "--out",
            "--json",
        ],
    );
    assert_eq!(code, 2, "{out}{err}");
    assert!(err.contains("option --out needs a value"), "{err}");
    assert!(
        !d.join("--json").exists(),
        "--json was taken for the file name"
    );
    let (code, _, err) = quadlab_in(&d, &["diagnose", "log.csv", "--params", "--json"]);
    assert_eq!(code, 2);
    assert!(err.contains("option --params needs a value"), "{err}");
}

#[test]
fn a_negative_number_is_still_a_value() {
    let d = dir("negative");
    let (code, out, err) = quadlab_in(
        &d,
        &[
            "fly",
            "--params",
            "luukkonen-450",
            "--scenario",
            "hover",
            "--duration",
            "0.2",
            "--wind",
            "-0.05,0,0",
            "--out",
            "x.csv",
        ],
    );
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("fly: scenario hover"), "{out}");
}

#[test]
fn fly_json_gives_the_step_metrics_and_collisions_on_stdout() {
    let d = dir("flyjson");
    let (code, out, err) = quadlab_in(
        &d,
        &[
            "fly",
            "--params",
            "luukkonen-450",
            "--scenario",
            "step-z",
            "--duration",
            "3",
            "--out",
            "x.csv",
            "--json",
        ],
    );
    assert_eq!(code, 0, "{err}");
    assert!(err.is_empty(), "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).expect("JSON on stdout");
    assert_eq!(v["scenario"], "step-z");
    assert_eq!(v["end"]["reason"], "duration");
    assert_eq!(
        v["rows"].as_u64(),
        Some(common::read_csv(&d.join("x.csv")).1.len() as u64)
    );
    assert!(
        v["collisions"].as_array().is_some_and(|c| c.is_empty()),
        "{v}"
    );
    assert!(v["monte_carlo"].is_null(), "{v}");
    let steps = v["steps"].as_array().expect("steps");
    let z = steps
        .iter()
        .find(|s| s["channel"] == "z")
        .expect("the z step");
    assert_eq!(
        (z["from"].as_f64(), z["to"].as_f64()),
        (Some(1.0), Some(2.0))
    );
    let rise = z["rise_time"].as_f64().expect("a rise time");
    assert!(rise > 0.0 && rise < 2.0, "{z}");
    assert!(z["overshoot"].as_f64().is_some_and(|o| o >= 0.0), "{z}");
    assert!(
        v["saturated_updates"].as_u64() <= v["updates"].as_u64(),
        "{v}"
    );
}

#[test]
fn fly_json_in_the_room_lists_each_collision() {
    let d = dir("flyroom");
    // Straight into the wall: the room's box is x in [-2.5, 2.5].
    std::fs::write(
        d.join("wall.json"),
        r#"{"name": "wall", "duration": 6, "room": true, "init": {"z": 1},
            "setpoints": [{"t": 0, "x": 4, "z": 1}]}"#,
    )
    .unwrap();
    let (code, out, err) = quadlab_in(
        &d,
        &[
            "fly",
            "--params",
            "luukkonen-450",
            "--scenario",
            "wall.json",
            "--out",
            "x.csv",
            "--json",
            "--continue",
        ],
    );
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).expect("JSON on stdout");
    assert_eq!(v["room"], true, "{v}");
    let c = v["collisions"].as_array().expect("collisions");
    assert!(!c.is_empty(), "{v}");
    assert!(
        c[0]["t"].as_f64().is_some() && c[0]["surface"].is_string(),
        "{}",
        c[0]
    );
    assert_eq!(c[0]["position"].as_array().map(Vec::len), Some(3));
}
