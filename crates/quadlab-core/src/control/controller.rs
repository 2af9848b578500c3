//! The controller: its gains and limits (the controller JSON), the setpoints
//! it follows, and one update from a measured state to rotor commands.
//!
//! One update (at `rate_hz`, the commands held in between):
//! - `Position`: the cascade of [`crate::control::position`] gives the
//!   acceleration a, the attitude setpoints (φ_d, θ_d) and the thrust
//!   T = m·(g + a_z)/(cosφ·cosθ); the attitude loop of
//!   [`crate::control::attitude`] gives the moments; the mixer of
//!   [`crate::control::mixer`] the rotor speeds.
//! - `Attitude`: angles given, altitude held (the PID paper's controller).
//! - `Manual`: sticks: roll and pitch angles, a yaw rate and a climb rate,
//!   integrated into yaw and height targets (keyboard or gamepad flight).
//! - `Rotors`: open loop, the speeds clamped to [0, ω_max].
//!
//! The controller knows only its own model (`Params`): mass, g, inertia,
//! the rotor map (with `motor_imbalance` if that model has it) and ω_max.
//!
//! # The controller file
//! The defaults for the 450-class preset, rounded (`quadlab fly
//! --save-controller C.json` writes them in full for any vehicle):
//! ```json
//! {
//!   "rate_hz": 500,
//!   "attitude": {
//!     "roll":  {"kp": 80.3, "ki": 160, "kd": 17.6, "i_limit": 10.6, "max_rate": 4.22},
//!     "pitch": {"kp": 80.3, "ki": 160, "kd": 17.6, "i_limit": 10.6, "max_rate": 4.22},
//!     "yaw":   {"kp": 6.68, "ki": 3.85, "kd": 5.36, "i_limit": 2.0, "max_rate": 2.61}
//!   },
//!   "altitude": {"kp": 11.5, "ki": 8.58, "kd": 6.3, "i_limit": 3.92, "max_speed": 1,
//!                "max_accel_up": 6.87, "max_accel_down": 4.91},
//!   "position": {"kp": 7.4, "ki": 4.45, "kd": 5.06, "i_limit": 3.43, "max_speed": 1,
//!                "max_tilt": 0.611}
//! }
//! ```
//! Gains are in the units of the acceleration commanded (the moments are
//! τ = I·u, the thrust T = m·(g + a_z)/(cosφ·cosθ)): kp 1/s², ki 1/s³,
//! kd 1/s (see [`crate::control::pid`] for the law); `i_limit` bounds the
//! integral's share (rad/s² or m/s²); `max_rate` (rad/s) and `max_speed`
//! (m/s) bound the rate the proportional part asks; `max_accel_up/down`
//! (m/s²) bound the vertical acceleration asked and `max_tilt` (rad) the
//! tilt. Every key is optional: a missing one keeps the default computed
//! for the vehicle ([`ControllerConfig::for_vehicle`]). A parameters file may
//! carry the same object under a top-level `controller` key (an unknown key
//! to FORMATS §2, kept in `Params::extra`). Non-finite or negative values
//! are errors naming the key.

use super::attitude::{AttitudeController, AttitudeTarget};
use super::json_key::parse_naming_key;
use super::mixer::{Mix, Mixer};
use super::pid::Gains;
use super::position::{limit_tilt_tan, thrust_for, tilt_from_accel, PositionController};
use crate::error::{Error, Result};
use crate::json::{num, Obj};
use crate::model::params::Params;
use crate::num::MinMax;
use serde_json::{Map, Value};

/// Gains and limits of the whole controller.
#[derive(Clone, Debug, PartialEq)]
pub struct ControllerConfig {
    /// Controller rate (Hz); the commands are held between updates.
    pub rate_hz: f64,
    pub roll: Gains,
    pub pitch: Gains,
    pub yaw: Gains,
    /// Height loop; its `max_rate` is the largest climb or sink speed (m/s).
    pub altitude: Gains,
    /// Horizontal position loop; its `max_rate` is the largest speed (m/s).
    pub position: Gains,
    /// Largest upward acceleration asked (m/s²).
    pub max_accel_up: f64,
    /// Largest downward acceleration asked (m/s², > 0).
    pub max_accel_down: f64,
    /// Largest tilt asked by the position loop and by manual sticks (rad).
    pub max_tilt: f64,
}

/// The authority of a vehicle near hover: the largest angular accelerations
/// (rad/s²) about x, y, z from rotor speeds moving symmetrically about hover
/// within [0, ω_max], and the largest vertical acceleration (m/s²).
pub fn authority(p: &Params) -> ([f64; 3], f64) {
    let m = crate::model::rotor::map_matrix(p);
    let k_sum: f64 = m[0].iter().sum();
    let u_max = p.max_speed().powi(2);
    let u_h = p.mass * p.g / k_sum;
    let du = (u_max - u_h).fmin(u_h).fmax(0.0);
    let alpha: [f64; 3] =
        std::array::from_fn(|j| m[j + 1].iter().map(|x| x.abs()).sum::<f64>() * du / p.inertia[j]);
    let a_up = k_sum * u_max / p.mass - p.g;
    (alpha, a_up)
}

impl ControllerConfig {
    /// Defaults computed for a vehicle: bandwidths from its authority.
    ///
    /// Every loop's poles are placed with [`Gains::placed`] at
    /// (s + a)·(s² + 2ζω·s + ω²), a = 0.2·ω:
    /// - roll/pitch: ω_att = clamp(0.9·√α, 3, 20) rad/s, α the smaller of the
    ///   roll and pitch authorities of [`authority`] (450-class preset:
    ///   α ≈ 106 rad/s², ω_att ≈ 9.3 rad/s; testbench-1200: α ≈ 88,
    ///   ω_att ≈ 8.5), ζ = 0.85; the rate limit keeps kd·max_rate within 0.7·α;
    /// - yaw: ω = clamp(0.6·√α_z, 1, ω_att/2), ζ = 0.9, rate limit likewise;
    /// - height: ω_z = min(3.5, ω_att/2.5), ζ = 0.8, climb rate 1 m/s;
    /// - position: ω_xy = min(3, ω_att/3.3) (a third of the attitude loop's
    ///   bandwidth: the cascade needs its inner loop faster), ζ = 0.8, speed
    ///   1 m/s.
    ///
    /// Limits: max_tilt = min(35°, acos(1.2·m·g/T_max)), max_accel_up =
    /// 0.7·(T_max/m − g), max_accel_down = g/2, speeds 1 m/s.
    pub fn for_vehicle(p: &Params) -> ControllerConfig {
        let (alpha, a_up) = authority(p);
        let a_rp = alpha[0].fmin(alpha[1]).fmax(1e-6);
        let w_att = (0.9 * a_rp.sqrt()).clamp(3.0, 20.0);
        let mut rp = Gains::placed(w_att, 0.85, 0.2 * w_att, 0.0, 0.1 * a_rp);
        rp.max_rate = (0.7 * a_rp / rp.kd).clamp(1.0, 8.0);
        let a_y = alpha[2].fmax(1e-6);
        let w_yaw = (0.6 * a_y.sqrt()).clamp(1.0, (0.5 * w_att).fmax(1.0));
        let mut yaw = Gains::placed(w_yaw, 0.9, 0.2 * w_yaw, 0.0, 0.1 * a_y);
        yaw.max_rate = (0.7 * a_y / yaw.kd).clamp(0.5, 4.0);
        let w_z = (w_att / 2.5).fmin(3.5);
        let altitude = Gains::placed(w_z, 0.8, 0.2 * w_z, 1.0, 0.4 * p.g);
        let w_xy = (w_att / 3.3).fmin(3.0);
        let t_max = (a_up + p.g).fmax(0.0) * p.mass;
        let max_tilt = if t_max > 1.2 * p.mass * p.g {
            (1.2 * p.mass * p.g / t_max).acos().fmin(35f64.to_radians())
        } else {
            10f64.to_radians()
        };
        let position = Gains::placed(w_xy, 0.8, 0.2 * w_xy, 1.0, 0.5 * p.g * max_tilt.tan());
        ControllerConfig {
            rate_hz: 500.0,
            roll: rp,
            pitch: rp,
            yaw,
            altitude,
            position,
            max_accel_up: (0.7 * a_up).fmax(0.1),
            max_accel_down: 0.5 * p.g,
            max_tilt,
        }
    }

    /// The defaults for the vehicle with the parameters file's own
    /// `controller` object (if any) laid over them.
    pub fn for_params(p: &Params) -> Result<ControllerConfig> {
        let base = ControllerConfig::for_vehicle(p);
        match p.extra.get("controller") {
            None => Ok(base),
            Some(v) => {
                let src = format!(
                    "{}: key 'controller'",
                    p.name.as_deref().unwrap_or("parameters")
                );
                ControllerConfig::from_value(v, &src, &base)
            }
        }
    }

    /// Read a controller file over `base` (keys absent keep base's values).
    pub fn from_json_str(
        text: &str,
        source: &str,
        base: &ControllerConfig,
    ) -> Result<ControllerConfig> {
        let v = parse_naming_key(text, source)?;
        ControllerConfig::from_value(&v, source, base)
    }

    /// Read a controller object over `base`.
    pub fn from_value(
        v: &Value,
        source: &str,
        base: &ControllerConfig,
    ) -> Result<ControllerConfig> {
        let o = Obj::new(v, source, "")?;
        o.only(&[
            "rate_hz",
            "attitude",
            "altitude",
            "position",
            "description",
            "name",
        ])?;
        let mut c = base.clone();
        if let Some(x) = o.opt_f64("rate_hz")? {
            c.rate_hz = x;
        }
        if let Some(a) = o.map.get("attitude") {
            let ao = Obj::new(a, source, "attitude")?;
            ao.only(&["roll", "pitch", "yaw"])?;
            for (name, g) in [
                ("roll", &mut c.roll),
                ("pitch", &mut c.pitch),
                ("yaw", &mut c.yaw),
            ] {
                if let Some(gv) = ao.map.get(name) {
                    let go = Obj::new(gv, source, &ao.key_path(name))?;
                    read_gains(&go, g, "max_rate", &[])?;
                }
            }
        }
        if let Some(a) = o.map.get("altitude") {
            let go = Obj::new(a, source, "altitude")?;
            read_gains(
                &go,
                &mut c.altitude,
                "max_speed",
                &["max_accel_up", "max_accel_down"],
            )?;
            if let Some(x) = go.opt_f64("max_accel_up")? {
                c.max_accel_up = x;
            }
            if let Some(x) = go.opt_f64("max_accel_down")? {
                c.max_accel_down = x;
            }
        }
        if let Some(a) = o.map.get("position") {
            let go = Obj::new(a, source, "position")?;
            read_gains(&go, &mut c.position, "max_speed", &["max_tilt"])?;
            if let Some(x) = go.opt_f64("max_tilt")? {
                c.max_tilt = x;
            }
        }
        c.validate_in(source)?;
        Ok(c)
    }

    /// Check every value; the error names the key (source "controller").
    pub fn validate(&self) -> Result<()> {
        self.validate_in("controller")
    }

    /// Check every value; the error names `source` and the key.
    pub fn validate_in(&self, source: &str) -> Result<()> {
        let bad = |key: &str, what: &str, v: f64| {
            Err(Error::key(
                source,
                key,
                format!("must be {what}, found {v}"),
            ))
        };
        if !(self.rate_hz.is_finite() && (20.0..=20000.0).contains(&self.rate_hz)) {
            return bad("rate_hz", "in [20, 20000] Hz", self.rate_hz);
        }
        let loops: [(&str, &Gains, &str); 5] = [
            ("attitude.roll", &self.roll, "max_rate"),
            ("attitude.pitch", &self.pitch, "max_rate"),
            ("attitude.yaw", &self.yaw, "max_rate"),
            ("altitude", &self.altitude, "max_speed"),
            ("position", &self.position, "max_speed"),
        ];
        for (path, g, rate_key) in loops {
            for (k, v) in g.entries() {
                let key = if k == "max_rate" { rate_key } else { k };
                let full = format!("{path}.{key}");
                if k == "max_rate" {
                    if !(v.is_finite() && v > 0.0) {
                        return bad(&full, "finite and > 0", v);
                    }
                } else if !(v.is_finite() && v >= 0.0) {
                    return bad(&full, "finite and >= 0", v);
                }
            }
            if g.kp == 0.0 && g.kd == 0.0 {
                return bad(
                    &format!("{path}.kp"),
                    "> 0 when kd is 0 (the loop would do nothing)",
                    g.kp,
                );
            }
        }
        if !(self.max_accel_up.is_finite() && self.max_accel_up > 0.0) {
            return bad("altitude.max_accel_up", "finite and > 0", self.max_accel_up);
        }
        if !(self.max_accel_down.is_finite() && self.max_accel_down > 0.0) {
            return bad(
                "altitude.max_accel_down",
                "finite and > 0",
                self.max_accel_down,
            );
        }
        if !(self.max_tilt.is_finite() && self.max_tilt > 0.0 && self.max_tilt < 1.4) {
            return bad("position.max_tilt", "in (0, 1.4) rad", self.max_tilt);
        }
        Ok(())
    }

    /// The controller file (round-trips through [`ControllerConfig::from_value`]).
    pub fn to_value(&self) -> Value {
        let gains = |g: &Gains, rate_key: &str| {
            let mut m = Map::new();
            for (k, v) in g.entries() {
                m.insert(
                    if k == "max_rate" {
                        rate_key.to_string()
                    } else {
                        k.to_string()
                    },
                    num(v),
                );
            }
            m
        };
        let mut att = Map::new();
        att.insert("roll".into(), Value::Object(gains(&self.roll, "max_rate")));
        att.insert(
            "pitch".into(),
            Value::Object(gains(&self.pitch, "max_rate")),
        );
        att.insert("yaw".into(), Value::Object(gains(&self.yaw, "max_rate")));
        let mut alt = gains(&self.altitude, "max_speed");
        alt.insert("max_accel_up".into(), num(self.max_accel_up));
        alt.insert("max_accel_down".into(), num(self.max_accel_down));
        let mut pos = gains(&self.position, "max_speed");
        pos.insert("max_tilt".into(), num(self.max_tilt));
        let mut m = Map::new();
        m.insert("rate_hz".into(), num(self.rate_hz));
        m.insert("attitude".into(), Value::Object(att));
        m.insert("altitude".into(), Value::Object(alt));
        m.insert("position".into(), Value::Object(pos));
        Value::Object(m)
    }

    /// The controller period (s).
    pub fn dt(&self) -> f64 {
        1.0 / self.rate_hz
    }
}

fn read_gains(o: &Obj, g: &mut Gains, rate_key: &str, more: &[&str]) -> Result<()> {
    let mut allowed = vec!["kp", "ki", "kd", "i_limit", rate_key];
    allowed.extend_from_slice(more);
    o.only(&allowed)?;
    let fields: [(&str, &mut f64); 5] = [
        ("kp", &mut g.kp),
        ("ki", &mut g.ki),
        ("kd", &mut g.kd),
        ("i_limit", &mut g.i_limit),
        (rate_key, &mut g.max_rate),
    ];
    for (k, f) in fields {
        if let Some(x) = o.opt_f64(k)? {
            *f = x;
        }
    }
    Ok(())
}

/// What the controller follows.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Setpoint {
    /// Hold a position (m) and a heading (rad): the full cascade.
    Position { pos: [f64; 3], yaw: f64 },
    /// Attitude angles (rad) with the height held (m).
    Attitude {
        roll: f64,
        pitch: f64,
        yaw: f64,
        z: f64,
    },
    /// Sticks: roll and pitch (rad, limited to max_tilt), yaw rate (rad/s)
    /// and climb rate (m/s), integrated into heading and height targets.
    Manual {
        roll: f64,
        pitch: f64,
        yaw_rate: f64,
        climb_rate: f64,
    },
    /// Open-loop rotor speeds (rad/s), clamped to [0, ω_max].
    Rotors { w: [f64; 4] },
}

impl Setpoint {
    /// The mode's name as scenario files write it.
    pub fn mode(&self) -> &'static str {
        match self {
            Setpoint::Position { .. } => "position",
            Setpoint::Attitude { .. } => "attitude",
            Setpoint::Manual { .. } => "manual",
            Setpoint::Rotors { .. } => "rotors",
        }
    }
}

/// One update's result.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ControlOutput {
    /// What the mixer made of the request: the rotor commands `mix.w`.
    pub mix: Mix,
    /// The attitude setpoint (φ_d, θ_d, ψ_d) followed (rad).
    pub attitude: [f64; 3],
    /// The acceleration asked of the cascade (m/s², zero in open loop).
    pub accel: [f64; 3],
    /// The position target (x, y, z) where one applies (the manual height
    /// target in manual mode; NaN where there is none).
    pub target: [f64; 3],
}

impl ControlOutput {
    /// The rotor speed commands (rad/s).
    pub fn w(&self) -> [f64; 4] {
        self.mix.w
    }
}

/// A running controller: configuration, model and loop states.
#[derive(Clone, Debug)]
pub struct Controller {
    config: ControllerConfig,
    mass: f64,
    g: f64,
    inertia: [f64; 3],
    mixer: Mixer,
    att: AttitudeController,
    pos: PositionController,
    manual: Option<(f64, f64)>,
    last: Option<ControlOutput>,
    hold_z: bool,
    hold_xy: bool,
    /// tan(max_tilt) of the configuration (set with it).
    tan_max_tilt: f64,
}

impl Controller {
    /// A controller for the model `model` with `config` (validated).
    pub fn new(model: &Params, config: &ControllerConfig) -> Result<Controller> {
        config.validate()?;
        Ok(Controller {
            config: config.clone(),
            mass: model.mass,
            g: model.g,
            inertia: model.inertia,
            mixer: Mixer::new(model)?,
            att: AttitudeController::default(),
            pos: PositionController::default(),
            manual: None,
            last: None,
            hold_z: false,
            hold_xy: false,
            tan_max_tilt: config.max_tilt.tan(),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &ControllerConfig {
        &self.config
    }

    /// Change gains and limits while running (the loop states are kept; the
    /// rate, which the flight loop owns, is not changed here).
    pub fn set_config(&mut self, config: &ControllerConfig) -> Result<()> {
        config.validate()?;
        let rate = self.config.rate_hz;
        self.config = config.clone();
        self.tan_max_tilt = config.max_tilt.tan();
        self.config.rate_hz = rate;
        Ok(())
    }

    /// The mixer (the controller's model of the rotors).
    pub fn mixer(&self) -> &Mixer {
        &self.mixer
    }

    /// The controller period (s).
    pub fn dt(&self) -> f64 {
        self.config.dt()
    }

    /// Rotor speeds that hover level in the controller's model (rad/s).
    pub fn hover_speeds(&self) -> [f64; 4] {
        self.mixer.mix([self.mass * self.g, 0.0, 0.0, 0.0]).w
    }

    /// The last output, if any.
    pub fn last(&self) -> Option<&ControlOutput> {
        self.last.as_ref()
    }

    /// Forget integrals and targets.
    pub fn reset(&mut self) {
        self.att.reset();
        self.pos.reset();
        self.manual = None;
        self.last = None;
        self.hold_z = false;
        self.hold_xy = false;
    }

    /// One update from the measured state `x` = (x, y, z, vx, vy, vz, roll,
    /// pitch, yaw, p, q, r) (a trajectory row without t).
    pub fn update(&mut self, sp: &Setpoint, x: &[f64; 12]) -> ControlOutput {
        let dt = self.dt();
        let c = self.config.clone();
        let angles = [x[6], x[7], x[8]];
        let rates = [x[9], x[10], x[11]];
        let last_mix = self.last.map(|o| o.mix).unwrap_or_default();
        let hold_att = [
            last_mix.rp_scale < 1.0 && self.last.is_some(),
            last_mix.rp_scale < 1.0 && self.last.is_some(),
            last_mix.yaw_scale < 1.0 && self.last.is_some(),
        ];
        if !matches!(sp, Setpoint::Manual { .. }) {
            self.manual = None;
        }
        let nan3 = [f64::NAN; 3];
        let (target_att, accel, target) = match *sp {
            Setpoint::Rotors { w } => {
                let wm = self.mixer.w_max();
                let w = w.map(|v| if v.is_finite() { v.clamp(0.0, wm) } else { 0.0 });
                let mix = Mix {
                    w,
                    requested: self.mixer.wrench(w),
                    achieved: self.mixer.wrench(w),
                    rp_scale: 1.0,
                    yaw_scale: 1.0,
                    thrust_limited: false,
                };
                let out = ControlOutput {
                    mix,
                    attitude: angles,
                    accel: [0.0; 3],
                    target: nan3,
                };
                self.last = Some(out);
                return out;
            }
            Setpoint::Position { pos, yaw } => {
                let az = self.vertical(&c, pos[2], x, 0.0, dt);
                let a_xy = self.pos.horizontal(
                    &c.position,
                    [pos[0], pos[1]],
                    [x[0], x[1]],
                    [x[3], x[4]],
                    dt,
                    self.hold_xy || last_mix.rp_scale < 1.0,
                );
                let (a_xy, cut) = limit_tilt_tan(a_xy, self.g + az, self.tan_max_tilt);
                self.hold_xy = cut;
                let a = [a_xy[0], a_xy[1], az];
                let (roll, pitch) = tilt_from_accel(a, yaw, self.g);
                (
                    AttitudeTarget {
                        angles: [roll, pitch, yaw],
                        yaw_rate: 0.0,
                    },
                    a,
                    pos,
                )
            }
            Setpoint::Attitude {
                roll,
                pitch,
                yaw,
                z,
            } => {
                let az = self.vertical(&c, z, x, 0.0, dt);
                let lim = c.max_tilt.fmax(1e-3);
                let t = AttitudeTarget {
                    angles: [
                        sane(roll).clamp(-lim, lim),
                        sane(pitch).clamp(-lim, lim),
                        sane(yaw),
                    ],
                    yaw_rate: 0.0,
                };
                (t, [0.0, 0.0, az], [f64::NAN, f64::NAN, z])
            }
            Setpoint::Manual {
                roll,
                pitch,
                yaw_rate,
                climb_rate,
            } => {
                let yr = sane(yaw_rate).clamp(-c.yaw.max_rate, c.yaw.max_rate);
                let vz = sane(climb_rate).clamp(-c.altitude.max_rate, c.altitude.max_rate);
                let (mut yaw_t, mut z_t) = self.manual.unwrap_or((x[8], x[2]));
                yaw_t += yr * dt;
                z_t = (z_t + vz * dt).clamp(x[2] - 0.5, x[2] + 0.5);
                self.manual = Some((yaw_t, z_t));
                let az = self.vertical(&c, z_t, x, vz, dt);
                let lim = c.max_tilt.fmax(1e-3);
                let t = AttitudeTarget {
                    angles: [
                        sane(roll).clamp(-lim, lim),
                        sane(pitch).clamp(-lim, lim),
                        yaw_t,
                    ],
                    yaw_rate: yr,
                };
                (t, [0.0, 0.0, az], [f64::NAN, f64::NAN, z_t])
            }
        };
        let thrust = thrust_for(self.mass, self.g, accel[2], angles[0], angles[1]);
        let gains = [c.roll, c.pitch, c.yaw];
        let tau = self.att.torques(
            &gains,
            self.inertia,
            &target_att,
            angles,
            rates,
            dt,
            hold_att,
        );
        let mix = self.mixer.mix([thrust, tau[0], tau[1], tau[2]]);
        let out = ControlOutput {
            mix,
            attitude: target_att.angles,
            accel,
            target,
        };
        self.last = Some(out);
        out
    }

    /// The height loop's acceleration, limited; sets the height hold flag.
    fn vertical(
        &mut self,
        c: &ControllerConfig,
        z_d: f64,
        x: &[f64; 12],
        vz_ff: f64,
        dt: f64,
    ) -> f64 {
        let last_thrust_cut = self.last.map(|o| o.mix.thrust_limited).unwrap_or(false);
        let az = self.pos.vertical(
            &c.altitude,
            sane(z_d),
            x[2],
            x[5],
            vz_ff,
            dt,
            self.hold_z || last_thrust_cut,
        );
        let lim = az.clamp(-c.max_accel_down, c.max_accel_up);
        self.hold_z = lim != az;
        lim
    }
}

/// A non-finite setpoint value becomes 0 (never NaN into the loops).
fn sane(v: f64) -> f64 {
    if v.is_finite() {
        v
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn defaults_differ_per_vehicle_and_round_trip() {
        let a = ControllerConfig::for_vehicle(&Params::preset("luukkonen-450").unwrap());
        let b = ControllerConfig::for_vehicle(&Params::preset("testbench-1200").unwrap());
        a.validate().unwrap();
        b.validate().unwrap();
        assert_ne!(a, b);
        assert!(
            a.yaw.kp > b.yaw.kp,
            "the 1.2 kg vehicle has less yaw authority per inertia"
        );
        let back = ControllerConfig::from_value(&a.to_value(), "c.json", &b).unwrap();
        assert_eq!(back, a);
    }

    #[test]
    fn partial_files_keep_defaults_and_bad_values_name_the_key() {
        let p = Params::preset("luukkonen-450").unwrap();
        let base = ControllerConfig::for_vehicle(&p);
        let c =
            ControllerConfig::from_json_str(r#"{"attitude":{"roll":{"kp":50}}}"#, "c.json", &base)
                .unwrap();
        assert_eq!(c.roll.kp, 50.0);
        assert_eq!(c.pitch, base.pitch);
        let cases = [
            (
                r#"{"attitude":{"roll":{"kp":-1}}}"#,
                "c.json: key 'attitude.roll.kp': must be finite and >= 0",
            ),
            (
                r#"{"attitude":{"yaw":{"kd":"x"}}}"#,
                "c.json: key 'attitude.yaw.kd': expected a finite number",
            ),
            (
                r#"{"position":{"max_speed":0}}"#,
                "c.json: key 'position.max_speed': must be finite and > 0",
            ),
            (r#"{"position":{"max_tilt":2}}"#, "key 'position.max_tilt'"),
            (
                r#"{"altitude":{"gain":1}}"#,
                "key 'altitude.gain': unknown key",
            ),
            (
                r#"{"attitude":{"rol":{}}}"#,
                "key 'attitude.rol': unknown key",
            ),
            (
                r#"{"rate_hz":1e999}"#,
                "key 'rate_hz': invalid JSON: number out of range",
            ),
            (r#"{"rate_hz":5}"#, "key 'rate_hz'"),
            (r#"[1]"#, "c.json: expected a JSON object"),
        ];
        for (text, want) in cases {
            let e = ControllerConfig::from_json_str(text, "c.json", &base)
                .unwrap_err()
                .to_string();
            assert!(e.contains(want), "{e} / {want}");
        }
        let mut bad = base.clone();
        bad.yaw.ki = f64::NAN;
        let e = bad.validate().unwrap_err().to_string();
        assert!(
            e.contains("key 'attitude.yaw.ki'") && e.contains("NaN"),
            "{e}"
        );
        assert!(Controller::new(&p, &bad).is_err());
    }

    #[test]
    fn preset_controller_object_is_laid_over_the_defaults() {
        let mut p = Params::preset("luukkonen-450").unwrap();
        p.extra.insert(
            "controller".into(),
            serde_json::json!({"position": {"max_speed": 0.5}}),
        );
        let c = ControllerConfig::for_params(&p).unwrap();
        assert_eq!(c.position.max_rate, 0.5);
        p.extra.insert(
            "controller".into(),
            serde_json::json!({"position": {"max_speed": -0.5}}),
        );
        let e = ControllerConfig::for_params(&p).unwrap_err().to_string();
        assert!(
            e.contains("key 'controller'") && e.contains("position.max_speed"),
            "{e}"
        );
    }

    #[test]
    fn at_hover_the_commands_are_the_hover_speeds() {
        let p = Params::preset("luukkonen-450").unwrap();
        let mut c = Controller::new(&p, &ControllerConfig::for_vehicle(&p)).unwrap();
        let mut x = [0.0; 12];
        x[2] = 1.0;
        let out = c.update(
            &Setpoint::Position {
                pos: [0.0, 0.0, 1.0],
                yaw: 0.0,
            },
            &x,
        );
        for w in out.w() {
            assert!((w - p.hover_speed()).abs() < 1e-9 * w, "{w}");
        }
        // Below the target: more thrust; east of it: pitch back (negative).
        x[0] = 0.5;
        x[2] = 0.8;
        let out = c.update(
            &Setpoint::Position {
                pos: [0.0, 0.0, 1.0],
                yaw: 0.0,
            },
            &x,
        );
        assert!(out.mix.requested[0] > p.mass * p.g);
        assert!(out.attitude[1] < 0.0 && out.mix.requested[2] < 0.0);
        // Open loop: clamped speeds, passed through.
        let out = c.update(
            &Setpoint::Rotors {
                w: [-1.0, 100.0, f64::NAN, 1e9],
            },
            &x,
        );
        assert_eq!(out.w(), [0.0, 100.0, 0.0, p.max_speed()]);
    }
}
