//! What a fit misses (`quadlab fit ... --diagnose`): the residuals of a
//! linear fit are held against the other things the file records, and each
//! candidate extension of the model is scored by how much it lowers the
//! error on rows held out from fitting.
//!
//! Candidates, for a fit y = β·g(x) (+ …) of input x:
//! - `battery_voltage`: + c·(V − V̄), V the vehicle's `vbat` if logged, else
//!   the bench `voltage` (not for the power fits, whose y contains V);
//! - `battery_voltage_x_input`: + c·(V − V̄)·g(x): the output per unit of
//!   input scales with the battery (the speed a command gives depends on V);
//! - `time`: + c·t (or the sample number): drift — battery drain, heating,
//!   load-cell creep;
//! - `input_rate`: + c·dg/dt (central differences in time): the output lags
//!   the input; −c/β is the equivalent delay;
//! - `input_lag`: g(x) replaced by g(x_f), x_f the input through a
//!   first-order lag ẋ_f = (x − x_f)/τ, τ chosen on the training rows from a
//!   logarithmic grid (the `motor_lag` effect, or a slow sensor);
//! - `input_power`: the next power of the input — pwm² for the pwm line
//!   (the survey's quadratic), the linear term ω for k·ω², f² for R_H·f, ω²
//!   for k_D·ω³, f for the power law;
//! - `offset`: + c, where the model has no constant (the load cell's zero);
//! - `column:NAME`: + c·(z − z̄) for each other numeric column of the file.
//!
//! Held-out error. Rows are split into five contiguous blocks in file order;
//! each block in turn is predicted by the model fitted on the other four
//! (blocked cross-validation), and the RMSE of all held-out predictions is
//! compared: gain = 1 − RMSE_extended/RMSE_baseline. Contiguous blocks,
//! rather than every third row, because bench rows are serially correlated —
//! a ramp's neighbouring rows are near copies of each other (the Crazyflie's
//! load cell even repeats each reading for ten rows) — so an interleaved
//! hold-out would put near copies of training rows in the test set and
//! reward extensions that only interpolate noise. A block is also a part of
//! the run the fit has not seen, which is what a model is for.
//!
//! Extensions are chosen greedily among the candidates whose added term is
//! significant on all rows (F test, p < 0.01 — with few rows a held-out gain
//! alone can be luck): the best becomes the verdict if its held-out gain is
//! at least 5 %; further ones join the extended model while each adds at
//! least 2 % of the baseline error. `none` means no candidate qualifies.

mod extensions;
mod heldout;

use super::lsq::LinFit;
use super::stats::{correlation, f_sf};
use super::{sig, FitReport, Kind};
use crate::error::{Error, Result};
use crate::io::bench::BenchData;
use crate::json::num;
use extensions::{battery, extensions, Extension};
use heldout::Ctx;
use serde_json::{Map, Value};

/// Held-out blocks of the cross-validation.
const FOLDS: usize = 5;
const VERDICT_GAIN: f64 = 0.05;
const STEP_GAIN: f64 = 0.02;
/// An extension must also be significant on all rows (F test).
const MAX_P: f64 = 0.01;

/// One candidate extension, scored: a suspect for what the fit misses.
#[derive(Clone, Debug)]
pub struct Suspect {
    pub name: String,
    pub description: String,
    /// Held-out gain over the baseline alone.
    pub gain: f64,
    /// In-sample F statistic of the added term(s), and its p-value.
    pub score: f64,
    pub p_value: f64,
    /// Fitted coefficients of the added term(s) on all rows (for
    /// `input_lag`: τ).
    pub params: Vec<(String, f64)>,
    pub heldout_rmse: f64,
}

impl Suspect {
    /// The lag's fitted time constant, for `input_lag`.
    fn tau(&self) -> Option<f64> {
        self.params.iter().find(|(k, _)| k == "tau").map(|p| p.1)
    }
}

/// What a fit misses.
#[derive(Clone, Debug)]
pub struct Misses {
    pub kind: Kind,
    pub verdict: String,
    pub gain: f64,
    pub baseline_error: f64,
    pub extended_error: f64,
    pub extended: Vec<String>,
    pub candidates: Vec<Suspect>,
    pub explanation: String,
    pub metric: String,
    pub skipped: Vec<String>,
    /// Significant candidates nearly collinear with the verdict's term.
    pub indistinguishable: Vec<String>,
}

/// What the fit `report` of `d` misses: every candidate extension scored on
/// held-out blocks, the verdict and the extended model chosen greedily, the
/// candidates the data cannot tell from the verdict, and the explanation
/// (the module's method).
pub fn explain(d: &BenchData, report: &FitReport) -> Result<Misses> {
    let ctx = Ctx::new(d, report)?;
    let (exts, mut skipped) = extensions(&ctx);
    let baseline = ctx.heldout(false, &[]);
    let full: Vec<usize> = (0..ctx.n()).collect();
    let base_fit = ctx
        .fit(&ctx.design.input_full, &[], &full)
        .ok_or_else(|| Error::msg("--diagnose: the baseline does not fit"))?;
    let scored = score(&ctx, &exts, &base_fit, baseline, &mut skipped);
    let (chosen, current) = extend(&ctx, &exts, &scored, baseline);
    let extended: Vec<String> = chosen.iter().map(|&k| exts[k].name.clone()).collect();
    let (verdict, gain, extended_error) = match extended.first() {
        Some(v) => (v.clone(), 1.0 - current / baseline, current),
        None => ("none".to_string(), 0.0, baseline),
    };
    let alike = indistinguishable(&ctx, &exts, &scored, &verdict);
    let explanation = match scored.iter().find(|s| s.name == verdict) {
        Some(s) => {
            let e = &exts[exts.iter().position(|c| c.name == s.name).unwrap_or(0)];
            let mut text = found_sentence(&ctx, e, s, &base_fit);
            text.push_str(&further_notes(&alike, &extended, gain));
            text
        }
        None => nothing_sentence(report, &scored),
    };
    let design = ctx.design;
    Ok(Misses {
        kind: report.kind,
        verdict,
        gain,
        baseline_error: baseline,
        extended_error,
        extended,
        candidates: scored,
        explanation,
        metric: format!(
            "RMSE of {} ({}) on held-out rows: {FOLDS} contiguous blocks, each predicted from the other {}",
            design.y_name,
            design.y_unit,
            FOLDS - 1
        ),
        skipped,
        indistinguishable: alike,
    })
}

/// Each extension fitted on all rows (its F test against the baseline) and
/// held out block by block; best held-out gain first.
fn score(
    ctx: &Ctx,
    exts: &[Extension],
    base_fit: &LinFit,
    baseline: f64,
    skipped: &mut Vec<String>,
) -> Vec<Suspect> {
    let full: Vec<usize> = (0..ctx.n()).collect();
    let mut scored = Vec::new();
    for c in exts {
        let lag = c.is_lag();
        let extra: Vec<&[f64]> = c.column().into_iter().collect();
        let h = ctx.heldout(lag, &extra);
        let (xin, tau) = ctx.input_for(lag, &extra, &full);
        let Some(f) = ctx.fit(&xin, &extra, &full) else {
            skipped.push(format!(
                "{}: cannot be separated from the baseline on these rows",
                c.name
            ));
            continue;
        };
        let added = if lag { 1.0 } else { extra.len() as f64 };
        let d2 = (f.n as f64 - f.p as f64 - if lag { 1.0 } else { 0.0 }).max(1.0);
        let fstat = ((base_fit.rss - f.rss).max(0.0) / added) / (f.rss / d2).max(f64::MIN_POSITIVE);
        let params = match tau {
            Some(tau) => vec![("tau".to_string(), tau)],
            None => vec![(c.name.clone(), f.beta[f.p - 1])],
        };
        scored.push(Suspect {
            name: c.name.clone(),
            description: c.description.clone(),
            gain: 1.0 - h / baseline,
            score: fstat,
            p_value: f_sf(fstat, added, d2),
            params,
            heldout_rmse: h,
        });
    }
    scored.sort_by(|a, b| b.gain.total_cmp(&a.gain));
    scored
}

/// The extended model, chosen greedily among the significant suspects: the
/// first must gain [`VERDICT_GAIN`], each further one [`STEP_GAIN`] of the
/// baseline error, at most three. Indices into `exts`, and the extended
/// model's held-out RMSE.
fn extend(ctx: &Ctx, exts: &[Extension], scored: &[Suspect], baseline: f64) -> (Vec<usize>, f64) {
    let mut chosen: Vec<usize> = Vec::new();
    let mut current = baseline;
    let by_name = |name: &str| exts.iter().position(|c| c.name == name);
    for _ in 0..3 {
        let mut best: Option<(usize, f64)> = None;
        for s in scored {
            let Some(ci) = by_name(&s.name) else { continue };
            if chosen.contains(&ci) || s.p_value.is_nan() || s.p_value >= MAX_P {
                continue;
            }
            let mut set = chosen.clone();
            set.push(ci);
            let lag = set.iter().any(|&k| exts[k].is_lag());
            let extra: Vec<&[f64]> = set.iter().filter_map(|&k| exts[k].column()).collect();
            let h = if chosen.is_empty() {
                s.heldout_rmse
            } else {
                ctx.heldout(lag, &extra)
            };
            if best.is_none_or(|b| h < b.1) {
                best = Some((ci, h));
            }
        }
        let Some((ci, h)) = best else { break };
        let need = if chosen.is_empty() {
            VERDICT_GAIN
        } else {
            STEP_GAIN
        };
        if (current - h) / baseline >= need {
            chosen.push(ci);
            current = h;
        } else {
            break;
        }
    }
    (chosen, current)
}

/// Which significant suspects the data cannot tell apart from the verdict:
/// their added terms, with the baseline's regressors projected out, nearly
/// collinear (|r| > 0.9) on the rows used.
fn indistinguishable(
    ctx: &Ctx,
    exts: &[Extension],
    scored: &[Suspect],
    verdict: &str,
) -> Vec<String> {
    let term_of = |s: &Suspect| {
        let e = exts.iter().find(|c| c.name == s.name)?;
        ctx.added_term(e, s.tau())
    };
    let mut alike = Vec::new();
    let Some(v) = scored.iter().find(|s| s.name == verdict) else {
        return alike;
    };
    let Some(tv) = term_of(v) else {
        return alike;
    };
    for o in scored
        .iter()
        .filter(|o| o.name != v.name && o.p_value < MAX_P && o.gain > 0.0)
    {
        if let Some(to) = term_of(o) {
            let r = correlation(&tv, &to);
            if r.abs() > 0.9 {
                alike.push(format!("{} (r = {r:.2})", o.name));
            }
        }
    }
    alike
}

/// The verdict in a sentence: what the fit misses, its coefficient, the
/// gain, and what helps read it (the equivalent delay of `input_rate`; a
/// battery voltage that stands partly for the load).
fn found_sentence(ctx: &Ctx, e: &Extension, s: &Suspect, base_fit: &LinFit) -> String {
    let t_unit = ctx.t_unit();
    let coef = s
        .params
        .iter()
        .map(|(k, v)| {
            if k == "tau" {
                format!("τ = {} {t_unit}", sig(*v))
            } else {
                format!("coefficient {} {}", sig(*v), e.unit)
            }
        })
        .collect::<Vec<_>>()
        .join(", ");
    let mut text = format!(
        "{} misses {} ({coef}); adding it lowers the held-out error by {:.0} %",
        ctx.report.kind.name(),
        s.description,
        100.0 * s.gain
    );
    if s.name == "input_rate" {
        let beta = base_fit.beta[0];
        if let Some((_, c)) = s.params.first() {
            text.push_str(&format!(
                "; equivalent delay −c/β = {} {t_unit}",
                sig(-c / beta)
            ));
        }
    }
    if s.name.starts_with("battery_voltage") {
        if let Some(v) = battery(ctx.d) {
            let vv = ctx.on_rows(&v.values);
            let r = correlation(&vv, &ctx.design.y);
            if r < -0.3 {
                text.push_str(&format!(
                    "; caution: the battery voltage sags as the load rises (its correlation with the \
                     output is {r:.2}), so it stands partly for the load itself"
                ));
            }
        }
    }
    text
}

/// The look-alikes of the verdict and the further extensions, as clauses.
fn further_notes(alike: &[String], extended: &[String], gain: f64) -> String {
    let mut text = String::new();
    if !alike.is_empty() {
        text.push_str(&format!(
            "; on these rows it is nearly collinear with {}, so the data cannot tell those apart from it",
            alike.join(", ")
        ));
    }
    if extended.len() > 1 {
        text.push_str(&format!(
            "; with {} as well, {:.0} % in all",
            extended[1..].join(" and "),
            100.0 * gain
        ));
    }
    text
}

/// Why there is no verdict, in a sentence.
fn nothing_sentence(report: &FitReport, scored: &[Suspect]) -> String {
    match scored.first() {
        Some(b) => format!(
            "the residuals of {} show nothing a candidate explains both significantly (p < {MAX_P}) and on \
             held-out rows (≥ {:.0} %): the best held-out gain is {:.1} % ({}, p = {:.2e})",
            report.kind.name(),
            100.0 * VERDICT_GAIN,
            100.0 * b.gain,
            b.name,
            b.p_value
        ),
        None => format!("no candidate could be fitted to the residuals of {}", report.kind.name()),
    }
}

impl Misses {
    /// The `misses` key of the `--json` document.
    pub fn to_json(&self) -> Value {
        let mut m = Map::new();
        m.insert("verdict".into(), Value::String(self.verdict.clone()));
        m.insert("gain".into(), num(self.gain));
        m.insert("baseline_error".into(), num(self.baseline_error));
        m.insert("extended_error".into(), num(self.extended_error));
        m.insert(
            "extended_effects".into(),
            Value::Array(
                self.extended
                    .iter()
                    .map(|s| Value::String(s.clone()))
                    .collect(),
            ),
        );
        m.insert(
            "effects".into(),
            Value::Array(
                self.candidates
                    .iter()
                    .map(|c| {
                        let mut o = Map::new();
                        o.insert("name".into(), Value::String(c.name.clone()));
                        let mut p = Map::new();
                        for (k, v) in &c.params {
                            p.insert(k.clone(), num(*v));
                        }
                        o.insert("params".into(), Value::Object(p));
                        o.insert("gain".into(), num(c.gain));
                        o.insert("score".into(), num(c.score));
                        o.insert("p_value".into(), num(c.p_value));
                        o.insert("heldout_error".into(), num(c.heldout_rmse));
                        o.insert("description".into(), Value::String(c.description.clone()));
                        Value::Object(o)
                    })
                    .collect(),
            ),
        );
        m.insert(
            "explanation".into(),
            Value::String(self.explanation.clone()),
        );
        m.insert("metric".into(), Value::String(self.metric.clone()));
        m.insert(
            "indistinguishable".into(),
            Value::Array(
                self.indistinguishable
                    .iter()
                    .map(|s| Value::String(s.clone()))
                    .collect(),
            ),
        );
        m.insert(
            "skipped".into(),
            Value::Array(
                self.skipped
                    .iter()
                    .map(|s| Value::String(s.clone()))
                    .collect(),
            ),
        );
        Value::Object(m)
    }

    /// The readable report.
    pub fn to_text(&self) -> String {
        let mut s = String::from(
            "what the fit misses (held-out gain = 1 − RMSE_extended/RMSE_baseline):\n",
        );
        s.push_str(&format!(
            "  {:<28} {:>9} {:>12} {:>10}\n",
            "candidate", "gain", "F", "p"
        ));
        for c in &self.candidates {
            s.push_str(&format!(
                "  {:<28} {:>8.1} % {:>12} {:>10.2e}\n",
                c.name,
                100.0 * c.gain,
                sig(c.score),
                c.p_value
            ));
        }
        s.push_str(&format!(
            "verdict: {}   gain {:.1} %   held-out RMSE {} → {}\n",
            self.verdict,
            100.0 * self.gain,
            sig(self.baseline_error),
            sig(self.extended_error)
        ));
        if self.extended.len() > 1 {
            s.push_str(&format!("extended model: {}\n", self.extended.join(" + ")));
        }
        s.push_str(&self.explanation);
        s.push('\n');
        s.push_str(&format!("metric: {}\n", self.metric));
        for k in &self.skipped {
            s.push_str(&format!("not tried: {k}\n"));
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::identification::{fit, FitOptions};
    use crate::montecarlo::Draws;
    use rand::{Rng, SeedableRng};
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn finds_a_battery_drain_and_nothing_in_clean_data() {
        // Thrust k·ω²·(V/V0) with a draining battery, against a clean file.
        let mut rng = Draws::seed_from_u64(7);
        let mut drain = String::from("t,w,thrust,vbat\n");
        let mut clean = String::from("t,w,thrust,vbat\n");
        for i in 0..400 {
            let t = i as f64 * 0.05;
            let w = 300.0 + 200.0 * ((i % 50) as f64 / 49.0);
            let v = 4.1 - 0.03 * t + 0.002 * rng.gen::<f64>();
            let noise = 0.002 * (rng.gen::<f64>() - 0.5);
            let f = 1e-5 * w * w;
            drain.push_str(&format!("{t},{w},{},{v}\n", f * (v / 3.8) + noise));
            clean.push_str(&format!("{t},{w},{},{v}\n", f + noise));
        }
        let d = BenchData::parse(&drain, "drain.csv").unwrap();
        let r = fit(&d, Kind::ThrustSpeed, &FitOptions::default()).unwrap();
        let m = explain(&d, &r).unwrap();
        assert_eq!(m.verdict, "battery_voltage_x_input", "{}", m.to_text());
        assert!(m.gain > 0.5, "{}", m.to_text());
        let d = BenchData::parse(&clean, "clean.csv").unwrap();
        let r = fit(&d, Kind::ThrustSpeed, &FitOptions::default()).unwrap();
        let m = explain(&d, &r).unwrap();
        assert_eq!(m.verdict, "none", "{}", m.to_text());
        assert_eq!(m.gain, 0.0);
        assert_eq!(m.extended_error, m.baseline_error);
    }

    #[test]
    fn finds_a_lag() {
        // Thrust follows a lagged pwm (τ = 0.3 s), steps every 2 s.
        let mut text = String::from("t,pwm,thrust\n");
        let mut rng = Draws::seed_from_u64(3);
        let mut xf = 1200.0;
        for i in 0..600 {
            let t = i as f64 * 0.02;
            let u = 1200.0 + 100.0 * ((t / 2.0).floor() % 5.0);
            xf += (1.0 - (-0.02_f64 / 0.3).exp()) * (u - xf);
            let f = 0.0099 * xf - 10.8766 + 0.01 * (rng.gen::<f64>() - 0.5);
            text.push_str(&format!("{t},{u},{f}\n"));
        }
        let d = BenchData::parse(&text, "lag.csv").unwrap();
        let r = fit(&d, Kind::ThrustPwm, &FitOptions::default()).unwrap();
        let m = explain(&d, &r).unwrap();
        assert_eq!(m.verdict, "input_lag", "{}", m.to_text());
        let tau = m
            .candidates
            .iter()
            .find(|c| c.name == "input_lag")
            .unwrap()
            .params[0]
            .1;
        assert!((tau - 0.3).abs() < 0.1, "τ {tau}");
        assert!(m.gain > 0.8, "{}", m.to_text());
    }
}
