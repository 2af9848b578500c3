//! How the job fits a candidate and scores it: by equation error fold by
//! fold (several starts for the non-linear laws, chosen by the predictions),
//! refined by prediction error, scored on the held-out windows, and the
//! evidence that gave it away.

use super::shares::Fitted;
use super::{diverged, Job, UNEXPLAINED_NOISE};
use crate::diagnosis::candidates::{pair_of, Candidate};
use crate::diagnosis::engine::{Errors, Part, Rotors};
use crate::diagnosis::report::CandidateResult;
use crate::diagnosis::stats::{lr_scores, paired_t};
use crate::identification::nonlinear::{minimize, Settings};
use crate::identification::stats::correlation;
use crate::model::Params;
use crate::par;

const EQ_LABELS: [&str; 6] = [
    "x acceleration",
    "y acceleration",
    "z acceleration",
    "roll acceleration",
    "pitch acceleration",
    "yaw acceleration",
];

impl Job {
    /// Cross-validated errors of `current[f]` with `cand` at `thetas[f]`.
    pub(super) fn cv_errors(&self, cand: Option<(&Candidate, &[Vec<f64>])>) -> Errors {
        self.cv_errors_driven(cand, None)
    }

    /// [`Job::cv_errors`] driven, where given, by the rotor speeds
    /// `inputs` in place of the log's.
    pub(super) fn cv_errors_driven(
        &self,
        cand: Option<(&Candidate, &[Vec<f64>])>,
        inputs: Option<&Rotors>,
    ) -> Errors {
        let mut e = Errors::default();
        for f in 0..self.eng.folds {
            let p = match cand {
                Some((c, th)) => c.apply(&self.current[f], &th[f]),
                None => self.current[f].clone(),
            };
            e.merge(&match inputs {
                Some(w) => self.eng.errors_driven_by(&p, Part::Test(f), w),
                None => self.eng.errors(&p, Part::Test(f)),
            });
        }
        e
    }

    /// The held-out equation error of `current[f]` (with `cand` at
    /// `thetas[f]`) on each fold's own samples, by block
    /// ([`Engine::eq_block_errors`](crate::diagnosis::engine::Engine::eq_block_errors)).
    pub(super) fn eq_block_errors(&self, cand: Option<(&Candidate, &[Vec<f64>])>) -> Vec<f64> {
        let mut out = vec![0.0; self.eng.held_out.n_blocks];
        for f in 0..self.eng.folds {
            let p = match cand {
                Some((c, th)) => c.apply(&self.current[f], &th[f]),
                None => self.current[f].clone(),
            };
            for (o, e) in out.iter_mut().zip(self.eng.eq_block_errors(&p, f)) {
                *o += e;
            }
        }
        out
    }

    /// The budget of fitting windows a start or a fit is checked on.
    fn check_budget(&self) -> usize {
        self.eng.windows_for(3000)
    }

    /// The prediction cost (the sum of squared window residuals) of
    /// `p` on the training windows of `part`.
    fn prediction_cost(&self, p: &Params, part: Part) -> f64 {
        let r = self.eng.window_residuals(p, part, self.check_budget());
        r.iter().map(|v| v * v).sum()
    }

    /// Per fold, the prediction cost of the current model on its training
    /// windows.
    pub(super) fn train_costs(&self) -> Vec<f64> {
        let folds: Vec<usize> = (0..self.eng.folds).collect();
        par::map(&folds, |&f| {
            self.prediction_cost(&self.current[f], Part::Train(f))
        })
    }

    /// Equation-error fit of `cand` on top of `base` on the training samples
    /// of `fold` (all samples for None), from each start.
    ///
    /// With several starts (a law non-linear in its parameter: the motor's
    /// time constant, the propeller radius of the ground effect) the answer
    /// is chosen among the fits and the starts themselves by the prediction
    /// error on the training windows, not by equation error: the measured
    /// accelerations are smoothed derivatives of noisy data, and a law that
    /// also scales the rotor moments (the ground effect) can look worse in
    /// the roll and pitch accelerations at its true value than without it,
    /// where the predictions say plainly otherwise.
    pub(super) fn eq_fit(
        &self,
        cand: &Candidate,
        base: &Params,
        fold: Option<usize>,
    ) -> Option<Vec<f64>> {
        let eng = &self.eng;
        let starts = self.promising_starts(cand, base, fold);
        let mut fits: Vec<(f64, Vec<f64>)> = Vec::new();
        for (_, start) in &starts {
            let f = |th: &[f64]| eng.eq_residuals(&cand.apply(base, th), fold);
            let r = minimize(
                f,
                start,
                &Settings::bounded(cand.scale(), cand.lower(), cand.upper(), 25),
            );
            if r.sensitivity.iter().all(|&s| s == 0.0) {
                continue;
            }
            fits.push((r.cost, r.theta));
        }
        let part = fold.map_or(Part::All, Part::Train);
        let budget = self.check_budget();
        let pred_cost = |th: &[f64]| self.prediction_cost(&cand.apply(base, th), part);
        // Fit the predictions from `start`, which see what the equation
        // error does not or misreads.
        let pred_fit = |start: &[f64]| {
            let f = |th: &[f64]| eng.window_residuals(&cand.apply(base, th), part, budget);
            let r = minimize(
                f,
                start,
                &Settings::bounded(cand.scale(), cand.lower(), cand.upper(), 10),
            );
            r.sensitivity.iter().any(|&s| s != 0.0).then_some(r.theta)
        };
        if fits.is_empty() {
            // The equation error does not see it (a moment on angles the
            // log does not measure).
            return pred_fit(cand.starts().first()?);
        }
        if fits.len() < 2 {
            // One start: the fit stands, unless it is a baseline value's
            // that predicts the training windows worse than the value it
            // left, by the likelihood ratio n·ln(cost/cost₀) over the n
            // windows that a cause must beat (`Options::significance`).
            // Those values scale terms the model has (k the rotors' thrust
            // and moments, the inertia the response to them), and the
            // equation error reads them through smoothed accelerations (the
            // model's inputs are smoothed alike, `engine/eq_inputs.rs`, but
            // the state terms are not): where its fit still predicts
            // worse, the predictions are fitted instead. An effect keeps its
            // fit: a prediction fit of a wrong rotor's imbalance would
            // mimic the right one's moment and displace it.
            let (_, th) = fits.pop()?;
            let start = &starts.first()?.1;
            if cand.param.is_none() {
                return Some(th);
            }
            // The start is the baseline's own value: the current model.
            let at_start = match fold {
                Some(f) => self
                    .train_cost
                    .get(f)
                    .copied()
                    .unwrap_or_else(|| pred_cost(start)),
                None => pred_cost(start),
            };
            let n = eng.fit_windows_of(part, budget).count() as f64;
            let worse = n * (pred_cost(&th) / at_start).ln();
            if worse.is_nan() || worse > self.opts.significance {
                return pred_fit(start).or(Some(th));
            }
            return Some(th);
        }
        // A ranked start's prediction cost is known already.
        let tries = fits.into_iter().map(|(_, t)| (None, t)).chain(starts);
        let mut best: Option<(f64, Vec<f64>)> = None;
        for (known, th) in tries {
            let c = known.unwrap_or_else(|| pred_cost(&th));
            if c.is_finite() && best.as_ref().is_none_or(|(b, _)| c < *b) {
                best = Some((c, th));
            }
        }
        best.map(|(_, t)| t)
    }

    /// The starts an equation-error fit begins from: all of them when they
    /// are few; of a grid (more than three), the two whose predictions on
    /// the training windows are best (a grid stands for a law whose
    /// equation error has no slope to follow between its points), each
    /// with that prediction cost (the sum of squared window residuals).
    pub(super) fn promising_starts(
        &self,
        cand: &Candidate,
        base: &Params,
        fold: Option<usize>,
    ) -> Vec<(Option<f64>, Vec<f64>)> {
        let starts = cand.starts();
        if starts.len() <= 3 {
            return starts.iter().map(|th| (None, th.clone())).collect();
        }
        let part = fold.map_or(Part::All, Part::Train);
        let mut ranked: Vec<(f64, Vec<f64>)> = starts
            .iter()
            .map(|th| {
                (
                    self.prediction_cost(&cand.apply(base, th), part),
                    th.clone(),
                )
            })
            .filter(|(c, _)| c.is_finite())
            .collect();
        ranked.sort_by(|a, b| a.0.total_cmp(&b.0));
        ranked
            .into_iter()
            .take(2)
            .map(|(c, th)| (Some(c), th))
            .collect()
    }

    /// Fit one candidate on top of the current model by equation error, fold
    /// by fold, and cross-validate it: the costly part of trying it, which
    /// any replica of the job can do ([`super::shares`]).
    pub(super) fn fit(&self, cand: &Candidate) -> Option<Fitted> {
        let mut thetas = Vec::with_capacity(self.eng.folds);
        for f in 0..self.eng.folds {
            thetas.push(self.eq_fit(cand, &self.current[f], Some(f))?);
        }
        let cv = self.cv_errors(Some((cand, &thetas)));
        Some(Fitted { thetas, cv })
    }

    /// Score `cand` at `thetas` (its values per fold) by cross-validation.
    pub(super) fn score(&self, cand: &Candidate, thetas: Vec<Vec<f64>>) -> CandidateResult {
        let cv = self.cv_errors(Some((cand, &thetas)));
        self.score_fitted(cand, Fitted { thetas, cv })
    }

    /// A candidate's result from its fit: its held-out gain over the current
    /// model and the evidence of its windows.
    pub(super) fn score_fitted(&self, cand: &Candidate, fitted: Fitted) -> CandidateResult {
        let Fitted { thetas, cv } = fitted;
        let e0 = self.current_cv.total();
        let e1 = cv.total();
        let gain = if e0 > 0.0 { 1.0 - e1 / e0 } else { 0.0 };
        let before = self.current_cv.by_window();
        let after = cv.by_window();
        let consistency = paired_t(&before, &after);
        let (score, robust_score) = lr_scores(&before, &after);
        let (eq_score, eq_robust_score) = lr_scores(
            &self.eq_current,
            &self.eq_block_errors(Some((cand, &thetas))),
        );
        let mean = fold_mean(&thetas, cand.spec.free.len());
        CandidateResult {
            name: cand.name.to_string(),
            label: cand.label(),
            params: cand.params_json(&mean),
            gain,
            score,
            robust_score,
            eq_score,
            eq_robust_score,
            eq_judges: self.current_cv.total() < UNEXPLAINED_NOISE,
            consistency,
            at_bound: cand.at_bound(&mean),
            // Beyond the spread in every fold, not on average only.
            within_spread: std::iter::once(&mean)
                .chain(&thetas)
                .any(|t| cand.within_spread(t)),
            input_noise: false,
            heldout_error: e1,
            per_window: after,
            evidence: None,
            alike: Vec::new(),
            theta: mean,
            thetas,
            cand: cand.clone(),
        }
    }

    /// Refine by prediction error on fold `f`'s training windows, from the
    /// fold's equation-error fit.
    fn refine_fold(&self, r: &CandidateResult, f: usize) -> Vec<f64> {
        self.refine_fold_from(&r.cand, &r.thetas[f], f)
    }

    /// Refine `cand` by prediction error on fold `f`'s training windows,
    /// from `start`.
    pub(super) fn refine_fold_from(&self, cand: &Candidate, start: &[f64], f: usize) -> Vec<f64> {
        self.refine_fold_driven(cand, start, f, None)
    }

    /// [`Job::refine_fold_from`] driven, where given, by the rotor speeds
    /// `inputs` in place of the log's.
    pub(super) fn refine_fold_driven(
        &self,
        cand: &Candidate,
        start: &[f64],
        f: usize,
        inputs: Option<&Rotors>,
    ) -> Vec<f64> {
        let eng = &self.eng;
        let base = &self.current[f];
        let budget = eng.windows_for(6000);
        let fun = |th: &[f64]| {
            eng.window_residuals_driven(&cand.apply(base, th), Part::Train(f), budget, inputs)
        };
        let settings = Settings::bounded(cand.scale(), cand.lower(), cand.upper(), 10);
        minimize(fun, start, &settings).theta
    }

    /// Refine the first `k` of this round by prediction error, every fold of
    /// each at once on the machine's cores, and score them again.
    pub(super) fn refine_best(&mut self, k: usize) {
        let folds = self.eng.folds;
        let tasks: Vec<(usize, usize)> = (0..k)
            .flat_map(|i| (0..folds).map(move |f| (i, f)))
            .collect();
        let mut thetas =
            par::map(&tasks, |&(i, f)| self.refine_fold(&self.round[i], f)).into_iter();
        let refined: Vec<(usize, Vec<Vec<f64>>)> = (0..k)
            .map(|i| (i, thetas.by_ref().take(folds).collect()))
            .collect();
        let scored = par::map(&refined, |(i, th)| {
            self.score(&self.round[*i].cand, th.clone())
        });
        for (i, r) in scored.into_iter().enumerate() {
            self.round[i] = r;
        }
    }

    /// Try the next candidates: natively all of the round's at once on the
    /// machine's cores, on wasm32 one per step (the page shows progress
    /// between steps). The results are the same either way.
    pub(super) fn try_batch(&mut self) {
        let n = if par::threads_for(2) > 1 {
            self.cands.len()
        } else {
            self.next_cand + 1
        };
        let batch = self.cands[self.next_cand..n].to_vec();
        // A law searched from a grid of starts costs several times the others.
        let results = par::map_heaviest_first(&batch, |c| c.starts().len(), |c| self.fit(c));
        for (c, fitted) in batch.iter().zip(results) {
            self.take_fitted(c, fitted);
        }
        self.next_cand = n;
    }

    /// Score a candidate's fit and keep it for this round, or drop it with
    /// the reason.
    pub(super) fn take_fitted(&mut self, c: &Candidate, fitted: Option<Fitted>) {
        let result = fitted.map(|f| self.score_fitted(c, f));
        self.take_result(c, result);
    }

    /// Keep a candidate's result for this round, or drop it with the reason.
    fn take_result(&mut self, c: &Candidate, result: Option<CandidateResult>) {
        let dropped = match result {
            Some(r) if diverged(&r) => Some(format!(
                "its fit diverged: held-out error {:.3e} against {:.3e} without it",
                r.heldout_error,
                self.current_cv.total()
            )),
            // A pair whose fit ends at a bound is one rotor (a δ at 0), tried
            // alone already, or a rotor that lost half its thrust: it would
            // take a place among the fits refined from the one-rotor fit.
            Some(r) if r.at_bound && pair_of(c).is_some() => Some(
                "one of its two rotors ends at a bound (unchanged, or half its thrust lost)".into(),
            ),
            Some(r) => {
                self.round.push(r);
                None
            }
            None => Some("no fit: the data do not move its parameters".into()),
        };
        if let Some(why) = dropped {
            if !self.dropped.iter().any(|(n, _)| *n == c.label()) {
                self.dropped.push((c.label(), why));
            }
        }
    }

    /// The parameters of a chosen effect fitted to every window: equation
    /// error from the folds' mean, then prediction error.
    pub(super) fn fit_all(&self, r: &CandidateResult, base: &Params) -> Vec<f64> {
        self.fit_all_driven(&r.cand, base, &r.theta, None)
    }

    /// [`Job::fit_all`] of `cand` from `start`, driven, where given, by the
    /// rotor speeds `inputs` in place of the log's.
    pub(super) fn fit_all_driven(
        &self,
        cand: &Candidate,
        base: &Params,
        start: &[f64],
        inputs: Option<&Rotors>,
    ) -> Vec<f64> {
        let eng = &self.eng;
        let budget = eng.windows_for(12000);
        let fun = |th: &[f64]| {
            eng.window_residuals_driven(&cand.apply(base, th), Part::All, budget, inputs)
        };
        minimize(
            fun,
            start,
            &Settings::bounded(cand.scale(), cand.lower(), cand.upper(), 20),
        )
        .theta
    }

    /// The chosen causes, each fitted to every window on top of those before
    /// it ([`Job::fit_all`]) and corrected for the noise of measured rotor
    /// speeds where they drive the model ([`Job::noise_corrected`]), and the
    /// model they make; last, each one's fit before that correction.
    pub(super) fn all_window_fits(&self) -> (Params, Vec<Vec<f64>>, Vec<Vec<f64>>) {
        let mut extended = self.base.clone();
        let (mut thetas, mut fits) = (Vec::new(), Vec::new());
        for c in &self.chosen {
            let fit = self.fit_all(c, &extended);
            let theta = self.noise_corrected(&c.cand, &extended, &fit);
            extended = c.cand.apply(&extended, &theta);
            thetas.push(theta);
            fits.push(fit);
        }
        (extended, thetas, fits)
    }

    /// Whether a cause with a spread ([`crate::effects::Spec::spread`])
    /// stays within it when fitted to every window, on top of the causes
    /// chosen before it: the fit that the report gives.
    pub(super) fn within_spread_on_all_windows(&self, r: &CandidateResult) -> bool {
        if r.cand.spec.spread.is_none() {
            return false;
        }
        let base = self.all_window_fits().0;
        let fit = self.fit_all(r, &base);
        r.cand
            .within_spread(&self.noise_corrected(&r.cand, &base, &fit))
    }

    /// Which equation-error channel shows the effect's signature most, and how
    /// closely the baseline's residual follows it there.
    pub(super) fn evidence(&self, r: &CandidateResult) -> Option<(String, f64)> {
        let eng = &self.eng;
        let ext = r.cand.apply(&self.base, &r.theta);
        let e_ext = eng.eq_residuals(&ext, None);
        let m = eng.eq_channels.len();
        if m == 0 || e_ext.len() != self.eq_base.len() {
            return None;
        }
        // The signature: how much the effect changes the predicted
        // acceleration, = residual(base) − residual(ext).
        let mut best: Option<(usize, f64, f64)> = None;
        for k in 0..m {
            let base: Vec<f64> = self.eq_base.iter().skip(k).step_by(m).copied().collect();
            let sig: Vec<f64> = self
                .eq_base
                .iter()
                .zip(&e_ext)
                .skip(k)
                .step_by(m)
                .map(|(a, b)| a - b)
                .collect();
            let energy: f64 = sig.iter().map(|x| x * x).sum();
            let c = correlation(&base, &sig);
            if best.is_none_or(|(_, e, _)| energy > e) {
                best = Some((eng.eq_channels[k], energy, c));
            }
        }
        best.filter(|(_, e, _)| *e > 0.0)
            .map(|(c, _, corr)| (EQ_LABELS[c].to_string(), corr))
    }
}

/// The mean over the folds of each of the `n` values.
pub(super) fn fold_mean(thetas: &[Vec<f64>], n: usize) -> Vec<f64> {
    let k = thetas.len().max(1) as f64;
    (0..n)
        .map(|j| thetas.iter().map(|t| t[j]).sum::<f64>() / k)
        .collect()
}
