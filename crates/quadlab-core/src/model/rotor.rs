//! Rotor geometry and the map from squared rotor speeds to thrust and moments
//! (FORMATS §1).
//!
//! Plus layout: rotor i at azimuth (i−1)·90°, r1 = (L,0,0), r2 = (0,L,0),
//! r3 = (−L,0,0), r4 = (0,−L,0); x layout: azimuth 45° + (i−1)·90°. Spin signs
//! s = (+1, −1, +1, −1) (1 and 3 counter-clockwise seen from above).
//! f_i = k·ω_i², T = Σ f_i, (τx, τy) = Σ r_i × (0, 0, f_i) = Σ (y_i·f_i, −x_i·f_i),
//! τz = Σ −s_i·b·ω_i². For the plus layout: τx = L(f2 − f4), τy = L(f3 − f1),
//! τz = b(−ω1² + ω2² − ω3² + ω4²).

use super::params::{Layout, Params};
use crate::effects::MotorImbalance;

/// Spin signs s_i: +1 counter-clockwise (along +z_b).
pub const SPIN: [f64; 4] = [1.0, -1.0, 1.0, -1.0];

/// Rotor positions (x_i, y_i) in the body frame.
pub fn positions(layout: Layout, arm: f64) -> [[f64; 2]; 4] {
    let offset = match layout {
        Layout::Plus => 0.0,
        Layout::X => std::f64::consts::FRAC_PI_4,
    };
    let mut r = [[0.0; 2]; 4];
    for (i, ri) in r.iter_mut().enumerate() {
        let a = offset + i as f64 * std::f64::consts::FRAC_PI_2;
        // Exact zeros for the plus layout (cos 90° is not 0 in floating point).
        let (s, c) = match (layout, i) {
            (Layout::Plus, 0) => (0.0, 1.0),
            (Layout::Plus, 1) => (1.0, 0.0),
            (Layout::Plus, 2) => (0.0, -1.0),
            (Layout::Plus, 3) => (-1.0, 0.0),
            _ => a.sin_cos(),
        };
        *ri = [arm * c, arm * s];
    }
    r
}

/// Per-rotor thrust coefficients k_i (k, with `motor_imbalance` applied).
pub fn thrust_coefficients(p: &Params) -> [f64; 4] {
    imbalance(p, MotorImbalance::factors).map(|f| p.k * f)
}

/// Per-rotor drag-torque coefficients b_i: b, times the thrust change of
/// `motor_imbalance` where its rotors' torque changes with it
/// ([`crate::effects::motor_imbalance::TORQUE_KEY`]).
pub fn torque_coefficients(p: &Params) -> [f64; 4] {
    imbalance(p, MotorImbalance::torque_factors).map(|f| p.b * f)
}

/// Per-rotor factors of `motor_imbalance` (`which` of its two kinds), 1
/// without it.
fn imbalance(p: &Params, which: fn(&MotorImbalance) -> [f64; 4]) -> [f64; 4] {
    p.effects.motor_imbalance.as_ref().map_or([1.0; 4], which)
}

/// The 4×4 map M with (T, τx, τy, τz) = M·(ω1², …, ω4²), rows in that order.
pub fn map_matrix(p: &Params) -> [[f64; 4]; 4] {
    let r = positions(p.layout, p.arm);
    let k = thrust_coefficients(p);
    let b = torque_coefficients(p);
    let mut m = [[0.0; 4]; 4];
    for i in 0..4 {
        m[0][i] = k[i];
        m[1][i] = r[i][1] * k[i];
        m[2][i] = -r[i][0] * k[i];
        m[3][i] = -SPIN[i] * b[i];
    }
    m
}

/// (T, τx, τy, τz) for rotor speeds `w` (no effects but `motor_imbalance`).
pub fn wrench(p: &Params, w: [f64; 4]) -> [f64; 4] {
    let m = map_matrix(p);
    let mut out = [0.0; 4];
    for (row, o) in m.iter().zip(out.iter_mut()) {
        *o = (0..4).map(|i| row[i] * w[i] * w[i]).sum();
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    /// A vehicle whose rotor 3 gives 1 + δ of its thrust, in the torque form
    /// (a damaged propeller) or the contract's thrust-only form.
    fn damaged(layout: crate::model::Layout, delta: f64, torque: bool) -> Params {
        let mut p = Params::preset("luukkonen-450-nodrag").unwrap();
        p.layout = layout;
        let mut m = crate::effects::MotorImbalance::one(3, delta);
        m.torque = torque;
        p.effects.motor_imbalance = Some(m);
        p
    }

    #[test]
    fn a_rotor_turning_slower_than_logged_is_the_torque_form_of_an_imbalance() {
        use crate::model::{Command, Layout, Model};
        use crate::rigs::Rig;
        // ω_true² = (1 + δ)·ω_logged²: thrust k·ω² and torque b·ω² both
        // scale by 1 + δ, in the wrench and in the dynamics alike.
        let delta = -0.2;
        let p = damaged(Layout::X, delta, true);
        let mut nominal = p.clone();
        nominal.effects.motor_imbalance = None;
        let logged = [410.0, 395.0, 450.0, 402.0];
        let mut true_w = logged;
        true_w[2] *= (1.0 + delta).sqrt();
        let (a, b) = (wrench(&p, logged), wrench(&nominal, true_w));
        for i in 0..4 {
            assert!((a[i] - b[i]).abs() <= 1e-12 * a[0].abs(), "{a:?} {b:?}");
        }
        let mut s = [0.0; crate::model::dynamics::NX];
        s[crate::model::dynamics::ix::ATT] = 1.0;
        let u = |w| Command { w, m: [0.0; 3] };
        let (va, na) = Model::new(&p, Rig::Free).accelerations(0.0, &s, &u(logged));
        let (vb, nb) = Model::new(&nominal, Rig::Free).accelerations(0.0, &s, &u(true_w));
        assert!((va - vb).length() < 1e-12 && (na - nb).length() < 1e-9 * nb.length());
    }

    /// The squared rotor speeds that hold `p` in hover: M·ω² = (m·g, 0, 0, 0).
    fn hover_squares(p: &Params) -> [f64; 4] {
        let m = nalgebra::Matrix4::from_fn(|r, c| map_matrix(p)[r][c]);
        let s = m.try_inverse().unwrap() * nalgebra::Vector4::new(p.mass * p.g, 0.0, 0.0, 0.0);
        [s[0], s[1], s[2], s[3]]
    }

    #[test]
    fn in_hover_a_damaged_propeller_leaves_the_other_three_rotors_alike_and_a_thrust_only_change_does_not(
    ) {
        use crate::model::Layout;
        // The yaw balance tells the two forms apart in a log's commands:
        // with the torque falling with the thrust, the other three rotors
        // turn alike and rotor 3 faster by 1/(1 + δ); with thrust only, the
        // yaw balance raises its two neighbours above the rotor opposite
        // (ω₂² = ω₄² = ω₁²·(2 + δ)/(2·(1 + δ))).
        let delta = -0.2;
        for layout in [Layout::Plus, Layout::X] {
            let s = hover_squares(&damaged(layout, delta, true));
            let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * a.abs();
            assert!(close(s[0], s[1]) && close(s[0], s[3]), "{s:?}");
            assert!(close(s[2], s[0] / (1.0 + delta)), "{s:?}");
            let s = hover_squares(&damaged(layout, delta, false));
            assert!(close(s[1], s[3]), "{s:?}");
            assert!(
                close(s[1], s[0] * (2.0 + delta) / (2.0 * (1.0 + delta))),
                "{s:?}"
            );
            assert!(close(s[2], s[0] / (1.0 + delta)), "{s:?}");
        }
    }

    #[test]
    fn plus_layout_matches_the_contract_formulas() {
        let p = Params::preset("luukkonen-450-nodrag").unwrap();
        let w = [400.0, 500.0, 600.0, 700.0];
        let f: Vec<f64> = w.iter().map(|x| p.k * x * x).collect();
        let [t, tx, ty, tz] = wrench(&p, w);
        let l = p.arm;
        assert!((t - f.iter().sum::<f64>()).abs() < 1e-12);
        assert!((tx - l * (f[1] - f[3])).abs() < 1e-12);
        assert!((ty - l * (f[2] - f[0])).abs() < 1e-12);
        let sq: Vec<f64> = w.iter().map(|x| x * x).collect();
        assert!((tz - p.b * (-sq[0] + sq[1] - sq[2] + sq[3])).abs() < 1e-12);
    }

    #[test]
    fn x_layout_is_the_plus_layout_turned_45_degrees() {
        let mut p = Params::preset("luukkonen-450-nodrag").unwrap();
        p.layout = Layout::X;
        let r = positions(Layout::X, 1.0);
        let h = std::f64::consts::FRAC_1_SQRT_2;
        assert!((r[0][0] - h).abs() < 1e-15 && (r[0][1] - h).abs() < 1e-15);
        // Rotors 1 and 2 (both at +y... 1 at +x+y, 2 at −x+y) faster: positive roll.
        let [_, tx, _, _] = wrench(&p, [600.0, 600.0, 500.0, 500.0]);
        assert!(tx > 0.0);
    }
}
