//! Diagnosis: what a model gets wrong in a measured log, the cause named
//! among the effects of FORMATS §4 (or `none`), the model extended with the
//! fitted effect, and the gain measured on held-out data (`quadlab diagnose`).
//!
//! The method, stage by stage ([`Job`] runs one stage per call, so the page
//! can show progress without freezing):
//! 1. Estimate the state at every sample (smoothing, derived velocities and
//!    rates, rotor speeds through any lag) and the noise of each channel.
//! 2. Cut the log into windows of a fixed horizon, dealt into K folds.
//!    Baseline: the short-horizon prediction error of the user's model on
//!    every window (see [`engine`]).
//! 3. Every candidate effect is fitted by equation error (fast, linear for
//!    most effects; several starts for the non-linear ones) on the windows of
//!    all folds but one, and scored on that one: each window is scored by
//!    parameters fitted without it (cross-validation).
//! 4. The best few are refined by prediction error (Levenberg–Marquardt on
//!    the training windows of each fold) and scored again.
//! 5. A candidate names the cause only if it beats the noise: a held-out
//!    gain above `min_gain` and a likelihood-ratio score above
//!    `significance` even without the one window it improves most. Then the
//!    other candidates are tried on top of it, for logs with more than one
//!    effect. The extended model's parameters are finally fitted to every
//!    window.

pub mod candidates;
pub mod causes;
pub mod engine;
pub mod estimate;
pub mod horizon;
pub mod lm;
pub mod log;
pub mod residual;
pub mod synth;
pub mod windows;

use crate::error::Result;
use crate::identification::stats::correlation;
use crate::io::json::num;
use crate::model::Params;
use candidates::Candidate;
use engine::{Engine, Errors, Part};
use log::{Log, CHANNELS, UNITS};
use serde_json::{json, Map, Value};
use std::sync::Arc;

/// Settings of a diagnosis.
#[derive(Clone, Debug)]
pub struct Options {
    /// Prediction horizon (s); default 1 s.
    pub horizon: Option<f64>,
    /// Folds of the cross-validation over windows.
    pub folds: usize,
    /// Score (held-out likelihood ratio, without the one window it improves
    /// most) a candidate must exceed.
    pub significance: f64,
    /// Held-out gain a candidate must exceed.
    pub min_gain: f64,
    /// Most effects in the extended model.
    pub max_effects: usize,
    /// How many candidates are refined by prediction error.
    pub refine: usize,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            horizon: None,
            folds: 3,
            significance: 8.0,
            min_gain: 0.02,
            max_effects: 3,
            refine: 3,
        }
    }
}

/// One candidate's result.
#[derive(Clone, Debug)]
pub struct CandidateResult {
    pub name: String,
    pub label: String,
    pub params: Map<String, Value>,
    /// 1 − held-out error with / without it (on top of what was chosen before).
    pub gain: f64,
    /// Held-out likelihood-ratio score: n_windows·ln(E_before²/E_after²).
    pub score: f64,
    /// The same without the held-out window it improves most: a cause must
    /// show in more than one window.
    pub robust_score: f64,
    /// Whether the fitted value ended at a bound of its plausible range
    /// (then it is never the verdict).
    pub at_bound: bool,
    /// Paired t-statistic of the per-window log error ratios.
    pub consistency: f64,
    pub heldout_error: f64,
    /// Correlation of the baseline's equation-error residual with this
    /// effect's signature, and in which channel.
    pub evidence: Option<(String, f64)>,
    /// Parameters (mean over the folds; for a chosen effect, fitted to all
    /// windows).
    theta: Vec<f64>,
    /// Per fold.
    thetas: Vec<Vec<f64>>,
    cand: Candidate,
}

/// A channel's error before and after.
#[derive(Clone, Debug)]
pub struct ChannelError {
    pub name: &'static str,
    pub unit: &'static str,
    pub baseline_rmse: f64,
    pub extended_rmse: f64,
}

/// Where the baseline is worst.
#[derive(Clone, Debug)]
pub struct WorstWindow {
    pub t0: f64,
    pub t1: f64,
    pub error: f64,
    pub channel: &'static str,
}

/// A channel's prediction residuals: (name, baseline, extended).
pub type ResidualSeries = (&'static str, Vec<f64>, Vec<f64>);

/// The diagnosis.
#[derive(Clone, Debug)]
pub struct Report {
    pub verdict: String,
    pub gain: f64,
    pub baseline_error: f64,
    pub extended_error: f64,
    pub effects: Vec<CandidateResult>,
    pub extended_effects: Vec<String>,
    pub explanation: String,
    pub metric: String,
    pub channels: Vec<ChannelError>,
    pub worst: Vec<WorstWindow>,
    /// Decimated residual series: times, then per channel (name, baseline,
    /// extended) in the channel's unit.
    pub residual_t: Vec<f64>,
    pub residuals: Vec<ResidualSeries>,
    pub skipped: Vec<(String, String)>,
    /// Candidates tried and dropped (a fit that diverged), with the reason.
    pub dropped: Vec<(String, String)>,
    pub extended_params: Params,
    /// Where the error sits, when it is well beyond the noise.
    pub residual: Option<residual::Residual>,
    pub rig: String,
    pub samples: usize,
    pub windows: usize,
    /// How the prediction horizon was chosen.
    pub horizon: horizon::HorizonChoice,
}

/// Whether a candidate names a cause: it beats the noise on held-out data,
/// even without its best window, and its value is not at a bound of what is
/// plausible for the vehicle.
/// A baseline error (in noise units) well beyond the noise: an RMS of
/// three times the noise over the windows of a log.
const UNEXPLAINED_NOISE: f64 = 3.0;

fn significant(o: &Options, r: &CandidateResult) -> bool {
    r.robust_score > o.significance && r.gain > o.min_gain && !r.at_bound
}

/// Whether a candidate's fit left physics: a held-out error that is not a
/// number, or ten times the error without it.
fn diverged(r: &CandidateResult) -> bool {
    !r.heldout_error.is_finite() || r.gain < -9.0
}

/// n·ln(ΣE_before/ΣE_after) over the held-out windows, and the same without
/// the window whose error falls most.
fn lr_scores(before: &[f64], after: &[f64]) -> (f64, f64) {
    let n = before.len().min(after.len());
    let sb: f64 = before[..n].iter().sum();
    let sa: f64 = after[..n].iter().sum();
    let lr = |b: f64, a: f64, n: usize| {
        if b > 0.0 && a > 0.0 && a.is_finite() {
            n as f64 * (b / a).ln()
        } else {
            0.0
        }
    };
    let best = (0..n).max_by(|&i, &j| (before[i] - after[i]).total_cmp(&(before[j] - after[j])));
    let robust = match best {
        Some(k) if n > 1 => lr(sb - before[k], sa - after[k], n - 1),
        _ => 0.0,
    };
    (lr(sb, sa, n), robust)
}

/// The paired t-statistic of per-window improvements, on the log of the
/// error ratio (window errors spread over orders of magnitude; their logs
/// are near normal).
fn paired_t(base: &[f64], cand: &[f64]) -> f64 {
    let n = base.len().min(cand.len());
    if n < 2 {
        return 0.0;
    }
    let d: Vec<f64> = (0..n)
        .map(|i| (base[i].max(1e-300) / cand[i].max(1e-300)).ln())
        .collect();
    let mean = d.iter().sum::<f64>() / n as f64;
    let var = d.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    if var <= 0.0 {
        return if mean > 0.0 { f64::INFINITY } else { 0.0 };
    }
    mean / (var / n as f64).sqrt()
}

const EQ_LABELS: [&str; 6] = [
    "x acceleration",
    "y acceleration",
    "z acceleration",
    "roll acceleration",
    "pitch acceleration",
    "yaw acceleration",
];

/// Stages of a diagnosis, for progress.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    Baseline,
    Candidates,
    Refine,
    Next,
    Report,
    Done,
}

/// A diagnosis in progress: call [`Job::step`] until it returns `true`.
/// It owns its log (shared through an `Arc` with its [`Engine`]), so it can
/// be kept between calls, as the page does, one stage per frame.
pub struct Job {
    opts: Options,
    eng: Engine,
    base: Params,
    cands: Vec<Candidate>,
    skipped: Vec<(String, String)>,
    /// Candidates tried and dropped, with the reason.
    dropped: Vec<(String, String)>,
    stage: Stage,
    /// The model so far (baseline plus chosen effects), one per fold (the
    /// chosen effects fitted without that fold).
    current: Vec<Params>,
    /// Cross-validated errors of `current` and of the baseline.
    current_cv: Errors,
    baseline_cv: Errors,
    chosen: Vec<CandidateResult>,
    round: Vec<CandidateResult>,
    first_round: Vec<CandidateResult>,
    next_cand: usize,
    report: Option<Report>,
    eq_base: Vec<f64>,
}

impl Job {
    /// Prepare a diagnosis of `log` (a [`Log`], moved in, or an `Arc` of
    /// one, shared) against `base`.
    pub fn new(log: impl Into<Arc<Log>>, base: &Params, opts: Options) -> Result<Job> {
        let eng = Engine::new(log, base, opts.horizon, opts.folds);
        let log = &*eng.log;
        if eng.windows.len() < 2 * eng.folds {
            return Err(crate::Error::in_file(
                &log.source,
                format!(
                    "too short to diagnose: {} samples over {:.2} s give {} prediction windows, at least {} needed{}",
                    log.len(),
                    log.t[log.len() - 1] - log.t[0],
                    eng.windows.len(),
                    2 * eng.folds,
                    windows::shortage(log, &eng.channels, &eng.windows)
                ),
            ));
        }
        if eng.channels.is_empty() {
            return Err(crate::Error::in_file(
                &log.source,
                "no measured channel that the rig moves",
            ));
        }
        let (cands, skipped) = candidates::candidates(log, &eng.series, base);
        let eq_base = eng.eq_residuals(base, None);
        let folds = eng.folds;
        Ok(Job {
            opts,
            eq_base,
            eng,
            base: base.clone(),
            cands,
            skipped,
            dropped: Vec::new(),
            stage: Stage::Baseline,
            current: vec![base.clone(); folds],
            current_cv: Errors::default(),
            baseline_cv: Errors::default(),
            chosen: Vec::new(),
            round: Vec::new(),
            first_round: Vec::new(),
            next_cand: 0,
            report: None,
        })
    }

    /// Fraction done, 0..1, and what is being done.
    pub fn progress(&self) -> (f64, String) {
        let n = self.cands.len().max(1) as f64;
        let round = self.chosen.len() as f64;
        let f = match self.stage {
            Stage::Baseline => 0.0,
            Stage::Candidates => 0.05 + 0.6 * (self.next_cand as f64 / n) / (1.0 + round),
            Stage::Refine => 0.7,
            Stage::Next => 0.8,
            Stage::Report => 0.95,
            Stage::Done => 1.0,
        };
        let what = match self.stage {
            Stage::Baseline => "baseline".to_string(),
            Stage::Candidates => format!(
                "candidate {} of {}: {}",
                (self.next_cand + 1).min(self.cands.len()),
                self.cands.len(),
                self.cands
                    .get(self.next_cand)
                    .map_or(String::new(), |c| c.label())
            ),
            Stage::Refine => "refining the best candidates".to_string(),
            Stage::Next => "looking for a further effect".to_string(),
            Stage::Report => "report".to_string(),
            Stage::Done => "done".to_string(),
        };
        (f.min(1.0), what)
    }

    /// Cross-validated errors of `current[f]` with `cand` at `thetas[f]`.
    fn cv_errors(&self, cand: Option<(&Candidate, &[Vec<f64>])>) -> Errors {
        let mut e = Errors::default();
        for f in 0..self.eng.folds {
            let p = match cand {
                Some((c, th)) => c.apply(&self.current[f], &th[f]),
                None => self.current[f].clone(),
            };
            e.merge(&self.eng.errors(&p, Part::Test(f)));
        }
        e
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
    fn eq_fit(&self, cand: &Candidate, base: &Params, fold: Option<usize>) -> Option<Vec<f64>> {
        let eng = &self.eng;
        let mut fits: Vec<(f64, Vec<f64>)> = Vec::new();
        for start in self.promising_starts(cand, base, fold) {
            let f = |th: &[f64]| eng.eq_residuals(&cand.apply(base, th), fold);
            let r = lm::minimize(f, &start, cand.scale(), cand.lower(), cand.upper(), 25);
            if r.sensitivity.iter().all(|&s| s == 0.0) {
                continue;
            }
            fits.push((r.cost, r.theta));
        }
        let part = fold.map_or(Part::All, Part::Train);
        if fits.is_empty() {
            // The equation error does not see it (a moment on angles the
            // log does not measure): fit the predictions, which do.
            let budget = eng.windows_for(3000);
            let f = |th: &[f64]| eng.window_residuals(&cand.apply(base, th), part, budget);
            let start = cand.starts().first()?;
            let r = lm::minimize(f, start, cand.scale(), cand.lower(), cand.upper(), 10);
            return r.sensitivity.iter().any(|&s| s != 0.0).then_some(r.theta);
        }
        if fits.len() < 2 {
            return fits.pop().map(|(_, t)| t);
        }
        let budget = eng.windows_for(3000);
        let pred_cost = |th: &[f64]| -> f64 {
            eng.window_residuals(&cand.apply(base, th), part, budget)
                .iter()
                .map(|v| v * v)
                .sum()
        };
        let tries = fits
            .into_iter()
            .map(|(_, t)| t)
            .chain(self.promising_starts(cand, base, fold));
        let mut best: Option<(f64, Vec<f64>)> = None;
        for th in tries {
            let c = pred_cost(&th);
            if c.is_finite() && best.as_ref().is_none_or(|(b, _)| c < *b) {
                best = Some((c, th));
            }
        }
        best.map(|(_, t)| t)
    }

    /// The starts an equation-error fit begins from: all of them when they
    /// are few; of a grid (more than three), the two whose predictions on
    /// the training windows are best (a grid stands for a law whose
    /// equation error has no slope to follow between its points).
    fn promising_starts(
        &self,
        cand: &Candidate,
        base: &Params,
        fold: Option<usize>,
    ) -> Vec<Vec<f64>> {
        let starts = cand.starts();
        if starts.len() <= 3 {
            return starts.to_vec();
        }
        let eng = &self.eng;
        let part = fold.map_or(Part::All, Part::Train);
        let budget = eng.windows_for(3000);
        let mut ranked: Vec<(f64, Vec<f64>)> = starts
            .iter()
            .map(|th| {
                let r = eng.window_residuals(&cand.apply(base, th), part, budget);
                (r.iter().map(|v| v * v).sum::<f64>(), th.clone())
            })
            .filter(|(c, _)| c.is_finite())
            .collect();
        ranked.sort_by(|a, b| a.0.total_cmp(&b.0));
        ranked.into_iter().take(2).map(|(_, th)| th).collect()
    }

    /// Fit one candidate on top of the current model by equation error, fold
    /// by fold, and score it by cross-validation.
    fn try_candidate(&self, cand: &Candidate) -> Option<CandidateResult> {
        let mut thetas = Vec::with_capacity(self.eng.folds);
        for f in 0..self.eng.folds {
            thetas.push(self.eq_fit(cand, &self.current[f], Some(f))?);
        }
        Some(self.score(cand, thetas))
    }

    fn score(&self, cand: &Candidate, thetas: Vec<Vec<f64>>) -> CandidateResult {
        let cv = self.cv_errors(Some((cand, &thetas)));
        let e0 = self.current_cv.total();
        let e1 = cv.total();
        let gain = if e0 > 0.0 { 1.0 - e1 / e0 } else { 0.0 };
        let before = self.current_cv.by_window();
        let after = cv.by_window();
        let consistency = paired_t(&before, &after);
        let (score, robust_score) = lr_scores(&before, &after);
        let k = thetas.len().max(1) as f64;
        let mean: Vec<f64> = (0..cand.spec.free.len())
            .map(|j| thetas.iter().map(|t| t[j]).sum::<f64>() / k)
            .collect();
        CandidateResult {
            name: cand.name.to_string(),
            label: cand.label(),
            params: cand.params_json(&mean),
            gain,
            score,
            robust_score,
            consistency,
            at_bound: cand.at_bound(&mean),
            heldout_error: e1,
            evidence: None,
            theta: mean,
            thetas,
            cand: cand.clone(),
        }
    }

    /// Refine by prediction error on each fold's training windows.
    fn refine(&self, r: &CandidateResult) -> CandidateResult {
        let eng = &self.eng;
        let cand = &r.cand;
        let mut thetas = Vec::with_capacity(eng.folds);
        for f in 0..eng.folds {
            let base = &self.current[f];
            let budget = eng.windows_for(6000);
            let fun =
                |th: &[f64]| eng.window_residuals(&cand.apply(base, th), Part::Train(f), budget);
            let start = &r.thetas[f];
            let res = lm::minimize(fun, start, cand.scale(), cand.lower(), cand.upper(), 10);
            thetas.push(res.theta);
        }
        self.score(cand, thetas)
    }

    /// The parameters of a chosen effect fitted to every window: equation
    /// error from the folds' mean, then prediction error.
    fn fit_all(&self, r: &CandidateResult, base: &Params) -> Vec<f64> {
        let eng = &self.eng;
        let cand = &r.cand;
        let budget = eng.windows_for(12000);
        let fun = |th: &[f64]| eng.window_residuals(&cand.apply(base, th), Part::All, budget);
        lm::minimize(fun, &r.theta, cand.scale(), cand.lower(), cand.upper(), 20).theta
    }

    fn significant(&self, r: &CandidateResult) -> bool {
        significant(&self.opts, r)
    }

    /// Whether no cause explains an error well beyond the noise: the
    /// baseline is at least [`UNEXPLAINED_NOISE`] times the noise, no
    /// candidate is significant, and the model predicts the log worse than
    /// holding the state does by more than twice, even over the chosen
    /// horizon (the shortest at which it could help). A model that merely
    /// does not beat holding the state (an unstable vehicle whose attitude
    /// the log does not measure) leaves an error the log cannot resolve, not
    /// a cause: that is `none`.
    fn unexplained(&self, base_e: f64) -> bool {
        let ch = &self.eng.choice;
        let at = ch.tried.iter().find(|t| t.horizon == ch.chosen);
        base_e >= UNEXPLAINED_NOISE && at.is_some_and(|t| t.model > 2.0 * t.hold)
    }

    fn evidence(&self, r: &CandidateResult) -> Option<(String, f64)> {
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

    /// Run one stage; true when the report is ready.
    pub fn step(&mut self) -> bool {
        match self.stage {
            Stage::Baseline => {
                self.baseline_cv = self.cv_errors(None);
                self.current_cv = self.baseline_cv.clone();
                self.stage = Stage::Candidates;
                self.next_cand = 0;
            }
            Stage::Candidates => {
                if let Some(c) = self.cands.get(self.next_cand).cloned() {
                    let dropped = match self.try_candidate(&c) {
                        Some(r) if diverged(&r) => Some(format!(
                            "its fit diverged: held-out error {:.3e} against {:.3e} without it",
                            r.heldout_error,
                            self.current_cv.total()
                        )),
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
                    self.next_cand += 1;
                } else {
                    self.stage = Stage::Refine;
                }
            }
            Stage::Refine => {
                self.round
                    .sort_by(|a, b| a.heldout_error.total_cmp(&b.heldout_error));
                // One motor_imbalance entry: the best rotor.
                let mut seen_imb = false;
                self.round.retain(|r| {
                    if r.name == "motor_imbalance" {
                        if seen_imb {
                            return false;
                        }
                        seen_imb = true;
                    }
                    true
                });
                let k = self.opts.refine.min(self.round.len());
                for i in 0..k {
                    let r = self.refine(&self.round[i]);
                    self.round[i] = r;
                }
                let opts = self.opts.clone();
                let sig = |r: &CandidateResult| significant(&opts, r);
                self.round.sort_by(|a, b| {
                    sig(b)
                        .cmp(&sig(a))
                        .then(a.heldout_error.total_cmp(&b.heldout_error))
                });
                self.stage = Stage::Next;
            }
            Stage::Next => {
                let round = std::mem::take(&mut self.round);
                if self.chosen.is_empty() {
                    self.first_round = round.clone();
                }
                let best = round.first().filter(|r| self.significant(r)).cloned();
                match best {
                    Some(b) if self.chosen.len() < self.opts.max_effects => {
                        for f in 0..self.eng.folds {
                            self.current[f] = b.cand.apply(&self.current[f], &b.thetas[f]);
                        }
                        self.current_cv = self.cv_errors(None);
                        self.cands.retain(|c| c.name != b.name);
                        self.chosen.push(b);
                        if self.chosen.len() < self.opts.max_effects && !self.cands.is_empty() {
                            self.stage = Stage::Candidates;
                            self.next_cand = 0;
                        } else {
                            self.stage = Stage::Report;
                        }
                    }
                    _ => self.stage = Stage::Report,
                }
            }
            Stage::Report => {
                self.report = Some(self.build_report());
                self.stage = Stage::Done;
            }
            Stage::Done => {}
        }
        self.stage == Stage::Done
    }

    /// The report, once [`Job::step`] returned true.
    pub fn report(&self) -> Option<&Report> {
        self.report.as_ref()
    }

    /// Run all stages.
    pub fn run(mut self) -> Report {
        while !self.step() {}
        self.report.take().unwrap_or_else(|| self.build_report())
    }

    fn build_report(&self) -> Report {
        let eng = &self.eng;
        let base_e = self.baseline_cv.total();
        let ext_cv = &self.current_cv;
        let ext_e = if self.chosen.is_empty() {
            base_e
        } else {
            ext_cv.total()
        };
        let gain = if self.chosen.is_empty() || base_e <= 0.0 {
            0.0
        } else {
            1.0 - ext_e / base_e
        };
        // The extended model: the chosen effects fitted to every window.
        let mut extended = self.base.clone();
        let mut effects: Vec<CandidateResult> = Vec::new();
        for c in &self.chosen {
            let mut c = c.clone();
            c.theta = self.fit_all(&c, &extended);
            c.params = c.cand.params_json(&c.theta);
            c.at_bound = c.cand.at_bound(&c.theta);
            extended = c.cand.apply(&extended, &c.theta);
            c.evidence = self.evidence(&c);
            effects.push(c);
        }
        for r in &self.first_round {
            if !effects.iter().any(|e| e.name == r.name) {
                effects.push(r.clone());
            }
        }
        let residual = (base_e >= UNEXPLAINED_NOISE).then(|| residual::locate(eng, &extended));
        let verdict = match self.chosen.first() {
            Some(c) => c.name.clone(),
            None if self.unexplained(base_e) => "unexplained".to_string(),
            None => "none".to_string(),
        };
        let channels: Vec<ChannelError> = eng
            .channels
            .iter()
            .map(|&c| ChannelError {
                name: CHANNELS[c],
                unit: UNITS[c],
                baseline_rmse: self.baseline_cv.rmse(c),
                extended_rmse: if self.chosen.is_empty() {
                    self.baseline_cv.rmse(c)
                } else {
                    ext_cv.rmse(c)
                },
            })
            .collect();
        // Where the baseline is worst: its worst windows, and in each the
        // channel with the largest error.
        let mut order = self.baseline_cv.per_window.clone();
        order.sort_by(|a, b| b.1.total_cmp(&a.1));
        let base_model = eng.model_of(&self.base);
        let base_rotors = eng.rotors(&self.base);
        let worst: Vec<WorstWindow> = order
            .iter()
            .take(3)
            .map(|&(w, sse)| {
                let (a, b) = eng.windows[w];
                let mut per = [0.0f64; 12];
                eng.simulate_window(&base_model, &base_rotors, w, |k, row| {
                    for &c in &eng.channels {
                        let d = eng.normalised_residual(c, k, row);
                        per[c] += d * d;
                    }
                });
                let ch = eng
                    .channels
                    .iter()
                    .copied()
                    .max_by(|&x, &y| per[x].total_cmp(&per[y]))
                    .unwrap_or(0);
                let per_sample = (b - a).max(1) * eng.channels.len().max(1);
                WorstWindow {
                    t0: eng.log.t[a],
                    t1: eng.log.t[b],
                    error: (sse / per_sample as f64).sqrt(),
                    channel: CHANNELS[ch],
                }
            })
            .collect();
        let (residual_t, residuals) = self.residual_plot(&extended);
        let mut explanation = self.explain(&effects, base_e, ext_e);
        if verdict == "unexplained" {
            if let Some(r) = &residual {
                explanation.push_str(&unexplained_sentence(r));
            }
        }
        if let Some(n) = &extended.name {
            if !self.chosen.is_empty() {
                extended.name = Some(format!(
                    "{n}+{}",
                    self.chosen
                        .iter()
                        .map(|c| c.name.as_str())
                        .collect::<Vec<_>>()
                        .join("+")
                ));
            }
        }
        Report {
            verdict,
            gain,
            baseline_error: base_e,
            extended_error: ext_e,
            effects,
            extended_effects: self.chosen.iter().map(|c| c.name.clone()).collect(),
            explanation,
            metric: format!(
                "noise-normalised RMS error of {:.2} s-horizon predictions re-initialised from the measured state, {}-fold cross-validated over {} windows (each scored by parameters fitted without it)",
                eng.horizon,
                eng.folds,
                eng.windows.len()
            ),
            channels,
            worst,
            residual_t,
            residuals,
            skipped: self.skipped.clone(),
            dropped: self.dropped.clone(),
            extended_params: extended,
            residual,
            rig: eng.log.rig.name().to_string(),
            samples: eng.log.len(),
            windows: eng.windows.len(),
            horizon: eng.choice.clone(),
        }
    }

    fn residual_plot(&self, extended: &Params) -> (Vec<f64>, Vec<ResidualSeries>) {
        let eng = &self.eng;
        let b = eng.residual_series(&self.base);
        let e = eng.residual_series(extended);
        let step = b.len().div_ceil(600).max(1);
        let t: Vec<f64> = b.iter().step_by(step).map(|(t, _)| *t).collect();
        let mut out = Vec::new();
        for (k, &c) in eng.channels.iter().enumerate() {
            let bb: Vec<f64> = b.iter().step_by(step).map(|(_, r)| r[k]).collect();
            let ee: Vec<f64> = e.iter().step_by(step).map(|(_, r)| r[k]).collect();
            out.push((CHANNELS[c], bb, ee));
        }
        (t, out)
    }

    fn explain(&self, effects: &[CandidateResult], base_e: f64, ext_e: f64) -> String {
        let eng = &self.eng;
        let worst = eng
            .channels
            .iter()
            .copied()
            .max_by(|&a, &b| self.baseline_cv.nsse[a].total_cmp(&self.baseline_cv.nsse[b]));
        let where_ = worst.map_or(String::new(), |c| {
            format!(
                "The baseline's prediction error is largest in {} ({:.3e} {} RMS over {:.2} s horizons, {:.1} times its noise). ",
                CHANNELS[c],
                self.baseline_cv.rmse(c),
                UNITS[c],
                eng.horizon,
                (self.baseline_cv.nsse[c] / self.baseline_cv.n[c].max(1) as f64).sqrt()
            )
        });
        let Some(first) = effects.first().filter(|_| !self.chosen.is_empty()) else {
            let best = effects.first();
            return format!(
                "{where_}No candidate beats the noise: the best, {}, changes the held-out error by {:.1} % (score {:.1}, {:.1} without its best window; a cause needs more than {} there and a gain above {:.0} %), so the model explains the log to within its noise.",
                best.map_or("-".to_string(), |b| b.label.clone()),
                100.0 * best.map_or(0.0, |b| b.gain),
                best.map_or(0.0, |b| b.score),
                best.map_or(0.0, |b| b.robust_score),
                self.opts.significance,
                100.0 * self.opts.min_gain
            );
        };
        let mut s = where_;
        s.push_str(&cause_sentence(first, first.evidence.as_ref()));
        s.push_str(&format!(
            " Adding it removes {:.0} % of the held-out error ({:.3} → {:.3}).",
            100.0 * (1.0 - ext_e / base_e.max(1e-300)),
            base_e,
            ext_e
        ));
        if self.chosen.len() > 1 {
            let more: Vec<String> = self.chosen[1..]
                .iter()
                .map(|c| format!("{} (a further {:.0} %)", c.label, 100.0 * c.gain))
                .collect();
            s.push_str(&format!(" The log also shows {}.", more.join(" and ")));
        }
        s
    }
}

/// Where an unexplained error sits, in a sentence.
fn unexplained_sentence(r: &residual::Residual) -> String {
    let chans: Vec<String> = r
        .channels
        .iter()
        .take(3)
        .map(|(c, e)| format!("{c} ({e:.1} noise units)"))
        .collect();
    let times: Vec<String> = r
        .times
        .iter()
        .map(|(a, b)| format!("{a:.2}–{b:.2} s"))
        .collect();
    let freq = r.frequency.as_ref().map_or(String::new(), |(c, f, a, share)| {
        format!(
            "; the strongest rhythm in the acceleration residual is {f:.2} Hz in {c} (amplitude {a:.3}, {:.0} % of its variance)",
            100.0 * share
        )
    });
    format!(
        " But the model predicts the log worse than holding the state would, and no cause of the catalogue explains it (unexplained): the error sits in {}, worst at {}{freq}.",
        chans.join(", "),
        times.join(", ")
    )
}

fn fmt_params(p: &Map<String, Value>) -> String {
    p.iter()
        .map(|(k, v)| {
            let v = match v {
                Value::Array(a) => format!(
                    "[{}]",
                    a.iter()
                        .map(|x| x.as_f64().map_or(x.to_string(), |f| format!("{f:.3e}")))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
                Value::Number(n) => n.as_f64().map_or(n.to_string(), |f| {
                    if f.fract() == 0.0 && f.abs() < 10.0 {
                        format!("{f}")
                    } else {
                        format!("{f:.4}")
                    }
                }),
                other => other.to_string(),
            };
            format!("{k} = {v}")
        })
        .collect::<Vec<_>>()
        .join(", ")
}

fn cause_sentence(c: &CandidateResult, ev: Option<&(String, f64)>) -> String {
    let what = match causes::Param::of(&c.name) {
        Some(p) => p.cause(),
        None => crate::effects::info(&c.name).map_or("A cause", |i| i.cause),
    };
    let gave = match ev {
        Some((channel, corr)) => format!(
            "; what gave it away: the baseline's {channel} residual follows this effect's signature (correlation {corr:.2})"
        ),
        None => String::new(),
    };
    format!("{what}: fitted {}{gave}.", fmt_params(&c.params))
}

impl Report {
    /// The JSON of `quadlab diagnose --json` (FORMATS §5), with extra keys.
    pub fn to_json(&self) -> Value {
        let effects: Vec<Value> = self
            .effects
            .iter()
            .map(|e| {
                let mut m = Map::new();
                m.insert("name".into(), Value::String(e.name.clone()));
                m.insert("params".into(), Value::Object(e.params.clone()));
                m.insert("gain".into(), num(e.gain));
                m.insert(
                    "score".into(),
                    num(if e.score.is_finite() { e.score } else { 1e9 }),
                );
                m.insert("robust_score".into(), num(e.robust_score));
                m.insert(
                    "consistency".into(),
                    num(if e.consistency.is_finite() {
                        e.consistency
                    } else {
                        1e9
                    }),
                );
                m.insert("heldout_error".into(), num(e.heldout_error));
                m.insert("at_bound".into(), Value::Bool(e.at_bound));
                if let Some((ch, corr)) = &e.evidence {
                    m.insert(
                        "evidence".into(),
                        json!({"channel": ch, "correlation": num(*corr)}),
                    );
                }
                Value::Object(m)
            })
            .collect();
        let channels: Vec<Value> = self
            .channels
            .iter()
            .map(|c| {
                json!({"name": c.name, "unit": c.unit, "baseline_rmse": num(c.baseline_rmse), "extended_rmse": num(c.extended_rmse)})
            })
            .collect();
        let worst: Vec<Value> = self
            .worst
            .iter()
            .map(|w| json!({"t0": num(w.t0), "t1": num(w.t1), "error": num(w.error), "channel": w.channel}))
            .collect();
        let skipped: Vec<Value> = self
            .skipped
            .iter()
            .map(|(n, why)| json!({"name": n, "why": why}))
            .collect();
        json!({
            "verdict": self.verdict,
            "gain": num(self.gain),
            "baseline_error": num(self.baseline_error),
            "extended_error": num(self.extended_error),
            "effects": effects,
            "extended_effects": self.extended_effects,
            "explanation": self.explanation,
            "metric": self.metric,
            "rig": self.rig,
            "samples": self.samples,
            "windows": self.windows,
            "channels": channels,
            "worst_windows": worst,
            "not_tried": skipped,
            "residual": self.residual.as_ref().map(|r| json!({
                "channels": r.channels.iter().map(|(c, e)| json!({"name": c, "error": num(*e)})).collect::<Vec<_>>(),
                "times": r.times.iter().map(|(a, b)| json!([num(*a), num(*b)])).collect::<Vec<_>>(),
                "frequency": r.frequency.as_ref().map(|(c, f, a, share)| json!({
                    "channel": c, "hz": num(*f), "amplitude": num(*a), "share": num(*share)
                })),
            })),
            "dropped": self.dropped.iter().map(|(n, why)| json!({"name": n, "why": why})).collect::<Vec<_>>(),
            "horizon": {
                "chosen": num(self.horizon.chosen),
                "asked": self.horizon.asked.map(num),
                "why": self.horizon.why,
                "tried": self.horizon.tried.iter().map(|t| json!({
                    "horizon": num(t.horizon), "model": num(t.model), "hold": num(t.hold)
                })).collect::<Vec<_>>(),
            },
        })
    }

    /// A readable report.
    pub fn to_text(&self) -> String {
        let mut s = String::new();
        s.push_str(&format!("verdict: {}\n", self.verdict));
        s.push_str(&format!(
            "gain: {:.3} (held-out error {:.4} -> {:.4})\n",
            self.gain, self.baseline_error, self.extended_error
        ));
        s.push_str(&format!("\n{}\n", self.explanation));
        s.push_str("\nwhere the model is wrong (held-out RMS error per channel):\n");
        s.push_str(&format!(
            "  {:<6} {:>12} {:>12}  unit\n",
            "chan", "baseline", "extended"
        ));
        for c in &self.channels {
            s.push_str(&format!(
                "  {:<6} {:>12.4e} {:>12.4e}  {}\n",
                c.name, c.baseline_rmse, c.extended_rmse, c.unit
            ));
        }
        if !self.worst.is_empty() {
            s.push_str("worst held-out windows of the baseline:\n");
            for w in &self.worst {
                s.push_str(&format!(
                    "  t = {:.2} .. {:.2} s  (error {:.2} noise units)\n",
                    w.t0, w.t1, w.error
                ));
            }
        }
        s.push_str("\ncandidates, best first:\n");
        s.push_str(&format!(
            "  {:<26} {:>8} {:>9}  params\n",
            "effect", "gain", "score"
        ));
        for e in &self.effects {
            s.push_str(&format!(
                "  {:<26} {:>8.3} {:>9.1}  {}{}\n",
                e.label,
                e.gain,
                e.score.min(1e9),
                fmt_params(&e.params),
                if e.at_bound {
                    "  (at a bound of its plausible range)"
                } else {
                    ""
                }
            ));
        }
        if !self.dropped.is_empty() {
            s.push_str("dropped:\n");
            for (n, why) in &self.dropped {
                s.push_str(&format!("  {n}: {why}\n"));
            }
        }
        if !self.skipped.is_empty() {
            s.push_str("not tried:\n");
            for (n, why) in &self.skipped {
                s.push_str(&format!("  {n}: {why}\n"));
            }
        }
        s.push_str(&format!(
            "\nhorizon: {:.2} s, {}\n",
            self.horizon.chosen, self.horizon.why
        ));
        s.push_str(&format!("metric: {}\n", self.metric));
        s
    }
}

/// Diagnose `log` against `params` (the job works on a copy of the log).
pub fn diagnose(log: &Log, params: &Params, opts: Options) -> Result<Report> {
    Ok(Job::new(log.clone(), params, opts)?.run())
}
