//! `ground_effect`: more thrust near the ground.
//!
//! Each f_i is multiplied by 1/(1 − (R_p/(4·max(z, R_p/2)))²) (CONTRACT §4), the
//! Cheeseman–Bennett image-rotor law the survey cites, with the height z of the
//! centre of mass clamped at R_p/2 where the factor reaches 4/3. Thrust only:
//! the yaw moment is unchanged. Free flight only.

use super::EffectParams;
use crate::error::Result;
use crate::io::json::{num, Obj};
use crate::lanes::Real;
use serde_json::{Map, Value};

/// Parameters of `ground_effect`.
#[derive(Clone, Debug, PartialEq)]
pub struct GroundEffect {
    /// `R_p`: propeller radius, m.
    pub r_p: f64,
}

impl GroundEffect {
    /// The thrust factor at height `z` (≥ 1, at most 4/3).
    #[inline(always)]
    pub fn factor(&self, z: f64) -> f64 {
        Self::factor_of(self.r_p, z)
    }

    /// [`GroundEffect::factor`] for one vehicle or a batch ([`crate::lanes`]).
    #[inline(always)]
    pub fn factor_of<T: Real>(r_p: T, z: T) -> T {
        // 1/(1 − (R_p/4h)²) = (4h)²/((4h)² − R_p²), with one division.
        let h4 = T::splat(4.0) * z.fmax(T::splat(0.5) * r_p);
        let h4sq = h4 * h4;
        h4sq / (h4sq - r_p * r_p)
    }
}

impl EffectParams for GroundEffect {
    const NAME: &'static str = "ground_effect";
    const KEYS: &'static [&'static str] = &["R_p"];
    fn read(o: &Obj) -> Result<Self> {
        Ok(GroundEffect {
            r_p: o.f64_where("R_p", "finite and > 0", |x| x > 0.0)?,
        })
    }
    fn write(&self) -> Map<String, Value> {
        let mut m = Map::new();
        m.insert("R_p".into(), num(self.r_p));
        m
    }
    fn to_vec(&self) -> Vec<f64> {
        vec![self.r_p]
    }
    fn from_vec(v: &[f64]) -> Self {
        GroundEffect { r_p: v[0] }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn four_thirds_at_half_radius_and_fades_with_height() {
        let g = GroundEffect { r_p: 0.12 };
        assert!((g.factor(0.06) - 4.0 / 3.0).abs() < 1e-15);
        assert!(
            (g.factor(-1.0) - 4.0 / 3.0).abs() < 1e-15,
            "clamped below R_p/2"
        );
        let mut prev = g.factor(0.06);
        for i in 1..100 {
            let f = g.factor(0.06 + i as f64 * 0.05);
            assert!(f < prev && f > 1.0);
            prev = f;
        }
        assert!(g.factor(100.0) - 1.0 < 1e-6);
    }
}
