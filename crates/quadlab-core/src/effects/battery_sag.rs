//! `battery_sag`: thrust and drag-torque coefficients fall as the battery drains.
//!
//! k and b are multiplied by max(0, 1 − sigma·t), t counted from the first
//! input row (CONTRACT §4). The bench data (the Crazyflie ramps, the
//! RCbenchmark steps at high signal) show thrust falling with battery voltage.

use super::EffectParams;
use crate::error::Result;
use crate::io::json::{num, Obj};
use crate::lanes::Real;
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

impl EffectParams for BatterySag {
    const NAME: &'static str = "battery_sag";
    const KEYS: &'static [&'static str] = &["sigma"];
    fn read(o: &Obj) -> Result<Self> {
        Ok(BatterySag {
            sigma: o.f64_where("sigma", "finite and >= 0", |x| x >= 0.0)?,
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
}
