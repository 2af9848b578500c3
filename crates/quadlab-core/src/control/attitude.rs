//! Attitude control: PD/PID on roll, pitch and yaw with body-rate damping,
//! the torques set from it as in the PID paper (τ = I·(Kp·e + Kd·ė + Ki·∫e),
//! its eq. (24)–(28)).
//!
//! With η = (φ, θ, ψ), e = wrap(η_d − η) (each angle brought into (−π, π]),
//! and the loops of [`crate::control::pid`]:
//!   η̇_d = clamp((kp/kd) ⊙ e, ±max_rate) + (0, 0, ψ̇_ff)
//!   ν_d = clamp(W(η)·η̇_d, ±max_rate),  W(η) the Euler-rate-to-body-rate map
//!         [1, 0, −sθ; 0, cφ, sφ·cθ; 0, −sφ, cφ·cθ] (the VRML paper's eq. (6))
//!   τ   = I ⊙ (kd ⊙ (ν_d − ν) + ki ⊙ ∫(ν_d − ν)·kd/kp dt) + ν × (I·ν)
//! The last term cancels the gyroscopic coupling of Euler's equation
//! I·ν̇ = τ − ν × (I·ν) (FORMATS §1), so each axis sees ν̇ = u: near hover the
//! closed loop of each angle is the double integrator under a PID law.
//! The integral holds while the mixer cuts that axis (anti-windup).

use super::pid::{Gains, Integrator};

/// Bring an angle into (−π, π].
pub fn wrap(a: f64) -> f64 {
    // Already in (−π, π]: the general formula gives `a` itself there (the
    // round below is a library call on baseline x86-64, at every update).
    if a > -std::f64::consts::PI && a <= std::f64::consts::PI {
        return a;
    }
    let tau = std::f64::consts::TAU;
    let r = a - tau * (a / tau).round();
    if r <= -std::f64::consts::PI {
        r + tau
    } else {
        r
    }
}

/// What the attitude loop tracks.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AttitudeTarget {
    /// (φ_d, θ_d, ψ_d), rad.
    pub angles: [f64; 3],
    /// Yaw-rate feed-forward ψ̇_ff (rad/s), e.g. from a yaw stick.
    pub yaw_rate: f64,
}

/// The attitude loop's state: one integral per angle.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AttitudeController {
    pub integ: [Integrator; 3],
    /// The body-rate setpoint of the last update (rad/s).
    pub rate_setpoint: [f64; 3],
}

impl AttitudeController {
    /// Moments (τx, τy, τz) in N·m for measured angles η and body rates ν.
    /// `hold[j]` stops the integral of axis j (the mixer saturated it).
    #[allow(clippy::too_many_arguments)]
    pub fn torques(
        &mut self,
        gains: &[Gains; 3],
        inertia: [f64; 3],
        target: &AttitudeTarget,
        angles: [f64; 3],
        rates: [f64; 3],
        dt: f64,
        hold: [bool; 3],
    ) -> [f64; 3] {
        let e: [f64; 3] = std::array::from_fn(|j| wrap(target.angles[j] - angles[j]));
        let mut eta_d: [f64; 3] = std::array::from_fn(|j| {
            gains[j]
                .raw_rate(e[j])
                .clamp(-gains[j].max_rate, gains[j].max_rate)
        });
        eta_d[2] += target.yaw_rate;
        let (sf, cf) = angles[0].sin_cos();
        let (st, ct) = angles[1].sin_cos();
        let nu_d = [
            eta_d[0] - st * eta_d[2],
            cf * eta_d[1] + sf * ct * eta_d[2],
            -sf * eta_d[1] + cf * ct * eta_d[2],
        ];
        let mut tau = [0.0; 3];
        for j in 0..3 {
            let g = &gains[j];
            let rd = nu_d[j].clamp(-g.max_rate, g.max_rate);
            self.rate_setpoint[j] = rd;
            tau[j] = inertia[j]
                * g.output_with_rate(e[j], rd, rates[j], &mut self.integ[j], dt, hold[j]);
        }
        // + ν × (I·ν)
        let iw = [
            inertia[0] * rates[0],
            inertia[1] * rates[1],
            inertia[2] * rates[2],
        ];
        tau[0] += rates[1] * iw[2] - rates[2] * iw[1];
        tau[1] += rates[2] * iw[0] - rates[0] * iw[2];
        tau[2] += rates[0] * iw[1] - rates[1] * iw[0];
        tau
    }

    /// Forget the integrals.
    pub fn reset(&mut self) {
        *self = AttitudeController::default();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn wrap_brings_angles_into_the_principal_range() {
        use std::f64::consts::PI;
        assert!((wrap(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap(-PI) - PI).abs() < 1e-12);
        assert!((wrap(0.1 - 4.0 * PI) - 0.1).abs() < 1e-12);
        assert!((wrap(-0.5) + 0.5).abs() < 1e-15);
    }

    #[test]
    fn signs_follow_the_errors_and_rates_damp() {
        let g = Gains::placed(10.0, 0.8, 0.0, 5.0, 1.0);
        let gains = [g; 3];
        let inertia = [4.856e-3, 4.856e-3, 8.801e-3];
        let mut c = AttitudeController::default();
        let target = AttitudeTarget {
            angles: [0.1, -0.1, 0.2],
            yaw_rate: 0.0,
        };
        let tau = c.torques(
            &gains, inertia, &target, [0.0; 3], [0.0; 3], 1e-3, [false; 3],
        );
        assert!(tau[0] > 0.0 && tau[1] < 0.0 && tau[2] > 0.0, "{tau:?}");
        // Inside the rate limit, at level attitude: τ = I·kp·e exactly.
        assert!((tau[0] - inertia[0] * g.kp * 0.1).abs() < 1e-12);
        // On target, turning: the damping opposes the rate.
        let target = AttitudeTarget::default();
        let tau = c.torques(
            &gains,
            inertia,
            &target,
            [0.0; 3],
            [1.0, 0.0, 0.0],
            1e-3,
            [false; 3],
        );
        assert!(tau[0] < 0.0);
        // A yaw error across ±π takes the short way.
        let target = AttitudeTarget {
            angles: [0.0, 0.0, 3.1],
            yaw_rate: 0.0,
        };
        let tau = c.torques(
            &gains,
            inertia,
            &target,
            [0.0, 0.0, -3.1],
            [0.0; 3],
            1e-3,
            [false; 3],
        );
        assert!(tau[2] < 0.0, "{tau:?}");
    }
}
