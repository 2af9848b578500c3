//! `quadratic_drag`: aerodynamic drag quadratic in the body-frame velocity.
//!
//! F = R·(−K ⊙ |v_b| ⊙ v_b), v_b = Rᵀ·v (FORMATS §4), a diagonal law per body
//! axis. The survey's eqs. (8), (12), (17) write K_v·diag(v)·v, which is not
//! odd in v (ERRATA.md); the |v| form is used here.

use super::effect::*;
use crate::error::Result;
use crate::json::{nums, Obj};
use crate::lanes::{Real, M3, V3};
use crate::rigs::Rig;
use glam::{DMat3, DVec3};
use serde_json::{Map, Value};

/// Parameters of `quadratic_drag`.
#[derive(Clone, Debug, PartialEq)]
pub struct QuadraticDrag {
    /// `K`: coefficients per body axis, kg/m.
    pub k: [f64; 3],
}

impl QuadraticDrag {
    /// The drag force in the inertial frame (N), for body-to-inertial `r`.
    #[inline(always)]
    pub fn force(&self, r: &DMat3, v: DVec3) -> DVec3 {
        Self::force_of(V3::splat3(self.k), &M3::from(r), v.into()).into()
    }

    /// F = −R·(K ⊙ |v_b| ⊙ v_b), v_b = Rᵀ·v, for one vehicle or a batch
    /// ([`crate::lanes`]).
    #[inline(always)]
    pub fn force_of<T: Real>(k: V3<T>, r: &M3<T>, v: V3<T>) -> V3<T> {
        let vb = r.tr_mul_vec(v);
        r.mul_vec(-k * vb.abs() * vb)
    }
}

impl Effect for QuadraticDrag {
    const NAME: &'static str = "quadratic_drag";
    const KEYS: &'static [Key] = &[Key {
        name: "K",
        symbol: "K",
        unit: "kg/m",
        shape: Shape::Vec3,
        slider: (0.0, 2.0),
        log: false,
        valid: Valid::NonNegative,
        help: "Drag per squared body-frame speed, per body axis.",
    }];
    const APPLIES: Applies = Applies::Both;
    const SUMMARY: &'static str =
        "Quadratic drag per body axis.\nF = R·(−K ⊙ |v_b| ⊙ v_b),  v_b = Rᵀ·v";
    const CAUSE: &'static str = "The vehicle is slowed by a force growing with the square of its body-frame speed (quadratic drag)";
    const NEEDS_ROTATION: bool = true;
    fn read(o: &Obj) -> Result<Self> {
        Ok(QuadraticDrag {
            k: Self::KEYS[0].read_vec3(o)?,
        })
    }
    fn write(&self) -> Map<String, Value> {
        let mut m = Map::new();
        m.insert("K".into(), nums(&self.k));
        m
    }
    fn to_vec(&self) -> Vec<f64> {
        self.k.to_vec()
    }
    fn from_vec(v: &[f64]) -> Self {
        QuadraticDrag {
            k: [v[0], v[1], v[2]],
        }
    }
    fn check(&self, _v: &Vehicle) -> Option<(&'static str, String)> {
        None
    }
    fn typical(v: &Vehicle) -> Self {
        let s = v.mass / 0.468;
        QuadraticDrag {
            k: [0.05 * s, 0.05 * s, 0.08 * s],
        }
    }
    /// K ≤ m·g/(2 m/s)² per axis: a vehicle whose terminal speed is below
    /// 2 m/s could not fly.
    fn search(v: &Vehicle, s: &Sight) -> Search {
        translational(s)?;
        Ok(vec![Spec::uniform(
            3,
            0.1 * v.mass,
            0.0,
            v.weight() / 4.0,
            0.0,
        )])
    }
    fn pack(&self, v: &Vehicle, _rig: Rig) -> Option<Pack<f64>> {
        Some(per_mass3(self.k, v.mass))
    }
    #[inline(always)]
    fn force<T: Real>(c: &Pack<T>, x: &Ctx<T>, a: &mut V3<T>) {
        if let Some(r) = x.r {
            *a += Self::force_of(V3::new(c[0], c[1], c[2]), r, x.v);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn opposes_velocity_odd_and_quadratic() {
        let d = QuadraticDrag { k: [0.1, 0.2, 0.3] };
        let r = DMat3::from_euler(glam::EulerRot::ZYX, 0.4, -0.2, 0.3);
        let v = DVec3::new(1.0, -2.0, 0.5);
        let f = d.force(&r, v);
        assert!(f.dot(v) < 0.0);
        assert!((d.force(&r, -v) + f).length() < 1e-15);
        assert!((d.force(&r, 2.0 * v) - 4.0 * f).length() < 1e-12);
    }
}
