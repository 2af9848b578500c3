//! `motor_imbalance`: one rotor, or two, give more (or less) thrust than the
//! others.
//!
//! Rotor `motor` has thrust coefficient k·(1 + delta) (FORMATS §4): a worn
//! propeller or a weak motor. Thrust only: the yaw moment is unchanged.
//! quadlab's extension: a second rotor with k·(1 + delta_2), for two
//! damaged propellers at once. The contract makes an unknown key of an
//! effect an error and keeps unknown top-level keys, so a parameters file
//! holds it at the top level, `"motor_imbalance_2": {"motor", "delta"}`
//! ([`SECOND_KEY`], read and written by [`crate::model::Params`]); the
//! effect's own keys stay the contract's, with the rotor of the larger
//! change. A diagnosis report names both in the effect's params (`motor`,
//! `delta`, `motor_2`, `delta_2`).
//!
//! quadlab's second extension: `"motor_imbalance_torque": true` at the top
//! level ([`TORQUE_KEY`]) makes the changed rotors' drag torque change with
//! their thrust, b·(1 + delta), as a damaged propeller's does (thrust and
//! torque both fall with its disc), and as a rotor does that turns slower
//! than its logged command says: with ω_true² = (1 + δ)·ω_logged², both
//! k·ω² and b·ω² scale by 1 + δ. A program that knows only the contract
//! reads the thrust change and ignores the torque's. A report names it in
//! the effect's params (`"torque": true`).

use super::effect::*;
use crate::error::Result;
use crate::json::{num, Obj};
use crate::rigs::Rig;
use serde_json::{Map, Value};

/// Parameters of `motor_imbalance`.
#[derive(Clone, Debug, PartialEq)]
pub struct MotorImbalance {
    /// `motor`: 1..4.
    pub motor: usize,
    /// `delta`: relative change of that rotor's k.
    pub delta: f64,
    /// `motor_2`: a second rotor, 1..4 (its change is 0 unless `delta_2`).
    pub motor_2: usize,
    /// `delta_2`: relative change of the second rotor's k.
    pub delta_2: f64,
    /// Whether the changed rotors' drag torque b changes with their k
    /// ([`TORQUE_KEY`]).
    pub torque: bool,
}

impl MotorImbalance {
    /// Per-rotor thrust factors (index 0 is rotor 1).
    #[inline(always)]
    pub fn factors(&self) -> [f64; 4] {
        let mut f = [1.0; 4];
        f[self.motor - 1] *= 1.0 + self.delta;
        f[self.motor_2 - 1] *= 1.0 + self.delta_2;
        f
    }

    /// Per-rotor drag-torque factors: the thrust factors with
    /// [`TORQUE_KEY`], else 1 (the contract's thrust-only change).
    #[inline(always)]
    pub fn torque_factors(&self) -> [f64; 4] {
        if self.torque {
            self.factors()
        } else {
            [1.0; 4]
        }
    }

    /// One rotor changed by `delta` (the contract's v2 effect).
    pub fn one(motor: usize, delta: f64) -> MotorImbalance {
        MotorImbalance {
            motor,
            delta,
            motor_2: motor % 4 + 1,
            delta_2: 0.0,
            torque: false,
        }
    }

    /// The parameters file's [`TORQUE_KEY`]: a boolean.
    pub fn read_torque(&mut self, o: &Obj, v: &Value) -> Result<()> {
        match v {
            Value::Bool(b) => {
                self.torque = *b;
                Ok(())
            }
            other => Err(o.err(TORQUE_KEY, format!("must be true or false, found {other}"))),
        }
    }

    /// Why a second rotor that is the first is refused in a file (in the
    /// model the two changes would compound).
    fn same_rotor_twice(&self) -> Option<String> {
        (self.has_second() && self.motor_2 == self.motor).then(|| {
            format!(
                "must differ from effects.motor_imbalance.motor ({})",
                self.motor
            )
        })
    }

    /// (rotor, δ) of the larger change, and of the other when a second
    /// rotor is changed.
    pub fn ordered(&self) -> ((usize, f64), Option<(usize, f64)>) {
        let a = (self.motor, self.delta);
        let b = (self.motor_2, self.delta_2);
        match (self.has_second(), self.delta_2.abs() > self.delta.abs()) {
            (false, _) => (a, None),
            (true, false) => (a, Some(b)),
            (true, true) => (b, Some(a)),
        }
    }

    /// The second rotor from the parameters file's [`SECOND_KEY`] object.
    pub fn read_second(&mut self, o: &Obj) -> Result<()> {
        o.only(&["motor", "delta"])?;
        self.motor_2 = rotor_of(o, "motor")?;
        self.delta_2 = Self::KEYS[1].read_f64(o)?;
        match self.same_rotor_twice() {
            Some(why) => Err(o.err("motor", why)),
            None => Ok(()),
        }
    }

    /// The parameters file's [`SECOND_KEY`] object, when a second rotor is
    /// changed.
    pub fn second_json(&self) -> Option<Map<String, Value>> {
        self.ordered().1.map(rotor_json)
    }

    /// Whether a second rotor is changed too.
    pub fn has_second(&self) -> bool {
        self.delta_2 != 0.0
    }
}

/// The pairs of rotors side by side (rotor i sits at azimuth (i − 1)·90°,
/// plus 45° in the x layout: FORMATS §1).
pub const NEIGHBOURS: [(usize, usize); 4] = [(1, 2), (2, 3), (3, 4), (1, 4)];

/// The pairs of opposite rotors, each pair spinning the same way.
pub const OPPOSITES: [(usize, usize); 2] = [(1, 3), (2, 4)];

/// The top-level key of a parameters file that holds the second rotor.
pub const SECOND_KEY: &str = "motor_imbalance_2";

/// What the torque form of the effect means, in a report's explanation.
pub const TORQUE_CAUSE: &str = "A rotor gives a different thrust from the others, and a drag torque changed with it, as a cut or damaged propeller does (motor imbalance with its torque)";

/// The top-level key of a parameters file that makes the changed rotors'
/// drag torque change with their thrust.
pub const TORQUE_KEY: &str = "motor_imbalance_torque";

/// `{"motor": m, "delta": d}`.
fn rotor_json((motor, delta): (usize, f64)) -> Map<String, Value> {
    let mut m = Map::new();
    m.insert("motor".into(), Value::from(motor as u64));
    m.insert("delta".into(), num(delta));
    m
}

/// A rotor number 1..4 read from key `key`, or an error naming it.
fn rotor_of(o: &Obj, key: &str) -> Result<usize> {
    let m = o.f64(key)?;
    if !(m.fract() == 0.0 && (1.0..=4.0).contains(&m)) {
        return Err(o.err(key, format!("must be a rotor number 1..4, found {m}")));
    }
    Ok(m as usize)
}

impl Effect for MotorImbalance {
    const NAME: &'static str = "motor_imbalance";
    const KEYS: &'static [Key] = &[
        Key {
            name: "motor",
            symbol: "rotor",
            unit: "",
            shape: Shape::Rotor,
            slider: (1.0, 4.0),
            log: false,
            valid: Valid::Positive,
            help: "Which rotor (1..4, the contract's numbering).",
        },
        Key {
            name: "delta",
            symbol: "δ",
            unit: "",
            shape: Shape::Scalar,
            slider: (-0.5, 1.0),
            log: false,
            valid: Valid::Above(-1.0),
            help: "Relative change of that rotor's thrust coefficient.",
        },
    ];
    const APPLIES: Applies = Applies::Both;
    const SUMMARY: &'static str =
        "One rotor (or two) gives more (or less) thrust.\nk_motor = k·(1 + δ), k_motor₂ = k·(1 + δ₂)  (yaw torque unchanged; b·(1 + δ) too with motor_imbalance_torque)";
    const CAUSE: &'static str =
        "A rotor gives a different thrust from the others (motor imbalance)";
    fn read(o: &Obj) -> Result<Self> {
        let motor = rotor_of(o, "motor")?;
        Ok(MotorImbalance::one(motor, Self::KEYS[1].read_f64(o)?))
    }
    /// The contract's keys, of the rotor of the larger change, and where a
    /// second rotor is changed `motor_2` and `delta_2` (a report's params;
    /// a parameters file moves them to [`SECOND_KEY`]).
    fn write(&self) -> Map<String, Value> {
        let (first, second) = self.ordered();
        let mut m = rotor_json(first);
        if let Some((motor, delta)) = second {
            m.insert("motor_2".into(), Value::from(motor as u64));
            m.insert("delta_2".into(), num(delta));
        }
        if self.torque {
            m.insert("torque".into(), Value::Bool(true));
        }
        m
    }
    /// The keys, then the second rotor and the torque flag (1 or 0), which
    /// the file holds at the top level.
    fn to_vec(&self) -> Vec<f64> {
        vec![
            self.motor as f64,
            self.delta,
            self.motor_2 as f64,
            self.delta_2,
            f64::from(u8::from(self.torque)),
        ]
    }
    fn from_vec(v: &[f64]) -> Self {
        let rotor = |x: f64| (x.round() as usize).clamp(1, 4);
        let mut m = MotorImbalance::one(rotor(v[0]), v[1]);
        if let [_, _, m2, d2, ..] = *v {
            m.motor_2 = rotor(m2);
            m.delta_2 = d2;
        }
        m.torque = v.get(4).is_some_and(|&t| t != 0.0);
        m
    }
    fn check(&self, _v: &Vehicle) -> Option<(&'static str, String)> {
        None
    }
    fn typical(_v: &Vehicle) -> Self {
        MotorImbalance::one(1, 0.05)
    }
    /// One candidate per rotor and one per pair of neighbouring rotors;
    /// |δ| ≤ 0.5: a rotor that lost half its thrust, or gained half, is a
    /// different vehicle. A pair is two damaged propellers, so both its δ
    /// are ≤ 0 (a fit that ends at 0 is one rotor, and at a bound).
    ///
    /// Two opposite rotors are a candidate in the torque form only. Their
    /// thrust changes move the hover's total thrust and its moment about
    /// their diagonal only, as a wrong k with one weak rotor does, so a
    /// thrust-only pair of them would stand in for a wrong k. Two damaged
    /// propellers that spin the same way also lose drag torque the same
    /// way, τz = −s·b·δ·ω² each (FORMATS §1): a yaw moment that neither a
    /// wrong k nor one rotor leaves. The diagnosis keeps the pair the
    /// hover balance points to, on a log without roll or pitch
    /// ([`crate::diagnosis::candidates::balance_pair`],
    /// [`crate::diagnosis::candidates::balance_opposite`]).
    fn search(_v: &Vehicle, s: &Sight) -> Search {
        if !s.rotors_on {
            return Err("the rotors are off".into());
        }
        let one = (1..=4).map(|motor| {
            let m = MotorImbalance::one(motor, 0.0);
            Spec {
                qualifier: Some(format!("rotor {motor}")),
                template: m.to_vec(),
                ..Spec::axes(5, &[1], 0.05, -0.5, 0.5, 0.0)
            }
        });
        let two = NEIGHBOURS.iter().map(|&(a, b)| Spec {
            qualifier: Some(format!("rotors {a} and {b}")),
            template: vec![a as f64, 0.0, b as f64, 0.0, 0.0],
            starts: vec![vec![-0.05, -0.05]],
            ..Spec::axes(5, &[1, 3], 0.05, -0.5, 0.0, 0.0)
        });
        let opposite = OPPOSITES.iter().map(|&(a, b)| Spec {
            qualifier: Some(format!("rotors {a} and {b}, with their torque")),
            template: vec![a as f64, 0.0, b as f64, 0.0, 1.0],
            starts: vec![vec![-0.05, -0.05]],
            ..Spec::axes(5, &[1, 3], 0.05, -0.5, 0.0, 0.0)
        });
        Ok(one.chain(two).chain(opposite).collect())
    }
    /// No term of its own: the rotor's k is changed in the rotor map
    /// ([`crate::model::rotor::thrust_coefficients`]).
    fn pack(&self, _v: &Vehicle, _rig: Rig) -> Option<Pack<f64>> {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Params;
    use serde_json::json;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    /// A parameters file with `imbalance` as its motor_imbalance and, if
    /// given, `second` at the top level.
    fn params(imbalance: Value, second: Option<Value>) -> crate::Result<Params> {
        let mut v = json!({"mass": 1.0, "arm": 0.2, "k": 1e-5, "b": 1e-7,
            "inertia": [0.01, 0.01, 0.02], "effects": {"motor_imbalance": imbalance}});
        if let Some(s) = second {
            v[SECOND_KEY] = s;
        }
        Params::from_value(&v, "p.json")
    }

    fn factors(p: &Params) -> [f64; 4] {
        p.effects.motor_imbalance.as_ref().unwrap().factors()
    }

    #[test]
    fn a_contract_file_with_one_rotor_reads_and_writes_back_unchanged() {
        let m = json!({"motor": 3, "delta": -0.1});
        let p = params(m.clone(), None).unwrap();
        assert_eq!(factors(&p), [1.0, 1.0, 0.9, 1.0]);
        let v = p.to_value();
        assert_eq!(v["effects"]["motor_imbalance"], m);
        assert!(v.get(SECOND_KEY).is_none());
    }

    #[test]
    fn two_rotors_scale_their_own_thrust_and_the_file_keeps_the_contracts_keys() {
        let p = params(
            json!({"motor": 1, "delta": -0.05}),
            Some(json!({"motor": 2, "delta": -0.2})),
        )
        .unwrap();
        assert_eq!(factors(&p), [0.95, 0.8, 1.0, 1.0]);
        // The effect holds the contract's keys, of the larger change; the
        // other rotor is the top-level key, which other programs ignore.
        let v = p.to_value();
        assert_eq!(
            v["effects"]["motor_imbalance"],
            json!({"motor": 2, "delta": -0.2})
        );
        assert_eq!(v[SECOND_KEY], json!({"motor": 1, "delta": -0.05}));
        assert_eq!(
            factors(&Params::from_value(&v, "again").unwrap()),
            factors(&p)
        );
        // A report names both.
        let w = Value::Object(p.effects.motor_imbalance.as_ref().unwrap().write());
        assert_eq!(
            w,
            json!({"motor": 2, "delta": -0.2, "motor_2": 1, "delta_2": -0.05})
        );
        let m = p.effects.motor_imbalance.clone().unwrap();
        assert_eq!(MotorImbalance::from_vec(&m.to_vec()), m);
    }

    #[test]
    fn a_damaged_propellers_torque_flag_sits_at_the_top_level_and_reads_back() {
        let mut v = plain_file();
        v[TORQUE_KEY] = json!(true);
        let p = Params::from_value(&v, "p.json").unwrap();
        let m = p.effects.motor_imbalance.clone().unwrap();
        assert!(m.torque);
        assert_eq!(m.torque_factors(), m.factors());
        // The file keeps the contract's keys in the effect; the flag is a
        // top-level key, which other programs ignore.
        let back = p.to_value();
        assert_eq!(
            back["effects"]["motor_imbalance"],
            json!({"motor": 3, "delta": -0.2})
        );
        assert_eq!(back[TORQUE_KEY], json!(true));
        assert_eq!(Params::from_value(&back, "again").unwrap(), p);
        // A report names it; the flat vector keeps it.
        assert_eq!(
            Value::Object(m.write()),
            json!({"motor": 3, "delta": -0.2, "torque": true})
        );
        assert_eq!(MotorImbalance::from_vec(&m.to_vec()), m);
        // Without the flag the torque is the contract's, unchanged.
        let plain = params(json!({"motor": 3, "delta": -0.2}), None).unwrap();
        let plain = plain.effects.motor_imbalance.unwrap();
        assert_eq!(plain.torque_factors(), [1.0; 4]);
        assert!(Params::from_value(&plain_file(), "p.json")
            .unwrap()
            .to_value()
            .get(TORQUE_KEY)
            .is_none());
    }

    fn plain_file() -> Value {
        json!({"mass": 1.0, "arm": 0.2, "k": 1e-5, "b": 1e-7,
            "inertia": [0.01, 0.01, 0.02],
            "effects": {"motor_imbalance": {"motor": 3, "delta": -0.2}}})
    }

    #[test]
    fn a_torque_flag_needs_the_effect_and_a_boolean_and_stays_out_of_the_effect() {
        let mut v = plain_file();
        v[TORQUE_KEY] = json!("yes");
        let e = Params::from_value(&v, "p.json").unwrap_err().to_string();
        assert!(e.contains(TORQUE_KEY) && e.contains("true or false"), "{e}");
        let mut v = plain_file();
        v["effects"] = json!({});
        v[TORQUE_KEY] = json!(true);
        let e = Params::from_value(&v, "p.json").unwrap_err().to_string();
        assert!(
            e.contains(TORQUE_KEY) && e.contains("effects.motor_imbalance"),
            "{e}"
        );
        let mut v = plain_file();
        v["effects"]["motor_imbalance"]["torque"] = json!(true);
        let e = Params::from_value(&v, "p.json").unwrap_err().to_string();
        assert!(
            e.contains("effects.motor_imbalance") && e.contains("unknown key"),
            "{e}"
        );
    }

    #[test]
    fn a_second_rotor_needs_the_first_and_another_rotor_and_stays_out_of_the_effect() {
        let err = |m: Value, s: Option<Value>| params(m, s).unwrap_err().to_string();
        let one = json!({"motor": 1, "delta": -0.1});
        let e = err(one.clone(), Some(json!({"motor": 1, "delta": -0.1})));
        assert!(
            e.contains("motor_imbalance_2.motor") && e.contains("differ"),
            "{e}"
        );
        let e = err(one.clone(), Some(json!({"motor": 5, "delta": -0.1})));
        assert!(
            e.contains("motor_imbalance_2.motor") && e.contains("1..4"),
            "{e}"
        );
        let e = err(one.clone(), Some(json!({"motor": 2})));
        assert!(e.contains("motor_imbalance_2.delta"), "{e}");
        let e = err(
            json!({"motor": 1, "delta": -0.1, "motor_2": 2, "delta_2": -0.1}),
            None,
        );
        assert!(
            e.contains("effects.motor_imbalance") && e.contains("unknown key"),
            "{e}"
        );
        let v = json!({"mass": 1.0, "arm": 0.2, "k": 1e-5, "b": 1e-7,
            "inertia": [0.01, 0.01, 0.02], SECOND_KEY: {"motor": 2, "delta": -0.1}});
        let e = Params::from_value(&v, "p.json").unwrap_err().to_string();
        assert!(
            e.contains("motor_imbalance_2") && e.contains("effects.motor_imbalance"),
            "{e}"
        );
    }
}
