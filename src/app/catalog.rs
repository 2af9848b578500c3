//! What the model panel shows for each parameter and effect: units, slider
//! ranges, the equation in the tooltip, and the values an effect starts with
//! when it is switched on. Plain data; checked against the core in tests.

use quadlab_core::effects::{Applies, Key, Shape, CATALOG};
use quadlab_core::Params;
use serde_json::Value;

/// One number a slider edits.
#[derive(Clone, Copy, Debug)]
pub struct Knob {
    /// The key (for effects, the contract's parameter key).
    pub key: &'static str,
    /// Symbol and unit shown next to the slider.
    pub label: &'static str,
    pub unit: &'static str,
    pub min: f64,
    pub max: f64,
    pub log: bool,
    /// Three components (x, y, z) rather than one.
    pub vec3: bool,
    /// Whole numbers only.
    pub integer: bool,
}

const fn knob(
    key: &'static str,
    label: &'static str,
    unit: &'static str,
    min: f64,
    max: f64,
    log: bool,
) -> Knob {
    Knob {
        key,
        label,
        unit,
        min,
        max,
        log,
        vec3: false,
        integer: false,
    }
}

const fn knob3(
    key: &'static str,
    label: &'static str,
    unit: &'static str,
    min: f64,
    max: f64,
    log: bool,
) -> Knob {
    Knob {
        key,
        label,
        unit,
        min,
        max,
        log,
        vec3: true,
        integer: false,
    }
}

/// A base parameter of CONTRACT §2.
#[derive(Clone, Copy, Debug)]
pub struct BaseParam {
    pub knob: Knob,
    /// What it is and the equation it enters.
    pub help: &'static str,
}

/// The base parameters, in the panel's order.
pub const BASE: [BaseParam; 6] = [
    BaseParam {
        knob: knob("mass", "m", "kg", 0.01, 20.0, true),
        help: "Mass.\nm·v̇ = (0, 0, −m·g) + R·(0, 0, T) + F_effects",
    },
    BaseParam {
        knob: knob("arm", "L", "m", 0.02, 1.5, true),
        help: "Arm: centre of mass to each rotor.\nτx = L·(f2 − f4),  τy = L·(f3 − f1)  (plus layout)",
    },
    BaseParam {
        knob: knob3("inertia", "I", "kg·m²", 1e-5, 2.0, true),
        help: "Inertia diag(Ixx, Iyy, Izz) about the body axes.\nI·ν̇ = τ − ν × (I·ν) + τ_effects + τ_ext",
    },
    BaseParam {
        knob: knob("k", "k", "N·s²", 1e-8, 1e-3, true),
        help: "Thrust coefficient.\nf_i = k·ω_i²,  T = Σ f_i along +z_b",
    },
    BaseParam {
        knob: knob("b", "b", "N·m·s²", 1e-11, 1e-4, true),
        help: "Drag-torque coefficient of a rotor.\nτz = b·(−ω1² + ω2² − ω3² + ω4²)",
    },
    BaseParam {
        knob: knob("g", "g", "m/s²", 0.5, 30.0, false),
        help: "Gravity.\nthe weight (0, 0, −m·g) in the inertial frame (z up)",
    },
];

/// An effect of CONTRACT §4, as its file in the core declares it.
#[derive(Clone, Debug)]
pub struct EffectInfo {
    pub name: &'static str,
    /// What it is and its equation (tooltip).
    pub help: &'static str,
    pub knobs: Vec<Knob>,
    /// Each knob's own help, in `knobs` order.
    pub knob_help: Vec<&'static str>,
    /// Only on a rig / only in free flight.
    pub rig_only: bool,
    pub free_only: bool,
}

/// A slider for one key of an effect.
fn knob_of(k: &Key) -> Knob {
    Knob {
        key: k.name,
        label: k.symbol,
        unit: k.unit,
        min: k.slider.0,
        max: k.slider.1,
        log: k.log,
        vec3: matches!(k.shape, Shape::Vec2 | Shape::Vec3),
        integer: k.shape == Shape::Rotor,
    }
}

/// Every effect, in the contract's order, read off the core's registry.
pub fn effects() -> Vec<EffectInfo> {
    CATALOG
        .iter()
        .map(|i| EffectInfo {
            name: i.name,
            help: i.summary,
            knobs: i.keys.iter().map(knob_of).collect(),
            knob_help: i.keys.iter().map(|k| k.help).collect(),
            rig_only: i.applies == Applies::Rig,
            free_only: i.applies == Applies::Free,
        })
        .collect()
}

/// The values an effect starts with when switched on (its typical value for
/// the vehicle `p`).
pub fn default_effect(name: &str, p: &Params) -> Option<Value> {
    quadlab_core::effects::info(name).map(|i| Value::Object((i.typical)(&p.vehicle())))
}

#[cfg(test)]
mod tests {
    use super::*;
    use quadlab_core::effects::{Effects, NAMES};

    #[test]
    fn every_contract_effect_has_a_slider_for_each_of_its_keys() {
        let names: Vec<&str> = effects().iter().map(|e| e.name).collect();
        assert_eq!(names, NAMES.to_vec());
        let p = Params::default();
        for e in effects() {
            let mut fx = Effects::default();
            let d = default_effect(e.name, &p).unwrap();
            fx.set_json(e.name, &d)
                .unwrap_or_else(|err| panic!("{}: {err}", e.name));
            let back = fx.get_json(e.name).unwrap();
            let mut got: Vec<&str> = back.keys().map(|s| s.as_str()).collect();
            got.sort();
            let mut want: Vec<&str> = e.knobs.iter().map(|k| k.key).collect();
            want.sort();
            assert_eq!(got, want, "{}", e.name);
            for k in &e.knobs {
                assert!(
                    k.min < k.max && (!k.log || k.min > 0.0),
                    "{}.{}",
                    e.name,
                    k.key
                );
            }
        }
    }

    #[test]
    fn base_defaults_fit_the_sliders() {
        let p = quadlab_core::Params::default();
        let v = p.to_value();
        for b in BASE {
            let k = b.knob;
            let xs: Vec<f64> = match &v[k.key] {
                Value::Array(a) => a.iter().map(|x| x.as_f64().unwrap()).collect(),
                x => vec![x.as_f64().unwrap()],
            };
            for x in xs {
                assert!(x >= k.min && x <= k.max, "{} = {x}", k.key);
            }
        }
    }
}
