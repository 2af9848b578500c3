//! `motor_imbalance`: one rotor gives more (or less) thrust than the others.
//!
//! Rotor `motor` has thrust coefficient k·(1 + delta) (FORMATS §4): a worn
//! propeller or a weak motor. Thrust only: the yaw moment is unchanged.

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
}

impl MotorImbalance {
    /// Per-rotor thrust factors (index 0 is rotor 1).
    #[inline(always)]
    pub fn factors(&self) -> [f64; 4] {
        let mut f = [1.0; 4];
        f[self.motor - 1] = 1.0 + self.delta;
        f
    }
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
        "One rotor gives more (or less) thrust.\nk_motor = k·(1 + δ)  (yaw torque unchanged)";
    const CAUSE: &'static str =
        "One rotor gives a different thrust from the others (motor imbalance)";
    fn read(o: &Obj) -> Result<Self> {
        let m = o.f64("motor")?;
        if !(m.fract() == 0.0 && (1.0..=4.0).contains(&m)) {
            return Err(o.err("motor", format!("must be a rotor number 1..4, found {m}")));
        }
        Ok(MotorImbalance {
            motor: m as usize,
            delta: Self::KEYS[1].read_f64(o)?,
        })
    }
    fn write(&self) -> Map<String, Value> {
        let mut m = Map::new();
        m.insert("motor".into(), Value::from(self.motor as u64));
        m.insert("delta".into(), num(self.delta));
        m
    }
    fn to_vec(&self) -> Vec<f64> {
        vec![self.motor as f64, self.delta]
    }
    fn from_vec(v: &[f64]) -> Self {
        MotorImbalance {
            motor: (v[0].round() as usize).clamp(1, 4),
            delta: v[1],
        }
    }
    fn check(&self, _v: &Vehicle) -> Option<(&'static str, String)> {
        None
    }
    fn typical(_v: &Vehicle) -> Self {
        MotorImbalance {
            motor: 1,
            delta: 0.05,
        }
    }
    /// One candidate per rotor; |δ| ≤ 0.5: a rotor that lost half its
    /// thrust, or gained half, is a different vehicle.
    fn search(_v: &Vehicle, s: &Sight) -> Search {
        if !s.rotors_on {
            return Err("the rotors are off".into());
        }
        Ok((1..=4)
            .map(|motor| Spec {
                qualifier: Some(format!("rotor {motor}")),
                template: vec![motor as f64, 0.0],
                ..Spec::axes(2, &[1], 0.05, -0.5, 0.5, 0.0)
            })
            .collect())
    }
    /// No term of its own: the rotor's k is changed in the rotor map
    /// ([`crate::model::rotor::thrust_coefficients`]).
    fn pack(&self, _v: &Vehicle, _rig: Rig) -> Option<Pack<f64>> {
        None
    }
}
