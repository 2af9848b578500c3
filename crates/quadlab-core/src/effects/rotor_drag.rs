//! `rotor_drag` (v2): each rotor's drag, proportional to its speed and to
//! the airspeed of its hub.
//!
//! A rotor moving edgewise through the air tilts its disc back (blade
//! flapping) and drags (induced and profile drag); both grow with the rotor
//! speed and the hub's airspeed (Faessler, Franchi and Scaramuzza 2018,
//! "Differential flatness of quadrotor dynamics subject to rotor drag";
//! RotorPy's rotor drag). Rotor i at r_i has hub velocity, in the body
//! frame,
//!
//! u_i = v_b + ν × r_i,  v_b = Rᵀ·v,
//!
//! and adds the body-frame force F_i = −ω_i·(k_d·u_ix, k_d·u_iy, k_z·u_iz)
//! acting at r_i (FORMATS §4):
//!
//! F = R·Σ F_i,  τ = Σ r_i × F_i.
//!
//! ω_i are the actual rotor speeds (after `motor_lag` and `input_delay`).
//! In hover translation it looks like linear drag of 4·ω_h·k_d (kg/s) along
//! the body's x and y; unlike linear drag it grows with thrust, acts in the
//! body frame, and turns the body when it rotates (a yaw rate drags every
//! hub sideways: τz = −k_d·r·Σ ω_i·|r_i|²). For a Crazyflie k_d ≈ 1e-6
//! kg/rad.

use super::effect::*;
use crate::error::Result;
use crate::json::{num, Obj};
use crate::lanes::{Real, V3};
use crate::rigs::Rig;
use serde_json::{Map, Value};

/// Parameters of `rotor_drag`.
#[derive(Clone, Debug, PartialEq)]
pub struct RotorDrag {
    /// `k_d`: in-plane drag per rotor speed and hub speed, kg/rad.
    pub k_d: f64,
    /// `k_z`: axial drag per rotor speed and hub speed, kg/rad.
    pub k_z: f64,
}

impl RotorDrag {
    /// The body-frame force Σ F_i (N, with k_d, k_z as given: per unit mass
    /// when they are) and the moment Σ r_i × F_i (N·m) of rotors at
    /// `rotor_xy` (in the plane z_b = 0) spinning at `w`, with the body
    /// moving at `v_b` and turning at `nu`.
    #[inline(always)]
    pub fn body_of<T: Real>(
        k_d: T,
        k_z: T,
        v_b: V3<T>,
        nu: V3<T>,
        w: &[T; 4],
        rotor_xy: &[[T; 2]; 4],
    ) -> (V3<T>, V3<T>) {
        let zero = T::splat(0.0);
        let mut f = V3::new(zero, zero, zero);
        let mut tau = V3::new(zero, zero, zero);
        for i in 0..4 {
            let [x, y] = rotor_xy[i];
            // u = v_b + ν × (x, y, 0)
            let u = V3::new(
                v_b.x - nu.z * y,
                v_b.y + nu.z * x,
                v_b.z + nu.x * y - nu.y * x,
            );
            let fi = V3::new(-w[i] * k_d * u.x, -w[i] * k_d * u.y, -w[i] * k_z * u.z);
            f += fi;
            // (x, y, 0) × F_i
            tau += V3::new(y * fi.z, -(x * fi.z), x * fi.y - y * fi.x);
        }
        (f, tau)
    }
}

impl Effect for RotorDrag {
    const NAME: &'static str = "rotor_drag";
    const KEYS: &'static [Key] = &[
        Key {
            name: "k_d",
            symbol: "k_d",
            unit: "kg/rad",
            shape: Shape::Scalar,
            slider: (1e-8, 1e-3),
            log: true,
            valid: Valid::NonNegative,
            help: "In-plane drag of a rotor per unit of its speed and of its hub's airspeed (N per m/s per rad/s).",
        },
        Key {
            name: "k_z",
            symbol: "k_z",
            unit: "kg/rad",
            shape: Shape::Scalar,
            slider: (1e-9, 1e-3),
            log: true,
            valid: Valid::NonNegative,
            help: "Axial drag of a rotor per unit of its speed and of its hub's axial airspeed.",
        },
    ];
    const APPLIES: Applies = Applies::Both;
    const SUMMARY: &'static str = "Rotor drag: each rotor drags in proportion to its speed and its hub's airspeed.\nF_i = −ω_i·(k_d·u_x, k_d·u_y, k_z·u_z),  u_i = v_b + ν × r_i;  F = R·Σ F_i,  τ = Σ r_i × F_i";
    const CAUSE: &'static str = "Each rotor drags in proportion to its speed and to its hub's airspeed, a drag that grows with thrust and turns the body when it rotates (rotor drag)";
    const NEEDS_ROTATION: bool = true;
    fn read(o: &Obj) -> Result<Self> {
        Ok(RotorDrag {
            k_d: Self::KEYS[0].read_f64(o)?,
            k_z: Self::KEYS[1].read_f64(o)?,
        })
    }
    fn write(&self) -> Map<String, Value> {
        let mut m = Map::new();
        m.insert("k_d".into(), num(self.k_d));
        m.insert("k_z".into(), num(self.k_z));
        m
    }
    fn to_vec(&self) -> Vec<f64> {
        vec![self.k_d, self.k_z]
    }
    fn from_vec(v: &[f64]) -> Self {
        RotorDrag {
            k_d: v[0],
            k_z: v[1],
        }
    }
    fn check(&self, _v: &Vehicle) -> Option<(&'static str, String)> {
        None
    }
    /// Like a linear drag of 0.3·m kg/s at hover in the rotor plane (a
    /// Crazyflie's 0.01 kg/s of 33 g), half of it along the axis.
    fn typical(v: &Vehicle) -> Self {
        let k_d = 0.3 * v.mass / (4.0 * v.hover_w.max(1.0));
        RotorDrag {
            k_d,
            k_z: 0.5 * k_d,
        }
    }
    /// 4·ω_h·k ≤ 2·m: as linear drag at hover, no stronger than a drag
    /// that halts the vehicle in 0.5 s (and, turning, one that damps a
    /// yaw rate by at most 2·m·L², of the order of the vehicle's I_z/0.5 s).
    ///
    /// On a bench rig the hubs move only as the body turns, u_i = ν × r_i:
    /// a yaw rate drags them sideways (k_d, τz = −k_d·ν_z·Σ ω_i·|r_i|²), a
    /// roll or pitch rate moves them along the axis (k_z, a roll and pitch
    /// damping that grows with rotor speed). On a hinge the one moment left,
    /// k_z's damping of the hinge's axis, is `bearing_friction`'s law
    /// τ = −c·ν scaled by rotor speeds that barely change on a bench: the
    /// log cannot tell the two apart, so a hinge is left out. On a gimbal the
    /// two laws coincide only where k_z = 2·k_d (an isotropic damping) and
    /// the rotors keep one speed; elsewhere the held-out gain decides
    /// between them (the bearing friction of the gimbal cases stays found).
    fn search(v: &Vehicle, s: &Sight) -> Search {
        let free = if s.rig == Rig::Free {
            translational(s)?;
            vec![0, 1]
        } else {
            rig_components(s)?
        };
        if !s.rotors_on {
            return Err("the rotors are off".into());
        }
        let per = 4.0 * v.hover_w.max(1.0);
        Ok(vec![Spec::axes(
            2,
            &free,
            0.5 * v.mass / per,
            0.0,
            2.0 * v.mass / per,
            0.0,
        )])
    }
    /// k_d/m, k_z/m for the force; k_d, k_z for the moment.
    fn pack(&self, v: &Vehicle, _rig: Rig) -> Option<Pack<f64>> {
        Some([self.k_d / v.mass, self.k_z / v.mass, self.k_d, self.k_z])
    }
    #[inline(always)]
    fn force<T: Real>(c: &Pack<T>, x: &Ctx<T>, a: &mut V3<T>) {
        if let Some(r) = x.r {
            let v_b = r.tr_mul_vec(x.v);
            let (f, _) = Self::body_of(c[0], c[1], v_b, x.nu, x.w, x.rotor_xy);
            *a += r.mul_vec(f);
        }
    }
    #[inline(always)]
    fn torque<T: Real>(c: &Pack<T>, x: &Ctx<T>, tau: &mut V3<T>) {
        if let Some(r) = x.r {
            let v_b = r.tr_mul_vec(x.v);
            let (_, t) = Self::body_of(c[2], c[3], v_b, x.nu, x.w, x.rotor_xy);
            *tau += t;
        }
    }
}

/// The components of `rotor_drag` a bench rig can show: on a rig that
/// yaws (a gimbal, which turns about roll and pitch too) k_d from the yaw
/// and k_z from roll and pitch, when the log measures the turning (see
/// [`RotorDrag::search`]).
fn rig_components(s: &Sight) -> std::result::Result<Vec<usize>, String> {
    if !s.turns {
        return Err("the log measures no angle or rate".into());
    }
    if !s.free_axes.contains(&2) {
        return Err(format!(
            "rig {} does not yaw: its one moment left, a damping of the axis that turns, is bearing_friction's law",
            s.rig.name()
        ));
    }
    Ok(vec![0, 1])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::rotor::positions;
    use crate::model::Layout;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    fn xy(layout: Layout) -> [[f64; 2]; 4] {
        positions(layout, 0.2)
    }

    #[test]
    fn at_constant_speed_it_is_its_closed_form() {
        // Equal rotor speeds ω, body moving at v_b without turning: every hub
        // moves at v_b, so F = −4ω·(k_d·v_bx, k_d·v_by, k_z·v_bz) and the
        // moments of opposite rotors cancel.
        let (k_d, k_z, w) = (1.2e-6, 0.4e-6, 2000.0);
        let v_b = V3::new(0.7, -0.3, 0.2);
        for layout in [Layout::Plus, Layout::X] {
            let (f, tau) = RotorDrag::body_of(k_d, k_z, v_b, V3::zero(), &[w; 4], &xy(layout));
            let want = [
                -4.0 * w * k_d * 0.7,
                4.0 * w * k_d * 0.3,
                -4.0 * w * k_z * 0.2,
            ];
            for (got, want) in [f.x, f.y, f.z].iter().zip(want) {
                assert!((got - want).abs() < 1e-15, "{got} vs {want}");
            }
            assert!(tau.x.abs() + tau.y.abs() + tau.z.abs() < 1e-18, "{tau:?}");
        }
    }

    #[test]
    fn a_yaw_rate_drags_every_hub_and_brakes_the_yaw() {
        // Turning at r about z_b, hub i moves at r·(−y_i, x_i, 0): the drag
        // opposes it, τz = −k_d·r·Σ ω_i·(x_i² + y_i²), and no net force.
        let (k_d, r) = (1e-6, 3.0);
        let w = [1800.0, 2000.0, 2100.0, 1900.0];
        let (f, tau) = RotorDrag::body_of(
            k_d,
            0.0,
            V3::zero(),
            V3::new(0.0, 0.0, r),
            &w,
            &xy(Layout::X),
        );
        let want = -k_d * r * w.iter().sum::<f64>() * 0.04;
        assert!(
            (tau.z - want).abs() < 1e-15 * want.abs().max(1.0),
            "{} vs {want}",
            tau.z
        );
        // Unequal speeds leave a net force (the faster rotors drag more).
        let (f_eq, _) = RotorDrag::body_of(
            k_d,
            0.0,
            V3::zero(),
            V3::new(0.0, 0.0, r),
            &[2000.0; 4],
            &xy(Layout::X),
        );
        assert!(f_eq.x.abs() + f_eq.y.abs() < 1e-15);
        assert!(f.x.abs() + f.y.abs() > 0.0);
    }

    #[test]
    fn it_only_ever_takes_energy_out_of_the_motion() {
        // The power of the drag forces on the hubs, Σ F_i·u_i, is −Σ ω_i·(k_d·
        // (u_x² + u_y²) + k_z·u_z²) ≤ 0; it equals F·v_b + τ·ν.
        let w = [1500.0, 2200.0, 1900.0, 2050.0];
        let v_b = V3::new(0.4, -1.1, 0.3);
        let nu = V3::new(0.8, -0.5, 1.7);
        let (f, tau) = RotorDrag::body_of(1e-6, 3e-7, v_b, nu, &w, &xy(Layout::Plus));
        let power = f.dot(v_b) + tau.dot(nu);
        assert!(power < 0.0, "{power}");
    }

    #[test]
    fn a_roll_rate_moves_the_hubs_along_the_axis_and_damps_the_roll_by_k_z() {
        // ν = (p, 0, 0): u_i = ν × r_i = (0, 0, p·y_i), F_iz = −ω·k_z·p·y_i at
        // r_i, τx = Σ y_i·F_iz = −k_z·ω·p·Σ y_i² (a damping), no force.
        let (k_z, w, p) = (3e-7, 2000.0, 1.3);
        let r = xy(Layout::X);
        let (f, tau) = RotorDrag::body_of(1e-6, k_z, V3::zero(), V3::new(p, 0.0, 0.0), &[w; 4], &r);
        let sum_y2: f64 = r.iter().map(|q| q[1] * q[1]).sum();
        let want = -k_z * w * p * sum_y2;
        assert!((tau.x - want).abs() < 1e-15, "{} vs {want}", tau.x);
        assert!(tau.y.abs() < 1e-18 && tau.z.abs() < 1e-18);
        assert!(f.x.abs() + f.y.abs() + f.z.abs() < 1e-15);
    }

    #[test]
    fn on_a_bench_the_search_fits_what_the_free_axes_show() {
        let v = crate::model::Params::default().vehicle();
        let free = |rig| RotorDrag::search(&v, &Sight::example(rig)).map(|s| s[0].free.clone());
        // k_d from the yaw, k_z from roll and pitch; a hinge's one damping
        // is bearing friction's law.
        assert_eq!(free(Rig::Gimbal), Ok(vec![0, 1]));
        assert!(free(Rig::HingeX).is_err_and(|why| why.contains("bearing_friction")));
        assert!(free(Rig::HingeY).is_err());
        let blind = Sight {
            turns: false,
            ..Sight::example(Rig::Gimbal)
        };
        assert!(RotorDrag::search(&v, &blind).is_err());
    }
}
