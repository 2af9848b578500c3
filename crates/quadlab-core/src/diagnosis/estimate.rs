//! State estimates from noisy, possibly incomplete, unevenly sampled logs.
//!
//! - Local quadratic least squares around each sample (a Savitzky–Golay
//!   filter that also works on uneven time stamps) gives the smoothed value,
//!   its rate and its curvature.
//! - Velocities absent from the log are the rate of the smoothed positions;
//!   body rates absent are ν = W(η)·η̇ from the smoothed Euler angles, with
//!   W = [[1, 0, −sθ], [0, cφ, cθ·sφ], [0, −sφ, cθ·cφ]] (the VRML paper's eq. (6)).
//! - Noise per channel from the residual of linear interpolation between
//!   neighbours, a robust (median) estimate.
//! - Only new measurements count (FORMATS §3.3; see
//!   [`Log::fresh`](super::log::Log::fresh)): the fits and the noise use the
//!   rows where a channel was measured and did not merely repeat, and the
//!   smoothed values at the other rows come from the fit around them. A
//!   stale repeat would otherwise pull the noise estimate to zero (the
//!   interpolation residual of a repeated sample between two equal ones is
//!   0) and the smoothing toward a staircase.
//! - A quantised channel (every value a whole multiple of a step q, such as
//!   motion capture written in whole millimetres) has a noise of at least
//!   q/√12, the rounding error's standard deviation: the estimate is floored
//!   there, since a slow motion in steps of q leaves most interpolation
//!   residuals at exactly 0.
//! - Rotor speeds under `motor_lag` from the commands alone: with the command
//!   held over [t_j, t_j+1], ω_j+1 = c_j + (ω_j − c_j)·exp(−Δt/τ) exactly.

mod derivation;
mod local_poly;

use super::log::Log;
use crate::effects::input_delay::Cursor;
use crate::num::MinMax;
pub use derivation::Derivation;
use glam::DVec3;
use local_poly::local_poly;
pub use local_poly::{local_cubic, local_poly_at, local_quadratic};

/// The quantisation step of `y`, or 0 when its values are not whole
/// multiples of one step. The step is the smallest gap between its distinct
/// values (sorted); `y` is quantised when at least 90 % of those gaps are
/// whole multiples of it (to 5 % of a step): a continuous signal's smallest
/// gap is a chance value of which the others are not multiples.
pub fn quantum(y: &[f64]) -> f64 {
    let mut v: Vec<f64> = y.iter().copied().filter(|x| x.is_finite()).collect();
    v.sort_by(f64::total_cmp);
    v.dedup();
    let d: Vec<f64> = v.windows(2).map(|w| w[1] - w[0]).collect();
    if d.len() < 10 {
        return 0.0;
    }
    let scale = v.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    let q = d.iter().cloned().fold(f64::INFINITY, f64::min);
    if !(q > 1e-12 * scale.max(1e-300)) {
        return 0.0;
    }
    let whole = d
        .iter()
        .filter(|&&g| {
            let k = g / q;
            (k - k.round()).abs() < 0.05
        })
        .count();
    if whole as f64 >= 0.9 * d.len() as f64 {
        q
    } else {
        0.0
    }
}

/// Robust noise standard deviation of a sampled signal.
pub fn noise_sigma(t: &[f64], y: &[f64]) -> f64 {
    let n = t.len();
    if n < 5 {
        return 0.0;
    }
    let mut r2: Vec<f64> = Vec::with_capacity(n - 2);
    for i in 1..n - 1 {
        let span = t[i + 1] - t[i - 1];
        if span <= 0.0 {
            continue;
        }
        let a = (t[i + 1] - t[i]) / span;
        let b = (t[i] - t[i - 1]) / span;
        let res = y[i] - (a * y[i - 1] + b * y[i + 1]);
        r2.push(res * res / (1.0 + a * a + b * b));
    }
    if r2.is_empty() {
        return 0.0;
    }
    let mid = r2.len() / 2;
    let (_, med, _) = r2.select_nth_unstable_by(mid, f64::total_cmp);
    // The median of χ²₁ is 0.4549.
    (*med / 0.4549).sqrt()
}

/// Smoothed states and their derivatives at every sample.
#[derive(Clone, Debug)]
pub struct Series {
    pub p: Vec<DVec3>,
    /// Inertial velocity.
    pub v: Vec<DVec3>,
    /// roll, pitch, yaw
    pub eta: Vec<DVec3>,
    /// Body rates.
    pub nu: Vec<DVec3>,
    /// Inertial acceleration estimate.
    pub acc: Vec<DVec3>,
    /// Body angular acceleration estimate.
    pub alpha: Vec<DVec3>,
    /// Which of the 12 channels have an estimate (measured or derived).
    pub known: [bool; 12],
    /// Noise σ per measured channel (0 where not measured).
    pub sigma: [f64; 12],
    /// How `acc` (of the vertical axis) and `alpha` were estimated, where
    /// they were: the filter the model's accelerations pass through too.
    pub acc_by: Option<Derivation>,
    pub alpha_by: Option<Derivation>,
}

/// The new measurements of channel `c`: (times, values), or None when every
/// row is one (then the log's own series serve).
fn fresh_samples(log: &Log, c: usize) -> Option<(Vec<f64>, Vec<f64>)> {
    let y = log.meas[c].as_ref()?;
    let f = log.fresh[c].as_ref()?;
    if f.iter().all(|&b| b) {
        return None;
    }
    let idx = (0..y.len()).filter(|&i| f[i]);
    Some((
        idx.clone().map(|i| log.t[i]).collect(),
        idx.map(|i| y[i]).collect(),
    ))
}

/// A local polynomial fit of channel `c` on its new measurements,
/// evaluated at every row.
fn fit_fresh(
    log: &Log,
    c: usize,
    half: f64,
    min_side: usize,
    cubic: bool,
) -> Option<Vec<[f64; 3]>> {
    let y = log.meas[c].as_ref()?;
    Some(match fresh_samples(log, c) {
        None => local_poly(&log.t, y, half, min_side, cubic),
        Some((tf, yf)) => local_poly_at(&tf, &yf, Some(&log.t), half, min_side, cubic),
    })
}

fn channel_fit(log: &Log, c: usize, half: f64) -> Option<Vec<[f64; 3]>> {
    fit_fresh(log, c, half, 2, false)
}

/// The noise σ of channel `c`: on its new measurements only, and at least
/// the rounding error q/√12 of a quantised channel (see the module notes).
pub fn channel_sigma(log: &Log, c: usize) -> f64 {
    let Some(y) = log.meas[c].as_ref() else {
        return 0.0;
    };
    let (s, q) = match fresh_samples(log, c) {
        None => (noise_sigma(&log.t, y), quantum(y)),
        Some((tf, yf)) => (noise_sigma(&tf, &yf), quantum(&yf)),
    };
    s.fmax(q / 12f64.sqrt())
}

/// Body rates from Euler angles and their rates.
pub fn rates_from_euler(eta: DVec3, eta_dot: DVec3) -> DVec3 {
    let (sf, cf) = eta.x.sin_cos();
    let (st, ct) = eta.y.sin_cos();
    DVec3::new(
        eta_dot.x - st * eta_dot.z,
        cf * eta_dot.y + ct * sf * eta_dot.z,
        -sf * eta_dot.y + ct * cf * eta_dot.z,
    )
}

/// The half-width (s) of the local fits that smooth the measured state, for
/// samples `dt` apart: three samples a side, at least 20 ms.
pub fn state_half(dt: f64) -> f64 {
    (3.0 * dt).fmax(0.02)
}

impl Series {
    /// Estimate every state the log allows.
    pub fn estimate(log: &Log) -> Series {
        let n = log.len();
        let dt = log.median_dt().fmax(1e-6);
        let half = state_half(dt);
        let half_d = (5.0 * dt).fmax(0.05);
        let channels: Vec<usize> = (0..12).collect();
        let sigmas = crate::par::map(&channels, |&c| channel_sigma(log, c));
        let sigma: [f64; 12] = std::array::from_fn(|c| sigmas[c]);
        let mut known = [false; 12];
        // The 24 smoothing fits are independent: spread them over the cores.
        let jobs: Vec<(usize, f64)> = (0..12)
            .map(|c| (c, half))
            .chain((0..12).map(|c| (c, half_d)))
            .collect();
        let mut all = crate::par::map(&jobs, |&(c, h)| channel_fit(log, c, h));
        let fits_d = all.split_off(12);
        let fits = all;
        let get =
            |f: &Option<Vec<[f64; 3]>>, i: usize, k: usize| f.as_ref().map_or(0.0, |v| v[i][k]);
        // Velocities not logged: the slope of a local cubic over ±0.15 s
        // (at least 6 samples a side) of the positions (see local_cubic).
        let half_v = (6.0 * dt).fmax(0.15);
        let vel_from_pos: Vec<Option<Vec<[f64; 3]>>> = (0..3)
            .map(|ax| match (&log.meas[3 + ax], &log.meas[ax]) {
                (None, Some(_)) => fit_fresh(log, ax, half_v, 6, true),
                _ => None,
            })
            .collect();
        let mut p = vec![DVec3::ZERO; n];
        let mut v = vec![DVec3::ZERO; n];
        let mut acc = vec![DVec3::ZERO; n];
        let mut acc_by = None;
        for ax in 0..3 {
            let pc = ax;
            let vc = 3 + ax;
            known[pc] = fits[pc].is_some();
            known[vc] = fits[vc].is_some() || fits[pc].is_some();
            for i in 0..n {
                p[i][ax] = get(&fits[pc], i, 0);
                if fits[vc].is_some() {
                    v[i][ax] = get(&fits[vc], i, 0);
                    acc[i][ax] = get(&fits_d[vc], i, 1);
                } else if let Some(fv) = &vel_from_pos[ax] {
                    v[i][ax] = fv[i][1];
                    acc[i][ax] = get(&fits_d[pc], i, 2);
                }
            }
            if ax == 2 || acc_by.is_none() {
                if fits[vc].is_some() {
                    acc_by = Some(Derivation::SlopeOfRate(half_d));
                } else if vel_from_pos[ax].is_some() {
                    acc_by = Some(Derivation::CurvatureOfValue(half_d));
                }
            }
        }
        let rates_logged = (9..12).any(|c| fits[c].is_some());
        // Rates not logged: the angles' slopes from a local cubic over
        // ±0.1 s (at least 6 samples a side; see local_cubic).
        let half_r = (6.0 * dt).fmax(0.1);
        let mut eta = vec![DVec3::ZERO; n];
        let mut eta_dot = vec![DVec3::ZERO; n];
        for ax in 0..3 {
            let c = 6 + ax;
            known[c] = fits[c].is_some();
            let slope = match &log.meas[c] {
                Some(_) if !rates_logged => fit_fresh(log, c, half_r, 6, true),
                _ => None,
            };
            for i in 0..n {
                eta[i][ax] = get(&fits[c], i, 0);
                eta_dot[i][ax] = match &slope {
                    Some(f) => f[i][1],
                    None => get(&fits[c], i, 1),
                };
            }
        }
        let mut nu = vec![DVec3::ZERO; n];
        let mut alpha = vec![DVec3::ZERO; n];
        let mut alpha_by = None;
        if rates_logged {
            alpha_by = Some(Derivation::SlopeOfRate(half_d));
            for ax in 0..3 {
                let c = 9 + ax;
                known[c] = fits[c].is_some();
                for i in 0..n {
                    nu[i][ax] = get(&fits[c], i, 0);
                    alpha[i][ax] = get(&fits_d[c], i, 1);
                }
            }
        } else if (6..9).any(|c| fits[c].is_some()) {
            alpha_by = Some(Derivation::SlopeOfCubicSlope { half_r, half_d });
            for i in 0..n {
                nu[i] = rates_from_euler(eta[i], eta_dot[i]);
            }
            for ax in 0..3 {
                known[9 + ax] = known[6 + ax] || (6..9).any(|c| fits[c].is_some());
                let y: Vec<f64> = nu.iter().map(|x| x[ax]).collect();
                let d = local_quadratic(&log.t, &y, half_d, 2);
                for i in 0..n {
                    alpha[i][ax] = d[i][1];
                }
            }
        }
        // On a rig, what the rig holds is known to be zero.
        let rig = log.rig;
        if !rig.translates() {
            for c in 3..6 {
                known[c] = true;
            }
            for i in 0..n {
                v[i] = DVec3::ZERO;
                acc[i] = DVec3::ZERO;
            }
        }
        let free = rig.free_rates();
        for ax in 0..3 {
            if !free[ax] {
                known[6 + ax] = true;
                known[9 + ax] = true;
                for i in 0..n {
                    eta[i][ax] = 0.0;
                    nu[i][ax] = 0.0;
                    alpha[i][ax] = 0.0;
                }
            }
        }
        Series {
            p,
            v,
            eta,
            nu,
            acc,
            alpha,
            known,
            sigma,
            acc_by,
            alpha_by,
        }
    }
}

/// Rotor speeds through a first-order lag of time constant `tau` driven by
/// the logged commands (held, and acting `delay` after their rows with
/// `input_delay`), starting equal to the first command; without a lag, the
/// command acting at each sample.
pub fn lagged_rotors(t: &[f64], cmd: &[[f64; 4]], tau: Option<f64>, delay: f64) -> Vec<[f64; 4]> {
    let Some(&first) = cmd.first() else {
        return Vec::new();
    };
    let Some(tau) = tau else {
        if delay <= 0.0 {
            return cmd.to_vec();
        }
        // The command acting at each sample: the last row given `delay`
        // before it.
        let mut cursor = Cursor::default();
        return t
            .iter()
            .map(|&tk| cmd[cursor.acting(t, delay, tk)])
            .collect();
    };
    let mut out = Vec::with_capacity(cmd.len());
    let mut w = first;
    out.push(w);
    if delay <= 0.0 {
        // One piece per interval: the row's own command.
        let mut decay = Decay::new(tau);
        for j in 1..cmd.len() {
            if t[j] > t[j - 1] {
                let e = decay.over(t[j] - t[j - 1]);
                for i in 0..4 {
                    w[i] = cmd[j - 1][i] + (w[i] - cmd[j - 1][i]) * e;
                }
            }
            out.push(w);
        }
        return out;
    }
    let mut cursor = Cursor::default();
    let mut decay = Decay::new(tau);
    for j in 1..cmd.len() {
        // The exact response of the lag over each piece of the interval
        // with one command acting.
        cursor.pieces(t, delay, t[j - 1], t[j], |a, b, jj| {
            let e = decay.over(b - a);
            for i in 0..4 {
                w[i] = cmd[jj][i] + (w[i] - cmd[jj][i]) * e;
            }
        });
        out.push(w);
    }
    out
}

/// exp(−Δt/τ), remembered for the last Δt: an evenly sampled log asks for
/// the same few steps again and again (the same value, bit for bit).
struct Decay {
    tau: f64,
    last: (f64, f64),
}

impl Decay {
    fn new(tau: f64) -> Self {
        Decay {
            tau,
            last: (f64::NAN, f64::NAN),
        }
    }

    fn over(&mut self, dt: f64) -> f64 {
        if dt.to_bits() != self.last.0.to_bits() {
            self.last = (dt, (-dt / self.tau).exp());
        }
        self.last.1
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn quadratics_are_recovered_exactly_on_uneven_samples() {
        let t: Vec<f64> = (0..60)
            .map(|i| i as f64 * 0.01 + 0.003 * ((i * 7) % 3) as f64)
            .collect();
        let y: Vec<f64> = t.iter().map(|&t| 1.0 + 2.0 * t - 3.0 * t * t).collect();
        let f = local_quadratic(&t, &y, 0.05, 2);
        for (i, &ti) in t.iter().enumerate() {
            assert!((f[i][0] - y[i]).abs() < 1e-9);
            assert!((f[i][1] - (2.0 - 6.0 * ti)).abs() < 1e-7);
            assert!((f[i][2] + 6.0).abs() < 1e-5);
        }
    }

    #[test]
    fn cubics_are_recovered_exactly_and_their_slope_beats_the_quadratics_noise() {
        let t: Vec<f64> = (0..200)
            .map(|i| i as f64 * 0.01 + 0.003 * ((i * 7) % 3) as f64)
            .collect();
        let y: Vec<f64> = t
            .iter()
            .map(|&t| 1.0 + 2.0 * t - 3.0 * t * t + 4.0 * t * t * t)
            .collect();
        let f = local_cubic(&t, &y, 0.15, 6);
        for (i, &ti) in t.iter().enumerate() {
            assert!((f[i][0] - y[i]).abs() < 1e-9);
            assert!((f[i][1] - (2.0 - 6.0 * ti + 12.0 * ti * ti)).abs() < 1e-6);
        }
        // White noise of 2 mm on a line at 100 Hz: the least-squares slope's
        // scatter is ~10 mm/s for a cubic over ±0.15 s, ~57 mm/s for a
        // quadratic over ±0.03 s (which takes ±2 samples here: the third is
        // a rounding beyond 0.03 s).
        use rand::SeedableRng;
        use rand_distr::{Distribution, Normal};
        let mut rng = rand::rngs::StdRng::seed_from_u64(3);
        let noise = Normal::new(0.0, 2e-3).unwrap();
        let t: Vec<f64> = (0..2000).map(|i| i as f64 * 0.01).collect();
        let y: Vec<f64> = t
            .iter()
            .map(|&t| 0.5 * t + noise.sample(&mut rng))
            .collect();
        let sd = |f: &[[f64; 3]]| {
            let e: Vec<f64> = f[50..1950].iter().map(|v| v[1] - 0.5).collect();
            (e.iter().map(|x| x * x).sum::<f64>() / e.len() as f64).sqrt()
        };
        let (cubic, quad) = (
            sd(&local_cubic(&t, &y, 0.15, 6)),
            sd(&local_quadratic(&t, &y, 0.03, 2)),
        );
        assert!((0.008..0.012).contains(&cubic), "{cubic}");
        assert!((0.045..0.07).contains(&quad), "{quad}");
    }

    #[test]
    fn noise_estimate_is_close_for_white_noise_on_a_smooth_signal() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand::rngs::StdRng::seed_from_u64(7);
        let t: Vec<f64> = (0..5000).map(|i| i as f64 * 0.004).collect();
        let sigma = 0.01;
        let y: Vec<f64> = t
            .iter()
            .map(|&t| (2.0 * t).sin() + sigma * rng.sample::<f64, _>(rand_distr::StandardNormal))
            .collect();
        let s = noise_sigma(&t, &y);
        assert!((s - sigma).abs() < 0.1 * sigma, "{s}");
    }

    #[test]
    fn a_quantised_channel_is_recognised_with_its_step() {
        let y: Vec<f64> = (0..100)
            .map(|i| ((i * 7 % 23) as f64) * 0.001 + 0.4)
            .collect();
        assert!((quantum(&y) - 0.001).abs() < 1e-9, "{}", quantum(&y));
        let smooth: Vec<f64> = (0..100).map(|i| (0.1 * i as f64).sin()).collect();
        assert_eq!(quantum(&smooth), 0.0);
    }

    #[test]
    fn noise_of_a_millimetre_quantised_repeated_channel_is_not_at_its_floor() {
        // A slow hover in z with 0.3 mm of noise, logged in whole millimetres
        // at 100 Hz: most rows repeat the row before.
        use rand::{Rng, SeedableRng};
        let mut rng = rand::rngs::StdRng::seed_from_u64(11);
        let mut text = String::from("t,w1,w2,w3,w4,z\n");
        for i in 0..3000 {
            let t = i as f64 * 0.01;
            let z = 0.5
                + 0.01 * (0.5 * t).sin()
                + 3e-4 * rng.sample::<f64, _>(rand_distr::StandardNormal);
            text.push_str(&format!("{t},1,1,1,1,{:.3}\n", z));
        }
        let log = Log::read(&text, "q.csv", None).unwrap();
        let fresh = log.fresh[2].as_ref().unwrap();
        assert!(
            fresh.iter().filter(|&&f| !f).count() > 500,
            "repeats marked"
        );
        let raw = noise_sigma(&log.t, log.meas[2].as_ref().unwrap());
        let s = channel_sigma(&log, 2);
        assert!(s >= 1e-3 / 12f64.sqrt() - 1e-12, "{s} (raw {raw})");
        assert!(s < 1.5e-3, "{s}");
    }

    #[test]
    fn smoothing_on_new_measurements_follows_the_signal_through_repeats() {
        // Rows 50..60 repeat row 49 (a dropped packet): the smoothed value
        // there follows the line, not the staircase.
        let mut text = String::from("t,w1,w2,w3,w4,x,y,z\n");
        for i in 0..200 {
            let k = if (50..60).contains(&i) { 49 } else { i };
            let t = i as f64 * 0.01;
            let v = k as f64 * 0.01;
            text.push_str(&format!("{t},1,1,1,1,{v},{},{}\n", 2.0 * v, -v));
        }
        let log = Log::read(&text, "r.csv", None).unwrap();
        let s = Series::estimate(&log);
        for i in 45..65 {
            let t = i as f64 * 0.01;
            assert!((s.p[i].x - t).abs() < 1e-9, "{i}: {}", s.p[i].x);
            assert!((s.v[i].x - 1.0).abs() < 1e-6, "{i}: {}", s.v[i].x);
        }
    }

    #[test]
    fn lag_filter_matches_the_first_order_step() {
        let t: Vec<f64> = (0..101).map(|i| i as f64 * 0.001).collect();
        let cmd: Vec<[f64; 4]> = (0..101)
            .map(|i| if i == 0 { [0.0; 4] } else { [1.0; 4] })
            .collect();
        let w = lagged_rotors(&t, &cmd, Some(0.05), 0.0);
        // The step starts after the first interval (zero-order hold of row 0).
        let expect = 1.0 - (-(0.1 - 0.001) / 0.05f64).exp();
        assert!((w[100][0] - expect).abs() < 1e-12);
    }
}
