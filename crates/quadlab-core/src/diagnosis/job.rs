//! The staged diagnosis: [`Job`] runs one stage per call (the baseline,
//! each candidate, the refinement of the best, the search for a further
//! effect, the report), so the page can show progress without freezing.
//! How a candidate is fitted and scored is in `fitting`; how the report is
//! put together from the job's state, in `summary`.

mod fitting;
mod input_noise;
mod pairs;
mod parsimony;
mod shares;
mod summary;

pub use shares::{fits_from_wire, fits_to_wire, Fitted, Share};

use super::candidates::{self, Candidate};
use super::engine::{Engine, Errors};
use super::log::Log;
use super::report::{CandidateResult, Report};
use super::windows;
use crate::error::Result;
use crate::model::Params;
use std::sync::Arc;

/// Settings of a diagnosis.
#[derive(Clone, Debug)]
pub struct Options {
    /// Prediction horizon (s); default 1 s.
    pub horizon: Option<f64>,
    /// Folds of the cross-validation over windows.
    pub folds: usize,
    /// Score (held-out likelihood ratio, without the one window it improves
    /// most, of the predictions or of the equation error) a candidate must
    /// exceed.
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

/// A baseline error (in noise units) well beyond the noise: an RMS of
/// three times the noise over the windows of a log.
const UNEXPLAINED_NOISE: f64 = 3.0;

/// Whether a candidate names a cause: it lowers the held-out prediction
/// error, it beats the noise on held-out data even without its best window
/// or block — in the predictions or in the equation error — its value is
/// not at a bound of what is plausible for the vehicle, and its change is
/// beyond the vehicle's own scatter where that is known
/// ([`crate::effects::Spec::spread`]).
///
/// The two held-out errors see a weak effect differently. A prediction
/// window's error grows with its length, so a short log holds few windows
/// that show it, each one sample of the score; the equation error needs no
/// prediction, so the same log holds a block every 0.2–0.6 s
/// (`engine/eq_held_out.rs`): an input delay of 2 ms, or a motor time
/// constant of 3 ms, in 15 s of flight scores 10–60 there and under 6 in
/// the windows. Either score must pass the same threshold, and the
/// prediction gain must be there too: the equation error alone reads the
/// accelerations through smoothed derivatives.
///
/// The equation error judges only where the model the candidate is added
/// to predicts the held-out windows within [`UNEXPLAINED_NOISE`] times the
/// noise: there its blocks' errors are mostly noise, independent from
/// block to block, as the score assumes. Where the model misses by more,
/// the blocks carry the structure of what it misses, which any flexible
/// law absorbs a little of on held-out data too, and the score counts
/// that as evidence many times over (on real Crazyflie flights a motor lag
/// of 0.06–0.3 s scores 10–35 there in every condition, normal flights
/// included, for 2–5 % of the prediction error). A weak effect is one
/// near the noise: it is in the first case.
fn significant(o: &Options, r: &CandidateResult) -> bool {
    let eq = r.eq_judges && r.eq_robust_score > o.significance;
    (r.robust_score > o.significance || eq)
        && r.gain > o.min_gain
        && !r.at_bound
        && !r.within_spread
        && !r.input_noise
}

/// Whether a candidate's fit left physics: a held-out error that is not a
/// number, or ten times the error without it.
fn diverged(r: &CandidateResult) -> bool {
    !r.heldout_error.is_finite() || r.gain < -9.0
}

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
    /// Two weak rotors side by side, weighed against the causes that take
    /// their place once those are chosen (`pairs`).
    pairs: Vec<Candidate>,
    skipped: Vec<(String, String)>,
    /// Candidates tried and dropped, with the reason.
    dropped: Vec<(String, String)>,
    stage: Stage,
    /// The model so far (baseline plus chosen effects), one per fold (the
    /// chosen effects fitted without that fold).
    current: Vec<Params>,
    /// Cross-validated errors of `current` and of the baseline.
    current_cv: Errors,
    /// The held-out equation error of `current`, by block.
    eq_current: Vec<f64>,
    baseline_cv: Errors,
    chosen: Vec<CandidateResult>,
    round: Vec<CandidateResult>,
    first_round: Vec<CandidateResult>,
    next_cand: usize,
    report: Option<Report>,
    eq_base: Vec<f64>,
    /// The ties parsimony settled, one per round that had one.
    ties: Vec<parsimony::Tie>,
    /// Where a pair of weak rotors took the place of the causes chosen
    /// first (`pairs`), the explanation's sentence that says so.
    replaced: Option<String>,
    /// This round's causes of the vehicle where noisy measured rotor speeds
    /// drive the model: each one's values per fold corrected for the noise
    /// (SIMEX, `input_noise.rs`), which the model takes once it is chosen.
    noise_free_values: Vec<(String, Vec<Vec<f64>>)>,
    /// Per fold, the prediction cost of `current` on the fold's training
    /// windows (what a baseline value's fit is checked against).
    train_cost: Vec<f64>,
    /// In the refinement: how many of the round's best it refines, once
    /// they are ranked.
    refining: Option<usize>,
    /// What a replica must agree on ([`Job::fingerprint`]).
    fingerprint: u64,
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
        let pairs = candidates::held_pairs(log, &eng.series, base);
        let eq_base = eng.eq_residuals(base, None);
        let fingerprint = shares::fingerprint_of(&eng, &eq_base);
        let folds = eng.folds;
        Ok(Job {
            opts,
            eq_base,
            eng,
            base: base.clone(),
            cands,
            pairs,
            skipped,
            dropped: Vec::new(),
            stage: Stage::Baseline,
            current: vec![base.clone(); folds],
            current_cv: Errors::default(),
            eq_current: Vec::new(),
            baseline_cv: Errors::default(),
            chosen: Vec::new(),
            round: Vec::new(),
            first_round: Vec::new(),
            next_cand: 0,
            report: None,
            ties: Vec::new(),
            replaced: None,
            noise_free_values: Vec::new(),
            train_cost: Vec::new(),
            refining: None,
            fingerprint,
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

    fn significant(&self, r: &CandidateResult) -> bool {
        significant(&self.opts, r)
    }

    /// The round's results by held-out error, one per set of rotors, and
    /// how many of the best are refined.
    fn rank_round(&mut self) -> usize {
        self.round
            .sort_by(|a, b| a.heldout_error.total_cmp(&b.heldout_error));
        // One motor_imbalance entry of one rotor, the best, one of
        // two rotors side by side and one of two opposite, so that
        // the simpler one can be named when a pair predicts no
        // better (parsimony), and a pair within the spread of
        // healthy rotors does not hide one beyond it.
        let mut seen = Vec::new();
        self.round.retain(|r| match candidates::rotor_set(&r.cand) {
            Some(set) if seen.contains(&set) => false,
            Some(set) => {
                seen.push(set);
                true
            }
            None => true,
        });
        self.opts.refine.min(self.round.len())
    }

    /// The refined round, best first: the causes that qualify, then the
    /// plausible rest, then the fits that ended at a bound; parsimony then
    /// settles a tie. The round is over. The first `refined` of the round
    /// were refined by prediction error.
    fn order_round(&mut self, refined: usize) {
        self.mark_input_noise(refined);
        let opts = self.opts.clone();
        let sig = |r: &CandidateResult| significant(&opts, r);
        self.round.sort_by(|a, b| {
            sig(b)
                .cmp(&sig(a))
                .then(a.at_bound.cmp(&b.at_bound))
                .then(a.within_spread.cmp(&b.within_spread))
                .then(a.heldout_error.total_cmp(&b.heldout_error))
        });
        parsimony::resolved_rotor_first(&mut self.round, sig);
        if let Some((i, tie)) = parsimony::simplest_tied(&self.round, sig) {
            let r = self.round.remove(i);
            self.round.insert(0, r);
            self.ties.push(tie);
        }
        self.stage = Stage::Next;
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

    /// The forward search is over: weigh the held pairs where they are
    /// due ([`pairs`]), else report.
    fn end_search(&mut self) {
        if self.pairs_due() {
            self.weigh_pairs();
        } else {
            self.stage = Stage::Report;
        }
    }

    /// Run one stage; true when the report is ready.
    pub fn step(&mut self) -> bool {
        match self.stage {
            Stage::Baseline => {
                self.baseline_cv = self.cv_errors(None);
                self.current_cv = self.baseline_cv.clone();
                self.eq_current = self.eq_block_errors(None);
                self.train_cost = self.train_costs();
                self.stage = Stage::Candidates;
                self.next_cand = 0;
            }
            Stage::Candidates => {
                if self.next_cand < self.cands.len() {
                    self.try_batch();
                } else {
                    self.stage = Stage::Refine;
                }
            }
            Stage::Refine => match self.refining.take() {
                None => self.refining = Some(self.rank_round()),
                Some(k) => {
                    self.refine_best(k);
                    self.order_round(k);
                }
            },
            Stage::Next => {
                let mut round = std::mem::take(&mut self.round);
                // Folds can agree on a change that every window together
                // puts within the spread of the vehicle's own scatter.
                if let Some(r) = round.first_mut() {
                    if self.significant(r) && self.within_spread_on_all_windows(r) {
                        r.within_spread = true;
                    }
                }
                if self.chosen.is_empty() {
                    self.first_round = round.clone();
                }
                let best = round.first().filter(|r| self.significant(r)).cloned();
                match best {
                    Some(b) if self.chosen.len() < self.opts.max_effects => {
                        let b = self.at_noise_free_values(b);
                        for f in 0..self.eng.folds {
                            self.current[f] = b.cand.apply(&self.current[f], &b.thetas[f]);
                        }
                        self.current_cv = self.cv_errors(None);
                        self.eq_current = self.eq_block_errors(None);
                        self.train_cost = self.train_costs();
                        self.cands.retain(|c| c.name != b.name);
                        self.chosen.push(b);
                        if self.chosen.len() < self.opts.max_effects && !self.cands.is_empty() {
                            self.stage = Stage::Candidates;
                            self.next_cand = 0;
                        } else {
                            self.end_search();
                        }
                    }
                    _ => self.end_search(),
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
}

#[cfg(test)]
mod tests {
    use super::parsimony::tests::{result, windows};
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn the_held_out_equation_error_names_a_cause_only_where_the_model_is_near_the_noise() {
        let o = Options::default();
        // Too few windows show it; the equation error's blocks do.
        let mut r = result("input_delay", 1, &windows(1.0, 0.01, 0));
        (r.robust_score, r.eq_robust_score, r.gain) = (3.0, 20.0, 0.2);
        assert!(
            !significant(&o, &r),
            "the equation error does not judge here"
        );
        r.eq_judges = true;
        assert!(significant(&o, &r));
        // It still needs the predictions' gain, and a plausible value.
        r.gain = 0.01;
        assert!(!significant(&o, &r));
        r.gain = 0.2;
        r.at_bound = true;
        assert!(!significant(&o, &r));
        // Neither score beats the noise.
        r.at_bound = false;
        r.eq_robust_score = 7.9;
        assert!(!significant(&o, &r));
    }
}
