//! `quadlab fit FILE.csv --kind KIND [--json] [--out-params P.json]
//! [--diagnose]` (FORMATS §5).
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

use super::{finite, load_params, positive, print_json, read_file, usage, write_file, Outcome};
use quadlab_core::identification::{
    fit_files, misses, Axis, FitOptions, FitReport, Kind, VehicleChange,
};
use quadlab_core::io::bench::{BenchData, PwmUnit};
use quadlab_core::json::parse_text;
use quadlab_core::{Error, Params, Result};
use serde_json::{Map, Value};

fn kind(s: &str) -> std::result::Result<Kind, String> {
    Kind::parse(s).map_err(|e| e.to_string())
}

fn axis(s: &str) -> std::result::Result<Axis, String> {
    Axis::parse(s).map_err(|e| e.to_string())
}

fn rotors(s: &str) -> std::result::Result<usize, String> {
    s.trim()
        .parse::<usize>()
        .ok()
        .filter(|&n| n >= 1)
        .ok_or_else(|| format!("must be a whole number >= 1, found '{s}'"))
}

/// Fit a model to bench data: thrust, torque, inertia, motor response,
/// power.
#[derive(clap::Args)]
#[command(
    override_usage = "quadlab fit FILE.csv... --kind KIND [--json] [--out-params P.json] [--params BASE] [--diagnose] [OPTIONS]",
    after_help = "KIND and its model:\n  \
thrust-pwm      f = kHa·pwm + kHb (kHa N/µs, kHb N)\n  \
thrust-pwm2     f = c2·pwm² + c1·pwm + c0\n  \
thrust-speed    f = k·ω², per rotor (k N·s²)\n  \
torque-thrust   τ = R_H·f (R_H m)\n  \
torque-speed    τ = b·ω², per rotor (b N·m·s²)\n  \
inertia-step    constant moment M: angle = ½·(M/I)·t² (I kg·m²)\n  \
motor-step      first order K/(T·s + 1) from a pwm step to ω (K (rad/s)/µs, T s)\n  \
drag-power      k_D·ω³ = η·V·I (k_D N·m·s², η from --eta)\n  \
motor-constants V = R·I + ω/Kv, I = I0 + Kv·τ, from several files of one motor\n  \
power           P = c·f^(3/2) + P0; hover power and flight time with --mass\n\n\
Bench files: docs/FORMATS.md §3.4 (RCbenchmark / Flight Stand and Crazyflie exports load as they come).\n\n\
Example:\n  quadlab fit bench.csv --kind thrust-speed --json --out-params p.json --params luukkonen-450"
)]
pub struct Opts {
    /// Bench files (several for motor-constants)
    #[arg(value_name = "FILE.csv")]
    files: Vec<String>,
    /// What to fit (see below)
    #[arg(long, value_name = "KIND", value_parser = kind)]
    kind: Kind,
    /// Print the fit as JSON (kind, params, stderr, covariance, rmse, n) instead of text
    #[arg(long)]
    json: bool,
    /// Also say where the model misses the data (one file only)
    #[arg(long)]
    diagnose: bool,
    /// Write the fitted values into this parameters file (updated in place unless --params gives a base)
    #[arg(long, value_name = "P.json")]
    out_params: Option<String>,
    /// The parameters --out-params starts from: a file or a preset name
    #[arg(long, value_name = "BASE")]
    params: Option<String>,
    /// inertia-step: the constant moment, N·m [default: the file's mx/my/mz or # moment:]
    #[arg(long, value_name = "N*m", value_parser = finite)]
    moment: Option<f64>,
    /// inertia-step: the axis, x, y or z [default: the file's # axis: or # rig:]
    #[arg(long, value_name = "x|y|z", value_parser = axis)]
    axis: Option<Axis>,
    /// Sample period of files without a time column, s
    #[arg(long, value_name = "S", value_parser = positive)]
    dt: Option<f64>,
    /// drag-power: propeller efficiency, a fraction [default: 0.75]
    #[arg(long, value_name = "E", value_parser = finite)]
    eta: Option<f64>,
    /// power: the vehicle's mass, kg
    #[arg(long, value_name = "KG", value_parser = positive)]
    mass: Option<f64>,
    /// power: propeller diameter, m
    #[arg(long, value_name = "M", value_parser = positive)]
    prop_diameter: Option<f64>,
    /// power: air density, kg/m³ [default: 1.225]
    #[arg(long, value_name = "R", value_parser = positive)]
    rho: Option<f64>,
    /// power: gravity, m/s² [default: 9.81]
    #[arg(long, value_name = "G", value_parser = positive)]
    g: Option<f64>,
    /// power: number of rotors [default: 4]
    #[arg(long, value_name = "N", value_parser = rotors)]
    rotors: Option<usize>,
    /// power: usable fraction of the battery's energy [default: 0.8]
    #[arg(long, value_name = "F", value_parser = finite)]
    usable: Option<f64>,
    /// power: battery energy, Wh (or --battery-mah with --battery-voltage)
    #[arg(long, value_name = "WH", value_parser = positive)]
    battery_wh: Option<f64>,
    /// power: battery capacity, mAh (with --battery-voltage)
    #[arg(long, value_name = "MAH", value_parser = positive)]
    battery_mah: Option<f64>,
    /// power: battery voltage, V (with --battery-mah)
    #[arg(long, value_name = "V", value_parser = positive)]
    battery_voltage: Option<f64>,
}

pub fn run(o: Opts) -> Outcome {
    let (kind, json, diagnose) = (o.kind, o.json, o.diagnose);
    let out_params = o.out_params.clone();
    let base = o.params.clone();
    let mut opts = FitOptions {
        moment: o.moment,
        axis: o.axis,
        dt: o.dt,
        ..Default::default()
    };
    if let Some(eta) = o.eta {
        opts.eta = eta;
    }
    let h = &mut opts.hover;
    h.mass = o.mass;
    h.prop_diameter = o.prop_diameter;
    if let Some(r) = o.rho {
        h.rho = r;
    }
    if let Some(g) = o.g {
        h.g = g;
    }
    if let Some(n) = o.rotors {
        h.rotors = n;
    }
    if let Some(u) = o.usable {
        h.usable = u;
    }
    h.battery_wh = o.battery_wh;
    match (o.battery_mah, o.battery_voltage, h.battery_wh) {
        (Some(_), _, Some(_)) => {
            return Err(usage("fit: give --battery-wh or --battery-mah, not both"))
        }
        (Some(c), Some(v), None) => h.battery_wh = Some(c * v / 1000.0),
        (Some(_), None, None) => return Err(usage("fit: --battery-mah needs --battery-voltage")),
        _ => {}
    }
    if o.files.is_empty() {
        return Err(usage(
            "fit: missing FILE.csv (usage: quadlab fit FILE.csv --kind KIND [--json])",
        ));
    }
    let mut data = Vec::new();
    for p in &o.files {
        data.push(BenchData::parse(&read_file(p)?, p)?);
    }
    let report = fit_files(&data, kind, &opts)?;
    let misses = if diagnose {
        match data.as_slice() {
            [one] => Some(misses::explain(one, &report)?),
            _ => return Err(usage("fit --diagnose: takes one file")),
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
        print_json(&v)?;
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
/// keys written. The fit changes the base's parameters as it changes the
/// page's model ([`FitReport::apply_to`]); the keys it changed are written
/// into the base's JSON, every other key of which is kept as it was.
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
    if !v.is_object() {
        return Err(Error::in_file(&src, "expected a JSON object"));
    }
    let out_params = |e: Error| Error::msg(format!("--out-params: {e}"));
    let change = r.to_vehicle().map_err(out_params)?;
    let invalid = |e: Error| {
        Error::msg(format!(
            "--out-params: the merged parameters do not validate, {path} not written: {e}"
        ))
    };
    let mut fitted = Params::from_value(&v, path).map_err(invalid)?;
    r.apply_to(&mut fitted).map_err(out_params)?;
    let Value::Object(obj) = &mut v else {
        return Err(Error::in_file(&src, "expected a JSON object"));
    };
    write_change(obj, &fitted.to_value(), &change, &src)?;
    if matches!(change, VehicleChange::PwmLine(_))
        && data.iter().any(|d| d.pwm_unit == PwmUnit::Counts)
    {
        eprintln!("quadlab: note: the pwm line written to {path} is per Crazyflie count (0..65535), not per µs");
    }
    // The result must load; otherwise nothing is written.
    Params::from_value(&v, path).map_err(invalid)?;
    let text = serde_json::to_string_pretty(&v).map_err(|e| Error::msg(e.to_string()))?;
    write_file(path, &(text + "\n"))?;
    Ok((path.to_string(), change.keys()))
}

/// Copy what `change` changed from `fitted` (the fitted parameters as JSON)
/// into the parameters file `obj` (read from `src`).
fn write_change(
    obj: &mut Map<String, Value>,
    fitted: &Value,
    change: &VehicleChange,
    src: &str,
) -> Result<()> {
    let top = |key: &str| fitted.get(key).cloned().unwrap_or(Value::Null);
    match change {
        VehicleChange::PwmLine(_) => {
            obj.insert("pwm".into(), top("pwm"));
        }
        VehicleChange::K(_) => {
            obj.insert("k".into(), top("k"));
        }
        VehicleChange::B(_) | VehicleChange::DragB(_) => {
            obj.insert("b".into(), top("b"));
        }
        VehicleChange::RH(_) => {
            obj.insert("R_H".into(), top("R_H"));
        }
        VehicleChange::Inertia { axis, .. } => {
            let j = axis.index();
            let arr = obj
                .get_mut("inertia")
                .and_then(Value::as_array_mut)
                .filter(|a| a.len() == 3)
                .ok_or_else(|| {
                    Error::key(src, "inertia", "expected an array of 3 numbers to update")
                })?;
            arr[j] = top("inertia").get(j).cloned().unwrap_or(Value::Null);
        }
        VehicleChange::MotorLag(_) => {
            let effects = obj
                .entry("effects")
                .or_insert_with(|| Value::Object(Map::new()));
            let Value::Object(e) = effects else {
                return Err(Error::key(src, "effects", "expected an object"));
            };
            let lag = top("effects")
                .get("motor_lag")
                .cloned()
                .unwrap_or(Value::Null);
            e.insert("motor_lag".into(), lag);
        }
    }
    Ok(())
}
