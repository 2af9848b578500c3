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
//!   defaults computed for the vehicle, with any file laid over them);
//! - `--monte-carlo N --fit FIT.json [--bands B.csv] [--seed S] [--channels
//!   x,y,z,...]`: the fit's estimates (FIT.json, `quadlab fit --json`) take
//!   the place of the vehicle's parameters (k, b, R_H, an inertia, or
//!   tau_m), X.csv gets the flight of the estimates, and N flights with
//!   parameters drawn from the fit's covariance (the controller designed on
//!   the estimates, in open space) give the 5/50/95 % bands of each channel,
//!   written to B.csv (default: X.csv with `.bands.csv` for `.csv`):
//!   `t`, then `c_p05,c_p50,c_p95` per channel (default: the 12 trajectory
//!   channels; also `w1..w4`).
//!
//! The controller knows the parameters file's model; `--wind` (and a
//! scenario's `wind`) act on the plant only.

use super::{load_params, read_file, write_file, Args};
use quadlab_core::control::{fly, ControllerConfig, FlyOptions, Scenario, StopReason};
use quadlab_core::effects::Wind;
use quadlab_core::{Error, Result};

const USAGE: &str = "usage: quadlab fly --params P.json --scenario NAME|S.json [--controller C.json] [--wind Fx,Fy,Fz] --out X.csv [--rate HZ] [--duration S] [--continue] [--save-controller C.json] [--monte-carlo N --fit FIT.json [--bands B.csv] [--seed S] [--channels x,y,z]]";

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
    let mc = MonteCarloArgs::read(&a, out)?;
    a.finish()?;

    let mut params = load_params(params_arg)?;
    let unc = mc.as_ref().map(|m| m.uncertainty()).transpose()?;
    if let Some(u) = &unc {
        // The flight of X.csv is that of the fit's estimates.
        params = u.apply(&params, &u.mean)?;
    }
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
    if let (Some(m), Some(u)) = (&mc, &unc) {
        if !r.contacts.is_empty() {
            println!("monte carlo: note: the runs fly in open space; this flight touched the room");
        }
        m.run(&plant, u, &gains, &scenario, &opts)?;
    }
    Ok(())
}

/// `--monte-carlo N --fit FIT.json [--bands B.csv] [--seed S] [--channels ..]`.
struct MonteCarloArgs {
    runs: usize,
    fit: String,
    bands: String,
    seed: u64,
    channels: Vec<String>,
}

impl MonteCarloArgs {
    fn read(a: &Args, out: &str) -> Result<Option<MonteCarloArgs>> {
        let runs = a.get("monte-carlo");
        let fit = a.get("fit");
        let bands = a.get("bands");
        let seed = a.get("seed");
        let channels = a.get("channels");
        let Some(runs) = runs else {
            for (k, v) in [
                ("fit", fit),
                ("bands", bands),
                ("seed", seed),
                ("channels", channels),
            ] {
                if v.is_some() {
                    return Err(Error::msg(format!(
                        "option --{k} belongs to --monte-carlo N (with --fit FIT.json)"
                    )));
                }
            }
            return Ok(None);
        };
        let runs = runs
            .parse::<usize>()
            .ok()
            .filter(|n| (1..=1_000_000).contains(n))
            .ok_or_else(|| {
                Error::msg(format!(
                    "option --monte-carlo: expected a number of runs in 1..=1000000, found '{runs}'"
                ))
            })?;
        let fit = fit
            .ok_or_else(|| {
                Error::msg("option --monte-carlo needs --fit FIT.json (from quadlab fit --json)")
            })?
            .to_string();
        let seed = match seed {
            None => 1,
            Some(s) => s.parse::<u64>().map_err(|_| {
                Error::msg(format!(
                    "option --seed: expected a whole number >= 0, found '{s}'"
                ))
            })?,
        };
        let channels: Vec<String> = match channels {
            None => quadlab_core::integrator::TRAJ_COLS[1..]
                .iter()
                .map(|s| s.to_string())
                .collect(),
            Some(c) => c.split(',').map(|s| s.trim().to_string()).collect(),
        };
        for c in &channels {
            if !quadlab_core::montecarlo::CHANNELS.contains(&c.as_str()) {
                return Err(Error::msg(format!(
                    "option --channels: unknown channel '{c}' (channels: {})",
                    quadlab_core::montecarlo::CHANNELS.join(", ")
                )));
            }
        }
        let bands = match bands {
            Some(b) => b.to_string(),
            None => match out.strip_suffix(".csv") {
                Some(stem) => format!("{stem}.bands.csv"),
                None => format!("{out}.bands.csv"),
            },
        };
        if bands == out {
            return Err(Error::msg(format!(
                "option --bands: the bands file must differ from --out ({out})"
            )));
        }
        Ok(Some(MonteCarloArgs {
            runs,
            fit,
            bands,
            seed,
            channels,
        }))
    }

    fn uncertainty(&self) -> Result<quadlab_core::montecarlo::Uncertainty> {
        quadlab_core::montecarlo::Uncertainty::from_fit_json(&read_file(&self.fit)?, &self.fit)
    }

    /// Draw, fly, write the bands, print a summary. `plant` is the vehicle
    /// with the estimates and any `--wind` (the controller uses neither the
    /// wind nor anything but mass, inertia and rotor constants, so it is the
    /// vehicle of the contract's `fly` too).
    fn run(
        &self,
        plant: &quadlab_core::Params,
        unc: &quadlab_core::montecarlo::Uncertainty,
        gains: &ControllerConfig,
        scenario: &Scenario,
        opts: &FlyOptions,
    ) -> Result<()> {
        use quadlab_core::montecarlo::{fly_bands, McOptions};
        let mc = McOptions {
            runs: self.runs,
            seed: self.seed,
            channels: self.channels.clone(),
            ..Default::default()
        };
        let start = std::time::Instant::now();
        let r = fly_bands(plant, unc, gains, scenario, opts, &mc)?;
        let secs = start.elapsed().as_secs_f64();
        write_file(&self.bands, &r.bands.csv())?;
        println!(
            "monte carlo: {} runs from {} ({}{}), seed {}: {:.2} s",
            self.runs,
            self.fit,
            unc.describe(),
            if unc.full_covariance {
                ""
            } else {
                "; no covariance in the file: estimates taken as independent"
            },
            self.seed,
            secs
        );
        for c in ["x", "y", "z"] {
            if let Some(j) = r.bands.channel(c) {
                let (w, i) = (0..r.bands.t.len())
                    .map(|i| (r.bands.p95[j][i] - r.bands.p05[j][i], i))
                    .fold((0.0, 0), |a, b| if b.0 > a.0 { b } else { a });
                println!(
                    "monte carlo: {c} 5–95 % band at most {w:.3e} m wide (t = {:.3} s)",
                    r.bands.t.get(i).copied().unwrap_or(0.0)
                );
            }
        }
        if r.redrawn > 0 {
            println!(
                "monte carlo: {} draws left the parameter's domain and were drawn again",
                r.redrawn
            );
        }
        if r.stopped_early > 0 {
            println!(
                "monte carlo: {} runs stopped early (they hold their last state)",
                r.stopped_early
            );
        }
        println!(
            "monte carlo: bands of {} at {} times (every {} controller updates) written to {}",
            self.channels.join(","),
            r.bands.t.len(),
            r.every,
            self.bands
        );
        Ok(())
    }
}
