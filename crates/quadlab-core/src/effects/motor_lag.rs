//! `motor_lag`: rotor speeds follow their commands through a first-order lag.
//!
//! ω̇_i = (ω_cmd,i − ω_i)/tau_m (FORMATS §4), the motor model K/(T·s + 1) of
//! the survey's eq. (21) with unit gain on speed commands. Rotor speeds become
//! states; logs hold the commands.

use super::effect::*;
use crate::error::Result;
use crate::json::{num, Obj};
use crate::lanes::Real;
use crate::rigs::Rig;
use serde_json::{Map, Value};

/// Parameters of `motor_lag`.
#[derive(Clone, Debug, PartialEq)]
pub struct MotorLag {
    /// `tau_m`: time constant, s.
    pub tau_m: f64,
}

impl MotorLag {
    /// dω/dt of one rotor (rad/s²), with the reciprocal of tau_m
    /// precomputed ([`Effect::pack`]).
    #[inline(always)]
    pub fn rate_of<T: Real>(inv_tau_m: T, cmd: T, w: T) -> T {
        (cmd - w) * inv_tau_m
    }
}

impl Effect for MotorLag {
    const NAME: &'static str = "motor_lag";
    const KEYS: &'static [Key] = &[Key {
        name: "tau_m",
        symbol: "τ_m",
        unit: "s",
        shape: Shape::Scalar,
        slider: (0.001, 1.0),
        log: true,
        valid: Valid::Positive,
        help: "Time constant of the motors' first-order response.",
    }];
    const APPLIES: Applies = Applies::Both;
    const SUMMARY: &'static str =
        "First-order motors: rotor speeds become states.\nω̇_i = (ω_cmd,i − ω_i)/τ_m";
    const CAUSE: &'static str = "The rotor speeds lag their commands (first-order motor dynamics)";
    fn read(o: &Obj) -> Result<Self> {
        Ok(MotorLag {
            tau_m: Self::KEYS[0].read_f64(o)?,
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
    fn check(&self, _v: &Vehicle) -> Option<(&'static str, String)> {
        None
    }
    fn typical(_v: &Vehicle) -> Self {
        MotorLag { tau_m: 0.05 }
    }
    /// 1 ms ≤ tau_m ≤ 0.3 s: a propeller motor slower than that could not
    /// hold a vehicle level. Measured rotor speeds leave nothing to lag.
    /// The starts cover that range in half decades, from 3 ms: a lag of a
    /// third of a sample (3 ms at 100 Hz) otherwise has no start below 10 ms
    /// and its fit stays there, worse than no lag at all. Four starts are a
    /// grid: the two that predict the training windows best are fitted.
    fn search(_v: &Vehicle, s: &Sight) -> Search {
        if !s.rotors_on || !s.commands_vary {
            return Err("the rotor commands do not change".into());
        }
        if s.measured_rotors {
            return Err(
                "the log measures the rotor speeds (wm1..wm4): they drive the model".into(),
            );
        }
        Ok(vec![Spec::scalar(
            0.02,
            1e-3,
            0.3,
            &[0.003, 0.01, 0.03, 0.1],
        )])
    }
    /// 1/tau_m: the rotor states' rate per unit of speed error.
    fn pack(&self, _v: &Vehicle, _rig: Rig) -> Option<Pack<f64>> {
        Some([1.0 / self.tau_m, 0.0, 0.0, 0.0])
    }
}
