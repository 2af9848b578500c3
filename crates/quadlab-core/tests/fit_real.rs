//! Real bench files: the copies in tests/data/bench (always; they travel
//! with their LICENSE files) fit with plausible values, and every file of
//! ../shared/data/real loads and fits (only where that folder exists; the
//! test says so and passes otherwise, as the project must build without it).

#[cfg(target_arch = "wasm32")]
use wasm_bindgen_test::wasm_bindgen_test as test;

use quadlab_core::identification::{fit, fit_files, misses, FitOptions, HoverOptions, Kind};
use quadlab_core::io::bench::{BenchData, Format};

macro_rules! rcb {
    ($($name:literal),*) => {
        [$(($name, include_str!(concat!("../../../tests/data/bench/rcbenchmark-strawson2018/", $name, ".csv")))),*]
    };
}

const RCB: [(&str, &str); 9] =
    rcb!("a1_7", "a1_11", "a2_7", "a2_11", "a5_7", "a5_11", "a8_7", "a8_11", "h4_11");
const CF: [(&str, &str); 2] = [
    (
        "cf21_stock2",
        include_str!("../../../tests/data/bench/crazyflie-bitcraze2021/cf21_stock2.csv"),
    ),
    (
        "cf2.1-stock-prop",
        include_str!("../../../tests/data/bench/crazyflie-bitcraze2021/cf2.1-stock-prop.csv"),
    ),
];
const LICENSES: [&str; 2] = [
    include_str!("../../../tests/data/bench/rcbenchmark-strawson2018/LICENSE"),
    include_str!("../../../tests/data/bench/crazyflie-bitcraze2021/LICENSE"),
];

fn opts() -> FitOptions {
    FitOptions::default()
}

#[test]
fn copies_carry_their_licence() {
    for l in LICENSES {
        assert!(l.starts_with("MIT License"), "{}", &l[..20]);
    }
}

#[test]
fn rcbenchmark_copies_fit_plausibly() {
    for (name, text) in RCB {
        let d = BenchData::parse(text, name).unwrap();
        assert_eq!(d.format, Format::RcBenchmark);
        let ts = fit(&d, Kind::ThrustSpeed, &opts()).unwrap();
        let k = ts.value("k");
        // A 5-inch propeller: k of order 1e-6 N·s² (thrust ~3 N at ~1600 rad/s).
        assert!((5e-7..3e-6).contains(&k), "{name}: k = {k}");
        assert!(ts.r2 > 0.95, "{name}: R² = {}", ts.r2);
        let tp = fit(&d, Kind::ThrustPwm, &opts()).unwrap();
        let (a, b) = (tp.value("kHa"), tp.value("kHb"));
        // Zero thrust near the bottom of the ESC range (1000..1200 µs).
        assert!(
            a > 0.0 && (900.0..1300.0).contains(&(-b / a)),
            "{name}: kHa {a} kHb {b}"
        );
        let kd = fit(&d, Kind::DragPower, &opts()).unwrap().value("k_D");
        // The drag/thrust ratio b/k of a propeller is a few mm to a few cm.
        let ratio = kd / k;
        assert!(
            (0.003..0.04).contains(&ratio),
            "{name}: k_D {kd}, k_D/k {ratio}"
        );
        println!("{name}: k = {k:.4e} N·s² (R² {:.4}), kHa = {a:.5} N/µs, kHb = {b:.4} N, k_D = {kd:.4e} N·m·s²", ts.r2);
    }
}

#[test]
fn motor_constants_of_the_emax_2600kv() {
    // Motor a (EMAX RS2205S, 2600 kv nameplate) on four propellers, 2S and 3S.
    let files: Vec<BenchData> = RCB
        .iter()
        .filter(|(n, _)| n.starts_with('a'))
        .map(|(n, t)| BenchData::parse(t, n).unwrap())
        .collect();
    assert_eq!(files.len(), 8);
    let r = fit_files(&files, Kind::MotorConstants, &opts()).unwrap();
    let kv_rpm = r.extra["Kv_rpm_per_V"].as_f64().unwrap();
    println!(
        "motor a: Kv = {kv_rpm:.0} RPM/V, R = {:.4} Ω, I0 = {:.3} A ({} full-throttle rows)",
        r.value("R"),
        r.value("I0"),
        r.n
    );
    // Loaded motors read a little below the no-load nameplate figure.
    assert!(
        (0.85 * 2600.0..1.05 * 2600.0).contains(&kv_rpm),
        "Kv {kv_rpm}"
    );
    assert!((0.02..0.5).contains(&r.value("R")), "R {}", r.value("R"));
    assert!((0.0..5.0).contains(&r.value("I0")), "I0 {}", r.value("I0"));
    // The motor model's drag agrees with the power method's within a factor 2.
    let b_model = r.extra["current_fit"]["b_per_file"]["a1_7"]
        .as_f64()
        .unwrap();
    let kd = fit(&files[0], Kind::DragPower, &opts())
        .unwrap()
        .value("k_D");
    assert!(
        (0.5..2.0).contains(&(b_model / kd)),
        "b {b_model} vs k_D {kd}"
    );
}

#[test]
fn crazyflie_logs_fit_and_diagnose() {
    for (name, text) in CF {
        let d = BenchData::parse(text, name).unwrap();
        assert_eq!((d.format, d.rotors), (Format::Crazyflie, 4));
        let ts = fit(&d, Kind::ThrustSpeed, &opts()).unwrap();
        let k = ts.value("k");
        // Crazyflie 2.x rotors: k ≈ 2e-8 N·s² (per rotor, weight/4).
        assert!((1e-8..4e-8).contains(&k), "{name}: k = {k}");
        assert!(ts.r2 > 0.95, "{name}: R² {}", ts.r2);
        let m = misses::explain(&d, &ts).unwrap();
        println!(
            "{name} thrust-speed: k = {k:.4e}, R² {:.4}; misses: {} (gain {:.2})",
            ts.r2, m.verdict, m.gain
        );
        assert_ne!(m.verdict, "none");
        assert!(m.gain > 0.3, "{name}: {}", m.to_text());
        let tp = fit(&d, Kind::ThrustPwm, &opts()).unwrap();
        let m = misses::explain(&d, &tp).unwrap();
        println!(
            "{name} thrust-pwm: kHa = {:.4e} N/count, kHb = {:.4e} N; misses: {} (gain {:.2}), extended {:?}",
            tp.value("kHa"),
            tp.value("kHb"),
            m.verdict,
            m.gain,
            m.extended
        );
        // The ramps hold each command for ~100 rows while the rotor and the
        // load cell catch up, and the battery drains: the line misses the
        // lag or the battery.
        assert!(
            m.verdict.starts_with("input_lag") || m.verdict.starts_with("battery_voltage"),
            "{}",
            m.to_text()
        );
        assert!(m.gain > 0.5, "{}", m.to_text());
        // No time column: motor-step's T (s) needs the sample period.
        let e = fit(&d, Kind::MotorStep, &opts()).unwrap_err().to_string();
        assert!(e.contains("--dt"), "{e}");
        let mut o = opts();
        o.dt = Some(1.0);
        let ms = fit(&d, Kind::MotorStep, &o).unwrap();
        assert!(
            ms.value("K") > 0.0 && ms.value("T") > 1.0,
            "T in sample periods: {}",
            ms.value("T")
        );
    }
}

#[test]
fn crazyflie_hover_power_and_flight_time() {
    // A 27 g Crazyflie 2.1, 46 mm propellers, 250 mAh at 3.7 V.
    let d = BenchData::parse(CF[0].1, CF[0].0).unwrap();
    let mut o = opts();
    o.hover = HoverOptions {
        mass: Some(0.027),
        prop_diameter: Some(0.046),
        battery_wh: Some(0.925),
        ..Default::default()
    };
    let r = fit(&d, Kind::Power, &o).unwrap();
    let h = &r.extra["hover"];
    let p = h["electrical_power"].as_f64().unwrap();
    let t = h["flight_time_s"].as_f64().unwrap() / 60.0;
    let fm = h["figure_of_merit_overall"].as_f64().unwrap();
    println!("Crazyflie hover: {p:.2} W, {t:.1} min, ideal/electrical {fm:.3}");
    // Bitcraze quotes about 7 minutes of flight; hover power a few watts.
    assert!((3.0..15.0).contains(&p), "{p} W");
    assert!((3.0..12.0).contains(&t), "{t} min");
    assert!((0.05..0.8).contains(&fm), "{fm}");
}

/// Nameplate Kv (RPM/V) of the 13 motors of the RCbenchmark set (README).
#[cfg(not(target_arch = "wasm32"))]
const NAMEPLATE: [(char, f64); 13] = [
    ('a', 2600.0),
    ('b', 2500.0),
    ('c', 2450.0),
    ('d', 2300.0),
    ('e', 2400.0),
    ('f', 2350.0),
    ('g', 2000.0),
    ('h', 2400.0),
    ('i', 2300.0),
    ('j', 2400.0),
    ('k', 2400.0),
    ('l', 2800.0),
    ('m', 2400.0),
];

#[cfg(not(target_arch = "wasm32"))]
#[test]
fn every_shared_real_file_loads_and_fits() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/real");
    if !root.is_dir() {
        println!(
            "note: {} not found: the shared real-data check is skipped",
            root.display()
        );
        return;
    }
    let mut loaded = 0;
    let mut by_motor: std::collections::BTreeMap<char, Vec<BenchData>> = Default::default();
    for sub in ["rcbenchmark-strawson2018", "crazyflie-bitcraze2021"] {
        let dir = root.join(sub);
        assert!(dir.join("LICENSE").is_file(), "{sub} has its LICENSE");
        let mut names: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .collect();
        names.sort();
        for p in names
            .iter()
            .filter(|p| p.extension().is_some_and(|e| e == "csv"))
        {
            let text = String::from_utf8_lossy(&std::fs::read(p).unwrap()).into_owned();
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            let d = BenchData::parse(&text, &name).unwrap_or_else(|e| panic!("{e}"));
            let ts = fit(&d, Kind::ThrustSpeed, &opts()).unwrap_or_else(|e| panic!("{e}"));
            assert!(ts.r2 > 0.95, "{name}: thrust-speed R² {}", ts.r2);
            let k = ts.value("k");
            match d.format {
                Format::RcBenchmark => assert!((3e-7..5e-6).contains(&k), "{name}: k {k}"),
                Format::Crazyflie => assert!((1e-8..4e-8).contains(&k), "{name}: k {k}"),
                Format::Canonical => panic!("{name}: format not recognised"),
            }
            for kind in [
                Kind::ThrustPwm,
                Kind::ThrustPwm2,
                Kind::DragPower,
                Kind::Power,
            ] {
                fit(&d, kind, &opts()).unwrap_or_else(|e| panic!("{name} {}: {e}", kind.name()));
            }
            if d.format == Format::RcBenchmark {
                by_motor
                    .entry(name.chars().next().unwrap())
                    .or_default()
                    .push(d);
            }
            loaded += 1;
        }
    }
    println!("loaded and fitted {loaded} real files");
    assert_eq!(loaded, 210);
    for (m, plate) in NAMEPLATE {
        let files = &by_motor[&m];
        let r = fit_files(files, Kind::MotorConstants, &opts()).unwrap();
        let kv = r.extra["Kv_rpm_per_V"].as_f64().unwrap();
        println!(
            "motor {m}: {} files, Kv = {kv:.0} RPM/V (nameplate {plate}), R = {:.3} Ω, I0 = {:.2} A",
            files.len(),
            r.value("R"),
            r.value("I0")
        );
        if m == 'm' {
            // Its ESC never reaches full duty at 2000 µs (9068 RPM at 7.3 V
            // and 1.8 A on m1_7): the full-throttle assumption fails there.
            continue;
        }
        assert!(
            (kv / plate - 1.0).abs() < 0.15,
            "motor {m}: Kv {kv} vs {plate}"
        );
    }
}
