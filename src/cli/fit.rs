//! `quadlab fit FILE.csv --kind KIND [--json] [--out-params P.json]
//! [--diagnose]` (CONTRACT §5).
//!
//! Options beyond the contract:
//! - `motor-constants` takes several files of one motor (`fit a1_7.csv
//!   a1_11.csv ... --kind motor-constants`);
//! - `--params BASE` (file or preset): the parameters `--out-params` starts
//!   from; without it an existing P.json is updated in place;
//! - `--moment M` (N·m) and `--axis x|y|z` for `inertia-step`;
//! - `--eta E` (default 0.75) for `drag-power`;
//! - `--dt S`: sample period of files without a time column;
//! - for `power`: `--mass KG`, `--rotors N` (4), `--prop-diameter M`,
//!   `--rho R` (1.225), `--g G` (9.81), `--battery-wh WH` or
//!   `--battery-mah MAH --battery-voltage V`, `--usable F` (0.8).

use super::{load_params, read_file, write_file, Args};
use quadlab_core::identification::{fit_files, misses, Axis, FitOptions, FitReport, Kind};
use quadlab_core::io::bench::{BenchData, PwmUnit};
use quadlab_core::io::json::{num, parse_text};
use quadlab_core::{Error, Params, Result};
use serde_json::{Map, Value};

fn positive(a: &Args, key: &str) -> Result<Option<f64>> {
    match a.f64_opt(key)? {
        Some(x) if x <= 0.0 => Err(Error::msg(format!(
            "option --{key}: must be > 0, found {x}"
        ))),
        x => Ok(x),
    }
}

pub fn run(args: &[String]) -> Result<()> {
    let a = Args::parse(args, &["json", "diagnose"])?;
    let kind =
        Kind::parse(a.req("kind")?).map_err(|e| Error::msg(format!("option --kind: {e}")))?;
    let json = a.flag("json");
    let diagnose = a.flag("diagnose");
    let out_params = a.get("out-params").map(str::to_string);
    let base = a.get("params").map(str::to_string);
    let mut opts = FitOptions {
        moment: a.f64_opt("moment")?,
        axis: a
            .get("axis")
            .map(|x| Axis::parse(x).map_err(|e| Error::msg(format!("option --axis: {e}"))))
            .transpose()?,
        dt: positive(&a, "dt")?,
        ..Default::default()
    };
    if let Some(eta) = a.f64_opt("eta")? {
        opts.eta = eta;
    }
    let h = &mut opts.hover;
    h.mass = positive(&a, "mass")?;
    h.prop_diameter = positive(&a, "prop-diameter")?;
    if let Some(r) = positive(&a, "rho")? {
        h.rho = r;
    }
    if let Some(g) = positive(&a, "g")? {
        h.g = g;
    }
    if let Some(n) = a.get("rotors") {
        h.rotors = n.parse::<usize>().ok().filter(|&n| n >= 1).ok_or_else(|| {
            Error::msg(format!(
                "option --rotors: must be a whole number >= 1, found '{n}'"
            ))
        })?;
    }
    if let Some(u) = a.f64_opt("usable")? {
        h.usable = u;
    }
    h.battery_wh = positive(&a, "battery-wh")?;
    let mah = positive(&a, "battery-mah")?;
    let bv = positive(&a, "battery-voltage")?;
    match (mah, bv, h.battery_wh) {
        (Some(_), _, Some(_)) => {
            return Err(Error::msg(
                "fit: give --battery-wh or --battery-mah, not both",
            ))
        }
        (Some(c), Some(v), None) => h.battery_wh = Some(c * v / 1000.0),
        (Some(_), None, None) => {
            return Err(Error::msg("fit: --battery-mah needs --battery-voltage"))
        }
        _ => {}
    }
    a.finish()?;
    if a.positional.is_empty() {
        return Err(Error::msg(
            "fit: missing FILE.csv (usage: quadlab fit FILE.csv --kind KIND [--json])",
        ));
    }
    let mut data = Vec::new();
    for p in &a.positional {
        data.push(BenchData::parse(&read_file(p)?, p)?);
    }
    let report = fit_files(&data, kind, &opts)?;
    let misses = if diagnose {
        match data.as_slice() {
            [one] => Some(misses::diagnose(one, &report)?),
            _ => return Err(Error::msg("fit --diagnose: takes one file")),
        }
    } else {
        None
    };
    let written = match &out_params {
        Some(path) => Some(merge_params(&report, &data, path, base.as_deref())?),
        None => None,
    };
    if json {
        let mut v = report.to_json();
        if let (Some(m), Value::Object(o)) = (&misses, &mut v) {
            o.insert("misses".into(), m.to_json());
        }
        if let (Some((path, keys)), Value::Object(o)) = (&written, &mut v) {
            o.insert("out_params".into(), Value::String(path.clone()));
            o.insert(
                "out_params_keys".into(),
                Value::Array(keys.iter().map(|k| Value::String(k.clone())).collect()),
            );
        }
        println!(
            "{}",
            serde_json::to_string_pretty(&v).map_err(|e| Error::msg(e.to_string()))?
        );
    } else {
        print!("{}", report.to_text());
        if let Some(m) = &misses {
            println!();
            print!("{}", m.to_text());
        }
        if let Some((path, keys)) = &written {
            println!("wrote {} to {path}", keys.join(", "));
        }
    }
    Ok(())
}

/// Merge the fitted values into a parameters file; returns the path and the
/// keys written. Every other key of the base is kept.
fn merge_params(
    r: &FitReport,
    data: &[BenchData],
    path: &str,
    base: Option<&str>,
) -> Result<(String, Vec<String>)> {
    let mut v: Value = match base {
        Some(b) => {
            if std::path::Path::new(b).exists() {
                parse_text(&read_file(b)?, b)?
            } else {
                load_params(b)?.to_value()
            }
        }
        None if std::path::Path::new(path).exists() => parse_text(&read_file(path)?, path)?,
        None => {
            return Err(Error::msg(format!(
                "--out-params {path}: no such file to update; give --params BASE (a parameters file or a preset) to start from"
            )))
        }
    };
    let src = base.unwrap_or(path).to_string();
    let Value::Object(obj) = &mut v else {
        return Err(Error::in_file(&src, "expected a JSON object"));
    };
    let mut keys = Vec::new();
    match r.kind {
        Kind::ThrustPwm => {
            let mut p = Map::new();
            p.insert("kHa".into(), num(r.value("kHa")));
            p.insert("kHb".into(), num(r.value("kHb")));
            obj.insert("pwm".into(), Value::Object(p));
            keys.push("pwm.kHa".into());
            keys.push("pwm.kHb".into());
            if data.iter().any(|d| d.pwm_unit == PwmUnit::Counts) {
                eprintln!("quadlab: note: the pwm line written to {path} is per Crazyflie count (0..65535), not per µs");
            }
        }
        Kind::ThrustSpeed => {
            obj.insert("k".into(), num(r.value("k")));
            keys.push("k".into());
        }
        Kind::TorqueThrust => {
            obj.insert("R_H".into(), num(r.value("R_H")));
            keys.push("R_H".into());
        }
        Kind::TorqueSpeed => {
            obj.insert("b".into(), num(r.value("b")));
            keys.push("b".into());
        }
        Kind::DragPower => {
            obj.insert("b".into(), num(r.value("k_D")));
            keys.push("b (= k_D)".into());
        }
        Kind::InertiaStep => {
            let axis = r.extra.get("axis").and_then(Value::as_str).ok_or_else(|| {
                Error::msg("--out-params: which inertia component? give --axis x|y|z (or # axis: / # rig: in the file)")
            })?;
            let j = Axis::parse(axis)?.index();
            let arr = obj
                .get_mut("inertia")
                .and_then(Value::as_array_mut)
                .filter(|a| a.len() == 3)
                .ok_or_else(|| {
                    Error::key(&src, "inertia", "expected an array of 3 numbers to update")
                })?;
            arr[j] = num(r.value("I"));
            keys.push(format!("inertia[{j}]"));
        }
        Kind::MotorStep => {
            if r.extra.get("T_unit").and_then(Value::as_str) != Some("s") {
                return Err(Error::msg(
                    "--out-params: T is in samples (no time column): give --dt to write motor_lag.tau_m in seconds",
                ));
            }
            let effects = obj
                .entry("effects")
                .or_insert_with(|| Value::Object(Map::new()));
            let Value::Object(e) = effects else {
                return Err(Error::key(&src, "effects", "expected an object"));
            };
            let mut m = Map::new();
            m.insert("tau_m".into(), num(r.value("T")));
            e.insert("motor_lag".into(), Value::Object(m));
            keys.push("effects.motor_lag.tau_m".into());
        }
        Kind::ThrustPwm2 | Kind::MotorConstants | Kind::Power => {
            return Err(Error::msg(format!(
                "--out-params: {} has no key in the parameters file (CONTRACT §2){}",
                r.kind.name(),
                if r.kind == Kind::ThrustPwm2 {
                    "; the file's pwm line is thrust-pwm"
                } else {
                    ""
                }
            )))
        }
    }
    // The result must load; otherwise nothing is written.
    Params::from_value(&v, path).map_err(|e| {
        Error::msg(format!(
            "--out-params: the merged parameters do not validate, {path} not written: {e}"
        ))
    })?;
    let text = serde_json::to_string_pretty(&v).map_err(|e| Error::msg(e.to_string()))?;
    write_file(path, &(text + "\n"))?;
    Ok((path.to_string(), keys))
}
