//! A tight-tolerance reference solution: the adaptive Dormand–Prince 5(4) pair
//! (Dormand & Prince 1980) on the same equations, same zero-order hold. Used by
//! the tests to check the fixed-step RK4 against FORMATS §5's 1e-6 m.

use crate::model::dynamics::{Command, Model, State, NX};

const C: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];
const B5: [f64; 7] = [
    35.0 / 384.0,
    0.0,
    500.0 / 1113.0,
    125.0 / 192.0,
    -2187.0 / 6784.0,
    11.0 / 84.0,
    0.0,
];
const B4: [f64; 7] = [
    5179.0 / 57600.0,
    0.0,
    7571.0 / 16695.0,
    393.0 / 640.0,
    -92097.0 / 339200.0,
    187.0 / 2100.0,
    1.0 / 40.0,
];

/// Integrate from `t0` to `t1` under a held command with relative and absolute
/// tolerance `tol`. Returns the number of accepted steps.
pub fn integrate<const EULER: bool>(
    model: &Model,
    t0: f64,
    t1: f64,
    s: &mut State,
    u: &Command,
    tol: f64,
) -> usize {
    let mut t = t0;
    let mut h = ((t1 - t0) / 10.0).min(1e-3);
    let mut steps = 0;
    while t < t1 {
        if t + h > t1 {
            h = t1 - t;
        }
        let mut k = [[0.0; NX]; 7];
        for st in 0..7 {
            let mut x = *s;
            for (j, kj) in k.iter().enumerate().take(st) {
                let a = A[st][j];
                if a != 0.0 {
                    for i in 0..NX {
                        x[i] += h * a * kj[i];
                    }
                }
            }
            k[st] = model.derivative::<EULER>(t + C[st] * h, &x, u);
        }
        let mut y5 = *s;
        let mut err: f64 = 0.0;
        for i in 0..NX {
            let mut d5 = 0.0;
            let mut d4 = 0.0;
            for st in 0..7 {
                d5 += B5[st] * k[st][i];
                d4 += B4[st] * k[st][i];
            }
            y5[i] += h * d5;
            let sc = tol * (1.0 + s[i].abs().max(y5[i].abs()));
            err = err.max((h * (d5 - d4)).abs() / sc);
        }
        if err <= 1.0 {
            t += h;
            *s = y5;
            if !EULER {
                super::rk4::normalise(s);
            }
            steps += 1;
        }
        let fac = if err == 0.0 {
            5.0
        } else {
            (0.9 * err.powf(-0.2)).clamp(0.2, 5.0)
        };
        h *= fac;
        if h < 1e-14 {
            break;
        }
    }
    steps
}
