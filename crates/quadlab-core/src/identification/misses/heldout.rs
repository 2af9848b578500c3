//! Held-out blocks: a linear fit's design refitted with the terms of an
//! extension (or with its input through a lag of τ chosen on the training
//! rows) and scored on the contiguous block of rows it was not fitted to.

use super::extensions::{Extension, Term};
use super::FOLDS;
use crate::error::{Error, Result};
use crate::identification::lsq::{lsq, LinFit};
use crate::identification::{Base, Design, FitReport};
use crate::io::bench::BenchData;

/// g(x): the fit's regressor of its input (x for the lines, x² for k·ω²,
/// x³ for k_D·ω³, max(x, 0)^1.5 for the power law).
fn main_g(base: Base, x: f64) -> f64 {
    match base {
        Base::Line | Base::Quad | Base::Through => x,
        Base::Square => x * x,
        Base::Cube => x * x * x,
        Base::Pow15Offset => x.max(0.0).powf(1.5),
    }
}

/// `x` through the first-order lag ẋ_f = (x − x_f)/τ, stepped exactly for an
/// input held between rows: x_f += (1 − e^(−Δt/τ))·(x − x_f); empty cells
/// hold x_f.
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

/// A linear fit's design with what its extensions are fitted and held out
/// on: the file, the times (or sample numbers), the lag's grid of τ and the
/// held-out blocks.
pub(super) struct Ctx<'a> {
    pub(super) d: &'a BenchData,
    pub(super) report: &'a FitReport,
    pub(super) design: &'a Design,
    pub(super) t_full: Vec<f64>,
    /// Whether `t_full` is the file's time column (else the sample number).
    pub(super) is_time: bool,
    /// g(x), the law's regressor, on every row of the file.
    pub(super) g_full: Vec<f64>,
    pub(super) taus: Vec<f64>,
    pub(super) folds: Vec<Vec<usize>>,
}

impl<'a> Ctx<'a> {
    /// The context of `report`'s fit of `d`, or why it has none: not a
    /// linear fit, or too few rows for the held-out blocks.
    pub(super) fn new(d: &'a BenchData, report: &'a FitReport) -> Result<Ctx<'a>> {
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
        let folds: Vec<Vec<usize>> = (0..FOLDS)
            .map(|k| (k * n / FOLDS..(k + 1) * n / FOLDS).collect())
            .collect();
        let taus = lag_grid(&t_full, n);
        let g_full = design
            .input_full
            .iter()
            .map(|&x| main_g(design.base, x))
            .collect();
        Ok(Ctx {
            d,
            report,
            design,
            t_full,
            is_time,
            g_full,
            taus,
            folds,
        })
    }

    /// Rows of the design.
    pub(super) fn n(&self) -> usize {
        self.design.rows.len()
    }

    pub(super) fn t_unit(&self) -> &'static str {
        if self.is_time {
            "s"
        } else {
            "samples"
        }
    }

    /// The name of g(x), the law's regressor (`w²` for k·ω²).
    pub(super) fn gname(&self) -> String {
        let xname = self.design.input_name.as_str();
        self.design.base.columns(&[1.0], xname).1[0].clone()
    }

    /// `v` (one value per row of the file) on the design's rows.
    pub(super) fn on_rows(&self, v: &[f64]) -> Vec<f64> {
        self.design.rows.iter().map(|&r| v[r]).collect()
    }

    /// Columns on the given positions (indices into design.rows) for input
    /// values `xin` (full length).
    pub(super) fn columns(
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

    pub(super) fn fit(&self, xin: &[f64], extra: &[&[f64]], pos: &[usize]) -> Option<LinFit> {
        let (cols, names) = self.columns(xin, extra, pos);
        let refs: Vec<&str> = names.iter().map(String::as_str).collect();
        let y: Vec<f64> = pos.iter().map(|&p| self.design.y[p]).collect();
        lsq(&cols, &refs, &y).ok()
    }

    /// Input for a model, choosing τ on `train` when it lags.
    pub(super) fn input_for(
        &self,
        lag: bool,
        extra: &[&[f64]],
        train: &[usize],
    ) -> (Vec<f64>, Option<f64>) {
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
    pub(super) fn heldout(&self, lag: bool, extra: &[&[f64]]) -> f64 {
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

    /// The term an extension adds, with the baseline's regressors projected
    /// out (what is left for the data to tell apart).
    pub(super) fn added_term(&self, e: &Extension, tau: Option<f64>) -> Option<Vec<f64>> {
        let design = self.design;
        let raw: Vec<f64> = match (&e.term, tau) {
            (Term::Col(v), _) => v.clone(),
            (Term::Lag, Some(tau)) => {
                let xf = lowpass(&design.input_full, &self.t_full, tau);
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
        let (cols, names) = design.base.columns(&design.input(), &design.input_name);
        let refs: Vec<&str> = names.iter().map(String::as_str).collect();
        lsq(&cols, &refs, &raw).ok().map(|f| f.residuals)
    }
}

/// The lag's grid of τ: 24 values, logarithmic from half the median time
/// step to 0.3 of the run (in the units of `t`).
fn lag_grid(t: &[f64], n: usize) -> Vec<f64> {
    let span = {
        let a = t.first().copied().unwrap_or(0.0);
        let b = t.last().copied().unwrap_or(1.0);
        (b - a).abs().max(1e-9)
    };
    let dt = {
        let mut steps: Vec<f64> = t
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
    (0..24)
        .map(|k| 0.5 * dt * ((0.3 * span) / (0.5 * dt)).max(1.0).powf(k as f64 / 23.0))
        .collect()
}
