//! How the log's accelerations were estimated, as a filter the model's
//! accelerations can be passed through too (consistent filtering).
//!
//! The measured accelerations are local-polynomial derivatives of smoothed
//! positions, velocities, angles or rates: each is a fixed linear
//! combination of the samples, so what it returns for a true acceleration
//! a(t) is a smoothed a — K∗a, with K the filter's kernel over ±0.05–0.1 s.
//! An equation error that compares K∗a_true with the model's unsmoothed
//! a_model(t) is biased wherever the input moves faster than K passes: a
//! vehicle whose attitude loop answers noise in tens of milliseconds has
//! rotor-speed differences, and so moments, that the smoothed angular
//! accelerations mostly do not show, and a fit of the moments' gain (k,
//! the inertia) comes out far off (k at 57 % of its value on a room tour
//! with 4 mrad of angle noise). Passing the model's fast inputs through the
//! same K removes that bias; this is the consistent filtering of
//! equation-error identification (Ljung, *System Identification*, 2nd ed.,
//! §7.3, prefiltering: the same filter on both sides of the equation).
//!
//! K∗a is computed the way the measurement computed it: a is integrated
//! once (a rate) or twice (a value) and the same local fits are taken of
//! the integral. The fits reproduce polynomials exactly, so the integration
//! constants do not matter, and the mean is taken out before integrating
//! and put back after, so that the integrals stay small.

use super::local_poly::{local_cubic, local_quadratic};

/// The estimator of an acceleration channel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Derivation {
    /// The slope of a local quadratic over ±half (s) of a measured rate
    /// (velocity or body rate).
    SlopeOfRate(f64),
    /// The second derivative of a local quadratic over ±half of a measured
    /// value (position).
    CurvatureOfValue(f64),
    /// The slope of a local quadratic over ±half_d of the slope of a local
    /// cubic over ±half_r of a measured value (angles, no rates logged).
    SlopeOfCubicSlope { half_r: f64, half_d: f64 },
}

impl Derivation {
    /// How far apart (s) two samples can be and still share data in their
    /// estimates: the full width of the estimator's kernel.
    pub fn span(self) -> f64 {
        match self {
            Derivation::SlopeOfRate(h) | Derivation::CurvatureOfValue(h) => 2.0 * h,
            Derivation::SlopeOfCubicSlope { half_r, half_d } => 2.0 * (half_r + half_d),
        }
    }

    /// What this estimator returns for the true signal `a` sampled at `t`:
    /// the smoothed `a`.
    pub fn apply(self, t: &[f64], a: &[f64]) -> Vec<f64> {
        let n = a.len();
        if n < 5 || t.len() != n {
            return a.to_vec();
        }
        let mean = a.iter().sum::<f64>() / n as f64;
        let once = integrate(t, a.iter().map(|v| v - mean));
        let column = |fits: Vec<[f64; 3]>, j: usize| -> Vec<f64> {
            fits.iter().map(|r| r[j] + mean).collect()
        };
        match self {
            Derivation::SlopeOfRate(h) => column(local_quadratic(t, &once, h, 2), 1),
            Derivation::CurvatureOfValue(h) => {
                let twice = integrate(t, once.iter().copied());
                column(local_quadratic(t, &twice, h, 2), 2)
            }
            Derivation::SlopeOfCubicSlope { half_r, half_d } => {
                let twice = integrate(t, once.iter().copied());
                let rate: Vec<f64> = local_cubic(t, &twice, half_r, 6)
                    .iter()
                    .map(|r| r[1])
                    .collect();
                column(local_quadratic(t, &rate, half_d, 2), 1)
            }
        }
    }
}

/// The running integral of `a` over `t` (trapezoids), 0 at the first sample.
fn integrate(t: &[f64], a: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut out = Vec::with_capacity(t.len());
    let mut sum = 0.0;
    let mut prev: Option<(f64, f64)> = None;
    for (&tk, ak) in t.iter().zip(a) {
        if let Some((tp, ap)) = prev {
            sum += 0.5 * (ak + ap) * (tk - tp);
        }
        out.push(sum);
        prev = Some((tk, ak));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(n: usize, dt: f64) -> Vec<f64> {
        (0..n).map(|i| i as f64 * dt).collect()
    }

    #[test]
    fn a_slow_acceleration_passes_every_estimator_unchanged() {
        // A ramp: its integrals are polynomials of degree 2 and 3, which a
        // local quadratic or cubic reproduces (a quadratic's curvature of
        // a cubic exactly on a symmetric window; a window one sample
        // lopsided, as time stamps' rounding makes some, biases it by
        // a'·Δt/2 = 5e-4 here).
        let t = grid(400, 0.002);
        let a: Vec<f64> = t.iter().map(|&s| 1.0 + 0.5 * s).collect();
        for d in [
            Derivation::SlopeOfRate(0.05),
            Derivation::CurvatureOfValue(0.05),
            Derivation::SlopeOfCubicSlope {
                half_r: 0.1,
                half_d: 0.05,
            },
        ] {
            let f = d.apply(&t, &a);
            for i in 100..300 {
                assert!(
                    (f[i] - a[i]).abs() < 1e-3,
                    "{d:?} at {i}: {} vs {}",
                    f[i],
                    a[i]
                );
            }
        }
    }

    #[test]
    fn a_fast_alternation_is_smoothed_away_as_the_measurement_smooths_it() {
        // ±1 at every other sample (250 Hz at 500 Hz): the mean survives,
        // the alternation is far above what ±0.05 s passes.
        let t = grid(500, 0.002);
        let a: Vec<f64> = (0..500)
            .map(|i| 2.0 + if i % 2 == 0 { 1.0 } else { -1.0 })
            .collect();
        let f = Derivation::SlopeOfRate(0.05).apply(&t, &a);
        for v in &f[100..400] {
            assert!((v - 2.0).abs() < 0.05, "{v}");
        }
    }

    #[test]
    fn a_sine_keeps_the_gain_of_a_least_squares_slope_over_its_window() {
        // The least-squares slope over ±h of the integral of cos(ωt) is
        // cos(ωt)·3(sin x − x·cos x)/x³ with x = ωh (the slope is
        // ∫s·y ds / ∫s² ds): 3/π² = 0.304 for a 10 Hz sine over ±0.05 s.
        let t = grid(1000, 0.002);
        let gain_at = |hz: f64| {
            let w = 2.0 * std::f64::consts::PI * hz;
            let a: Vec<f64> = t.iter().map(|&s| (w * s).cos()).collect();
            let f = Derivation::SlopeOfRate(0.05).apply(&t, &a);
            let rms = |x: &[f64]| x[200..800].iter().map(|v| v * v).sum::<f64>().sqrt();
            (rms(&f) / rms(&a), w * 0.05)
        };
        for hz in [1.0, 4.0, 10.0] {
            let (g, x) = gain_at(hz);
            let want = 3.0 * (x.sin() - x * x.cos()) / x.powi(3);
            assert!(
                (g - want).abs() < 0.03,
                "{hz} Hz: gain {g}, analytic {want}"
            );
        }
    }
}
