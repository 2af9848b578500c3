//! `rotational_drag`: aerodynamic moment quadratic in the body rates.
//!
//! τ = −K_eta ⊙ |ν| ⊙ ν (FORMATS §4; the survey's rotational drag, with the
//! |ν| correction of ERRATA.md so that the moment is odd in ν).

use super::effect::*;
use crate::error::Result;
use crate::json::{nums, Obj};
use crate::lanes::{Real, V3};
use crate::rigs::Rig;
use glam::DVec3;
use serde_json::{Map, Value};

/// Parameters of `rotational_drag`.
#[derive(Clone, Debug, PartialEq)]
pub struct RotationalDrag {
    /// `K_eta`: coefficients per body axis, N·m·s².
    pub k_eta: [f64; 3],
}

impl RotationalDrag {
    /// The drag moment in the body frame (N·m).
    #[inline(always)]
    pub fn torque(&self, nu: DVec3) -> DVec3 {
        Self::torque_of(V3::splat3(self.k_eta), nu.into()).into()
    }

    /// τ = −K_η ⊙ |ν| ⊙ ν, for one vehicle or a batch ([`crate::lanes`]).
    #[inline(always)]
    pub fn torque_of<T: Real>(k_eta: V3<T>, nu: V3<T>) -> V3<T> {
        -k_eta * nu.abs() * nu
    }
}

impl Effect for RotationalDrag {
    const NAME: &'static str = "rotational_drag";
    const KEYS: &'static [Key] = &[Key {
        name: "K_eta",
        symbol: "K_η",
        unit: "N·m·s²",
        shape: Shape::Vec3,
        slider: (0.0, 0.05),
        log: false,
        valid: Valid::NonNegative,
        help: "Aerodynamic moment per squared body rate, per body axis.",
    }];
    const APPLIES: Applies = Applies::Both;
    const SUMMARY: &'static str = "Aerodynamic drag on the body rates.\nτ = −K_η ⊙ |ν| ⊙ ν";
    const CAUSE: &'static str =
        "The body rates die away faster than the model lets them (rotational drag)";
    fn read(o: &Obj) -> Result<Self> {
        Ok(RotationalDrag {
            k_eta: Self::KEYS[0].read_vec3(o)?,
        })
    }
    fn write(&self) -> Map<String, Value> {
        let mut m = Map::new();
        m.insert("K_eta".into(), nums(&self.k_eta));
        m
    }
    fn to_vec(&self) -> Vec<f64> {
        self.k_eta.to_vec()
    }
    fn from_vec(v: &[f64]) -> Self {
        RotationalDrag {
            k_eta: [v[0], v[1], v[2]],
        }
    }
    fn check(&self, _v: &Vehicle) -> Option<(&'static str, String)> {
        None
    }
    fn typical(v: &Vehicle) -> Self {
        RotationalDrag {
            k_eta: v.inertia.map(|i| 0.2 * i),
        }
    }
    /// K_η ≤ 10·I per axis: at 1 rad/s the rate would die in under 0.1 s.
    fn search(v: &Vehicle, s: &Sight) -> Search {
        if !s.turns {
            return Err("the log measures no angle or rate".into());
        }
        let i = v.inertia_mean();
        Ok(vec![Spec::axes(
            3,
            &s.free_axes,
            0.01 * i,
            0.0,
            10.0 * i,
            0.0,
        )])
    }
    fn pack(&self, _v: &Vehicle, _rig: Rig) -> Option<Pack<f64>> {
        let k = self.k_eta;
        Some([k[0], k[1], k[2], 0.0])
    }
    #[inline(always)]
    fn torque<T: Real>(c: &Pack<T>, x: &Ctx<T>, tau: &mut V3<T>) {
        *tau += Self::torque_of(V3::new(c[0], c[1], c[2]), x.nu);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn dissipates_and_is_odd() {
        let d = RotationalDrag {
            k_eta: [1e-4, 2e-4, 3e-4],
        };
        let w = DVec3::new(2.0, -1.0, 3.0);
        assert!(d.torque(w).dot(w) < 0.0);
        assert_eq!(d.torque(-w), -d.torque(w));
    }
}
