//! `bearing_friction`: viscous friction in the bench's bearings.
//!
//! τ = −c·ν (CONTRACT §4). Rigs only.

use super::EffectParams;
use crate::error::Result;
use crate::io::json::{num, Obj};
use crate::lanes::{Real, V3};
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

impl EffectParams for BearingFriction {
    const NAME: &'static str = "bearing_friction";
    const KEYS: &'static [&'static str] = &["c"];
    fn read(o: &Obj) -> Result<Self> {
        Ok(BearingFriction {
            c: o.f64_where("c", "finite and >= 0", |x| x >= 0.0)?,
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
}
