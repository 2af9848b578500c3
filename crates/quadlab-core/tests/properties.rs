//! Property tests of robustness (issue 5):
//! - every reader answers any byte string, and any mutation of a valid file,
//!   with a value or an error that names the file, never a panic;
//! - every accepted parameters file round-trips through its JSON value and
//!   its JSON text unchanged (the URL codec lives in the page, src/app/share.rs,
//!   and is covered by its own tests and by fuzz/fuzz_targets/url_preset.rs);
//! - 1 s of simulation of any valid parameters (any effects, any rig, any
//!   rotor commands) gives finite states or a reported divergence naming the
//!   time and the state;
//! - the quaternion path never gives NaN, whatever the initial attitude and
//!   rates (through the Euler singularity at pitch ±90° too).
//!
//! Case counts keep the file under a few seconds at the test profile's
//! opt-level 2 for quadlab-core.
//!
//! Native only: proptest is a native dev-dependency (the readers' behaviour
//! in wasm is the same code, covered by the other suites there).
#![cfg(not(target_arch = "wasm32"))]

use proptest::prelude::*;
use proptest::test_runner::Config;
use quadlab_core::control::{ControllerConfig, Scenario};
use quadlab_core::diagnosis::log::Log;
use quadlab_core::identification::inertia_parts;
use quadlab_core::integrator::{simulate, Init, Inputs, SimOptions};
use quadlab_core::io::bench::BenchData;
use quadlab_core::io::inputs::read_inputs;
use quadlab_core::io::Table;
use quadlab_core::{Model, Params, Rig};
use serde_json::{json, Value};

// ---------------------------------------------------------------------------
// Readers never panic.

/// Every reader on one text; each error must start with the file's name.
fn read_all(text: &str) {
    let tb = Params::preset("testbench-1200").unwrap();
    let named = |r: Result<(), quadlab_core::Error>, src: &str| {
        if let Err(e) = r {
            let m = e.to_string();
            assert!(m.starts_with(src), "error does not name '{src}': {m}");
            assert!(!m.is_empty() && m.lines().count() <= 4, "{m}");
        }
    };
    named(Table::parse(text, "t.csv").map(drop), "t.csv");
    named(read_inputs(text, "u.csv", None).map(drop), "u.csv");
    named(read_inputs(text, "u.csv", Some(&tb)).map(drop), "u.csv");
    named(BenchData::parse(text, "b.csv").map(drop), "b.csv");
    named(Log::read(text, "l.csv", None).map(drop), "l.csv");
    named(
        Log::read(text, "l.csv", Some(Rig::HingeY)).map(drop),
        "l.csv",
    );
    named(Params::from_json_str(text, "p.json").map(drop), "p.json");
    named(Scenario::from_json_str(text, "s.json").map(drop), "s.json");
    let base = ControllerConfig::for_vehicle(&tb);
    named(
        ControllerConfig::from_json_str(text, "c.json", &base).map(drop),
        "c.json",
    );
    named(Init::from_json_str(text, "i.json").map(drop), "i.json");
    let parts = inertia_parts::from_json_str(text, "parts.json");
    if let Ok(c) = &parts {
        // No silent inf or NaN: what is accepted is finite.
        let all = c
            .com
            .iter()
            .chain(c.tensor.iter().flatten())
            .chain(&c.principal);
        assert!(
            c.mass.is_finite() && all.copied().all(f64::is_finite),
            "{c:?}"
        );
    }
    named(parts.map(drop), "parts.json");
}

const RCB: &str = include_str!("../../../tests/data/bench/rcbenchmark-strawson2018/a1_7.csv");

/// Small valid files of each kind, for mutation.
fn valid_files() -> Vec<String> {
    let mut log = String::from("# rig: hinge-x\nt,mx,roll,p\n");
    for i in 0..12 {
        let t = i as f64 * 0.05;
        log.push_str(&format!("{t},0.01,{},{}\n", 0.5 * t * t, t));
    }
    vec![
        RCB.to_string(),
        "t,w1,w2,w3,w4,mx\n0,600,600,600,600,0\n0.1,610,600,600,600,0.01\n".into(),
        "t;pwm1;pwm2;pwm3;pwm4\n0;1500;1500;1500;1500\n".into(),
        "# rotors: 2\nt pwm w thrust(kgf) torque[N·mm]\n0 1100 100 0.1 5\n0.1 1200 200 0.2 6\n"
            .into(),
        log,
        include_str!("../presets/testbench-1200.json").into(),
        include_str!("../scenarios/room-tour.json").into(),
        include_str!("../scenarios/vrml-sequence.json").into(),
        r#"{"rate_hz": 250, "attitude": {"roll": {"kp": 50}}, "position": {"max_tilt": 0.3}}"#
            .into(),
        r#"{"z": 1, "pitch": 1.5707963267948966, "w1": 600}"#.into(),
        r#"{"parts": [{"type": "rod", "mass": 0.05, "from": [-0.2, 0, 0], "to": [0.2, 0, 0]},
            {"type": "cylinder", "mass": 0.1, "radius": 0.02, "height": 0.03, "axis": [1, 1, 0]},
            {"type": "point", "mass": 0.06, "at": [0.2, 0, 0]}]}"#
            .into(),
    ]
}

/// An edit of a text: (where, as a fraction of its length; what; a byte).
fn mutate(text: &str, edits: &[(f64, u8, u8)]) -> String {
    let mut b = text.as_bytes().to_vec();
    // Bytes that matter to these formats, most edits draw from them.
    const SPECIAL: &[u8] = b",;\t \n\r#:\"{}[]-+.eE0123456789nNaAiIfF\\\xef\xbb\xbf";
    for &(at, op, byte) in edits {
        let i = ((at * b.len() as f64) as usize).min(b.len());
        let c = if byte < 200 {
            SPECIAL[byte as usize % SPECIAL.len()]
        } else {
            byte
        };
        match op % 4 {
            0 => b.insert(i, c),
            1 if i < b.len() => {
                b.remove(i);
            }
            2 if i < b.len() => b[i] = c,
            _ => {
                // Cut the text short, or repeat a piece of it.
                if op % 8 == 3 {
                    b.truncate(i);
                } else {
                    let j = (i + byte as usize).min(b.len());
                    let piece = b[i..j].to_vec();
                    b.splice(i..i, piece);
                }
            }
        }
    }
    String::from_utf8_lossy(&b).into_owned()
}

proptest! {
    #![proptest_config(Config::with_cases(1024))]

    #[test]
    fn readers_never_panic_on_any_bytes(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        read_all(&String::from_utf8_lossy(&bytes));
    }

    #[test]
    fn readers_never_panic_on_format_like_text(text in "[tw1-4mxyzrollpitchq,;\t \n#:\"{}\\[\\]0-9.eE+-]{0,300}") {
        read_all(&text);
    }

    #[test]
    fn readers_never_panic_on_mutated_valid_files(
        which in 0usize..11,
        edits in proptest::collection::vec((0.0f64..1.0, any::<u8>(), any::<u8>()), 1..6),
    ) {
        let files = valid_files();
        read_all(&mutate(&files[which % files.len()], &edits));
    }
}

#[test]
fn the_mutation_seeds_are_valid() {
    // The mutations start from files that read: the property above covers
    // what lies just beside them.
    let files = valid_files();
    assert!(BenchData::parse(&files[0], "b").is_ok());
    assert!(read_inputs(&files[1], "u", None).is_ok());
    assert!(read_inputs(
        &files[2],
        "u",
        Some(&Params::preset("testbench-1200").unwrap())
    )
    .is_ok());
    assert!(BenchData::parse(&files[3], "b").is_ok());
    Log::read(&files[4], "l", None).unwrap();
    Params::from_json_str(&files[5], "p").unwrap();
    Scenario::from_json_str(&files[6], "s").unwrap();
    Scenario::from_json_str(&files[7], "s").unwrap();
    let base = ControllerConfig::for_vehicle(&Params::default());
    ControllerConfig::from_json_str(&files[8], "c", &base).unwrap();
    Init::from_json_str(&files[9], "i").unwrap();
    inertia_parts::from_json_str(&files[10], "parts").unwrap();
}

// ---------------------------------------------------------------------------
// Valid parameters, as JSON.

/// A positive value around `typical`, spread over `decades` either side.
fn around(typical: f64, decades: f64) -> impl Strategy<Value = f64> {
    (-decades..decades).prop_map(move |e| typical * 10f64.powf(e))
}

fn vec3(typical: f64, decades: f64) -> impl Strategy<Value = [f64; 3]> {
    [
        around(typical, decades),
        around(typical, decades),
        around(typical, decades),
    ]
}

/// Any f64 with finite bits in a range, including awkward ones (subnormal
/// neighbourhoods are excluded by the range).
/// Effects drawn over their own spread, at most `decades` either side of
/// their typical size (a "plausible" vehicle has a rotor inertia a small part
/// of the body's, not two thirds of it: RK4 at 1 ms is then no longer stable
/// against the gyroscopic precession, J_r·Ω/I ≈ 3500 rad/s).
fn effects_json(decades: f64) -> impl Strategy<Value = Value> {
    let d = |own: f64| own.min(decades);
    let lin = proptest::option::of(vec3(0.1, d(2.0)).prop_map(|a| json!({"A": a})));
    let quad = proptest::option::of(vec3(0.01, d(2.0)).prop_map(|k| json!({"K": k})));
    let rot = proptest::option::of(vec3(1e-5, d(2.0)).prop_map(|k| json!({"K_eta": k})));
    let gyro = proptest::option::of(around(3e-5, d(2.0)).prop_map(|j| json!({"J_r": j})));
    let lag = proptest::option::of(around(0.05, d(1.5)).prop_map(|t| json!({"tau_m": t})));
    let ground = proptest::option::of(around(0.1, d(1.0)).prop_map(|r| json!({"R_p": r})));
    let sag = proptest::option::of(around(0.01, d(2.0)).prop_map(|s| json!({"sigma": s})));
    let wind = proptest::option::of(
        [-2.0f64..2.0, -2.0f64..2.0, -2.0f64..2.0].prop_map(|f| json!({"F_w": f})),
    );
    let imb = proptest::option::of(
        (1u8..=4, -0.5f64..0.5).prop_map(|(m, d)| json!({"motor": m, "delta": d})),
    );
    let pend = proptest::option::of((-0.1f64..0.1).prop_map(|d| json!({"d": d})));
    let fric = proptest::option::of(around(1e-3, d(2.0)).prop_map(|c| json!({"c": c})));
    (
        lin, quad, rot, gyro, lag, ground, sag, wind, imb, pend, fric,
    )
        .prop_map(
            |(lin, quad, rot, gyro, lag, ground, sag, wind, imb, pend, fric)| {
                let mut m = serde_json::Map::new();
                for (k, v) in [
                    ("linear_drag", lin),
                    ("quadratic_drag", quad),
                    ("rotational_drag", rot),
                    ("gyroscopic", gyro),
                    ("motor_lag", lag),
                    ("ground_effect", ground),
                    ("battery_sag", sag),
                    ("wind", wind),
                    ("motor_imbalance", imb),
                    ("pendulum_offset", pend),
                    ("bearing_friction", fric),
                ] {
                    if let Some(v) = v {
                        m.insert(k.into(), v);
                    }
                }
                Value::Object(m)
            },
        )
}

/// A parameters file within the validation rules of FORMATS §2, with any
/// effects and quadlab's optional keys; `decades` spreads the numbers.
fn params_json(decades: f64) -> impl Strategy<Value = Value> {
    (
        (
            around(0.5, decades),
            around(0.2, decades),
            around(3e-6, decades),
            prop_oneof![Just(0.0), around(1e-7, decades)],
            vec3(5e-3, decades),
            proptest::option::of(around(9.81, 1.0)),
            proptest::option::of(prop_oneof![Just("plus"), Just("x")]),
        ),
        (
            effects_json(decades),
            proptest::option::of((around(0.01, 1.0), -20.0f64..20.0)),
            proptest::option::of(prop_oneof![Just(0.0), around(0.03, 1.0)]),
            proptest::option::of(around(1000.0, 1.0)),
            proptest::option::of("[a-z0-9 -]{0,12}"),
            proptest::option::of(any::<i32>()),
        ),
    )
        .prop_map(|((mass, arm, k, b, inertia, g, layout), (effects, pwm, r_h, w_max, name, extra))| {
            let mut v = json!({"mass": mass, "arm": arm, "k": k, "b": b, "inertia": inertia, "effects": effects});
            let m = v.as_object_mut().unwrap();
            if let Some(g) = g {
                m.insert("g".into(), json!(g));
            }
            if let Some(l) = layout {
                m.insert("layout".into(), json!(l));
            }
            if let Some((kha, khb)) = pwm {
                m.insert("pwm".into(), json!({"kHa": kha, "kHb": khb}));
            }
            if let Some(x) = r_h {
                m.insert("R_H".into(), json!(x));
            }
            if let Some(x) = w_max {
                m.insert("w_max".into(), json!(x));
            }
            if let Some(n) = name {
                m.insert("name".into(), json!(n));
            }
            if let Some(x) = extra {
                m.insert("color".into(), json!({"rgb": [x, 1.5, null], "note": "kept"}));
            }
            v
        })
}

proptest! {
    #![proptest_config(Config::with_cases(1024))]

    #[test]
    fn accepted_parameters_round_trip_through_json(v in params_json(6.0)) {
        let p = Params::from_value(&v, "p.json").expect("valid by construction");
        // Through the JSON value.
        let back = Params::from_value(&p.to_value(), "again").unwrap();
        prop_assert_eq!(&back, &p);
        // Through the JSON text, compact and pretty: every f64 exactly.
        let text = serde_json::to_string(&p.to_value()).unwrap();
        prop_assert_eq!(&Params::from_json_str(&text, "text").unwrap(), &p);
        prop_assert_eq!(&Params::from_json_str(&p.to_json_pretty(), "pretty").unwrap(), &p);
        // What the user wrote reads the same as what was written back.
        prop_assert_eq!(&Params::from_json_str(&v.to_string(), "user").unwrap(), &p);
    }
}

// ---------------------------------------------------------------------------
// Simulation: finite, or a reported divergence.

fn rig_strategy() -> impl Strategy<Value = Rig> {
    prop_oneof![
        Just(Rig::Free),
        Just(Rig::Gimbal),
        Just(Rig::HingeX),
        Just(Rig::HingeY)
    ]
}

/// Commands over 1 s: rows at random times, rotor speeds as factors of hover.
fn schedule() -> impl Strategy<Value = Vec<(f64, [f64; 4], [f64; 3])>> {
    proptest::collection::vec(
        (
            0.01f64..0.19,
            [0.0f64..2.0, 0.0f64..2.0, 0.0f64..2.0, 0.0f64..2.0],
            [-0.5f64..0.5, -0.5f64..0.5, -0.5f64..0.5],
        ),
        1..6,
    )
}

fn inputs_for(p: &Params, rows: &[(f64, [f64; 4], [f64; 3])]) -> Inputs {
    let hover = p.hover_speed();
    let mut u = Inputs::default();
    let mut t = 0.0;
    for (dt, f, m) in rows {
        u.t.push(t);
        u.w.push(f.map(|x| x * hover));
        u.m.push(*m);
        t += dt;
    }
    // The last row ends the run at 1 s.
    let last = *u.w.last().unwrap();
    u.t.push(t.max(1.0));
    u.w.push(last);
    u.m.push([0.0; 3]);
    u
}

fn check_run(model: &Model, inputs: &Inputs, init: &Init) -> Result<bool, TestCaseError> {
    let t_end = *inputs.t.last().unwrap();
    match simulate(model, inputs, init, SimOptions::default()) {
        Ok(tr) => {
            prop_assert_eq!(tr.x.len(), inputs.len());
            for (row, w) in tr.x.iter().zip(&tr.rotor) {
                prop_assert!(
                    row.iter().chain(w).all(|v| v.is_finite()),
                    "non-finite row {:?} {:?}",
                    row,
                    w
                );
            }
            Ok(true)
        }
        Err(d) => {
            // The message names the time and the state; what came before is kept.
            prop_assert!(
                d.message.starts_with("simulation diverged at t = "),
                "{}",
                d.message
            );
            prop_assert!(
                d.message.contains(&format!("t = {:.6} s", d.t)),
                "{} / {}",
                d.message,
                d.t
            );
            prop_assert!(
                d.message.contains(" '") && d.message.contains("' "),
                "names no state: {}",
                d.message
            );
            prop_assert!(d.t > inputs.t[0] && d.t <= t_end + 1e-9, "{}", d.t);
            prop_assert!(!d.partial.t.is_empty() && d.partial.t.len() < inputs.len());
            for row in &d.partial.x {
                prop_assert!(row.iter().all(|v| v.is_finite()), "kept row {:?}", row);
            }
            Ok(false)
        }
    }
}

proptest! {
    #![proptest_config(Config::with_cases(256))]

    /// Parameters as far as the rules allow (six decades either side of a
    /// real vehicle): anything may happen, except a silent NaN.
    #[test]
    fn any_valid_parameters_simulate_finite_or_report_divergence(
        v in params_json(6.0), rig in rig_strategy(), rows in schedule(),
    ) {
        let p = Params::from_value(&v, "p.json").unwrap();
        check_run(&Model::new(&p, rig), &inputs_for(&p, &rows), &Init::default())?;
    }

    /// Parameters near a real vehicle (half a decade either side), any
    /// effects, any rig, commands up to twice hover: finite, and not taken
    /// for a divergence (the bounds are no hair trigger).
    #[test]
    fn plausible_parameters_simulate_finite(v in params_json(0.5), rig in rig_strategy(), rows in schedule()) {
        let p = Params::from_value(&v, "p.json").unwrap();
        let finite = check_run(&Model::new(&p, rig), &inputs_for(&p, &rows), &Init::default())?;
        prop_assert!(finite, "a plausible vehicle was reported diverged");
    }
}

#[test]
fn divergence_is_reported_not_silent() {
    // A vehicle of 1 mg with rotors at full speed: it leaves physics at
    // once; the run stops naming the time and the state.
    let p = Params {
        mass: 1e-6,
        inertia: [1e-12; 3],
        ..Params::default()
    };
    let w = 1e4;
    let inputs = Inputs {
        t: vec![0.0, 0.5, 1.0],
        w: vec![[w, 0.0, w, 0.0], [w; 4], [w; 4]],
        m: vec![[0.0; 3]; 3],
    };
    let d = simulate(
        &Model::new(&p, Rig::Free),
        &inputs,
        &Init::default(),
        SimOptions::default(),
    )
    .unwrap_err();
    // Checked at every step: the time is the step's, within the first
    // 0.5 s interval, not the interval's end.
    assert!(d.t > 0.0 && d.t <= 0.002, "{}", d.t);
    let want = format!("simulation diverged at t = {:.6} s:", d.t);
    assert!(d.message.starts_with(&want), "{}", d.message);
    let states = [
        "x", "y", "z", "vx", "vy", "vz", "q0", "q1", "q2", "q3", "p", "q", "r", "w1", "w2", "w3",
        "w4",
    ];
    assert!(
        states.iter().any(|s| d.message.contains(&format!("'{s}'"))),
        "{}",
        d.message
    );
    assert_eq!(d.partial.t, vec![0.0]);
}

// ---------------------------------------------------------------------------
// The Euler singularity: never NaN on the quaternion path.

proptest! {
    #![proptest_config(Config::with_cases(256))]

    #[test]
    fn quaternion_path_has_no_nan_at_any_attitude(
        roll in -7.0f64..7.0,
        pitch in prop_oneof![
            -1.6f64..1.6,
            // At and around ±90°, to the last bits.
            (-1e-6f64..1e-6).prop_map(|e| std::f64::consts::FRAC_PI_2 + e),
            (-1e-6f64..1e-6).prop_map(|e| -std::f64::consts::FRAC_PI_2 + e),
            Just(std::f64::consts::FRAC_PI_2),
            Just(-std::f64::consts::FRAC_PI_2),
        ],
        yaw in -7.0f64..7.0,
        rates in [-20.0f64..20.0, -20.0f64..20.0, -20.0f64..20.0],
        f in [0.0f64..1.5, 0.0f64..1.5, 0.0f64..1.5, 0.0f64..1.5],
    ) {
        let p = Params::preset("luukkonen-450").unwrap();
        let mut init = Init::default();
        for (k, v) in [("roll", roll), ("pitch", pitch), ("yaw", yaw), ("p", rates[0]), ("q", rates[1]), ("r", rates[2])] {
            init.set(k, v);
        }
        let hover = p.hover_speed();
        let n = 21;
        let inputs = Inputs {
            t: (0..n).map(|i| i as f64 * 0.025).collect(),
            w: vec![f.map(|x| x * hover); n],
            m: vec![[0.0; 3]; n],
        };
        let tr = simulate(&Model::new(&p, Rig::Free), &inputs, &init, SimOptions::default())
            .map_err(|d| TestCaseError::fail(d.message))?;
        for row in &tr.x {
            prop_assert!(row.iter().all(|v| v.is_finite()), "{:?}", row);
            prop_assert!(row[7].abs() <= std::f64::consts::FRAC_PI_2 + 1e-12, "pitch within ±90°: {:?}", row);
        }
        // The first row is the initial state (up to the angles' own form).
        prop_assert!((tr.x[0][9] - rates[0]).abs() < 1e-12);
    }
}
