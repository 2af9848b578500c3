//! The equations of motion of CONTRACT §1 with the effects of §4.
//!
//! m·v̇ = (0, 0, −m·g) + R·(0, 0, T) + F_effects
//! I·ν̇ = τ − ν × (I·ν) + τ_effects + τ_ext
//! q̇ = ½·q ⊗ (0, ν)            (quaternion form, the survey §2.3)
//! η̇ = W(η)⁻¹·ν                (Euler form, the VRML paper's eq. (6))
//! ω̇_i = (ω_cmd,i − ω_i)/tau_m  (with `motor_lag`)
//!
//! [`Model`] is built once from [`Params`] and a [`Rig`]: rotor geometry, the
//! per-rotor thrust coefficients and the effective inertia are precomputed,
//! and every effect is an `Option` tested with one branch, so a derivative
//! costs no allocation, no lookup and (in the quaternion form) no
//! trigonometry.

use super::frames::{euler_rates, rotation_from_euler, rotation_from_quat};
use super::params::Params;
use super::rotor::{positions, thrust_coefficients, SPIN};
use crate::effects::*;
use crate::rigs::Rig;
use glam::{DMat3, DVec3};

/// Length of the state vector: p(3) v(3) attitude(4) ν(3) ω_rotor(4).
pub const NX: usize = 17;
/// Indices into the state vector.
pub mod ix {
    pub const P: usize = 0;
    pub const V: usize = 3;
    /// Quaternion (w, x, y, z), or (roll, pitch, yaw, unused) in Euler form.
    pub const ATT: usize = 6;
    pub const NU: usize = 10;
    pub const ROTOR: usize = 13;
}

/// A state vector.
pub type State = [f64; NX];

/// How the attitude is integrated.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum AttitudeForm {
    /// Unit quaternion: no singularity (the default).
    #[default]
    Quaternion,
    /// Z-Y-X Euler angles: singular at ±90° pitch (for comparison).
    Euler,
}

/// Inputs held over a step (zero-order hold).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Command {
    /// Commanded rotor speeds, rad/s.
    pub w: [f64; 4],
    /// External body moments, N·m.
    pub m: [f64; 3],
}

/// Forces and moments at one state, for inspection and for diagnosis.
#[derive(Clone, Copy, Debug, Default)]
pub struct Wrench {
    /// Total thrust (N) along +z_b.
    pub thrust: f64,
    /// Rotor moments (body, N·m).
    pub tau_rotor: DVec3,
    /// Effect forces (inertial, N).
    pub f_effects: DVec3,
    /// Effect moments (body, N·m).
    pub tau_effects: DVec3,
}

/// A vehicle model ready to integrate.
#[derive(Clone, Debug)]
pub struct Model {
    pub params: Params,
    pub rig: Rig,
    mass: f64,
    g: f64,
    /// Inertia about the rotation centre (with `pendulum_offset` on a rig).
    inertia: DVec3,
    inv_inertia: DVec3,
    ki: [f64; 4],
    /// 1 for the rates the rig lets move, 0 for the held ones.
    rate_mask: DVec3,
    /// k_i·y_i and −k_i·x_i: roll and pitch moment per squared rotor speed.
    kry: [f64; 4],
    krx: [f64; 4],
    /// −s_i·b: yaw moment per squared rotor speed.
    sb: [f64; 4],
    linear_drag: Option<LinearDrag>,
    quadratic_drag: Option<QuadraticDrag>,
    rotational_drag: Option<RotationalDrag>,
    gyroscopic: Option<Gyroscopic>,
    motor_lag: Option<MotorLag>,
    ground_effect: Option<GroundEffect>,
    battery_sag: Option<BatterySag>,
    wind: Option<Wind>,
    pendulum_offset: Option<PendulumOffset>,
    bearing_friction: Option<BearingFriction>,
}

impl Model {
    /// Precompute a model for `params` on `rig`.
    pub fn new(params: &Params, rig: Rig) -> Model {
        let e = &params.effects;
        let on_rig = rig != Rig::Free;
        let pendulum_offset = if on_rig {
            e.pendulum_offset.clone()
        } else {
            None
        };
        let inertia0 = DVec3::from_array(params.inertia);
        let inertia = pendulum_offset
            .as_ref()
            .map_or(inertia0, |p| p.inertia(inertia0, params.mass));
        let r = positions(params.layout, params.arm);
        Model {
            params: params.clone(),
            rig,
            mass: params.mass,
            g: params.g,
            inertia,
            inv_inertia: inertia.recip(),
            ki: thrust_coefficients(params),
            rate_mask: DVec3::from_array(rig.free_rates().map(|f| if f { 1.0 } else { 0.0 })),
            kry: [0, 1, 2, 3].map(|i| thrust_coefficients(params)[i] * r[i][1]),
            krx: [0, 1, 2, 3].map(|i| -thrust_coefficients(params)[i] * r[i][0]),
            sb: SPIN.map(|s| -s * params.b),
            linear_drag: e.linear_drag.clone(),
            quadratic_drag: e.quadratic_drag.clone(),
            rotational_drag: e.rotational_drag.clone(),
            gyroscopic: e.gyroscopic.clone(),
            motor_lag: e.motor_lag.clone(),
            ground_effect: if on_rig {
                None
            } else {
                e.ground_effect.clone()
            },
            battery_sag: e.battery_sag.clone(),
            wind: e.wind.clone(),
            pendulum_offset,
            bearing_friction: if on_rig {
                e.bearing_friction.clone()
            } else {
                None
            },
        }
    }

    /// Whether rotor speeds are states (`motor_lag`).
    pub fn has_rotor_states(&self) -> bool {
        self.motor_lag.is_some()
    }

    /// Where the laws have a kink: the height R_p/2 of the ground-effect clamp
    /// and the time 1/sigma at which `battery_sag` reaches zero.
    #[inline(always)]
    pub fn kinks(&self) -> (Option<f64>, Option<f64>) {
        (
            self.ground_effect.as_ref().map(|g| 0.5 * g.r_p),
            self.battery_sag
                .as_ref()
                .filter(|b| b.sigma > 0.0)
                .map(|b| 1.0 / b.sigma),
        )
    }

    /// Inertia about the rotation centre, [Ixx, Iyy, Izz].
    pub fn inertia(&self) -> [f64; 3] {
        self.inertia.to_array()
    }

    /// The actual rotor speeds at a state under a command.
    #[inline(always)]
    pub fn rotor_speeds(&self, s: &State, u: &Command) -> [f64; 4] {
        if self.motor_lag.is_some() {
            [
                s[ix::ROTOR],
                s[ix::ROTOR + 1],
                s[ix::ROTOR + 2],
                s[ix::ROTOR + 3],
            ]
        } else {
            u.w
        }
    }

    /// Body-to-inertial rotation of a state.
    #[inline(always)]
    pub fn rotation<const EULER: bool>(s: &State) -> DMat3 {
        if EULER {
            rotation_from_euler(s[ix::ATT], s[ix::ATT + 1], s[ix::ATT + 2])
        } else {
            rotation_from_quat([s[ix::ATT], s[ix::ATT + 1], s[ix::ATT + 2], s[ix::ATT + 3]])
        }
    }

    /// Thrust, moments and effect terms at time `t` (s since the start).
    #[inline(always)]
    pub fn wrench(&self, t: f64, s: &State, u: &Command, r: &DMat3) -> Wrench {
        let w = self.rotor_speeds(s, u);
        let sag = self.battery_sag.as_ref().map_or(1.0, |b| b.factor(t));
        let ge = self
            .ground_effect
            .as_ref()
            .map_or(1.0, |g| g.factor(s[ix::P + 2]));
        let kf = sag * ge;
        let mut thrust = 0.0;
        let mut tau = DVec3::ZERO;
        let mut omega_sum = 0.0;
        for i in 0..4 {
            let w2 = w[i] * w[i];
            thrust += self.ki[i] * w2;
            tau.x += self.kry[i] * w2;
            tau.y += self.krx[i] * w2;
            tau.z += self.sb[i] * w2;
            omega_sum += SPIN[i] * w[i];
        }
        thrust *= kf;
        tau.x *= kf;
        tau.y *= kf;
        tau.z *= sag;
        let v = DVec3::new(s[ix::V], s[ix::V + 1], s[ix::V + 2]);
        let nu = DVec3::new(s[ix::NU], s[ix::NU + 1], s[ix::NU + 2]);
        let mut f_eff = DVec3::ZERO;
        if let Some(d) = &self.linear_drag {
            f_eff += d.force(v);
        }
        if let Some(d) = &self.quadratic_drag {
            f_eff += d.force(r, v);
        }
        if let Some(d) = &self.wind {
            f_eff += d.force();
        }
        let mut tau_eff = DVec3::ZERO;
        if let Some(d) = &self.rotational_drag {
            tau_eff += d.torque(nu);
        }
        if let Some(d) = &self.gyroscopic {
            tau_eff += d.torque(nu, omega_sum);
        }
        if let Some(d) = &self.bearing_friction {
            tau_eff += d.torque(nu);
        }
        if let Some(d) = &self.pendulum_offset {
            tau_eff += d.torque(r, self.mass, self.g);
        }
        Wrench {
            thrust,
            tau_rotor: tau,
            f_effects: f_eff,
            tau_effects: tau_eff,
        }
    }

    /// The state derivative at `t` (s since the start) under command `u`.
    #[inline(always)]
    pub fn derivative<const EULER: bool>(&self, t: f64, s: &State, u: &Command) -> State {
        let r = Self::rotation::<EULER>(s);
        let wr = self.wrench(t, s, u, &r);
        let mut d = [0.0; NX];
        if self.rig.translates() {
            let acc =
                DVec3::new(0.0, 0.0, -self.g) + (r.z_axis * wr.thrust + wr.f_effects) / self.mass;
            d[ix::P] = s[ix::V];
            d[ix::P + 1] = s[ix::V + 1];
            d[ix::P + 2] = s[ix::V + 2];
            d[ix::V] = acc.x;
            d[ix::V + 1] = acc.y;
            d[ix::V + 2] = acc.z;
        }
        let nu = DVec3::new(s[ix::NU], s[ix::NU + 1], s[ix::NU + 2]);
        let tau =
            wr.tau_rotor + wr.tau_effects + DVec3::from_array(u.m) - nu.cross(self.inertia * nu);
        let nu_dot = tau * self.inv_inertia * self.rate_mask;
        d[ix::NU] = nu_dot.x;
        d[ix::NU + 1] = nu_dot.y;
        d[ix::NU + 2] = nu_dot.z;
        if EULER {
            let e = euler_rates(s[ix::ATT], s[ix::ATT + 1], nu);
            d[ix::ATT] = e.x;
            d[ix::ATT + 1] = e.y;
            d[ix::ATT + 2] = e.z;
        } else {
            // q̇ = ½ q ⊗ (0, ν)
            let [w, x, y, z] = [s[ix::ATT], s[ix::ATT + 1], s[ix::ATT + 2], s[ix::ATT + 3]];
            let (p, q, rr) = (nu.x, nu.y, nu.z);
            d[ix::ATT] = 0.5 * (-x * p - y * q - z * rr);
            d[ix::ATT + 1] = 0.5 * (w * p + y * rr - z * q);
            d[ix::ATT + 2] = 0.5 * (w * q + z * p - x * rr);
            d[ix::ATT + 3] = 0.5 * (w * rr + x * q - y * p);
        }
        if let Some(lag) = &self.motor_lag {
            for i in 0..4 {
                d[ix::ROTOR + i] = lag.rate(u.w[i], s[ix::ROTOR + i]);
            }
        }
        d
    }

    /// Linear and angular accelerations (inertial v̇, body ν̇) at a state in the
    /// quaternion form: what the diagnosis compares with measured derivatives.
    pub fn accelerations(&self, t: f64, s: &State, u: &Command) -> (DVec3, DVec3) {
        let d = self.derivative::<false>(t, s, u);
        (
            DVec3::new(d[ix::V], d[ix::V + 1], d[ix::V + 2]),
            DVec3::new(d[ix::NU], d[ix::NU + 1], d[ix::NU + 2]),
        )
    }
}
