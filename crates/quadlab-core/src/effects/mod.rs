//! The effects of FORMATS §4, one file each, named after the effect, and
//! the one list that makes them a model's.
//!
//! The baseline model is FORMATS §1; each effect adds a force, a moment, a
//! factor on thrust, rotor states or a delay. A file declares everything of
//! its effect ([`Effect`]); [`effect_list!`] below is the one list of them,
//! and generates from it [`Effects`] (the effects a model includes), the
//! names, the packed coefficients the derivative reads ([`Packs`]) and the
//! calls of the laws, all by static dispatch: every effect is an `Option`
//! tested with one branch, so a derivative costs no allocation, no lookup
//! and no virtual call. To add an effect: its file, and one line in the
//! list.
//!
//! Three effects also change what the laws are applied to, and say so in
//! their files: `motor_lag` (rotor speeds become states, in the
//! derivative), `motor_imbalance` (one rotor's thrust coefficient, in the
//! rotor map) and `input_delay` (when a command acts, in the integrator's
//! input schedule).

pub mod battery_sag;
pub mod bearing_friction;
pub mod com_offset;
pub mod effect;
pub mod ground_effect;
pub mod gyroscopic;
pub mod input_delay;
pub mod linear_drag;
pub mod motor_imbalance;
pub mod motor_lag;
pub mod pendulum_offset;
pub mod quadratic_drag;
pub mod rotational_drag;
pub mod rotor_drag;
pub mod wind;

pub use battery_sag::BatterySag;
pub use bearing_friction::BearingFriction;
pub use com_offset::ComOffset;
pub use effect::{
    Applies, Ctx, Effect, Factors, Key, Kinks, Pack, Search, Shape, Sight, Spec, Valid, Vehicle,
};
pub use ground_effect::GroundEffect;
pub use gyroscopic::Gyroscopic;
pub use input_delay::InputDelay;
pub use linear_drag::LinearDrag;
pub use motor_imbalance::MotorImbalance;
pub use motor_lag::MotorLag;
pub use pendulum_offset::PendulumOffset;
pub use quadratic_drag::QuadraticDrag;
pub use rotational_drag::RotationalDrag;
pub use rotor_drag::RotorDrag;
pub use wind::Wind;

use crate::error::{Error, Result};
use crate::json::Obj;
use crate::lanes::{Lanes, Real, V3};
use crate::rigs::Rig;
use serde_json::{Map, Value};

/// What the page and the docs show of an effect, read off its file.
#[derive(Clone, Copy, Debug)]
pub struct Info {
    pub name: &'static str,
    pub keys: &'static [Key],
    pub applies: Applies,
    pub summary: &'static str,
    pub cause: &'static str,
    /// Its typical value for a vehicle, as the contract's JSON object.
    pub typical: fn(&Vehicle) -> Map<String, Value>,
    /// How a diagnosis fits it on a log.
    pub search: fn(&Vehicle, &Sight) -> Search,
}

/// Generates, from the list of (field, type) pairs in the contract's
/// order, every per-effect loop of the model.
macro_rules! effect_list {
    ($($f:ident: $t:ident),* $(,)?) => {
        /// The effects a model includes.
        #[derive(Clone, Debug, Default, PartialEq)]
        pub struct Effects {
            $(pub $f: Option<$t>,)*
        }

        /// Every effect name of FORMATS §4, in its order.
        pub const NAMES: &[&str] = &[$(<$t as Effect>::NAME),*];

        /// Every effect's [`Info`], in the contract's order.
        pub const CATALOG: &[Info] = &[$(Info {
            name: <$t as Effect>::NAME,
            keys: <$t as Effect>::KEYS,
            applies: <$t as Effect>::APPLIES,
            summary: <$t as Effect>::SUMMARY,
            cause: <$t as Effect>::CAUSE,
            typical: |v| <$t as Effect>::typical(v).write(),
            search: <$t as Effect>::search,
        }),*];

        /// The packed coefficients of the effects a model includes, for one
        /// vehicle (`T = f64`) or a batch in lockstep ([`Lanes`]).
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct Packs<T = f64> {
            $(pub $f: Option<Pack<T>>,)*
        }

        impl Packs<f64> {
            /// The packs of `e` for `v` on `rig`.
            pub fn new(e: &Effects, v: &Vehicle, rig: Rig) -> Packs {
                Packs {
                    $($f: e.$f.as_ref().and_then(|x| x.pack(v, rig)),)*
                }
            }

            /// Where the laws have kinks (the first of each kind).
            pub fn kinks(&self) -> Kinks {
                let mut k = Kinks::default();
                $(if let Some(c) = &self.$f {
                    let ki = <$t as Effect>::kinks(c);
                    k.z = k.z.or(ki.z);
                    k.t = k.t.or(ki.t);
                })*
                k
            }
        }

        impl<const L: usize> Packs<Lanes<L>> {
            /// `L` vehicles' packs side by side (the first's shape).
            pub fn gather(c: [&Packs; L]) -> Packs<Lanes<L>> {
                Packs {
                    $($f: c[0].$f.map(|_| {
                        std::array::from_fn(|j| Lanes::gather(|i| c[i].$f.map_or(0.0, |p| p[j])))
                    }),)*
                }
            }
        }

        impl<T: Real> Packs<T> {
            /// Which effects have a term.
            pub fn shape(&self) -> Vec<bool> {
                vec![$(self.$f.is_some()),*]
            }

            /// Whether a law needs the whole rotation matrix.
            pub fn needs_rotation(&self) -> bool {
                false $(|| (<$t as Effect>::NEEDS_ROTATION && self.$f.is_some()))*
            }

            /// The rotor terms' factors at time `t` and height `z`.
            #[inline(always)]
            pub fn factors(&self, t: T, z: T) -> Factors<T> {
                let one = T::splat(1.0);
                let mut f = Factors { thrust: one, yaw: one };
                $(if let Some(c) = &self.$f {
                    <$t as Effect>::factors(c, t, z, &mut f);
                })*
                f
            }

            /// `a` plus the effects' forces per unit mass.
            #[inline(always)]
            pub fn force(&self, x: &Ctx<T>, mut a: V3<T>) -> V3<T> {
                $(if let Some(c) = &self.$f {
                    <$t as Effect>::force(c, x, &mut a);
                })*
                a
            }

            /// `tau` plus the effects' moments.
            #[inline(always)]
            pub fn torque(&self, x: &Ctx<T>, mut tau: V3<T>) -> V3<T> {
                $(if let Some(c) = &self.$f {
                    <$t as Effect>::torque(c, x, &mut tau);
                })*
                tau
            }
        }

        impl Effects {
            /// Read the `effects` object of a parameters file.
            pub fn read(v: &Value, source: &str, path: &str) -> Result<Effects> {
                let o = Obj::new(v, source, path)?;
                o.only(NAMES)?;
                let mut e = Effects::default();
                $(e.$f = read_one::<$t>(&o)?;)*
                Ok(e)
            }

            /// Check the effects against the vehicle they are part of: an
            /// error naming the key (`source: key 'effects.NAME.KEY'`).
            pub fn check(&self, v: &Vehicle, source: &str) -> Result<()> {
                $(if let Some((key, why)) = self.$f.as_ref().and_then(|x| x.check(v)) {
                    let path = format!("effects.{}.{key}", <$t as Effect>::NAME);
                    return Err(Error::key(source, &path, why));
                })*
                Ok(())
            }

            /// The `effects` object.
            pub fn write(&self) -> Map<String, Value> {
                let mut m = Map::new();
                $(if let Some(x) = &self.$f {
                    m.insert(<$t as Effect>::NAME.into(), Value::Object(x.write()));
                })*
                m
            }

            /// Names of the effects included, in the contract's order.
            pub fn names(&self) -> Vec<&'static str> {
                let mut v = Vec::new();
                $(if self.$f.is_some() {
                    v.push(<$t as Effect>::NAME);
                })*
                v
            }

            /// Remove the effect of that name; true if it was there.
            pub fn remove(&mut self, name: &str) -> bool {
                $(if name == <$t as Effect>::NAME {
                    return self.$f.take().is_some();
                })*
                false
            }

            /// Set one effect from its flat parameter vector
            /// ([`Effect::to_vec`] order); false for an unknown name.
            pub fn set_vec(&mut self, name: &str, v: &[f64]) -> bool {
                $(if name == <$t as Effect>::NAME {
                    self.$f = Some(<$t as Effect>::from_vec(v));
                    return true;
                })*
                false
            }

            /// The flat parameter vector of one included effect.
            pub fn get_vec(&self, name: &str) -> Option<Vec<f64>> {
                $(if name == <$t as Effect>::NAME {
                    return self.$f.as_ref().map(|x| x.to_vec());
                })*
                None
            }

            /// The JSON object of one included effect.
            pub fn get_json(&self, name: &str) -> Option<Map<String, Value>> {
                $(if name == <$t as Effect>::NAME {
                    return self.$f.as_ref().map(|x| x.write());
                })*
                None
            }
        }

        #[cfg(test)]
        mod list_tests {
            use super::*;
            #[cfg(target_arch = "wasm32")]
            use wasm_bindgen_test::wasm_bindgen_test as test;

            #[test]
            fn every_field_is_named_after_its_effect() {
                $(assert_eq!(stringify!($f), <$t as Effect>::NAME);)*
            }
        }
    };
}

/// Read one effect, if present, from the `effects` object `o`.
fn read_one<E: Effect>(o: &Obj) -> Result<Option<E>> {
    let Some(sub) = o.map.get(E::NAME) else {
        return Ok(None);
    };
    let so = Obj::new(sub, o.source, &o.key_path(E::NAME))?;
    let keys: Vec<&str> = E::KEYS.iter().map(|k| k.name).collect();
    so.only(&keys)?;
    E::read(&so).map(Some)
}

effect_list! {
    linear_drag: LinearDrag,
    quadratic_drag: QuadraticDrag,
    rotational_drag: RotationalDrag,
    gyroscopic: Gyroscopic,
    motor_lag: MotorLag,
    ground_effect: GroundEffect,
    battery_sag: BatterySag,
    wind: Wind,
    motor_imbalance: MotorImbalance,
    pendulum_offset: PendulumOffset,
    bearing_friction: BearingFriction,
    rotor_drag: RotorDrag,
    com_offset: ComOffset,
    input_delay: InputDelay,
}

/// The [`Info`] of an effect by name.
pub fn info(name: &str) -> Option<&'static Info> {
    CATALOG.iter().find(|i| i.name == name)
}

/// Where key `key`, component `i`, of effect `name` sits in its flat
/// parameter vector ([`Effect::to_vec`] order: the keys in `KEYS` order,
/// each taking its shape's count), and the key.
fn slot(name: &str, key: &str, i: usize) -> Option<(usize, &'static Key)> {
    let mut at = 0;
    for k in info(name)?.keys {
        if k.name == key {
            return (i < k.shape.count()).then_some((at + i, k));
        }
        at += k.shape.count();
    }
    None
}

impl Effects {
    /// One number of an included effect: key `key`, component `i` (0 for a
    /// scalar); None for an effect not included or a key it has not.
    pub fn value(&self, name: &str, key: &str, i: usize) -> Option<f64> {
        let (at, _) = slot(name, key, i)?;
        self.get_vec(name)?.get(at).copied()
    }

    /// Set one number of an included effect, validated as reading it from
    /// a parameters file would be: an error naming `effects.NAME.KEY` (with
    /// `[i]` for a vector). The typed edit of the page's sliders.
    pub fn set_value(&mut self, name: &str, key: &str, i: usize, x: f64) -> Result<()> {
        let path = format!("effects.{name}.{key}");
        let (at, k) =
            slot(name, key, i).ok_or_else(|| Error::key("model", &path, "no such effect key"))?;
        let path = if k.shape.count() > 1 {
            format!("{path}[{i}]")
        } else {
            path
        };
        let rotor = k.shape != Shape::Rotor || (x.fract() == 0.0 && (1.0..=4.0).contains(&x));
        if !k.valid.accepts(x) || !rotor {
            let want = if rotor {
                k.valid.what()
            } else {
                "a rotor number 1..4".into()
            };
            return Err(Error::key(
                "model",
                &path,
                format!("must be {want}, found {x}"),
            ));
        }
        let mut v = self
            .get_vec(name)
            .ok_or_else(|| Error::key("model", &path, "the effect is not included"))?;
        v[at] = x;
        self.set_vec(name, &v);
        Ok(())
    }

    /// Set one effect from its JSON object (validated).
    pub fn set_json(&mut self, name: &str, v: &Value) -> Result<()> {
        let mut obj = Map::new();
        obj.insert(name.to_string(), v.clone());
        let one = Effects::read(&Value::Object(obj), "effect", "effects")?;
        if let Some(vec) = one.get_vec(name) {
            self.set_vec(name, &vec);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn every_key_of_every_effect_reads_back_where_its_json_puts_it() {
        // The typed edit must address the same numbers the file does: the
        // flat vector is the keys in KEYS order, each its shape's count.
        for i in CATALOG {
            let obj = (i.typical)(&vehicle());
            let mut e = Effects::default();
            e.set_json(i.name, &Value::Object(obj.clone())).unwrap();
            for k in i.keys {
                let want: Vec<f64> = match &obj[k.name] {
                    Value::Array(a) => a.iter().map(|x| x.as_f64().unwrap()).collect(),
                    x => vec![x.as_f64().unwrap()],
                };
                for (c, w) in want.iter().enumerate() {
                    assert_eq!(
                        e.value(i.name, k.name, c),
                        Some(*w),
                        "{}.{}[{c}]",
                        i.name,
                        k.name
                    );
                }
                assert_eq!(e.value(i.name, k.name, want.len()), None);
            }
        }
    }

    #[test]
    fn a_typed_edit_is_validated_as_the_file_is_and_names_the_key() {
        let mut e = Effects::default();
        e.set_json(
            "motor_imbalance",
            &serde_json::json!({"motor": 2, "delta": -0.1}),
        )
        .unwrap();
        e.set_value("motor_imbalance", "delta", 0, -0.2).unwrap();
        assert_eq!(e.value("motor_imbalance", "delta", 0), Some(-0.2));
        let err = e
            .set_value("motor_imbalance", "motor", 0, 5.0)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("effects.motor_imbalance.motor") && err.contains("1..4"),
            "{err}"
        );
        e.set_json("linear_drag", &serde_json::json!({"A": [0.1, 0.2, 0.3]}))
            .unwrap();
        let err = e
            .set_value("linear_drag", "A", 1, -1.0)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("effects.linear_drag.A[1]") && err.contains(">= 0"),
            "{err}"
        );
        assert_eq!(e.value("linear_drag", "A", 1), Some(0.2));
        assert!(e.set_value("wind", "F_w", 0, 1.0).is_err());
    }

    fn vehicle() -> Vehicle {
        Vehicle {
            mass: 0.468,
            g: 9.81,
            arm: 0.225,
            k: 2.98e-6,
            b: 1.14e-7,
            inertia: [4.856e-3, 4.856e-3, 8.801e-3],
            hover_w: 620.6,
        }
    }

    #[test]
    fn the_list_holds_every_effect_of_the_contract_in_its_order() {
        assert_eq!(
            NAMES,
            [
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
                "rotor_drag",
                "com_offset",
                "input_delay",
            ]
        );
    }

    #[test]
    fn every_effect_reads_back_its_typical_value_and_its_flat_vector() {
        let v = vehicle();
        for i in CATALOG {
            let typical = Value::Object((i.typical)(&v));
            let mut e = Effects::default();
            e.set_json(i.name, &typical).unwrap();
            assert_eq!(e.names(), vec![i.name]);
            assert_eq!(Value::Object(e.get_json(i.name).unwrap()), typical);
            let flat = e.get_vec(i.name).unwrap();
            // The keys' components first, in their order; after them only
            // what the file holds elsewhere (motor_imbalance's second rotor
            // and its torque flag).
            let len: usize = i.keys.iter().map(|k| k.shape.count()).sum();
            let extra = if i.name == MotorImbalance::NAME { 3 } else { 0 };
            assert_eq!(flat.len(), len + extra, "{}", i.name);
            let mut back = Effects::default();
            back.set_vec(i.name, &flat);
            assert_eq!(back, e, "{}", i.name);
            assert_eq!(e.check(&v, "p.json").ok(), Some(()), "{}", i.name);
        }
    }

    #[test]
    fn every_key_has_a_unit_a_symbol_help_and_a_slider_range() {
        for i in CATALOG {
            assert!(i.summary.contains('\n'), "{}: summary and equation", i.name);
            assert!(i.cause.ends_with(')'), "{}: cause names the effect", i.name);
            for k in i.keys {
                assert!(!k.symbol.is_empty() && !k.help.is_empty(), "{}", k.name);
                assert!(k.slider.0 < k.slider.1, "{}", k.name);
                assert!(!k.log || k.slider.0 > 0.0, "{}", k.name);
            }
        }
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

    #[test]
    fn the_new_effects_name_their_bad_keys() {
        let bad = [
            (
                r#"{"rotor_drag": {"k_d": 1e-6, "kz": 0}}"#,
                "'effects.rotor_drag.kz'",
            ),
            (
                r#"{"input_delay": {"delay": -0.01}}"#,
                "'effects.input_delay.delay'",
            ),
            (
                r#"{"com_offset": {"r_c": [0.01]}}"#,
                "'effects.com_offset.r_c'",
            ),
        ];
        for (text, key) in bad {
            let v: Value = serde_json::from_str(text).unwrap();
            let e = Effects::read(&v, "p.json", "effects")
                .unwrap_err()
                .to_string();
            assert!(e.contains(key), "{e}");
        }
        let v: Value = serde_json::from_str(r#"{"com_offset": {"r_c": [0.3, 0.0]}}"#).unwrap();
        let e = Effects::read(&v, "p.json", "effects").unwrap();
        let msg = e.check(&vehicle(), "p.json").unwrap_err().to_string();
        assert!(
            msg.contains("'effects.com_offset.r_c'") && msg.contains("arm"),
            "{msg}"
        );
    }
}
