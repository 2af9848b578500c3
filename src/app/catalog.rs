//! What the model panel shows for each parameter and effect: units, slider
//! ranges, the equation in the tooltip, and the values an effect starts with
//! when it is switched on. Plain data; checked against the core in tests.

use serde_json::{json, Value};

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

/// An effect of CONTRACT §4.
#[derive(Clone, Copy, Debug)]
pub struct EffectInfo {
    pub name: &'static str,
    /// The equation (tooltip).
    pub help: &'static str,
    pub knobs: &'static [Knob],
    /// Only on a rig / only in free flight.
    pub rig_only: bool,
    pub free_only: bool,
}

/// Every effect, in the contract's order.
pub const EFFECTS: [EffectInfo; 11] = [
    EffectInfo {
        name: "linear_drag",
        help: "Linear drag on the inertial velocity.\nF = −A ⊙ v",
        knobs: &[knob3("A", "A", "kg/s", 0.0, 5.0, false)],
        rig_only: false,
        free_only: false,
    },
    EffectInfo {
        name: "quadratic_drag",
        help: "Quadratic drag per body axis.\nF = R·(−K ⊙ |v_b| ⊙ v_b),  v_b = Rᵀ·v",
        knobs: &[knob3("K", "K", "kg/m", 0.0, 2.0, false)],
        rig_only: false,
        free_only: false,
    },
    EffectInfo {
        name: "rotational_drag",
        help: "Aerodynamic drag on the body rates.\nτ = −K_η ⊙ |ν| ⊙ ν",
        knobs: &[knob3("K_eta", "K_η", "N·m·s²", 0.0, 0.05, false)],
        rig_only: false,
        free_only: false,
    },
    EffectInfo {
        name: "gyroscopic",
        help: "Gyroscopic moment of the rotors.\nτ = −J_r · ν × (0, 0, Ω),  Ω = Σ s_i·ω_i",
        knobs: &[knob("J_r", "J_r", "kg·m²", 0.0, 1e-3, false)],
        rig_only: false,
        free_only: false,
    },
    EffectInfo {
        name: "motor_lag",
        help: "First-order motors: rotor speeds become states.\nω̇_i = (ω_cmd,i − ω_i)/τ_m",
        knobs: &[knob("tau_m", "τ_m", "s", 0.001, 1.0, true)],
        rig_only: false,
        free_only: false,
    },
    EffectInfo {
        name: "ground_effect",
        help: "More thrust near the ground (free flight only).\nf_i × 1/(1 − (R_p/(4·max(z, R_p/2)))²)",
        knobs: &[knob("R_p", "R_p", "m", 0.01, 0.6, false)],
        rig_only: false,
        free_only: true,
    },
    EffectInfo {
        name: "battery_sag",
        help: "The battery runs down: k and b shrink with time.\nk, b × max(0, 1 − σ·t)",
        knobs: &[knob("sigma", "σ", "1/s", 0.0, 0.05, false)],
        rig_only: false,
        free_only: false,
    },
    EffectInfo {
        name: "wind",
        help: "A constant force in the inertial frame (unknown to the controller).\nF = F_w",
        knobs: &[knob3("F_w", "F_w", "N", -5.0, 5.0, false)],
        rig_only: false,
        free_only: false,
    },
    EffectInfo {
        name: "motor_imbalance",
        help: "One rotor gives more (or less) thrust.\nk_motor = k·(1 + δ)  (yaw torque unchanged)",
        knobs: &[
            Knob { key: "motor", label: "rotor", unit: "", min: 1.0, max: 4.0, log: false, vec3: false, integer: true },
            knob("delta", "δ", "", -0.5, 1.0, false),
        ],
        rig_only: false,
        free_only: false,
    },
    EffectInfo {
        name: "pendulum_offset",
        help: "On a rig: the centre of mass a distance d below the pivot.\nτ = r_cg × Rᵀ·(0, 0, −m·g),  r_cg = (0, 0, −d);  I + m·d² about x, y",
        knobs: &[knob("d", "d", "m", -0.3, 0.3, false)],
        rig_only: true,
        free_only: false,
    },
    EffectInfo {
        name: "bearing_friction",
        help: "On a rig: viscous friction in the bearings.\nτ = −c·ν",
        knobs: &[knob("c", "c", "N·m·s", 0.0, 0.1, false)],
        rig_only: true,
        free_only: false,
    },
];

/// The values an effect starts with when switched on (sized for `mass`).
pub fn default_effect(name: &str, mass: f64, arm: f64) -> Value {
    let m = mass.max(1e-3);
    match name {
        "linear_drag" => json!({"A": [0.25 * m / 0.468, 0.25 * m / 0.468, 0.25 * m / 0.468]}),
        "quadratic_drag" => json!({"K": [0.05, 0.05, 0.08]}),
        "rotational_drag" => json!({"K_eta": [1e-4, 1e-4, 1e-4]}),
        "gyroscopic" => json!({"J_r": 3.357e-5}),
        "motor_lag" => json!({"tau_m": 0.05}),
        "ground_effect" => json!({"R_p": (arm * 0.5).clamp(0.02, 0.5)}),
        "battery_sag" => json!({"sigma": 0.005}),
        "wind" => json!({"F_w": [0.3 * m / 0.468, 0.0, 0.0]}),
        "motor_imbalance" => json!({"motor": 1, "delta": 0.05}),
        "pendulum_offset" => json!({"d": 0.02}),
        "bearing_friction" => json!({"c": 0.002}),
        _ => json!({}),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use quadlab_core::effects::{Effects, FREE_ONLY, NAMES, RIG_ONLY};

    #[test]
    fn every_contract_effect_is_listed_with_its_keys() {
        let names: Vec<&str> = EFFECTS.iter().map(|e| e.name).collect();
        assert_eq!(names, NAMES.to_vec());
        for e in &EFFECTS {
            let mut fx = Effects::default();
            let d = default_effect(e.name, 0.468, 0.225);
            fx.set_json(e.name, &d)
                .unwrap_or_else(|err| panic!("{}: {err}", e.name));
            let back = fx.get_json(e.name).unwrap();
            let keys: Vec<&str> = e.knobs.iter().map(|k| k.key).collect();
            let mut got: Vec<&str> = back.keys().map(|s| s.as_str()).collect();
            got.sort();
            let mut want = keys.clone();
            want.sort();
            assert_eq!(got, want, "{}", e.name);
            assert_eq!(e.rig_only, RIG_ONLY.contains(&e.name), "{}", e.name);
            assert_eq!(e.free_only, FREE_ONLY.contains(&e.name), "{}", e.name);
            for k in e.knobs {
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
