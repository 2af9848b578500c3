//! `gyroscopic`: the moment of the spinning rotors when the body turns.
//!
//! τ = −J_r · ν × (0, 0, Ω), Ω = Σ s_i·ω_i = ω1 − ω2 + ω3 − ω4 (FORMATS §4).
//! This is the gyroscopic term of the VRML paper's eq. (15) (its I_r and ω_Γ)
//! and of the survey's eq. (6), with the sign of ERRATA.md: rotors 1 and 3 spin
//! counter-clockwise, along +z_b. ω_i are the actual rotor speeds (after
//! `motor_lag` when present).

use super::effect::*;
use crate::error::Result;
use crate::json::{num, Obj};
use crate::lanes::{Real, V3};
use crate::rigs::Rig;
use glam::DVec3;
use serde_json::{Map, Value};

/// Parameters of `gyroscopic`.
#[derive(Clone, Debug, PartialEq)]
pub struct Gyroscopic {
    /// `J_r`: rotor (and motor) inertia about its axis, kg·m².
    pub j_r: f64,
}

impl Gyroscopic {
    /// The moment (body frame, N·m) for body rates `nu` and Ω = Σ s_i·ω_i.
    #[inline(always)]
    pub fn torque(&self, nu: DVec3, omega_sum: f64) -> DVec3 {
        let [x, y] = Self::torque_xy_of(self.j_r, nu.into(), omega_sum);
        DVec3::new(x, y, 0.0)
    }

    /// The x and y components of τ = −J_r·ν × (0, 0, Ω) (its z is zero):
    /// ν × (0,0,Ω) = (q·Ω, −p·Ω, 0); for one vehicle or a batch
    /// ([`crate::lanes`]).
    #[inline(always)]
    pub fn torque_xy_of<T: Real>(j_r: T, nu: V3<T>, omega_sum: T) -> [T; 2] {
        let jo = j_r * omega_sum;
        [-jo * nu.y, jo * nu.x]
    }
}

impl Effect for Gyroscopic {
    const NAME: &'static str = "gyroscopic";
    const KEYS: &'static [Key] = &[Key {
        name: "J_r",
        symbol: "J_r",
        unit: "kg·m²",
        shape: Shape::Scalar,
        slider: (0.0, 1e-3),
        log: false,
        valid: Valid::NonNegative,
        help: "Moment of inertia of one rotor (motor bell and propeller) about its axis.",
    }];
    const APPLIES: Applies = Applies::Both;
    const SUMMARY: &'static str =
        "Gyroscopic moment of the rotors.\nτ = −J_r · ν × (0, 0, Ω),  Ω = Σ s_i·ω_i";
    const CAUSE: &'static str =
        "Roll and pitch are coupled through the spinning rotors (gyroscopic moment of the rotors)";
    fn read(o: &Obj) -> Result<Self> {
        Ok(Gyroscopic {
            j_r: Self::KEYS[0].read_f64(o)?,
        })
    }
    fn write(&self) -> Map<String, Value> {
        let mut m = Map::new();
        m.insert("J_r".into(), num(self.j_r));
        m
    }
    fn to_vec(&self) -> Vec<f64> {
        vec![self.j_r]
    }
    fn from_vec(v: &[f64]) -> Self {
        Gyroscopic { j_r: v[0] }
    }
    fn check(&self, _v: &Vehicle) -> Option<(&'static str, String)> {
        None
    }
    /// The VRML paper's 3.357e-5 kg·m² for its 450-class vehicle, scaled by
    /// the yaw inertia.
    fn typical(v: &Vehicle) -> Self {
        Gyroscopic {
            j_r: 3.357e-5 * v.inertia[2] / 8.801e-3,
        }
    }
    /// J_r ≤ 5 % of Izz: four rotors are a small part of the vehicle.
    fn search(v: &Vehicle, s: &Sight) -> Search {
        if matches!(s.rig, Rig::HingeX | Rig::HingeY) {
            return Err("on a one-axis hinge the gyroscopic moment acts on a held axis".into());
        }
        if !s.rotors_on {
            return Err("the rotors are off".into());
        }
        if !s.turns {
            return Err("the log measures no angle or rate".into());
        }
        let izz = v.inertia[2];
        Ok(vec![Spec::scalar(0.005 * izz, 0.0, 0.05 * izz, &[0.0])])
    }
    fn pack(&self, _v: &Vehicle, _rig: Rig) -> Option<Pack<f64>> {
        Some([self.j_r, 0.0, 0.0, 0.0])
    }
    #[inline(always)]
    fn torque<T: Real>(c: &Pack<T>, x: &Ctx<T>, tau: &mut V3<T>) {
        let [tx, ty] = Self::torque_xy_of(c[0], x.nu, x.omega_sum);
        tau.x += tx;
        tau.y += ty;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn is_a_cross_product_that_does_no_work() {
        let g = Gyroscopic { j_r: 3.357e-5 };
        let nu = DVec3::new(0.3, -0.7, 1.1);
        let tau = g.torque(nu, 120.0);
        assert!(
            tau.dot(nu).abs() < 1e-15,
            "a gyroscopic moment does no work"
        );
        assert_eq!(tau.z, 0.0);
        let expect = -g.j_r * nu.cross(DVec3::new(0.0, 0.0, 120.0));
        assert!((tau - expect).length() < 1e-15);
    }
}
