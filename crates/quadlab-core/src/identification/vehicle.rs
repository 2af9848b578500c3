//! What a fit means for the vehicle: the parameter of FORMATS §2 that a
//! fit's estimates replace. One place for the page's "apply to the model",
//! `quadlab fit --out-params` and each draw of a Monte Carlo:
//!
//! | kind | replaces |
//! | --- | --- |
//! | `thrust-pwm` | the pwm line `pwm.kHa`, `pwm.kHb` (f = kHa·pwm + kHb) |
//! | `thrust-speed` | `k` (f = k·ω²) |
//! | `torque-speed` | `b` (τ = b·ω²) |
//! | `drag-power` | `b` = k_D (the drag torque k_D·ω² is the yaw torque b·ω²) |
//! | `torque-thrust` | `R_H`, and b = R_H·k (τ = R_H·f = R_H·k·ω²) |
//! | `inertia-step` | the fitted axis of `inertia` |
//! | `motor-step` | `effects.motor_lag.tau_m` = T |
//!
//! The other kinds (`thrust-pwm2`, `motor-constants`, `power`) have no
//! parameter of the vehicle. Every value but the pwm line's must be finite
//! and > 0.

use super::{Axis, FitReport, Kind};
use crate::effects::MotorLag;
use crate::error::{Error, Result};
use crate::model::PwmLine;
use crate::Params;

/// A fit's estimates as a change of the vehicle's parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum VehicleChange {
    /// `thrust-pwm`: the pwm line.
    PwmLine(PwmLine),
    /// `thrust-speed`: k (N·s²).
    K(f64),
    /// `torque-speed`: b (N·m·s²).
    B(f64),
    /// `drag-power`: b = k_D (N·m·s²).
    DragB(f64),
    /// `torque-thrust`: R_H (m), and b = R_H·k.
    RH(f64),
    /// `inertia-step`: one component of the inertia (kg·m²).
    Inertia { axis: Axis, value: f64 },
    /// `motor-step`: `motor_lag` with tau_m = T (s).
    MotorLag(f64),
}

impl VehicleChange {
    /// The change of a `kind` fit whose estimates `get` gives by name
    /// (`names`: all of them, for the message when one is missing); `axis`
    /// is the one an `inertia-step` fit names.
    pub fn of(
        kind: Kind,
        axis: Option<Axis>,
        get: impl Fn(&str) -> Option<f64>,
        names: impl Fn() -> String,
    ) -> Result<VehicleChange> {
        let k = kind.name();
        let value = |name: &str| -> Result<f64> {
            get(name).ok_or_else(|| {
                Error::msg(format!(
                    "{k} fit: no estimate '{name}' (estimates: {})",
                    names()
                ))
            })
        };
        let positive = |name: &str| -> Result<f64> {
            let v = value(name)?;
            if v.is_finite() && v > 0.0 {
                Ok(v)
            } else {
                Err(Error::msg(format!("{k} fit: {name} = {v} is not > 0")))
            }
        };
        Ok(match kind {
            Kind::ThrustPwm => VehicleChange::PwmLine(PwmLine {
                kha: value("kHa")?,
                khb: value("kHb")?,
            }),
            Kind::ThrustSpeed => VehicleChange::K(positive("k")?),
            Kind::TorqueSpeed => VehicleChange::B(positive("b")?),
            Kind::DragPower => VehicleChange::DragB(positive("k_D")?),
            Kind::TorqueThrust => VehicleChange::RH(positive("R_H")?),
            Kind::InertiaStep => {
                let axis = axis.ok_or_else(|| {
                    Error::msg(
                        "inertia-step fit: which inertia component? the fit names no axis (give --axis x|y|z, or # axis: / # rig: in the file)",
                    )
                })?;
                VehicleChange::Inertia {
                    axis,
                    value: positive("I")?,
                }
            }
            Kind::MotorStep => VehicleChange::MotorLag(positive("T")?),
            Kind::ThrustPwm2 | Kind::MotorConstants | Kind::Power => {
                return Err(Error::msg(format!(
                    "{k} has no key in the parameters file (FORMATS §2){}",
                    if kind == Kind::ThrustPwm2 {
                        "; the file's pwm line is thrust-pwm"
                    } else {
                        ""
                    }
                )))
            }
        })
    }

    /// Make the change in `p`.
    pub fn apply(&self, p: &mut Params) {
        match *self {
            VehicleChange::PwmLine(line) => p.pwm = Some(line),
            VehicleChange::K(k) => p.k = k,
            VehicleChange::B(b) | VehicleChange::DragB(b) => p.b = b,
            VehicleChange::RH(r_h) => {
                p.r_h = Some(r_h);
                p.b = r_h * p.k;
            }
            VehicleChange::Inertia { axis, value } => p.inertia[axis.index()] = value,
            VehicleChange::MotorLag(tau_m) => p.effects.motor_lag = Some(MotorLag { tau_m }),
        }
    }

    /// The keys of the parameters file the change writes (`quadlab fit
    /// --out-params`); `torque-thrust` writes `R_H` alone.
    pub fn keys(&self) -> Vec<String> {
        let keys: &[&str] = match self {
            VehicleChange::PwmLine(_) => &["pwm.kHa", "pwm.kHb"],
            VehicleChange::K(_) => &["k"],
            VehicleChange::B(_) => &["b"],
            VehicleChange::DragB(_) => &["b (= k_D)"],
            VehicleChange::RH(_) => &["R_H"],
            VehicleChange::Inertia { axis, .. } => {
                return vec![format!("inertia[{}]", axis.index())]
            }
            VehicleChange::MotorLag(_) => &["effects.motor_lag.tau_m"],
        };
        keys.iter().map(|k| k.to_string()).collect()
    }

    /// In words, with the value: `k = 1.1800e-5 N·s²`.
    pub fn describe(&self) -> String {
        match *self {
            VehicleChange::PwmLine(PwmLine { kha, khb }) => {
                format!("the pwm line kHa = {kha:.4e} N/µs, kHb = {khb:.4} N")
            }
            VehicleChange::K(k) => format!("k = {k:.4e} N·s²"),
            VehicleChange::B(b) => format!("b = {b:.4e} N·m·s²"),
            VehicleChange::DragB(b) => format!("b = k_D = {b:.4e} N·m·s²"),
            VehicleChange::RH(r_h) => format!("R_H = {r_h:.4e} m, and b = R_H·k"),
            VehicleChange::Inertia { axis, value } => {
                format!("{} = {value:.4e} kg·m²", axis.component())
            }
            VehicleChange::MotorLag(t) => format!("motor_lag with tau_m = T = {t:.4} s"),
        }
    }
}

impl FitReport {
    /// What this fit gives the vehicle (an error for a kind with no
    /// parameter of the vehicle, an inertia fit without its axis, or a
    /// value outside its domain).
    pub fn to_vehicle(&self) -> Result<VehicleChange> {
        VehicleChange::of(
            self.kind,
            self.axis,
            |n| self.get(n).map(|e| e.value),
            || {
                self.params
                    .iter()
                    .map(|e| e.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            },
        )
    }

    /// The fit's estimates in place of `p`'s own parameters; returns the
    /// change made (nothing changes on an error).
    pub fn apply_to(&self, p: &mut Params) -> Result<VehicleChange> {
        let change = self.to_vehicle()?;
        change.apply(p);
        Ok(change)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::identification::{fit, FitOptions};
    use crate::io::bench::BenchData;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    fn fitted(text: &str, kind: Kind) -> FitReport {
        let d = BenchData::parse(text, "b.csv").unwrap();
        fit(&d, kind, &FitOptions::default()).unwrap()
    }

    #[test]
    fn a_torque_thrust_fit_sets_r_h_and_b_from_the_vehicles_k() {
        let r = fitted(
            "thrust,torque\n1,0.01\n2,0.021\n3,0.029\n4,0.04\n",
            Kind::TorqueThrust,
        );
        let mut p = Params::preset("luukkonen-450").unwrap();
        let change = r.apply_to(&mut p).unwrap();
        let r_h = r.value("R_H");
        assert_eq!(change, VehicleChange::RH(r_h));
        assert_eq!((p.r_h, p.b), (Some(r_h), r_h * p.k));
        assert_eq!(change.keys(), ["R_H"]);
    }

    #[test]
    fn kinds_without_a_vehicle_parameter_and_bad_values_change_nothing() {
        let r = fitted(
            "pwm,thrust\n1100,1.0\n1200,2.1\n1300,2.9\n1400,4.05\n",
            Kind::ThrustPwm2,
        );
        let p0 = Params::preset("luukkonen-450").unwrap();
        let mut p = p0.clone();
        let e = r.apply_to(&mut p).unwrap_err().to_string();
        assert!(e.contains("no key in the parameters file"), "{e}");
        let e = VehicleChange::of(Kind::ThrustSpeed, None, |_| Some(-1.0), String::new)
            .unwrap_err()
            .to_string();
        assert_eq!(e, "thrust-speed fit: k = -1 is not > 0");
        let e = VehicleChange::of(Kind::InertiaStep, None, |_| Some(1.0), String::new)
            .unwrap_err()
            .to_string();
        assert!(e.contains("--axis"), "{e}");
        let e = VehicleChange::of(Kind::MotorStep, None, |_| None, || "K".into())
            .unwrap_err()
            .to_string();
        assert_eq!(e, "motor-step fit: no estimate 'T' (estimates: K)");
        assert_eq!(p, p0);
    }
}
