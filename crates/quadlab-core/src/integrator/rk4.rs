//! The classical fourth-order Runge–Kutta step with zero-order-hold inputs
//! (FORMATS §3.1): the command is constant over the step, time-dependent
//! effects (`battery_sag`) see the stage times.
//!
//! x_{n+1} = x_n + h/6·(k1 + 2k2 + 2k3 + k4), k1 = f(t, x), k2 = f(t + h/2, x + h/2·k1),
//! k3 = f(t + h/2, x + h/2·k2), k4 = f(t + h, x + h·k3). The quaternion is
//! renormalised after each step (a projection that keeps the fourth order).

use crate::lanes::Real;
use crate::model::dynamics::{ix, Coeffs, Command, Model, State, NX};

#[inline(always)]
fn axpy<T: Real>(x: &[T; NX], h: T, k: &[T; NX]) -> [T; NX] {
    let mut out = *x;
    for i in 0..NX {
        out[i] = x[i] + h * k[i];
    }
    out
}

/// Renormalise the quaternion part of a state.
#[inline(always)]
pub fn normalise<T: Real>(s: &mut [T; NX]) {
    let q = &mut s[ix::ATT..ix::ATT + 4];
    let n = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
    for x in q.iter_mut() {
        *x = x.div_if_positive(n);
    }
}

/// One RK4 step of length `h` from time `t` (s since the start). Without
/// `motor_lag` the rotor speeds are the held command, so their thrust and
/// moments are computed once for the four stages.
///
/// Natively the step is inlined into its loop; in wasm it stays a function
/// of its own, which V8 compiles to code 1.7 times as fast as the loop
/// with the step inside (`scripts/bench.sh`: 170 against 287 ns a step).
#[cfg_attr(not(target_arch = "wasm32"), inline)]
#[cfg_attr(target_arch = "wasm32", inline(never))]
pub fn step<const EULER: bool>(model: &Model, t: f64, s: &mut State, u: &Command, h: f64) {
    step_with::<f64, EULER>(&model.c, t, s, &u.w, &u.m, h);
}

/// [`step`] on the coefficients of one vehicle or of a batch
/// ([`crate::lanes`]): commanded rotor speeds `w` and external moments `m`
/// held over the step.
#[inline(always)]
pub fn step_with<T: Real, const EULER: bool>(
    c: &Coeffs<T>,
    t: T,
    s: &mut [T; NX],
    w: &[T; 4],
    m: &[T; 3],
    h: T,
) {
    let pre = c.rotor_terms_of_command(w);
    let half = T::splat(0.5) * h;
    let th = t + half;
    let k1 = c.derivative_with::<EULER>(t, s, w, m, pre);
    let k2 = c.derivative_with::<EULER>(th, &axpy(s, half, &k1), w, m, pre);
    let k3 = c.derivative_with::<EULER>(th, &axpy(s, half, &k2), w, m, pre);
    let k4 = c.derivative_with::<EULER>(t + h, &axpy(s, h, &k3), w, m, pre);
    let h6 = h / T::splat(6.0);
    let two = T::splat(2.0);
    for i in 0..NX {
        s[i] += h6 * (k1[i] + two * (k2[i] + k3[i]) + k4[i]);
    }
    if !EULER {
        normalise(s);
    }
}

/// One step of length `h` that does not step across a kink of the model's
/// laws: the ground-effect clamp at z = R_p/2 (located by a secant search on
/// the sub-step length) and the end of `battery_sag` at t = 1/sigma. Each
/// piece is smooth, so RK4 keeps its order where a vehicle falls through the
/// clamp height or the battery runs out mid-step.
#[inline]
pub fn step_kinks<const EULER: bool>(model: &Model, t: f64, s: &mut State, u: &Command, h: f64) {
    let (z_kink, t_kink) = model.kinks();
    if let Some(tk) = t_kink {
        if t < tk && tk < t + h && tk - t > 1e-12 * h {
            let h1 = tk - t;
            step_kinks::<EULER>(model, t, s, u, h1);
            step_kinks::<EULER>(model, tk, s, u, h - h1);
            return;
        }
    }
    let Some(zc) = z_kink else {
        step::<EULER>(model, t, s, u, h);
        return;
    };
    let z0 = s[ix::P + 2] - zc;
    let mut full = *s;
    step::<EULER>(model, t, &mut full, u, h);
    let z1 = full[ix::P + 2] - zc;
    if z0 * z1 >= 0.0 || z0 == 0.0 {
        *s = full;
        return;
    }
    // Secant search for the sub-step τ at which z(τ) = zc.
    let (mut ta, mut za, mut tb, mut zb) = (0.0, z0, h, z1);
    let mut tau = h * z0 / (z0 - z1);
    for _ in 0..8 {
        let mut trial = *s;
        step::<EULER>(model, t, &mut trial, u, tau);
        let zt = trial[ix::P + 2] - zc;
        if zt.abs() <= 1e-13 * (1.0 + zc.abs()) {
            break;
        }
        if zt * za < 0.0 {
            tb = tau;
            zb = zt;
        } else {
            ta = tau;
            za = zt;
        }
        tau = ta + (tb - ta) * za / (za - zb);
    }
    step::<EULER>(model, t, s, u, tau);
    step::<EULER>(model, t + tau, s, u, h - tau);
}
