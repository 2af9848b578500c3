//! Bad input to every command (issue 5, FORMATS §5): each is answered on
//! stderr in one to three lines that name the file with its line and column,
//! or the key, or the option; the exit code is non-zero; nothing panics. A
//! diverging simulation or flight stops with the time and the state, and
//! keeps the rows computed before.

mod common;
use common::*;
use std::path::Path;

/// Run a command that must fail; check the answer's form and that it holds
/// `want` (the file:line:col, key or option it must name); return stderr.
fn fails(cwd: &Path, args: &[&str], want: &str) -> String {
    let (code, _, err) = quadlab_in(cwd, args);
    assert_ne!(code, 0, "{args:?} should fail; stderr: {err}");
    assert!(
        !err.contains("panicked") && !err.contains("RUST_BACKTRACE"),
        "{args:?} panicked: {err}"
    );
    let lines = err.lines().count();
    assert!(
        (1..=3).contains(&lines),
        "{args:?}: {lines} lines on stderr: {err}"
    );
    assert!(err.starts_with("quadlab: "), "{args:?}: {err}");
    assert!(err.contains(want), "{args:?}: expected {want:?} in: {err}");
    err
}

fn write(d: &Path, name: &str, text: &str) {
    std::fs::write(d.join(name), text).unwrap();
}

const PARAMS: &str = r#"{"mass":0.468,"arm":0.225,"k":2.98e-6,"b":1.14e-7,
 "inertia":[4.856e-3,4.856e-3,8.801e-3]}"#;

/// Files shared by the cases: good ones and one of each kind of bad one.
fn files(d: &Path) {
    write(d, "p.json", PARAMS);
    write(d, "empty.txt", "");
    write(
        d,
        "u.csv",
        "t,w1,w2,w3,w4\n0,620,620,620,620\n0.1,620,620,620,620\n",
    );
    write(
        d,
        "nonnum.csv",
        "t,w1,w2,w3,w4\n0,620,620,620,620\n0.1,620,abc,620,620\n",
    );
    write(
        d,
        "nan.csv",
        "# comment\nt,w1,w2,w3,w4\n0,620,620,620,620\n0.1,620,620,NaN,620\n",
    );
    write(
        d,
        "time.csv",
        "t,w1,w2,w3,w4\n0,620,620,620,620\n0.1,620,620,620,620\n0.1,620,620,620,620\n",
    );
    write(
        d,
        "negw.csv",
        "t,w1,w2,w3,w4\n0,620,620,620,620\n0.1,620,620,620,-5\n",
    );
    write(d, "nocol.csv", "t,w1,w2,w3\n0,620,620,620\n");
    write(d, "syntax.json", "{\n  \"mass\": 0.5,\n  \"arm\": ,\n}");
    write(
        d,
        "unknown_effect_key.json",
        &PARAMS.replace('}', r#","effects":{"motor_lag":{"tau":0.05}}}"#),
    );
    write(
        d,
        "unknown_effect.json",
        &PARAMS.replace('}', r#","effects":{"fog":{}}}"#),
    );
    write(d, "negmass.json", &PARAMS.replace("0.468", "-0.468"));
    write(
        d,
        "zero_inertia.json",
        &PARAMS
            .replace("[4.856e-3,", "[4.856e-3,0,")
            .replace(",8.801e-3]", "]"),
    );
    write(d, "nomass.json", &PARAMS.replace("\"mass\":0.468,", ""));
    write(
        d,
        "huge.json",
        "{\"mass\": 1e999, \"arm\": 0.2, \"k\": 3e-6, \"b\": 0, \"inertia\": [1, 1, 1]}",
    );
    write(d, "array.json", "[1, 2, 3]");
}

#[test]
fn simulate_answers_bad_input_with_the_place() {
    let d = dir("simulate");
    files(&d);
    write(&d, "init_key.json", r#"{"height": 1}"#);
    write(&d, "init_neg.json", r#"{"w1": -3}"#);
    write(&d, "init_rig.json", r#"{"pitch": 1}"#);
    write(
        &d,
        "long.csv",
        "t,w1,w2,w3,w4\n0,620,620,620,620\n1e9,620,620,620,620\n",
    );
    let sim = |params: &str, inputs: &str| -> Vec<String> {
        [
            "simulate", "--params", params, "--inputs", inputs, "--out", "x.csv",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect()
    };
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            sim("missing.json", "u.csv"),
            "missing.json: no such file, and no preset of that name",
        ),
        (sim("p.json", "missing.csv"), "missing.csv: cannot read"),
        (
            sim("p.json", "empty.txt"),
            "empty.txt: empty file: no header row",
        ),
        (
            sim("p.json", "nonnum.csv"),
            "nonnum.csv:3:3: column 'w2': 'abc' is not a finite number",
        ),
        (
            sim("p.json", "nan.csv"),
            "nan.csv:4:4: column 'w3': 'NaN' is not a finite number",
        ),
        (
            sim("p.json", "time.csv"),
            "time.csv:4:1: column 't': time 0.1 does not increase",
        ),
        (
            sim("p.json", "negw.csv"),
            "negw.csv:3:5: column 'w4': negative rotor speed command -5",
        ),
        (
            sim("p.json", "nocol.csv"),
            "nocol.csv: missing column 'w4' (found: t, w1, w2, w3)",
        ),
        (
            sim("syntax.json", "u.csv"),
            "syntax.json:3:10: invalid JSON",
        ),
        (sim("empty.txt", "u.csv"), "empty.txt:1:1: invalid JSON"),
        (
            sim("array.json", "u.csv"),
            "array.json: expected a JSON object",
        ),
        (
            sim("unknown_effect_key.json", "u.csv"),
            "unknown_effect_key.json: key 'effects.motor_lag.tau': unknown key",
        ),
        (
            sim("unknown_effect.json", "u.csv"),
            "unknown_effect.json: key 'effects.fog': unknown key",
        ),
        (
            sim("negmass.json", "u.csv"),
            "negmass.json: key 'mass': must be finite and > 0, found -0.468",
        ),
        (
            sim("zero_inertia.json", "u.csv"),
            "zero_inertia.json: key 'inertia[1]': must be finite and > 0",
        ),
        (
            sim("nomass.json", "u.csv"),
            "nomass.json: key 'mass': missing required key",
        ),
        (
            sim("p.json", "long.csv"),
            "long.csv: 1e9 s of inputs at --dt 1e-3 s would take 1.0e12 steps",
        ),
        (
            sim("huge.json", "u.csv"),
            "huge.json:1:14: invalid JSON: number out of range",
        ),
    ];
    for (args, want) in &cases {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        fails(&d, &args, want);
    }
    let base = [
        "simulate", "--params", "p.json", "--inputs", "u.csv", "--out", "x.csv",
    ];
    let opts: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["--init", "syntax.json"],
            "syntax.json:3:10: invalid JSON",
        ),
        (
            vec!["--init", "init_key.json"],
            "init_key.json: key 'height': unknown key",
        ),
        (
            vec!["--init", "init_neg.json"],
            "init_neg.json: key 'w1': rotor speed must be >= 0",
        ),
        (
            vec!["--init", "init_rig.json", "--rig", "hinge-x"],
            "init_rig.json: initial state: key 'pitch' = 1 is not a degree of freedom of rig hinge-x",
        ),
        (vec!["--init", "missing.json"], "missing.json: cannot read"),
        (
            vec!["--dt", "abc"],
            "option --dt: 'abc' is not a finite number",
        ),
        (vec!["--dt", "0"], "option --dt: must be in (0, 1] s"),
        // Runs that would take hours are refused at once, not left to hang.
        (vec!["--dt", "1e-300"], "u.csv: 1e-1 s of inputs at --dt 1e-300 s would take 1.0e299 steps (at most 1e8)"),
        (
            vec!["--rig", "hinge-z"],
            "option --rig: unknown rig 'hinge-z'",
        ),
        (vec!["--speed", "2"], "simulate: unknown option --speed"),
        (vec!["--dt"], "option --dt needs a value"),
    ];
    for (extra, want) in opts {
        let mut args = base.to_vec();
        args.extend(extra);
        fails(&d, &args, want);
    }
    // A failed command leaves an existing output file as it was.
    write(&d, "x.csv", "kept\n");
    fails(
        &d,
        &[
            "simulate",
            "--params",
            "p.json",
            "--inputs",
            "u.csv",
            "--out",
            "x.csv",
            "--init",
            "init_rig.json",
            "--rig",
            "hinge-x",
        ],
        "init_rig.json",
    );
    fails(
        &d,
        &[
            "simulate",
            "--params",
            "p.json",
            "--inputs",
            "nonnum.csv",
            "--out",
            "x.csv",
        ],
        "nonnum.csv:3:3",
    );
    assert_eq!(std::fs::read_to_string(d.join("x.csv")).unwrap(), "kept\n");
    fails(
        &d,
        &["simulate", "--params", "p.json", "--inputs", "u.csv"],
        "simulate: missing required option --out",
    );
    fails(
        &d,
        &[
            "simulate",
            "--params",
            "p.json",
            "--inputs",
            "u.csv",
            "--out",
            "no/such/dir/x.csv",
        ],
        "no/such/dir/x.csv: cannot write",
    );
    fails(&d, &["teleport"], "unknown command 'teleport'");
}

#[test]
fn simulate_stops_at_a_divergence_naming_time_and_state() {
    let d = dir("diverge");
    // 1 mg with a real vehicle's rotors: 4.3e6 m/s², beyond 1e4 m/s at the
    // third 1 ms step, inside the first 0.5 s input interval.
    write(
        &d,
        "feather.json",
        r#"{"mass":1e-6,"arm":0.2,"k":3e-6,"b":1e-7,"inertia":[1e-3,1e-3,2e-3]}"#,
    );
    write(
        &d,
        "u.csv",
        "t,w1,w2,w3,w4\n0,600,600,600,600\n0.5,600,600,600,600\n1,600,600,600,600\n",
    );
    let err = fails(
        &d,
        &[
            "simulate",
            "--params",
            "feather.json",
            "--inputs",
            "u.csv",
            "--out",
            "x.csv",
        ],
        "simulation diverged at t = 0.003000 s: velocity 'vz' = ",
    );
    assert!(err.contains("is beyond sane bounds (|vz| <= 1e4)"), "{err}");
    assert!(err.contains("(1 rows before it written to x.csv)"), "{err}");
    // The rows before the divergence are kept, and they are finite.
    let x = std::fs::read_to_string(d.join("x.csv")).unwrap();
    let lines: Vec<&str> = x.lines().collect();
    assert_eq!(lines.len(), 2, "{x}");
    assert!(lines[0].starts_with("t,x,y,z,"));
    assert!(
        lines[1]
            .split(',')
            .all(|c| c.parse::<f64>().is_ok_and(f64::is_finite)),
        "{x}"
    );
}

#[test]
fn fly_stops_at_a_divergence_naming_time_and_state() {
    let d = dir("fly-diverge");
    // Open-loop rotors far beyond any real motor (w_max lets them through).
    write(&d, "fast.json", &PARAMS.replace('}', r#","w_max":1e7}"#));
    write(
        &d,
        "rocket.json",
        r#"{"duration": 2, "room": false, "setpoints": [{"t": 0, "mode": "rotors", "w": [9e6, 9e6, 9e6, 9e6]}]}"#,
    );
    let (code, out, err) = quadlab_in(
        &d,
        &[
            "fly",
            "--params",
            "fast.json",
            "--scenario",
            "rocket.json",
            "--out",
            "f.csv",
        ],
    );
    assert_ne!(code, 0, "{out}{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!((1..=3).contains(&err.lines().count()), "{err}");
    assert!(
        err.starts_with("quadlab: simulation diverged at t = 0.00"),
        "{err}"
    );
    assert!(
        err.contains("'vz'") && err.contains("beyond sane bounds"),
        "{err}"
    );
    assert!(err.contains("rows before it written to f.csv"), "{err}");
    assert!(out.contains("end: simulation diverged at t = "), "{out}");
    let f = std::fs::read_to_string(d.join("f.csv")).unwrap();
    assert!(
        f.starts_with("t,x,y,z,vx,vy,vz,roll,pitch,yaw,p,q,r,w1,w2,w3,w4\n"),
        "{f}"
    );
    assert!(f.lines().count() >= 2, "{f}");
}

#[test]
fn fly_answers_bad_input_with_the_place() {
    let d = dir("fly");
    files(&d);
    write(
        &d,
        "s_unknown.json",
        r#"{"duration": 5, "setpoints": [{"t": 0, "z": 1, "speed": 3}]}"#,
    );
    write(
        &d,
        "s_range.json",
        "{\n \"duration\": 5,\n \"setpoints\": [{\"t\": 0, \"z\": 1e999}]\n}",
    );
    write(
        &d,
        "s_syntax.json",
        "{\n \"duration\": 5,\n \"setpoints\": [{\"t\": 0 \"z\": 1}]\n}",
    );
    write(
        &d,
        "s_time.json",
        r#"{"duration": 5, "setpoints": [{"t": 0}, {"t": 2}, {"t": 1}]}"#,
    );
    write(
        &d,
        "s_long.json",
        r#"{"duration": 1e6, "setpoints": [{"t": 0}]}"#,
    );
    write(&d, "c_neg.json", r#"{"attitude": {"roll": {"kp": -3}}}"#);
    write(&d, "c_key.json", r#"{"attitude": {"rol": {"kp": 3}}}"#);
    write(
        &d,
        "c_syntax.json",
        "{\"rate_hz\": 500,\n \"position\": {\"kp\": 2,}}",
    );
    write(&d, "c_rate.json", r#"{"rate_hz": 5}"#);
    let base = ["fly", "--params", "p.json", "--out", "f.csv"];
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["--scenario", "moon"],
            "option --scenario: unknown scenario 'moon'",
        ),
        (
            vec!["--scenario", "empty.txt"],
            "empty.txt:1:1: invalid JSON",
        ),
        (
            vec!["--scenario", "s_unknown.json"],
            "s_unknown.json: key 'setpoints[0].speed': unknown key",
        ),
        (
            vec!["--scenario", "s_range.json"],
            "s_range.json:3:34: key 'setpoints[0].z': invalid JSON: number out of range",
        ),
        (
            vec!["--scenario", "s_syntax.json"],
            "s_syntax.json:3:24: key 'setpoints[0].t': invalid JSON",
        ),
        (
            vec!["--scenario", "s_time.json"],
            "s_time.json: key 'setpoints[2].t': times must be >= 0 and increasing",
        ),
        (
            vec!["--scenario", "s_long.json"],
            "s_long.json: key 'duration': must be in (0, 3600] s",
        ),
        (
            vec!["--scenario", "hover", "--controller", "c_neg.json"],
            "c_neg.json: key 'attitude.roll.kp': must be finite and >= 0, found -3",
        ),
        (
            vec!["--scenario", "hover", "--controller", "c_key.json"],
            "c_key.json: key 'attitude.rol': unknown key",
        ),
        (
            vec!["--scenario", "hover", "--controller", "c_syntax.json"],
            "c_syntax.json:2:23: key 'position': invalid JSON: trailing comma",
        ),
        (
            vec!["--scenario", "hover", "--controller", "c_rate.json"],
            "c_rate.json: key 'rate_hz': must be in [20, 20000] Hz",
        ),
        (
            vec!["--scenario", "hover", "--controller", "missing.json"],
            "missing.json: cannot read",
        ),
        (
            vec!["--scenario", "hover", "--wind", "1,2"],
            "option --wind: expected Fx,Fy,Fz",
        ),
        (
            vec!["--scenario", "hover", "--rate", "nan"],
            "option --rate: 'nan' is not a finite number",
        ),
        (
            vec!["--scenario", "hover", "--duration", "-1"],
            "option --duration: must be in (0, 3600] s",
        ),
        (vec![], "missing required option --scenario"),
    ];
    for (extra, want) in cases {
        let mut args = base.to_vec();
        args.extend(extra);
        fails(&d, &args, want);
    }
    let params_cases = [
        (
            "negmass.json",
            "negmass.json: key 'mass': must be finite and > 0",
        ),
        ("syntax.json", "syntax.json:3:10: invalid JSON"),
        ("unknown_effect_key.json", "key 'effects.motor_lag.tau'"),
    ];
    for (p, want) in params_cases {
        fails(
            &d,
            &[
                "fly",
                "--params",
                p,
                "--scenario",
                "hover",
                "--out",
                "f.csv",
            ],
            want,
        );
    }
}

fn log_rows(header: &str, n: usize, row: impl Fn(usize) -> String) -> String {
    let mut s = format!("{header}\n");
    for i in 0..n {
        s.push_str(&row(i));
        s.push('\n');
    }
    s
}

#[test]
fn diagnose_answers_bad_input_with_the_place() {
    let d = dir("diagnose");
    files(&d);
    let head = "t,w1,w2,w3,w4,z";
    let good = |i: usize| format!("{:.2},620,620,620,620,1", i as f64 * 0.01);
    write(&d, "header_only.csv", &format!("{head}\n"));
    write(
        &d,
        "nonnum.csv",
        &log_rows(head, 20, |i| {
            if i == 7 {
                format!("{:.2},620,620,620,620,oops", i as f64 * 0.01)
            } else {
                good(i)
            }
        }),
    );
    write(
        &d,
        "time.csv",
        &log_rows(head, 20, |i| {
            if i == 5 {
                "0.03,620,620,620,620,1".into()
            } else {
                good(i)
            }
        }),
    );
    write(&d, "short.csv", &log_rows(head, 20, good));
    write(
        &d,
        "noinputs.csv",
        &log_rows("t,z", 20, |i| format!("{},1", i as f64 * 0.01)),
    );
    write(
        &d,
        "rigmeta.csv",
        &format!("# rig: trampoline\n{}", log_rows(head, 20, good)),
    );
    write(
        &d,
        "rigmoves.csv",
        &format!(
            "# rig: hinge-x\n{}",
            log_rows("t,mx,roll,pitch", 20, |i| format!(
                "{},0,0,{}",
                i as f64 * 0.01,
                i as f64 * 0.1
            ))
        ),
    );
    let cases: Vec<(&str, Vec<&str>, &str)> = vec![
        ("missing.csv", vec![], "missing.csv: cannot read"),
        ("empty.txt", vec![], "empty.txt: empty file: no header row"),
        (
            "header_only.csv",
            vec![],
            "header_only.csv: 0 data rows, at least 10 needed",
        ),
        (
            "nonnum.csv",
            vec![],
            "nonnum.csv:9:6: column 'z': 'oops' is not a finite number",
        ),
        (
            "time.csv",
            vec![],
            "time.csv:7:1: column 't': time 0.03 does not increase",
        ),
        ("short.csv", vec![], "short.csv: too short to diagnose"),
        ("noinputs.csv", vec![], "noinputs.csv: no inputs"),
        (
            "rigmeta.csv",
            vec![],
            "rigmeta.csv: metadata '# rig: trampoline': unknown rig",
        ),
        (
            "rigmoves.csv",
            vec![],
            "rigmoves.csv: rig hinge-x holds 'pitch' fixed",
        ),
        (
            "short.csv",
            vec!["--rig", "moon"],
            "option --rig: unknown rig 'moon'",
        ),
        (
            "short.csv",
            vec!["--horizon", "0"],
            "option --horizon: must be in (0, 10] s",
        ),
        (
            "short.csv",
            vec!["--folds", "2.5"],
            "option --folds: must be a whole number",
        ),
    ];
    for (log, extra, want) in cases {
        let mut args = vec!["diagnose", log, "--params", "p.json"];
        args.extend(extra);
        fails(&d, &args, want);
    }
    for (p, want) in [
        (
            "negmass.json",
            "negmass.json: key 'mass': must be finite and > 0",
        ),
        ("syntax.json", "syntax.json:3:10: invalid JSON"),
        ("zero_inertia.json", "zero_inertia.json: key 'inertia[1]'"),
        (
            "missing.json",
            "missing.json: no such file, and no preset of that name",
        ),
    ] {
        fails(&d, &["diagnose", "short.csv", "--params", p], want);
    }
    fails(
        &d,
        &["diagnose", "--params", "p.json"],
        "diagnose: give one log file",
    );
    fails(
        &d,
        &["diagnose", "short.csv"],
        "diagnose: missing required option --params",
    );
}

#[test]
fn fit_answers_bad_input_with_the_place() {
    let d = dir("fit");
    files(&d);
    write(
        &d,
        "b_nonnum.csv",
        "pwm,thrust\n1000,0.1\n1100,x\n1200,0.3\n",
    );
    write(&d, "b_unit.csv", "pwm,Thrust (stone)\n1000,1\n1100,2\n");
    write(
        &d,
        "b_rotors.csv",
        "# rotors: two\npwm,thrust\n1000,1\n1100,2\n",
    );
    write(&d, "b_twice.csv", "thrust,Thrust (gf)\n1,2\n");
    write(
        &d,
        "b_overflow.csv",
        "pwm,thrust (kgf)\n1000,1\n1100,1e308\n",
    );
    write(
        &d,
        "b_empty_cell.csv",
        "pwm,thrust\n1000,0.1\n1100,\n1200,0.3\n",
    );
    write(
        &d,
        "b_time.csv",
        "t,pwm,thrust\n0,1000,0.1\n1,1100,0.2\n0.5,1200,0.3\n",
    );
    let cases: Vec<(&str, Vec<&str>, &str)> = vec![
        ("missing.csv", vec![], "missing.csv: cannot read"),
        ("empty.txt", vec![], "empty.txt: empty file: no header row"),
        (
            "b_nonnum.csv",
            vec![],
            "b_nonnum.csv:3:2: column 'thrust': 'x' is not a finite number",
        ),
        (
            "b_unit.csv",
            vec![],
            "b_unit.csv:1:2: column 'Thrust (stone)': unit 'stone' not understood",
        ),
        (
            "b_rotors.csv",
            vec![],
            "b_rotors.csv: key '# rotors': must be a whole number >= 1, found 'two'",
        ),
        (
            "b_twice.csv",
            vec![],
            "b_twice.csv:1:2: columns 'thrust' and 'Thrust (gf)' both give thrust",
        ),
        (
            "b_overflow.csv",
            vec![],
            "b_overflow.csv:3:2: column 'thrust (kgf)': 1e308 is beyond floating point in SI units",
        ),
        (
            "b_empty_cell.csv",
            vec![],
            "b_empty_cell.csv:3:2: column 'thrust': empty cell",
        ),
        (
            "b_time.csv",
            vec![],
            "b_time.csv:4:1: column 't': time 0.5 does not increase",
        ),
        // A file without the columns: the answer lists what it needs and has (3 lines).
        (
            "u.csv",
            vec![],
            "u.csv: thrust-pwm needs pwm (µs), thrust (N, or gf/kgf); missing: pwm (µs), thrust",
        ),
        (
            "b_nonnum.csv",
            vec!["--axis", "w"],
            "option --axis: axis must be x, y or z, found 'w'",
        ),
        (
            "b_nonnum.csv",
            vec!["--mass", "-2"],
            "option --mass: must be > 0, found -2",
        ),
    ];
    for (file, extra, want) in cases {
        let mut args = vec!["fit", file, "--kind", "thrust-pwm"];
        args.extend(extra);
        fails(&d, &args, want);
    }
    fails(
        &d,
        &["fit", "b_nonnum.csv", "--kind", "thrust"],
        "option --kind: unknown fit kind 'thrust'",
    );
    fails(
        &d,
        &["fit", "b_nonnum.csv"],
        "fit: missing required option --kind",
    );
}

#[test]
fn inertia_answers_bad_input_with_the_place() {
    let d = dir("inertia");
    files(&d);
    write(
        &d,
        "zero_rod.json",
        r#"{"parts": [{"type": "rod", "mass": 0.05, "from": [0,0,0], "to": [0,0,0]}]}"#,
    );
    write(
        &d,
        "neg.json",
        r#"{"parts": [{"type": "box", "mass": -1, "size": [1,1,1]}]}"#,
    );
    write(
        &d,
        "syntax.json",
        "{\"parts\": [\n {\"type\": \"box\" \"mass\": 1}]}",
    );
    write(
        &d,
        "type.json",
        r#"{"parts": [{"type": "pyramid", "mass": 1}]}"#,
    );
    write(
        &d,
        "key.json",
        r#"[{"type": "sphere", "mass": 1, "radius": 0.1, "colour": "red"}]"#,
    );
    write(&d, "none.json", r#"{"parts": []}"#);
    write(
        &d,
        "overflow.json",
        r#"{"parts": [{"type": "point", "mass": 1e308, "at": [1, 0, 0]}, {"type": "point", "mass": 1e308, "at": [0, 1, 0]}]}"#,
    );
    write(
        &d,
        "point.json",
        r#"{"parts": [{"type": "point", "mass": 1}]}"#,
    );
    let cases = [
        ("missing.json", "missing.json: cannot read"),
        ("empty.txt", "empty.txt:1:1: invalid JSON"),
        ("syntax.json", "syntax.json:2:17: invalid JSON"),
        (
            "zero_rod.json",
            "zero_rod.json: key 'parts[0].to': must differ from 'from'",
        ),
        (
            "neg.json",
            "neg.json: key 'parts[0].mass': must be finite and > 0 (kg), found -1",
        ),
        (
            "type.json",
            "type.json: key 'parts[0].type': unknown part type \"pyramid\"",
        ),
        ("key.json", "key.json: key '[0].colour': unknown key"),
        ("none.json", "none.json: key 'parts': no parts"),
        ("overflow.json", "overflow.json: key 'parts': the total mass (inf kg), centre of mass or inertia is beyond floating point"),
        (
            "point.json",
            "point.json: key 'parts[0].at': missing required key",
        ),
    ];
    for (file, want) in cases {
        fails(&d, &["inertia", file], want);
    }
    fails(&d, &["inertia"], "inertia: missing PARTS.json");
}
