//! Coverage of the fits' 95 % intervals: synthetic bench files with known
//! truth and Gaussian noise, 200 seeded trials per fit; the true value must
//! fall inside the reported interval in 90–99 % of them. This checks the
//! standard errors, not only the estimates: intervals that are too narrow
//! cover too rarely, too wide ones too often. Each trial goes through the
//! whole path a user's file takes (CSV text → BenchData → fit).
//!
//! Also: the test-benches paper's numbers (kHa = 0.0099 N/µs,
//! kHb = −10.8766 N, R_H = 0.0185 m, Ixx = 0.015 kg·m² from 0.125 N·m)
//! recovered from data synthesised with them.

#[cfg(target_arch = "wasm32")]
use wasm_bindgen_test::wasm_bindgen_test as test;

use quadlab_core::identification::{fit, Axis, FitOptions, FitReport, Kind};
use quadlab_core::io::bench::BenchData;
use rand::rngs::StdRng;
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};

const TRIALS: usize = 200;

fn noise(rng: &mut StdRng, sd: f64) -> f64 {
    Normal::new(0.0, sd).unwrap().sample(rng)
}

/// Run `TRIALS` seeded trials of `make` (CSV text) + `kind`, and check that
/// each (param, truth) is covered 90–99 % of the time.
fn coverage(
    label: &str,
    kind: Kind,
    opts: &FitOptions,
    truth: &[(&str, f64)],
    make: impl Fn(&mut StdRng) -> String,
) {
    let mut hits = vec![0usize; truth.len()];
    for trial in 0..TRIALS {
        let mut rng = StdRng::seed_from_u64(1000 + trial as u64);
        let text = make(&mut rng);
        let d = BenchData::parse(&text, label).unwrap();
        let r = fit(&d, kind, opts).unwrap_or_else(|e| panic!("{label} trial {trial}: {e}"));
        count(&r, truth, &mut hits);
    }
    report(label, truth, &hits);
}

fn count(r: &FitReport, truth: &[(&str, f64)], hits: &mut [usize]) {
    for (j, (name, v)) in truth.iter().enumerate() {
        let e = r.get(name).unwrap_or_else(|| panic!("no estimate {name}"));
        if e.ci95.0 <= *v && *v <= e.ci95.1 {
            hits[j] += 1;
        }
    }
}

fn report(label: &str, truth: &[(&str, f64)], hits: &[usize]) {
    for (j, (name, _)) in truth.iter().enumerate() {
        let c = hits[j] as f64 / TRIALS as f64;
        println!("coverage {label} {name}: {:.1} % of {TRIALS}", 100.0 * c);
        assert!(
            (0.90..=0.99).contains(&c),
            "{label} {name}: 95 % interval covers the truth in {:.1} % of trials",
            100.0 * c
        );
    }
}

#[test]
fn coverage_thrust_pwm() {
    let (a, b) = (0.0099, -10.8766);
    coverage(
        "thrust-pwm",
        Kind::ThrustPwm,
        &FitOptions::default(),
        &[("kHa", a), ("kHb", b)],
        |rng| {
            let mut s = String::from("pwm,thrust\n");
            for i in 0..40 {
                let u = 1150.0 + 20.0 * i as f64;
                s.push_str(&format!("{u},{}\n", a * u + b + noise(rng, 0.05)));
            }
            s
        },
    );
}

#[test]
fn coverage_thrust_pwm2() {
    let (c2, c1, c0) = (2e-6, -0.002, 0.3);
    coverage(
        "thrust-pwm2",
        Kind::ThrustPwm2,
        &FitOptions::default(),
        &[("c2", c2), ("c1", c1), ("c0", c0)],
        |rng| {
            let mut s = String::from("ESC signal (µs),Thrust (N)\n");
            for i in 0..40 {
                let u = 1100.0 + 20.0 * i as f64;
                s.push_str(&format!(
                    "{u},{}\n",
                    c2 * u * u + c1 * u + c0 + noise(rng, 0.03)
                ));
            }
            s
        },
    );
}

#[test]
fn coverage_thrust_speed() {
    let k = 2.98e-6;
    coverage(
        "thrust-speed",
        Kind::ThrustSpeed,
        &FitOptions::default(),
        &[("k", k)],
        |rng| {
            // RPM and grams-force, as a thrust stand exports them.
            let mut s = String::from("Motor Electrical Speed (RPM),Thrust (gf)\n");
            for i in 0..30 {
                let w: f64 = 100.0 + 25.0 * i as f64;
                let f = k * w * w + noise(rng, 0.01);
                s.push_str(&format!(
                    "{},{}\n",
                    w * 30.0 / std::f64::consts::PI,
                    f / 9.80665 * 1000.0
                ));
            }
            s
        },
    );
}

#[test]
fn coverage_torque_thrust_and_speed() {
    let rh = 0.0185;
    coverage(
        "torque-thrust",
        Kind::TorqueThrust,
        &FitOptions::default(),
        &[("R_H", rh)],
        |rng| {
            let mut s = String::from("thrust,torque\n");
            for i in 0..25 {
                let f = 0.5 + 0.3 * i as f64;
                s.push_str(&format!("{f},{}\n", rh * f + noise(rng, 0.002)));
            }
            s
        },
    );
    let b = 1.14e-7;
    coverage(
        "torque-speed",
        Kind::TorqueSpeed,
        &FitOptions::default(),
        &[("b", b)],
        |rng| {
            // Four rotors on one cell (rpm1..rpm4): torque divided by 4.
            let mut s = String::from("rpm1,rpm2,rpm3,rpm4,torque\n");
            for i in 0..30 {
                let w: f64 = 100.0 + 25.0 * i as f64;
                let rpm = w * 30.0 / std::f64::consts::PI;
                s.push_str(&format!(
                    "{rpm},{rpm},{rpm},{rpm},{}\n",
                    4.0 * b * w * w + noise(rng, 0.002)
                ));
            }
            s
        },
    );
}

/// A hinge-bench record: at rest, then constant acceleration M/I, then a stop.
fn hinge(rng: &mut StdRng, inertia: f64, moment: f64, rate: bool) -> String {
    let alpha = moment / inertia;
    let mut s = format!(
        "# rig: hinge-x\n# moment: {moment}\nt,{}\n",
        if rate { "p" } else { "roll" }
    );
    let t_stop = 0.1 + (2.0 * 0.8 / alpha).sqrt();
    for i in 0..120 {
        let t = i as f64 * 0.005;
        let tau = (t - 0.1).max(0.0);
        let v = if rate {
            if t < t_stop {
                alpha * tau
            } else {
                0.0
            }
        } else {
            (0.5 * alpha * tau * tau).min(0.8)
        };
        s.push_str(&format!(
            "{t},{}\n",
            v + noise(rng, if rate { 0.02 } else { 0.003 })
        ));
    }
    s
}

#[test]
fn coverage_inertia_step() {
    let opts = FitOptions::default();
    coverage(
        "inertia-step (angle)",
        Kind::InertiaStep,
        &opts,
        &[("I", 0.015)],
        |rng| hinge(rng, 0.015, 0.125, false),
    );
    coverage(
        "inertia-step (rate)",
        Kind::InertiaStep,
        &opts,
        &[("I", 0.015)],
        |rng| hinge(rng, 0.015, 0.125, true),
    );
}

#[test]
fn coverage_motor_step() {
    let (k, tc) = (0.9, 0.05);
    coverage(
        "motor-step",
        Kind::MotorStep,
        &FitOptions::default(),
        &[("K", k), ("T", tc)],
        |rng| {
            let mut s = String::from("t,pwm,w\n");
            let mut w = k * 1100.0 + 40.0;
            let mut prev: Option<(f64, f64)> = None;
            for i in 0..240 {
                let t = i as f64 * 0.005;
                if let Some((tp, up)) = prev {
                    let a = k * up + 40.0;
                    w = a + (w - a) * (-(t - tp) / tc).exp();
                }
                let u = [1100.0, 1300.0, 1500.0, 1250.0][(t / 0.3).floor() as usize % 4];
                s.push_str(&format!("{t},{u},{}\n", w + noise(rng, 2.0)));
                prev = Some((t, u));
            }
            s
        },
    );
}

#[test]
fn coverage_power_fits() {
    let (kd, eta) = (1.14e-7, 0.75);
    let opts = FitOptions::default();
    coverage(
        "drag-power",
        Kind::DragPower,
        &opts,
        &[("k_D", kd)],
        |rng| {
            let mut s = String::from("w,voltage,current\n");
            for i in 0..30 {
                let w: f64 = 200.0 + 25.0 * i as f64;
                let p = kd * w * w * w / eta + noise(rng, 0.5);
                s.push_str(&format!("{w},12,{}\n", p / 12.0));
            }
            s
        },
    );
    let (kv, r, i0, b) = (250.0_f64, 0.1, 0.8, 2e-8);
    coverage(
        "motor-constants",
        Kind::MotorConstants,
        &opts,
        &[("Kv", kv), ("R", r), ("I0", i0)],
        |rng| {
            let mut s = String::from("voltage,current,w\n");
            for i in 0..40 {
                let w = 50.0 * (i + 1) as f64;
                let cur = i0 + b * w * w * kv + noise(rng, 0.02);
                s.push_str(&format!(
                    "{},{cur},{w}\n",
                    r * cur + w / kv + noise(rng, 0.02)
                ));
            }
            s
        },
    );
    let (c, p0) = (5.0, 2.0);
    coverage(
        "power",
        Kind::Power,
        &opts,
        &[("c", c), ("P0", p0)],
        |rng| {
            let mut s = String::from("thrust,power\n");
            for i in 1..30 {
                let f: f64 = 0.2 * i as f64;
                s.push_str(&format!("{f},{}\n", c * f.powf(1.5) + p0 + noise(rng, 0.3)));
            }
            s
        },
    );
}

#[test]
fn paper_numbers_recovered_from_synthetic_benches() {
    let mut rng = StdRng::seed_from_u64(2024);
    // Thrust vs pulse width on the paper's vehicle: F > 0 from 1100 µs on.
    let mut s = String::from("pwm,thrust\n");
    for i in 0..60 {
        let u = 1120.0 + 10.0 * i as f64;
        s.push_str(&format!(
            "{u},{}\n",
            0.0099 * u - 10.8766 + noise(&mut rng, 0.05)
        ));
    }
    let r = fit(
        &BenchData::parse(&s, "paper-thrust").unwrap(),
        Kind::ThrustPwm,
        &FitOptions::default(),
    )
    .unwrap();
    let (a, b) = (r.get("kHa").unwrap(), r.get("kHb").unwrap());
    println!(
        "paper: kHa = {:.6} ± {:.6} N/µs, kHb = {:.4} ± {:.4} N",
        a.value, a.stderr, b.value, b.stderr
    );
    assert!((a.value - 0.0099).abs() < 2e-4 && a.ci95.0 < 0.0099 && 0.0099 < a.ci95.1);
    assert!((b.value + 10.8766).abs() < 0.3 && b.ci95.0 < -10.8766 && -10.8766 < b.ci95.1);
    // Torque vs thrust: R_H = 0.0185 m.
    let mut s = String::from("thrust,torque\n");
    for i in 0..40 {
        let f = 0.5 + 0.2 * i as f64;
        s.push_str(&format!("{f},{}\n", 0.0185 * f + noise(&mut rng, 0.002)));
    }
    let r = fit(
        &BenchData::parse(&s, "paper-torque").unwrap(),
        Kind::TorqueThrust,
        &FitOptions::default(),
    )
    .unwrap();
    let rh = r.get("R_H").unwrap();
    println!("paper: R_H = {:.5} ± {:.5} m", rh.value, rh.stderr);
    assert!((rh.value - 0.0185).abs() < 3e-4 && rh.ci95.0 < 0.0185 && 0.0185 < rh.ci95.1);
    // Ixx from 0.125 N·m on the hinge bench.
    let d = BenchData::parse(&hinge(&mut rng, 0.015, 0.125, false), "paper-hinge").unwrap();
    let r = fit(&d, Kind::InertiaStep, &FitOptions::default()).unwrap();
    let i = r.get("I").unwrap();
    println!(
        "paper: Ixx = {:.5} ± {:.5} kg·m² ({})",
        i.value, i.stderr, r.text_extra[0]
    );
    assert!((i.value - 0.015).abs() < 5e-4 && i.ci95.0 < 0.015 && 0.015 < i.ci95.1);
    assert_eq!(r.axis, Some(Axis::X));
    // Izz = 0.031 from 0.055 N·m on the gimbal bench (moment given as option).
    let mut text = hinge(&mut rng, 0.031, 0.055, false)
        .replace("# rig: hinge-x\n# moment: 0.055\n", "")
        .replace("roll", "yaw");
    text.insert_str(0, "# note: gimbal bench\n");
    let opts = FitOptions {
        moment: Some(0.055),
        ..Default::default()
    };
    let r = fit(
        &BenchData::parse(&text, "paper-gimbal").unwrap(),
        Kind::InertiaStep,
        &opts,
    )
    .unwrap();
    let i = r.get("I").unwrap();
    println!("paper: Izz = {:.5} ± {:.5} kg·m²", i.value, i.stderr);
    assert!((i.value - 0.031).abs() < 1.5e-3 && i.ci95.0 < 0.031 && 0.031 < i.ci95.1);
    assert_eq!(r.axis, Some(Axis::Z));
}
