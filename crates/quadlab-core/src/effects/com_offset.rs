//! `com_offset` (v2): the centre of mass is not at the centre of the rotors.
//!
//! A payload or a battery off centre puts the centre of mass at r_c =
//! (dx, dy, 0) in the body frame from the centre of the rotors. The
//! equations of FORMATS §1 still hold about the centre of mass; only the
//! rotors' positions relative to it move by −r_c, so their thrust adds the
//! moment
//!
//! τ = −r_c × (0, 0, T) = (−dy·T, dx·T, 0)
//!
//! (FORMATS §4), with T the total thrust; the inertia is unchanged. A
//! level hover then needs unequal rotor thrusts: more on the side the mass
//! sits, with the total thrust m·g and the yaw balance kept, which is how a
//! diagnosis tells it from `motor_imbalance` (one weak rotor changes the
//! yaw balance of the commands and the total they give). Free flight only:
//! on a rig `pendulum_offset` says where the centre of mass sits.

use super::effect::*;
use crate::error::Result;
use crate::json::{nums, Obj};
use crate::lanes::{Real, V3};
use crate::rigs::Rig;
use serde_json::{Map, Value};

/// Parameters of `com_offset`.
#[derive(Clone, Debug, PartialEq)]
pub struct ComOffset {
    /// `r_c`: [dx, dy], the centre of mass from the centre of the rotors in
    /// the body frame, m.
    pub r_c: [f64; 2],
}

impl ComOffset {
    /// τ = (−dy·T, dx·T, 0) for total thrust `thrust`.
    #[inline(always)]
    pub fn torque_of<T: Real>(dx: T, dy: T, thrust: T) -> [T; 2] {
        [-(dy * thrust), dx * thrust]
    }
}

impl Effect for ComOffset {
    const NAME: &'static str = "com_offset";
    const KEYS: &'static [Key] = &[Key {
        name: "r_c",
        symbol: "r_c",
        unit: "m",
        shape: Shape::Vec2,
        slider: (-0.05, 0.05),
        log: false,
        valid: Valid::Finite,
        help: "Where the centre of mass sits from the centre of the rotors, [dx, dy] in the body frame.",
    }];
    const APPLIES: Applies = Applies::Free;
    const SUMMARY: &'static str = "The centre of mass off the centre of the rotors (a payload or battery off centre; free flight only).\nτ = −r_c × (0, 0, T) = (−dy·T, dx·T, 0)";
    const CAUSE: &'static str = "The centre of mass is off the centre of the rotors, so the thrust tilts the vehicle until the rotors on that side work harder (centre-of-mass offset)";
    fn read(o: &Obj) -> Result<Self> {
        let v = o
            .map
            .get("r_c")
            .ok_or_else(|| o.err("r_c", "missing required key"))?;
        let arr = v.as_array().filter(|a| a.len() == 2).ok_or_else(|| {
            o.err(
                "r_c",
                format!("expected an array of 2 numbers [dx, dy], found {v}"),
            )
        })?;
        let mut r_c = [0.0; 2];
        for (i, x) in arr.iter().enumerate() {
            match x.as_f64() {
                Some(f) if f.is_finite() => r_c[i] = f,
                _ => return Err(o.err(&format!("r_c[{i}]"), format!("must be finite, found {x}"))),
            }
        }
        Ok(ComOffset { r_c })
    }
    fn write(&self) -> Map<String, Value> {
        let mut m = Map::new();
        m.insert("r_c".into(), nums(&self.r_c));
        m
    }
    fn to_vec(&self) -> Vec<f64> {
        self.r_c.to_vec()
    }
    fn from_vec(v: &[f64]) -> Self {
        ComOffset { r_c: [v[0], v[1]] }
    }
    /// The centre of mass must lie inside the rotors: |r_c| < arm (beyond,
    /// no thrust split could hold it level).
    fn check(&self, v: &Vehicle) -> Option<(&'static str, String)> {
        let d = self.r_c[0].hypot(self.r_c[1]);
        (d >= v.arm).then(|| {
            (
                "r_c",
                format!(
                    "must lie inside the rotors (|r_c| < arm = {} m), found |r_c| = {d} m",
                    v.arm
                ),
            )
        })
    }
    fn typical(v: &Vehicle) -> Self {
        ComOffset {
            r_c: [0.03 * v.arm, 0.0],
        }
    }
    /// |dx|, |dy| ≤ arm/2: a centre of mass half-way out along an arm would
    /// leave the far rotors almost idle.
    fn search(v: &Vehicle, s: &Sight) -> Search {
        translational(s)?;
        if !s.rotors_on {
            return Err("the rotors are off".into());
        }
        let a = 0.5 * v.arm;
        Ok(vec![Spec::uniform(2, 0.01 * v.arm, -a, a, 0.0)])
    }
    fn pack(&self, _v: &Vehicle, rig: Rig) -> Option<Pack<f64>> {
        Self::APPLIES
            .on(rig)
            .then_some([self.r_c[0], self.r_c[1], 0.0, 0.0])
    }
    #[inline(always)]
    fn torque<T: Real>(c: &Pack<T>, x: &Ctx<T>, tau: &mut V3<T>) {
        let [tx, ty] = Self::torque_of(c[0], c[1], x.thrust);
        tau.x += tx;
        tau.y += ty;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::rotor::{positions, SPIN};
    use crate::model::Layout;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn a_level_hover_needs_the_thrust_centroid_over_the_centre_of_mass() {
        // Static balance about the centre of mass: Σ (r_i − r_c) × f_i ẑ = 0
        // with Σ f_i = m·g and the yaw moments balanced. For the x layout the
        // four thrusts f_i = m·g/4·(1 + (x_i·dx + y_i·dy)/(L²/2)) put the
        // thrust centroid Σ f_i·r_i/T at r_c; the rotor moments plus the
        // effect's moment then vanish.
        let (m, g, arm) = (0.033, 9.81, 0.046);
        let (dx, dy) = (0.002, -0.0015);
        let r = positions(Layout::X, arm);
        let t = m * g;
        let f: Vec<f64> = r
            .iter()
            .map(|ri| 0.25 * t * (1.0 + (ri[0] * dx + ri[1] * dy) / (0.5 * arm * arm)))
            .collect();
        let total: f64 = f.iter().sum();
        assert!((total - t).abs() < 1e-15);
        let tau_x: f64 = (0..4).map(|i| r[i][1] * f[i]).sum();
        let tau_y: f64 = (0..4).map(|i| -r[i][0] * f[i]).sum();
        let [ex, ey] = ComOffset::torque_of(dx, dy, total);
        assert!((tau_x + ex).abs() < 1e-16, "{tau_x} {ex}");
        assert!((tau_y + ey).abs() < 1e-16, "{tau_y} {ey}");
        // That split keeps the yaw balance: Σ −s_i·f_i (b/k the same for all)
        // is zero, which a single weak rotor cannot do.
        let yaw: f64 = (0..4).map(|i| -SPIN[i] * f[i]).sum();
        assert!(yaw.abs() < 1e-16, "{yaw}");
    }

    #[test]
    fn the_offset_must_lie_inside_the_rotors() {
        let v = Vehicle {
            mass: 0.03,
            g: 9.81,
            arm: 0.046,
            k: 2e-8,
            b: 1.2e-10,
            inertia: [1.6e-5, 1.6e-5, 2.9e-5],
            hover_w: 1900.0,
        };
        assert!(ComOffset { r_c: [0.01, 0.0] }.check(&v).is_none());
        let (key, why) = ComOffset { r_c: [0.04, 0.03] }.check(&v).unwrap();
        assert_eq!(key, "r_c");
        assert!(why.contains("arm"), "{why}");
    }
}
