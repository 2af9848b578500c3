//! The flight the page shows: the simulator driven by the scenario, with
//! bounded buffers of what happened (plots, trail) and the first collision.

use super::lab::Setup;
use super::ring::{Decimated, Ring};
use quadlab_core::integrator::simulate::{SimOptions, Simulator};
use quadlab_core::model::{Command, Model};
use quadlab_core::Rig;
use serde_json::{Map, Value};

/// Control and recording period (s).
pub const PERIOD: f64 = 0.01;
/// Seconds of the recent plot window.
pub const WINDOW_S: f64 = 30.0;
/// Points of the whole-run record.
pub const RUN_POINTS: usize = 4000;
/// Points of the trail (one per 2 periods).
pub const TRAIL_POINTS: usize = 3000;

/// One recorded instant (f32: it is for drawing).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sample {
    pub t: f64,
    /// x, y, z, vx, vy, vz, roll, pitch, yaw, p, q, r
    pub x: [f32; 12],
    /// Actual rotor speeds (rad/s).
    pub w: [f32; 4],
    /// Setpoint x, y, z, yaw (NaN where none).
    pub sp: [f32; 4],
}

/// Where and when the vehicle first touched the room or an obstacle.
#[derive(Clone, Debug, PartialEq)]
pub struct Collision {
    pub t: f64,
    pub at: [f64; 3],
    pub what: String,
}

/// Check a controller object (the form of `--controller C.json`).
pub fn validate_controller(v: &Value) -> Result<Map<String, Value>, String> {
    match v {
        Value::Object(m) => {
            for (k, x) in m {
                if !x.is_number() && !x.is_array() && !x.is_object() {
                    return Err(format!("key '{k}': expected numbers"));
                }
            }
            Ok(m.clone())
        }
        _ => Err("expected a JSON object".into()),
    }
}

/// A running flight.
pub struct Flight {
    sim: Simulator,
    cmd: Command,
    row: [f64; 12],
    rotor: [f64; 4],
    /// The simulated time asked for so far (s).
    target: f64,
    pub recent: Ring<Sample>,
    pub run: Decimated<Sample>,
    pub trail: Ring<[f32; 3]>,
    collision: Option<Collision>,
    tick: u64,
}

impl Flight {
    /// Start the setup's scenario.
    pub fn new(setup: &Setup) -> Flight {
        let model = Model::new(&setup.params, setup.rig);
        let w = setup.params.hover_speed();
        let cmd = Command { w: [w; 4], m: [0.0; 3] };
        let mut state = [0.0; quadlab_core::model::dynamics::NX];
        state[6] = 1.0; // unit quaternion
        if setup.rig == Rig::Free {
            state[2] = 1.0;
        }
        for i in 0..4 {
            state[13 + i] = w;
        }
        let sim = Simulator::new(model, state, SimOptions::default());
        let row = sim.row(None);
        let rotor = sim.rotor(&cmd);
        let mut f = Flight {
            sim,
            cmd,
            row,
            rotor,
            target: 0.0,
            recent: Ring::new((WINDOW_S / PERIOD) as usize),
            run: Decimated::new(RUN_POINTS),
            trail: Ring::new(TRAIL_POINTS),
            collision: None,
            tick: 0,
        };
        f.record();
        f
    }

    /// Rebuild the model from the setup and keep the state.
    pub fn set_model(&mut self, setup: &Setup) {
        self.sim.model = Model::new(&setup.params, setup.rig);
    }

    /// Simulated time (s).
    pub fn t(&self) -> f64 {
        self.sim.t
    }

    /// The trajectory row now.
    pub fn row(&self) -> &[f64; 12] {
        &self.row
    }

    /// The actual rotor speeds now.
    pub fn rotor(&self) -> [f64; 4] {
        self.rotor
    }

    /// The model flown.
    pub fn model(&self) -> &Model {
        &self.sim.model
    }

    /// The first collision, if any.
    pub fn collision(&self) -> Option<&Collision> {
        self.collision.as_ref()
    }

    /// Advance `dt` simulated seconds.
    pub fn advance(&mut self, dt: f64) -> Result<(), String> {
        self.target += dt;
        while self.target - self.sim.t >= PERIOD * (1.0 - 1e-6) {
            self.sim.advance(&self.cmd, PERIOD)?;
            self.row = self.sim.row(Some(&self.row));
            self.rotor = self.sim.rotor(&self.cmd);
            self.record();
        }
        Ok(())
    }

    fn record(&mut self) {
        let mut x = [0f32; 12];
        for (d, s) in x.iter_mut().zip(self.row.iter()) {
            *d = *s as f32;
        }
        let s = Sample {
            t: self.sim.t,
            x,
            w: self.rotor.map(|w| w as f32),
            sp: [f32::NAN; 4],
        };
        self.recent.push(s);
        self.run.push(s);
        if self.tick % 2 == 0 {
            self.trail.push([x[0], x[1], x[2]]);
        }
        self.tick += 1;
    }
}
