//! The report assembled from a finished job: the extended model (the
//! chosen effects fitted to every window), the verdict, the errors per
//! channel, the worst windows, the residual plot and the explanation.

use super::{Job, UNEXPLAINED_NOISE};
use crate::diagnosis::candidates::ROTOR_SPREAD;
use crate::diagnosis::engine::Errors;
use crate::diagnosis::log::{CHANNELS, UNITS};
use crate::diagnosis::report::{
    cause_sentence, fmt_params, unexplained_sentence, CandidateResult, ChannelError, Report,
    ResidualSeries, WorstWindow,
};
use crate::diagnosis::residual;
use crate::model::Params;

impl Job {
    pub(super) fn build_report(&self) -> Report {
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
        let (mut extended, thetas, fits) = self.all_window_fits();
        let mut effects: Vec<CandidateResult> = Vec::new();
        let mut corrected = String::new();
        for ((c, theta), fit) in self.chosen.iter().zip(thetas).zip(fits) {
            if theta != fit {
                corrected.push_str(&format!(
                    " The value of {} is corrected for the noise of the measured rotor speeds that drive the model, which shrinks a fit toward a weaker answer (errors in variables): {} with the speeds as logged, {} extrapolated to noise-free speeds (SIMEX: fitted again with as much noise added).",
                    c.label,
                    fmt_params(&c.cand.params_json(&fit)),
                    fmt_params(&c.cand.params_json(&theta))
                ));
            }
            let mut c = c.clone();
            c.theta = theta;
            c.params = c.cand.params_json(&c.theta);
            c.at_bound = c.cand.at_bound(&c.theta);
            c.within_spread = c.cand.within_spread(&c.theta);
            c.evidence = self.evidence(&c);
            c.alike = self
                .ties
                .iter()
                .filter(|t| t.chosen.0 == c.label)
                .flat_map(|t| t.alike.iter().cloned())
                .collect();
            effects.push(c);
        }
        for r in &self.first_round {
            if !effects.iter().any(|e| e.name == r.name) {
                effects.push(r.clone());
            }
        }
        let (residual_t, residuals, ext_all) = self.residual_plot(&extended);
        let residual =
            (base_e >= UNEXPLAINED_NOISE).then(|| residual::locate(eng, &extended, &ext_all));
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
        let mut explanation = self.explain(&effects, base_e, ext_e);
        explanation.push_str(&corrected);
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

    /// The plotted residuals of the baseline and the extended model, and
    /// the extended model's errors over every window.
    fn residual_plot(&self, extended: &Params) -> (Vec<f64>, Vec<ResidualSeries>, Errors) {
        let eng = &self.eng;
        // The two simulations of the whole log are independent: one a core.
        let mut both = crate::par::map(&[&self.base, extended], |p| eng.residual_series(p));
        let (e, ext_all) = both.pop().unwrap_or_default();
        let (b, _) = both.pop().unwrap_or_default();
        let step = b.len().div_ceil(600).max(1);
        let t: Vec<f64> = b.iter().step_by(step).map(|(t, _)| *t).collect();
        let mut out = Vec::new();
        for (k, &c) in eng.channels.iter().enumerate() {
            let bb: Vec<f64> = b.iter().step_by(step).map(|(_, r)| r[k]).collect();
            let ee: Vec<f64> = e.iter().step_by(step).map(|(_, r)| r[k]).collect();
            out.push((CHANNELS[c], bb, ee));
        }
        (t, out, ext_all)
    }

    /// How a report without a cause ends, by what the baseline's error
    /// `base_e` (in noise units) is: within the noise; beyond it and worse
    /// than holding the state (`unexplained`, whose sentence follows); or
    /// beyond it where the model predicts better than holding the state
    /// (no candidate helps beyond chance) or not (what the log cannot
    /// resolve: an attitude it does not measure, the state each window
    /// starts from).
    fn none_reason(&self, base_e: f64) -> String {
        if base_e < UNEXPLAINED_NOISE {
            return ", so the model explains the log to within its noise.".into();
        }
        let ch = &self.eng.choice;
        let at = ch.tried.iter().find(|t| t.horizon == ch.chosen);
        let Some(t) = at.filter(|_| !self.unexplained(base_e)) else {
            return ".".into();
        };
        let (h, m, hold) = (t.horizon, t.model, t.hold);
        if m < hold {
            format!(". The baseline's error is {base_e:.1} times the noise, and at {h} s the model predicts the log better than holding its measured state does ({m:.2} against {hold:.2} noise units), and no candidate removes a part of its error that these {} held-out windows tell from chance.", self.eng.windows.len())
        } else {
            format!(". The baseline's error is {base_e:.1} times the noise, but at {h} s holding the measured state predicts the log as well as the model does or better ({hold:.2} against {m:.2} noise units): the rest is what the log cannot resolve (an attitude it does not measure, the state each window starts from), not a cause it shows.")
        }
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
            if let Some(b) = best.filter(|b| b.within_spread) {
                return format!(
                    "{where_}The best candidate, {}, changes the held-out error by {:.1} %, but its fitted change ({}) stays within the spread of a healthy vehicle's rotors (±{}): where the log measures no roll or pitch the hover balance decides the rotor, and it cannot tell such a change from a normal flight. The log shows no defect beyond the vehicle's own scatter.",
                    b.label,
                    100.0 * b.gain,
                    fmt_params(&b.params),
                    ROTOR_SPREAD
                );
            }
            if let Some(b) = best.filter(|b| b.input_noise) {
                return format!(
                    "{where_}The best candidate, {}, changes the held-out error by {:.1} %, but that gain is the noise of the measured rotor speeds that drive the model: a law that shrinks the rotors' moments answers less to it, and with the noise's share of the errors taken out the gain is gone (see `dropped`){}",
                    b.label,
                    100.0 * b.gain,
                    self.none_reason(base_e)
                );
            }
            return format!(
                "{where_}No candidate beats the noise: the best, {}, changes the held-out error by {:.1} % (score {:.1}, {:.1} without its best window{}; a cause needs more than {} there and a gain above {:.0} %){}",
                best.map_or("-".to_string(), |b| b.label.clone()),
                100.0 * best.map_or(0.0, |b| b.gain),
                best.map_or(0.0, |b| b.score),
                best.map_or(0.0, |b| b.robust_score),
                match best {
                    Some(b) if b.eq_judges => format!(
                        ", {:.1} in the held-out equation error without its best block",
                        b.eq_robust_score
                    ),
                    _ => String::new(),
                },
                self.opts.significance,
                100.0 * self.opts.min_gain,
                self.none_reason(base_e)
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
        if first.robust_score <= self.opts.significance {
            s.push_str(&format!(
                " The prediction windows are too few to show it alone (a score of {:.1} without the best one); the equation error, which needs no prediction, shows it block after block on held-out data ({:.1} without the best of {} blocks of {:.2} s).",
                first.robust_score,
                first.eq_robust_score,
                self.eng.held_out.n_blocks,
                self.eng.held_out.length
            ));
        }
        if self.chosen.len() > 1 {
            let more: Vec<String> = self.chosen[1..]
                .iter()
                .map(|c| format!("{} (a further {:.0} %)", c.label, 100.0 * c.gain))
                .collect();
            s.push_str(&format!(" The log also shows {}.", more.join(" and ")));
        }
        for tie in &self.ties {
            s.push_str(&tie.sentence());
        }
        if let Some(r) = &self.replaced {
            s.push_str(r);
        }
        s
    }
}
