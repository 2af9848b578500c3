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

use super::frames::{euler_rates, rotation_from_euler, rotation_from_quat, thrust_axis_from_quat};
use super::params::Params;
use super::rotor::{positions, thrust_coefficients, SPIN};
use crate::effects::*;
use crate::num::MinMax;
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

/// The largest h·λ on an oscillation of the dynamics ([`Model::split`]).
pub const MAX_H_OMEGA: f64 = 0.1;
/// The largest h/tau on a decay of the dynamics ([`Model::split`]).
pub const MAX_H_DECAY: f64 = 0.5;
/// The most pieces one step is cut into ([`Model::split`]).
pub const MAX_SPLIT: f64 = 1000.0;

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

/// The rotor terms of one rotor-speed vector, before the thrust factors of
/// `battery_sag` and `ground_effect`: constant over a step when rotor speeds
/// are not states (no `motor_lag`), so [`crate::integrator::rk4`] computes
/// them once per step then ([`Model::rotor_terms_of_command`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RotorTerms {
    /// Σ k_i·ω_i² (N).
    pub thrust: f64,
    /// Σ (k_i·y_i, −k_i·x_i, −s_i·b)·ω_i² (body, N·m).
    pub tau: DVec3,
    /// Σ s_i·ω_i, the net rotor speed of the gyroscopic law (rad/s).
    pub omega_sum: f64,
}

/// A vehicle model ready to integrate.
#[derive(Clone, Debug)]
pub struct Model {
    pub params: Params,
    pub rig: Rig,
    mass: f64,
    inv_mass: f64,
    g: f64,
    /// Inertia about the rotation centre (with `pendulum_offset` on a rig).
    inertia: DVec3,
    /// 1/I for the rates the rig lets move, 0 for the held ones.
    inv_inertia_masked: DVec3,
    /// Per rotor i: (k_i, k_i·y_i, −k_i·x_i, −s_i·b), the thrust and the
    /// roll, pitch and yaw moments per squared rotor speed (one row per
    /// rotor, so that the four sums vectorise without shuffles).
    rotor_map: [[f64; 4]; 4],
    /// 1/tau_m of `motor_lag`.
    inv_tau_m: f64,
    /// Whether an effect needs the whole rotation matrix (the thrust needs
    /// only its third column).
    full_rotation: bool,
    /// The force effects per unit mass (coefficients divided by the mass:
    /// they give accelerations, and the division is not in the step).
    linear_drag_pm: Option<LinearDrag>,
    quadratic_drag_pm: Option<QuadraticDrag>,
    wind_pm: Option<Wind>,
    rotational_drag: Option<RotationalDrag>,
    gyroscopic: Option<Gyroscopic>,
    motor_lag: Option<MotorLag>,
    ground_effect: Option<GroundEffect>,
    battery_sag: Option<BatterySag>,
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
        let rate_mask = DVec3::from_array(rig.free_rates().map(|f| if f { 1.0 } else { 0.0 }));
        let r = positions(params.layout, params.arm);
        let ki = thrust_coefficients(params);
        Model {
            params: params.clone(),
            rig,
            mass: params.mass,
            inv_mass: 1.0 / params.mass,
            g: params.g,
            inertia,
            inv_inertia_masked: inertia.recip() * rate_mask,
            rotor_map: [0, 1, 2, 3].map(|i| {
                [
                    ki[i],
                    ki[i] * r[i][1],
                    -ki[i] * r[i][0],
                    -SPIN[i] * params.b,
                ]
            }),
            inv_tau_m: e.motor_lag.as_ref().map_or(0.0, |l| 1.0 / l.tau_m),
            full_rotation: e.quadratic_drag.is_some() || pendulum_offset.is_some(),
            linear_drag_pm: e.linear_drag.as_ref().map(|d| LinearDrag {
                a: d.a.map(|a| a / params.mass),
            }),
            quadratic_drag_pm: e.quadratic_drag.as_ref().map(|d| QuadraticDrag {
                k: d.k.map(|k| k / params.mass),
            }),
            wind_pm: e.wind.as_ref().map(|w| Wind {
                f_w: w.f_w.map(|f| f / params.mass),
            }),
            rotational_drag: e.rotational_drag.clone(),
            gyroscopic: e.gyroscopic.clone(),
            motor_lag: e.motor_lag.clone(),
            ground_effect: if on_rig {
                None
            } else {
                e.ground_effect.clone()
            },
            battery_sag: e.battery_sag.clone(),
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

    /// Into how many pieces a step of length `h` from state `s` is cut so
    /// that RK4 stays accurate on the fastest time scales of the dynamics:
    ///
    /// - oscillations: the quaternion turns at |ν|/2 and the gyroscopic
    ///   coupling precesses ν at J_r·|Σ s_i·ω_i|/I_min (the survey's eq. (20)
    ///   moment over the smallest free inertia); RK4's amplitude error per
    ///   step on an oscillation of rate λ is (hλ)⁶/72, so h·λ ≤ 0.1
    ///   ([`MAX_H_OMEGA`]) keeps it below 1.4e-8;
    /// - decay: `motor_lag`'s 1/tau_m, with h/tau_m ≤ 0.5 ([`MAX_H_DECAY`]).
    ///
    /// In ordinary flight this is 1 (a 450-class vehicle at 1 ms: h·λ ≈
    /// 0.003 and h/tau_m = 0.03); a spin of thousands of rad/s or a rotor
    /// inertia comparable to the body's is cut, where a whole step would
    /// lose the motion or diverge (RK4 is unstable beyond |hλ| ≈ 2.8). The
    /// Euler form's 1/cos θ near its singularity is not counted.
    pub fn split(&self, s: &State, u: &Command, h: f64) -> usize {
        let nu = DVec3::new(s[ix::NU], s[ix::NU + 1], s[ix::NU + 2]);
        let mut osc = 0.5 * nu.length();
        if let Some(g) = &self.gyroscopic {
            let w = self.rotor_speeds(s, u);
            let omega: f64 = (0..4).map(|i| SPIN[i] * w[i]).sum();
            osc += g.j_r.abs() * omega.abs() * self.inv_inertia_masked.max_element();
        }
        let k = (h * osc / MAX_H_OMEGA).fmax(h * self.inv_tau_m / MAX_H_DECAY);
        if k > 1.0 {
            k.ceil().fmin(MAX_SPLIT) as usize
        } else {
            1
        }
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

    /// Thrust, rotor moments and net rotor speed of rotor speeds `w` (before
    /// the factors of `battery_sag` and `ground_effect`).
    #[inline(always)]
    pub fn rotor_terms(&self, w: &[f64; 4]) -> RotorTerms {
        let m = &self.rotor_map;
        let mut a = [0.0; 4];
        let w2 = w[0] * w[0];
        for j in 0..4 {
            a[j] = m[0][j] * w2;
        }
        for i in 1..4 {
            let w2 = w[i] * w[i];
            for j in 0..4 {
                a[j] += m[i][j] * w2;
            }
        }
        RotorTerms {
            thrust: a[0],
            tau: DVec3::new(a[1], a[2], a[3]),
            omega_sum: SPIN[0] * w[0] + SPIN[1] * w[1] + SPIN[2] * w[2] + SPIN[3] * w[3],
        }
    }

    /// The rotor terms of a command when rotor speeds are not states (they
    /// hold over a step then); None with `motor_lag`.
    #[inline(always)]
    pub fn rotor_terms_of_command(&self, u: &Command) -> Option<RotorTerms> {
        if self.motor_lag.is_some() {
            None
        } else {
            Some(self.rotor_terms(&u.w))
        }
    }

    /// The factors on thrust (and, for sag, on the yaw moment) at time `t`
    /// and height `z`: (`battery_sag`, `battery_sag`·`ground_effect`).
    #[inline(always)]
    fn thrust_factors(&self, t: f64, z: f64) -> (f64, f64) {
        let sag = self.battery_sag.as_ref().map_or(1.0, |b| b.factor(t));
        let ge = self.ground_effect.as_ref().map_or(1.0, |g| g.factor(z));
        (sag, sag * ge)
    }

    /// `a` plus the effect forces per unit mass (inertial, m/s²); `r` is
    /// the rotation when `full_rotation`. Summed onto `a` rather than onto
    /// zero (x + 0.0 is not x for the optimiser, so a zero start costs real
    /// additions), and `quadratic_drag` last: its chain v → Rᵀv → drag → R·
    /// is the longest of a stage, so nothing else waits for it.
    #[inline(always)]
    fn effect_acceleration(&self, mut a: DVec3, r: Option<&DMat3>, v: DVec3) -> DVec3 {
        if let Some(d) = &self.linear_drag_pm {
            a += d.force(v);
        }
        if let Some(d) = &self.wind_pm {
            a += d.force();
        }
        if let (Some(d), Some(r)) = (&self.quadratic_drag_pm, r) {
            a += d.force(r, v);
        }
        a
    }

    /// `tau` plus the effect moments (body, N·m).
    #[inline(always)]
    fn effect_torque(&self, mut tau: DVec3, r: Option<&DMat3>, nu: DVec3, omega_sum: f64) -> DVec3 {
        if let Some(d) = &self.rotational_drag {
            tau += d.torque(nu);
        }
        if let Some(d) = &self.gyroscopic {
            // Its z component is zero: add x and y only.
            let g = d.torque(nu, omega_sum);
            tau.x += g.x;
            tau.y += g.y;
        }
        if let Some(d) = &self.bearing_friction {
            tau += d.torque(nu);
        }
        if let (Some(d), Some(r)) = (&self.pendulum_offset, r) {
            tau += d.torque(r, self.mass, self.g);
        }
        tau
    }

    /// Thrust, moments and effect terms at time `t` (s since the start), for
    /// inspection; `r` is the state's rotation.
    pub fn wrench(&self, t: f64, s: &State, u: &Command, r: &DMat3) -> Wrench {
        let rt = self.rotor_terms(&self.rotor_speeds(s, u));
        let (sag, kf) = self.thrust_factors(t, s[ix::P + 2]);
        let v = DVec3::new(s[ix::V], s[ix::V + 1], s[ix::V + 2]);
        let nu = DVec3::new(s[ix::NU], s[ix::NU + 1], s[ix::NU + 2]);
        Wrench {
            thrust: rt.thrust * kf,
            tau_rotor: DVec3::new(rt.tau.x * kf, rt.tau.y * kf, rt.tau.z * sag),
            f_effects: self.effect_acceleration(DVec3::ZERO, Some(r), v) * self.mass,
            tau_effects: self.effect_torque(DVec3::ZERO, Some(r), nu, rt.omega_sum),
        }
    }

    /// The state derivative at `t` (s since the start) under command `u`.
    #[inline(always)]
    pub fn derivative<const EULER: bool>(&self, t: f64, s: &State, u: &Command) -> State {
        self.derivative_with::<EULER>(t, s, u, self.rotor_terms_of_command(u))
    }

    /// [`Model::derivative`] with the rotor terms of the command already
    /// computed (`pre`, from [`Model::rotor_terms_of_command`]; None with
    /// `motor_lag`, when they follow the rotor states).
    ///
    /// The quaternion form costs no trigonometry and no allocation; the whole
    /// rotation matrix is formed only for the effects that need it
    /// (`quadratic_drag`, `pendulum_offset`), the thrust axis otherwise.
    #[inline(always)]
    pub fn derivative_with<const EULER: bool>(
        &self,
        t: f64,
        s: &State,
        u: &Command,
        pre: Option<RotorTerms>,
    ) -> State {
        let (z_axis, r) = if EULER {
            let r = rotation_from_euler(s[ix::ATT], s[ix::ATT + 1], s[ix::ATT + 2]);
            (r.z_axis, Some(r))
        } else {
            let q = [s[ix::ATT], s[ix::ATT + 1], s[ix::ATT + 2], s[ix::ATT + 3]];
            if self.full_rotation {
                let r = rotation_from_quat(q);
                (r.z_axis, Some(r))
            } else {
                (thrust_axis_from_quat(q), None)
            }
        };
        let rt = match pre {
            Some(rt) => rt,
            None => self.rotor_terms(&self.rotor_speeds(s, u)),
        };
        let (sag, kf) = self.thrust_factors(t, s[ix::P + 2]);
        let v = DVec3::new(s[ix::V], s[ix::V + 1], s[ix::V + 2]);
        let nu = DVec3::new(s[ix::NU], s[ix::NU + 1], s[ix::NU + 2]);
        let mut d = [0.0; NX];
        if self.rig.translates() {
            let base = z_axis * (rt.thrust * kf * self.inv_mass) - DVec3::new(0.0, 0.0, self.g);
            let acc = self.effect_acceleration(base, r.as_ref(), v);
            d[ix::P] = s[ix::V];
            d[ix::P + 1] = s[ix::V + 1];
            d[ix::P + 2] = s[ix::V + 2];
            d[ix::V] = acc.x;
            d[ix::V + 1] = acc.y;
            d[ix::V + 2] = acc.z;
        }
        let tau_rotor = DVec3::new(rt.tau.x * kf, rt.tau.y * kf, rt.tau.z * sag);
        let base = tau_rotor + DVec3::from_array(u.m) - nu.cross(self.inertia * nu);
        let tau = self.effect_torque(base, r.as_ref(), nu, rt.omega_sum);
        let nu_dot = tau * self.inv_inertia_masked;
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
            let (p, q, rr) = (0.5 * nu.x, 0.5 * nu.y, 0.5 * nu.z);
            d[ix::ATT] = -x * p - y * q - z * rr;
            d[ix::ATT + 1] = w * p + y * rr - z * q;
            d[ix::ATT + 2] = w * q + z * p - x * rr;
            d[ix::ATT + 3] = w * rr + x * q - y * p;
        }
        if self.motor_lag.is_some() {
            // MotorLag::rate with the reciprocal of tau_m precomputed.
            for i in 0..4 {
                d[ix::ROTOR + i] = (u.w[i] - s[ix::ROTOR + i]) * self.inv_tau_m;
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
