//! `ground_effect`: more thrust near the ground.
//!
//! Each f_i is multiplied by 1/(1 − (R_p/(4·max(z, R_p/2)))²) (FORMATS §4), the
//! Cheeseman–Bennett image-rotor law the survey cites, with the height z of the
//! centre of mass clamped at R_p/2 where the factor reaches 4/3. Thrust only:
//! the yaw moment is unchanged. Free flight only.

use super::effect::*;
use crate::error::Result;
use crate::json::{num, Obj};
use crate::lanes::Real;
use crate::rigs::Rig;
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

impl Effect for GroundEffect {
    const NAME: &'static str = "ground_effect";
    const KEYS: &'static [Key] = &[Key {
        name: "R_p",
        symbol: "R_p",
        unit: "m",
        shape: Shape::Scalar,
        slider: (0.01, 0.6),
        log: false,
        valid: Valid::Positive,
        help: "Propeller radius.",
    }];
    const APPLIES: Applies = Applies::Free;
    const SUMMARY: &'static str =
        "More thrust near the ground (free flight only).\nf_i × 1/(1 − (R_p/(4·max(z, R_p/2)))²)";
    const CAUSE: &'static str = "The rotors lift more near the ground (ground effect)";
    fn read(o: &Obj) -> Result<Self> {
        Ok(GroundEffect {
            r_p: Self::KEYS[0].read_f64(o)?,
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
    fn check(&self, _v: &Vehicle) -> Option<(&'static str, String)> {
        None
    }
    fn typical(v: &Vehicle) -> Self {
        GroundEffect {
            r_p: (0.5 * v.arm).clamp(0.02, 0.5),
        }
    }
    /// R_p ≤ 1.5·arm: the propellers of a quadrotor cannot be much longer
    /// than its arms.
    fn search(v: &Vehicle, s: &Sight) -> Search {
        if s.rig != Rig::Free {
            return Err(format!("rig {} holds the height", s.rig.name()));
        }
        match s.z_min {
            None => Err("the log measures no height z".into()),
            Some(z) if z > 0.5 => Err(format!(
                "the log never comes near the ground (lowest z = {z:.2} m)"
            )),
            Some(_) => {
                let a = v.arm;
                Ok(vec![Spec::scalar(
                    0.2 * a,
                    1e-3,
                    1.5 * a,
                    &[0.2 * a, 0.4 * a, 0.8 * a],
                )])
            }
        }
    }
    fn pack(&self, _v: &Vehicle, rig: Rig) -> Option<Pack<f64>> {
        Self::APPLIES.on(rig).then_some([self.r_p, 0.0, 0.0, 0.0])
    }
    /// The clamp at z = R_p/2.
    fn kinks(c: &Pack<f64>) -> Kinks {
        Kinks {
            z: Some(0.5 * c[0]),
            t: None,
        }
    }
    #[inline(always)]
    fn factors<T: Real>(c: &Pack<T>, _t: T, z: T, f: &mut Factors<T>) {
        f.thrust = f.thrust * Self::factor_of(c[0], z);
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
