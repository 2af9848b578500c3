//! `quadlab simulate` as FORMATS §5 describes it, and its answers to bad input.

mod common;
use common::*;

const PARAMS: &str = r#"{"mass":0.468,"arm":0.225,"k":2.98e-6,"b":1.14e-7,
 "inertia":[4.856e-3,4.856e-3,8.801e-3]}"#;

fn hover_inputs(n: usize) -> String {
    let w = (0.468f64 * 9.81 / (4.0 * 2.98e-6)).sqrt();
    let mut s = String::from("# hover\nt,w1,w2,w3,w4\n");
    for i in 0..n {
        s.push_str(&format!("{},{w},{w},{w},{w}\n", i as f64 * 0.01));
    }
    s
}

#[test]
fn simulate_writes_the_trajectory_file() {
    let d = dir("ok");
    let p = d.join("p.json");
    let u = d.join("u.csv");
    let x = d.join("x.csv");
    let init = d.join("init.json");
    std::fs::write(&p, PARAMS).unwrap();
    std::fs::write(&u, hover_inputs(101)).unwrap();
    std::fs::write(&init, r#"{"z": 1.0, "vx": 0.5}"#).unwrap();
    let (code, _, err) = quadlab(&[
        "simulate",
        "--params",
        p.to_str().unwrap(),
        "--inputs",
        u.to_str().unwrap(),
        "--out",
        x.to_str().unwrap(),
        "--init",
        init.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(&x).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "t,x,y,z,vx,vy,vz,roll,pitch,yaw,p,q,r"
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 101, "one row per input row");
    let last = rows.last().unwrap();
    // Hover thrust balances gravity; the initial 0.5 m/s carries on (no drag).
    assert!((last[0] - 1.0).abs() < 1e-12);
    assert!((last[1] - 0.5).abs() < 1e-9, "{last:?}");
    assert!((last[3] - 1.0).abs() < 1e-9);
    // A preset by name works the same way, and --rig / --dt are accepted.
    let (code, _, err) = quadlab(&[
        "simulate",
        "--params",
        "luukkonen-450",
        "--inputs",
        u.to_str().unwrap(),
        "--out",
        x.to_str().unwrap(),
        "--rig",
        "gimbal",
        "--dt",
        "0.0005",
    ]);
    assert_eq!(code, 0, "{err}");
}

#[test]
fn bad_input_gets_one_line_naming_file_line_column_or_key() {
    let d = dir("bad");
    let p = d.join("p.json");
    std::fs::write(&p, PARAMS).unwrap();
    let x = d.join("x.csv");
    let cases: Vec<(&str, String, &str, &str)> = vec![
        (
            "missing.csv",
            "t,w1,w2,w3\n0,1,1,1\n".into(),
            PARAMS,
            "missing column 'w4'",
        ),
        (
            "cell.csv",
            "t,w1,w2,w3,w4\n0,1,1,1,1\n0.1,1,x1,1,1\n".into(),
            PARAMS,
            "cell.csv:3:3:",
        ),
        (
            "order.csv",
            "t,w1,w2,w3,w4\n0,1,1,1,1\n0,1,1,1,1\n".into(),
            PARAMS,
            "order.csv:3:1:",
        ),
        (
            "neg.csv",
            "t,w1,w2,w3,w4\n0,1,1,-1,1\n".into(),
            PARAMS,
            "neg.csv:2:4:",
        ),
        (
            "nan.csv",
            "t,w1,w2,w3,w4\n0,1,NaN,1,1\n".into(),
            PARAMS,
            "nan.csv:2:3:",
        ),
        ("empty.csv", "".into(), PARAMS, "empty file"),
        (
            "u.csv",
            hover_inputs(3),
            r#"{"mass":0.468,"arm":0.225,"k":2.98e-6,"b":1.14e-7,"inertia":[1,1,1],"effects":{"fog":{}}}"#,
            "key 'effects.fog'",
        ),
        (
            "u.csv",
            hover_inputs(3),
            r#"{"mass":-1,"arm":0.225,"k":2.98e-6,"b":1.14e-7,"inertia":[1,1,1]}"#,
            "key 'mass'",
        ),
        (
            "u.csv",
            hover_inputs(3),
            r#"{"mass":1,"arm":0.225,"k":2.98e-6,"b":1.14e-7,"inertia":[1,1,1],"effects":{"motor_lag":{"tau":1}}}"#,
            "key 'effects.motor_lag.tau'",
        ),
    ];
    for (name, inputs, params, want) in cases {
        let u = d.join(name);
        std::fs::write(&u, inputs).unwrap();
        let pp = d.join("case.json");
        std::fs::write(&pp, params).unwrap();
        let (code, out, err) = quadlab(&[
            "simulate",
            "--params",
            pp.to_str().unwrap(),
            "--inputs",
            u.to_str().unwrap(),
            "--out",
            x.to_str().unwrap(),
        ]);
        assert_ne!(code, 0, "{name}: must fail");
        assert!(!err.contains("panicked"), "{name}: {err}");
        assert!(err.contains(want), "{name}: {err:?} should name {want:?}");
        assert!(err.trim_end().lines().count() <= 3, "{name}: {err}");
        assert!(out.is_empty());
    }
    let (code, _, err) = quadlab(&["simulate", "--params", p.to_str().unwrap()]);
    assert_ne!(code, 0);
    assert!(err.contains("--inputs"), "{err}");
    let (code, _, err) = quadlab(&[
        "simulate",
        "--params",
        "no-such-preset",
        "--inputs",
        "u",
        "--out",
        "x",
    ]);
    assert_ne!(code, 0);
    assert!(
        err.contains("no-such-preset") && err.contains("luukkonen-450"),
        "{err}"
    );
}
