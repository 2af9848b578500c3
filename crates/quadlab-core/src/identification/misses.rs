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

use super::lsq::{lsq, LinFit};
use super::stats::{correlation, f_sf};
use super::{sig, Base, Design, FitReport, Kind};
use crate::error::{Error, Result};
use crate::io::bench::BenchData;
use crate::io::json::num;
use serde_json::{Map, Value};

const FOLDS: usize = 5;
const VERDICT_GAIN: f64 = 0.05;
const STEP_GAIN: f64 = 0.02;
/// An extension must also be significant on all rows (F test).
const MAX_P: f64 = 0.01;

/// One candidate extension, scored.
#[derive(Clone, Debug)]
pub struct Candidate {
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

/// The diagnosis of a fit.
#[derive(Clone, Debug)]
pub struct Misses {
    pub kind: Kind,
    pub verdict: String,
    pub gain: f64,
    pub baseline_error: f64,
    pub extended_error: f64,
    pub extended: Vec<String>,
    pub candidates: Vec<Candidate>,
    pub explanation: String,
    pub metric: String,
    pub skipped: Vec<String>,
    /// Significant candidates nearly collinear with the verdict's term.
    pub indistinguishable: Vec<String>,
}

#[derive(Clone, Debug)]
enum Term {
    Col(Vec<f64>),
    Lag,
}

#[derive(Clone, Debug)]
struct Cand {
    name: String,
    unit: String,
    description: String,
    term: Term,
}

fn main_g(base: Base, x: f64) -> f64 {
    match base {
        Base::Line | Base::Quad | Base::Through => x,
        Base::Square => x * x,
        Base::Cube => x * x * x,
        Base::Pow15Offset => x.max(0.0).powf(1.5),
    }
}

fn lowpass(x: &[f64], t: &[f64], tau: f64) -> Vec<f64> {
    let mut out = Vec::with_capacity(x.len());
    let mut y = f64::NAN;
    for i in 0..x.len() {
        if y.is_nan() {
            y = x[i];
        } else if x[i].is_finite() {
            let dt = (t[i] - t[i - 1]).max(0.0);
            y += (1.0 - (-dt / tau).exp()) * (x[i] - y);
        }
        out.push(y);
    }
    out
}

fn centred(v: &[f64]) -> Vec<f64> {
    let m = v.iter().sum::<f64>() / v.len().max(1) as f64;
    v.iter().map(|x| x - m).collect()
}

struct Ctx<'a> {
    design: &'a Design,
    t_full: Vec<f64>,
    taus: Vec<f64>,
    folds: Vec<Vec<usize>>,
}

impl Ctx<'_> {
    /// Columns on the given positions (indices into design.rows) for input
    /// values `xin` (full length).
    fn columns(
        &self,
        xin: &[f64],
        extra: &[&[f64]],
        pos: &[usize],
    ) -> (Vec<Vec<f64>>, Vec<String>) {
        let x: Vec<f64> = pos.iter().map(|&p| xin[self.design.rows[p]]).collect();
        let (mut cols, mut names) = self.design.base.columns(&x, &self.design.input_name);
        for (k, e) in extra.iter().enumerate() {
            cols.push(pos.iter().map(|&p| e[p]).collect());
            names.push(format!("extra{k}"));
        }
        (cols, names)
    }

    fn fit(&self, xin: &[f64], extra: &[&[f64]], pos: &[usize]) -> Option<LinFit> {
        let (cols, names) = self.columns(xin, extra, pos);
        let refs: Vec<&str> = names.iter().map(String::as_str).collect();
        let y: Vec<f64> = pos.iter().map(|&p| self.design.y[p]).collect();
        lsq(&cols, &refs, &y).ok()
    }

    /// Input for a model, choosing τ on `train` when it lags.
    fn input_for(&self, lag: bool, extra: &[&[f64]], train: &[usize]) -> (Vec<f64>, Option<f64>) {
        if !lag {
            return (self.design.input_full.clone(), None);
        }
        let mut best: Option<(f64, f64, Vec<f64>)> = None;
        for &tau in &self.taus {
            let xf = lowpass(&self.design.input_full, &self.t_full, tau);
            if let Some(f) = self.fit(&xf, extra, train) {
                if best.as_ref().is_none_or(|b| f.rss < b.0) {
                    best = Some((f.rss, tau, xf));
                }
            }
        }
        match best {
            Some((_, tau, xf)) => (xf, Some(tau)),
            None => (self.design.input_full.clone(), None),
        }
    }

    /// Held-out RMSE of a model (blocked cross-validation). A fold whose
    /// training rows cannot fit the model falls back to the baseline there.
    fn heldout(&self, lag: bool, extra: &[&[f64]]) -> f64 {
        let n = self.design.rows.len();
        let mut sse = 0.0;
        let mut count = 0usize;
        for fold in &self.folds {
            let train: Vec<usize> = (0..n).filter(|p| !fold.contains(p)).collect();
            let (xin, _) = self.input_for(lag, extra, &train);
            let pred = match self.fit(&xin, extra, &train) {
                Some(f) => Some((f, xin, extra.to_vec())),
                None => self
                    .fit(&self.design.input_full, &[], &train)
                    .map(|f| (f, self.design.input_full.clone(), vec![])),
            };
            let Some((f, xin, ex)) = pred else { continue };
            let (cols, _) = self.columns(&xin, &ex, fold);
            for (r, &p) in fold.iter().enumerate() {
                let row: Vec<f64> = cols.iter().map(|c| c[r]).collect();
                let e = self.design.y[p] - f.predict(&row);
                sse += e * e;
                count += 1;
            }
        }
        if count == 0 {
            f64::NAN
        } else {
            (sse / count as f64).sqrt()
        }
    }
}

/// Diagnose a linear fit of `d`.
pub fn diagnose(d: &BenchData, report: &FitReport) -> Result<Misses> {
    let Some(design) = &report.design else {
        return Err(Error::msg(format!(
            "--diagnose works on the linear fits (thrust-pwm, thrust-pwm2, thrust-speed, torque-thrust, \
             torque-speed, drag-power, power), not on {}",
            report.kind.name()
        )));
    };
    let n = design.rows.len();
    if n < 2 * FOLDS {
        return Err(Error::in_file(
            &d.source,
            format!(
                "--diagnose: too few rows for held-out blocks: {n}, at least {} needed",
                2 * FOLDS
            ),
        ));
    }
    let (t_full, is_time) = d.time_or_index();
    let t_unit = if is_time { "s" } else { "samples" };
    let folds: Vec<Vec<usize>> = (0..FOLDS)
        .map(|k| (k * n / FOLDS..(k + 1) * n / FOLDS).collect())
        .collect();
    let span = {
        let a = t_full.first().copied().unwrap_or(0.0);
        let b = t_full.last().copied().unwrap_or(1.0);
        (b - a).abs().max(1e-9)
    };
    let dt = {
        let mut steps: Vec<f64> = t_full
            .windows(2)
            .map(|w| w[1] - w[0])
            .filter(|v| *v > 0.0)
            .collect();
        steps.sort_by(f64::total_cmp);
        steps
            .get(steps.len() / 2)
            .copied()
            .unwrap_or(span / n as f64)
    };
    let taus: Vec<f64> = (0..24)
        .map(|k| 0.5 * dt * ((0.3 * span) / (0.5 * dt)).max(1.0).powf(k as f64 / 23.0))
        .collect();
    let ctx = Ctx {
        design,
        t_full: t_full.clone(),
        taus,
        folds,
    };
    let on_rows = |v: &[f64]| -> Vec<f64> { design.rows.iter().map(|&r| v[r]).collect() };
    let xname = design.input_name.as_str();
    let g_full: Vec<f64> = design
        .input_full
        .iter()
        .map(|&x| main_g(design.base, x))
        .collect();
    let gname = design.base.columns(&[1.0], xname).1[0].clone();

    let mut cands: Vec<Cand> = Vec::new();
    let mut skipped = Vec::new();
    let power_fit = matches!(report.kind, Kind::DragPower | Kind::Power);
    let vbat = d.get("vbat").or_else(|| d.get("voltage"));
    match (vbat, power_fit) {
        (Some(v), false) => {
            let vv = on_rows(&v.values);
            if vv.iter().all(|x| x.is_finite()) {
                let c = centred(&vv);
                let g = on_rows(&g_full);
                cands.push(Cand {
                    name: "battery_voltage".into(),
                    unit: format!("{}/V", design.y_unit),
                    description: format!(
                        "the battery voltage ('{}'): the output follows V − V̄",
                        v.column
                    ),
                    term: Term::Col(c.clone()),
                });
                cands.push(Cand {
                    name: "battery_voltage_x_input".into(),
                    unit: format!("{}/(V·{gname})", design.y_unit),
                    description: format!(
                        "the battery voltage ('{}') times {gname}: the output per unit of input scales with V",
                        v.column
                    ),
                    term: Term::Col(c.iter().zip(&g).map(|(a, b)| a * b).collect()),
                });
            } else {
                skipped.push(format!(
                    "battery voltage: '{}' has empty cells on the rows used",
                    v.column
                ));
            }
        }
        (Some(_), true) => skipped
            .push("battery voltage: not a candidate for a power fit (its y contains V)".into()),
        (None, _) => skipped.push("battery voltage: the file has no vbat or voltage column".into()),
    }
    cands.push(Cand {
        name: "time".into(),
        unit: format!("{}/{t_unit}", design.y_unit),
        description: format!(
            "{}: a drift along the run (battery drain, heating, load-cell creep)",
            if is_time {
                "time"
            } else {
                "the sample number (no time column)"
            }
        ),
        term: Term::Col(centred(&on_rows(&t_full))),
    });
    let rate_full: Vec<f64> = (0..g_full.len())
        .map(|i| {
            let (a, b) = (i.saturating_sub(1), (i + 1).min(g_full.len() - 1));
            let dtt = t_full[b] - t_full[a];
            if dtt > 0.0 {
                (g_full[b] - g_full[a]) / dtt
            } else {
                0.0
            }
        })
        .collect();
    let rate = on_rows(&rate_full);
    if rate.iter().all(|v| v.is_finite()) && rate.iter().any(|v| *v != 0.0) {
        cands.push(Cand {
            name: "input_rate".into(),
            unit: format!("{}·{t_unit}/({gname})", design.y_unit),
            description: format!("the rate of change of {gname}: the output lags the input"),
            term: Term::Col(rate),
        });
    } else {
        skipped.push("input rate: the input does not change between rows".into());
    }
    let why = if xname == "pwm" {
        "the rotor follows its command with a delay (the motor_lag effect)".to_string()
    } else {
        format!(
            "the {} reading follows the {xname} reading with a delay (sensor filtering or sample-and-hold)",
            design.y_name
        )
    };
    cands.push(Cand {
        name: "input_lag".into(),
        unit: t_unit.into(),
        description: format!("{xname} through a first-order lag: {why}"),
        term: Term::Lag,
    });
    let x_rows = design.input();
    let (pname, pcol): (String, Vec<f64>) = match design.base {
        Base::Line => (format!("{xname}²"), x_rows.iter().map(|x| x * x).collect()),
        Base::Quad => (
            format!("{xname}³"),
            x_rows.iter().map(|x| x * x * x).collect(),
        ),
        Base::Square => (format!("{xname} (linear term)"), x_rows.clone()),
        Base::Through => (format!("{xname}²"), x_rows.iter().map(|x| x * x).collect()),
        Base::Cube => (format!("{xname}²"), x_rows.iter().map(|x| x * x).collect()),
        Base::Pow15Offset => (format!("{xname} (linear term)"), x_rows.clone()),
    };
    cands.push(Cand {
        name: "input_power".into(),
        unit: String::new(),
        description: format!("the input's next power, {pname}: the law's shape is not {gname}"),
        term: Term::Col(pcol),
    });
    if !design.base.has_offset() {
        cands.push(Cand {
            name: "offset".into(),
            unit: design.y_unit.clone(),
            description:
                "a constant: the load cell's zero, or output the law does not start at zero".into(),
            term: Term::Col(vec![1.0; n]),
        });
    }
    for o in &d.others {
        let v = on_rows(&o.values);
        if v.iter().all(|x| x.is_finite()) {
            cands.push(Cand {
                name: format!("column:{}", o.name),
                unit: String::new(),
                description: format!("column '{}'", o.column),
                term: Term::Col(centred(&v)),
            });
        } else {
            skipped.push(format!(
                "column '{}': empty cells on the rows used",
                o.column
            ));
        }
    }

    let baseline = ctx.heldout(false, &[]);
    let full: Vec<usize> = (0..n).collect();
    let base_fit = ctx
        .fit(&design.input_full, &[], &full)
        .ok_or_else(|| Error::msg("--diagnose: the baseline does not fit"))?;
    fn cols_of(c: &Cand) -> Option<&[f64]> {
        match &c.term {
            Term::Col(v) => Some(v.as_slice()),
            Term::Lag => None,
        }
    }
    let mut scored = Vec::new();
    for c in &cands {
        let lag = matches!(c.term, Term::Lag);
        let extra: Vec<&[f64]> = cols_of(c).into_iter().collect();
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
        scored.push(Candidate {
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

    // Greedy extension.
    let mut chosen: Vec<usize> = Vec::new(); // indices into cands
    let mut current = baseline;
    let by_name = |name: &str| cands.iter().position(|c| c.name == name);
    for _ in 0..3 {
        let mut best: Option<(usize, f64)> = None;
        for s in &scored {
            let Some(ci) = by_name(&s.name) else { continue };
            if chosen.contains(&ci) || s.p_value.is_nan() || s.p_value >= MAX_P {
                continue;
            }
            let mut set = chosen.clone();
            set.push(ci);
            let lag = set.iter().any(|&k| matches!(cands[k].term, Term::Lag));
            let extra: Vec<&[f64]> = set.iter().filter_map(|&k| cols_of(&cands[k])).collect();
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
    let extended: Vec<String> = chosen.iter().map(|&k| cands[k].name.clone()).collect();
    let (verdict, gain, extended_error) = match extended.first() {
        Some(v) => (v.clone(), 1.0 - current / baseline, current),
        None => ("none".to_string(), 0.0, baseline),
    };
    // Which significant candidates the data cannot tell apart from the
    // verdict: their added terms, with the baseline's regressors projected
    // out, nearly collinear on the rows used.
    let added_term = |c: &Cand, tau: Option<f64>| -> Option<Vec<f64>> {
        let raw: Vec<f64> = match (&c.term, tau) {
            (Term::Col(v), _) => v.clone(),
            (Term::Lag, Some(tau)) => {
                let xf = lowpass(&design.input_full, &t_full, tau);
                design
                    .rows
                    .iter()
                    .map(|&r| {
                        main_g(design.base, xf[r]) - main_g(design.base, design.input_full[r])
                    })
                    .collect()
            }
            (Term::Lag, None) => return None,
        };
        let (cols, names) = design.base.columns(&x_rows, xname);
        let refs: Vec<&str> = names.iter().map(String::as_str).collect();
        lsq(&cols, &refs, &raw).ok().map(|f| f.residuals)
    };
    let tau_of = |s: &Candidate| s.params.iter().find(|(k, _)| k == "tau").map(|p| p.1);
    let mut alike = Vec::new();
    if let Some(v) = scored.iter().find(|s| s.name == verdict) {
        if let Some(tv) = by_name(&v.name).and_then(|ci| added_term(&cands[ci], tau_of(v))) {
            for o in scored
                .iter()
                .filter(|o| o.name != v.name && o.p_value < MAX_P && o.gain > 0.0)
            {
                if let Some(to) = by_name(&o.name).and_then(|ci| added_term(&cands[ci], tau_of(o)))
                {
                    let r = correlation(&tv, &to);
                    if r.abs() > 0.9 {
                        alike.push(format!("{} (r = {r:.2})", o.name));
                    }
                }
            }
        }
    }
    let explanation = match scored.iter().find(|s| s.name == verdict) {
        Some(s) => {
            let c = &cands[by_name(&s.name).unwrap_or(0)];
            let coef = s
                .params
                .iter()
                .map(|(k, v)| {
                    if k == "tau" {
                        format!("τ = {} {t_unit}", sig(*v))
                    } else {
                        format!("coefficient {} {}", sig(*v), c.unit)
                    }
                })
                .collect::<Vec<_>>()
                .join(", ");
            let mut e = format!(
                "{} misses {} ({coef}); adding it lowers the held-out error by {:.0} %",
                report.kind.name(),
                s.description,
                100.0 * s.gain
            );
            if s.name == "input_rate" {
                let beta = base_fit.beta[0];
                if let Some((_, c)) = s.params.first() {
                    e.push_str(&format!("; equivalent delay −c/β = {} {t_unit}", sig(-c / beta)));
                }
            }
            if s.name.starts_with("battery_voltage") {
                if let Some(v) = vbat {
                    let vv = on_rows(&v.values);
                    let r = correlation(&vv, &design.y);
                    if r < -0.3 {
                        e.push_str(&format!(
                            "; caution: the battery voltage sags as the load rises (its correlation with the \
                             output is {r:.2}), so it stands partly for the load itself"
                        ));
                    }
                }
            }
            if !alike.is_empty() {
                e.push_str(&format!(
                    "; on these rows it is nearly collinear with {}, so the data cannot tell those apart from it",
                    alike.join(", ")
                ));
            }
            if extended.len() > 1 {
                e.push_str(&format!(
                    "; with {} as well, {:.0} % in all",
                    extended[1..].join(" and "),
                    100.0 * gain
                ));
            }
            e
        }
        None => match scored.first() {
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
        },
    };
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
        let m = diagnose(&d, &r).unwrap();
        assert_eq!(m.verdict, "battery_voltage_x_input", "{}", m.to_text());
        assert!(m.gain > 0.5, "{}", m.to_text());
        let d = BenchData::parse(&clean, "clean.csv").unwrap();
        let r = fit(&d, Kind::ThrustSpeed, &FitOptions::default()).unwrap();
        let m = diagnose(&d, &r).unwrap();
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
        let m = diagnose(&d, &r).unwrap();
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
