//! `bearing_friction`: viscous friction in the bench's bearings.
//!
//! τ = −c·ν (FORMATS §4). Rigs only.

use super::effect::*;
use crate::error::Result;
use crate::json::{num, Obj};
use crate::lanes::{Real, V3};
use crate::rigs::Rig;
use glam::DVec3;
use serde_json::{Map, Value};

/// Parameters of `bearing_friction`.
#[derive(Clone, Debug, PartialEq)]
pub struct BearingFriction {
    /// `c`: viscous coefficient, N·m·s.
    pub c: f64,
}

impl BearingFriction {
    /// The friction moment (body frame, N·m).
    #[inline(always)]
    pub fn torque(&self, nu: DVec3) -> DVec3 {
        Self::torque_of(self.c, nu.into()).into()
    }

    /// τ = −c·ν, for one vehicle or a batch ([`crate::lanes`]).
    #[inline(always)]
    pub fn torque_of<T: Real>(c: T, nu: V3<T>) -> V3<T> {
        nu.scale(-c)
    }
}

impl Effect for BearingFriction {
    const NAME: &'static str = "bearing_friction";
    const KEYS: &'static [Key] = &[Key {
        name: "c",
        symbol: "c",
        unit: "N·m·s",
        shape: Shape::Scalar,
        slider: (0.0, 0.1),
        log: false,
        valid: Valid::NonNegative,
        help: "Viscous friction of the bench's bearings.",
    }];
    const APPLIES: Applies = Applies::Rig;
    const SUMMARY: &'static str = "On a rig: viscous friction in the bearings.\nτ = −c·ν";
    const CAUSE: &'static str =
        "The bench's bearings brake the rotation in proportion to its rate (bearing friction)";
    fn read(o: &Obj) -> Result<Self> {
        Ok(BearingFriction {
            c: Self::KEYS[0].read_f64(o)?,
        })
    }
    fn write(&self) -> Map<String, Value> {
        let mut m = Map::new();
        m.insert("c".into(), num(self.c));
        m
    }
    fn to_vec(&self) -> Vec<f64> {
        vec![self.c]
    }
    fn from_vec(v: &[f64]) -> Self {
        BearingFriction { c: v[0] }
    }
    fn check(&self, _v: &Vehicle) -> Option<(&'static str, String)> {
        None
    }
    fn typical(_v: &Vehicle) -> Self {
        BearingFriction { c: 0.002 }
    }
    /// c ≤ 20·I: a rate that dies in under 0.05 s is a brake, not a bearing.
    fn search(v: &Vehicle, s: &Sight) -> Search {
        on_rig(s)?;
        let i = v.inertia_mean();
        Ok(vec![Spec::scalar(0.05 * i, 0.0, 20.0 * i, &[0.0])])
    }
    fn pack(&self, _v: &Vehicle, rig: Rig) -> Option<Pack<f64>> {
        Self::APPLIES.on(rig).then_some([self.c, 0.0, 0.0, 0.0])
    }
    #[inline(always)]
    fn torque<T: Real>(c: &Pack<T>, x: &Ctx<T>, tau: &mut V3<T>) {
        *tau += Self::torque_of(c[0], x.nu);
    }
}
