//! `rotational_drag`: aerodynamic moment quadratic in the body rates.
//!
//! τ = −K_eta ⊙ |ν| ⊙ ν (CONTRACT §4; the survey's rotational drag, with the
//! |ν| correction of ERRATA.md so that the moment is odd in ν).

use super::EffectParams;
use crate::error::Result;
use crate::io::json::{nums, Obj};
use crate::lanes::{Real, V3};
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

impl EffectParams for RotationalDrag {
    const NAME: &'static str = "rotational_drag";
    const KEYS: &'static [&'static str] = &["K_eta"];
    fn read(o: &Obj) -> Result<Self> {
        Ok(RotationalDrag {
            k_eta: o.vec3_where("K_eta", "finite and >= 0", |x| x >= 0.0)?,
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
