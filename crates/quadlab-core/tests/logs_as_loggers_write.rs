//! Logs as real loggers write them (FORMATS §3.3, issue 13 item 1): a
//! gzipped real flight, the same flight with the dropped packets, stale
//! repeats and millimetre steps of a radio link, and a synthetic flight
//! with gaps, empty cells, repeats and pwm commands made here.

use quadlab_core::diagnosis::engine::Engine;
use quadlab_core::diagnosis::log::Log;
use quadlab_core::diagnosis::synth::{controlled_flight_log, Noise, SynthOptions};
use quadlab_core::diagnosis::{self, Options};
use quadlab_core::io::file_text;
use quadlab_core::Params;

const CP001: &[u8] =
    include_bytes!("../../../tests/data/flight/crazypad-masalimov2024/cp001.csv.gz");
const E8: &str = include_str!("../../../tests/data/flight/crazypad-masalimov2024/params_E8.json");

fn e8() -> Params {
    Params::from_json_str(E8, "params_E8.json").unwrap()
}

/// Windows of a log at horizon `h`.
fn windows(log: &Log, h: f64) -> Vec<(usize, usize)> {
    Engine::new(log.clone(), &e8(), Some(h), 3).windows
}

/// The log's text with rows dropped in runs (a radio link losing packets),
/// positions repeated in short runs, and positions written in whole mm.
fn as_radio_logged(text: &str) -> String {
    let mut out = String::new();
    let mut header: Vec<&str> = Vec::new();
    let mut held: Option<Vec<String>> = None;
    let mut row = 0usize;
    let mut skip = 0usize;
    for line in text.lines() {
        if line.starts_with('#') {
            out.push_str(line);
            out.push('\n');
            continue;
        }
        if header.is_empty() {
            header = line.split(',').collect();
            out.push_str(line);
            out.push('\n');
            continue;
        }
        row += 1;
        if skip > 0 {
            skip -= 1;
            continue;
        }
        // A gap of 3..12 rows (30-120 ms) every 17 rows, one of 30 rows.
        if row.is_multiple_of(17) {
            skip = if row == 17 * 12 { 30 } else { 3 + row % 10 };
            continue;
        }
        let mut cells: Vec<String> = line.split(',').map(str::to_string).collect();
        for (j, h) in header.iter().enumerate() {
            if ["x", "y", "z"].contains(h) {
                let v: f64 = cells[j].parse().unwrap();
                cells[j] = format!("{:.3}", (v * 1000.0).round() / 1000.0);
            }
        }
        // Positions repeated on 2 rows out of 11.
        if row % 11 < 2 {
            if let Some(h) = &held {
                for (j, name) in header.iter().enumerate() {
                    if ["x", "y", "z"].contains(name) {
                        cells[j] = h[j].clone();
                    }
                }
            }
        } else {
            held = Some(cells.clone());
        }
        out.push_str(&cells.join(","));
        out.push('\n');
    }
    out
}

#[test]
fn a_gzipped_real_flight_reads_as_its_text() {
    let text = file_text(CP001, "cp001.csv.gz").unwrap();
    assert!(text.starts_with("# rig: free"));
    let log = Log::read(&text, "cp001.csv.gz", None).unwrap();
    assert_eq!(log.len(), 631);
    assert_eq!(log.measured(), vec![0, 1, 2, 3, 4, 5, 8]);
    assert!(log.has_w && !log.from_pwm && log.wm.is_none());
    let vbat = log.vbat.as_ref().unwrap();
    assert!(vbat.iter().all(|v| (3.0..4.3).contains(v)));
    // vbat is quantised and slow: its repeats are measurements that did not
    // change only when they last longer than a dropped packet would.
    assert!(
        log.vbat_fresh
            .as_ref()
            .unwrap()
            .iter()
            .filter(|&&f| f)
            .count()
            >= 100
    );
    // 100 Hz, no gaps: windows over the whole flight at every horizon.
    for (h, at_least) in [(0.05, 120), (0.2, 30), (1.0, 10)] {
        let w = windows(&log, h);
        assert!(w.len() >= at_least, "{h}: {}", w.len());
        assert!(log.t[w.last().unwrap().1] > log.t[630] - 0.7, "{h}");
    }
}

#[test]
fn a_real_flight_with_dropped_packets_and_repeats_is_read_through_its_gaps() {
    let text = as_radio_logged(&file_text(CP001, "cp001.csv.gz").unwrap());
    let log = Log::read(&text, "radio.csv", None).unwrap();
    assert!(log.len() < 500, "{}", log.len());
    let gaps = log.t.windows(2).filter(|w| w[1] - w[0] > 0.03).count();
    assert!(gaps >= 30, "{gaps}");
    let stale = log.fresh[0]
        .as_ref()
        .unwrap()
        .iter()
        .filter(|&&f| !f)
        .count();
    assert!(stale >= 40, "{stale}");
    let t_end = log.t[log.len() - 1];
    for h in [0.05, 0.2, 1.0] {
        let w = windows(&log, h);
        // Windows on both sides of every gap, up to the end.
        assert!(w.len() >= 25, "{h}: {} windows", w.len());
        assert!(log.t[w.last().unwrap().1] > t_end - 0.7, "{h}");
        for &(a, b) in &w {
            assert!(
                log.t[a + 1..=b]
                    .iter()
                    .zip(&log.t[a..b])
                    .all(|(x, y)| x - y < 0.03),
                "{h}: a window spans a gap at {}",
                log.t[a]
            );
        }
    }
    // The quantised positions' noise is at least a millimetre's rounding.
    let eng = Engine::new(log.clone(), &e8(), Some(0.2), 3);
    assert!(
        eng.series.sigma[0] >= 1e-3 / 12f64.sqrt() - 1e-12,
        "{}",
        eng.series.sigma[0]
    );
    let opts = Options {
        horizon: Some(0.2),
        ..Options::default()
    };
    diagnosis::diagnose(&log, &e8(), opts).unwrap();
}

#[test]
fn a_log_whose_gaps_leave_too_little_data_is_one_clear_error() {
    // Two rows, then 80 ms without any: no window holds 3 rows.
    let mut s = String::from("t,w1,w2,w3,w4,z\n");
    let mut t = 0.0;
    for i in 0..200usize {
        s.push_str(&format!(
            "{t:.3},2000,2000,2000,2000,{}\n",
            0.5 + 1e-3 * i as f64
        ));
        t += if i.is_multiple_of(2) { 0.01 } else { 0.08 };
    }
    let log = Log::read(&s, "gappy.csv", None).unwrap();
    let e = match diagnosis::diagnose(&log, &e8(), Options::default()) {
        Ok(_) => panic!("too little data to diagnose"),
        Err(e) => e.to_string(),
    };
    assert!(e.starts_with("gappy.csv: too short to diagnose"), "{e}");
    assert!(e.contains("row gaps"), "{e}");
    assert_eq!(e.lines().count(), 1, "{e}");
}

/// A synthetic flight's log rewritten as a real logger might: commands as
/// pwm1..pwm4 (the inverse of the vehicle's pwm map), rows dropped, body
/// rates logged on every other row only, positions repeated now and then.
fn as_logger_writes(text: &str, p: &Params) -> String {
    let line = p.pwm.unwrap();
    let mut out = String::new();
    let mut header: Vec<String> = Vec::new();
    let mut prev_pos: Option<Vec<String>> = None;
    for (i, l) in text.lines().enumerate() {
        if l.starts_with('#') {
            out.push_str(l);
            out.push('\n');
            continue;
        }
        if header.is_empty() {
            header = l
                .split(',')
                .map(|h| match h {
                    "w1" | "w2" | "w3" | "w4" => format!("pwm{}", &h[1..]),
                    _ => h.to_string(),
                })
                .collect();
            out.push_str(&header.join(","));
            out.push('\n');
            continue;
        }
        if i.is_multiple_of(23) || (i % 97 > 90) {
            continue;
        }
        let mut cells: Vec<String> = l.split(',').map(str::to_string).collect();
        for (j, h) in header.iter().enumerate() {
            if h.starts_with("pwm") {
                let w: f64 = cells[j].parse().unwrap();
                cells[j] = format!("{}", (p.k * w * w - line.khb) / line.kha);
            }
            if ["p", "q", "r"].contains(&h.as_str()) && i % 2 == 1 {
                cells[j].clear();
            }
        }
        let pos: Vec<usize> = (0..header.len())
            .filter(|&j| ["x", "y", "z"].contains(&header[j].as_str()))
            .collect();
        if i.is_multiple_of(13) {
            if let Some(pp) = &prev_pos {
                for (k, &j) in pos.iter().enumerate() {
                    cells[j] = pp[k].clone();
                }
            }
        }
        prev_pos = Some(pos.iter().map(|&j| cells[j].clone()).collect());
        out.push_str(&cells.join(","));
        out.push('\n');
    }
    out
}

/// `nominal` with the effects `effects` (FORMATS §4's JSON): a plant.
fn with_effects(nominal: &Params, effects: serde_json::Value) -> Params {
    let mut json: serde_json::Value = serde_json::from_str(&nominal.to_json_pretty()).unwrap();
    json["effects"] = effects;
    Params::from_json_str(&json.to_string(), "plant").unwrap()
}

#[test]
fn a_synthetic_flight_with_gaps_empty_cells_repeats_and_pwm_names_the_same_weak_rotor() {
    let nominal = Params::preset("testbench-1200").unwrap();
    let plant = with_effects(
        &nominal,
        serde_json::json!({"motor_imbalance": {"motor": 3, "delta": -0.12}}),
    );
    let o = SynthOptions::new(100.0, 20.0, Noise::TYPICAL, 5);
    let clean = controlled_flight_log(&plant, &nominal, &o).unwrap();
    let text = as_logger_writes(&clean, &nominal);
    assert!(
        text.lines().any(|l| l.starts_with("t,pwm1,pwm2,pwm3,pwm4")),
        "{}",
        &text[..200]
    );
    let e = Log::read(&text, "pwm.csv", None).unwrap_err().to_string();
    assert!(e.contains("pwm1..pwm4"), "{e}");
    let log = Log::read_for(&text, "pwm.csv", None, Some(&nominal)).unwrap();
    assert!(log.from_pwm);
    assert!(
        log.fresh[9]
            .as_ref()
            .unwrap()
            .iter()
            .filter(|&&f| !f)
            .count()
            > 500
    );
    assert!(log.fresh[0].as_ref().unwrap().iter().any(|&f| !f));
    let clean_log = Log::read(&clean, "clean.csv", None).unwrap();
    for (name, l) in [("clean", &clean_log), ("as logged", &log)] {
        let r = diagnosis::diagnose(l, &nominal, Options::default()).unwrap();
        assert_eq!(r.verdict, "motor_imbalance", "{name}: {}", r.to_text());
        let best = &r.effects[0];
        assert_eq!(best.params["motor"], 3, "{name}: {}", r.to_text());
    }
}

/// `text` with a `vbat` column: `volts(t)` plus quantisation to 10 mV.
fn with_vbat(text: &str, volts: impl Fn(f64) -> f64) -> String {
    let mut out = String::new();
    let mut header = true;
    for line in text.lines() {
        out.push_str(line);
        if line.starts_with('#') {
        } else if header {
            out.push_str(",vbat");
            header = false;
        } else {
            let t: f64 = line.split(',').next().unwrap().parse().unwrap();
            out.push_str(&format!(",{:.2}", volts(t)));
        }
        out.push('\n');
    }
    out
}

#[test]
fn a_thrust_that_fades_is_battery_sag_only_where_the_measured_voltage_falls_with_it() {
    // Thrust falls 12 % over 30 s (σ = 0.004/s). A battery that did it at
    // a fixed duty cycle lost at least 6 % of its voltage (thrust ∝ V² at
    // most; here motors whose thrust goes as V^1.5, 8 %); one that held its
    // voltage cannot have, and the fade has another cause.
    let nominal = Params::preset("luukkonen-450-nodrag").unwrap();
    let plant = with_effects(
        &nominal,
        serde_json::json!({"battery_sag": {"sigma": 0.004}}),
    );
    let o = SynthOptions::new(100.0, 30.0, Noise::TYPICAL, 41);
    let text = controlled_flight_log(&plant, &nominal, &o).unwrap();
    let falling = with_vbat(&text, |t| 16.4 * (1.0 - 0.004 * t).powf(1.0 / 1.5));
    let held = with_vbat(&text, |_| 16.4);
    let diagnose = |text: &str| {
        let log = Log::read(text, "sag.csv", None).unwrap();
        diagnosis::diagnose(&log, &nominal, Options::default()).unwrap()
    };
    let r = diagnose(&falling);
    assert_eq!(r.verdict, "battery_sag", "{}", r.to_text());
    let sigma = r.effects[0].params["sigma"].as_f64().unwrap();
    assert!((sigma - 0.004).abs() < 0.1 * 0.004, "{sigma}");
    let r = diagnose(&held);
    assert_ne!(r.verdict, "battery_sag", "{}", r.to_text());
    assert!(
        r.skipped
            .iter()
            .any(|(n, why)| n == "battery_sag" && why.contains("does not fall")),
        "{:?}",
        r.skipped
    );
}
