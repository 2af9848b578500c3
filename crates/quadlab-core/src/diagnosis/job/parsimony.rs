//! Parsimony: among causes the held-out data cannot tell apart, the one
//! with the fewest fitted parameters.
//!
//! Two candidates scored on the same held-out windows are told apart by a
//! paired test of their per-window errors, as forecasts are compared
//! (Diebold & Mariano 1995): the t-statistic of the per-window log error
//! ratios (`stats::paired_t`). When the candidate of lowest held-out error
//! is not better than another significant one with t ≥ 2 (a two-sided 5 %
//! test), the data favour neither, and a cause with more parameters has
//! bought nothing with them: the verdict takes the one with fewer (a
//! variant chosen from several, as the rotor of `motor_imbalance`, counts
//! its choice as one). Equal
//! counts keep the lower held-out error, and the report says which causes
//! the log cannot tell apart.
//!
//! The case it settles is the commonest on real flights: a thrust
//! coefficient 11 % too low in the parameters file is, near hover, as well
//! explained by a constant vertical "wind" (three components) as by the one
//! number that is wrong.
//!
//! Its kin, [`resolved_rotor_first`]: a pair of weak rotors one of whose
//! changes the log does not resolve from a healthy rotor gives way to its
//! other rotor alone, where that one is a cause.

use crate::diagnosis::candidates::{pair_of, rotor_set, RotorSet};
use crate::diagnosis::report::{Alike, CandidateResult};
use crate::diagnosis::stats::paired_t;

/// A pair of weak rotors first in `round` that names a change within the
/// spread of healthy rotors ([`crate::diagnosis::candidates::Candidate::names_an_unresolved_change`],
/// in its mean or in a fold) gives way to one of its two rotors alone where
/// that one is a cause: the pair's other change is not resolved from a
/// healthy rotor, and the one rotor names what the log does resolve (a
/// single cut propeller, not it and a healthy neighbour). Where no single
/// rotor is a cause the pair stays, its second change reported as fitted.
/// True when it moved one.
pub fn resolved_rotor_first(
    round: &mut [CandidateResult],
    significant: impl Fn(&CandidateResult) -> bool,
) -> bool {
    let Some(top) = round.first().filter(|r| significant(r)) else {
        return false;
    };
    let Some((a, b)) = pair_of(&top.cand) else {
        return false;
    };
    let unresolved = std::iter::once(&top.theta)
        .chain(&top.thetas)
        .any(|t| top.cand.names_an_unresolved_change(t));
    if !unresolved {
        return false;
    }
    let one_of_them = |r: &CandidateResult| {
        rotor_set(&r.cand) == Some(RotorSet::One)
            && [a, b].contains(&(r.cand.spec.template[0] as usize))
            && significant(r)
    };
    match round.iter().position(one_of_them) {
        Some(i) => {
            round[..=i].rotate_right(1);
            true
        }
        None => false,
    }
}

/// The paired t-statistic below which two candidates' held-out errors do
/// not differ (two-sided, 5 %).
pub const TIE_T: f64 = 2.0;

/// What a tie chose, to say in the explanation.
#[derive(Clone, Debug, PartialEq)]
pub struct Tie {
    /// The candidate chosen, and its number of fitted parameters.
    pub chosen: (String, usize),
    /// The one of lowest held-out error, its count, and the paired t of the
    /// chosen one's per-window errors against it; the chosen one itself
    /// when parsimony displaced none.
    pub best: (String, usize, f64),
    /// The other candidates the log cannot tell from the chosen one, each
    /// with the paired t of the chosen one's errors against its.
    pub alike: Vec<Alike>,
}

impl Tie {
    /// The explanation's sentences.
    pub fn sentence(&self) -> String {
        let mut s = String::new();
        if self.best.0 != self.chosen.0 {
            s.push_str(&format!(
                " {} predicts the held-out windows as well as {} (a paired t of {:.2} between their errors, below the {} a difference needs) with {} fitted parameter{} against {}: the simpler cause is named.",
                self.chosen.0,
                self.best.0,
                self.best.2,
                TIE_T,
                self.chosen.1,
                if self.chosen.1 == 1 { "" } else { "s" },
                self.best.1
            ));
        }
        if !self.alike.is_empty() {
            let names: Vec<String> = self
                .alike
                .iter()
                .map(|a| format!("{} (t = {:.2})", a.label, a.t))
                .collect();
            s.push_str(&format!(
                " {} also {} the held-out windows as well, within the t of {} a difference needs: the log cannot tell {} from {}.",
                names.join(" and "),
                if names.len() == 1 { "predicts" } else { "predict" },
                TIE_T,
                if names.len() == 1 { "it" } else { "them" },
                self.chosen.0,
            ));
        }
        s
    }
}

/// The number of parameters of a candidate the data chose: its fitted
/// components, for one variant of several (the rotor of
/// `motor_imbalance`, its `motor` key) the choice of the variant, and a
/// component tied to a fitted one by a ratio the log gave (the two rotors'
/// δ of a pair, from the hover balance).
fn count(r: &CandidateResult) -> usize {
    let s = &r.cand.spec;
    s.free.len() + usize::from(s.qualifier.is_some()) + usize::from(s.tie.is_some())
}

/// How much better `best`'s per-window held-out errors are than `r`'s:
/// the paired t of ln(E_r/E_best) over the windows.
fn t_against(best: &CandidateResult, r: &CandidateResult) -> f64 {
    paired_t(&r.per_window, &best.per_window)
}

/// The index in `round` (sorted significant first, then by held-out error)
/// of the candidate to name, the simplest significant one whose held-out
/// errors the first's do not beat by [`TIE_T`], and the tie it settled,
/// with the other significant candidates whose errors do not differ from
/// the named one's by [`TIE_T`] either way; None when the first is named
/// and none is that close to it.
pub fn simplest_tied(
    round: &[CandidateResult],
    significant: impl Fn(&CandidateResult) -> bool,
) -> Option<(usize, Tie)> {
    let best = round.first().filter(|r| significant(r))?;
    let pick = (0..round.len())
        .filter(|&i| i == 0 || (significant(&round[i]) && t_against(best, &round[i]) < TIE_T))
        .min_by(|&a, &b| {
            let (a, b) = (&round[a], &round[b]);
            count(a)
                .cmp(&count(b))
                .then(a.heldout_error.total_cmp(&b.heldout_error))
        })?;
    let chosen = &round[pick];
    let alike: Vec<Alike> = (1..round.len())
        .filter(|&i| i != pick && significant(&round[i]))
        .map(|i| Alike {
            name: round[i].name.clone(),
            label: round[i].label.clone(),
            t: t_against(chosen, &round[i]),
        })
        .filter(|a| a.t.abs() < TIE_T)
        .collect();
    (pick != 0 || !alike.is_empty()).then(|| {
        (
            pick,
            Tie {
                chosen: (chosen.label.clone(), count(chosen)),
                best: (best.label.clone(), count(best), t_against(best, chosen)),
                alike,
            },
        )
    })
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use crate::diagnosis::candidates::Candidate;
    use crate::effects::Spec;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    /// A candidate with `free` parameters whose held-out windows have the
    /// errors `per_window`.
    pub(in crate::diagnosis::job) fn result(
        name: &'static str,
        free: usize,
        per_window: &[f64],
    ) -> CandidateResult {
        let spec = Spec::uniform(free, 1.0, 0.0, 1.0, 0.5);
        CandidateResult {
            name: name.into(),
            label: name.into(),
            params: Default::default(),
            gain: 0.5,
            score: 100.0,
            robust_score: 100.0,
            eq_score: 0.0,
            eq_robust_score: 0.0,
            eq_judges: false,
            at_bound: false,
            within_spread: false,
            input_noise: false,
            consistency: 1.0,
            heldout_error: per_window.iter().sum(),
            per_window: per_window.to_vec(),
            evidence: None,
            alike: Vec::new(),
            theta: vec![0.5; free],
            thetas: vec![],
            cand: Candidate {
                name,
                param: None,
                spec,
            },
        }
    }

    fn sig(r: &CandidateResult) -> bool {
        r.robust_score > 8.0
    }

    /// Errors of 1 ± `wobble` over 12 windows, alternating in sign by `phase`.
    pub(in crate::diagnosis::job) fn windows(level: f64, wobble: f64, phase: usize) -> Vec<f64> {
        (0..12)
            .map(|i| {
                level
                    * (1.0
                        + if (i / (1 + phase)).is_multiple_of(2) {
                            wobble
                        } else {
                            -wobble
                        })
            })
            .collect()
    }

    #[test]
    fn a_three_parameter_cause_no_better_than_a_one_parameter_one_gives_way_to_it() {
        let round = [
            result("wind", 3, &windows(1.0, 0.01, 0)),
            result("mass", 1, &windows(1.001, 0.01, 1)),
            result("k", 1, &windows(1.002, 0.01, 2)),
        ];
        let (i, tie) = simplest_tied(&round, sig).unwrap();
        assert_eq!(i, 1, "of the two one-parameter causes, the lower error");
        assert_eq!(tie.chosen, ("mass".to_string(), 1));
        assert_eq!((tie.best.0.as_str(), tie.best.1), ("wind", 3));
        assert!(tie.best.2.abs() < TIE_T);
        assert_eq!(tie.alike.len(), 1);
        assert_eq!(tie.alike[0].name, "k");
        let s = tie.sentence();
        assert!(
            s.contains("mass predicts the held-out windows as well as wind"),
            "{s}"
        );
        assert!(s.contains("k (t = "), "{s}");
    }

    #[test]
    fn more_parameters_are_kept_where_they_beat_the_simpler_cause_in_window_after_window() {
        // Only 10 % better, but in every window.
        let round = [
            result("rotational_drag", 3, &windows(0.9, 0.01, 0)),
            result("bearing_friction", 1, &windows(1.0, 0.01, 0)),
        ];
        assert_eq!(simplest_tied(&round, sig), None);
    }

    #[test]
    fn equal_counts_keep_the_lower_error_and_say_the_log_cannot_tell_them_apart() {
        let round = [
            result("mass", 1, &windows(1.0, 0.01, 0)),
            result("k", 1, &windows(1.001, 0.01, 1)),
        ];
        let (i, tie) = simplest_tied(&round, sig).unwrap();
        assert_eq!(i, 0);
        let s = tie.sentence();
        assert!(!s.contains("simpler"), "{s}");
        assert!(s.contains("the log cannot tell it from mass"), "{s}");
    }

    #[test]
    fn the_named_cause_lists_in_its_json_the_causes_the_log_cannot_tell_from_it() {
        let round = [
            result("motor_lag", 1, &windows(1.0, 0.01, 0)),
            result("input_delay", 1, &windows(1.001, 0.01, 1)),
            result("wind", 3, &windows(0.5, 0.01, 2)),
        ];
        let (_, tie) = simplest_tied(&round[..2], sig).unwrap();
        let mut named = round[0].clone();
        named.alike = tie.alike.clone();
        let j = named.to_json();
        let alike = j["alike"].as_array().expect("an alike list");
        assert_eq!(alike.len(), 1);
        assert_eq!(alike[0]["name"], "input_delay");
        assert!(alike[0]["t"].as_f64().unwrap().abs() < TIE_T);
        // Beaten window after window: no look-alike, and no key.
        assert_eq!(
            simplest_tied(&[round[2].clone(), round[0].clone()], sig),
            None
        );
        assert!(round[2].to_json().get("alike").is_none());
    }

    #[test]
    fn a_candidate_that_is_not_significant_is_never_preferred_for_its_fewer_parameters() {
        let mut mass = result("mass", 1, &windows(1.0, 0.01, 1));
        mass.robust_score = 7.0;
        let round = [result("wind", 3, &windows(1.0, 0.01, 0)), mass];
        assert_eq!(simplest_tied(&round, sig), None);
        let mut alone = result("mass", 1, &windows(1.0, 0.01, 0));
        alone.robust_score = 3.0;
        assert_eq!(simplest_tied(&[alone], sig), None);
    }

    /// A `motor_imbalance` of `motor` (δ = −0.25) or, with `second`, of a
    /// pair along the hover balance, its second rotor tied at that ratio
    /// of the first's δ; significant or not.
    fn imbalance(motor: usize, second: Option<(usize, f64)>, significant: bool) -> CandidateResult {
        let mut r = result("motor_imbalance", 1, &windows(1.0, 0.01, 0));
        let mut spec = Spec::axes(5, &[1], 0.1, -0.9, 0.0, -0.1);
        spec.template[0] = motor as f64;
        if let Some((m, ratio)) = second {
            spec.template[2] = m as f64;
            spec.tie = Some((1, 3, ratio));
        }
        spec.spread = Some(0.1);
        r.cand.spec = spec;
        r.theta = vec![-0.25];
        r.label = format!("{motor} {second:?}");
        r.robust_score = if significant { 100.0 } else { 3.0 };
        r
    }

    #[test]
    fn a_pair_with_a_healthy_second_rotor_gives_way_to_its_first_rotor_alone() {
        let other = result("motor_lag", 1, &windows(1.0, 0.01, 1));
        // Rotor 2 at 0.2 of rotor 3's δ = −0.25: −0.05, within the spread.
        let mut round = [
            imbalance(3, Some((2, 0.2)), true),
            other.clone(),
            imbalance(3, None, true),
        ];
        assert!(resolved_rotor_first(&mut round, sig));
        let order: Vec<&str> = round.iter().map(|r| r.label.as_str()).collect();
        assert_eq!(order, ["3 None", "3 Some((2, 0.2))", "motor_lag"]);
    }

    #[test]
    fn a_pair_stays_where_both_rotors_are_resolved_or_no_single_rotor_is_a_cause() {
        // Rotor 2 at −0.2: beyond the spread; the pair names two changes.
        let mut both = [imbalance(3, Some((2, 0.8)), true), imbalance(3, None, true)];
        assert!(!resolved_rotor_first(&mut both, sig));
        assert_eq!(both[0].label, "3 Some((2, 0.8))");
        // Rotor 3 alone is not a cause, nor is a rotor outside the pair.
        let mut none = [
            imbalance(3, Some((2, 0.2)), true),
            imbalance(3, None, false),
            imbalance(1, None, true),
        ];
        assert!(!resolved_rotor_first(&mut none, sig));
        assert_eq!(none[0].label, "3 Some((2, 0.2))");
    }
}
