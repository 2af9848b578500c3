//! What the sliders show for each parameter, effect and controller gain:
//! units, fixed ranges, the equation in the tooltip, and the values an
//! effect starts with when it is switched on. Plain data; checked against
//! the core in tests.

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

/// A base parameter of FORMATS §2.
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

/// One number of a loop of the controller file.
#[derive(Clone, Copy, Debug)]
pub struct Gain {
    pub knob: Knob,
    /// What it does in the loop's law.
    pub help: &'static str,
}

/// One loop of the controller (an object of the controller file).
#[derive(Clone, Copy, Debug)]
pub struct Loop {
    /// Its key in the controller file (`roll`, ..., `position`).
    pub name: &'static str,
    /// The loop's law (control/pid.rs, attitude.rs, position.rs).
    pub law: &'static str,
    pub gains: &'static [Gain],
}

const fn gain(
    key: &'static str,
    unit: &'static str,
    min: f64,
    max: f64,
    log: bool,
    help: &'static str,
) -> Gain {
    Gain {
        knob: knob(key, key, unit, min, max, log),
        help,
    }
}

const ATTITUDE_LAW: &str =
    "Attitude loop (control/attitude.rs, the PID paper's law in angular accelerations):\n\
e = wrap(η_d − η),  η̇_d = clamp((kp/kd)·e, ±max_rate)\n\
ν_d = clamp(W(η)·η̇_d, ±max_rate)   (Euler rates to body rates)\n\
u = kd·(ν_d − ν) + ki·∫(ν_d − ν)·kd/kp dt,   |ki·∫| ≤ i_limit\n\
τ = I·u + ν × (I·ν)\n\
Inside the rate limit, at rest: u = kp·e − kd·ν + ki·∫e dt.";

const ALTITUDE_LAW: &str = "Height loop (control/position.rs):\n\
v_zd = clamp((kp/kd)·(z_d − z), ±max_speed)   (+ a climb-rate feed-forward)\n\
a_z = kd·(v_zd − v_z) + ki·∫(v_zd − v_z)·kd/kp dt,   |ki·∫| ≤ i_limit\n\
a_z ∈ [−max_accel_down, max_accel_up]\n\
T = m·(g + a_z)/(cosφ·cosθ)";

const POSITION_LAW: &str = "Horizontal position loop (control/position.rs), x and y together:\n\
v_d = (kp/kd)·(p_d − p), its length limited to max_speed\n\
a_xy = kd·(v_d − v) + ki·∫(v_d − v)·kd/kp dt,   |ki·∫| ≤ i_limit\n\
|a_xy| ≤ (g + a_z)·tan(max_tilt)\n\
θ_d = atan2(f'_x, f_z),  φ_d = atan2(−f'_y, √(f'_x² + f_z²)),  f = a + (0, 0, g) turned by −ψ";

const KP: &str = "Proportional gain: u = kp·e inside the rate limit (the rate asked is (kp/kd)·e)";
const KI: &str = "Integral gain: u += ki·∫(ẏ_d − ẏ)·kd/kp dt, which at rest is ki·∫e dt (0 turns it off: type it in)";
const KD: &str = "Rate damping: u = kd·(ẏ_d − ẏ), so −kd·ẏ opposes the rate";

const ROLL_PITCH: [Gain; 5] = [
    gain("kp", "(rad/s²)/rad", 1.0, 2000.0, true, KP),
    gain("ki", "(rad/s²)/(rad·s)", 0.1, 2e4, true, KI),
    gain("kd", "(rad/s²)/(rad/s)", 0.5, 100.0, true, KD),
    gain(
        "i_limit",
        "rad/s²",
        0.1,
        1000.0,
        true,
        "Largest |ki·∫| (anti-windup); the integral also holds while the mixer saturates",
    ),
    gain(
        "max_rate",
        "rad/s",
        0.2,
        10.0,
        false,
        "Largest body rate the proportional part asks",
    ),
];

const YAW: [Gain; 5] = [
    gain("kp", "(rad/s²)/rad", 0.1, 500.0, true, KP),
    gain("ki", "(rad/s²)/(rad·s)", 0.01, 5000.0, true, KI),
    gain("kd", "(rad/s²)/(rad/s)", 0.1, 50.0, true, KD),
    gain(
        "i_limit",
        "rad/s²",
        0.01,
        200.0,
        true,
        "Largest |ki·∫| (anti-windup); the integral also holds while the mixer saturates",
    ),
    gain(
        "max_rate",
        "rad/s",
        0.1,
        6.0,
        false,
        "Largest yaw rate the proportional part asks",
    ),
];

const ALTITUDE: [Gain; 7] = [
    gain("kp", "(m/s²)/m", 0.1, 100.0, true, KP),
    gain("ki", "(m/s²)/(m·s)", 0.01, 100.0, true, KI),
    gain("kd", "(m/s²)/(m/s)", 0.1, 50.0, true, KD),
    gain(
        "i_limit",
        "m/s²",
        0.05,
        50.0,
        true,
        "Largest |ki·∫| (anti-windup)",
    ),
    gain(
        "max_speed",
        "m/s",
        0.05,
        5.0,
        false,
        "Largest climb or sink speed the proportional part asks",
    ),
    gain(
        "max_accel_up",
        "m/s²",
        0.1,
        50.0,
        true,
        "Largest upward acceleration asked of the thrust",
    ),
    gain(
        "max_accel_down",
        "m/s²",
        0.1,
        20.0,
        true,
        "Largest downward acceleration asked (the thrust never goes below 0)",
    ),
];

const POSITION: [Gain; 6] = [
    gain("kp", "(m/s²)/m", 0.1, 100.0, true, KP),
    gain("ki", "(m/s²)/(m·s)", 0.01, 100.0, true, KI),
    gain("kd", "(m/s²)/(m/s)", 0.1, 50.0, true, KD),
    gain(
        "i_limit",
        "m/s²",
        0.05,
        50.0,
        true,
        "Largest |ki·∫| per axis (anti-windup); it holds while the tilt limit cuts",
    ),
    gain(
        "max_speed",
        "m/s",
        0.05,
        5.0,
        false,
        "Largest horizontal speed the proportional part asks (along the line to the target)",
    ),
    gain(
        "max_tilt",
        "rad",
        0.05,
        1.35,
        false,
        "Largest tilt asked by the position loop and by the sticks (< 1.4 rad)",
    ),
];

/// The controller's loops, in the controller file's order.
pub const LOOPS: [Loop; 5] = [
    Loop {
        name: "roll",
        law: ATTITUDE_LAW,
        gains: &ROLL_PITCH,
    },
    Loop {
        name: "pitch",
        law: ATTITUDE_LAW,
        gains: &ROLL_PITCH,
    },
    Loop {
        name: "yaw",
        law: ATTITUDE_LAW,
        gains: &YAW,
    },
    Loop {
        name: "altitude",
        law: ALTITUDE_LAW,
        gains: &ALTITUDE,
    },
    Loop {
        name: "position",
        law: POSITION_LAW,
        gains: &POSITION,
    },
];

/// An effect of FORMATS §4, as its file in the core declares it.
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

    fn controller_loop(name: &str) -> Option<&'static Loop> {
        LOOPS.iter().find(|l| l.name == name)
    }

    impl Loop {
        fn gain(&self, key: &str) -> Option<&'static Gain> {
            self.gains.iter().find(|g| g.knob.key == key)
        }
    }

    #[test]
    fn every_key_of_the_controller_file_has_a_fixed_slider() {
        let v = quadlab_core::control::ControllerConfig::for_vehicle(&Params::default()).to_value();
        let mut loops = 0;
        let mut check = |name: &str, obj: &serde_json::Map<String, Value>| {
            let l = controller_loop(name).unwrap_or_else(|| panic!("no loop {name}"));
            let mut keys: Vec<&str> = obj.keys().map(|k| k.as_str()).collect();
            keys.sort();
            let mut want: Vec<&str> = l.gains.iter().map(|g| g.knob.key).collect();
            want.sort();
            assert_eq!(keys, want, "{name}");
            for g in l.gains {
                let k = g.knob;
                assert!(
                    k.min > 0.0 && k.min < k.max && !k.unit.is_empty(),
                    "{name}.{}",
                    k.key
                );
            }
            loops += 1;
        };
        for (name, o) in v["attitude"].as_object().unwrap() {
            check(name, o.as_object().unwrap());
        }
        for name in ["altitude", "position"] {
            check(name, v[name].as_object().unwrap());
        }
        assert_eq!(loops, LOOPS.len());
    }

    #[test]
    fn every_preset_s_default_gains_sit_inside_their_sliders() {
        let mut vehicles: Vec<Params> = quadlab_core::model::presets::names()
            .into_iter()
            .map(|n| Params::preset(n).unwrap())
            .collect();
        // A 35 g vehicle (the Crazyflie's size): the fastest loops.
        let mut small = Params::default();
        small.mass = 0.035;
        small.arm = 0.046;
        small.inertia = [1.66e-5, 1.66e-5, 2.93e-5];
        small.k = 1.9e-8;
        small.b = 1.2e-10;
        vehicles.push(small);
        for p in vehicles {
            let v = quadlab_core::control::ControllerConfig::for_vehicle(&p).to_value();
            let objs = [
                ("roll", &v["attitude"]["roll"]),
                ("pitch", &v["attitude"]["pitch"]),
                ("yaw", &v["attitude"]["yaw"]),
                ("altitude", &v["altitude"]),
                ("position", &v["position"]),
            ];
            for (name, o) in objs {
                let l = controller_loop(name).unwrap();
                for (key, x) in o.as_object().unwrap() {
                    let k = l.gain(key).unwrap().knob;
                    let x = x.as_f64().unwrap();
                    assert!(
                        x >= k.min && x <= k.max,
                        "{}: {name}.{key} = {x} outside [{}, {}]",
                        p.name.as_deref().unwrap_or("small"),
                        k.min,
                        k.max
                    );
                }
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
