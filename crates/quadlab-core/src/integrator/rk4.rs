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

/// One RK4 step of length `h` from time `t` (s since the start).
#[inline]
pub fn step<const EULER: bool>(model: &Model, t: f64, s: &mut State, u: &Command, h: f64) {
    let k1 = model.derivative::<EULER>(t, s, u);
    let k2 = model.derivative::<EULER>(t + 0.5 * h, &axpy(s, 0.5 * h, &k1), u);
    let k3 = model.derivative::<EULER>(t + 0.5 * h, &axpy(s, 0.5 * h, &k2), u);
    let k4 = model.derivative::<EULER>(t + h, &axpy(s, h, &k3), u);
    let h6 = h / 6.0;
    for i in 0..NX {
        s[i] += h6 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
    }
    if !EULER {
        normalise(s);
    }
}
