//! The parameters file of FORMATS §2: one vehicle model, also the form of a
//! preset and of a shared URL.
//!
//! Extensions kept by quadlab (other programs ignore unknown top-level keys,
//! as the contract says they must):
//! - `"pwm": {"kHa": N/µs, "kHb": N}`: the thrust-vs-pulse-width line of the
//!   test-benches paper, f_i = kHa·pwm_i + kHb, so that inputs may give
//!   `pwm1..pwm4` instead of `w1..w4` (ω_i = sqrt(max(f_i, 0)/k)).
//! - `"R_H"`: the torque/thrust ratio of the same paper (m), informative; b
//!   of a preset that has it equals R_H·k.
//! - `"w_max"`: the largest rotor speed (rad/s) the controller may command.
//! - `"motor_imbalance_2": {"motor", "delta"}`: a second rotor of
//!   `motor_imbalance` (two damaged propellers; the effect's own keys are
//!   the contract's, which makes any other key of an effect an error).
//! - `"motor_imbalance_torque": true`: the rotors of `motor_imbalance` change
//!   their drag torque with their thrust (a damaged propeller).

use crate::effects::motor_imbalance::{SECOND_KEY, TORQUE_KEY};
use crate::effects::{Effects, Vehicle};
use crate::error::Result;
use crate::json::{num, nums, parse_text, Obj};
use serde_json::{Map, Value};

/// Rotor layout (FORMATS §1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Layout {
    /// Rotor i at azimuth (i−1)·90° from x_b.
    #[default]
    Plus,
    /// Rotor i at azimuth 45° + (i−1)·90°.
    X,
}

impl Layout {
    /// The contract's name.
    pub fn name(self) -> &'static str {
        match self {
            Layout::Plus => "plus",
            Layout::X => "x",
        }
    }
}

/// The thrust-vs-pulse-width line (test-benches paper): f = kHa·pwm + kHb.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PwmLine {
    /// N/µs
    pub kha: f64,
    /// N
    pub khb: f64,
}

impl PwmLine {
    /// Thrust of one rotor for a pulse width in µs (never negative).
    pub fn thrust(&self, pwm: f64) -> f64 {
        (self.kha * pwm + self.khb).max(0.0)
    }
}

/// One vehicle model.
#[derive(Clone, Debug, PartialEq)]
pub struct Params {
    pub name: Option<String>,
    /// m/s²
    pub g: f64,
    /// kg
    pub mass: f64,
    /// m, centre of mass to each rotor
    pub arm: f64,
    /// thrust coefficient, N·s²
    pub k: f64,
    /// drag-torque coefficient, N·m·s²
    pub b: f64,
    /// [Ixx, Iyy, Izz], kg·m²
    pub inertia: [f64; 3],
    pub layout: Layout,
    pub effects: Effects,
    pub pwm: Option<PwmLine>,
    pub r_h: Option<f64>,
    pub w_max: Option<f64>,
    /// Unknown top-level keys, kept as they were.
    pub extra: Map<String, Value>,
}

const KNOWN: [&str; 14] = [
    "name", "g", "mass", "arm", "k", "b", "inertia", "layout", "effects", "pwm", "R_H", "w_max",
    SECOND_KEY, TORQUE_KEY,
];

impl Params {
    /// Read and validate parameters from JSON text; `source` names the file.
    pub fn from_json_str(text: &str, source: &str) -> Result<Params> {
        let v = parse_text(text, source)?;
        Params::from_value(&v, source)
    }

    /// Read and validate parameters from a JSON value.
    pub fn from_value(v: &Value, source: &str) -> Result<Params> {
        let o = Obj::new(v, source, "")?;
        let pos = |x: f64| x > 0.0;
        let mass = o.f64_where("mass", "finite and > 0", pos)?;
        let arm = o.f64_where("arm", "finite and > 0", pos)?;
        let k = o.f64_where("k", "finite and > 0", pos)?;
        let b = o.f64_where("b", "finite and >= 0", |x| x >= 0.0)?;
        let inertia = o.vec3_where("inertia", "finite and > 0", pos)?;
        let g = match o.opt_f64("g")? {
            None => 9.81,
            Some(g) if g > 0.0 => g,
            Some(g) => return Err(o.err("g", format!("must be finite and > 0, found {g}"))),
        };
        let layout = match o.opt_str("layout")? {
            None | Some("plus") => Layout::Plus,
            Some("x") => Layout::X,
            Some(s) => {
                return Err(o.err(
                    "layout",
                    format!("must be \"plus\" or \"x\", found \"{s}\""),
                ))
            }
        };
        let mut effects = match o.map.get("effects") {
            None => Effects::default(),
            Some(e) => Effects::read(e, source, "effects")?,
        };
        if let Some(v) = o.map.get(SECOND_KEY) {
            let Some(m) = effects.motor_imbalance.as_mut() else {
                return Err(o.err(
                    SECOND_KEY,
                    "needs effects.motor_imbalance (its first rotor)",
                ));
            };
            m.read_second(&Obj::new(v, source, SECOND_KEY)?)?;
        }
        if let Some(v) = o.map.get(TORQUE_KEY) {
            let Some(m) = effects.motor_imbalance.as_mut() else {
                return Err(o.err(TORQUE_KEY, "needs effects.motor_imbalance"));
            };
            m.read_torque(&o, v)?;
        }
        let pwm = match o.map.get("pwm") {
            None => None,
            Some(p) => {
                let po = Obj::new(p, source, "pwm")?;
                po.only(&["kHa", "kHb"])?;
                Some(PwmLine {
                    kha: po.f64_where("kHa", "finite and > 0", pos)?,
                    khb: po.f64("kHb")?,
                })
            }
        };
        let r_h = match o.opt_f64("R_H")? {
            Some(x) if x < 0.0 => return Err(o.err("R_H", format!("must be >= 0, found {x}"))),
            x => x,
        };
        let w_max = match o.opt_f64("w_max")? {
            Some(x) if x <= 0.0 => return Err(o.err("w_max", format!("must be > 0, found {x}"))),
            x => x,
        };
        let name = o.opt_str("name")?.map(str::to_string);
        let mut extra = Map::new();
        for (key, val) in o.map {
            if !KNOWN.contains(&key.as_str()) {
                extra.insert(key.clone(), val.clone());
            }
        }
        let p = Params {
            name,
            g,
            mass,
            arm,
            k,
            b,
            inertia,
            layout,
            effects,
            pwm,
            r_h,
            w_max,
            extra,
        };
        p.effects.check(&p.vehicle(), source)?;
        Ok(p)
    }

    /// The numbers the effects size themselves by.
    pub fn vehicle(&self) -> Vehicle {
        Vehicle {
            mass: self.mass,
            g: self.g,
            arm: self.arm,
            k: self.k,
            b: self.b,
            inertia: self.inertia,
            hover_w: (self.mass * self.g / (4.0 * self.k)).sqrt(),
        }
    }

    /// The parameters file as a JSON value (round-trips through
    /// [`Params::from_value`]).
    pub fn to_value(&self) -> Value {
        let mut m = Map::new();
        if let Some(n) = &self.name {
            m.insert("name".into(), Value::String(n.clone()));
        }
        m.insert("g".into(), num(self.g));
        m.insert("mass".into(), num(self.mass));
        m.insert("arm".into(), num(self.arm));
        m.insert("k".into(), num(self.k));
        m.insert("b".into(), num(self.b));
        m.insert("inertia".into(), nums(&self.inertia));
        m.insert("layout".into(), Value::String(self.layout.name().into()));
        let mut effects = self.effects.write();
        // The second rotor of motor_imbalance and its torque flag: at the
        // top level, out of the effect (whose keys are the contract's).
        if let Some(Value::Object(e)) = effects.get_mut("motor_imbalance") {
            e.remove("motor_2");
            e.remove("delta_2");
            e.remove("torque");
        }
        m.insert("effects".into(), Value::Object(effects));
        if let Some(second) = self
            .effects
            .motor_imbalance
            .as_ref()
            .and_then(|i| i.second_json())
        {
            m.insert(SECOND_KEY.into(), Value::Object(second));
        }
        if self
            .effects
            .motor_imbalance
            .as_ref()
            .is_some_and(|i| i.torque)
        {
            m.insert(TORQUE_KEY.into(), Value::Bool(true));
        }
        if let Some(p) = &self.pwm {
            let mut pm = Map::new();
            pm.insert("kHa".into(), num(p.kha));
            pm.insert("kHb".into(), num(p.khb));
            m.insert("pwm".into(), Value::Object(pm));
        }
        if let Some(x) = self.r_h {
            m.insert("R_H".into(), num(x));
        }
        if let Some(x) = self.w_max {
            m.insert("w_max".into(), num(x));
        }
        for (k, v) in &self.extra {
            m.insert(k.clone(), v.clone());
        }
        Value::Object(m)
    }

    /// Pretty JSON text.
    pub fn to_json_pretty(&self) -> String {
        serde_json::to_string_pretty(&self.to_value()).unwrap_or_default()
    }

    /// Rotor speed at hover with equal rotors, sqrt(m·g/(4k)).
    pub fn hover_speed(&self) -> f64 {
        (self.mass * self.g / (4.0 * self.k)).sqrt()
    }

    /// The largest rotor speed: `w_max` if given, else the speed at which the
    /// four rotors lift twice the weight.
    pub fn max_speed(&self) -> f64 {
        self.w_max
            .unwrap_or_else(|| (2.0 * self.mass * self.g / (4.0 * self.k)).sqrt())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    const OK: &str = r#"{"mass":0.468,"arm":0.225,"k":2.98e-6,"b":1.14e-7,
        "inertia":[4.856e-3,4.856e-3,8.801e-3],"color":"red",
        "effects":{"linear_drag":{"A":[0.25,0.25,0.25]}}}"#;

    #[test]
    fn defaults_and_unknown_top_level_keys_kept() {
        let p = Params::from_json_str(OK, "p.json").unwrap();
        assert_eq!(p.g, 9.81);
        assert_eq!(p.layout, Layout::Plus);
        assert_eq!(p.extra.get("color"), Some(&Value::String("red".into())));
        let back = Params::from_value(&p.to_value(), "again").unwrap();
        assert_eq!(back, p);
    }

    #[test]
    fn errors_name_the_key() {
        let cases = [
            (
                r#"{"arm":1,"k":1,"b":1,"inertia":[1,1,1]}"#,
                "key 'mass': missing",
            ),
            (
                r#"{"mass":-1,"arm":1,"k":1,"b":1,"inertia":[1,1,1]}"#,
                "key 'mass': must be finite and > 0",
            ),
            (
                r#"{"mass":1,"arm":0,"k":1,"b":1,"inertia":[1,1,1]}"#,
                "key 'arm'",
            ),
            (
                r#"{"mass":1,"arm":1,"k":1,"b":1,"inertia":[1,0,1]}"#,
                "key 'inertia[1]'",
            ),
            (
                r#"{"mass":1,"arm":1,"k":1,"b":-1,"inertia":[1,1,1]}"#,
                "key 'b'",
            ),
            (
                r#"{"mass":1,"arm":1,"k":1,"b":1,"inertia":[1,1,1],"layout":"h"}"#,
                "key 'layout'",
            ),
            (
                r#"{"mass":1,"arm":1,"k":1,"b":1,"inertia":[1,1,1],"effects":{"fog":{}}}"#,
                "key 'effects.fog'",
            ),
        ];
        for (text, want) in cases {
            let e = Params::from_json_str(text, "p.json")
                .unwrap_err()
                .to_string();
            assert!(
                e.starts_with("p.json: ") && e.contains(want),
                "{e} / {want}"
            );
        }
        let e = Params::from_json_str("{\n \"mass\": ,}", "p.json")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("p.json:2:"), "{e}");
    }
}
