//! `quadlab fly --params P.json --scenario NAME|S.json [--controller C.json]
//! [--wind Fx,Fy,Fz] --out X.csv` (FORMATS §5): closed-loop flight with
//! quadlab's controller.
//!
//! Writes FORMATS §3.2's trajectory with the rotor commands `w1..w4`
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
//! - `--rig RIG`: fly on a bench rig (`gimbal`, `hinge-x`, `hinge-y`; default
//!   `free`): from the pivot at (0, 0, 1), position setpoints held as level
//!   attitudes, no room (`quadlab_core::control::bench`); the summary says
//!   `rig` and measures the attitude steps of the angles the rig leaves free;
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
//! - `--json`: the summary as one JSON document on stdout instead of text
//!   (the run, how it ended, collisions, clearance, step metrics, saturation
//!   and the Monte Carlo summary); see [`Summary::to_json`].
//!
//! The controller knows the parameters file's model; `--wind` (and a
//! scenario's `wind`) act on the plant only.

use super::{finite, load_params, read_file, rig, usage, write_file, Failure, Outcome};
use quadlab_core::control::{
    bench, fly, ControllerConfig, FlightResult, FlyOptions, Plan, Scenario, StepMetrics, StepSpec,
    StopReason,
};
use quadlab_core::effects::Wind;
use quadlab_core::montecarlo::{Uncertainty, CHANNELS};
use quadlab_core::{Error, Params, Result, Rig};
use serde_json::{json, Value};

/// The scenario of `--scenario`: a file if one exists at that path, else a
/// built-in name.
fn load_scenario(arg: &str) -> std::result::Result<Scenario, Failure> {
    if std::path::Path::new(arg).is_file() {
        return Ok(Scenario::from_json_str(&read_file(arg)?, arg)?);
    }
    if quadlab_core::control::scenario::names().contains(&arg) {
        return Ok(Scenario::builtin(arg)?);
    }
    Err(usage(format!(
        "option --scenario: unknown scenario '{arg}' (built-in scenarios: {}; or give a scenario file)",
        quadlab_core::control::scenario::names().join(", ")
    )))
}

/// `Fx,Fy,Fz` in newtons.
fn wind(s: &str) -> std::result::Result<[f64; 3], String> {
    let bad = || format!("expected Fx,Fy,Fz (three finite numbers, N), found '{s}'");
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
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

fn runs(s: &str) -> std::result::Result<usize, String> {
    s.trim()
        .parse::<usize>()
        .ok()
        .filter(|n| (1..=1_000_000).contains(n))
        .ok_or_else(|| format!("expected a number of runs in 1..=1000000, found '{s}'"))
}

fn seed(s: &str) -> std::result::Result<u64, String> {
    s.trim()
        .parse::<u64>()
        .map_err(|_| format!("expected a whole number >= 0, found '{s}'"))
}

/// The channels of `--channels` (one value, comma-separated).
#[derive(Clone)]
struct Channels(Vec<String>);

fn channels(s: &str) -> std::result::Result<Channels, String> {
    let list: Vec<String> = s.split(',').map(|c| c.trim().to_string()).collect();
    for c in &list {
        if !CHANNELS.contains(&c.as_str()) {
            return Err(format!(
                "unknown channel '{c}' (channels: {})",
                CHANNELS.join(", ")
            ));
        }
    }
    Ok(Channels(list))
}

/// Closed-loop flight with quadlab's controller; writes the trajectory with
/// the rotor commands.
#[derive(clap::Args)]
#[command(
    override_usage = "quadlab fly --params P.json|PRESET --scenario NAME|S.json --out X.csv [--rig free] [--controller C.json] [--wind Fx,Fy,Fz] [--rate HZ] [--duration S] [--continue] [--save-controller C.json] [--json] [--monte-carlo N --fit FIT.json [--bands B.csv] [--seed S] [--channels x,y,z,...]]",
    after_help = "Scenarios: hover, step-z, step-xy, vrml-sequence, room-tour, manual, step-roll, step-pitch, step-yaw, or a scenario file.\n\
--rig: a bench (gimbal, hinge-x, hinge-y) holds the vehicle at (0, 0, 1); position setpoints become level holds.\n\
--monte-carlo: X.csv flies the estimates of FIT.json (quadlab fit --json); N draws from its covariance\n\
give 5/50/95 % bands per channel in B.csv: t, then c_p05,c_p50,c_p95 per channel.\n\n\
Examples:\n  quadlab fly --params luukkonen-450 --scenario step-z --out x.csv --json\n  \
quadlab fly --params luukkonen-450 --scenario hover --out x.csv --monte-carlo 200 --fit k.json --seed 7"
)]
pub struct Opts {
    /// The vehicle: a parameters file (docs/FORMATS.md §2) or a preset name
    #[arg(long, value_name = "P.json|PRESET")]
    params: String,
    /// What to fly: a built-in scenario's name or a scenario file
    #[arg(long, value_name = "NAME|S.json")]
    scenario: String,
    /// Trajectory file to write: the simulate columns, then w1..w4 (rad/s), one row per controller update
    #[arg(long, value_name = "X.csv")]
    out: String,
    /// How the vehicle is held: free, gimbal, hinge-x, hinge-y (a bench: no room, position held at (0, 0, 1))
    #[arg(long, value_name = "RIG", default_value = "free", value_parser = rig)]
    rig: Rig,
    /// Controller gains laid over the defaults computed for the vehicle (JSON)
    #[arg(long, value_name = "C.json")]
    controller: Option<String>,
    /// A constant wind force on the plant, N, inertial frame [default: none]
    #[arg(long, value_name = "Fx,Fy,Fz", value_parser = wind)]
    wind: Option<[f64; 3]>,
    /// Controller rate, Hz, in [20, 20000] [default: 500, or the controller file's]
    #[arg(long, value_name = "HZ", value_parser = finite)]
    rate: Option<f64>,
    /// Fly this long, s, in (0, 3600] [default: the scenario's duration]
    #[arg(long, value_name = "S", value_parser = finite)]
    duration: Option<f64>,
    /// Record contacts with the room and fly on instead of stopping at the first
    #[arg(long = "continue")]
    go_on: bool,
    /// Write the controller file in use (the vehicle's defaults with any --controller laid over them)
    #[arg(long, value_name = "C.json")]
    save_controller: Option<String>,
    /// Print the summary as JSON on stdout instead of text
    #[arg(long)]
    json: bool,
    /// Monte Carlo: fly N draws of the fit's parameters, in 1..=1000000 (needs --fit)
    #[arg(long, value_name = "N", value_parser = runs)]
    monte_carlo: Option<usize>,
    /// Monte Carlo: the fit whose estimates and covariance are drawn (quadlab fit --json)
    #[arg(long, value_name = "FIT.json")]
    fit: Option<String>,
    /// Monte Carlo: the bands file to write [default: X.bands.csv beside --out]
    #[arg(long, value_name = "B.csv")]
    bands: Option<String>,
    /// Monte Carlo: seed of the draws, a whole number >= 0 (the same seed gives the same draws) [default: 1]
    #[arg(long, value_name = "S", value_parser = seed)]
    seed: Option<u64>,
    /// Monte Carlo: the channels of the bands, comma-separated [default: the 12 trajectory channels; also w1..w4]
    #[arg(long, value_name = "x,y,z,...", value_parser = channels)]
    channels: Option<Channels>,
}

pub fn run(o: Opts) -> Outcome {
    let mc = MonteCarloArgs::read(&o)?;
    if mc.is_some() && o.rig != Rig::Free {
        return Err(usage(format!(
            "option --rig: the Monte Carlo flies free flight, not rig {} (leave --rig out)",
            o.rig.name()
        )));
    }
    if let Some(r) = o.rate {
        if !(20.0..=20000.0).contains(&r) {
            return Err(usage(format!(
                "option --rate: must be in [20, 20000] Hz, found {r}"
            )));
        }
    }
    if let Some(d) = o.duration {
        if !(d > 0.0 && d <= quadlab_core::control::scenario::MAX_DURATION) {
            return Err(usage(format!(
                "option --duration: must be in (0, {}] s, found {d}",
                quadlab_core::control::scenario::MAX_DURATION
            )));
        }
    }
    let out = o.out.as_str();
    let mut params = load_params(&o.params)?;
    let unc = mc.as_ref().map(|m| m.uncertainty()).transpose()?;
    if let Some(u) = &unc {
        // The flight of X.csv is that of the fit's estimates.
        params = u.apply(&params, &u.mean)?;
    }
    let scenario = load_scenario(&o.scenario)?;
    let mut gains = ControllerConfig::for_params(&params)?;
    if let Some(path) = &o.controller {
        gains = ControllerConfig::from_json_str(&read_file(path)?, path, &gains)?;
    }
    if let Some(r) = o.rate {
        gains.rate_hz = r;
        gains.validate_in("option --rate").map_err(|_| {
            usage(format!(
                "option --rate: must be in [20, 20000] Hz, found {r}"
            ))
        })?;
    }
    if let Some(path) = &o.save_controller {
        let text = serde_json::to_string_pretty(&gains.to_value()).unwrap_or_default();
        write_file(path, &(text + "\n"))?;
    }
    let mut plant = params.clone();
    if let Some(f) = o.wind {
        let old = plant.effects.wind.as_ref().map_or([0.0; 3], |w| w.f_w);
        plant.effects.wind = Some(Wind {
            f_w: [old[0] + f[0], old[1] + f[1], old[2] + f[2]],
        });
    }
    let opts = FlyOptions {
        duration: o.duration,
        continue_on_collision: o.go_on.then_some(true),
        rig: o.rig,
        ..Default::default()
    };
    let r = fly(&plant, &params, &gains, &scenario, &opts)?;
    write_file(out, &r.csv())?;

    let mut summary = Summary {
        vehicle: params.name.clone().unwrap_or_else(|| o.params.clone()),
        out: out.to_string(),
        rate_hz: gains.rate_hz,
        rig: o.rig,
        steps: r.metrics_of(bench::steps(&scenario, o.rig)),
        scenario: &scenario,
        r: &r,
        monte_carlo: None,
    };
    if let StopReason::Diverged(m) = &r.stop {
        summary.print(o.json)?;
        return Err(Error::msg(format!(
            "{m}\n({} rows before it written to {out})",
            r.log.trajectory.t.len()
        ))
        .into());
    }
    if let (Some(m), Some(u)) = (&mc, &unc) {
        summary.monte_carlo = Some(m.run(&plant, u, &gains, &scenario, &opts)?);
    }
    summary.print(o.json)?;
    Ok(())
}

/// What `fly` reports: printed as text, or as JSON with `--json`.
struct Summary<'a> {
    vehicle: String,
    out: String,
    rate_hz: f64,
    rig: Rig,
    scenario: &'a Scenario,
    r: &'a FlightResult,
    steps: Vec<(StepSpec, Result<StepMetrics>)>,
    monte_carlo: Option<McSummary>,
}

impl Summary<'_> {
    fn print(&self, json: bool) -> Result<()> {
        if json {
            super::print_json(&self.to_json())
        } else {
            print!("{}", self.to_text());
            Ok(())
        }
    }

    /// Whether the flight flew a room (the scenario's, in free flight).
    fn room(&self) -> bool {
        self.scenario.room.is_some() && self.rig == Rig::Free
    }

    /// The waypoints of the scenario, if it flies waypoints.
    fn waypoints(&self) -> Option<usize> {
        match &self.scenario.plan {
            Plan::Waypoints { points, .. } => Some(points.len()),
            _ => None,
        }
    }

    fn to_text(&self) -> String {
        use std::fmt::Write;
        let (r, mut s) = (self.r, String::new());
        let on_rig = match self.rig {
            Rig::Free => String::new(),
            rig => format!(" (rig {})", rig.name()),
        };
        let _ = writeln!(
            s,
            "fly: scenario {} on {}{on_rig}, controller at {} Hz: {:.3} s flown, {} rows written to {}",
            self.scenario.name,
            self.vehicle,
            self.rate_hz,
            r.duration(),
            r.log.trajectory.t.len(),
            self.out
        );
        let _ = match &r.stop {
            StopReason::Completed => {
                writeln!(s, "end: all {} waypoints reached", r.waypoints_reached)
            }
            StopReason::Duration => match self.waypoints() {
                Some(n) => writeln!(
                    s,
                    "end: duration reached with {} of {n} waypoints",
                    r.waypoints_reached
                ),
                None => writeln!(s, "end: duration reached"),
            },
            StopReason::Collision(c) => writeln!(s, "end: collision at {c}"),
            StopReason::Diverged(m) => writeln!(s, "end: {m}"),
        };
        match (self.room(), r.contacts.is_empty()) {
            (false, _) if self.rig != Rig::Free => s.push_str("room: none (on a bench)\n"),
            (false, _) => s.push_str("room: none (open space)\n"),
            (true, true) => s.push_str("collisions: none\n"),
            (true, false) => {
                let _ = writeln!(s, "collisions: {}", r.contacts.len());
                for c in r.contacts.iter().take(5) {
                    let _ = writeln!(s, "  {c}");
                }
            }
        }
        if let Some(c) = &r.min_clearance {
            let _ = writeln!(
                s,
                "min clearance: {:.3} m ({} at t = {:.2} s)",
                c.distance, c.surface, c.t
            );
        }
        for (spec, m) in &self.steps {
            let _ = match m {
                Ok(m) => writeln!(
                    s,
                    "step {} {} -> {} at t = {} s: {m}",
                    spec.channel, spec.from, spec.to, spec.t_step
                ),
                Err(e) => writeln!(s, "step {} at t = {} s: {e}", spec.channel, spec.t_step),
            };
        }
        let _ = writeln!(
            s,
            "saturated updates: {} of {}",
            r.saturated_updates, r.updates
        );
        if let Some(m) = &self.monte_carlo {
            if !r.contacts.is_empty() {
                s.push_str(
                    "monte carlo: note: the runs fly in open space; this flight touched the room\n",
                );
            }
            s.push_str(&m.to_text());
        }
        s
    }

    /// The summary as JSON: `scenario`, `vehicle`, `rate_hz`, `duration`
    /// (s flown), `rows`, `out`; `end` (`{"reason": "completed" |
    /// "duration" | "collision" | "diverged", "waypoints_reached", "waypoints"
    /// (null without waypoints), "contact" or "message"}`); `room` (whether
    /// the scenario has one); `collisions` (every contact: `t` s, `surface`,
    /// `point`, `position` m); `min_clearance` (`distance` m, `surface`, `t`
    /// s, or null); `steps` (per step of the reference: `channel`, `t_step`,
    /// `from`, `to`, then `rise_time`, `overshoot` (fraction), `peak`,
    /// `peak_time`, `settling_time` (s after the step; null when never),
    /// `steady_state_error`, or `error`); `saturated_updates`, `updates`;
    /// `monte_carlo` (null without `--monte-carlo`); on a bench rig also
    /// `rig` (its name; `room` is then false).
    fn to_json(&self) -> Value {
        let r = self.r;
        let contact = |c: &quadlab_core::control::Contact| {
            json!({
                "t": c.t,
                "surface": c.surface.to_string(),
                "point": c.point,
                "position": c.position,
            })
        };
        let end = match &r.stop {
            StopReason::Completed => json!({"reason": "completed"}),
            StopReason::Duration => json!({"reason": "duration"}),
            StopReason::Collision(c) => json!({"reason": "collision", "contact": contact(c)}),
            StopReason::Diverged(m) => json!({"reason": "diverged", "message": m}),
        };
        let mut end = end;
        end["waypoints_reached"] = json!(r.waypoints_reached);
        end["waypoints"] = json!(self.waypoints());
        let steps: Vec<Value> = self
            .steps
            .iter()
            .map(|(spec, m)| {
                let mut v = json!({
                    "channel": spec.channel,
                    "t_step": spec.t_step,
                    "from": spec.from,
                    "to": spec.to,
                });
                match m {
                    Ok(m) => {
                        v["rise_time"] = json!(m.rise_time);
                        v["overshoot"] = json!(m.overshoot);
                        v["peak"] = json!(m.peak);
                        v["peak_time"] = json!(m.peak_time);
                        v["settling_time"] = json!(m.settling_time);
                        v["steady_state_error"] = json!(m.steady_state_error);
                    }
                    Err(e) => v["error"] = json!(e.to_string()),
                }
                v
            })
            .collect();
        let mut j = json!({
            "scenario": self.scenario.name,
            "vehicle": self.vehicle,
            "rate_hz": self.rate_hz,
            "duration": r.duration(),
            "rows": r.log.trajectory.t.len(),
            "out": self.out,
            "end": end,
            "room": self.room(),
            "collisions": r.contacts.iter().map(contact).collect::<Vec<_>>(),
            "min_clearance": r.min_clearance.as_ref().map(|c| json!({
                "distance": c.distance,
                "surface": c.surface.to_string(),
                "t": c.t,
            })),
            "steps": steps,
            "saturated_updates": r.saturated_updates,
            "updates": r.updates,
            "monte_carlo": self.monte_carlo.as_ref().map(McSummary::to_json),
        });
        if self.rig != Rig::Free {
            j["rig"] = json!(self.rig.name());
        }
        j
    }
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
    fn read(o: &Opts) -> std::result::Result<Option<MonteCarloArgs>, Failure> {
        let Some(runs) = o.monte_carlo else {
            for (k, given) in [
                ("fit", o.fit.is_some()),
                ("bands", o.bands.is_some()),
                ("seed", o.seed.is_some()),
                ("channels", o.channels.is_some()),
            ] {
                if given {
                    return Err(usage(format!(
                        "option --{k} belongs to --monte-carlo N (with --fit FIT.json)"
                    )));
                }
            }
            return Ok(None);
        };
        let fit = o.fit.clone().ok_or_else(|| {
            usage("option --monte-carlo needs --fit FIT.json (from quadlab fit --json)")
        })?;
        let channels = o.channels.clone().map(|c| c.0).unwrap_or_else(|| {
            quadlab_core::integrator::TRAJ_COLS[1..]
                .iter()
                .map(|s| s.to_string())
                .collect()
        });
        let out = o.out.as_str();
        let bands = match &o.bands {
            Some(b) => b.clone(),
            None => match out.strip_suffix(".csv") {
                Some(stem) => format!("{stem}.bands.csv"),
                None => format!("{out}.bands.csv"),
            },
        };
        if bands == out {
            return Err(usage(format!(
                "option --bands: the bands file must differ from --out ({out})"
            )));
        }
        Ok(Some(MonteCarloArgs {
            runs,
            fit,
            bands,
            seed: o.seed.unwrap_or(1),
            channels,
        }))
    }

    fn uncertainty(&self) -> Result<Uncertainty> {
        Uncertainty::from_fit_json(&read_file(&self.fit)?, &self.fit)
    }

    /// Draw, fly, write the bands; returns the summary. `plant` is the
    /// vehicle with the estimates and any `--wind` (the controller uses
    /// neither the wind nor anything but mass, inertia and rotor constants,
    /// so it is the vehicle of the contract's `fly` too).
    fn run(
        &self,
        plant: &Params,
        unc: &Uncertainty,
        gains: &ControllerConfig,
        scenario: &Scenario,
        opts: &FlyOptions,
    ) -> Result<McSummary> {
        use quadlab_core::montecarlo::{fly_bands, McOptions};
        let mc = McOptions {
            runs: self.runs,
            seed: self.seed,
            channels: self.channels.clone(),
            ..Default::default()
        };
        let start = std::time::Instant::now();
        let r = fly_bands(plant, unc, gains, scenario, opts, &mc)?;
        let seconds = start.elapsed().as_secs_f64();
        write_file(&self.bands, &r.bands.csv())?;
        let widest = ["x", "y", "z"]
            .iter()
            .filter_map(|c| {
                let j = r.bands.channel(c)?;
                let (w, i) = (0..r.bands.t.len())
                    .map(|i| (r.bands.p95[j][i] - r.bands.p05[j][i], i))
                    .fold((0.0, 0), |a, b| if b.0 > a.0 { b } else { a });
                Some((c.to_string(), w, r.bands.t.get(i).copied().unwrap_or(0.0)))
            })
            .collect();
        Ok(McSummary {
            runs: self.runs,
            fit: self.fit.clone(),
            uncertainty: unc.describe(),
            full_covariance: unc.full_covariance,
            seed: self.seed,
            seconds,
            widest,
            redrawn: r.redrawn,
            stopped_early: r.stopped_early,
            channels: self.channels.clone(),
            times: r.bands.t.len(),
            every: r.every,
            bands: self.bands.clone(),
        })
    }
}

/// What a Monte Carlo run reports.
struct McSummary {
    runs: usize,
    fit: String,
    uncertainty: String,
    full_covariance: bool,
    seed: u64,
    seconds: f64,
    /// Per channel x, y, z: the widest 5–95 % band (m) and when.
    widest: Vec<(String, f64, f64)>,
    redrawn: usize,
    stopped_early: usize,
    channels: Vec<String>,
    times: usize,
    every: usize,
    bands: String,
}

impl McSummary {
    fn to_text(&self) -> String {
        use std::fmt::Write;
        let mut s = String::new();
        let _ = writeln!(
            s,
            "monte carlo: {} runs from {} ({}{}), seed {}: {:.2} s",
            self.runs,
            self.fit,
            self.uncertainty,
            if self.full_covariance {
                ""
            } else {
                "; no covariance in the file: estimates taken as independent"
            },
            self.seed,
            self.seconds
        );
        for (c, w, t) in &self.widest {
            let _ = writeln!(
                s,
                "monte carlo: {c} 5–95 % band at most {w:.3e} m wide (t = {t:.3} s)"
            );
        }
        if self.redrawn > 0 {
            let _ = writeln!(
                s,
                "monte carlo: {} draws left the parameter's domain and were drawn again",
                self.redrawn
            );
        }
        if self.stopped_early > 0 {
            let _ = writeln!(
                s,
                "monte carlo: {} runs stopped early (they hold their last state)",
                self.stopped_early
            );
        }
        let _ = writeln!(
            s,
            "monte carlo: bands of {} at {} times (every {} controller updates) written to {}",
            self.channels.join(","),
            self.times,
            self.every,
            self.bands
        );
        s
    }

    /// `runs`, `fit`, `uncertainty` (what was drawn), `full_covariance`,
    /// `seed`, `seconds` (wall time), `widest_band` (per channel x, y, z:
    /// `width` m and `t` s of the widest 5–95 % band), `redrawn`,
    /// `stopped_early`, `channels`, `times`, `every` (controller updates per
    /// band time), `bands` (the file written).
    fn to_json(&self) -> Value {
        let widest: serde_json::Map<String, Value> = self
            .widest
            .iter()
            .map(|(c, w, t)| (c.clone(), json!({"width": w, "t": t})))
            .collect();
        json!({
            "runs": self.runs,
            "fit": self.fit,
            "uncertainty": self.uncertainty,
            "full_covariance": self.full_covariance,
            "seed": self.seed,
            "seconds": self.seconds,
            "widest_band": widest,
            "redrawn": self.redrawn,
            "stopped_early": self.stopped_early,
            "channels": self.channels,
            "times": self.times,
            "every": self.every,
            "bands": self.bands,
        })
    }
}
