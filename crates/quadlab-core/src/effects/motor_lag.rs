//! `motor_lag`: rotor speeds follow their commands through a first-order lag.
//!
//! ω̇_i = (ω_cmd,i − ω_i)/tau_m (CONTRACT §4), the motor model K/(T·s + 1) of
//! the survey's eq. (21) with unit gain on speed commands. Rotor speeds become
//! states; logs hold the commands.

use super::EffectParams;
use crate::error::Result;
use crate::io::json::{num, Obj};
use serde_json::{Map, Value};

/// Parameters of `motor_lag`.
#[derive(Clone, Debug, PartialEq)]
pub struct MotorLag {
    /// `tau_m`: time constant, s.
    pub tau_m: f64,
}

impl MotorLag {
    /// dω/dt for one rotor (rad/s²).
    #[inline(always)]
    pub fn rate(&self, cmd: f64, w: f64) -> f64 {
        (cmd - w) / self.tau_m
    }
}

impl EffectParams for MotorLag {
    const NAME: &'static str = "motor_lag";
    const KEYS: &'static [&'static str] = &["tau_m"];
    fn read(o: &Obj) -> Result<Self> {
        Ok(MotorLag {
            tau_m: o.f64_where("tau_m", "finite and > 0", |x| x > 0.0)?,
        })
    }
    fn write(&self) -> Map<String, Value> {
        let mut m = Map::new();
        m.insert("tau_m".into(), num(self.tau_m));
        m
    }
    fn to_vec(&self) -> Vec<f64> {
        vec![self.tau_m]
    }
    fn from_vec(v: &[f64]) -> Self {
        MotorLag { tau_m: v[0] }
    }
}
