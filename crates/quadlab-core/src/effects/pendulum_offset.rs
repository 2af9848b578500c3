//! `pendulum_offset`: on a bench, the centre of mass is not at the pivot.
//!
//! The centre of mass lies a distance d below the pivot along −z_b (d < 0:
//! above). Gravity then acts at r_cg = (0, 0, −d) in the body frame:
//! τ = r_cg × Rᵀ·(0, 0, −m·g), and the inertia about the pivot becomes
//! I + m·d² about the x and y axes (parallel-axis theorem) (FORMATS §4). The
//! test-benches paper warns of exactly this: the measured Ixx, Iyy grow when
//! the pivot is off the centre of mass. For a hinge about x the small-angle
//! period is 2π·sqrt((Ixx + m·d²)/(m·g·d)). Rigs only.

use super::effect::*;
use crate::error::Result;
use crate::json::{num, Obj};
use crate::lanes::{Real, M3, V3};
use crate::rigs::Rig;
use glam::{DMat3, DVec3};
use serde_json::{Map, Value};

/// Parameters of `pendulum_offset`.
#[derive(Clone, Debug, PartialEq)]
pub struct PendulumOffset {
    /// `d`: distance of the centre of mass below the pivot, m.
    pub d: f64,
}

impl PendulumOffset {
    /// The gravity moment about the pivot (body frame, N·m).
    #[inline(always)]
    pub fn torque(&self, r: &DMat3, mass: f64, g: f64) -> DVec3 {
        Self::torque_of(self.d, &M3::from(r), mass, g).into()
    }

    /// τ = r_cg × Rᵀ·(0, 0, −m·g), r_cg = (0, 0, −d), for one vehicle or a
    /// batch ([`crate::lanes`]).
    #[inline(always)]
    pub fn torque_of<T: Real>(d: T, r: &M3<T>, mass: T, g: T) -> V3<T> {
        let zero = T::splat(0.0);
        let r_cg = V3::new(zero, zero, -d);
        // Rᵀ·(0,0,−m g) is −m g times the third row of R.
        let f_b = r.row2().scale(-mass * g);
        r_cg.cross(f_b)
    }

    /// The inertia about the pivot, diag(Ixx + m d², Iyy + m d², Izz).
    #[inline(always)]
    pub fn inertia(&self, inertia: DVec3, mass: f64) -> DVec3 {
        let md2 = mass * self.d * self.d;
        inertia + DVec3::new(md2, md2, 0.0)
    }
}

impl Effect for PendulumOffset {
    const NAME: &'static str = "pendulum_offset";
    const KEYS: &'static [Key] = &[Key {
        name: "d",
        symbol: "d",
        unit: "m",
        shape: Shape::Scalar,
        slider: (-0.3, 0.3),
        log: false,
        valid: Valid::Finite,
        help: "Distance of the centre of mass below the pivot (negative: above).",
    }];
    const APPLIES: Applies = Applies::Rig;
    const SUMMARY: &'static str = "On a rig: the centre of mass a distance d below the pivot.\nτ = r_cg × Rᵀ·(0, 0, −m·g),  r_cg = (0, 0, −d);  I + m·d² about x, y";
    const CAUSE: &'static str = "The bench's pivot is not at the centre of mass, so gravity swings the vehicle like a pendulum (pendulum offset)";
    const NEEDS_ROTATION: bool = true;
    fn read(o: &Obj) -> Result<Self> {
        Ok(PendulumOffset {
            d: Self::KEYS[0].read_f64(o)?,
        })
    }
    fn write(&self) -> Map<String, Value> {
        let mut m = Map::new();
        m.insert("d".into(), num(self.d));
        m
    }
    fn to_vec(&self) -> Vec<f64> {
        vec![self.d]
    }
    fn from_vec(v: &[f64]) -> Self {
        PendulumOffset { d: v[0] }
    }
    fn check(&self, _v: &Vehicle) -> Option<(&'static str, String)> {
        None
    }
    fn typical(_v: &Vehicle) -> Self {
        PendulumOffset { d: 0.02 }
    }
    /// |d| ≤ 2·arm: a bench holds the vehicle near its centre.
    fn search(v: &Vehicle, s: &Sight) -> Search {
        on_rig(s)?;
        Ok(vec![Spec::scalar(0.01, -2.0 * v.arm, 2.0 * v.arm, &[0.0])])
    }
    /// d; its inertia term is in the model's inertia about the pivot.
    fn pack(&self, _v: &Vehicle, rig: Rig) -> Option<Pack<f64>> {
        Self::APPLIES.on(rig).then_some([self.d, 0.0, 0.0, 0.0])
    }
    #[inline(always)]
    fn torque<T: Real>(c: &Pack<T>, x: &Ctx<T>, tau: &mut V3<T>) {
        if let Some(r) = x.r {
            *tau += Self::torque_of(c[0], r, x.mass, x.g);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn restoring_when_below_and_zero_when_level() {
        let p = PendulumOffset { d: 0.02 };
        let level = p.torque(&DMat3::IDENTITY, 1.2, 9.81);
        assert!(level.length() < 1e-15);
        let rolled = DMat3::from_rotation_x(0.1);
        let t = p.torque(&rolled, 1.2, 9.81);
        assert!((t.x - (-1.2 * 9.81 * 0.02 * 0.1f64.sin())).abs() < 1e-14);
        let pitched = DMat3::from_rotation_y(0.1);
        assert!(
            p.torque(&pitched, 1.2, 9.81).y < 0.0,
            "restoring in pitch too"
        );
        let above = PendulumOffset { d: -0.02 };
        assert!(
            above.torque(&rolled, 1.2, 9.81).x > 0.0,
            "above the pivot it tips over"
        );
    }
}
