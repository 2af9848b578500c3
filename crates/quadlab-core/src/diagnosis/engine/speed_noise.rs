//! The noise of measured rotor speeds, and the same log with as much noise
//! again (simulation–extrapolation, SIMEX).
//!
//! Where a log measures the rotor speeds (`wm1..wm4`) they drive the model
//! (they are what the rotors did), noise and all: the predicted moments
//! carry 2·k·ω·e of a speed error e, and the prediction error of a perfect
//! model holds the response to it. A law that shrinks the rotors' moments
//! (a shorter arm, more inertia, a gyroscopic coupling) then predicts the
//! held-out windows better than the true model does: for a response scaled
//! by a, E(a) = (a − 1)²·S + a²·N, least at a = S/(S + N) < 1 — the
//! attenuation of errors in variables (Carroll, Ruppert, Stefanski and
//! Crainiceanu, *Measurement Error in Nonlinear Models*, 2nd ed., 2006,
//! ch. 3). Its share of an error is measured by simulation: the errors
//! again with noise of the same σ added to the speeds give
//! E₁ = E₀ + D (D the noise's share, in expectation), so E₀ − (E₁ − E₀)
//! is the error without it (the linear SIMEX extrapolation to no noise,
//! Cook and Stefanski, JASA 89, 1994). The noise's σ per rotor comes from
//! the speeds themselves ([`noise_sigma`], on their new samples only).

use super::{Engine, Errors, Part, Rotors};
use crate::diagnosis::estimate::noise_sigma;
use crate::diagnosis::log::Log;
use crate::model::Params;
use crate::montecarlo::draws;
use rand::Rng;
use std::sync::Arc;

/// How many noisier copies of the speeds the noise's share is averaged
/// over (each a pass over every window).
pub const REPLICATES: u64 = 2;

/// The noise σ of each measured rotor speed (rad/s), on its new samples
/// only; None where the log measures none.
pub fn speed_sigma(log: &Log) -> Option<[f64; 4]> {
    let wm = log.wm.as_ref()?;
    let mut out = [0.0; 4];
    for (r, s) in out.iter_mut().enumerate() {
        let (t, y): (Vec<f64>, Vec<f64>) = (0..wm.len())
            .filter(|&k| is_fresh(log, k, r))
            .map(|k| (log.t[k], wm[k][r]))
            .unzip();
        *s = noise_sigma(&t, &y);
    }
    Some(out)
}

/// Whether row `k` holds a new measurement of rotor `r`'s speed.
fn is_fresh(log: &Log, k: usize, r: usize) -> bool {
    log.wm_fresh.as_ref().is_none_or(|f| f[k][r])
}

/// The measured speeds with noise of σ `sigma` added to each new sample,
/// the additions interpolated between them as the speeds themselves are
/// (and held before the first and after the last).
pub fn noisier_speeds(log: &Log, sigma: [f64; 4], seed: u64) -> Vec<[f64; 4]> {
    let Some(wm) = log.wm.as_ref() else {
        return log.w.clone();
    };
    let mut rng = draws(seed);
    let mut out = wm.clone();
    for (r, &s) in sigma.iter().enumerate() {
        let fresh: Vec<usize> = (0..wm.len()).filter(|&k| is_fresh(log, k, r)).collect();
        let e: Vec<f64> = fresh
            .iter()
            .map(|_| s * rng.sample::<f64, _>(rand_distr::StandardNormal))
            .collect();
        for (k, row) in out.iter_mut().enumerate() {
            row[r] += interpolated(&log.t, &fresh, &e, k);
        }
    }
    out
}

/// The addition at row `k`: `e` at the rows `fresh`, linear between them.
fn interpolated(t: &[f64], fresh: &[usize], e: &[f64], k: usize) -> f64 {
    let i = fresh.partition_point(|&j| j < k);
    match (i.checked_sub(1), fresh.get(i)) {
        (_, Some(&j)) if j == k => e[i],
        (Some(a), Some(&j)) => {
            let ja = fresh[a];
            let u = (t[k] - t[ja]) / (t[j] - t[ja]);
            e[a] + u * (e[i] - e[a])
        }
        (Some(a), None) => e[a],
        (None, Some(_)) => e[i],
        (None, None) => 0.0,
    }
}

impl Engine {
    /// The speeds' noise σ where the log measures them and it is above 0.
    pub fn speed_noise(&self) -> Option<[f64; 4]> {
        self.speed_sigma.filter(|s| s.iter().any(|&v| v > 0.0))
    }

    /// The measured speeds with as much noise again (copy `replicate`);
    /// None where the log measures none or they have no noise.
    pub fn noisier_speeds(&self, replicate: u64) -> Option<Rotors> {
        let sigma = self.speed_noise()?;
        Some(Arc::new(noisier_speeds(&self.log, sigma, replicate)))
    }

    /// The prediction errors of `p` over the windows of `part`, driven by
    /// the rotor speeds `inputs` (which are also the rotors' states).
    pub fn errors_driven_by(&self, p: &Params, part: Part, inputs: &Rotors) -> Errors {
        let spans = self.windows.iter().enumerate();
        let spans = spans.filter(|&(w, _)| self.in_part(w, part));
        self.errors_driven(p, (inputs, Some(inputs.as_slice())), spans)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagnosis::synth::{controlled_flight_log, Noise, SynthOptions};
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    fn log_with_speeds(rel: f64) -> Log {
        let p = Params::preset("luukkonen-450").unwrap();
        let mut o = SynthOptions::new(500.0, 4.0, Noise::MOCAP, 3);
        o.measured_speeds = Some(rel);
        let text = controlled_flight_log(&p, &p, &o).unwrap();
        Log::read(&text, "f.csv", None).unwrap()
    }

    #[test]
    fn the_speeds_noise_is_estimated_near_the_noise_put_in() {
        let log = log_with_speeds(0.01);
        let hover = log.wm.as_ref().unwrap()[0];
        let s = speed_sigma(&log).unwrap();
        for r in 0..4 {
            let rel = s[r] / hover[r];
            assert!((rel / 0.01 - 1.0).abs() < 0.15, "rotor {r}: {rel}");
        }
        assert!(speed_sigma(&log_with_speeds(0.0))
            .unwrap()
            .iter()
            .all(|&v| v < 1e-3));
    }

    #[test]
    fn noisier_speeds_add_noise_of_the_given_sigma_and_nothing_else() {
        let log = log_with_speeds(0.0);
        let sigma = [1.0, 2.0, 3.0, 4.0];
        let a = noisier_speeds(&log, sigma, 7);
        let wm = log.wm.as_ref().unwrap();
        for r in 0..4 {
            let d: Vec<f64> = a.iter().zip(wm).map(|(x, y)| x[r] - y[r]).collect();
            let mean = d.iter().sum::<f64>() / d.len() as f64;
            let sd = (d.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / d.len() as f64).sqrt();
            assert!(
                mean.abs() < 4.0 * sigma[r] / (d.len() as f64).sqrt(),
                "{mean}"
            );
            assert!((sd / sigma[r] - 1.0).abs() < 0.05, "{sd}");
        }
        // The same seed gives the same copy (a replica's job agrees).
        assert_eq!(a, noisier_speeds(&log, sigma, 7));
        assert_ne!(a, noisier_speeds(&log, sigma, 8));
    }

    #[test]
    fn additions_between_new_samples_are_interpolated_as_the_speeds_are() {
        let t = [0.0, 1.0, 2.0, 3.0, 5.0];
        let fresh = [1, 3];
        let e = [2.0, 6.0];
        let at: Vec<f64> = (0..5).map(|k| interpolated(&t, &fresh, &e, k)).collect();
        assert_eq!(at, vec![2.0, 2.0, 4.0, 6.0, 6.0]);
    }
}
