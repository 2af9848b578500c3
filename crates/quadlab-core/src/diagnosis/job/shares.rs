//! The work of a diagnosis shared out among replicas of its job.
//!
//! Trying the candidates of a round, then refining the best of them, is
//! most of a diagnosis, and each candidate is independent of the others.
//! Natively the job spreads them over the machine's cores itself
//! ([`crate::par`]). The page has one thread per Web Worker and no memory
//! shared between them, so it builds the same job in a helper worker (a
//! replica: the same log, baseline and options give the same engine, bit
//! for bit, which [`Job::fingerprint`] checks) and hands it a [`Share`] of
//! the work open ([`Job::open_work`]): the causes chosen so far with their
//! values per fold, the labels of its candidates and, for a refinement, the
//! values each starts from. The replica's [`Fitted`] come back, and
//! [`Job::close_work`] scores each in the job's order, as the job would
//! have alone: the report is the same, bit for bit (tested). What follows
//! a round runs in the job itself: where noisy measured rotor speeds drive
//! the model, that is the SIMEX refits of its causes (`input_noise.rs`).
//!
//! Between threads a share and its fits travel as JSON whose numbers are
//! the f64s' bits (u64), so that every value arrives exactly, infinities
//! and not-a-numbers too.

use super::{Candidate, Job, Stage};
use crate::diagnosis::engine::{Engine, Errors};
use serde_json::{json, Value};

/// One candidate's fit, whichever replica made it: its values per fold and
/// the cross-validated errors of the model with it.
#[derive(Clone, Debug)]
pub struct Fitted {
    pub thetas: Vec<Vec<f64>>,
    pub cv: Errors,
}

/// What a replica needs to do part of the open work: the causes chosen
/// before it, each with its values per fold, and the labels of its
/// candidates, to fit (a round) or to refine from `starts`.
#[derive(Clone, Debug, PartialEq)]
pub struct Share {
    /// The job's [`Job::fingerprint`]: the replica must have the same.
    pub fingerprint: u64,
    pub chosen: Vec<(String, Vec<Vec<f64>>)>,
    pub labels: Vec<String>,
    /// For a refinement, the values per fold each label starts from;
    /// empty for a round.
    pub starts: Vec<Vec<Vec<f64>>>,
}

impl Job {
    /// The work open that replicas can share, each piece with its label and
    /// its cost: the round's candidates not tried yet (their starts, as
    /// [`crate::par::map_heaviest_first`] weighs them), or the round's
    /// best, ranked, to refine (a refinement per fold).
    pub fn open_work(&self) -> Option<Vec<(String, usize)>> {
        match (self.stage, self.refining) {
            (Stage::Candidates, _) if self.next_cand < self.cands.len() => {
                let rest = &self.cands[self.next_cand..];
                Some(rest.iter().map(|c| (c.label(), c.starts().len())).collect())
            }
            (Stage::Refine, Some(k)) => {
                let best = &self.round[..k];
                Some(
                    best.iter()
                        .map(|r| (r.cand.label(), self.eng.folds))
                        .collect(),
                )
            }
            _ => None,
        }
    }

    /// A share of the open work: `labels`, on top of the causes chosen so
    /// far.
    pub fn share(&self, labels: Vec<String>) -> Share {
        let chosen = self
            .chosen
            .iter()
            .map(|c| (c.cand.label(), c.thetas.clone()));
        let starts = match self.refining {
            Some(k) => labels
                .iter()
                .filter_map(|l| self.round[..k].iter().find(|r| r.cand.label() == *l))
                .map(|r| r.thetas.clone())
                .collect(),
            None => Vec::new(),
        };
        Share {
            fingerprint: self.fingerprint(),
            chosen: chosen.collect(),
            labels,
            starts,
        }
    }

    /// What a replica must agree on: its windows, their folds and the bits
    /// of the baseline's equation error (computed once, in [`Job::new`]).
    pub fn fingerprint(&self) -> u64 {
        self.fingerprint
    }

    /// Do a share, as a replica: the model becomes the baseline with the
    /// share's chosen causes, then each of its candidates is fitted or
    /// refined, in the share's order. A share of another job (its
    /// fingerprint) or with a label this job does not know is refused.
    pub fn fit_share(&mut self, share: &Share) -> Result<Vec<Option<Fitted>>, String> {
        if share.fingerprint != self.fingerprint() {
            return Err("the helper's job differs from the page's (fingerprint)".into());
        }
        self.current = self.with_chosen(&share.chosen)?;
        self.train_cost = self.train_costs();
        let mut fits = Vec::with_capacity(share.labels.len());
        for (i, label) in share.labels.iter().enumerate() {
            let c = self.candidate(label)?;
            let fit = match share.starts.get(i) {
                Some(start) if start.len() == self.eng.folds => Some(self.refined(&c, start)),
                Some(_) => return Err(format!("{label}: not one start per fold")),
                None => self.fit(&c),
            };
            fits.push(fit);
        }
        Ok(fits)
    }

    /// The baseline with `chosen` applied in order, one model per fold.
    fn with_chosen(
        &self,
        chosen: &[(String, Vec<Vec<f64>>)],
    ) -> Result<Vec<crate::Params>, String> {
        let mut current = vec![self.base.clone(); self.eng.folds];
        for (label, thetas) in chosen {
            let c = self.candidate(label)?;
            if thetas.len() != current.len() {
                return Err(format!(
                    "{label}: {} folds, not {}",
                    thetas.len(),
                    current.len()
                ));
            }
            for (p, th) in current.iter_mut().zip(thetas) {
                *p = c.apply(p, th);
            }
        }
        Ok(current)
    }

    /// The candidate of this job labelled `label`: of its rounds, or a
    /// pair it holds back (`pairs`), which a job may have chosen in place
    /// of other causes.
    fn candidate(&self, label: &str) -> Result<Candidate, String> {
        self.cands
            .iter()
            .chain(&self.pairs)
            .find(|c| c.label() == label)
            .cloned()
            .ok_or_else(|| format!("no candidate {label:?} in the helper's job"))
    }

    /// `cand` refined fold by fold from `start`, and cross-validated.
    fn refined(&self, cand: &Candidate, start: &[Vec<f64>]) -> Fitted {
        let thetas: Vec<Vec<f64>> = (0..self.eng.folds)
            .map(|f| self.refine_fold_from(cand, &start[f], f))
            .collect();
        let cv = self.cv_errors(Some((cand, &thetas)));
        Fitted { thetas, cv }
    }

    /// Do the open work's piece `label` here (the job's own part of shared
    /// work); None when the work has no such piece.
    pub fn fit_label(&self, label: &str) -> Option<Option<Fitted>> {
        match (self.stage, self.refining) {
            (Stage::Candidates, _) => {
                let rest = self.cands.get(self.next_cand..)?;
                rest.iter()
                    .find(|c| c.label() == label)
                    .map(|c| self.fit(c))
            }
            (Stage::Refine, Some(k)) => {
                let r = self.round[..k].iter().find(|r| r.cand.label() == label)?;
                Some(Some(self.refined(&r.cand, &r.thetas)))
            }
            _ => None,
        }
    }

    /// Close the open work with the fits made, here or by replicas, by
    /// label: each is scored and kept (or dropped) in the job's order, and
    /// a piece whose fit is not among them is done here. The job then goes
    /// on as [`Job::step`] would.
    pub fn close_work(&mut self, mut fits: Vec<(String, Option<Fitted>)>) {
        let mut take = |label: &str| {
            let i = fits.iter().position(|(l, _)| l == label)?;
            Some(fits.swap_remove(i).1)
        };
        match (self.stage, self.refining) {
            (Stage::Candidates, _) if self.next_cand < self.cands.len() => {
                let rest = self.cands[self.next_cand..].to_vec();
                for c in &rest {
                    let fitted = take(&c.label()).unwrap_or_else(|| self.fit(c));
                    self.take_fitted(c, fitted);
                }
                self.next_cand = self.cands.len();
            }
            (Stage::Refine, Some(k)) => {
                for i in 0..k {
                    let (cand, start) = (self.round[i].cand.clone(), &self.round[i].thetas);
                    let fitted = take(&cand.label()).flatten();
                    let fitted = fitted.unwrap_or_else(|| self.refined(&cand, start));
                    self.round[i] = self.score_fitted(&cand, fitted);
                }
                self.refining = None;
                self.order_round(k);
            }
            _ => {}
        }
    }
}

/// The [`Job::fingerprint`] of an engine and its baseline's equation error
/// (FNV-1a; the candidates are found by label).
pub(super) fn fingerprint_of(eng: &Engine, eq_base: &[f64]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |bytes: &[u8]| {
        for &b in bytes {
            h = (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3);
        }
    };
    for (&(a, b), &f) in eng.windows.iter().zip(&eng.fold) {
        for n in [a, b, f] {
            eat(&(n as u64).to_le_bytes());
        }
    }
    for v in eq_base {
        eat(&v.to_bits().to_le_bytes());
    }
    h
}

/// f64s as their bits.
fn bits(v: &[f64]) -> Value {
    v.iter().map(|x| x.to_bits()).collect()
}

/// f64s from an array of their bits.
fn of_bits(v: &Value) -> Option<Vec<f64>> {
    let a = v.as_array()?;
    a.iter().map(|x| x.as_u64().map(f64::from_bits)).collect()
}

/// f64s from their bits at `key` of `v`.
fn from_bits(v: &Value, key: &str) -> Result<Vec<f64>, String> {
    v.get(key)
        .and_then(of_bits)
        .ok_or_else(|| format!("{key:?}: not an array of f64 bits"))
}

/// Unsigned integers at `key` of `v`.
fn counts(v: &Value, key: &str) -> Result<Vec<usize>, String> {
    let a = v.get(key).and_then(Value::as_array);
    let a = a.ok_or_else(|| format!("missing array {key:?}"))?;
    a.iter()
        .map(|x| x.as_u64().and_then(|n| usize::try_from(n).ok()))
        .collect::<Option<_>>()
        .ok_or_else(|| format!("{key:?}: not counts"))
}

/// Values per fold (an array of arrays of bits).
fn folds_of(v: &Value) -> Result<Vec<Vec<f64>>, String> {
    let a = v.as_array().ok_or("values per fold: not an array")?;
    a.iter()
        .map(|f| of_bits(f).ok_or_else(|| "values per fold: not f64 bits".to_string()))
        .collect()
}

fn fold_bits(thetas: &[Vec<f64>]) -> Value {
    thetas.iter().map(|t| bits(t)).collect()
}

/// Twelve values at `key`.
fn twelve<T: Copy + Default>(v: Vec<T>, key: &str) -> Result<[T; 12], String> {
    <[T; 12]>::try_from(v).map_err(|_| format!("{key:?}: not 12 values"))
}

impl Errors {
    fn to_wire(&self) -> Value {
        let (w, e): (Vec<usize>, Vec<f64>) = self.per_window.iter().copied().unzip();
        json!({ "w": w, "e": bits(&e), "sse": bits(&self.sse), "n": self.n, "nsse": bits(&self.nsse) })
    }

    fn from_wire(v: &Value) -> Result<Errors, String> {
        let (w, e) = (counts(v, "w")?, from_bits(v, "e")?);
        if w.len() != e.len() {
            return Err("per-window errors: windows and errors differ in number".into());
        }
        Ok(Errors {
            per_window: w.into_iter().zip(e).collect(),
            sse: twelve(from_bits(v, "sse")?, "sse")?,
            n: twelve(counts(v, "n")?, "n")?,
            nsse: twelve(from_bits(v, "nsse")?, "nsse")?,
        })
    }
}

impl Share {
    /// The share as the JSON that crosses to a replica.
    pub fn to_wire(&self) -> String {
        let chosen: Vec<Value> = self
            .chosen
            .iter()
            .map(|(l, th)| json!({ "label": l, "thetas": fold_bits(th) }))
            .collect();
        let starts: Vec<Value> = self.starts.iter().map(|s| fold_bits(s)).collect();
        let v = json!({ "fingerprint": self.fingerprint, "chosen": chosen, "labels": self.labels, "starts": starts });
        v.to_string()
    }

    /// A share from [`Share::to_wire`]'s JSON.
    pub fn from_wire(text: &str) -> Result<Share, String> {
        let v: Value = serde_json::from_str(text).map_err(|e| format!("share: {e}"))?;
        let fingerprint = v.get("fingerprint").and_then(Value::as_u64);
        let chosen = v.get("chosen").and_then(Value::as_array);
        let labels = v.get("labels").and_then(Value::as_array);
        let (Some(fingerprint), Some(chosen), Some(labels)) = (fingerprint, chosen, labels) else {
            return Err("share: needs fingerprint, chosen and labels".into());
        };
        let chosen = chosen
            .iter()
            .map(|c| {
                let label = c
                    .get("label")
                    .and_then(Value::as_str)
                    .ok_or("share: a label")?;
                Ok((
                    label.to_string(),
                    folds_of(c.get("thetas").unwrap_or(&Value::Null))?,
                ))
            })
            .collect::<Result<_, String>>()?;
        let labels = labels
            .iter()
            .map(|l| l.as_str().map(str::to_string).ok_or("share: a label"))
            .collect::<Result<_, _>>()?;
        let starts = match v.get("starts").and_then(Value::as_array) {
            Some(a) => a.iter().map(folds_of).collect::<Result<_, _>>()?,
            None => Vec::new(),
        };
        Ok(Share {
            fingerprint,
            chosen,
            labels,
            starts,
        })
    }
}

/// A replica's fits as the JSON that crosses back (null: no fit).
pub fn fits_to_wire(fits: &[Option<Fitted>]) -> String {
    let v: Vec<Value> = fits
        .iter()
        .map(|f| match f {
            Some(f) => json!({ "thetas": fold_bits(&f.thetas), "cv": f.cv.to_wire() }),
            None => Value::Null,
        })
        .collect();
    Value::from(v).to_string()
}

/// Fits from [`fits_to_wire`]'s JSON.
pub fn fits_from_wire(text: &str) -> Result<Vec<Option<Fitted>>, String> {
    let v: Value = serde_json::from_str(text).map_err(|e| format!("fits: {e}"))?;
    let a = v.as_array().ok_or("fits: not an array")?;
    a.iter()
        .map(|f| {
            if f.is_null() {
                return Ok(None);
            }
            let thetas = folds_of(f.get("thetas").unwrap_or(&Value::Null))?;
            let cv = Errors::from_wire(f.get("cv").unwrap_or(&Value::Null))?;
            Ok(Some(Fitted { thetas, cv }))
        })
        .collect()
}
