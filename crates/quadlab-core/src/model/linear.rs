//! The near-hover linear model of the survey (§2.4): ẋ ≈ A·δx + B·δu about
//! hover, with x = (x, y, z, vx, vy, vz, φ, θ, ψ, p, q, r) and u the four rotor
//! speeds.
//!
//! For the bare model A and B have the survey's structure: ẍ = g·θ, ÿ = −g·φ,
//! δz̈ = Σ 2k·ω_h·δω_i / m, ṗ = L·2k·ω_h·(δω2 − δω4)/Ixx, and so on. Here they
//! are obtained for *any* parameters (every effect included, `motor_lag` taken
//! as settled) by central differences of the nonlinear Euler-form equations at
//! the hover point, which the tests compare with those closed forms.

use super::dynamics::{ix, Command, Model, State, NX};
use super::params::Params;
use super::rotor::map_matrix;
use crate::error::{Error, Result};
use crate::rigs::Rig;

/// Names of the linear model's states.
pub const STATES: [&str; 12] = [
    "x", "y", "z", "vx", "vy", "vz", "roll", "pitch", "yaw", "p", "q", "r",
];

/// A linear model about hover.
#[derive(Clone, Debug)]
pub struct LinearModel {
    /// 12×12 state matrix (row-major).
    pub a: [[f64; 12]; 12],
    /// 12×4 input matrix (row-major); inputs are rotor-speed deviations.
    pub b: [[f64; 4]; 12],
    /// Rotor speeds at hover.
    pub w_hover: [f64; 4],
}

/// Rotor speeds that hover: M·ω² = (m·g, 0, 0, 0), least squares with minimum
/// norm (so b = 0 has an answer too).
pub fn hover_speeds(p: &Params) -> Result<[f64; 4]> {
    let m = map_matrix(p);
    let mat = nalgebra::Matrix4::from_fn(|r, c| m[r][c]);
    let rhs = nalgebra::Vector4::new(p.mass * p.g, 0.0, 0.0, 0.0);
    let svd = mat.svd(true, true);
    let w2 = svd
        .solve(&rhs, 1e-12 * svd.singular_values.max())
        .map_err(|e| Error::msg(format!("hover: cannot invert the rotor map: {e}")))?;
    let mut w = [0.0; 4];
    for i in 0..4 {
        if !(w2[i] >= 0.0) {
            return Err(Error::msg(format!(
                "hover: rotor {} would need a negative squared speed",
                i + 1
            )));
        }
        w[i] = w2[i].sqrt();
    }
    Ok(w)
}

fn to_state(x: &[f64; 12], w: [f64; 4]) -> State {
    let mut s = [0.0; NX];
    s[ix::P..ix::P + 6].copy_from_slice(&x[0..6]);
    s[ix::ATT..ix::ATT + 3].copy_from_slice(&x[6..9]);
    s[ix::NU..ix::NU + 3].copy_from_slice(&x[9..12]);
    s[ix::ROTOR..ix::ROTOR + 4].copy_from_slice(&w);
    s
}

fn from_deriv(d: &State) -> [f64; 12] {
    let mut x = [0.0; 12];
    x[0..6].copy_from_slice(&d[ix::P..ix::P + 6]);
    x[6..9].copy_from_slice(&d[ix::ATT..ix::ATT + 3]);
    x[9..12].copy_from_slice(&d[ix::NU..ix::NU + 3]);
    x
}

/// The free-flight model used for linearisation (rotor lag settled).
fn settled_model(p: &Params) -> Model {
    let mut q = p.clone();
    q.effects.motor_lag = None;
    Model::new(&q, Rig::Free)
}

/// f(x, u) of the Euler-form equations with rotor speeds `w`.
pub fn euler_rhs(model: &Model, x: &[f64; 12], w: [f64; 4]) -> [f64; 12] {
    let s = to_state(x, w);
    from_deriv(&model.derivative::<true>(0.0, &s, &Command { w, m: [0.0; 3] }))
}

/// A and B at hover (at the origin, level, at rest, yaw 0; a height `z0` for
/// `ground_effect`).
pub fn linearize_hover(p: &Params, z0: f64) -> Result<LinearModel> {
    let model = settled_model(p);
    let w0 = hover_speeds(p)?;
    let mut x0 = [0.0; 12];
    x0[2] = z0;
    let mut a = [[0.0; 12]; 12];
    let mut b = [[0.0; 4]; 12];
    for j in 0..12 {
        let h = 1e-6;
        let (mut xp, mut xm) = (x0, x0);
        xp[j] += h;
        xm[j] -= h;
        let fp = euler_rhs(&model, &xp, w0);
        let fm = euler_rhs(&model, &xm, w0);
        for i in 0..12 {
            a[i][j] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
    for j in 0..4 {
        let h = 1e-6 * w0[j].max(1.0);
        let (mut wp, mut wm) = (w0, w0);
        wp[j] += h;
        wm[j] -= h;
        let fp = euler_rhs(&model, &x0, wp);
        let fm = euler_rhs(&model, &x0, wm);
        for i in 0..12 {
            b[i][j] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
    Ok(LinearModel { a, b, w_hover: w0 })
}

impl LinearModel {
    /// δẋ = A·δx + B·δu.
    pub fn rhs(&self, dx: &[f64; 12], du: &[f64; 4]) -> [f64; 12] {
        let mut out = [0.0; 12];
        for i in 0..12 {
            let mut s = 0.0;
            for j in 0..12 {
                s += self.a[i][j] * dx[j];
            }
            for j in 0..4 {
                s += self.b[i][j] * du[j];
            }
            out[i] = s;
        }
        out
    }

    /// Integrate the linear model under held rotor-speed deviations (RK4).
    pub fn step(&self, dx: &mut [f64; 12], du: &[f64; 4], h: f64) {
        let add = |x: &[f64; 12], k: &[f64; 12], s: f64| {
            let mut o = *x;
            for i in 0..12 {
                o[i] += s * k[i];
            }
            o
        };
        let k1 = self.rhs(dx, du);
        let k2 = self.rhs(&add(dx, &k1, 0.5 * h), du);
        let k3 = self.rhs(&add(dx, &k2, 0.5 * h), du);
        let k4 = self.rhs(&add(dx, &k3, h), du);
        for i in 0..12 {
            dx[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn hover_matrices_have_the_closed_form_of_the_survey() {
        let p = Params::preset("luukkonen-450").unwrap();
        let lm = linearize_hover(&p, 1.0).unwrap();
        let wh = p.hover_speed();
        for w in lm.w_hover {
            assert!((w - wh).abs() < 1e-9 * wh);
        }
        let tol = 1e-5;
        let close = |a: f64, b: f64| (a - b).abs() <= tol * (1.0 + b.abs());
        // Kinematics and gravity coupling.
        assert!(close(lm.a[0][3], 1.0) && close(lm.a[6][9], 1.0) && close(lm.a[8][11], 1.0));
        assert!(close(lm.a[3][7], p.g), "x'' = g·θ: {}", lm.a[3][7]);
        assert!(close(lm.a[4][6], -p.g), "y'' = −g·φ: {}", lm.a[4][6]);
        assert!(close(lm.a[3][3], -0.25 / p.mass), "linear drag");
        assert!(
            lm.a[5][6].abs() < 1e-6,
            "no first-order height change with roll"
        );
        // Inputs.
        let dt = 2.0 * p.k * wh;
        for i in 0..4 {
            assert!(close(lm.b[5][i], dt / p.mass));
        }
        assert!(close(lm.b[9][1], p.arm * dt / p.inertia[0]));
        assert!(close(lm.b[9][3], -p.arm * dt / p.inertia[0]));
        assert!(close(lm.b[10][2], p.arm * dt / p.inertia[1]));
        assert!(close(lm.b[11][1], 2.0 * p.b * wh / p.inertia[2]));
        assert!(close(lm.b[11][0], -2.0 * p.b * wh / p.inertia[2]));
    }
}
