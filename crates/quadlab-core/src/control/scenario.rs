//! Scenarios: what a flight does, as data (`scenarios/*.json`, built in by
//! name, or a user's file).
//!
//! ```json
//! {
//!   "name": "step-z",
//!   "description": "...",
//!   "duration": 10,
//!   "init": {"z": 1},
//!   "room": false,
//!   "continue_on_collision": false,
//!   "wind": [0, 0.3, 0],
//!   "setpoints": [
//!     {"t": 0, "x": 0, "y": 0, "z": 1, "yaw": 0},
//!     {"t": 1, "z": 2}
//!   ]
//! }
//! ```
//! - `duration` (s, required): the flight's length (for `waypoints`, the
//!   time allowed to finish the tour).
//! - `init`: the initial state, any subset of the trajectory columns (and
//!   `w1..w4` with `motor_lag`); default: at rest, level, at (0, 0, 1).
//! - `room`: `true` (default: the VRML room of [`crate::control::room`]),
//!   `false` (open space), or an object `{"min", "max", "obstacles"}`.
//! - `continue_on_collision`: record contacts and fly on (default: stop at
//!   the first contact).
//! - `wind`: a constant force (N, inertial) added to the plant, unknown to
//!   the controller.
//! - exactly one of
//!   - `setpoints`: entries held from their `t` (s, increasing) to the next
//!     one. `mode` is `position` (default; keys `x, y, z, yaw`), `attitude`
//!     (`roll, pitch, yaw, z`: angles with the height held), `manual`
//!     (`roll, pitch, yaw_rate, climb_rate`), or `rotors` (`w`: four speeds
//!     in rad/s, or `w_rel`: four factors of the controller model's hover
//!     speeds; open loop). Position, yaw and height not given keep their
//!     last value (at first the initial state's); roll, pitch and the rates
//!     default to 0.
//!   - `waypoints`: `[{"x", "y", "z", "yaw", "hold"}]` flown in order (keys
//!     not given keep the previous waypoint's); the next one is taken once
//!     the body centre is within `tolerance` (m, default 0.1) of this one
//!     and `hold` seconds (default 0) have passed there. The flight ends
//!     when the last is reached and held.
//!
//! Every error names the file and the key (`s.json: key 'setpoints[1].z': ...`).

use super::controller::Setpoint;
use super::json_key::parse_naming_key;
use super::metrics::StepSpec;
use super::room::Room;
use crate::error::{Error, Result};
use crate::integrator::{Init, INIT_KEYS};
use crate::io::json::Obj;
use serde_json::Value;

/// The built-in scenarios: (name, JSON text).
pub const BUILTIN: [(&str, &str); 6] = [
    ("hover", include_str!("../../scenarios/hover.json")),
    ("step-z", include_str!("../../scenarios/step-z.json")),
    ("step-xy", include_str!("../../scenarios/step-xy.json")),
    (
        "vrml-sequence",
        include_str!("../../scenarios/vrml-sequence.json"),
    ),
    ("room-tour", include_str!("../../scenarios/room-tour.json")),
    ("manual", include_str!("../../scenarios/manual.json")),
];

/// Names of the built-in scenarios.
pub fn names() -> Vec<&'static str> {
    BUILTIN.iter().map(|(n, _)| *n).collect()
}

/// One entry of a schedule.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Target {
    /// A setpoint as it is.
    Fixed(Setpoint),
    /// Open-loop rotor speeds as factors of the controller model's hover speeds.
    RotorsRelative([f64; 4]),
}

impl Target {
    /// The setpoint, with relative rotor speeds resolved against `hover`.
    pub fn resolve(&self, hover: [f64; 4]) -> Setpoint {
        match *self {
            Target::Fixed(sp) => sp,
            Target::RotorsRelative(f) => Setpoint::Rotors {
                w: std::array::from_fn(|i| f[i] * hover[i]),
            },
        }
    }
}

/// A waypoint of a tour.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Waypoint {
    pub pos: [f64; 3],
    pub yaw: f64,
    /// Time to stay within tolerance before going on (s).
    pub hold: f64,
}

/// What the flight follows.
#[derive(Clone, Debug, PartialEq)]
pub enum Plan {
    /// Targets held from their times (s, increasing, the first at 0).
    Schedule(Vec<(f64, Target)>),
    /// Waypoints flown in order.
    Waypoints {
        points: Vec<Waypoint>,
        tolerance: f64,
    },
}

/// A scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    pub name: String,
    pub description: String,
    /// s
    pub duration: f64,
    pub init: Init,
    /// The room, or `None` for open space.
    pub room: Option<Room>,
    pub continue_on_collision: bool,
    /// A constant force added to the plant (N).
    pub wind: Option<[f64; 3]>,
    pub plan: Plan,
}

/// The longest scenario accepted (s).
pub const MAX_DURATION: f64 = 3600.0;

impl Scenario {
    /// A built-in scenario by name; the error lists the names.
    pub fn builtin(name: &str) -> Result<Scenario> {
        match BUILTIN.iter().find(|(n, _)| *n == name) {
            Some((n, text)) => Scenario::from_json_str(text, &format!("scenario {n}")),
            None => Err(Error::msg(format!(
                "unknown scenario '{name}' (built-in scenarios: {})",
                names().join(", ")
            ))),
        }
    }

    /// Hold `pos` at heading 0 for `duration` seconds, starting there at rest
    /// (in the room if `room`).
    pub fn hold(pos: [f64; 3], duration: f64, room: bool) -> Scenario {
        let mut init = Init::default();
        init.set("x", pos[0]);
        init.set("y", pos[1]);
        init.set("z", pos[2]);
        Scenario {
            name: "hold".into(),
            description: format!("hold ({}, {}, {}) m", pos[0], pos[1], pos[2]),
            duration,
            init,
            room: room.then(Room::vrml),
            continue_on_collision: false,
            wind: None,
            plan: Plan::Schedule(vec![(
                0.0,
                Target::Fixed(Setpoint::Position { pos, yaw: 0.0 }),
            )]),
        }
    }

    /// Read a scenario file's text.
    pub fn from_json_str(text: &str, source: &str) -> Result<Scenario> {
        let v = parse_naming_key(text, source)?;
        Scenario::from_value(&v, source)
    }

    /// Read a scenario from JSON.
    pub fn from_value(v: &Value, source: &str) -> Result<Scenario> {
        let o = Obj::new(v, source, "")?;
        o.only(&[
            "name",
            "description",
            "duration",
            "init",
            "room",
            "continue_on_collision",
            "wind",
            "setpoints",
            "waypoints",
            "tolerance",
        ])?;
        let name = o.opt_str("name")?.unwrap_or(source).to_string();
        let description = o.opt_str("description")?.unwrap_or("").to_string();
        let duration = o.f64_where("duration", &format!("in (0, {MAX_DURATION}] s"), |d| {
            d > 0.0 && d <= MAX_DURATION
        })?;
        let mut init = Init::default();
        init.set("z", 1.0);
        if let Some(iv) = o.map.get("init") {
            let io = Obj::new(iv, source, "init")?;
            io.only(&INIT_KEYS)?;
            for k in INIT_KEYS {
                if let Some(x) = io.opt_f64(k)? {
                    if k.starts_with('w') && x < 0.0 {
                        return Err(io.err(k, format!("rotor speed must be >= 0, found {x}")));
                    }
                    init.set(k, x);
                }
            }
        }
        let room = match o.map.get("room") {
            None | Some(Value::Bool(true)) => Some(Room::vrml()),
            Some(Value::Bool(false)) => None,
            Some(rv @ Value::Object(_)) => Some(Room::from_obj(&Obj::new(rv, source, "room")?)?),
            Some(other) => {
                return Err(o.err(
                    "room",
                    format!("expected true, false or an object, found {other}"),
                ))
            }
        };
        let continue_on_collision = match o.map.get("continue_on_collision") {
            None => false,
            Some(Value::Bool(b)) => *b,
            Some(other) => {
                return Err(o.err(
                    "continue_on_collision",
                    format!("expected true or false, found {other}"),
                ))
            }
        };
        let wind = match o.map.get("wind") {
            None => None,
            Some(_) => Some(o.vec3_where("wind", "finite", |_| true)?),
        };
        let start = [
            init.get("x").unwrap_or(0.0),
            init.get("y").unwrap_or(0.0),
            init.get("z").unwrap_or(0.0),
        ];
        let start_yaw = init.get("yaw").unwrap_or(0.0);
        let plan = match (o.map.get("setpoints"), o.map.get("waypoints")) {
            (Some(_), Some(_)) => {
                return Err(o.err(
                    "waypoints",
                    "give either 'setpoints' or 'waypoints', not both",
                ))
            }
            (None, None) => {
                return Err(o.err("setpoints", "missing: give 'setpoints' or 'waypoints'"))
            }
            (Some(sv), None) => {
                if o.map.contains_key("tolerance") {
                    return Err(o.err("tolerance", "only 'waypoints' take a tolerance"));
                }
                read_schedule(&o, sv, start, start_yaw, duration)?
            }
            (None, Some(wv)) => {
                let tolerance = match o.opt_f64("tolerance")? {
                    None => 0.1,
                    Some(t) if t > 0.0 => t,
                    Some(t) => return Err(o.err("tolerance", format!("must be > 0, found {t}"))),
                };
                read_waypoints(&o, wv, start, start_yaw, tolerance)?
            }
        };
        Ok(Scenario {
            name,
            description,
            duration,
            init,
            room,
            continue_on_collision,
            wind,
            plan,
        })
    }

    /// Check a scenario built in code (files are checked as they are read):
    /// a finite positive duration, a non-empty plan with increasing times
    /// from 0, finite targets, a positive tolerance.
    pub fn validate(&self) -> Result<()> {
        let bad = |m: String| Err(Error::msg(format!("scenario {}: {m}", self.name)));
        if !(self.duration > 0.0 && self.duration <= MAX_DURATION) {
            return bad(format!(
                "duration must be in (0, {MAX_DURATION}] s, found {}",
                self.duration
            ));
        }
        let finite = |xs: &[f64]| xs.iter().all(|x| x.is_finite());
        match &self.plan {
            Plan::Schedule(e) => {
                if e.is_empty() || e[0].0 != 0.0 {
                    return bad("the schedule must start at t = 0".into());
                }
                for (i, (t, target)) in e.iter().enumerate() {
                    if i > 0 && t.partial_cmp(&e[i - 1].0) != Some(std::cmp::Ordering::Greater) {
                        return bad(format!("schedule times must increase (entry {i}: {t} s)"));
                    }
                    let ok = match target {
                        Target::RotorsRelative(f) => finite(f) && f.iter().all(|x| *x >= 0.0),
                        Target::Fixed(Setpoint::Position { pos, yaw }) => {
                            finite(pos) && yaw.is_finite()
                        }
                        Target::Fixed(Setpoint::Attitude {
                            roll,
                            pitch,
                            yaw,
                            z,
                        }) => finite(&[*roll, *pitch, *yaw, *z]),
                        Target::Fixed(Setpoint::Manual {
                            roll,
                            pitch,
                            yaw_rate,
                            climb_rate,
                        }) => finite(&[*roll, *pitch, *yaw_rate, *climb_rate]),
                        Target::Fixed(Setpoint::Rotors { w }) => {
                            finite(w) && w.iter().all(|x| *x >= 0.0)
                        }
                    };
                    if !ok {
                        return bad(format!(
                            "entry {i} at {t} s has a non-finite or negative value"
                        ));
                    }
                }
            }
            Plan::Waypoints { points, tolerance } => {
                if points.is_empty() {
                    return bad("a tour needs at least one waypoint".into());
                }
                if !(*tolerance > 0.0 && tolerance.is_finite()) {
                    return bad(format!("tolerance must be > 0, found {tolerance}"));
                }
                for (i, w) in points.iter().enumerate() {
                    if !(finite(&w.pos) && w.yaw.is_finite() && w.hold >= 0.0 && w.hold.is_finite())
                    {
                        return bad(format!("waypoint {i} has a non-finite or negative value"));
                    }
                }
            }
        }
        if let Some(w) = self.wind {
            if !finite(&w) {
                return bad("wind must be finite".into());
            }
        }
        Ok(())
    }

    /// The steps of the position targets (x, y, z, yaw) of a schedule, each
    /// with its window up to the next change of that channel: what step
    /// metrics are printed for. Only changes between two position entries
    /// after t = 0 count.
    pub fn steps(&self) -> Vec<StepSpec> {
        let Plan::Schedule(entries) = &self.plan else {
            return vec![];
        };
        let chans = ["x", "y", "z", "yaw"];
        let val = |sp: &Target| match sp {
            Target::Fixed(Setpoint::Position { pos, yaw }) => Some([pos[0], pos[1], pos[2], *yaw]),
            _ => None,
        };
        let mut out: Vec<StepSpec> = Vec::new();
        for j in 0..4 {
            let mut open: Option<usize> = None;
            for w in entries.windows(2) {
                let ((_, a), (t1, b)) = (&w[0], &w[1]);
                match (val(a), val(b)) {
                    (Some(va), Some(vb)) if va[j] != vb[j] => {
                        if let Some(i) = open.take() {
                            out[i].t_end = *t1;
                        }
                        out.push(StepSpec {
                            channel: chans[j].into(),
                            t_step: *t1,
                            from: va[j],
                            to: vb[j],
                            t_end: self.duration,
                        });
                        open = Some(out.len() - 1);
                    }
                    (Some(_), Some(_)) => {}
                    _ => {
                        if let Some(i) = open.take() {
                            out[i].t_end = *t1;
                        }
                    }
                }
            }
        }
        out.sort_by(|a, b| a.t_step.total_cmp(&b.t_step));
        out
    }
}

fn read_vec4(o: &Obj, key: &str, min: f64) -> Result<[f64; 4]> {
    let v = o
        .map
        .get(key)
        .ok_or_else(|| o.err(key, "missing required key"))?;
    let arr = v
        .as_array()
        .filter(|a| a.len() == 4)
        .ok_or_else(|| o.err(key, format!("expected an array of 4 numbers, found {v}")))?;
    let mut out = [0.0; 4];
    for (i, x) in arr.iter().enumerate() {
        match x.as_f64() {
            Some(f) if f.is_finite() && f >= min => out[i] = f,
            _ => {
                return Err(o.err(
                    &format!("{key}[{i}]"),
                    format!("must be finite and >= {min}, found {x}"),
                ))
            }
        }
    }
    Ok(out)
}

fn read_schedule(
    o: &Obj,
    v: &Value,
    start: [f64; 3],
    start_yaw: f64,
    duration: f64,
) -> Result<Plan> {
    let arr = v
        .as_array()
        .filter(|a| !a.is_empty())
        .ok_or_else(|| o.err("setpoints", "expected a non-empty array of objects"))?;
    let mut pos = start;
    let mut yaw = start_yaw;
    let mut out: Vec<(f64, Target)> = Vec::new();
    let mut last_t = f64::NEG_INFINITY;
    for (i, item) in arr.iter().enumerate() {
        let path = format!("setpoints[{i}]");
        let e = Obj::new(item, o.source, &path)?;
        let t = e.f64("t")?;
        if t < 0.0 || t <= last_t {
            return Err(e.err(
                "t",
                format!("times must be >= 0 and increasing, found {t} after {last_t}"),
            ));
        }
        if t > duration {
            return Err(e.err(
                "t",
                format!("{t} s is after the end of the scenario ({duration} s)"),
            ));
        }
        last_t = t;
        let mode = e.opt_str("mode")?.unwrap_or("position");
        let target =
            match mode {
                "position" => {
                    e.only(&["t", "mode", "x", "y", "z", "yaw"])?;
                    for (j, k) in ["x", "y", "z"].iter().enumerate() {
                        if let Some(x) = e.opt_f64(k)? {
                            pos[j] = x;
                        }
                    }
                    if let Some(x) = e.opt_f64("yaw")? {
                        yaw = x;
                    }
                    Target::Fixed(Setpoint::Position { pos, yaw })
                }
                "attitude" => {
                    e.only(&["t", "mode", "roll", "pitch", "yaw", "z"])?;
                    if let Some(x) = e.opt_f64("yaw")? {
                        yaw = x;
                    }
                    if let Some(x) = e.opt_f64("z")? {
                        pos[2] = x;
                    }
                    let lim = 1.4;
                    let ang = |k: &str| -> Result<f64> {
                        let a = e.opt_f64(k)?.unwrap_or(0.0);
                        if a.abs() > lim {
                            return Err(e.err(k, format!("must be within ±{lim} rad, found {a}")));
                        }
                        Ok(a)
                    };
                    Target::Fixed(Setpoint::Attitude {
                        roll: ang("roll")?,
                        pitch: ang("pitch")?,
                        yaw,
                        z: pos[2],
                    })
                }
                "manual" => {
                    e.only(&["t", "mode", "roll", "pitch", "yaw_rate", "climb_rate"])?;
                    let g = |k: &str| -> Result<f64> { Ok(e.opt_f64(k)?.unwrap_or(0.0)) };
                    Target::Fixed(Setpoint::Manual {
                        roll: g("roll")?,
                        pitch: g("pitch")?,
                        yaw_rate: g("yaw_rate")?,
                        climb_rate: g("climb_rate")?,
                    })
                }
                "rotors" => {
                    e.only(&["t", "mode", "w", "w_rel"])?;
                    match (e.map.contains_key("w"), e.map.contains_key("w_rel")) {
                        (true, false) => Target::Fixed(Setpoint::Rotors {
                            w: read_vec4(&e, "w", 0.0)?,
                        }),
                        (false, true) => Target::RotorsRelative(read_vec4(&e, "w_rel", 0.0)?),
                        _ => return Err(e.err(
                            "w",
                            "give exactly one of 'w' (rad/s) and 'w_rel' (factors of hover speed)",
                        )),
                    }
                }
                other => {
                    return Err(e.err(
                        "mode",
                        format!(
                    "unknown mode '{other}' (expected one of: position, attitude, manual, rotors)"
                ),
                    ))
                }
            };
        out.push((t, target));
    }
    if out[0].0 > 0.0 {
        out.insert(
            0,
            (
                0.0,
                Target::Fixed(Setpoint::Position {
                    pos: start,
                    yaw: start_yaw,
                }),
            ),
        );
    }
    Ok(Plan::Schedule(out))
}

fn read_waypoints(
    o: &Obj,
    v: &Value,
    start: [f64; 3],
    start_yaw: f64,
    tolerance: f64,
) -> Result<Plan> {
    let arr = v
        .as_array()
        .filter(|a| !a.is_empty())
        .ok_or_else(|| o.err("waypoints", "expected a non-empty array of objects"))?;
    let mut pos = start;
    let mut yaw = start_yaw;
    let mut points = Vec::new();
    for (i, item) in arr.iter().enumerate() {
        let e = Obj::new(item, o.source, &format!("waypoints[{i}]"))?;
        e.only(&["x", "y", "z", "yaw", "hold"])?;
        for (j, k) in ["x", "y", "z"].iter().enumerate() {
            if let Some(x) = e.opt_f64(k)? {
                pos[j] = x;
            }
        }
        if let Some(x) = e.opt_f64("yaw")? {
            yaw = x;
        }
        let hold = match e.opt_f64("hold")? {
            None => 0.0,
            Some(h) if h >= 0.0 => h,
            Some(h) => return Err(e.err("hold", format!("must be >= 0, found {h}"))),
        };
        points.push(Waypoint { pos, yaw, hold });
    }
    Ok(Plan::Waypoints { points, tolerance })
}

/// Where a flight is in its scenario's plan.
#[derive(Clone, Debug, PartialEq)]
pub struct Progress {
    /// Schedule entry or waypoint being followed.
    pub index: usize,
    /// Since when the current waypoint is within tolerance (s).
    pub reached_at: Option<f64>,
    /// Waypoints passed.
    pub reached: usize,
    /// Whether the plan is finished (all waypoints reached and held).
    pub done: bool,
}

impl Progress {
    /// Start.
    pub fn new() -> Progress {
        Progress {
            index: 0,
            reached_at: None,
            reached: 0,
            done: false,
        }
    }

    /// The setpoint at time `t` (s) for the measured state `row`.
    pub fn setpoint(&mut self, plan: &Plan, t: f64, row: &[f64; 12], hover: [f64; 4]) -> Setpoint {
        match plan {
            Plan::Schedule(entries) => {
                while self.index + 1 < entries.len() && entries[self.index + 1].0 <= t + 1e-9 {
                    self.index += 1;
                }
                entries[self.index].1.resolve(hover)
            }
            Plan::Waypoints { points, tolerance } => {
                let wp = points[self.index.min(points.len() - 1)];
                if !self.done {
                    let d = ((row[0] - wp.pos[0]).powi(2)
                        + (row[1] - wp.pos[1]).powi(2)
                        + (row[2] - wp.pos[2]).powi(2))
                    .sqrt();
                    if d <= *tolerance {
                        let since = *self.reached_at.get_or_insert(t);
                        if t - since >= wp.hold - 1e-9 {
                            self.reached += 1;
                            self.reached_at = None;
                            if self.index + 1 < points.len() {
                                self.index += 1;
                            } else {
                                self.done = true;
                            }
                        }
                    }
                }
                let wp = points[self.index];
                Setpoint::Position {
                    pos: wp.pos,
                    yaw: wp.yaw,
                }
            }
        }
    }
}

impl Default for Progress {
    fn default() -> Self {
        Progress::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn every_builtin_loads_and_is_named_after_itself() {
        for n in names() {
            let s = Scenario::builtin(n).unwrap();
            assert_eq!(s.name, n);
            assert!(!s.description.is_empty());
        }
        let e = Scenario::builtin("hoover").unwrap_err().to_string();
        assert!(
            e.contains("unknown scenario 'hoover'")
                && e.contains("room-tour")
                && e.contains("vrml-sequence"),
            "{e}"
        );
    }

    #[test]
    fn the_contracts_scenarios() {
        let hover = Scenario::builtin("hover").unwrap();
        assert_eq!(hover.duration, 10.0);
        assert_eq!(
            (
                hover.init.get("x"),
                hover.init.get("y"),
                hover.init.get("z")
            ),
            (Some(0.0), Some(0.0), Some(1.0))
        );
        assert_eq!(
            hover.plan,
            Plan::Schedule(vec![(
                0.0,
                Target::Fixed(Setpoint::Position {
                    pos: [0.0, 0.0, 1.0],
                    yaw: 0.0
                })
            )])
        );
        let sz = Scenario::builtin("step-z").unwrap();
        assert_eq!(sz.duration, 10.0);
        assert_eq!(
            sz.steps(),
            vec![StepSpec {
                channel: "z".into(),
                t_step: 1.0,
                from: 1.0,
                to: 2.0,
                t_end: 10.0
            }]
        );
        let sxy = Scenario::builtin("step-xy").unwrap();
        assert_eq!(
            sxy.steps(),
            vec![StepSpec {
                channel: "x".into(),
                t_step: 1.0,
                from: 0.0,
                to: 1.0,
                t_end: sxy.duration
            }]
        );
        let tour = Scenario::builtin("room-tour").unwrap();
        assert!(matches!(tour.plan, Plan::Waypoints { .. }) && tour.room.is_some());
        assert!(tour.steps().is_empty());
    }

    #[test]
    fn vrml_sequence_follows_the_paper_with_our_numbering() {
        let s = Scenario::builtin("vrml-sequence").unwrap();
        let Plan::Schedule(e) = &s.plan else { panic!() };
        let at = |t: f64| {
            let mut p = Progress::new();
            match p.setpoint(&s.plan, t, &[0.0; 12], [1.0; 4]) {
                Setpoint::Rotors { w } => w,
                other => panic!("{other:?}"),
            }
        };
        assert!(e.len() >= 10);
        let up = at(0.1);
        assert!(up.iter().all(|&w| w > 1.0));
        assert!(at(0.3).iter().all(|&w| w < 1.0));
        assert_eq!(at(0.45), [1.0; 4]);
        // Roll: positive first, rotor 2 up and 4 down (ERRATA: their 4 is our 2).
        let r = at(0.6);
        assert!(r[1] > 1.0 && r[3] < 1.0 && r[0] == 1.0 && r[2] == 1.0);
        let r = at(0.8);
        assert!(r[1] < 1.0 && r[3] > 1.0);
        // Pitch: rotor 3 up, rotor 1 down (ERRATA: the first rotor, not the second).
        let p = at(1.1);
        assert!(p[2] > 1.0 && p[0] < 1.0 && p[1] == 1.0 && p[3] == 1.0);
        let p = at(1.3);
        assert!(p[2] < 1.0 && p[0] > 1.0);
        // Yaw between 1.5 and 1.7 s: 1 and 3 up first, then reversed.
        let y = at(1.55);
        assert!(y[0] > 1.0 && y[2] > 1.0 && y[1] < 1.0 && y[3] < 1.0);
        let y = at(1.65);
        assert!(y[0] < 1.0 && y[2] < 1.0 && y[1] > 1.0 && y[3] > 1.0);
        assert_eq!(at(1.75), [1.0; 4]);
    }

    #[test]
    fn values_carry_over_and_modes_mix() {
        let s = Scenario::from_json_str(
            r#"{"duration": 5, "init": {"x": 0.5, "z": 1.2, "yaw": 0.3}, "room": false,
                "setpoints": [{"t": 0.5, "z": 1.5}, {"t": 1, "mode": "attitude", "roll": 0.1},
                              {"t": 2, "mode": "rotors", "w": [1, 2, 3, 4]}, {"t": 3, "x": 0}]}"#,
            "s.json",
        )
        .unwrap();
        let Plan::Schedule(e) = &s.plan else { panic!() };
        assert_eq!(
            e[0],
            (
                0.0,
                Target::Fixed(Setpoint::Position {
                    pos: [0.5, 0.0, 1.2],
                    yaw: 0.3
                })
            )
        );
        assert_eq!(
            e[1].1,
            Target::Fixed(Setpoint::Position {
                pos: [0.5, 0.0, 1.5],
                yaw: 0.3
            })
        );
        assert_eq!(
            e[2].1,
            Target::Fixed(Setpoint::Attitude {
                roll: 0.1,
                pitch: 0.0,
                yaw: 0.3,
                z: 1.5
            })
        );
        assert_eq!(
            e[4].1,
            Target::Fixed(Setpoint::Position {
                pos: [0.0, 0.0, 1.5],
                yaw: 0.3
            })
        );
        assert!(s.room.is_none());
        let steps = s.steps();
        assert_eq!(steps.len(), 1, "{steps:?}");
        assert_eq!((steps[0].t_step, steps[0].t_end), (0.5, 1.0));
    }

    #[test]
    fn malformed_scenarios_name_the_key() {
        let cases = [
            (r#"{"setpoints": [{"t": 0}]}"#, "key 'duration': missing"),
            (
                r#"{"duration": -1, "setpoints": [{"t": 0}]}"#,
                "key 'duration'",
            ),
            (r#"{"duration": 1}"#, "key 'setpoints': missing"),
            (
                r#"{"duration": 1, "setpoints": []}"#,
                "key 'setpoints': expected a non-empty array",
            ),
            (
                r#"{"duration": 1, "setpoints": [{"t": 0, "z": "high"}]}"#,
                "key 'setpoints[0].z': expected a finite number",
            ),
            (
                r#"{"duration": 1, "setpoints": [{"t": 0}, {"t": 0}]}"#,
                "key 'setpoints[1].t'",
            ),
            (
                r#"{"duration": 1, "setpoints": [{"t": 2}]}"#,
                "key 'setpoints[0].t'",
            ),
            (
                r#"{"duration": 1, "setpoints": [{"t": 0, "roll": 1}]}"#,
                "key 'setpoints[0].roll': unknown key",
            ),
            (
                r#"{"duration": 1, "setpoints": [{"t": 0, "mode": "fly"}]}"#,
                "key 'setpoints[0].mode': unknown mode",
            ),
            (
                r#"{"duration": 1, "setpoints": [{"t": 0, "mode": "rotors", "w": [1, 2, -3, 4]}]}"#,
                "key 'setpoints[0].w[2]'",
            ),
            (
                r#"{"duration": 1, "setpoints": [{"t": 0, "mode": "rotors"}]}"#,
                "key 'setpoints[0].w'",
            ),
            (
                r#"{"duration": 1, "setpoints": [{"t": 0, "mode": "attitude", "roll": 3}]}"#,
                "key 'setpoints[0].roll'",
            ),
            (
                r#"{"duration": 1, "waypoints": [{"x": 1, "hold": -1}]}"#,
                "key 'waypoints[0].hold'",
            ),
            (
                r#"{"duration": 1, "waypoints": [{"x": 1}], "tolerance": 0}"#,
                "key 'tolerance'",
            ),
            (
                r#"{"duration": 1, "waypoints": [], "setpoints": []}"#,
                "key 'waypoints'",
            ),
            (
                r#"{"duration": 1, "init": {"height": 1}, "waypoints": [{}]}"#,
                "key 'init.height': unknown key",
            ),
            (
                r#"{"duration": 1, "room": 3, "waypoints": [{}]}"#,
                "key 'room'",
            ),
            (
                r#"{"duration": 1, "wind": [0, 1], "waypoints": [{}]}"#,
                "key 'wind'",
            ),
            (
                r#"{"duration": 1, "speed": 3, "waypoints": [{}]}"#,
                "key 'speed': unknown key",
            ),
            (r#"{"duration": 1, "#, "s.json:1:"),
            (
                r#"{"duration": 1, "setpoints": [{"t": 0, "z": 1e999}]}"#,
                "key 'setpoints[0].z': invalid JSON: number out of range",
            ),
        ];
        for (text, want) in cases {
            let e = Scenario::from_json_str(text, "s.json")
                .unwrap_err()
                .to_string();
            assert!(e.starts_with("s.json") && e.contains(want), "{e} / {want}");
        }
    }

    #[test]
    fn scenarios_built_in_code_are_checked() {
        for n in names() {
            Scenario::builtin(n).unwrap().validate().unwrap();
        }
        let mut s = Scenario::hold([0.0, 0.0, 1.0], 5.0, false);
        s.validate().unwrap();
        s.plan = Plan::Waypoints {
            points: vec![],
            tolerance: 0.1,
        };
        assert!(s
            .validate()
            .unwrap_err()
            .to_string()
            .contains("at least one waypoint"));
        s.plan = Plan::Schedule(vec![]);
        assert!(s.validate().is_err());
        s.plan = Plan::Schedule(vec![(
            0.0,
            Target::Fixed(Setpoint::Position {
                pos: [f64::NAN, 0.0, 1.0],
                yaw: 0.0,
            }),
        )]);
        assert!(s.validate().unwrap_err().to_string().contains("non-finite"));
        let mut s = Scenario::hold([0.0, 0.0, 1.0], f64::INFINITY, false);
        assert!(s.validate().is_err());
        s.duration = 1.0;
        s.wind = Some([0.0, f64::NAN, 0.0]);
        assert!(s.validate().is_err());
    }

    #[test]
    fn waypoints_advance_within_tolerance_after_the_hold() {
        let s = Scenario::from_json_str(
            r#"{"duration": 9, "waypoints": [{"x": 1, "hold": 0.5}, {"y": 1}], "tolerance": 0.2}"#,
            "s.json",
        )
        .unwrap();
        let mut p = Progress::new();
        let mut row = [0.0; 12];
        row[2] = 1.0;
        let sp = p.setpoint(&s.plan, 0.0, &row, [0.0; 4]);
        assert_eq!(
            sp,
            Setpoint::Position {
                pos: [1.0, 0.0, 1.0],
                yaw: 0.0
            }
        );
        row[0] = 0.9;
        p.setpoint(&s.plan, 1.0, &row, [0.0; 4]);
        assert_eq!((p.index, p.reached_at), (0, Some(1.0)));
        let sp = p.setpoint(&s.plan, 1.5, &row, [0.0; 4]);
        assert_eq!(
            sp,
            Setpoint::Position {
                pos: [1.0, 1.0, 1.0],
                yaw: 0.0
            }
        );
        row[1] = 1.0;
        row[0] = 1.0;
        p.setpoint(&s.plan, 2.0, &row, [0.0; 4]);
        assert!(p.done && p.reached == 2);
    }
}
