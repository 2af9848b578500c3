//! Frames and attitude (FORMATS §1): Z-Y-X Tait–Bryan angles and quaternions.
//!
//! R = Rz(ψ)·Ry(θ)·Rx(φ) maps body to inertial. The quaternion q (body to
//! inertial) obeys q̇ = ½·q ⊗ (0, ν) (the survey's quaternion model); the Euler
//! angles obey φ̇ = p + (q·sφ + r·cφ)·tθ, θ̇ = q·cφ − r·sφ,
//! ψ̇ = (q·sφ + r·cφ)/cθ, singular at θ = ±90°.

use crate::lanes::{Real, M3, V3};
use glam::{DMat3, DQuat, DVec3, EulerRot};

/// R = Rz(ψ)·Ry(θ)·Rx(φ), written out as in the contract.
pub fn rotation_from_euler(roll: f64, pitch: f64, yaw: f64) -> DMat3 {
    rotation_of_euler(roll, pitch, yaw).into()
}

/// [`rotation_from_euler`] for one vehicle or a batch ([`crate::lanes`]).
#[inline(always)]
pub fn rotation_of_euler<T: Real>(roll: T, pitch: T, yaw: T) -> M3<T> {
    let (sf, cf) = roll.sin_cos();
    let (st, ct) = pitch.sin_cos();
    let (sp, cp) = yaw.sin_cos();
    M3 {
        x_axis: V3::new(cp * ct, sp * ct, -st),
        y_axis: V3::new(cp * st * sf - sp * cf, sp * st * sf + cp * cf, ct * sf),
        z_axis: V3::new(cp * st * cf + sp * sf, sp * st * cf - cp * sf, ct * cf),
    }
}

/// The quaternion of R = Rz(ψ)·Ry(θ)·Rx(φ).
pub fn quat_from_euler(roll: f64, pitch: f64, yaw: f64) -> DQuat {
    DQuat::from_euler(EulerRot::ZYX, yaw, pitch, roll)
}

/// Rotation matrix of a (near-)unit quaternion (w, x, y, z), normalised:
/// R(q/|q|), with the one division 2/|q|² (the factor 2 of the formula folded
/// into it, which changes no bit).
#[inline(always)]
pub fn rotation_from_quat(q: [f64; 4]) -> DMat3 {
    rotation_of_quat(q).into()
}

/// [`rotation_from_quat`] for one vehicle or a batch ([`crate::lanes`]).
#[inline(always)]
pub fn rotation_of_quat<T: Real>(q: [T; 4]) -> M3<T> {
    let [w, x, y, z] = q;
    let one = T::splat(1.0);
    let s = T::splat(2.0) / (w * w + x * x + y * y + z * z);
    let (xs, ys, zs) = (x * s, y * s, z * s);
    let (xx, yy, zz) = (x * xs, y * ys, z * zs);
    let (xy, xz, yz) = (x * ys, x * zs, y * zs);
    let (wx, wy, wz) = (w * xs, w * ys, w * zs);
    M3 {
        x_axis: V3::new(one - (yy + zz), xy + wz, xz - wy),
        y_axis: V3::new(xy - wz, one - (xx + zz), yz + wx),
        z_axis: V3::new(xz + wy, yz - wx, one - (xx + yy)),
    }
}

/// The third column of [`rotation_from_quat`] (the body z axis in the
/// inertial frame, the thrust's direction), without the rest of the matrix.
#[inline(always)]
pub fn thrust_axis_from_quat(q: [f64; 4]) -> DVec3 {
    thrust_axis_of_quat(q).into()
}

/// [`thrust_axis_from_quat`] for one vehicle or a batch ([`crate::lanes`]).
#[inline(always)]
pub fn thrust_axis_of_quat<T: Real>(q: [T; 4]) -> V3<T> {
    let [w, x, y, z] = q;
    let s = T::splat(2.0) / (w * w + x * x + y * y + z * z);
    let (xs, ys, zs) = (x * s, y * s, z * s);
    V3::new(
        x * zs + w * ys,
        y * zs - w * xs,
        T::splat(1.0) - (x * xs + y * ys),
    )
}

/// (roll, pitch, yaw) of R, each in the principal range (pitch in ±90°).
pub fn euler_from_rotation(r: &DMat3) -> [f64; 3] {
    // R31 = −sθ, R32 = cθ·sφ, R33 = cθ·cφ, R21 = sψ·cθ, R11 = cψ·cθ.
    let r31 = r.x_axis.z;
    let pitch = (-r31).clamp(-1.0, 1.0).asin();
    let roll = r.y_axis.z.atan2(r.z_axis.z);
    let yaw = r.x_axis.y.atan2(r.x_axis.x);
    [roll, pitch, yaw]
}

/// Euler-angle rates from body rates (singular at θ = ±90°).
#[inline(always)]
pub fn euler_rates(roll: f64, pitch: f64, nu: DVec3) -> DVec3 {
    euler_rates_of(roll, pitch, nu.into()).into()
}

/// [`euler_rates`] for one vehicle or a batch ([`crate::lanes`]).
#[inline(always)]
pub fn euler_rates_of<T: Real>(roll: T, pitch: T, nu: V3<T>) -> V3<T> {
    let (sf, cf) = roll.sin_cos();
    let (st, ct) = pitch.sin_cos();
    let a = nu.y * sf + nu.z * cf;
    V3::new(nu.x + a * st / ct, nu.y * cf - nu.z * sf, a / ct)
}

/// The angle equal to `a` modulo 2π that is closest to `prev`.
pub fn unwrap_near(a: f64, prev: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    let r = (prev - a) / tau;
    // |r| < 0.5 rounds to a zero of r's sign: skip the call to `round` (a
    // library call on baseline x86-64) in that, the usual, case, with the
    // same result bit for bit.
    let k = if r.abs() < 0.5 {
        0.0f64.copysign(r)
    } else {
        r.round()
    };
    a + k * tau
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn quaternion_and_matrix_and_angles_agree() {
        for &(f, t, p) in &[(0.3, -0.4, 2.0), (-2.5, 1.2, -3.0), (0.0, 0.0, 0.0)] {
            let r = rotation_from_euler(f, t, p);
            let q = quat_from_euler(f, t, p);
            let rq = rotation_from_quat([q.w, q.x, q.y, q.z]);
            assert!(
                (r - rq).abs_diff_eq(DMat3::ZERO, 1e-14)
                    || (r - rq).to_cols_array().iter().all(|x| x.abs() < 1e-14)
            );
            let [f2, t2, p2] = euler_from_rotation(&r);
            assert!((f2 - f).abs() < 1e-12 && (t2 - t).abs() < 1e-12 && (p2 - p).abs() < 1e-12);
            // R is a rotation: orthogonal with determinant 1.
            assert!(((r * r.transpose()) - DMat3::IDENTITY)
                .to_cols_array()
                .iter()
                .all(|x| x.abs() < 1e-14));
            assert!((r.determinant() - 1.0).abs() < 1e-14);
        }
    }

    #[test]
    fn unwrap_keeps_angles_continuous() {
        assert!((unwrap_near(-3.1, 3.1) - (-3.1 + std::f64::consts::TAU)).abs() < 1e-15);
        assert_eq!(unwrap_near(0.5, 0.4), 0.5);
        assert!((unwrap_near(0.1, 12.6) - (0.1 + 2.0 * std::f64::consts::TAU)).abs() < 1e-12);
    }
}
