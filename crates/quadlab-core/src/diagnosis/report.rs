//! What a diagnosis reports ([`Report`]): the verdict, the gain, every
//! candidate's result, where the error sits, and the extended model; as the
//! JSON of `quadlab diagnose --json` (FORMATS §5) and as readable text.

use super::candidates::Candidate;
use super::{causes, horizon, residual};
use crate::json::num;
use crate::model::Params;
use serde_json::{json, Map, Value};

/// A candidate the log cannot tell from a chosen one: their held-out
/// errors differ by a paired t under `job/parsimony.rs`'s `TIE_T`.
#[derive(Clone, Debug, PartialEq)]
pub struct Alike {
    /// The effect's name.
    pub name: String,
    /// Its label (with the rotor of `motor_imbalance`, say).
    pub label: String,
    /// The paired t of the chosen one's per-window errors against its.
    pub t: f64,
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
    /// The held-out equation error's likelihood-ratio score over its blocks,
    /// n_blocks·ln(E_before²/E_after²), and the same without the block it
    /// improves most (`engine/eq_held_out.rs`).
    pub eq_score: f64,
    pub eq_robust_score: f64,
    /// Whether the equation error judges it too: the model it is added to
    /// predicts the held-out windows within a few times the noise
    /// (`job.rs`, `significant`).
    pub eq_judges: bool,
    /// Whether the fitted value ended at a bound of its plausible range
    /// (then it is never the verdict).
    pub at_bound: bool,
    /// Whether the fitted change is within the spread of a healthy
    /// vehicle's own parts (then it is never the verdict).
    pub within_spread: bool,
    /// Whether its gain is the noise of the measured rotor speeds the
    /// model is driven by: gone once that noise's share of the errors is
    /// taken out (`job/input_noise.rs`; then it is never the verdict).
    pub input_noise: bool,
    /// Paired t-statistic of the per-window log error ratios.
    pub consistency: f64,
    pub heldout_error: f64,
    /// The held-out error of each window, as `heldout_error` sums them.
    pub per_window: Vec<f64>,
    /// Correlation of the baseline's equation-error residual with this
    /// effect's signature, and in which channel.
    pub evidence: Option<(String, f64)>,
    /// For a chosen effect, the other causes of its round that predict the
    /// held-out windows as well (a paired t under `parsimony::TIE_T`): the
    /// log cannot tell them from it.
    pub alike: Vec<Alike>,
    /// Parameters (mean over the folds; for a chosen effect, fitted to all
    /// windows).
    pub(super) theta: Vec<f64>,
    /// Per fold.
    pub(super) thetas: Vec<Vec<f64>>,
    pub(super) cand: Candidate,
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

/// Where an unexplained error sits, in a sentence.
pub(super) fn unexplained_sentence(r: &residual::Residual) -> String {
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

/// An effect's fitted values, as `key = value` pairs (the report's text and
/// the page's table).
pub fn fmt_params(p: &Map<String, Value>) -> String {
    p.iter()
        .map(|(k, v)| {
            let v = match v {
                Value::Array(a) => format!(
                    "[{}]",
                    a.iter()
                        .map(|x| x.as_f64().map_or(x.to_string(), fmt_scalar))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
                Value::Number(n) => n.as_f64().map_or(n.to_string(), fmt_scalar),
                other => other.to_string(),
            };
            format!("{k} = {v}")
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// A fitted value: a small whole number as it is (a rotor's number, 0),
/// any other with five significant digits (a Crazyflie's k = 2.0230e-8 or
/// a rotor drag k_d = 1.4893e-6 must not print as 0.0000).
fn fmt_scalar(f: f64) -> String {
    if f.fract() == 0.0 && f.abs() < 10.0 {
        format!("{f}")
    } else {
        crate::identification::sig(f)
    }
}

/// The verdict in a sentence: the cause, its fitted values and what gave
/// it away.
pub(super) fn cause_sentence(c: &CandidateResult, ev: Option<&(String, f64)>) -> String {
    let what = match causes::Param::of(&c.name) {
        Some(p) => p.cause(),
        None if c.params.get("torque") == Some(&Value::Bool(true)) => {
            crate::effects::motor_imbalance::TORQUE_CAUSE
        }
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

/// A score as JSON, which has no infinity: 1e9 where it is not finite (a
/// held-out error of zero after, say).
fn finite_or_large(x: f64) -> Value {
    num(if x.is_finite() { x } else { 1e9 })
}

impl CandidateResult {
    /// One entry of the report's `effects` (FORMATS §5), with extra keys.
    pub fn to_json(&self) -> Value {
        let mut m = Map::new();
        m.insert("name".into(), Value::String(self.name.clone()));
        m.insert("params".into(), Value::Object(self.params.clone()));
        m.insert("gain".into(), num(self.gain));
        m.insert("score".into(), finite_or_large(self.score));
        m.insert("robust_score".into(), num(self.robust_score));
        m.insert("eq_robust_score".into(), num(self.eq_robust_score));
        if self.eq_judges {
            m.insert("eq_judges".into(), Value::Bool(true));
        }
        m.insert("consistency".into(), finite_or_large(self.consistency));
        m.insert("heldout_error".into(), num(self.heldout_error));
        m.insert("at_bound".into(), Value::Bool(self.at_bound));
        if self.within_spread {
            m.insert("within_spread".into(), Value::Bool(true));
        }
        if self.input_noise {
            m.insert("input_noise".into(), Value::Bool(true));
        }
        if !self.alike.is_empty() {
            let a: Vec<Value> = self
                .alike
                .iter()
                .map(|a| json!({"name": a.name, "label": a.label, "t": num(a.t)}))
                .collect();
            m.insert("alike".into(), Value::Array(a));
        }
        if let Some((ch, corr)) = &self.evidence {
            m.insert(
                "evidence".into(),
                json!({"channel": ch, "correlation": num(*corr)}),
            );
        }
        Value::Object(m)
    }
}

impl Report {
    /// The JSON of `quadlab diagnose --json` (FORMATS §5), with extra keys.
    pub fn to_json(&self) -> Value {
        let effects: Vec<Value> = self.effects.iter().map(CandidateResult::to_json).collect();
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
                "fit": num(self.horizon.fit),
                "fit_why": self.horizon.fit_why,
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
                } else if e.within_spread {
                    "  (within the spread of healthy rotors)"
                } else if e.input_noise {
                    "  (its gain is the noise of the measured rotor speeds)"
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
            "\nhorizon: {:.2} s, {}\nfitted over: {:.2} s, {}\n",
            self.horizon.chosen, self.horizon.why, self.horizon.fit, self.horizon.fit_why
        ));
        s.push_str(&format!("metric: {}\n", self.metric));
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn a_small_fitted_value_keeps_its_significant_digits() {
        assert_eq!(fmt_scalar(2.023e-8), "2.0230e-8");
        assert_eq!(fmt_scalar(1.48932e-6), "1.4893e-6");
        assert_eq!(fmt_scalar(0.03347), "0.033470");
        assert_eq!(fmt_scalar(3.0), "3");
        assert_eq!(fmt_scalar(0.0), "0");
        let mut p = Map::new();
        p.insert("k_d".into(), Value::from(1.48932e-6));
        p.insert("motor".into(), Value::from(2));
        p.insert("r_c".into(), serde_json::json!([1.381e-6, -0.002]));
        assert_eq!(
            fmt_params(&p),
            "k_d = 1.4893e-6, motor = 2, r_c = [1.3810e-6, -0.0020000]"
        );
    }
}
