//! `motor_imbalance`: one rotor gives more (or less) thrust than the others.
//!
//! Rotor `motor` has thrust coefficient k·(1 + delta) (CONTRACT §4): a worn
//! propeller or a weak motor. Thrust only: the yaw moment is unchanged.

use super::EffectParams;
use crate::error::Result;
use crate::io::json::{num, Obj};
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

impl EffectParams for MotorImbalance {
    const NAME: &'static str = "motor_imbalance";
    const KEYS: &'static [&'static str] = &["motor", "delta"];
    fn read(o: &Obj) -> Result<Self> {
        let m = o.f64("motor")?;
        if !(m.fract() == 0.0 && (1.0..=4.0).contains(&m)) {
            return Err(o.err("motor", format!("must be a rotor number 1..4, found {m}")));
        }
        Ok(MotorImbalance {
            motor: m as usize,
            delta: o.f64_where("delta", "finite and > -1", |x| x > -1.0)?,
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
}
