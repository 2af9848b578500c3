//! The equations of motion of FORMATS §1 with the effects of §4.
//!
//! m·v̇ = (0, 0, −m·g) + R·(0, 0, T) + F_effects
//! I·ν̇ = τ − ν × (I·ν) + τ_effects + τ_ext
//! q̇ = ½·q ⊗ (0, ν)            (quaternion form, the survey §2.3)
//! η̇ = W(η)⁻¹·ν                (Euler form, the VRML paper's eq. (6))
//! ω̇_i = (ω_cmd,i − ω_i)/tau_m  (with `motor_lag`)
//!
//! [`Model`] is built once from [`Params`] and a [`Rig`]: rotor geometry, the
//! per-rotor thrust coefficients and the effective inertia are precomputed
//! into [`Coeffs`], and every effect is an `Option` tested with one branch,
//! so a derivative costs no allocation, no lookup and (in the quaternion
//! form) no trigonometry. The derivative is generic over [`Real`]: the same
//! code steps one vehicle (`f64`) or a batch in lockstep
//! ([`crate::lanes::Lanes`], [`crate::integrator::batch`]).

use super::frames::{
    euler_rates_of, rotation_from_euler, rotation_from_quat, rotation_of_euler, rotation_of_quat,
    thrust_axis_of_quat,
};
use super::params::Params;
use super::rotor::{positions, thrust_coefficients, torque_coefficients, SPIN};
use crate::effects::{Ctx, MotorLag, Packs};
use crate::lanes::{Lanes, Real, M3, V3};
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

// The order [`Coeffs::derivative_with`] writes the derivative in.
const _: () = assert!(
    ix::P == 0 && ix::V == 3 && ix::ATT == 6 && ix::NU == 10 && ix::ROTOR == 13 && NX == 17
);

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
/// them once per step then ([`Coeffs::rotor_terms_of_command`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RotorTerms<T = f64> {
    /// Σ k_i·ω_i² (N).
    pub thrust: T,
    /// Σ (k_i·y_i, −k_i·x_i, −s_i·b)·ω_i² (body, N·m).
    pub tau: V3<T>,
    /// Σ s_i·ω_i, the net rotor speed of the gyroscopic law (rad/s).
    pub omega_sum: T,
}

/// The numbers the derivative is made of, precomputed from [`Params`] and a
/// [`Rig`]: for one vehicle (`T = f64`, in every [`Model`]) or for a batch
/// of vehicles with the same effects stepped in lockstep (`T =`
/// [`crate::lanes::Lanes`], [`crate::integrator::batch`]). The effects'
/// numbers are their [`Packs`], each an `Option` tested with one branch.
#[derive(Clone, Debug, PartialEq)]
pub struct Coeffs<T = f64> {
    mass: T,
    inv_mass: T,
    g: T,
    /// Inertia about the rotation centre (with `pendulum_offset` on a rig).
    inertia: V3<T>,
    /// 1/I for the rates the rig lets move, 0 for the held ones.
    inv_inertia_masked: V3<T>,
    /// Per rotor i: (k_i, k_i·y_i, −k_i·x_i, −s_i·b), the thrust and the
    /// roll, pitch and yaw moments per squared rotor speed (one row per
    /// rotor, so that the four sums vectorise without shuffles).
    rotor_map: [[T; 4]; 4],
    /// Rotor positions (x_i, y_i) in the body frame.
    rotor_xy: [[T; 2]; 4],
    /// Whether the rig lets the vehicle translate.
    translates: bool,
    /// Whether an effect needs the whole rotation matrix (the thrust needs
    /// only its third column).
    full_rotation: bool,
    /// The effects' numbers.
    pub(crate) fx: Packs<T>,
}

impl Coeffs<f64> {
    /// Precompute the coefficients of `params` on `rig`.
    pub fn new(params: &Params, rig: Rig) -> Coeffs {
        let e = &params.effects;
        let on_rig = rig != Rig::Free;
        let pendulum_offset = e.pendulum_offset.as_ref().filter(|_| on_rig);
        let inertia0 = DVec3::from_array(params.inertia);
        let inertia = pendulum_offset.map_or(inertia0, |p| p.inertia(inertia0, params.mass));
        let rate_mask = DVec3::from_array(rig.free_rates().map(|f| if f { 1.0 } else { 0.0 }));
        let r = positions(params.layout, params.arm);
        let ki = thrust_coefficients(params);
        let bi = torque_coefficients(params);
        let fx = Packs::new(e, &params.vehicle(), rig);
        Coeffs {
            mass: params.mass,
            inv_mass: 1.0 / params.mass,
            g: params.g,
            inertia: inertia.into(),
            inv_inertia_masked: (inertia.recip() * rate_mask).into(),
            rotor_map: [0, 1, 2, 3]
                .map(|i| [ki[i], ki[i] * r[i][1], -ki[i] * r[i][0], -SPIN[i] * bi[i]]),
            rotor_xy: r,
            translates: rig.translates(),
            full_rotation: fx.needs_rotation(),
            fx,
        }
    }
}

impl<const L: usize> Coeffs<Lanes<L>> {
    /// The coefficients of `L` vehicles side by side, or None unless they
    /// have the same effects on the same kind of rig (a batch steps every
    /// lane through the same branches).
    pub fn gather(c: [&Coeffs; L]) -> Option<Coeffs<Lanes<L>>> {
        let c0 = c[0];
        let alike = c.iter().all(|ci| ci.shape() == c0.shape());
        alike.then(|| Self::side_by_side(c))
    }

    /// One vehicle's coefficients in every lane (one model stepped from `L`
    /// states at once).
    pub fn splat(c: &Coeffs) -> Coeffs<Lanes<L>> {
        Self::side_by_side([c; L])
    }

    /// The coefficients of `L` vehicles of the same shape side by side.
    fn side_by_side(c: [&Coeffs; L]) -> Coeffs<Lanes<L>> {
        let c0 = c[0];
        let s = |f: &dyn Fn(&Coeffs) -> f64| Lanes::gather(|i| f(c[i]));
        let v = |f: &dyn Fn(&Coeffs) -> V3<f64>| {
            V3::new(s(&|ci| f(ci).x), s(&|ci| f(ci).y), s(&|ci| f(ci).z))
        };
        Coeffs {
            mass: s(&|ci| ci.mass),
            inv_mass: s(&|ci| ci.inv_mass),
            g: s(&|ci| ci.g),
            inertia: v(&|ci| ci.inertia),
            inv_inertia_masked: v(&|ci| ci.inv_inertia_masked),
            rotor_map: std::array::from_fn(|i| {
                std::array::from_fn(|j| s(&|ci| ci.rotor_map[i][j]))
            }),
            rotor_xy: std::array::from_fn(|i| std::array::from_fn(|j| s(&|ci| ci.rotor_xy[i][j]))),
            translates: c0.translates,
            full_rotation: c0.full_rotation,
            fx: Packs::gather(c.map(|ci| &ci.fx)),
        }
    }
}

impl<T: Real> Coeffs<T> {
    /// Which branches the derivative takes: the rig's translation, the whole
    /// rotation, and which effects have a term.
    fn shape(&self) -> (bool, bool, Vec<bool>) {
        (self.translates, self.full_rotation, self.fx.shape())
    }

    /// 1/tau_m of `motor_lag` (None without it: rotor speeds are then the
    /// command, not states).
    #[inline(always)]
    fn inv_tau_m(&self) -> Option<T> {
        self.fx.motor_lag.map(|c| c[0])
    }

    /// Whether rotor speeds are states (`motor_lag`).
    #[inline(always)]
    pub fn has_rotor_states(&self) -> bool {
        self.fx.motor_lag.is_some()
    }

    /// The actual rotor speeds at a state under commanded speeds `w`.
    #[inline(always)]
    pub fn rotor_speeds(&self, s: &[T; NX], w: &[T; 4]) -> [T; 4] {
        if self.has_rotor_states() {
            [
                s[ix::ROTOR],
                s[ix::ROTOR + 1],
                s[ix::ROTOR + 2],
                s[ix::ROTOR + 3],
            ]
        } else {
            *w
        }
    }

    /// Thrust, rotor moments and net rotor speed of rotor speeds `w` (before
    /// the factors of `battery_sag` and `ground_effect`).
    #[inline(always)]
    pub fn rotor_terms(&self, w: &[T; 4]) -> RotorTerms<T> {
        let m = &self.rotor_map;
        let w2 = w[0] * w[0];
        let mut a = [m[0][0] * w2, m[0][1] * w2, m[0][2] * w2, m[0][3] * w2];
        for i in 1..4 {
            let w2 = w[i] * w[i];
            for j in 0..4 {
                a[j] += m[i][j] * w2;
            }
        }
        RotorTerms {
            thrust: a[0],
            tau: V3::new(a[1], a[2], a[3]),
            // Σ s_i·ω_i with SPIN = (+1, −1, +1, −1).
            omega_sum: w[0] - w[1] + w[2] - w[3],
        }
    }

    /// The rotor terms of commanded speeds when rotor speeds are not states
    /// (they hold over a step then); None with `motor_lag`.
    #[inline(always)]
    pub fn rotor_terms_of_command(&self, w: &[T; 4]) -> Option<RotorTerms<T>> {
        if self.has_rotor_states() {
            None
        } else {
            Some(self.rotor_terms(w))
        }
    }

    /// The effects' context at one stage.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn ctx<'c>(
        &'c self,
        t: T,
        s: &[T; NX],
        r: Option<&'c M3<T>>,
        w: &'c [T; 4],
        thrust: T,
        omega_sum: T,
    ) -> Ctx<'c, T> {
        Ctx {
            t,
            z: s[ix::P + 2],
            v: V3::new(s[ix::V], s[ix::V + 1], s[ix::V + 2]),
            nu: V3::new(s[ix::NU], s[ix::NU + 1], s[ix::NU + 2]),
            r,
            w,
            rotor_xy: &self.rotor_xy,
            thrust,
            omega_sum,
            mass: self.mass,
            g: self.g,
        }
    }

    /// What the forces and moments at one stage are made of — the
    /// attitude's thrust axis, the rotor terms, the effects' factors and
    /// context — handed to `body`: the part [`Coeffs::derivative_with`] and
    /// [`Coeffs::acceleration`] share.
    #[inline(always)]
    fn at_stage<const EULER: bool, R>(
        &self,
        t: T,
        s: &[T; NX],
        w: &[T; 4],
        pre: Option<RotorTerms<T>>,
        body: impl FnOnce(&Stage<'_, T>) -> R,
    ) -> R {
        let (z_axis, r) = if EULER {
            let r = rotation_of_euler(s[ix::ATT], s[ix::ATT + 1], s[ix::ATT + 2]);
            (r.z_axis, Some(r))
        } else {
            let q = [s[ix::ATT], s[ix::ATT + 1], s[ix::ATT + 2], s[ix::ATT + 3]];
            if self.full_rotation {
                let r = rotation_of_quat(q);
                (r.z_axis, Some(r))
            } else {
                (thrust_axis_of_quat(q), None)
            }
        };
        let wa = self.rotor_speeds(s, w);
        let rt = match pre {
            Some(rt) => rt,
            None => self.rotor_terms(&wa),
        };
        let f = self.fx.factors(t, s[ix::P + 2]);
        let thrust = rt.thrust * f.thrust;
        let x = self.ctx(t, s, r.as_ref(), &wa, thrust, rt.omega_sum);
        body(&Stage { x, z_axis, rt, f })
    }

    /// v̇ = (0, 0, −g) + R·(0, 0, T)/m + F_effects/m at a stage.
    #[inline(always)]
    fn linear_acceleration(&self, st: &Stage<'_, T>) -> V3<T> {
        let (z, fm) = (st.z_axis, st.x.thrust * self.inv_mass);
        let base = V3::new(z.x * fm, z.y * fm, z.z * fm - self.g);
        self.fx.force(&st.x, base)
    }

    /// ν̇ = I⁻¹·(τ + τ_ext − ν × (I·ν) + τ_effects) at a stage, under
    /// external moments `m`.
    #[inline(always)]
    fn angular_acceleration(&self, st: &Stage<'_, T>, m: &[T; 3]) -> V3<T> {
        let (rt, f, nu) = (&st.rt, &st.f, st.x.nu);
        let tau_rotor = V3::new(rt.tau.x * f.thrust, rt.tau.y * f.thrust, rt.tau.z * f.yaw);
        let base = tau_rotor + V3::new(m[0], m[1], m[2]) - nu.cross(self.inertia * nu);
        self.fx.torque(&st.x, base) * self.inv_inertia_masked
    }

    /// The state derivative at `t` (s since the start) under commanded
    /// rotor speeds `w` and external moments `m`, with the rotor terms of
    /// the command already computed (`pre`, from
    /// [`Coeffs::rotor_terms_of_command`]; None with `motor_lag`, when they
    /// follow the rotor states).
    ///
    /// The quaternion form costs no trigonometry and no allocation; the whole
    /// rotation matrix is formed only for the effects that need it
    /// (`quadratic_drag`, `pendulum_offset`), the thrust axis otherwise.
    #[inline(always)]
    pub fn derivative_with<const EULER: bool>(
        &self,
        t: T,
        s: &[T; NX],
        w: &[T; 4],
        m: &[T; 3],
        pre: Option<RotorTerms<T>>,
    ) -> [T; NX] {
        self.at_stage::<EULER, _>(
            t,
            s,
            w,
            pre,
            #[inline(always)]
            |st| {
                let zero = T::splat(0.0);
                let (p, v) = if self.translates {
                    let acc = self.linear_acceleration(st);
                    (
                        [s[ix::V], s[ix::V + 1], s[ix::V + 2]],
                        [acc.x, acc.y, acc.z],
                    )
                } else {
                    ([zero; 3], [zero; 3])
                };
                let nu_dot = self.angular_acceleration(st, m);
                let att = attitude_rates::<T, EULER>(s, st.x.nu);
                let rotors = self.rotor_rates(s, w);
                // Written whole in the order of `ix` (checked at its
                // definition), not zeroed and filled: this is the innermost work.
                [
                    p[0], p[1], p[2], v[0], v[1], v[2], att[0], att[1], att[2], att[3], nu_dot.x,
                    nu_dot.y, nu_dot.z, rotors[0], rotors[1], rotors[2], rotors[3],
                ]
            },
        )
    }

    /// ω̇_i = (ω_cmd,i − ω_i)/tau_m with `motor_lag` (0 without: the rotor
    /// speeds are then the commands, not states).
    #[inline(always)]
    fn rotor_rates(&self, s: &[T; NX], w: &[T; 4]) -> [T; 4] {
        match self.inv_tau_m() {
            Some(inv_tau_m) => {
                std::array::from_fn(|i| MotorLag::rate_of(inv_tau_m, w[i], s[ix::ROTOR + i]))
            }
            None => [T::splat(0.0); 4],
        }
    }

    /// The linear acceleration v̇ (`ANGULAR` false; 0 on a rig that holds
    /// the position) or the angular one ν̇ of [`Coeffs::derivative_with`]
    /// in the quaternion form, alone and bit for bit the same: what the
    /// equation error compares, without the rest of the derivative.
    #[inline(always)]
    pub fn acceleration<const ANGULAR: bool>(
        &self,
        t: T,
        s: &[T; NX],
        w: &[T; 4],
        m: &[T; 3],
        pre: Option<RotorTerms<T>>,
    ) -> V3<T> {
        self.at_stage::<false, _>(
            t,
            s,
            w,
            pre,
            #[inline(always)]
            |st| {
                if ANGULAR {
                    self.angular_acceleration(st, m)
                } else if self.translates {
                    self.linear_acceleration(st)
                } else {
                    let zero = T::splat(0.0);
                    V3::new(zero, zero, zero)
                }
            },
        )
    }
}

/// The attitude's rates at state `s` with body rates `nu`: q̇ = ½ q ⊗ (0, ν)
/// in the quaternion form, η̇ = W(η)⁻¹·ν (and 0 in the unused fourth slot)
/// in the Euler form.
#[inline(always)]
fn attitude_rates<T: Real, const EULER: bool>(s: &[T; NX], nu: V3<T>) -> [T; 4] {
    if EULER {
        let e = euler_rates_of(s[ix::ATT], s[ix::ATT + 1], nu);
        return [e.x, e.y, e.z, T::splat(0.0)];
    }
    let [w, x, y, z] = [s[ix::ATT], s[ix::ATT + 1], s[ix::ATT + 2], s[ix::ATT + 3]];
    let half = T::splat(0.5);
    let (p, q, r) = (half * nu.x, half * nu.y, half * nu.z);
    [
        -x * p - y * q - z * r,
        w * p + y * r - z * q,
        w * q + z * p - x * r,
        w * r + x * q - y * p,
    ]
}

/// One stage's makings ([`Coeffs::at_stage`]): the effects' context (the
/// thrust in it with its factor), the thrust axis, the rotor terms before
/// the factors, and the factors.
struct Stage<'c, T> {
    x: Ctx<'c, T>,
    z_axis: V3<T>,
    rt: RotorTerms<T>,
    f: crate::effects::Factors<T>,
}

/// A vehicle model ready to integrate.
#[derive(Clone, Debug)]
pub struct Model {
    pub params: Params,
    pub rig: Rig,
    /// What the derivative is made of.
    pub c: Coeffs,
    /// [`Model::kinks`], found once.
    kinks: (Option<f64>, Option<f64>),
}

impl Model {
    /// Precompute a model for `params` on `rig`.
    pub fn new(params: &Params, rig: Rig) -> Model {
        let c = Coeffs::new(params, rig);
        let k = c.fx.kinks();
        Model {
            params: params.clone(),
            rig,
            c,
            kinks: (k.z, k.t),
        }
    }

    /// Whether rotor speeds are states (`motor_lag`).
    pub fn has_rotor_states(&self) -> bool {
        self.c.has_rotor_states()
    }

    /// Where the laws have a kink: the height R_p/2 of the ground-effect clamp
    /// and the time 1/sigma at which `battery_sag` reaches zero.
    #[inline(always)]
    pub fn kinks(&self) -> (Option<f64>, Option<f64>) {
        self.kinks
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
        if let Some([j_r, ..]) = self.c.fx.gyroscopic {
            let w = self.rotor_speeds(s, u);
            let omega: f64 = (0..4).map(|i| SPIN[i] * w[i]).sum();
            let inv_i = DVec3::from(self.c.inv_inertia_masked).max_element();
            osc += j_r.abs() * omega.abs() * inv_i;
        }
        let inv_tau_m = self.c.inv_tau_m().unwrap_or(0.0);
        let k = MinMax::fmax(h * osc / MAX_H_OMEGA, h * inv_tau_m / MAX_H_DECAY);
        if k > 1.0 {
            MinMax::fmin(k.ceil(), MAX_SPLIT) as usize
        } else {
            1
        }
    }

    /// Inertia about the rotation centre, [Ixx, Iyy, Izz].
    pub fn inertia(&self) -> [f64; 3] {
        DVec3::from(self.c.inertia).to_array()
    }

    /// The actual rotor speeds at a state under a command.
    #[inline(always)]
    pub fn rotor_speeds(&self, s: &State, u: &Command) -> [f64; 4] {
        self.c.rotor_speeds(s, &u.w)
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

    /// Thrust, moments and effect terms at time `t` (s since the start), for
    /// inspection; `r` is the state's rotation.
    pub fn wrench(&self, t: f64, s: &State, u: &Command, r: &DMat3) -> Wrench {
        let c = &self.c;
        let wa = self.rotor_speeds(s, u);
        let rt = c.rotor_terms(&wa);
        let f = c.fx.factors(t, s[ix::P + 2]);
        let r = M3::from(r);
        let thrust = rt.thrust * f.thrust;
        let x = c.ctx(t, s, Some(&r), &wa, thrust, rt.omega_sum);
        Wrench {
            thrust,
            tau_rotor: DVec3::new(rt.tau.x * f.thrust, rt.tau.y * f.thrust, rt.tau.z * f.yaw),
            f_effects: DVec3::from(c.fx.force(&x, V3::zero())) * c.mass,
            tau_effects: c.fx.torque(&x, V3::zero()).into(),
        }
    }

    /// The state derivative at `t` (s since the start) under command `u`.
    #[inline(always)]
    pub fn derivative<const EULER: bool>(&self, t: f64, s: &State, u: &Command) -> State {
        let pre = self.c.rotor_terms_of_command(&u.w);
        self.c.derivative_with::<EULER>(t, s, &u.w, &u.m, pre)
    }

    /// Linear and angular accelerations (inertial v̇, body ν̇) at a state in the
    /// quaternion form: what the diagnosis compares with measured derivatives.
    pub fn accelerations(&self, t: f64, s: &State, u: &Command) -> (DVec3, DVec3) {
        let pre = self.c.rotor_terms_of_command(&u.w);
        let v = self.c.acceleration::<false>(t, s, &u.w, &u.m, pre);
        let nu = self.c.acceleration::<true>(t, s, &u.w, &u.m, pre);
        (DVec3::new(v.x, v.y, v.z), DVec3::new(nu.x, nu.y, nu.z))
    }
}
