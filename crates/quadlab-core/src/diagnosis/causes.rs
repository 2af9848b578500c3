//! Wrong values in the baseline as causes (FORMATS §5): `mass`, `k`,
//! `b`, `inertia` and `arm`, each a candidate that competes with the
//! effects on the same held-out gain. The commonest reason a simulation and
//! a vehicle disagree is not a missing effect but a number of the
//! parameters file that is off: a battery heavier than weighed, a k fitted
//! on another propeller.
//!
//! Each searches its value from the baseline's, within a factor of two
//! either way: a mass or a thrust coefficient off by more than that is a
//! different vehicle, not a wrong number.

use crate::effects::{Sight, Spec};
use crate::model::Params;

/// A baseline parameter that a diagnosis may find off.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Param {
    Mass,
    K,
    B,
    Inertia,
    Arm,
}

/// Every parameter cause, in the contract's order.
pub const PARAMS: [Param; 5] = [Param::Mass, Param::K, Param::B, Param::Inertia, Param::Arm];

impl Param {
    /// The contract's key.
    pub fn name(self) -> &'static str {
        match self {
            Param::Mass => "mass",
            Param::K => "k",
            Param::B => "b",
            Param::Inertia => "inertia",
            Param::Arm => "arm",
        }
    }

    /// The parameter cause of that name.
    pub fn of(name: &str) -> Option<Param> {
        PARAMS.iter().copied().find(|p| p.name() == name)
    }

    /// The value in `p`, as a flat vector.
    pub fn get(self, p: &Params) -> Vec<f64> {
        match self {
            Param::Mass => vec![p.mass],
            Param::K => vec![p.k],
            Param::B => vec![p.b],
            Param::Inertia => p.inertia.to_vec(),
            Param::Arm => vec![p.arm],
        }
    }

    /// Set the value in `p` from a flat vector.
    pub fn set(self, p: &mut Params, v: &[f64]) {
        match self {
            Param::Mass => p.mass = v[0],
            Param::K => p.k = v[0],
            Param::B => p.b = v[0],
            Param::Inertia => p.inertia = [v[0], v[1], v[2]],
            Param::Arm => p.arm = v[0],
        }
    }

    /// The diagnosis' sentence when it is the cause.
    pub fn cause(self) -> &'static str {
        match self {
            Param::Mass => "The vehicle's mass is not the parameters file's: the thrust that holds it up says it is (mass)",
            Param::K => "The rotors give a different thrust per squared speed than the parameters file's thrust coefficient (k)",
            Param::B => "The rotors' drag torque per squared speed is not the parameters file's (b)",
            Param::Inertia => "The vehicle turns as a body of other moments of inertia than the parameters file's (inertia)",
            Param::Arm => "The rotors' lever arm is not the parameters file's (arm)",
        }
    }

    /// How a diagnosis fits it on a log, or why the log cannot show it.
    pub fn search(self, base: &Params, s: &Sight) -> std::result::Result<Spec, String> {
        let rotor_moments = |s: &Sight| {
            if !s.rotors_on {
                Err("the rotors are off".to_string())
            } else if !s.turns && !s.moves {
                Err("the log measures no angle, rate, position or velocity".to_string())
            } else {
                Ok(())
            }
        };
        match self {
            Param::Mass => {
                if !s.moves {
                    return Err("the log measures no position or velocity the mass moves".into());
                }
            }
            Param::K | Param::Arm => rotor_moments(s)?,
            Param::B => {
                rotor_moments(s)?;
                if !s.free_axes.contains(&2) {
                    return Err("the rig holds the yaw the drag torque turns".into());
                }
                if base.b <= 0.0 {
                    return Err("the baseline has no drag torque (b = 0) to scale".into());
                }
            }
            Param::Inertia => {
                if !s.turns && !s.moves {
                    return Err("the log measures no angle or rate".into());
                }
            }
        }
        let v = self.get(base);
        let free: Vec<usize> = match self {
            Param::Inertia => s.free_axes.clone(),
            _ => vec![0],
        };
        Ok(Spec {
            qualifier: None,
            template: v.clone(),
            scale: free.iter().map(|&j| 0.05 * v[j]).collect(),
            lower: free.iter().map(|&j| 0.5 * v[j]).collect(),
            upper: free.iter().map(|&j| 2.0 * v[j]).collect(),
            starts: vec![free.iter().map(|&j| v[j]).collect()],
            free,
            tie: None,
            spread: None,
        })
    }
}
