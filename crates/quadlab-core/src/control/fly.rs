//! The closed loop: a plant (the simulator of one `Params` on a rig), a
//! controller (with its own model, another `Params`), a scenario, the room.
//!
//! The controller runs at `rate_hz` (default 500 Hz) on the measured state
//! (the exact state of the plant); its rotor commands are held until the
//! next update (zero-order hold) while the plant integrates with RK4 of step
//! `dt` ≤ 1 ms. At every update the 26 body points are checked against the
//! room; the flight stops at the first contact unless told to go on.
//!
//! In free flight by default; on a bench rig ([`FlyOptions::rig`]) the same
//! controller and plan fly the rig's simulator, as [`super::bench`] says:
//! from its pivot, position setpoints held as level attitudes, no room.
//!
//! Two ways in:
//! - [`fly`]: fly a scenario to its end and return the log (for the CLI and
//!   for generating closed-loop data: the plant may carry effects the
//!   controller's model does not know);
//! - [`Flight`]: step by step, e.g. once per frame of the page with
//!   [`Flight::step`], the setpoint changeable at any time
//!   ([`Flight::set_setpoint`], e.g. [`Setpoint::Manual`] from a gamepad).
//!
//! The log has one row per controller update (or every `log_every`-th):
//! the state at that time and the commands sent from then on, so the
//! commands with the `simulate` command's zero-order hold reproduce the
//! flight.

use super::bench;
use super::controller::{ControlOutput, Controller, ControllerConfig, Setpoint};
use super::metrics::{trajectory_step_metrics, StepMetrics, StepSpec};
use super::room::{Body, Clearance, Contact, Room};
use super::scenario::{Plan, Progress, Scenario};
use crate::effects::Wind;
use crate::error::{Error, Result};
use crate::integrator::batch::Batch;
use crate::integrator::{initial_state, SimOptions, Simulator, Trajectory};
use crate::model::dynamics::{AttitudeForm, Command, Model};
use crate::model::params::Params;
use crate::num::MinMax;
use crate::rigs::Rig;

/// How to fly.
#[derive(Clone, Debug, PartialEq)]
pub struct FlyOptions {
    /// The plant's integration (RK4 step `dt`, default 1 ms).
    pub sim: SimOptions,
    /// Log every n-th controller update (default 1: every one).
    pub log_every: usize,
    /// Overrides the scenario's duration (s; `f64::INFINITY` for a
    /// [`Flight`] without end).
    pub duration: Option<f64>,
    /// Overrides the scenario's `continue_on_collision`.
    pub continue_on_collision: Option<bool>,
    /// How the vehicle is held (default: free flight).
    pub rig: Rig,
}

impl Default for FlyOptions {
    fn default() -> Self {
        FlyOptions {
            sim: SimOptions::default(),
            log_every: 1,
            duration: None,
            continue_on_collision: None,
            rig: Rig::Free,
        }
    }
}

/// Why a flight ended.
#[derive(Clone, Debug, PartialEq)]
pub enum StopReason {
    /// The scenario's duration was flown.
    Duration,
    /// Every waypoint was reached (and held).
    Completed,
    /// The body touched the room.
    Collision(Contact),
    /// The state left physics (non-finite or beyond bounds).
    Diverged(String),
}

impl std::fmt::Display for StopReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            StopReason::Duration => f.write_str("duration reached"),
            StopReason::Completed => f.write_str("all waypoints reached"),
            StopReason::Collision(c) => write!(f, "collision at {c}"),
            StopReason::Diverged(m) => f.write_str(m),
        }
    }
}

/// A flight's log.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FlightLog {
    /// Times, states (FORMATS §3.2's columns) and actual rotor speeds.
    pub trajectory: Trajectory,
    /// Rotor commands sent (rad/s, after saturation), held to the next row.
    pub commands: Vec<[f64; 4]>,
    /// Position targets (x, y, z; NaN where the mode has none).
    pub targets: Vec<[f64; 3]>,
    /// Attitude setpoints (roll, pitch, yaw) followed (rad; in open loop the
    /// measured attitude).
    pub attitude: Vec<[f64; 3]>,
}

/// What [`fly`] returns.
#[derive(Clone, Debug, PartialEq)]
pub struct FlightResult {
    pub scenario: String,
    pub log: FlightLog,
    pub stop: StopReason,
    /// Every contact (one when the flight stops at the first).
    pub contacts: Vec<Contact>,
    /// The least distance kept to the room (None in open space).
    pub min_clearance: Option<Clearance>,
    /// Waypoints reached (tours).
    pub waypoints_reached: usize,
    /// Controller updates at which the mixer could not meet the request.
    pub saturated_updates: usize,
    /// Controller updates run.
    pub updates: usize,
}

impl FlightResult {
    /// Whether the flight flew its scenario to the end without contact.
    pub fn completed(&self) -> bool {
        matches!(self.stop, StopReason::Duration | StopReason::Completed)
            && self.contacts.is_empty()
    }

    /// The time flown (s).
    pub fn duration(&self) -> f64 {
        self.log.trajectory.t.last().copied().unwrap_or(0.0)
    }

    /// The log as CSV: FORMATS §3.2's trajectory with the commands `w1..w4`.
    pub fn csv(&self) -> String {
        crate::io::trajectory::write_with_rotors(&self.log.trajectory, &self.log.commands)
    }

    /// Step metrics for every step of the scenario's targets.
    pub fn step_metrics(&self, scenario: &Scenario) -> Vec<(StepSpec, Result<StepMetrics>)> {
        self.metrics_of(scenario.steps())
    }

    /// Step metrics of `specs` that begin before the flight ended (each
    /// window cut where it ended).
    pub fn metrics_of(&self, specs: Vec<StepSpec>) -> Vec<(StepSpec, Result<StepMetrics>)> {
        let t_last = self.duration();
        specs
            .into_iter()
            .filter(|s| s.t_step < t_last)
            .map(|mut s| {
                s.t_end = s.t_end.fmin(t_last);
                let m = trajectory_step_metrics(&self.log.trajectory, &s);
                (s, m)
            })
            .collect()
    }
}

/// A flight in progress.
#[derive(Clone, Debug)]
pub struct Flight {
    sim: Simulator,
    rig: Rig,
    plant: Params,
    controller: Controller,
    room: Option<Room>,
    body: Body,
    plan: Option<Plan>,
    progress: Progress,
    setpoint: Setpoint,
    hover: [f64; 4],
    k: u64,
    dt: f64,
    duration: f64,
    wall: f64,
    row: [f64; 12],
    out: ControlOutput,
    cmd: Command,
    contacts: Vec<Contact>,
    in_contact: bool,
    continue_on_collision: bool,
    stop: Option<StopReason>,
    min_clearance: Option<Clearance>,
    clearance_now: Option<f64>,
    log: Option<FlightLog>,
    log_every: usize,
    saturated: usize,
    updates: usize,
}

/// The most wall time one [`Flight::step`] call simulates (s): a slow frame
/// does not make the next one simulate seconds at once.
pub const MAX_STEP: f64 = 0.1;
/// The most contacts kept when flying on through them.
pub const MAX_CONTACTS: usize = 1000;

fn with_wind(p: &Params, f: [f64; 3]) -> Params {
    let mut p = p.clone();
    let old = p.effects.wind.as_ref().map_or([0.0; 3], |w| w.f_w);
    p.effects.wind = Some(Wind {
        f_w: [old[0] + f[0], old[1] + f[1], old[2] + f[2]],
    });
    p
}

impl Flight {
    /// Prepare a flight of `scenario`: the plant is `plant` (plus the
    /// scenario's wind) on `opts.rig`, the controller uses
    /// `controller_model` and `gains`.
    pub fn new(
        plant: &Params,
        controller_model: &Params,
        gains: &ControllerConfig,
        scenario: &Scenario,
        opts: &FlyOptions,
    ) -> Result<Flight> {
        if !(opts.sim.dt.is_finite() && opts.sim.dt > 0.0 && opts.sim.dt <= 0.1) {
            return Err(Error::msg(format!(
                "fly: the integration step must be in (0, 0.1] s, found {}",
                opts.sim.dt
            )));
        }
        scenario.validate()?;
        let duration = opts.duration.unwrap_or(scenario.duration);
        if duration.is_nan() || duration <= 0.0 {
            return Err(Error::msg(format!(
                "fly: the duration must be > 0 s, found {duration}"
            )));
        }
        let controller = Controller::new(controller_model, gains)?;
        let plant = match scenario.wind {
            Some(f) => with_wind(plant, f),
            None => plant.clone(),
        };
        let model = Model::new(&plant, opts.rig);
        let hover = controller.hover_speeds();
        let first = Command {
            w: hover,
            m: [0.0; 3],
        };
        let init = bench::initial(&scenario.init, opts.rig);
        let s0 = initial_state(&model, &init, &first, opts.sim.form)?;
        let sim = Simulator::new(model, s0, opts.sim);
        let row = sim.row(None);
        let mut progress = Progress::new();
        let setpoint = progress.setpoint(&scenario.plan, 0.0, &row, hover);
        let mut f = Flight {
            dt: controller.dt(),
            sim,
            rig: opts.rig,
            body: Body::for_vehicle(&plant),
            plant,
            controller,
            room: scenario.room.clone().filter(|_| opts.rig == Rig::Free),
            plan: Some(scenario.plan.clone()),
            progress: Progress::new(),
            setpoint,
            hover,
            k: 0,
            duration,
            wall: 0.0,
            row,
            out: ControlOutput::default(),
            cmd: first,
            contacts: Vec::new(),
            in_contact: false,
            continue_on_collision: opts
                .continue_on_collision
                .unwrap_or(scenario.continue_on_collision),
            stop: None,
            min_clearance: None,
            clearance_now: None,
            log: None,
            log_every: opts.log_every.max(1),
            saturated: 0,
            updates: 0,
        };
        f.out.mix.w = hover;
        Ok(f)
    }

    /// Keep a log of the flight (off by default; [`fly`] turns it on).
    pub fn set_recording(&mut self, on: bool) {
        if on && self.log.is_none() {
            // The rows of the whole flight, reserved once (capped: a long
            // manual flight grows as it goes).
            let rows = (self.duration / self.dt / self.log_every as f64).ceil() + 2.0;
            let n = if rows.is_finite() {
                rows.fmin(1e6) as usize
            } else {
                0
            };
            let mut log = FlightLog::default();
            log.trajectory.t.reserve(n);
            log.trajectory.x.reserve(n);
            log.trajectory.rotor.reserve(n);
            log.commands.reserve(n);
            log.targets.reserve(n);
            log.attitude.reserve(n);
            self.log = Some(log);
        } else if !on {
            self.log = None;
        }
    }

    /// The log so far, if recording.
    pub fn log(&self) -> Option<&FlightLog> {
        self.log.as_ref()
    }

    /// Run one controller update and advance the plant by one period.
    /// Returns false once the flight has stopped.
    pub fn tick(&mut self) -> bool {
        self.tick_control() && self.tick_plant()
    }

    /// The plant's part of a tick, alone: advance one period under the
    /// command, then [`Flight::tick_advanced`].
    fn tick_plant(&mut self) -> bool {
        let advanced = self.sim.advance(&self.cmd, self.dt);
        self.tick_advanced(advanced)
    }

    /// [`Flight::tick`] of `L` flights in lockstep, their plants stepped
    /// together ([`Simulator::advance_batch`]; `batch` holds the flights'
    /// models, in order): the same as a tick of each. Returns which are
    /// still going.
    pub fn tick_batch<const L: usize>(
        flights: &mut [&mut Flight; L],
        batch: &Batch<L>,
    ) -> [bool; L] {
        let controlled: [bool; L] = std::array::from_fn(|i| flights[i].tick_control());
        let dt = flights[0].dt;
        if controlled.iter().all(|&c| c) && flights.iter().all(|f| f.dt == dt) {
            let cmds: [Command; L] = std::array::from_fn(|i| flights[i].cmd);
            let mut sims: [&mut Simulator; L] = {
                let mut it = flights.iter_mut().map(|f| &mut f.sim);
                std::array::from_fn(|_| it.next().expect("L flights"))
            };
            let advanced = Simulator::advance_batch(&mut sims, batch, &cmds, dt);
            let mut it = advanced.into_iter();
            return std::array::from_fn(|i| {
                flights[i].tick_advanced(it.next().expect("L results"))
            });
        }
        std::array::from_fn(|i| controlled[i] && flights[i].tick_plant())
    }

    /// The first part of a tick, up to the plant's advance: the room, the
    /// plan, the controller's update and the log. Returns whether the plant
    /// is to be advanced (false once the flight has stopped).
    fn tick_control(&mut self) -> bool {
        if self.stop.is_some() {
            return false;
        }
        let t = self.k as f64 * self.dt;
        let row = self.row;
        if let Some(room) = &self.room {
            let r = match self.sim.opts.form {
                AttitudeForm::Quaternion => Model::rotation::<false>(&self.sim.state),
                AttitudeForm::Euler => Model::rotation::<true>(&self.sim.state),
            };
            let centre = [row[0], row[1], row[2]];
            let (d, surface) = room.clearance_of(&self.body, centre, &r);
            self.clearance_now = Some(d);
            if self.min_clearance.as_ref().is_none_or(|c| d < c.distance) {
                self.min_clearance = Some(Clearance {
                    distance: d,
                    surface,
                    t,
                });
            }
            // A point in contact is at distance <= 0, so the points are
            // looked at only then (the margin covers the rounding between
            // the closed form and the points).
            let contact = if d <= 1e-9 {
                let pts = self.body.world_points_of(centre, &r);
                room.contact(&pts).map(|(i, s)| (i, s, pts[i]))
            } else {
                None
            };
            match contact {
                // A new contact (not one that goes on after a resume).
                Some((point, surface, position)) if !self.in_contact => {
                    let c = Contact {
                        t,
                        surface,
                        point,
                        position,
                    };
                    if !self.continue_on_collision {
                        self.stop = Some(StopReason::Collision(c.clone()));
                    }
                    if self.contacts.len() < MAX_CONTACTS {
                        self.contacts.push(c);
                    }
                    self.in_contact = true;
                }
                Some(_) => {}
                None => self.in_contact = false,
            }
        }
        if let Some(plan) = &self.plan {
            self.setpoint = self.progress.setpoint(plan, t, &row, self.hover);
            if self.progress.done && self.stop.is_none() {
                self.stop = Some(StopReason::Completed);
            }
        }
        let asked = bench::setpoint(self.setpoint, self.rig, row[2]);
        self.out = self.controller.update(&asked, &row);
        self.updates += 1;
        if self.out.mix.saturated() {
            self.saturated += 1;
        }
        self.cmd = Command {
            w: self.out.mix.w,
            m: [0.0; 3],
        };
        let end = t >= self.duration - 1e-9 * self.dt;
        if end && self.stop.is_none() {
            self.stop = Some(StopReason::Duration);
        }
        if let Some(log) = &mut self.log {
            if self.k.is_multiple_of(self.log_every as u64) || self.stop.is_some() {
                log.trajectory.t.push(t);
                log.trajectory.x.push(row);
                log.trajectory.rotor.push(self.sim.rotor(&self.cmd));
                log.commands.push(self.cmd.w);
                log.targets.push(self.out.target);
                log.attitude.push(self.out.attitude);
            }
        }
        self.stop.is_none()
    }

    /// The rest of a tick, once the plant has advanced (`advanced`: what
    /// [`Simulator::advance`] returned).
    fn tick_advanced(&mut self, advanced: std::result::Result<(), String>) -> bool {
        if let Err(m) = advanced {
            self.stop = Some(StopReason::Diverged(m));
            return false;
        }
        self.k += 1;
        self.row = self.sim.row(Some(&self.row));
        true
    }

    /// How the vehicle is held.
    pub fn rig(&self) -> Rig {
        self.rig
    }

    /// The plant's model.
    pub fn model(&self) -> &Model {
        &self.sim.model
    }

    /// Advance by `dt_wall` seconds of wall time (at most [`MAX_STEP`]),
    /// running as many controller periods as fit (the rest is carried to the
    /// next call). Returns the number of updates run.
    pub fn step(&mut self, dt_wall: f64) -> usize {
        if !(dt_wall.is_finite() && dt_wall > 0.0) {
            return 0;
        }
        self.wall += dt_wall.fmin(MAX_STEP);
        let mut n = 0;
        while self.wall >= self.dt && self.stop.is_none() {
            self.tick();
            self.wall -= self.dt;
            n += 1;
        }
        if self.stop.is_some() {
            self.wall = 0.0;
        }
        n
    }

    /// Take over from the scenario's plan: follow `sp` from now on.
    pub fn set_setpoint(&mut self, sp: Setpoint) {
        self.plan = None;
        self.setpoint = sp;
    }

    /// The setpoint followed.
    pub fn setpoint(&self) -> Setpoint {
        self.setpoint
    }

    /// Whether the scenario's plan still drives the setpoint.
    pub fn follows_plan(&self) -> bool {
        self.plan.is_some()
    }

    /// Time flown (s).
    pub fn t(&self) -> f64 {
        self.k as f64 * self.dt
    }

    /// The controller period (s).
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// The state: x, y, z, vx, vy, vz, roll, pitch, yaw, p, q, r.
    pub fn state(&self) -> [f64; 12] {
        self.row
    }

    /// The rotor commands being sent (rad/s).
    pub fn commands(&self) -> [f64; 4] {
        self.cmd.w
    }

    /// The actual rotor speeds (rad/s; they lag the commands with `motor_lag`).
    pub fn rotor_speeds(&self) -> [f64; 4] {
        self.sim.rotor(&self.cmd)
    }

    /// The last controller output (attitude setpoint, mixer request and
    /// saturation, position target).
    pub fn output(&self) -> &ControlOutput {
        &self.out
    }

    /// The controller.
    pub fn controller(&self) -> &Controller {
        &self.controller
    }

    /// The plant's parameters (with any wind added).
    pub fn plant(&self) -> &Params {
        &self.plant
    }

    /// The room (None in open space).
    pub fn room(&self) -> Option<&Room> {
        self.room.as_ref()
    }

    /// The collision body.
    pub fn body(&self) -> &Body {
        &self.body
    }

    /// The 26 body points in the world now.
    pub fn body_points(&self) -> [[f64; 3]; 26] {
        self.body.world_points(&self.row)
    }

    /// Contacts so far.
    pub fn contacts(&self) -> &[Contact] {
        &self.contacts
    }

    /// The least clearance so far, and the clearance now (m).
    pub fn clearance(&self) -> (Option<&Clearance>, Option<f64>) {
        (self.min_clearance.as_ref(), self.clearance_now)
    }

    /// Why the flight stopped, if it did.
    pub fn stop_reason(&self) -> Option<&StopReason> {
        self.stop.as_ref()
    }

    /// Whether the flight goes on.
    pub fn running(&self) -> bool {
        self.stop.is_none()
    }

    /// Waypoints reached so far.
    pub fn waypoints_reached(&self) -> usize {
        self.progress.reached
    }

    /// Set the constant wind force on the plant (N, inertial), replacing the
    /// plant's wind.
    pub fn set_wind(&mut self, f: [f64; 3]) {
        let mut p = self.plant.clone();
        p.effects.wind = None;
        let p = with_wind(&p, f);
        self.sim.set_model(Model::new(&p, self.rig));
        self.plant = p;
    }

    /// Change gains and limits in flight (validated; the rate is kept).
    pub fn set_gains(&mut self, gains: &ControllerConfig) -> Result<()> {
        self.controller.set_config(gains)
    }

    /// Fly on through contacts (recording them) or stop at the next one.
    pub fn set_continue_on_collision(&mut self, on: bool) {
        self.continue_on_collision = on;
    }

    /// After a stop by collision: fly on from where it stopped (the contact
    /// that goes on is not counted again; the next new one stops the flight
    /// again unless flying on).
    pub fn resume(&mut self) {
        if matches!(self.stop, Some(StopReason::Collision(_))) {
            self.stop = None;
            // The contact that stopped it is already recorded.
            self.in_contact = true;
            if let Err(m) = self.sim.advance(&self.cmd, self.dt) {
                self.stop = Some(StopReason::Diverged(m));
                return;
            }
            self.k += 1;
            let prev = self.row;
            self.row = self.sim.row(Some(&prev));
        }
    }

    /// The result (ends the flight where it is).
    pub fn finish(self, scenario: &str) -> FlightResult {
        FlightResult {
            scenario: scenario.to_string(),
            log: self.log.unwrap_or_default(),
            stop: self.stop.unwrap_or(StopReason::Duration),
            contacts: self.contacts,
            min_clearance: self.min_clearance,
            waypoints_reached: self.progress.reached,
            saturated_updates: self.saturated,
            updates: self.updates,
        }
    }
}

/// Fly `scenario` to its end. The plant is `plant` (plus the scenario's
/// wind); the controller knows only `controller_model` and uses `gains`.
/// The log holds the state and the commands sent (after saturation) at every
/// controller update (or every `opts.log_every`-th).
pub fn fly(
    plant: &Params,
    controller_model: &Params,
    gains: &ControllerConfig,
    scenario: &Scenario,
    opts: &FlyOptions,
) -> Result<FlightResult> {
    let mut f = Flight::new(plant, controller_model, gains, scenario, opts)?;
    if !f.duration.is_finite() {
        return Err(Error::msg("fly: the duration must be finite"));
    }
    f.set_recording(true);
    while f.tick() {}
    Ok(f.finish(&scenario.name))
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    fn p450() -> Params {
        Params::preset("luukkonen-450").unwrap()
    }

    #[test]
    fn hover_stays_put_with_the_hover_speeds() {
        let p = p450();
        let sc = Scenario::builtin("hover").unwrap();
        let opts = FlyOptions {
            duration: Some(2.0),
            ..Default::default()
        };
        let r = fly(&p, &p, &ControllerConfig::for_vehicle(&p), &sc, &opts).unwrap();
        assert_eq!(r.stop, StopReason::Duration);
        assert!(r.completed());
        assert_eq!(r.log.trajectory.t.len(), 1001);
        let last = r.log.trajectory.x.last().unwrap();
        assert!(
            (last[2] - 1.0).abs() < 1e-9 && last[0].abs() < 1e-9,
            "{last:?}"
        );
        for w in r.log.commands.last().unwrap() {
            assert!((w - p.hover_speed()).abs() < 1e-6);
        }
        assert!(r.min_clearance.is_some());
    }

    #[test]
    fn commands_replayed_open_loop_give_the_same_flight() {
        let p = p450();
        let sc = Scenario::builtin("step-xy").unwrap();
        let opts = FlyOptions {
            duration: Some(2.0),
            ..Default::default()
        };
        let r = fly(&p, &p, &ControllerConfig::for_vehicle(&p), &sc, &opts).unwrap();
        let tr = &r.log.trajectory;
        let inputs = crate::integrator::Inputs {
            t: tr.t.clone(),
            w: r.log.commands.clone(),
            m: vec![],
        };
        let model = Model::new(&p, Rig::Free);
        let init = crate::integrator::Init::from_row(&tr.x[0], None);
        let again =
            crate::integrator::simulate(&model, &inputs, &init, SimOptions::default()).unwrap();
        let (a, b) = (tr.x.last().unwrap(), again.x.last().unwrap());
        for j in 0..12 {
            assert!(
                (a[j] - b[j]).abs() < 1e-9,
                "column {j}: {} vs {}",
                a[j],
                b[j]
            );
        }
        assert!(a[0] > 0.5, "it moved towards x = 1: {}", a[0]);
    }

    #[test]
    fn a_wall_stops_the_flight_and_is_named() {
        let p = p450();
        let sc = Scenario::hold([3.0, 0.0, 1.0], 6.0, true);
        let mut sc = sc;
        sc.init = crate::integrator::Init::default();
        sc.init.set("z", 1.0);
        let r = fly(
            &p,
            &p,
            &ControllerConfig::for_vehicle(&p),
            &sc,
            &FlyOptions::default(),
        )
        .unwrap();
        let StopReason::Collision(c) = &r.stop else {
            panic!("{:?}", r.stop)
        };
        assert_eq!(
            c.surface,
            crate::control::room::Surface::Wall { axis: 0, side: 1 }
        );
        assert!(c.position[0] >= 2.5 && c.t > 1.0 && c.t < 5.0, "{c:?}");
        assert_eq!(r.contacts.len(), 1);
        assert!(!r.completed());
        assert_eq!(*r.log.trajectory.t.last().unwrap(), c.t);
        // The page's resume: on from the wall, no second stop for the same
        // contact; it ends at the duration with that one contact.
        let mut f = Flight::new(
            &p,
            &p,
            &ControllerConfig::for_vehicle(&p),
            &sc,
            &FlyOptions::default(),
        )
        .unwrap();
        while f.tick() {}
        assert!(matches!(f.stop_reason(), Some(StopReason::Collision(_))));
        f.resume();
        while f.tick() {}
        assert_eq!(f.stop_reason(), Some(&StopReason::Duration));
        assert_eq!(f.contacts().len(), 1);
        // Flying on records it and keeps going to the end.
        let opts = FlyOptions {
            continue_on_collision: Some(true),
            ..Default::default()
        };
        let r = fly(&p, &p, &ControllerConfig::for_vehicle(&p), &sc, &opts).unwrap();
        assert_eq!(r.stop, StopReason::Duration);
        assert!(!r.contacts.is_empty() && !r.completed());
    }

    #[test]
    fn a_roll_step_on_the_hinge_x_bench_settles_at_the_commanded_angle() {
        // One degree of freedom: the closed loop on roll alone, from the
        // pivot; position, pitch and heading are held by the rig exactly.
        let p = p450();
        let sc = Scenario::from_json_str(
            r#"{"duration": 4, "room": true, "setpoints": [
                {"t": 0, "mode": "attitude", "roll": 0, "z": 1},
                {"t": 0.5, "mode": "attitude", "roll": 0.3, "z": 1}]}"#,
            "roll.json",
        )
        .unwrap();
        let opts = FlyOptions {
            rig: Rig::HingeX,
            ..Default::default()
        };
        let r = fly(&p, &p, &ControllerConfig::for_vehicle(&p), &sc, &opts).unwrap();
        assert_eq!(r.stop, StopReason::Duration);
        assert!(r.min_clearance.is_none(), "no room on a bench");
        let tr = &r.log.trajectory;
        let last = tr.x.last().unwrap();
        assert!((last[6] - 0.3).abs() < 1e-3, "roll {}", last[6]);
        assert!(last[9].abs() < 1e-3, "at rest: p = {}", last[9]);
        for x in &tr.x {
            assert_eq!(&x[..6], &[0.0, 0.0, 1.0, 0.0, 0.0, 0.0]);
            for j in [7, 8, 10, 11] {
                assert!(x[j].abs() < 1e-12, "column {j}: {}", x[j]);
            }
        }
        // A position setpoint on the bench is a level hold.
        let hold = Scenario::hold([2.0, 0.0, 1.5], 1.0, false);
        let r = fly(&p, &p, &ControllerConfig::for_vehicle(&p), &hold, &opts).unwrap();
        let last = r.log.trajectory.x.last().unwrap();
        assert!(last[0] == 0.0 && last[6].abs() < 1e-9, "{last:?}");
    }

    #[test]
    fn page_stepping_manual_sticks_and_wind_at_runtime() {
        let p = p450();
        let sc = Scenario::builtin("manual").unwrap();
        let opts = FlyOptions {
            duration: Some(f64::INFINITY),
            ..Default::default()
        };
        let mut f = Flight::new(&p, &p, &ControllerConfig::for_vehicle(&p), &sc, &opts).unwrap();
        assert!(fly(&p, &p, &ControllerConfig::for_vehicle(&p), &sc, &opts).is_err());
        // 60 frames of 1/60 s: 500 updates; sticks centred hold the height.
        let mut n = 0;
        for _ in 0..60 {
            n += f.step(1.0 / 60.0);
        }
        assert!((499..=501).contains(&n), "{n}");
        assert!((f.state()[2] - 1.0).abs() < 1e-6);
        // Stick: pitch forward 0.1 rad and climb at 0.5 m/s for 1 s.
        f.set_setpoint(Setpoint::Manual {
            roll: 0.0,
            pitch: 0.1,
            yaw_rate: 0.3,
            climb_rate: 0.5,
        });
        for _ in 0..60 {
            f.step(1.0 / 60.0);
        }
        let s = f.state();
        assert!(s[0] > 0.1 && s[3] > 0.2, "moves towards +x: {s:?}");
        assert!(s[2] > 1.2, "climbs: {}", s[2]);
        assert!(s[8] > 0.15, "turns left: {}", s[8]);
        assert!((s[7] - 0.1).abs() < 0.02, "pitch tracks: {}", s[7]);
        assert!(!f.follows_plan() && f.running());
        // A huge frame is capped; a bad one ignored.
        assert!(f.step(10.0) <= (MAX_STEP / f.dt()).ceil() as usize);
        assert_eq!(f.step(f64::NAN), 0);
        f.set_wind([0.0, 0.5, 0.0]);
        assert_eq!(
            f.plant().effects.wind.as_ref().unwrap().f_w,
            [0.0, 0.5, 0.0]
        );
        assert!(f.commands().iter().all(|w| w.is_finite()));
    }
}
