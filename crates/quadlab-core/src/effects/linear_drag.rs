//! `linear_drag`: air friction proportional to the inertial velocity.
//!
//! F = −A ⊙ v, with v the inertial velocity and A = diag(Ax, Ay, Az) in kg/s
//! (FORMATS §4). This is the drag term of the VRML paper's eq. (16) and of the
//! course notes (Luukkonen), where Ax = Ay = Az = 0.25 kg/s for the 450-class
//! vehicle.

use super::effect::*;
use crate::error::Result;
use crate::json::{nums, Obj};
use crate::lanes::{Real, V3};
use crate::rigs::Rig;
use glam::DVec3;
use serde_json::{Map, Value};

/// Parameters of `linear_drag`.
#[derive(Clone, Debug, PartialEq)]
pub struct LinearDrag {
    /// `A`: drag coefficients per inertial axis, kg/s.
    pub a: [f64; 3],
}

impl LinearDrag {
    /// F = −A ⊙ v (N).
    #[inline(always)]
    pub fn force(&self, v: DVec3) -> DVec3 {
        Self::force_of(V3::splat3(self.a), v.into()).into()
    }

    /// F = −A ⊙ v, for one vehicle or a batch ([`crate::lanes`]).
    #[inline(always)]
    pub fn force_of<T: Real>(a: V3<T>, v: V3<T>) -> V3<T> {
        -a * v
    }
}

impl Effect for LinearDrag {
    const NAME: &'static str = "linear_drag";
    const KEYS: &'static [Key] = &[Key {
        name: "A",
        symbol: "A",
        unit: "kg/s",
        shape: Shape::Vec3,
        slider: (0.0, 5.0),
        log: false,
        valid: Valid::NonNegative,
        help: "Drag per unit of inertial velocity, per axis.",
    }];
    const APPLIES: Applies = Applies::Both;
    const SUMMARY: &'static str = "Linear drag on the inertial velocity.\nF = −A ⊙ v";
    const CAUSE: &'static str =
        "The vehicle is slowed by a force proportional to its velocity (linear drag)";
    fn read(o: &Obj) -> Result<Self> {
        Ok(LinearDrag {
            a: Self::KEYS[0].read_vec3(o)?,
        })
    }
    fn write(&self) -> Map<String, Value> {
        let mut m = Map::new();
        m.insert("A".into(), nums(&self.a));
        m
    }
    fn to_vec(&self) -> Vec<f64> {
        self.a.to_vec()
    }
    fn from_vec(v: &[f64]) -> Self {
        LinearDrag {
            a: [v[0], v[1], v[2]],
        }
    }
    fn check(&self, _v: &Vehicle) -> Option<(&'static str, String)> {
        None
    }
    /// The course notes' 0.25 kg/s for the 0.468 kg vehicle, scaled by mass.
    fn typical(v: &Vehicle) -> Self {
        LinearDrag {
            a: [0.25 * v.mass / 0.468; 3],
        }
    }
    /// A ≤ 2·m per axis: a drag that halts the vehicle in less than 0.5 s
    /// (m/A) is not air.
    fn search(v: &Vehicle, s: &Sight) -> Search {
        translational(s)?;
        Ok(vec![Spec::uniform(3, 0.5 * v.mass, 0.0, 2.0 * v.mass, 0.0)])
    }
    fn pack(&self, v: &Vehicle, _rig: Rig) -> Option<Pack<f64>> {
        Some(per_mass3(self.a, v.mass))
    }
    #[inline(always)]
    fn force<T: Real>(c: &Pack<T>, x: &Ctx<T>, a: &mut V3<T>) {
        *a += Self::force_of(V3::new(c[0], c[1], c[2]), x.v);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn opposes_velocity_and_is_odd() {
        let d = LinearDrag {
            a: [0.25, 0.3, 0.1],
        };
        for v in [DVec3::new(1.0, -2.0, 0.5), DVec3::new(-3.0, 0.1, 4.0)] {
            let f = d.force(v);
            assert!(f.dot(v) < 0.0, "drag must do negative work");
            assert_eq!(d.force(-v), -f, "drag must be odd in v");
        }
        assert_eq!(d.force(DVec3::ZERO), DVec3::ZERO);
    }
}
