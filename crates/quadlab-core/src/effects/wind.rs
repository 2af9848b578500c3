//! `wind`: a constant inertial force.
//!
//! F = F_w (CONTRACT §4), the steady part of a wind gust; `quadlab fly --wind`
//! adds it.

use super::EffectParams;
use crate::error::Result;
use crate::io::json::{nums, Obj};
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

impl EffectParams for Wind {
    const NAME: &'static str = "wind";
    const KEYS: &'static [&'static str] = &["F_w"];
    fn read(o: &Obj) -> Result<Self> {
        Ok(Wind {
            f_w: o.vec3_where("F_w", "finite", |_| true)?,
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
}
