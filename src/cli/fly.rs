//! `quadlab fly --params P.json --scenario NAME|S.json [--controller C.json]
//! [--wind Fx,Fy,Fz] --out X.csv` (CONTRACT §5): closed-loop flight with
//! quadlab's controller.
//!
//! Writes CONTRACT §3.2's trajectory with the rotor commands `w1..w4`
//! appended, one row per controller update (the commands held to the next
//! row, so the file is also an inputs file that `simulate` replays), and
//! prints a short summary: time flown, how it ended, contacts and the least
//! clearance in the room, step metrics for the scenario's steps.
//!
//! Additions to the contract's options:
//! - `--rate HZ`: the controller rate (default 500 Hz, or the controller file's);
//! - `--duration S`: fly S seconds instead of the scenario's duration;
//! - `--continue`: record contacts and fly on instead of stopping at the first;
//! - `--save-controller C.json`: write the controller file in use (the
//!   defaults computed for the vehicle, with any file laid over them).
//!
//! The controller knows the parameters file's model; `--wind` (and a
//! scenario's `wind`) act on the plant only.

use super::{load_params, read_file, write_file, Args};
use quadlab_core::control::{fly, ControllerConfig, FlyOptions, Scenario, StopReason};
use quadlab_core::effects::Wind;
use quadlab_core::{Error, Result};

const USAGE: &str = "usage: quadlab fly --params P.json --scenario NAME|S.json [--controller C.json] [--wind Fx,Fy,Fz] --out X.csv [--rate HZ] [--duration S] [--continue] [--save-controller C.json]";

/// The scenario of `--scenario`: a file if one exists at that path, else a
/// built-in name.
fn load_scenario(arg: &str) -> Result<Scenario> {
    if std::path::Path::new(arg).is_file() {
        return Scenario::from_json_str(&read_file(arg)?, arg);
    }
    if quadlab_core::control::scenario::names().contains(&arg) {
        return Scenario::builtin(arg);
    }
    Err(Error::msg(format!(
        "option --scenario: unknown scenario '{arg}' (built-in scenarios: {}; or give a scenario file)",
        quadlab_core::control::scenario::names().join(", ")
    )))
}

/// `Fx,Fy,Fz` in newtons.
fn parse_wind(s: &str) -> Result<[f64; 3]> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    let bad = || {
        Error::msg(format!(
            "option --wind: expected Fx,Fy,Fz (three finite numbers, N), found '{s}'"
        ))
    };
    if parts.len() != 3 {
        return Err(bad());
    }
    let mut f = [0.0; 3];
    for (i, p) in parts.iter().enumerate() {
        f[i] = p
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(bad)?;
    }
    Ok(f)
}

pub fn run(args: &[String]) -> Result<()> {
    let a = Args::parse(args, &["continue"])?;
    if !a.positional.is_empty() {
        return Err(Error::msg(format!(
            "fly: unexpected argument '{}'\n{USAGE}",
            a.positional[0]
        )));
    }
    let params_arg = a.req("params")?;
    let scenario_arg = a.req("scenario")?;
    let out = a.req("out")?;
    let controller_arg = a.get("controller");
    let wind = a.get("wind").map(parse_wind).transpose()?;
    let rate = a.f64_opt("rate")?;
    let duration = a.f64_opt("duration")?;
    let go_on = a.flag("continue");
    let save_controller = a.get("save-controller");
    a.finish()?;

    let params = load_params(params_arg)?;
    let scenario = load_scenario(scenario_arg)?;
    let mut gains = ControllerConfig::for_params(&params)?;
    if let Some(path) = controller_arg {
        gains = ControllerConfig::from_json_str(&read_file(path)?, path, &gains)?;
    }
    if let Some(r) = rate {
        gains.rate_hz = r;
        gains.validate_in("option --rate").map_err(|_| {
            Error::msg(format!(
                "option --rate: must be in [20, 20000] Hz, found {r}"
            ))
        })?;
    }
    if let Some(d) = duration {
        if !(d > 0.0 && d <= quadlab_core::control::scenario::MAX_DURATION) {
            return Err(Error::msg(format!(
                "option --duration: must be in (0, {}] s, found {d}",
                quadlab_core::control::scenario::MAX_DURATION
            )));
        }
    }
    if let Some(path) = save_controller {
        let text = serde_json::to_string_pretty(&gains.to_value()).unwrap_or_default();
        write_file(path, &(text + "\n"))?;
    }
    let mut plant = params.clone();
    if let Some(f) = wind {
        let old = plant.effects.wind.as_ref().map_or([0.0; 3], |w| w.f_w);
        plant.effects.wind = Some(Wind {
            f_w: [old[0] + f[0], old[1] + f[1], old[2] + f[2]],
        });
    }
    let opts = FlyOptions {
        duration,
        continue_on_collision: go_on.then_some(true),
        ..Default::default()
    };
    let r = fly(&plant, &params, &gains, &scenario, &opts)?;
    write_file(out, &r.csv())?;

    let vehicle = params.name.as_deref().unwrap_or(params_arg);
    println!(
        "fly: scenario {} on {vehicle}, controller at {} Hz: {:.3} s flown, {} rows written to {out}",
        scenario.name,
        gains.rate_hz,
        r.duration(),
        r.log.trajectory.t.len()
    );
    match &r.stop {
        StopReason::Completed => println!("end: all {} waypoints reached", r.waypoints_reached),
        StopReason::Duration => {
            if let quadlab_core::control::Plan::Waypoints { points, .. } = &scenario.plan {
                println!(
                    "end: duration reached with {} of {} waypoints",
                    r.waypoints_reached,
                    points.len()
                );
            } else {
                println!("end: duration reached");
            }
        }
        StopReason::Collision(c) => println!("end: collision at {c}"),
        StopReason::Diverged(m) => println!("end: {m}"),
    }
    match (&scenario.room, r.contacts.is_empty()) {
        (None, _) => println!("room: none (open space)"),
        (Some(_), true) => println!("collisions: none"),
        (Some(_), false) => {
            println!("collisions: {}", r.contacts.len());
            for c in r.contacts.iter().take(5) {
                println!("  {c}");
            }
        }
    }
    if let Some(c) = &r.min_clearance {
        println!(
            "min clearance: {:.3} m ({} at t = {:.2} s)",
            c.distance, c.surface, c.t
        );
    }
    for (spec, m) in r.step_metrics(&scenario) {
        match m {
            Ok(m) => println!(
                "step {} {} -> {} at t = {} s: {m}",
                spec.channel, spec.from, spec.to, spec.t_step
            ),
            Err(e) => println!("step {} at t = {} s: {e}", spec.channel, spec.t_step),
        }
    }
    println!(
        "saturated updates: {} of {}",
        r.saturated_updates, r.updates
    );
    if let StopReason::Diverged(m) = &r.stop {
        return Err(Error::msg(format!(
            "{m}\n({} rows before it written to {out})",
            r.log.trajectory.t.len()
        )));
    }
    Ok(())
}
