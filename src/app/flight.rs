//! The flight the page shows, frame by frame: quadlab-core's
//! [`quadlab_core::control::Flight`] (controller, scenario plan, the VRML
//! room and its collision points in free flight; the rig's simulator with
//! level attitude holds on a bench), its time carried over model edits.
//!
//! What happened is kept in bounded buffers: the recent window at full rate,
//! the whole run decimated, the trail; contacts are capped by the core.

use super::ring::{Decimated, Ring};
use super::setup::Setup;
use quadlab_core::control::metrics::{step_metrics, StepMetrics, StepSpec};
use quadlab_core::control::room::Room;
use quadlab_core::control::scenario::step_specs;
use quadlab_core::control::{
    self, ControlOutput, ControllerConfig, FlyOptions, Scenario, Setpoint, StopReason,
};
use quadlab_core::integrator::Init;
use quadlab_core::Rig;

/// Recording period (s).
pub const PERIOD: f64 = 0.01;
/// Seconds of the recent plot window.
pub const WINDOW_S: f64 = 30.0;
/// Points of the whole-run record.
pub const RUN_POINTS: usize = 4000;
/// Points of the trail (one per 2 periods: the last minute).
pub const TRAIL_POINTS: usize = 3000;
/// Most simulated time per frame (s), whatever the time scale.
pub const MAX_FRAME_SIM: f64 = 2.5;
/// Rows of the flight's log at full precision (the download's
/// `trajectory.csv`): every controller update for the first 16384 (33 s at
/// 500 Hz), then decimated as the whole-run record is.
pub const LOG_ROWS: usize = 16384;

/// Index of a trajectory channel in a sample's state.
fn channel_index(name: &str) -> Option<usize> {
    [
        "x", "y", "z", "vx", "vy", "vz", "roll", "pitch", "yaw", "p", "q", "r",
    ]
    .iter()
    .position(|c| *c == name)
}

/// One recorded instant (f32: it is for drawing).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sample {
    pub t: f64,
    /// x, y, z, vx, vy, vz, roll, pitch, yaw, p, q, r
    pub x: [f32; 12],
    /// Actual rotor speeds (rad/s).
    pub w: [f32; 4],
    /// Rotor commands (rad/s).
    pub wc: [f32; 4],
    /// Position target x, y, z (NaN where none).
    pub sp: [f32; 3],
    /// Attitude setpoint roll, pitch, yaw (rad).
    pub att_sp: [f32; 3],
}

/// One controller update at full precision, as `quadlab fly --out` writes
/// it: the state at `t` and the commands sent from `t` on.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LogRow {
    pub t: f64,
    /// x, y, z, vx, vy, vz, roll, pitch, yaw, p, q, r
    pub x: [f64; 12],
    /// Rotor commands w1..w4 (rad/s).
    pub w: [f64; 4],
}

/// Where and when the vehicle first touched the room or an obstacle.
#[derive(Clone, Debug, PartialEq)]
pub struct Collision {
    pub t: f64,
    pub at: [f64; 3],
    pub what: String,
}

/// Manual sticks, each in [−1, 1].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sticks {
    pub roll: f64,
    pub pitch: f64,
    pub yaw: f64,
    pub climb: f64,
}

impl Sticks {
    /// The manual setpoint: tilts up to `max_tilt`, yaw rate up to 1.5 rad/s,
    /// climb up to 1 m/s.
    pub fn setpoint(&self, max_tilt: f64) -> Setpoint {
        let c = |x: f64| {
            if x.is_finite() {
                x.clamp(-1.0, 1.0)
            } else {
                0.0
            }
        };
        Setpoint::Manual {
            roll: c(self.roll) * max_tilt,
            pitch: c(self.pitch) * max_tilt,
            yaw_rate: c(self.yaw) * 1.5,
            climb_rate: c(self.climb) * 1.0,
        }
    }
}

/// A running flight.
pub struct Flight {
    run: Option<Box<control::Flight>>,
    pub scenario: Option<Scenario>,
    /// Why the flight could not start, if it could not.
    pub error: Option<String>,
    /// Time flown before the core flight was last rebuilt (s).
    t_offset: f64,
    /// Simulated time asked for so far (s, since the last rebuild).
    target: f64,
    /// Ticks per recorded sample.
    every: u64,
    ticks: u64,
    pub recent: Ring<Sample>,
    pub run_record: Decimated<Sample>,
    /// Every controller update (decimated beyond [`LOG_ROWS`]).
    pub log: Decimated<LogRow>,
    pub trail: Ring<[f32; 3]>,
    collision: Option<Collision>,
    /// Manual sticks (used when `manual` is on).
    pub sticks: Sticks,
    pub manual: bool,
    /// Fly on through contacts instead of stopping at the first.
    pub fly_through: bool,
    /// The user's own setpoint, when set (takes over from the plan).
    pub user_setpoint: Option<Setpoint>,
    max_tilt: f64,
}

impl Flight {
    /// Start the setup's scenario.
    pub fn new(setup: &Setup) -> Flight {
        let mut f = Flight {
            run: None,
            scenario: None,
            error: None,
            t_offset: 0.0,
            target: 0.0,
            every: 5,
            ticks: 0,
            recent: Ring::new((WINDOW_S / PERIOD) as usize),
            run_record: Decimated::new(RUN_POINTS),
            log: Decimated::new(LOG_ROWS),
            trail: Ring::new(TRAIL_POINTS),
            collision: None,
            sticks: Sticks::default(),
            manual: setup.manual(),
            fly_through: false,
            user_setpoint: None,
            max_tilt: 0.5,
        };
        if let Err(e) = f.start(setup, None) {
            f.error = Some(e);
        }
        f
    }

    /// Build the core flight; `from` continues from a state (row, rotor
    /// speeds) with the setpoint given.
    fn start(
        &mut self,
        setup: &Setup,
        from: Option<([f64; 12], [f64; 4], Setpoint)>,
    ) -> Result<(), String> {
        let mut sc = setup.scenario.clone();
        let gains = setup.gains()?;
        self.max_tilt = gains.max_tilt;
        let duration = if setup.manual() || from.is_some() {
            f64::INFINITY
        } else {
            sc.duration
        };
        if let Some((row, w, _)) = &from {
            sc.init = Init::from_row(row, Some(*w));
        }
        let opts = FlyOptions {
            duration: Some(duration),
            continue_on_collision: Some(self.fly_through),
            rig: setup.rig,
            ..Default::default()
        };
        let mut fl = control::Flight::new(&setup.params, &setup.params, &gains, &sc, &opts)
            .map_err(|e| e.to_string())?;
        if let Some((_, _, sp)) = from {
            fl.set_setpoint(sp);
        }
        self.every = ((PERIOD / fl.dt()).round() as u64).max(1);
        self.scenario = Some(sc);
        self.run = Some(Box::new(fl));
        self.target = 0.0;
        self.ticks = 0;
        if let Some(sp) = self.user_setpoint {
            self.apply_setpoint(sp);
        }
        self.record();
        Ok(())
    }

    /// The model or the rig changed: go on from the current state with the
    /// current setpoint (the scenario's plan is left; Reset starts it again).
    pub fn set_model(&mut self, setup: &Setup) {
        let Some(run) = &self.run else {
            *self = Flight::new(setup);
            return;
        };
        let (row, w, sp, t) = (run.state(), run.rotor_speeds(), run.setpoint(), run.t());
        let offset = self.t_offset + t;
        match self.start(setup, Some((row, w, sp))) {
            Ok(()) => {
                self.t_offset = offset;
                self.error = None;
            }
            Err(e) => self.error = Some(e),
        }
    }

    /// New gains in flight (validated).
    pub fn set_gains(&mut self, gains: &ControllerConfig) -> Result<(), String> {
        self.max_tilt = gains.max_tilt;
        match &mut self.run {
            Some(f) => f.set_gains(gains).map_err(|e| e.to_string()),
            None => Ok(()),
        }
    }

    /// Follow `sp` from now on (leaves the scenario's plan).
    pub fn apply_setpoint(&mut self, sp: Setpoint) {
        if let Some(f) = &mut self.run {
            f.set_setpoint(sp);
        }
    }

    /// The setpoint followed now.
    pub fn setpoint(&self) -> Option<Setpoint> {
        self.run.as_ref().map(|f| f.setpoint())
    }

    /// Whether the scenario's plan drives the setpoint.
    pub fn follows_plan(&self) -> bool {
        self.run.as_ref().is_some_and(|f| f.follows_plan())
    }

    /// Simulated time (s).
    pub fn t(&self) -> f64 {
        self.t_offset + self.run.as_ref().map_or(0.0, |f| f.t())
    }

    /// The trajectory row now.
    pub fn row(&self) -> [f64; 12] {
        self.run.as_ref().map_or([0.0; 12], |f| f.state())
    }

    /// The actual rotor speeds now.
    pub fn rotor(&self) -> [f64; 4] {
        self.run.as_ref().map_or([0.0; 4], |f| f.rotor_speeds())
    }

    /// The last controller output.
    pub fn output(&self) -> ControlOutput {
        self.run
            .as_ref()
            .map_or(ControlOutput::default(), |f| *f.output())
    }

    /// The room flown in (free flight only).
    pub fn room(&self) -> Option<&Room> {
        self.run.as_ref().and_then(|f| f.room())
    }

    /// The 26 collision points now (free flight only).
    pub fn body_points(&self) -> Option<[[f64; 3]; 26]> {
        self.run
            .as_ref()
            .filter(|f| f.rig() == Rig::Free)
            .map(|f| f.body_points())
    }

    /// The first collision, if any.
    pub fn collision(&self) -> Option<&Collision> {
        self.collision.as_ref()
    }

    /// Why the flight stopped, if it did.
    pub fn stopped(&self) -> Option<String> {
        match &self.run {
            Some(f) => f.stop_reason().map(|s| match s {
                StopReason::Duration => format!("scenario finished at t = {:.2} s", self.t()),
                other => other.to_string(),
            }),
            None => self.error.clone(),
        }
    }

    /// After a stop by collision: fly on.
    pub fn resume(&mut self) {
        if let Some(f) = &mut self.run {
            f.set_continue_on_collision(self.fly_through);
            f.resume();
        }
    }

    /// Fly through contacts (recording them) or stop at the next one.
    pub fn set_fly_through(&mut self, on: bool) {
        self.fly_through = on;
        if let Some(f) = &mut self.run {
            f.set_continue_on_collision(on);
        }
    }

    /// Advance `dt` simulated seconds (at most [`MAX_FRAME_SIM`]). Returns
    /// false once the flight has stopped.
    pub fn advance(&mut self, dt: f64) -> bool {
        if self.run.is_none() {
            return false;
        }
        if self.manual {
            let sp = self.sticks.setpoint(self.max_tilt);
            self.apply_setpoint(sp);
        }
        let dt = if dt.is_finite() {
            dt.clamp(0.0, MAX_FRAME_SIM)
        } else {
            0.0
        };
        self.target += dt;
        while let Some(f) = &mut self.run {
            let t_local = f.t();
            if t_local + f.dt() > self.target + 1e-9 {
                break;
            }
            // A tick that updates the controller is a row of the log: the
            // state before it and the commands it sends.
            let row = f.running().then(|| f.state());
            let going = f.tick();
            let w = f.commands();
            if let Some(x) = row {
                self.log.push(LogRow {
                    t: self.t_offset + t_local,
                    x,
                    w,
                });
            }
            self.ticks += 1;
            if self.ticks.is_multiple_of(self.every) || !going {
                self.record();
            }
            if !going {
                self.note_contacts();
                self.target = t_local;
                return false;
            }
        }
        self.note_contacts();
        true
    }

    /// The flight so far as `quadlab fly --out` writes it (FORMATS §3.2
    /// with the commands `w1..w4`, by the core's writer), or None before
    /// the first controller update.
    pub fn trajectory_csv(&self) -> Option<String> {
        let rows = self.log.as_slice();
        if rows.is_empty() {
            return None;
        }
        let tr = quadlab_core::integrator::Trajectory {
            t: rows.iter().map(|r| r.t).collect(),
            x: rows.iter().map(|r| r.x).collect(),
            rotor: Vec::new(),
        };
        let w: Vec<[f64; 4]> = rows.iter().map(|r| r.w).collect();
        Some(quadlab_core::io::trajectory::write_with_rotors(&tr, &w))
    }

    /// Step-response metrics of the current run, for the scenario's steps
    /// that have begun (the window ends now while it is still open). Empty
    /// once the plan is left (the steps are no longer the scenario's).
    pub fn step_metrics(&self) -> Vec<(StepSpec, Result<StepMetrics, String>)> {
        let Some(sc) = &self.scenario else {
            return vec![];
        };
        if self.t_offset > 0.0 || (!self.follows_plan() && self.stopped().is_none()) {
            return vec![];
        }
        let now = self.t();
        let mut out = Vec::new();
        for mut spec in step_specs(sc) {
            if spec.t_step >= now {
                continue;
            }
            spec.t_end = spec.t_end.min(now);
            let Some(j) = channel_index(&spec.channel) else {
                continue;
            };
            // The recent window at full rate if it holds the step, else the
            // whole (decimated) run.
            let full = self
                .recent
                .iter()
                .next()
                .is_some_and(|s| s.t <= spec.t_step);
            let pick = |s: &Sample| {
                (s.t >= spec.t_step - 1e-9 && s.t <= spec.t_end + 1e-9)
                    .then_some((s.t, s.x[j] as f64))
            };
            let pts: Vec<(f64, f64)> = if full {
                self.recent.iter().filter_map(pick).collect()
            } else {
                self.run_record.as_slice().iter().filter_map(pick).collect()
            };
            let (t, y): (Vec<f64>, Vec<f64>) = pts.into_iter().unzip();
            let m = step_metrics(&t, &y, &spec).map_err(|e| e.to_string());
            out.push((spec, m));
        }
        out
    }

    fn note_contacts(&mut self) {
        if self.collision.is_some() {
            return;
        }
        if let Some(f) = &self.run {
            if let Some(c) = f.contacts().first() {
                self.collision = Some(Collision {
                    t: self.t_offset + c.t,
                    at: c.position,
                    what: c.to_string(),
                });
            }
        }
    }

    fn record(&mut self) {
        let row = self.row();
        let w = self.rotor();
        let out = self.output();
        let f = |x: f64| x as f32;
        let s = Sample {
            t: self.t(),
            x: row.map(f),
            w: w.map(f),
            wc: out.mix.w.map(f),
            sp: out.target.map(f),
            att_sp: out.attitude.map(f),
        };
        self.recent.push(s);
        self.run_record.push(s);
        if self.ticks.is_multiple_of(2 * self.every) {
            self.trail.push([s.x[0], s.x[1], s.x[2]]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn setup(scenario: &str, rig: Rig) -> Setup {
        Setup {
            rig,
            ..Setup::default()
        }
        .with_scenario(scenario)
        .unwrap()
    }

    #[test]
    fn every_scenario_starts_on_every_rig() {
        for name in control::scenario::names() {
            for rig in Rig::ALL {
                let mut f = Flight::new(&setup(name, rig));
                assert!(f.error.is_none(), "{name} on {}: {:?}", rig.name(), f.error);
                for _ in 0..30 {
                    f.advance(1.0 / 60.0);
                }
                assert!(f.t() > 0.2, "{name} on {}: t = {}", rig.name(), f.t());
                assert!(f.row().iter().all(|x| x.is_finite()));
            }
        }
    }

    #[test]
    fn the_flight_log_is_the_file_quadlab_fly_writes() {
        let s = setup("step-z", Rig::Free);
        let mut f = Flight::new(&s);
        while f.advance(MAX_FRAME_SIM) {}
        let sc = s.scenario.clone();
        let gains = s.gains().unwrap();
        let opts = FlyOptions {
            continue_on_collision: Some(false),
            ..Default::default()
        };
        let cli = control::fly(&s.params, &s.params, &gains, &sc, &opts).unwrap();
        assert_eq!(f.log.stride(), 1, "10 s at 500 Hz fit in the log");
        assert_eq!(f.trajectory_csv().unwrap(), cli.csv());
    }

    #[test]
    fn the_flight_log_goes_on_through_a_model_edit_and_stays_bounded() {
        let mut s = setup("manual", Rig::Free);
        let mut f = Flight::new(&s);
        f.advance(1.0);
        s.params.mass *= 1.01;
        f.set_model(&s);
        f.advance(1.0);
        let t: Vec<f64> = f.log.as_slice().iter().map(|r| r.t).collect();
        assert!(t.windows(2).all(|w| w[1] > w[0]), "times increase");
        assert!(*t.last().unwrap() > 1.9);
        while f.t() < 120.0 {
            f.advance(MAX_FRAME_SIM);
        }
        assert!(f.log.len() <= LOG_ROWS && f.log.stride() > 1);
        let csv = f.trajectory_csv().unwrap();
        assert!(csv.starts_with("t,x,y,z,vx,vy,vz,roll,pitch,yaw,p,q,r,w1,w2,w3,w4\n"));
    }

    #[test]
    fn hover_holds_and_buffers_stay_bounded() {
        let mut f = Flight::new(&setup("manual", Rig::Free));
        // Ten minutes of manual flight with centred sticks (the buffers are
        // full long before; ring.rs checks an hour of samples).
        let mut frames = 0;
        while f.t() < 600.0 && frames < 100_000 {
            f.advance(2.5);
            frames += 1;
        }
        assert!(f.t() >= 599.0, "t = {}", f.t());
        assert!(
            f.run_record.stride() > 1,
            "the whole-run record was decimated"
        );
        let row = f.row();
        assert!((row[2] - 1.0).abs() < 0.05, "z = {}", row[2]);
        assert!(f.recent.len() <= f.recent.capacity());
        assert!(f.run_record.len() <= RUN_POINTS);
        assert!(f.trail.len() <= TRAIL_POINTS);
    }

    #[test]
    fn step_z_follows_its_plan_and_finishes() {
        let mut f = Flight::new(&setup("step-z", Rig::Free));
        let mut going = true;
        for _ in 0..2000 {
            going = f.advance(1.0 / 60.0);
            if !going {
                break;
            }
        }
        assert!(!going);
        assert!(
            f.stopped().unwrap().contains("finished"),
            "{:?}",
            f.stopped()
        );
        assert!((f.row()[2] - 2.0).abs() < 0.05, "z = {}", f.row()[2]);
    }

    #[test]
    fn step_metrics_of_the_step_scenarios() {
        for (name, ch) in [("step-z", "z"), ("step-roll", "roll")] {
            let mut f = Flight::new(&setup(name, Rig::Free));
            while f.advance(0.05) {}
            let m = f.step_metrics();
            let (spec, r) = m
                .iter()
                .find(|(s, _)| s.channel == ch)
                .unwrap_or_else(|| panic!("{name}: {m:?}"));
            let r = r.as_ref().unwrap();
            assert!(
                r.rise_time.is_some_and(|t| t > 0.0 && t < 3.0),
                "{name}: {spec:?} {r:?}"
            );
            assert!(
                r.steady_state_error.abs() < 0.05 * (spec.to - spec.from).abs(),
                "{name}: {r:?}"
            );
        }
        // On the gimbal bench too.
        let mut f = Flight::new(&setup("step-pitch", Rig::Gimbal));
        while f.advance(0.05) {}
        assert!(f
            .step_metrics()
            .iter()
            .any(|(s, r)| s.channel == "pitch" && r.is_ok()));
    }

    #[test]
    fn a_model_edit_keeps_the_state_and_the_time() {
        let s = setup("hover", Rig::Free);
        let mut f = Flight::new(&s);
        for _ in 0..60 {
            f.advance(1.0 / 60.0);
        }
        let t = f.t();
        let z = f.row()[2];
        let mut s2 = s.clone();
        s2.params.mass *= 1.3;
        f.set_model(&s2);
        assert!((f.t() - t).abs() < 1e-9);
        assert!((f.row()[2] - z).abs() < 1e-9);
        for _ in 0..600 {
            f.advance(1.0 / 60.0);
        }
        assert!(
            (f.row()[2] - 1.0).abs() < 0.1,
            "the heavier vehicle still holds 1 m: {}",
            f.row()[2]
        );
    }

    #[test]
    fn manual_sticks_fly_the_vehicle() {
        let mut f = Flight::new(&setup("manual", Rig::Free));
        f.sticks.pitch = 0.5;
        for _ in 0..60 {
            f.advance(1.0 / 60.0);
        }
        let row = f.row();
        assert!(row[7] > 0.05, "pitch {}", row[7]);
        assert!(
            row[3] > 0.05,
            "a positive pitch flies towards +x: vx = {}",
            row[3]
        );
    }

    #[test]
    fn collisions_are_recorded_where_they_happen() {
        let mut f = Flight::new(&setup("manual", Rig::Free));
        f.sticks.climb = -1.0;
        for _ in 0..600 {
            if !f.advance(1.0 / 60.0) {
                break;
            }
        }
        let c = f.collision().expect("a sink into the floor collides");
        assert!(c.at[2].abs() < 0.05, "{c:?}");
        assert!(f.stopped().unwrap().contains("floor"), "{:?}", f.stopped());
    }
}
