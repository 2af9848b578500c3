//! The classical fourth-order Runge–Kutta step with zero-order-hold inputs
//! (CONTRACT §3.1): the command is constant over the step, time-dependent
//! effects (`battery_sag`) see the stage times.
//!
//! x_{n+1} = x_n + h/6·(k1 + 2k2 + 2k3 + k4), k1 = f(t, x), k2 = f(t + h/2, x + h/2·k1),
//! k3 = f(t + h/2, x + h/2·k2), k4 = f(t + h, x + h·k3). The quaternion is
//! renormalised after each step (a projection that keeps the fourth order).

use crate::model::dynamics::{ix, Command, Model, State, NX};

#[inline(always)]
fn axpy(x: &State, h: f64, k: &State) -> State {
    let mut out = [0.0; NX];
    for i in 0..NX {
        out[i] = x[i] + h * k[i];
    }
    out
}

/// Renormalise the quaternion part of a state.
#[inline(always)]
pub fn normalise(s: &mut State) {
    let q = &mut s[ix::ATT..ix::ATT + 4];
    let n = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
    if n > 0.0 && n.is_finite() {
        for x in q.iter_mut() {
            *x /= n;
        }
    }
}

/// One RK4 step of length `h` from time `t` (s since the start). Without
/// `motor_lag` the rotor speeds are the held command, so their thrust and
/// moments are computed once for the four stages.
#[inline]
pub fn step<const EULER: bool>(model: &Model, t: f64, s: &mut State, u: &Command, h: f64) {
    let pre = model.rotor_terms_of_command(u);
    let th = t + 0.5 * h;
    let k1 = model.derivative_with::<EULER>(t, s, u, pre);
    let k2 = model.derivative_with::<EULER>(th, &axpy(s, 0.5 * h, &k1), u, pre);
    let k3 = model.derivative_with::<EULER>(th, &axpy(s, 0.5 * h, &k2), u, pre);
    let k4 = model.derivative_with::<EULER>(t + h, &axpy(s, h, &k3), u, pre);
    let h6 = h / 6.0;
    for i in 0..NX {
        s[i] += h6 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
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
