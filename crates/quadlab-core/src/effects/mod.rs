//! The effects of CONTRACT §4, one file each, named after the effect.
//!
//! The baseline model is CONTRACT §1; each effect adds a force, a moment, a
//! factor on thrust, or rotor states. [`Effects`] holds the ones a model
//! includes as plain `Option`s, so the dynamics dispatch them with a branch,
//! never a lookup. To add an effect: a file here with a struct implementing
//! [`EffectParams`], a field in [`Effects`] and a line in its `for_each!`
//! list, its term in `model::dynamics`, and a candidate in `diagnosis`.

pub mod battery_sag;
pub mod bearing_friction;
pub mod ground_effect;
pub mod gyroscopic;
pub mod linear_drag;
pub mod motor_imbalance;
pub mod motor_lag;
pub mod pendulum_offset;
pub mod quadratic_drag;
pub mod rotational_drag;
pub mod wind;

pub use battery_sag::BatterySag;
pub use bearing_friction::BearingFriction;
pub use ground_effect::GroundEffect;
pub use gyroscopic::Gyroscopic;
pub use linear_drag::LinearDrag;
pub use motor_imbalance::MotorImbalance;
pub use motor_lag::MotorLag;
pub use pendulum_offset::PendulumOffset;
pub use quadratic_drag::QuadraticDrag;
pub use rotational_drag::RotationalDrag;
pub use wind::Wind;

use crate::error::Result;
use crate::io::json::Obj;
use serde_json::{Map, Value};

/// What every effect's parameter set provides.
pub trait EffectParams: Sized + Clone {
    /// The contract's name.
    const NAME: &'static str;
    /// The contract's parameter keys.
    const KEYS: &'static [&'static str];
    /// Read and validate from the effect's JSON object.
    fn read(o: &Obj) -> Result<Self>;
    /// The JSON object under the contract's keys.
    fn write(&self) -> Map<String, Value>;
    /// The parameters as a flat vector (for fitting), in `KEYS` order.
    fn to_vec(&self) -> Vec<f64>;
    /// The inverse of `to_vec`.
    fn from_vec(v: &[f64]) -> Self;
}

/// The effects a model includes.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Effects {
    pub linear_drag: Option<LinearDrag>,
    pub quadratic_drag: Option<QuadraticDrag>,
    pub rotational_drag: Option<RotationalDrag>,
    pub gyroscopic: Option<Gyroscopic>,
    pub motor_lag: Option<MotorLag>,
    pub ground_effect: Option<GroundEffect>,
    pub battery_sag: Option<BatterySag>,
    pub wind: Option<Wind>,
    pub motor_imbalance: Option<MotorImbalance>,
    pub pendulum_offset: Option<PendulumOffset>,
    pub bearing_friction: Option<BearingFriction>,
}

/// Calls `$m!(field, Type)` for every effect, in the contract's order.
#[macro_export]
macro_rules! for_each_effect {
    ($m:ident) => {
        $m!(linear_drag, LinearDrag);
        $m!(quadratic_drag, QuadraticDrag);
        $m!(rotational_drag, RotationalDrag);
        $m!(gyroscopic, Gyroscopic);
        $m!(motor_lag, MotorLag);
        $m!(ground_effect, GroundEffect);
        $m!(battery_sag, BatterySag);
        $m!(wind, Wind);
        $m!(motor_imbalance, MotorImbalance);
        $m!(pendulum_offset, PendulumOffset);
        $m!(bearing_friction, BearingFriction);
    };
}

/// Every effect name of CONTRACT §4, in its order.
pub const NAMES: [&str; 11] = [
    "linear_drag",
    "quadratic_drag",
    "rotational_drag",
    "gyroscopic",
    "motor_lag",
    "ground_effect",
    "battery_sag",
    "wind",
    "motor_imbalance",
    "pendulum_offset",
    "bearing_friction",
];

/// Effects that act only on a rig, and only in free flight.
pub const RIG_ONLY: [&str; 2] = ["pendulum_offset", "bearing_friction"];
/// Effects that act only in free flight.
pub const FREE_ONLY: [&str; 1] = ["ground_effect"];

impl Effects {
    /// Read the `effects` object of a parameters file.
    pub fn read(v: &Value, source: &str, path: &str) -> Result<Effects> {
        let o = Obj::new(v, source, path)?;
        o.only(&NAMES)?;
        let mut e = Effects::default();
        macro_rules! read_one {
            ($f:ident, $t:ident) => {
                if let Some(sub) = o.map.get(<$t as EffectParams>::NAME) {
                    let so = Obj::new(sub, source, &o.key_path(<$t as EffectParams>::NAME))?;
                    so.only(<$t as EffectParams>::KEYS)?;
                    e.$f = Some(<$t as EffectParams>::read(&so)?);
                }
            };
        }
        for_each_effect!(read_one);
        Ok(e)
    }

    /// The `effects` object.
    pub fn write(&self) -> Map<String, Value> {
        let mut m = Map::new();
        macro_rules! write_one {
            ($f:ident, $t:ident) => {
                if let Some(x) = &self.$f {
                    m.insert(<$t as EffectParams>::NAME.into(), Value::Object(x.write()));
                }
            };
        }
        for_each_effect!(write_one);
        m
    }

    /// Names of the effects included, in the contract's order.
    pub fn names(&self) -> Vec<&'static str> {
        let mut v = Vec::new();
        macro_rules! name_one {
            ($f:ident, $t:ident) => {
                if self.$f.is_some() {
                    v.push(<$t as EffectParams>::NAME);
                }
            };
        }
        for_each_effect!(name_one);
        v
    }

    /// Remove the effect of that name; true if it was there.
    pub fn remove(&mut self, name: &str) -> bool {
        macro_rules! rm {
            ($f:ident, $t:ident) => {
                if name == <$t as EffectParams>::NAME {
                    return self.$f.take().is_some();
                }
            };
        }
        for_each_effect!(rm);
        false
    }

    /// Set one effect from its JSON object (validated).
    pub fn set_json(&mut self, name: &str, v: &Value) -> Result<()> {
        let mut obj = Map::new();
        obj.insert(name.to_string(), v.clone());
        let one = Effects::read(&Value::Object(obj), "effect", "effects")?;
        macro_rules! merge {
            ($f:ident, $t:ident) => {
                if one.$f.is_some() {
                    self.$f = one.$f;
                }
            };
        }
        for_each_effect!(merge);
        Ok(())
    }

    /// Set one effect from its flat parameter vector (`EffectParams::to_vec`
    /// order); false for an unknown name.
    pub fn set_vec(&mut self, name: &str, v: &[f64]) -> bool {
        macro_rules! set {
            ($f:ident, $t:ident) => {
                if name == <$t as EffectParams>::NAME {
                    self.$f = Some(<$t as EffectParams>::from_vec(v));
                    return true;
                }
            };
        }
        for_each_effect!(set);
        false
    }

    /// The flat parameter vector of one included effect.
    pub fn get_vec(&self, name: &str) -> Option<Vec<f64>> {
        macro_rules! get {
            ($f:ident, $t:ident) => {
                if name == <$t as EffectParams>::NAME {
                    return self.$f.as_ref().map(|x| x.to_vec());
                }
            };
        }
        for_each_effect!(get);
        None
    }

    /// The JSON object of one included effect.
    pub fn get_json(&self, name: &str) -> Option<Map<String, Value>> {
        macro_rules! get {
            ($f:ident, $t:ident) => {
                if name == <$t as EffectParams>::NAME {
                    return self.$f.as_ref().map(|x| x.write());
                }
            };
        }
        for_each_effect!(get);
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn names_match_the_structs() {
        let mut all = Vec::new();
        macro_rules! push {
            ($f:ident, $t:ident) => {
                all.push(<$t as EffectParams>::NAME);
                assert_eq!(stringify!($f), <$t as EffectParams>::NAME);
            };
        }
        for_each_effect!(push);
        assert_eq!(all, NAMES.to_vec());
    }

    #[test]
    fn unknown_names_and_keys_are_errors() {
        let v: Value = serde_json::from_str(r#"{"drag": {}}"#).unwrap();
        let e = Effects::read(&v, "p.json", "effects")
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("p.json: key 'effects.drag': unknown key"),
            "{e}"
        );
        let v: Value = serde_json::from_str(r#"{"motor_lag": {"tau": 0.1}}"#).unwrap();
        let e = Effects::read(&v, "p.json", "effects")
            .unwrap_err()
            .to_string();
        assert!(e.contains("'effects.motor_lag.tau'"), "{e}");
        let v: Value = serde_json::from_str(r#"{"motor_lag": {"tau_m": -1}}"#).unwrap();
        let e = Effects::read(&v, "p.json", "effects")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("'effects.motor_lag.tau_m'") && e.contains("> 0"),
            "{e}"
        );
    }
}
