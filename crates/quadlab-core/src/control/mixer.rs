//! The mixer: rotor speeds for a wanted thrust and moments, by inverting
//! FORMATS §1's map, with saturation to [0, ω_max].
//!
//! The map is linear in the squared speeds u_i = ω_i²:
//! (T, τx, τy, τz) = M·u, M = [k_i; y_i·k_i; −x_i·k_i; −s_i·b]
//! ([`crate::model::rotor::map_matrix`], plus or x layout, with
//! `motor_imbalance` if the controller's model has it). For the plus layout
//! with equal k the inverse is the PID paper's
//! u1 = T/(4k) − τy/(2kL) − τz/(4b),  u2 = T/(4k) + τx/(2kL) + τz/(4b),
//! u3 = T/(4k) + τy/(2kL) − τz/(4b),  u4 = T/(4k) − τx/(2kL) + τz/(4b);
//! here M⁻¹ is computed numerically (a pseudo-inverse when b = 0, which makes
//! yaw uncontrollable).
//!
//! Saturation. Write u = t·c + a + y with c = M⁻¹·e_T (squared speeds per
//! newton of thrust, all > 0), a = M⁻¹·(0, τx, τy, 0) and y = M⁻¹·(0, 0, 0, τz).
//! Every u_i must lie in [0, U], U = ω_max². In order of priority:
//! 1. roll and pitch: the largest s ≤ 1 for which some collective t fits
//!    t·c + s·a into the box; a is scaled as a whole, so the direction of the
//!    (τx, τy) request, and the sign of each, is kept;
//! 2. thrust: t = T clamped to the collectives that fit with s·a and some
//!    share s_y ∈ [0, 1] of the yaw request (yaw is given up before thrust,
//!    but where the asked yaw makes room for the asked thrust it is used);
//! 3. yaw: the largest s_y ≤ 1 that keeps t·c + s·a + s_y·y in the box.
//!
//! A request inside the limits is met exactly (M·u equals it).

use crate::error::{Error, Result};
use crate::model::params::Params;
use crate::model::rotor::map_matrix;
use crate::num::{fmax, fmin, MinMax};
use nalgebra::{Matrix4, Vector4};

/// What the mixer did with one request.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Mix {
    /// Rotor speed commands (rad/s), each in [0, ω_max].
    pub w: [f64; 4],
    /// The request (T, τx, τy, τz), non-finite parts replaced by 0.
    pub requested: [f64; 4],
    /// What the commands produce in the controller's model, M·ω².
    pub achieved: [f64; 4],
    /// Factor applied to the roll/pitch request (1 = met).
    pub rp_scale: f64,
    /// Factor applied to the yaw request (1 = met).
    pub yaw_scale: f64,
    /// Whether the thrust was moved into the range left by roll and pitch.
    pub thrust_limited: bool,
}

impl Mix {
    /// Whether any part of the request was not met.
    pub fn saturated(&self) -> bool {
        self.rp_scale < 1.0 || self.yaw_scale < 1.0 || self.thrust_limited
    }
}

/// The inverse of the rotor map of one vehicle, with its speed limit.
#[derive(Clone, Debug, PartialEq)]
pub struct Mixer {
    map: Matrix4<f64>,
    inv: Matrix4<f64>,
    w_max: f64,
    u_max: f64,
    /// M⁻¹·e_T: squared speeds per newton of thrust.
    c: [f64; 4],
}

fn col(m: &Matrix4<f64>, j: usize) -> [f64; 4] {
    [m[(0, j)], m[(1, j)], m[(2, j)], m[(3, j)]]
}

impl Mixer {
    /// The mixer of a vehicle model, limited to its [`Params::max_speed`].
    pub fn new(p: &Params) -> Result<Mixer> {
        Mixer::with_limit(p, p.max_speed())
    }

    /// The mixer with an explicit speed limit ω_max (rad/s, > 0).
    pub fn with_limit(p: &Params, w_max: f64) -> Result<Mixer> {
        if !(w_max.is_finite() && w_max > 0.0) {
            return Err(Error::msg(format!(
                "mixer: w_max must be finite and > 0, found {w_max}"
            )));
        }
        let m = map_matrix(p);
        let map = Matrix4::from_fn(|i, j| m[i][j]);
        let inv = match map.try_inverse() {
            Some(inv) => inv,
            None => map
                .pseudo_inverse(1e-15)
                .map_err(|e| Error::msg(format!("mixer: the rotor map cannot be inverted: {e}")))?,
        };
        let c = col(&inv, 0);
        // The thrust, roll and pitch rows must be met exactly; a collective
        // that needs a negative squared speed on some rotor cannot be flown.
        let check = map * inv;
        for i in 0..3 {
            for j in 0..3 {
                let want = if i == j { 1.0 } else { 0.0 };
                let d = (check[(i, j)] - want).abs();
                if d.is_nan() || d >= 1e-6 {
                    return Err(Error::msg(
                        "mixer: the rotor map leaves thrust, roll or pitch uncontrollable",
                    ));
                }
            }
        }
        if c.iter().any(|&x| !(x.is_finite() && x > 0.0)) {
            return Err(Error::msg(
                "mixer: hovering would need a rotor to turn backwards (check k and motor_imbalance)",
            ));
        }
        Ok(Mixer {
            map,
            inv,
            w_max,
            u_max: w_max * w_max,
            c,
        })
    }

    /// The speed limit ω_max (rad/s).
    pub fn w_max(&self) -> f64 {
        self.w_max
    }

    /// The map M: (T, τx, τy, τz) = M·(ω1², …, ω4²).
    pub fn map(&self) -> [[f64; 4]; 4] {
        let mut m = [[0.0; 4]; 4];
        for (i, row) in m.iter_mut().enumerate() {
            for (j, x) in row.iter_mut().enumerate() {
                *x = self.map[(i, j)];
            }
        }
        m
    }

    /// (T, τx, τy, τz) of rotor speeds in this model.
    pub fn wrench(&self, w: [f64; 4]) -> [f64; 4] {
        let u = Vector4::new(w[0] * w[0], w[1] * w[1], w[2] * w[2], w[3] * w[3]);
        let r = self.map * u;
        [r[0], r[1], r[2], r[3]]
    }

    /// The unconstrained inverse u = M⁻¹·(T, τx, τy, τz): squared speeds,
    /// possibly negative or beyond ω_max².
    pub fn squared_speeds(&self, wrench: [f64; 4]) -> [f64; 4] {
        let u = self.inv * Vector4::from(wrench);
        [u[0], u[1], u[2], u[3]]
    }

    /// The largest thrust the rotors can give with no moment (N).
    pub fn max_thrust(&self) -> f64 {
        // t·c_i ≤ U for every i.
        self.c
            .iter()
            .map(|ci| self.u_max / ci)
            .fold(f64::INFINITY, fmin)
    }

    /// Rotor speeds for a request (T, τx, τy, τz), saturated by priority:
    /// roll/pitch, then thrust, then yaw (see the module notes).
    pub fn mix(&self, request: [f64; 4]) -> Mix {
        let req = request.map(|x| if x.is_finite() { x } else { 0.0 });
        let u_max = self.u_max;
        let c = self.c;
        let a = col(&self.inv, 1).map(|x| x * req[1]);
        let a2 = col(&self.inv, 2).map(|x| x * req[2]);
        let a: [f64; 4] = std::array::from_fn(|i| a[i] + a2[i]);
        let y = col(&self.inv, 3).map(|x| x * req[3]);
        // Nothing saturates (every rotor's share, with and without the yaw
        // part, well inside [0, U]): the priorities below keep the whole
        // request, s = s_y = 1 and t = T, and give these very numbers.
        let v: [f64; 4] = std::array::from_fn(|i| req[0] * c[i] + a[i]);
        let u: [f64; 4] = std::array::from_fn(|i| v[i] + y[i]);
        let (lo, hi) = (1e-9 * u_max, (1.0 - 1e-9) * u_max);
        if (0..4).all(|i| v[i] >= lo && v[i] <= hi && u[i] >= lo && u[i] <= hi) {
            let w = u.map(f64::sqrt);
            return Mix {
                w,
                requested: req,
                achieved: self.wrench(w),
                rp_scale: 1.0,
                yaw_scale: 1.0,
                thrust_limited: false,
            };
        }
        // 1. Roll and pitch: with β_i = a_i/c_i, some t fits t·c + s·a into
        //    [0, U] iff s·(β_j − β_min)·c_j ≤ U for every j.
        let beta: [f64; 4] = std::array::from_fn(|i| a[i] / c[i]);
        // U/c_i, used throughout below: computed once (the same numbers).
        let uc: [f64; 4] = std::array::from_fn(|i| u_max / c[i]);
        let beta_min = beta.iter().copied().fold(f64::INFINITY, fmin);
        let mut s: f64 = 1.0;
        for j in 0..4 {
            let need = (beta[j] - beta_min) * c[j];
            if need > 0.0 {
                s = s.fmin(u_max / need);
            }
        }
        let s = s.clamp(0.0, 1.0);
        // The collective range with roll/pitch s·a and yaw s_y·y:
        // lo(s_y) = max_i L_i(s_y), hi(s_y) = min_i H_i(s_y), with
        // L_i = −s·β_i − s_y·γ_i, H_i = U/c_i − s·β_i − s_y·γ_i, γ_i = y_i/c_i.
        let gamma: [f64; 4] = std::array::from_fn(|i| y[i] / c[i]);
        let lo = |sy: f64| {
            (0..4)
                .map(|i| -s * beta[i] - sy * gamma[i])
                .fold(f64::NEG_INFINITY, fmax)
        };
        let hi = |sy: f64| {
            (0..4)
                .map(|i| uc[i] - s * beta[i] - sy * gamma[i])
                .fold(f64::INFINITY, fmin)
        };
        // The largest yaw share that fits with some collective:
        // s_y·(γ_j − γ_i) ≤ U/c_j − s·(β_j − β_i) for all i, j.
        let mut sy_max: f64 = 1.0;
        for i in 0..4 {
            for j in 0..4 {
                let dg = gamma[j] - gamma[i];
                if dg > 0.0 {
                    sy_max = sy_max.fmin((uc[j] - s * (beta[j] - beta[i])) / dg);
                }
            }
        }
        let sy_max = sy_max.clamp(0.0, 1.0);
        // 2. Thrust: T clamped to the collectives reachable with any yaw share
        //    in [0, s_y,max]; lo is convex and hi concave in s_y, so their
        //    extremes lie at the ends or where two of their lines cross.
        // At most 2 ends + 6 pairs × 2 crossings: a fixed array, no allocation
        // at every controller update.
        let mut cands = [0.0; 14];
        cands[1] = sy_max;
        let mut nc = 2;
        for i in 0..4 {
            for j in 0..i {
                let dg = gamma[i] - gamma[j];
                if dg != 0.0 {
                    let x_lo = -s * (beta[i] - beta[j]) / dg;
                    let x_hi = (uc[i] - uc[j] - s * (beta[i] - beta[j])) / dg;
                    for x in [x_lo, x_hi] {
                        if x > 0.0 && x < sy_max {
                            cands[nc] = x;
                            nc += 1;
                        }
                    }
                }
            }
        }
        let cands = &cands[..nc];
        let t_lo = cands
            .iter()
            .map(|&x| lo(x))
            .fold(f64::INFINITY, fmin)
            .fmax(0.0);
        let t_hi = cands.iter().map(|&x| hi(x)).fold(f64::NEG_INFINITY, fmax);
        let t = if t_lo <= t_hi {
            req[0].clamp(t_lo, t_hi)
        } else {
            t_hi.fmax(0.0)
        };
        let thrust_limited = (t - req[0]).abs() > 1e-12 * req[0].abs().fmax(1.0);
        // 3. Yaw: the largest share in [0, s_y,max] that fits with this thrust.
        let v: [f64; 4] = std::array::from_fn(|i| t * c[i] + s * a[i]);
        let (mut sy_lo, mut sy_hi) = (0.0_f64, sy_max);
        for i in 0..4 {
            if y[i] > 0.0 {
                sy_hi = sy_hi.fmin((u_max - v[i]) / y[i]);
                sy_lo = sy_lo.fmax(-v[i] / y[i]);
            } else if y[i] < 0.0 {
                sy_hi = sy_hi.fmin(v[i] / -y[i]);
                sy_lo = sy_lo.fmax((u_max - v[i]) / y[i]);
            }
        }
        let sy = sy_hi.fmax(sy_lo).clamp(0.0, 1.0);
        let u: [f64; 4] = std::array::from_fn(|i| (v[i] + sy * y[i]).clamp(0.0, u_max));
        let w = u.map(f64::sqrt);
        Mix {
            w,
            requested: req,
            achieved: self.wrench(w),
            rp_scale: s,
            yaw_scale: sy,
            thrust_limited,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::params::Layout;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    /// A small deterministic generator (no dependency on rand's versions).
    struct Lcg(u64);
    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    fn vehicles() -> Vec<Params> {
        let mut v = Vec::new();
        for name in ["luukkonen-450", "testbench-1200"] {
            let p = Params::preset(name).unwrap();
            let mut x = p.clone();
            x.layout = Layout::X;
            let mut imb = p.clone();
            imb.effects
                .set_json(
                    "motor_imbalance",
                    &serde_json::json!({"motor": 3, "delta": -0.08}),
                )
                .unwrap();
            v.extend([p, x, imb]);
        }
        v
    }

    #[test]
    fn plus_layout_inverse_is_the_closed_form() {
        let p = Params::preset("luukkonen-450").unwrap();
        let m = Mixer::new(&p).unwrap();
        let (k, l, b) = (p.k, p.arm, p.b);
        let (t, tx, ty, tz) = (5.0, 0.05, -0.03, 0.01);
        let u = m.squared_speeds([t, tx, ty, tz]);
        let want = [
            t / (4.0 * k) - ty / (2.0 * k * l) - tz / (4.0 * b),
            t / (4.0 * k) + tx / (2.0 * k * l) + tz / (4.0 * b),
            t / (4.0 * k) + ty / (2.0 * k * l) - tz / (4.0 * b),
            t / (4.0 * k) - tx / (2.0 * k * l) + tz / (4.0 * b),
        ];
        for i in 0..4 {
            assert!(
                (u[i] - want[i]).abs() < 1e-6 * want[i].abs(),
                "{u:?} vs {want:?}"
            );
        }
    }

    #[test]
    fn map_after_mixer_is_the_identity_inside_the_limits() {
        let mut rng = Lcg(7);
        for p in vehicles() {
            let mixer = Mixer::new(&p).unwrap();
            let u_max = mixer.w_max().powi(2);
            for _ in 0..500 {
                let u: [f64; 4] = std::array::from_fn(|_| u_max * (0.02 + 0.96 * rng.next()));
                let w = u.map(f64::sqrt);
                let request = crate::model::rotor::wrench(&p, w);
                let mix = mixer.mix(request);
                assert!(!mix.saturated(), "{mix:?}");
                for i in 0..4 {
                    assert!(
                        (mix.w[i] - w[i]).abs() < 1e-6 * w[i],
                        "{:?} vs {w:?}",
                        mix.w
                    );
                    let scale = if i == 0 { request[0] } else { 1e-3 };
                    assert!((mix.achieved[i] - request[i]).abs() < 1e-9 * scale.fmax(1.0));
                }
            }
        }
    }

    #[test]
    fn saturated_outputs_are_finite_bounded_and_keep_roll_pitch_signs() {
        let mut rng = Lcg(42);
        for p in vehicles() {
            let mixer = Mixer::new(&p).unwrap();
            let w_max = mixer.w_max();
            let t_max = mixer.max_thrust();
            let plus = p.layout == Layout::Plus && p.effects.motor_imbalance.is_none();
            for n in 0..2000 {
                let big = if n % 2 == 0 { 1.0 } else { 20.0 };
                let r = |rng: &mut Lcg| (2.0 * rng.next() - 1.0) * big;
                let request = [
                    t_max * (1.6 * rng.next() - 0.3) * big.sqrt(),
                    r(&mut rng) * 0.5 * p.mass * p.g * p.arm,
                    r(&mut rng) * 0.5 * p.mass * p.g * p.arm,
                    r(&mut rng) * 0.2 * p.mass * p.g * p.b / p.k,
                ];
                let mix = mixer.mix(request);
                for &w in &mix.w {
                    assert!(
                        w.is_finite() && (0.0..=w_max * (1.0 + 1e-12)).contains(&w),
                        "{mix:?}"
                    );
                }
                let ach = mix.achieved;
                // Roll and pitch keep their signs and their ratio.
                for j in [1, 2] {
                    let want = request[j];
                    assert!(
                        ach[j] * want >= -1e-12,
                        "sign flipped: {request:?} -> {ach:?}"
                    );
                    assert!((ach[j] - mix.rp_scale * want).abs() < 1e-6 * want.abs().fmax(1e-6));
                }
                assert!(
                    ach[3] * request[3] >= -1e-12,
                    "yaw sign flipped: {request:?} -> {ach:?}"
                );
                assert!(ach[0] >= -1e-9);
                if plus {
                    // Ordered: positive roll moment means rotor 2 faster than 4,
                    // positive pitch moment rotor 3 faster than 1.
                    if request[1] > 0.0 {
                        assert!(mix.w[1] >= mix.w[3]);
                    } else if request[1] < 0.0 {
                        assert!(mix.w[1] <= mix.w[3]);
                    }
                    if request[2] > 0.0 {
                        assert!(mix.w[2] >= mix.w[0]);
                    } else if request[2] < 0.0 {
                        assert!(mix.w[2] <= mix.w[0]);
                    }
                }
            }
        }
    }

    #[test]
    fn priorities_roll_pitch_before_thrust_before_yaw() {
        let p = Params::preset("luukkonen-450").unwrap();
        let mixer = Mixer::new(&p).unwrap();
        let hover = p.mass * p.g;
        // A moderate roll moment with zero thrust requested: roll is kept, the
        // thrust is raised to the least that carries it.
        let mix = mixer.mix([0.0, 0.1, 0.0, 0.0]);
        assert_eq!(mix.rp_scale, 1.0);
        assert!(mix.thrust_limited && mix.achieved[0] > 0.0);
        assert!((mix.achieved[1] - 0.1).abs() < 1e-9);
        assert_eq!(mix.w[3], 0.0, "rotor 4 at its lower limit");
        // Hover thrust with a huge yaw request: thrust and roll met, yaw cut.
        let mix = mixer.mix([hover, 0.02, 0.0, 10.0]);
        assert!(mix.yaw_scale < 1.0 && mix.yaw_scale > 0.0);
        assert!((mix.achieved[0] - hover).abs() < 1e-9 && (mix.achieved[1] - 0.02).abs() < 1e-9);
        // Full thrust with a roll request: thrust gives way.
        let mix = mixer.mix([10.0 * hover, 0.05, 0.0, 0.0]);
        assert!(mix.thrust_limited && mix.rp_scale == 1.0);
        assert!(mix.achieved[0] < mixer.max_thrust());
        // Non-finite requests do not propagate.
        let mix = mixer.mix([f64::NAN, f64::INFINITY, 0.0, 0.0]);
        assert!(mix.w.iter().all(|w| w.is_finite()));
    }

    #[test]
    fn without_yaw_moment_coefficient_yaw_is_dropped() {
        let mut p = Params::preset("luukkonen-450").unwrap();
        p.b = 0.0;
        let mixer = Mixer::new(&p).unwrap();
        let mix = mixer.mix([5.0, 0.01, -0.02, 0.3]);
        assert!((mix.achieved[0] - 5.0).abs() < 1e-9);
        assert!((mix.achieved[1] - 0.01).abs() < 1e-9 && (mix.achieved[2] + 0.02).abs() < 1e-9);
        assert!(Mixer::with_limit(&p, 0.0).is_err());
        assert!(Mixer::with_limit(&p, f64::NAN).is_err());
    }
}
