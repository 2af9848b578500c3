//! Reading a scenario file: every key checked as it is read, every error
//! naming the file and the key.

use super::{Plan, Scenario, Target, Waypoint, MAX_DURATION};
use crate::control::controller::Setpoint;
use crate::control::json_key::parse_naming_key;
use crate::control::room::Room;
use crate::error::Result;
use crate::integrator::{Init, INIT_KEYS};
use crate::json::Obj;
use serde_json::Value;

impl Scenario {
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

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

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
}
