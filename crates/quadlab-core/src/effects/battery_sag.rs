//! `battery_sag`: thrust and drag-torque coefficients fall as the battery drains.
//!
//! k and b are multiplied by max(0, 1 − sigma·t), t counted from the first
//! input row (FORMATS §4). The bench data (the Crazyflie ramps, the
//! RCbenchmark steps at high signal) show thrust falling with battery voltage.

use super::effect::*;
use crate::error::Result;
use crate::json::{num, Obj};
use crate::lanes::Real;
use crate::rigs::Rig;
use serde_json::{Map, Value};

/// Parameters of `battery_sag`.
#[derive(Clone, Debug, PartialEq)]
pub struct BatterySag {
    /// `sigma`: relative loss per second, 1/s.
    pub sigma: f64,
}

impl BatterySag {
    /// The factor on k and b at `t` seconds after the start.
    #[inline(always)]
    pub fn factor(&self, t: f64) -> f64 {
        Self::factor_of(self.sigma, t)
    }

    /// [`BatterySag::factor`] for one vehicle or a batch ([`crate::lanes`]).
    #[inline(always)]
    pub fn factor_of<T: Real>(sigma: T, t: T) -> T {
        (T::splat(1.0) - sigma * t).fmax(T::splat(0.0))
    }
}

impl Effect for BatterySag {
    const NAME: &'static str = "battery_sag";
    const KEYS: &'static [Key] = &[Key {
        name: "sigma",
        symbol: "σ",
        unit: "1/s",
        shape: Shape::Scalar,
        slider: (0.0, 0.05),
        log: false,
        valid: Valid::NonNegative,
        help: "Fraction of k and b lost per second as the battery drains.",
    }];
    const APPLIES: Applies = Applies::Both;
    const SUMMARY: &'static str =
        "The battery runs down: k and b shrink with time.\nk, b × max(0, 1 − σ·t)";
    const CAUSE: &'static str = "The thrust falls over the run as the battery drains (battery sag)";
    fn read(o: &Obj) -> Result<Self> {
        Ok(BatterySag {
            sigma: Self::KEYS[0].read_f64(o)?,
        })
    }
    fn write(&self) -> Map<String, Value> {
        let mut m = Map::new();
        m.insert("sigma".into(), num(self.sigma));
        m
    }
    fn to_vec(&self) -> Vec<f64> {
        vec![self.sigma]
    }
    fn from_vec(v: &[f64]) -> Self {
        BatterySag { sigma: v[0] }
    }
    fn check(&self, _v: &Vehicle) -> Option<(&'static str, String)> {
        None
    }
    fn typical(_v: &Vehicle) -> Self {
        BatterySag { sigma: 0.005 }
    }
    /// σ ≤ 0.95/duration: the thrust cannot be gone within the log. Where
    /// the log measures the battery voltage, the thrust can fall no more
    /// than that voltage explains: at a fixed duty cycle a motor's speed is
    /// at most proportional to its voltage (its back-EMF), and thrust goes
    /// with the speed squared, so a fall d of the voltage allows a fall of
    /// at most 1 − (1 − d)² ≈ 2·d of the thrust, σ ≤ (1 − (1 − d)²)/duration
    /// (an upper bound: where the commands already make up for the voltage
    /// the true sag is smaller still). Several
    /// starts, chosen among by prediction error, as the sag also scales
    /// every rotor moment.
    fn search(_v: &Vehicle, s: &Sight) -> Search {
        if !s.rotors_on {
            return Err("the rotors are off".into());
        }
        let up = if s.duration > 0.0 {
            0.95 / s.duration
        } else {
            1.0
        };
        let up = match s.vbat_drop {
            // (A voltage that stays put leaves rounding, not a fall.)
            Some(d) if d <= 1e-9 => {
                return Err(format!(
                    "the measured battery voltage does not fall (over the log vbat changes by {:+.2} % or more)",
                    -100.0 * d + 0.0
                ))
            }
            Some(d) if s.duration > 0.0 => up.min((1.0 - (1.0 - d.min(1.0)).powi(2)) / s.duration),
            _ => up,
        };
        Ok(vec![Spec::scalar(
            0.1 * up,
            0.0,
            up,
            &[0.0, 0.05 * up, 0.2 * up],
        )])
    }
    fn pack(&self, _v: &Vehicle, _rig: Rig) -> Option<Pack<f64>> {
        Some([self.sigma, 0.0, 0.0, 0.0])
    }
    /// The end of the sag at t = 1/σ.
    fn kinks(c: &Pack<f64>) -> Kinks {
        Kinks {
            z: None,
            t: (c[0] > 0.0).then(|| 1.0 / c[0]),
        }
    }
    #[inline(always)]
    fn factors<T: Real>(c: &Pack<T>, t: T, _z: T, f: &mut Factors<T>) {
        let sag = Self::factor_of(c[0], t);
        f.thrust = f.thrust * sag;
        f.yaw = f.yaw * sag;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn linear_then_zero() {
        let b = BatterySag { sigma: 0.01 };
        assert_eq!(b.factor(0.0), 1.0);
        assert!((b.factor(30.0) - 0.7).abs() < 1e-15);
        assert_eq!(b.factor(200.0), 0.0);
    }

    #[test]
    fn a_measured_voltage_bounds_the_sag_by_the_thrust_it_can_take_away() {
        let v = crate::model::Params::default().vehicle();
        let upper = |drop| {
            let s = Sight {
                vbat_drop: drop,
                ..Sight::example(Rig::Free)
            };
            BatterySag::search(&v, &s).map(|spec| spec[0].upper[0])
        };
        // Without a voltage, only the thrust's end within the log.
        assert_eq!(upper(None), Ok(0.95 / 20.0));
        // A 1.2 % fall of the voltage: at most 2.39 % of the thrust over 20 s.
        let u = upper(Some(0.012)).unwrap();
        assert!((u - (1.0 - 0.988f64.powi(2)) / 20.0).abs() < 1e-15, "{u}");
        // A voltage that does not fall leaves no sag to look for.
        assert!(upper(Some(-0.001)).is_err_and(|why| why.contains("does not fall")));
    }
}
