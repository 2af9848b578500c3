//! A cause whose gain is the noise of the measured rotor speeds.
//!
//! Where the log's measured speeds drive the model, their noise drives its
//! predictions too, and a law that shrinks the rotors' moments — a shorter
//! arm, more inertia, a gyroscopic coupling — predicts the held-out
//! windows better than the true model by answering less to that noise
//! (errors in variables: see `engine/speed_noise.rs`). Such a cause is
//! significant on the held-out errors and yet no property of the vehicle.
//! So each significant candidate of a round is judged again with the
//! noise's share taken out, by simulation–extrapolation (SIMEX). Its value
//! is fitted again with as much noise added to the speeds, θ₁, and
//! extrapolated back to no noise, 2·θ₀ − θ₁ (the attenuation grows with
//! the noise). Its errors and the current model's are taken per window as
//! E₀ − (E₁ − E₀), where E₁ are the errors with as much noise again
//! (averaged over [`REPLICATES`] copies, the same copies for the model
//! with the candidate and without it). It stays a cause where what it
//! improves there is positive window after window: a paired t of the
//! improvements of at least [`TIE_T`], the test parsimony tells causes
//! apart by. A cause of the vehicle keeps its improvement, which less
//! noise now hides; one whose gain was the noise loses it, and is marked
//! `input_noise`, never the verdict.

use super::fitting::fold_mean;
use super::parsimony::TIE_T;
use super::Job;
use crate::diagnosis::candidates::Candidate;
use crate::diagnosis::engine::speed_noise::REPLICATES;
use crate::diagnosis::engine::Rotors;
use crate::diagnosis::report::{fmt_params, CandidateResult};
use crate::diagnosis::stats::t_of_mean;
use crate::model::Params;
use crate::num::MinMax;
use crate::par;

impl Job {
    /// Mark the round's significant candidates whose gain is the noise of
    /// the measured rotor speeds, with the reason in `dropped`.
    pub(super) fn mark_input_noise(&mut self, refined: usize) {
        self.noise_free_values.clear();
        let Some(sigma) = self.eng.speed_noise() else {
            return;
        };
        let due: Vec<usize> = (0..self.round.len())
            .filter(|&i| self.significant(&self.round[i]))
            .collect();
        let noisier: Vec<Rotors> = (0..REPLICATES)
            .filter_map(|rep| self.eng.noisier_speeds(rep))
            .collect();
        if due.is_empty() || noisier.is_empty() {
            return;
        }
        let raw = self.current_cv.by_window();
        let simex = self.simex_values(&due, refined, &noisier[0]);
        // The current model's noise-free errors (None) and each
        // candidate's at its SIMEX values are independent: one a core.
        let tasks: Vec<Option<usize>> = std::iter::once(None)
            .chain((0..due.len()).map(Some))
            .collect();
        let mut judged = par::map(&tasks, |task| match *task {
            None => self.noise_free(None, &raw, &noisier),
            Some(j) => {
                let cand = (&self.round[due[j]].cand, &simex[j][..]);
                let raw_after = self.cv_errors(Some(cand)).by_window();
                self.noise_free(Some(cand), &raw_after, &noisier)
            }
        })
        .into_iter();
        let before = judged.next().unwrap_or_default();
        let share = 1.0 - sum(&before) / sum(&raw).max(f64::MIN_POSITIVE);
        for ((i, thetas), after) in due.into_iter().zip(simex).zip(judged) {
            let cand = self.round[i].cand.clone();
            let t = improvement_t(&before, &after);
            if t >= TIE_T {
                self.noise_free_values.push((cand.label(), thetas));
                continue;
            }
            let r = &mut self.round[i];
            r.input_noise = true;
            let why = format!(
                "its gain is the noise of the measured rotor speeds (σ ≈ {:.2}, {:.2}, {:.2}, {:.2} rad/s, from the speeds themselves), to which it answers less than the model does: fitted again with as much noise added and extrapolated back to none (SIMEX: {}), and scored with that noise's share of the errors taken out ({:.0} % of the model's), what it improves window by window has a paired t of {t:.2}, where {TIE_T} is needed",
                sigma[0],
                sigma[1],
                sigma[2],
                sigma[3],
                fmt_params(&cand.params_json(&fold_mean(&thetas, cand.spec.free.len()))),
                100.0 * share,
            );
            let label = r.label.clone();
            self.dropped.retain(|(n, _)| *n != label);
            self.dropped.push((label, why));
        }
    }

    /// The cause `b`, chosen, at its values corrected for the noise of the
    /// measured speeds where they were ([`Job::mark_input_noise`]), scored
    /// there: the model goes on from the vehicle's values, not from fits
    /// the noise shrank. Where the correction ends at a bound of the
    /// plausible range or within the spread, `b` as fitted.
    pub(super) fn at_noise_free_values(&self, b: CandidateResult) -> CandidateResult {
        let Some((_, thetas)) = self.noise_free_values.iter().find(|(l, _)| *l == b.label) else {
            return b;
        };
        self.rescored_where_plausible(b, thetas.clone())
    }

    /// A candidate fitted where noisy measured speeds drive the model, at
    /// its SIMEX values and scored there (a pair of weak rotors weighed
    /// against causes taken at theirs); `r` itself elsewhere.
    pub(super) fn noise_free_result(&self, r: CandidateResult) -> CandidateResult {
        let Some(noisier) = self.eng.noisier_speeds(0) else {
            return r;
        };
        let thetas = self.simex_of(&r, true, &noisier);
        self.rescored_where_plausible(r, thetas)
    }

    /// `r` scored at the corrected values `thetas`, unless there it ends at
    /// a bound of its plausible range or within its spread: then `r`.
    fn rescored_where_plausible(
        &self,
        r: CandidateResult,
        thetas: Vec<Vec<f64>>,
    ) -> CandidateResult {
        let c = self.score(&r.cand, thetas);
        if c.at_bound || c.within_spread {
            r
        } else {
            c
        }
    }

    /// The SIMEX values of the round's candidates `due`, per fold: refitted
    /// by prediction error with the speeds `noisier` (as much noise again)
    /// from their fit θ₀ to θ₁, then extrapolated back to no noise along the
    /// line through the two, 2·θ₀ − θ₁, kept within the candidate's bounds.
    /// A candidate's values from the equation error alone (beyond the
    /// `refined` first of the round) are refined by prediction error first,
    /// as θ₁ is. Every fold of every candidate at once on the machine's
    /// cores.
    fn simex_values(&self, due: &[usize], refined: usize, noisier: &Rotors) -> Vec<Vec<Vec<f64>>> {
        let folds = self.eng.folds;
        let tasks: Vec<(usize, usize)> = due
            .iter()
            .flat_map(|&i| (0..folds).map(move |f| (i, f)))
            .collect();
        let mut fits = par::map(&tasks, |&(i, f)| {
            self.simex_fold(&self.round[i], i < refined, noisier, f)
        })
        .into_iter();
        due.iter()
            .map(|_| fits.by_ref().take(folds).collect())
            .collect()
    }

    /// The SIMEX values of `r` per fold ([`Job::simex_values`]); its own
    /// refined first unless `refined`.
    fn simex_of(&self, r: &CandidateResult, refined: bool, noisier: &Rotors) -> Vec<Vec<f64>> {
        let folds: Vec<usize> = (0..self.eng.folds).collect();
        par::map(&folds, |&f| self.simex_fold(r, refined, noisier, f))
    }

    /// The SIMEX value of `r` on fold `f` ([`Job::simex_values`]).
    fn simex_fold(
        &self,
        r: &CandidateResult,
        refined: bool,
        noisier: &Rotors,
        f: usize,
    ) -> Vec<f64> {
        let th0 = if refined {
            r.thetas[f].clone()
        } else {
            self.refine_fold_from(&r.cand, &r.thetas[f], f)
        };
        let th1 = self.refine_fold_driven(&r.cand, &th0, f, Some(noisier));
        extrapolated(&r.cand, &th0, &th1)
    }

    /// A chosen cause's values `fit` (on top of `base`, fitted to every
    /// window) corrected for the noise of the measured rotor speeds that
    /// drive the model: fitted again with as much noise added and
    /// extrapolated back to none (SIMEX, as [`Job::simex_values`]); `fit`
    /// itself where the log measures no noisy speeds.
    pub(super) fn noise_corrected(&self, cand: &Candidate, base: &Params, fit: &[f64]) -> Vec<f64> {
        let Some(noisier) = self.eng.noisier_speeds(0) else {
            return fit.to_vec();
        };
        let th1 = self.fit_all_driven(cand, base, fit, Some(&noisier));
        extrapolated(cand, fit, &th1)
    }

    /// The held-out errors per window of the current model (with `cand` at
    /// its values per fold), whose errors with the log's speeds are `raw`,
    /// with the noise's share taken out: raw − (noisier − raw), averaged
    /// over the copies `noisier`.
    fn noise_free(
        &self,
        cand: Option<(&Candidate, &[Vec<f64>])>,
        raw: &[f64],
        noisier: &[Rotors],
    ) -> Vec<f64> {
        let mut share = vec![0.0; raw.len()];
        let copies = noisier.len() as f64;
        for w in noisier {
            let e = self.cv_errors_driven(cand, Some(w));
            for &(k, v) in &e.per_window {
                share[k] += (v - raw[k]) / copies;
            }
        }
        raw.iter().zip(share).map(|(&r, s)| r - s).collect()
    }
}

/// The linear SIMEX extrapolation to no noise from `th0` (the speeds as
/// logged) and `th1` (with as much noise again), 2·θ₀ − θ₁, kept within the
/// candidate's bounds.
fn extrapolated(cand: &Candidate, th0: &[f64], th1: &[f64]) -> Vec<f64> {
    let (lo, hi) = (cand.lower(), cand.upper());
    (0..th0.len())
        .map(|j| {
            let v = 2.0 * th0[j] - th1.get(j).copied().unwrap_or(th0[j]);
            v.fmax(lo.get(j).copied().unwrap_or(v))
                .fmin(hi.get(j).copied().unwrap_or(v))
        })
        .collect()
}

fn sum(v: &[f64]) -> f64 {
    v.iter().sum()
}

/// The paired t of the per-window improvements `before − after` (errors
/// with the noise's share taken out can fall below zero in one window, so
/// differences, not log ratios); 0 where there are fewer than two windows.
fn improvement_t(before: &[f64], after: &[f64]) -> f64 {
    let d: Vec<f64> = before.iter().zip(after).map(|(b, a)| b - a).collect();
    t_of_mean(&d)
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn the_improvement_t_is_that_of_the_differences_even_below_zero() {
        // Differences 1 and 3: mean 2, sd √2, t = 2/(√2/√2) = 2.
        let t = improvement_t(&[1.0, 2.0], &[0.0, -1.0]);
        assert!((t - 2.0).abs() < 1e-12, "{t}");
        assert_eq!(improvement_t(&[1.0, 1.0], &[0.0, 0.0]), f64::INFINITY);
        assert_eq!(improvement_t(&[1.0, 1.0], &[1.0, 1.0]), 0.0);
        assert!(improvement_t(&[1.0, 2.0], &[2.0, 4.0]) < 0.0);
        assert_eq!(improvement_t(&[1.0], &[0.0]), 0.0);
    }
}
