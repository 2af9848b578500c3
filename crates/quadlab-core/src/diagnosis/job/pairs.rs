//! Two weak rotors side by side, weighed against the causes that take their
//! place in a log that measures roll and pitch.
//!
//! With the angles measured the hover balance does not decide the rotors,
//! and the forward search leaves pairs out: a first round would take a
//! centre-of-mass offset with a thrust change (a weight taped near a motor)
//! for two weak rotors beside it, which tilt and lower the thrust alike.
//! Their place is taken the other way round too: two weak rotors are
//! chosen as a `com_offset` and then a `k`, `mass` or `inertia` change,
//! three causes for one. The two differ where the rotors' speeds part from
//! each other — the offset's moment r_c × T follows the total thrust, the
//! pair's δ₁ k ω₁² r₁ + δ₂ k ω₂² r₂ its own two rotors — which the
//! prediction windows of a flight see. So once the search has chosen an
//! offset with a further cause, the pairs are fitted to the baseline as
//! any candidate is (equation error, refined by prediction error) and
//! the best replaces the chosen causes where it is significant and
//! predicts the held-out windows better than all of them together, window
//! after window (a paired t of at least [`TIE_T`], as parsimony tells
//! causes apart; where the log cannot tell them apart the chosen causes
//! stand); the search then goes on from the pair.

use super::parsimony::TIE_T;
use super::{diverged, Job, Stage};
use crate::diagnosis::candidates::{self, Candidate};
use crate::diagnosis::report::CandidateResult;
use crate::diagnosis::stats::paired_t;
use crate::effects::{ComOffset, Effect, MotorImbalance};
use crate::par;

impl Job {
    /// Whether the held pairs are weighed now: the search has chosen a
    /// centre-of-mass offset and a further cause, and no pair yet.
    pub(super) fn pairs_due(&self) -> bool {
        !self.pairs.is_empty()
            && self.chosen.len() >= 2
            && self.chosen.iter().any(|c| c.name == ComOffset::NAME)
    }

    /// Weigh the held pairs against the chosen causes; where the best
    /// replaces them, the search goes on from it (`Stage::Candidates`),
    /// else to the report.
    pub(super) fn weigh_pairs(&mut self) {
        let pairs = std::mem::take(&mut self.pairs);
        let labels: Vec<String> = pairs.iter().map(Candidate::label).collect();
        self.skipped.retain(|(n, _)| !labels.contains(n));
        let chosen_error = self.current_cv.total();
        let chosen_windows = self.current_cv.by_window();
        let names = self.chosen_names();
        let saved = (
            std::mem::take(&mut self.current),
            std::mem::take(&mut self.current_cv),
            std::mem::take(&mut self.train_cost),
            std::mem::take(&mut self.eq_current),
        );
        self.current = vec![self.base.clone(); self.eng.folds];
        self.current_cv = self.baseline_cv.clone();
        self.train_cost = self.train_costs();
        self.eq_current = self.eq_block_errors(None);
        // With the paired t of the chosen causes' errors against its: better
        // window after window, as parsimony tells causes apart; where the
        // log cannot tell them apart, the chosen causes stand.
        let best = self
            .best_pair(&pairs)
            .map(|b| (paired_t(&chosen_windows, &b.per_window), b));
        match best {
            Some((t, b))
                if self.significant(&b) && b.heldout_error < chosen_error && t >= TIE_T =>
            {
                self.replace_chosen(b, &names, (chosen_error, t));
            }
            other => {
                (
                    self.current,
                    self.current_cv,
                    self.train_cost,
                    self.eq_current,
                ) = saved;
                if let Some((t, b)) = other {
                    self.dropped.push((
                        b.label.clone(),
                        format!(
                            "weighed against {names} together: it does not predict the held-out windows better window after window (error {:.3} against {:.3}, a paired t of {t:.2} where {TIE_T} is needed){}",
                            b.heldout_error,
                            chosen_error,
                            if self.significant(&b) { "" } else { ", and it is not significant alone" }
                        ),
                    ));
                }
                self.stage = Stage::Report;
            }
        }
    }

    /// The chosen causes' names, as a sentence lists them.
    fn chosen_names(&self) -> String {
        let n: Vec<&str> = self.chosen.iter().map(|c| c.name.as_str()).collect();
        match n.split_last() {
            Some((last, rest)) if !rest.is_empty() => format!("{} and {last}", rest.join(", ")),
            _ => n.join(""),
        }
    }

    /// The pair that predicts the held-out windows best, fitted on the
    /// baseline and refined by prediction error fold by fold.
    fn best_pair(&self, pairs: &[Candidate]) -> Option<CandidateResult> {
        let fits = par::map(pairs, |c| self.fit(c));
        let best = pairs
            .iter()
            .zip(fits)
            .filter_map(|(c, f)| f.map(|f| self.score_fitted(c, f)))
            .filter(|r| !diverged(r))
            .min_by(|a, b| a.heldout_error.total_cmp(&b.heldout_error))?;
        let folds: Vec<usize> = (0..self.eng.folds).collect();
        let thetas = par::map(&folds, |&f| {
            self.refine_fold_from(&best.cand, &best.thetas[f], f)
        });
        Some(self.noise_free_result(self.score(&best.cand, thetas)))
    }

    /// Put pair `b` (fitted on the baseline) in place of the chosen causes,
    /// whose names are `names`, and whose held-out error and paired t
    /// against `b` are `chosen`, and go on searching from it.
    fn replace_chosen(&mut self, b: CandidateResult, names: &str, chosen: (f64, f64)) {
        let (chosen_error, t) = chosen;
        for f in 0..self.eng.folds {
            self.current[f] = b.cand.apply(&self.base, &b.thetas[f]);
        }
        self.current_cv = self.cv_errors(None);
        self.train_cost = self.train_costs();
        self.eq_current = self.eq_block_errors(None);
        for c in std::mem::take(&mut self.chosen) {
            self.dropped.push((
                c.label.clone(),
                format!(
                    "{} predicts the held-out windows better alone than {names} together (error {:.3} against {:.3}, a paired t of {t:.2}) and takes their place",
                    b.label, b.heldout_error, chosen_error
                ),
            ));
        }
        self.replaced = Some(format!(
            " Two weak rotors side by side predict the held-out windows better alone than {names} together (error {:.3} against {:.3}, a paired t of {t:.2}), and take their place: at hover the two look alike, and they part where the rotors' speeds part from each other.",
            b.heldout_error, chosen_error
        ));
        // The ties settled so far were among the causes replaced.
        self.ties.clear();
        self.chosen.push(b);
        self.cands = candidates::candidates(&self.eng.log, &self.eng.series, &self.base).0;
        self.cands.retain(|c| c.name != MotorImbalance::NAME);
        self.stage = Stage::Candidates;
        self.next_cand = 0;
    }
}
