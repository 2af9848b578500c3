//! The position cascade: position → acceleration → attitude setpoints (and
//! thrust) → the attitude loop's rates and moments.
//!
//! Acceleration. With the loops of [`crate::control::pid`], horizontally
//! (one gain set for x and y, the speed limited as a vector so a long move
//! goes in a straight line):
//!   v_d = sat_|·|((kp/kd)·(p_d − p), max_rate),
//!   a_xy = kd·(v_d − v) + ki·∫(v_d − v)·kd/kp dt
//! and vertically the altitude loop a_z = kd_z·(v_dz − v_z) + ki_z·∫e_z with
//! a_z ∈ [−max_accel_down, max_accel_up].
//!
//! Attitude setpoints. The thrust must point along f = a + (0, 0, g). With
//! R·e_z = Rz(ψ)·(sθ·cφ, −sφ, cθ·cφ) (FORMATS §1) and f' = Rz(−ψ)·f:
//!   θ_d = atan2(f'_x, f_z),  φ_d = atan2(−f'_y, sqrt(f'_x² + f_z²)),
//! which near hover are θ_d ≈ (a_x·cψ + a_y·sψ)/g, φ_d ≈ (a_x·sψ − a_y·cψ)/g:
//! a positive roll moves the vehicle towards −y, a positive pitch towards +x.
//! The tilt is limited to max_tilt by limiting |a_xy| ≤ f_z·tan(max_tilt).
//!
//! Thrust with tilt compensation (the PID paper: T = m·g/(cosφ·cosθ) holds
//! the altitude at any attitude):
//!   T = m·(g + a_z)/(cosφ·cosθ)
//! with the measured angles, cosφ·cosθ floored at 0.5 (beyond 60° of tilt the
//! rotors cannot hold the height anyway, and the floor keeps T bounded).

use super::pid::{Gains, Integrator};
use crate::num::MinMax;

/// The smallest cosφ·cosθ used in the thrust's tilt compensation.
pub const MIN_TILT_COS: f64 = 0.5;

/// The state of the position cascade: integrals of the x, y, z errors.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PositionController {
    pub integ: [Integrator; 3],
    /// The velocity setpoint of the last update (m/s).
    pub velocity_setpoint: [f64; 3],
}

impl PositionController {
    /// Horizontal acceleration (m/s²) towards `target` (x, y); the speed
    /// asked is limited as a vector to `g.max_rate`. `hold` stops the
    /// integrals (the tilt or the mixer saturated).
    pub fn horizontal(
        &mut self,
        g: &Gains,
        target: [f64; 2],
        pos: [f64; 2],
        vel: [f64; 2],
        dt: f64,
        hold: bool,
    ) -> [f64; 2] {
        let e = [target[0] - pos[0], target[1] - pos[1]];
        let raw = [g.raw_rate(e[0]), g.raw_rate(e[1])];
        let n = (raw[0] * raw[0] + raw[1] * raw[1]).sqrt();
        let f = if n > g.max_rate { g.max_rate / n } else { 1.0 };
        let v_d = [raw[0] * f, raw[1] * f];
        let mut a = [0.0; 2];
        for j in 0..2 {
            self.velocity_setpoint[j] = v_d[j];
            a[j] = g.output_with_rate(e[j], v_d[j], vel[j], &mut self.integ[j], dt, hold);
        }
        a
    }

    /// Vertical acceleration (m/s²) towards height `z_d`, with the climb
    /// rate feed-forward `vz_ff` (m/s), before the acceleration limits.
    #[allow(clippy::too_many_arguments)]
    pub fn vertical(
        &mut self,
        g: &Gains,
        z_d: f64,
        z: f64,
        vz: f64,
        vz_ff: f64,
        dt: f64,
        hold: bool,
    ) -> f64 {
        let e = z_d - z;
        let vd =
            (g.raw_rate(e).clamp(-g.max_rate, g.max_rate) + vz_ff).clamp(-g.max_rate, g.max_rate);
        self.velocity_setpoint[2] = vd;
        g.output_with_rate(e, vd, vz, &mut self.integ[2], dt, hold)
    }

    /// Forget the integrals.
    pub fn reset(&mut self) {
        *self = PositionController::default();
    }
}

/// Limit a horizontal acceleration so the tilt stays within `max_tilt` for a
/// vertical specific force `fz` = g + a_z; returns it and whether it was cut.
pub fn limit_tilt(a_xy: [f64; 2], fz: f64, max_tilt: f64) -> ([f64; 2], bool) {
    limit_tilt_tan(a_xy, fz, max_tilt.tan())
}

/// [`limit_tilt`] with tan(max_tilt) given (the controller keeps it).
pub fn limit_tilt_tan(a_xy: [f64; 2], fz: f64, tan_max_tilt: f64) -> ([f64; 2], bool) {
    let lim = fz.fmax(0.0) * tan_max_tilt;
    let n = (a_xy[0] * a_xy[0] + a_xy[1] * a_xy[1]).sqrt();
    if n > lim {
        let f = if n > 0.0 { lim / n } else { 0.0 };
        ([a_xy[0] * f, a_xy[1] * f], true)
    } else {
        (a_xy, false)
    }
}

/// (φ_d, θ_d) that point the thrust along a + (0, 0, g) at heading ψ.
pub fn tilt_from_accel(a: [f64; 3], yaw: f64, g: f64) -> (f64, f64) {
    let (sp, cp) = yaw.sin_cos();
    let (fx, fy, fz) = (a[0], a[1], a[2] + g);
    let fxp = cp * fx + sp * fy;
    let fyp = -sp * fx + cp * fy;
    let fz = fz.fmax(1e-6);
    let pitch = fxp.atan2(fz);
    let roll = (-fyp).atan2((fxp * fxp + fz * fz).sqrt());
    (roll, pitch)
}

/// T = m·(g + a_z)/(cosφ·cosθ) at the measured roll and pitch (never below 0).
pub fn thrust_for(mass: f64, g: f64, a_z: f64, roll: f64, pitch: f64) -> f64 {
    let c = (roll.cos() * pitch.cos()).fmax(MIN_TILT_COS);
    (mass * (g + a_z) / c).fmax(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::frames::rotation_from_euler;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn tilt_points_the_thrust_along_the_wanted_force() {
        let g = 9.81;
        for &(a, yaw) in &[
            ([1.0, -2.0, 0.5], 0.3),
            ([-3.0, 0.5, -1.0], -2.0),
            ([0.0, 0.0, 0.0], 1.0),
        ] {
            let (roll, pitch) = tilt_from_accel(a, yaw, g);
            let r = rotation_from_euler(roll, pitch, yaw);
            let f = [a[0], a[1], a[2] + g];
            let n = (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt();
            let ez = r.z_axis;
            assert!(
                (ez.x - f[0] / n).abs() < 1e-12
                    && (ez.y - f[1] / n).abs() < 1e-12
                    && (ez.z - f[2] / n).abs() < 1e-12
            );
        }
        // Positive roll moves towards −y, positive pitch towards +x (ERRATA).
        let (roll, _) = tilt_from_accel([0.0, -1.0, 0.0], 0.0, g);
        assert!(roll > 0.0);
        let (_, pitch) = tilt_from_accel([1.0, 0.0, 0.0], 0.0, g);
        assert!(pitch > 0.0);
    }

    #[test]
    fn thrust_is_tilt_compensated() {
        let (m, g) = (0.468, 9.81);
        assert!((thrust_for(m, g, 0.0, 0.0, 0.0) - m * g).abs() < 1e-12);
        let t = thrust_for(m, g, 0.0, 0.3, -0.2);
        assert!(
            (t * 0.3f64.cos() * 0.2f64.cos() - m * g).abs() < 1e-12,
            "vertical part is m·g"
        );
        assert_eq!(thrust_for(m, g, -20.0, 0.0, 0.0), 0.0);
        assert!((thrust_for(m, g, 0.0, 1.5, 0.0) - m * g / MIN_TILT_COS).abs() < 1e-12);
    }

    #[test]
    fn long_moves_ask_a_bounded_speed_along_the_line() {
        let gains = Gains::placed(2.0, 1.0, 0.4, 1.0, 2.0);
        let mut c = PositionController::default();
        let a = c.horizontal(&gains, [3.0, 4.0], [0.0, 0.0], [0.0, 0.0], 1e-3, false);
        let v = c.velocity_setpoint;
        assert!(((v[0] * v[0] + v[1] * v[1]).sqrt() - 1.0).abs() < 1e-12);
        assert!((v[1] / v[0] - 4.0 / 3.0).abs() < 1e-12);
        assert!((a[1] / a[0] - 4.0 / 3.0).abs() < 1e-12);
        let (lim, cut) = limit_tilt([10.0, 0.0], 9.81, 0.5);
        assert!(cut && (lim[0] - 9.81 * 0.5f64.tan()).abs() < 1e-12);
    }
}
