//! `wind`: a constant inertial force.
//!
//! F = F_w (FORMATS §4), the steady part of a wind gust; `quadlab fly --wind`
//! adds it.

use super::effect::*;
use crate::error::Result;
use crate::json::{nums, Obj};
use crate::lanes::{Real, V3};
use crate::rigs::Rig;
use glam::DVec3;
use serde_json::{Map, Value};

/// Parameters of `wind`.
#[derive(Clone, Debug, PartialEq)]
pub struct Wind {
    /// `F_w`: force in the inertial frame, N.
    pub f_w: [f64; 3],
}

impl Wind {
    /// The force (N).
    #[inline(always)]
    pub fn force(&self) -> DVec3 {
        DVec3::from_array(self.f_w)
    }
}

impl Effect for Wind {
    const NAME: &'static str = "wind";
    const KEYS: &'static [Key] = &[Key {
        name: "F_w",
        symbol: "F_w",
        unit: "N",
        shape: Shape::Vec3,
        slider: (-5.0, 5.0),
        log: false,
        valid: Valid::Finite,
        help: "Constant force in the inertial frame.",
    }];
    const APPLIES: Applies = Applies::Both;
    const SUMMARY: &'static str =
        "A constant force in the inertial frame (unknown to the controller).\nF = F_w";
    const CAUSE: &'static str = "A constant force pushes the vehicle (wind)";
    fn read(o: &Obj) -> Result<Self> {
        Ok(Wind {
            f_w: Self::KEYS[0].read_vec3(o)?,
        })
    }
    fn write(&self) -> Map<String, Value> {
        let mut m = Map::new();
        m.insert("F_w".into(), nums(&self.f_w));
        m
    }
    fn to_vec(&self) -> Vec<f64> {
        self.f_w.to_vec()
    }
    fn from_vec(v: &[f64]) -> Self {
        Wind {
            f_w: [v[0], v[1], v[2]],
        }
    }
    fn check(&self, _v: &Vehicle) -> Option<(&'static str, String)> {
        None
    }
    fn typical(v: &Vehicle) -> Self {
        Wind {
            f_w: [0.3 * v.mass / 0.468, 0.0, 0.0],
        }
    }
    /// |F_w| ≤ 0.3·m·g per axis: a steady push of a third of the vehicle's
    /// weight would need a gale; a vertical "wind" of its weight is a wrong
    /// mass or k.
    fn search(v: &Vehicle, s: &Sight) -> Search {
        translational(s)?;
        let f = 0.3 * v.weight();
        Ok(vec![Spec::uniform(3, 0.05 * v.weight(), -f, f, 0.0)])
    }
    fn pack(&self, v: &Vehicle, _rig: Rig) -> Option<Pack<f64>> {
        Some(per_mass3(self.f_w, v.mass))
    }
    #[inline(always)]
    fn force<T: Real>(c: &Pack<T>, _x: &Ctx<T>, a: &mut V3<T>) {
        *a += V3::new(c[0], c[1], c[2]);
    }
}
