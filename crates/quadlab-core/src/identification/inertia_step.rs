//! `inertia-step`: a moment of inertia from a constant moment (test-benches
//! paper, eqs. 21–23: I = M_ext/α̈).
//!
//! With a constant moment M about one axis and nothing else acting, the
//! angular acceleration α = M/I is constant, so the angle is a parabola,
//! θ = θ0 + ω0·τ + ½·α·τ², and the rate a line, ω = ω0 + α·τ (τ = t − t_s).
//! When the file has a rate column (`rate`, or `p`/`q`/`r` for the axis) the
//! rate's line is fitted (the paper's second way), else the angle's
//! parabola; both by least squares with t-based 95 % intervals, and
//! I = M/α with the interval mapped through M/α (exact for a monotone map)
//! and the standard error by the delta method, |M|·se(α)/α².
//!
//! The constant-acceleration window is found automatically:
//! - its start is where the moment comes on (the first row of the first run
//!   of a moment column at ≥ half its largest magnitude) or, without a moment
//!   column, the onset of motion: the row t_s minimising the squared error
//!   of "at rest, then ½·α·(t − t_s)²" (or "at rest, then α·(t − t_s)") up to
//!   the largest excursion;
//!   (one row after the detected onset, so that no row at rest enters);
//! - its end: scanning forward, the fit so far predicts the next two rows,
//!   and the window ends where both miss by more than the 0.1 % point of
//!   their prediction t statistic (an abrupt end: a stop, the moment removed); within
//!   that, the window is the longest one in which the data show no gradual
//!   departure from constant acceleration: adding the next two powers of τ
//!   (τ³ and τ⁴ to the parabola, τ² and τ³ to the line) is not significant
//!   by an F test at 1 % (a lever arm that shortens, friction, a pendulum
//!   torque).
//!
//! The moment comes from `FitOptions::moment` (`--moment`), else the moment
//! column of the axis (`mx`/`my`/`mz`, or `moment`), else `# moment: M`
//! metadata. The axis from `FitOptions::axis`, else `# axis:`, else
//! `# rig: hinge-x|hinge-y`, else the one angle, rate or moment column
//! present.

use super::lsq::lsq;
use super::stats::{f_sf, t_quantile};
use super::{sig, Axis, Estimate, FitOptions, FitReport, Kind};
use crate::error::{Error, Result};
use crate::io::bench::BenchData;
use crate::json::num;
use serde_json::{Map, Value};

const MIN_ROWS: usize = 8;

fn axis_of(d: &BenchData, opts: &FitOptions) -> Result<Option<Axis>> {
    if let Some(a) = opts.axis {
        return Ok(Some(a));
    }
    if let Some(a) = d.meta("axis") {
        return Axis::parse(a)
            .map(Some)
            .map_err(|e| Error::key(&d.source, "# axis", e));
    }
    match d.meta("rig") {
        Some("hinge-x") => return Ok(Some(Axis::X)),
        Some("hinge-y") => return Ok(Some(Axis::Y)),
        _ => {}
    }
    let found: Vec<Axis> = [
        (Axis::X, ["roll", "p", "mx"]),
        (Axis::Y, ["pitch", "q", "my"]),
        (Axis::Z, ["yaw", "r", "mz"]),
    ]
    .iter()
    .filter(|(_, names)| names.iter().any(|n| d.has(n)))
    .map(|(a, _)| *a)
    .collect();
    match found.as_slice() {
        [one] => Ok(Some(*one)),
        [] => Ok(None),
        _ => Err(Error::in_file(
            &d.source,
            "inertia-step: columns for several axes: say which with --axis x|y|z (or # axis:)",
        )),
    }
}

fn pick<'a>(
    d: &'a BenchData,
    axis: Option<Axis>,
    per_axis: [&str; 3],
    generic: &str,
) -> Option<&'a crate::io::bench::Series> {
    axis.and_then(|a| d.get(per_axis[a.index()]))
        .or_else(|| d.get(generic))
}

/// Fit y on powers 0..=deg of τ over rows [s, e); returns (fit, RSS).
fn poly(t: &[f64], y: &[f64], s: usize, e: usize, deg: usize) -> Result<super::lsq::LinFit> {
    let t0 = t[s];
    let span = (t[e - 1] - t0).abs().max(f64::MIN_POSITIVE);
    // τ scaled to [0, 1] for conditioning; coefficients rescaled by callers.
    let tau: Vec<f64> = t[s..e].iter().map(|v| (v - t0) / span).collect();
    let cols: Vec<Vec<f64>> = (0..=deg)
        .map(|k| tau.iter().map(|v| v.powi(k as i32)).collect())
        .collect();
    let names: Vec<String> = (0..=deg).map(|k| format!("τ^{k}")).collect();
    let refs: Vec<&str> = names.iter().map(String::as_str).collect();
    lsq(&cols, &refs, &y[s..e])
}

/// The end (exclusive) of the first stretch from `s` that follows a
/// polynomial of degree `deg`: scanning forward, the fit on [s, e) predicts
/// rows e and e+1; when both miss by more than the two-sided 0.1 % point of
/// Student's t (the prediction error over σ̂·sqrt(1 + xᵀ(XᵀX)⁻¹x) is t with
/// the fit's degrees of freedom), the law has ended at e. Two in a row, so
/// that one noisy row does not end it: a false end needs two such misses
/// together, p ≈ 1e-6 per row.
fn first_break(t: &[f64], y: &[f64], s: usize, hi: usize, deg: usize) -> usize {
    let start = s + MIN_ROWS;
    if hi < start + 2 {
        return hi;
    }
    let stride = ((hi - s) / 1500).max(1);
    let scale = y[s..hi]
        .iter()
        .fold(0.0_f64, |a, v| a.max(v.abs()))
        .max(f64::MIN_POSITIVE);
    let mut e = start;
    while e + 1 < hi {
        if let Ok(f) = poly(t, y, s, e, deg) {
            let span = (t[e - 1] - t[s]).abs().max(f64::MIN_POSITIVE);
            let sigma2 = f.sigma2().max((1e-9 * scale).powi(2));
            let z = |i: usize| {
                let tau = (t[i] - t[s]) / span;
                let x: Vec<f64> = (0..=deg).map(|k| tau.powi(k as i32)).collect();
                let mut v = sigma2;
                for a in 0..=deg {
                    for b in 0..=deg {
                        v += x[a] * f.cov[(a, b)] * x[b];
                    }
                }
                (y[i] - f.predict(&x)) / v.sqrt()
            };
            let crit = t_quantile(0.9995, f.dof() as f64);
            if z(e).abs() > crit && z(e + 1).abs() > crit {
                return e;
            }
        }
        e += stride;
    }
    hi
}

/// Onset of motion: the s minimising "rest, then a·(t − t_s)^power".
fn onset(t: &[f64], y: &[f64], power: i32) -> usize {
    // Up to where the excursion first reaches 95 % of its largest: past
    // the constant acceleration, before a stop.
    let y0 = y[0];
    let big = y.iter().fold(0.0_f64, |a, v| a.max((v - y0).abs()));
    let end = y
        .iter()
        .position(|v| (v - y0).abs() >= 0.95 * big)
        .map_or(y.len(), |i| i + 1)
        .max(MIN_ROWS.min(y.len()));
    let last = end.saturating_sub(4);
    let step = (last / 300).max(1);
    let mut best = (f64::INFINITY, 0);
    let span = (t[end - 1] - t[0]).abs().max(f64::MIN_POSITIVE);
    let mut s = 0;
    while s < last {
        let ones = vec![1.0; end];
        let shape: Vec<f64> = t[..end]
            .iter()
            .map(|&v| {
                if v > t[s] {
                    ((v - t[s]) / span).powi(power)
                } else {
                    0.0
                }
            })
            .collect();
        if let Ok(f) = lsq(&[ones, shape], &["rest", "motion"], &y[..end]) {
            if f.rss < best.0 {
                best = (f.rss, s);
            }
        }
        s += step;
    }
    best.1
}

/// The moment's column and where it acts: the first run of rows at ≥ half
/// its largest magnitude, and its mean there (a note if it varies by more
/// than 1 %).
struct MomentRun<'a> {
    column: Option<&'a crate::io::bench::Series>,
    /// Rows [start, end) where the moment acts.
    rows: Option<(usize, usize)>,
    mean: Option<f64>,
}

fn moment_run<'a>(
    d: &'a BenchData,
    axis: Option<Axis>,
    n: usize,
    notes: &mut Vec<String>,
) -> Result<MomentRun<'a>> {
    let column = pick(d, axis, ["mx", "my", "mz"], "moment");
    let mut run = MomentRun {
        column,
        rows: None,
        mean: None,
    };
    let Some(mc) = column else {
        return Ok(run);
    };
    // Every row of the moment column: an empty cell would end the run
    // of the moment early and silently.
    let mv = d.need(&mc.name, Kind::InertiaStep.name(), &[mc.name.as_str()])?;
    let big = mv
        .iter()
        .filter(|v| v.is_finite())
        .fold(0.0_f64, |a, v| a.max(v.abs()));
    if !(big > 0.0) {
        return Ok(run);
    }
    let on = |v: f64| v.is_finite() && v.abs() >= 0.5 * big;
    let Some(s) = mv.iter().position(|&v| on(v)) else {
        return Ok(run);
    };
    let e = mv[s..].iter().position(|&v| !on(v)).map_or(n, |k| s + k);
    let mean = mv[s..e].iter().sum::<f64>() / (e - s) as f64;
    let sd = (mv[s..e]
        .iter()
        .map(|v| (v - mean) * (v - mean))
        .sum::<f64>()
        / (e - s) as f64)
        .sqrt();
    if sd > 0.01 * mean.abs() {
        notes.push(format!(
            "'{}' varies by {:.1} % while on: its mean is used",
            mc.column,
            100.0 * sd / mean.abs()
        ));
    }
    run.rows = Some((s, e));
    run.mean = Some(mean);
    Ok(run)
}

/// The constant moment M and where it comes from: `--moment`, else the
/// moment column's mean, else `# moment:`.
fn moment_of(d: &BenchData, opts: &FitOptions, run: &MomentRun) -> Result<(f64, String)> {
    let meta_moment = match d.meta("moment") {
        Some(v) => Some(
            v.parse::<f64>()
                .ok()
                .filter(|x| x.is_finite() && *x != 0.0)
                .ok_or_else(|| {
                    Error::key(
                        &d.source,
                        "# moment",
                        format!("must be a non-zero number (N·m), found '{v}'"),
                    )
                })?,
        ),
        None => None,
    };
    let (moment, moment_from) = match (opts.moment, run.mean, meta_moment) {
        (Some(m), _, _) => (m, "the --moment option".to_string()),
        (None, Some(m), _) => (
            m,
            format!(
                "column '{}'",
                run.column.map_or("", |c| c.column.as_str())
            ),
        ),
        (None, None, Some(m)) => (m, "# moment: metadata".to_string()),
        _ => {
            return Err(Error::in_file(
                &d.source,
                format!(
                    "inertia-step needs the constant moment M (N·m): give --moment M, a column mx/my/mz or moment, \
                     or '# moment: M' (columns found: {})",
                    d.header_list()
                ),
            ))
        }
    };
    if !(moment.is_finite() && moment != 0.0) {
        return Err(Error::msg(format!(
            "inertia-step: the moment must be finite and non-zero, found {moment}"
        )));
    }
    Ok((moment, moment_from))
}

/// The series fitted (the rate where there is one, else the angle) and
/// whether it is the rate.
fn series_of(d: &BenchData, axis: Option<Axis>) -> Result<(&crate::io::bench::Series, bool)> {
    let rate = pick(d, axis, ["p", "q", "r"], "rate");
    let angle = pick(d, axis, ["roll", "pitch", "yaw"], "angle");
    match (rate, angle) {
        (Some(r), _) => Ok((r, true)),
        (None, Some(a)) => Ok((a, false)),
        (None, None) => Err(d.missing("inertia-step (an angle or a rate)", &["angle", "rate"])),
    }
}

/// The rows' times (s) and whether the file gave them (else `--dt`).
fn times(d: &BenchData, opts: &FitOptions) -> Result<(Vec<f64>, bool)> {
    if d.has("t") {
        // An empty time cell is an error at its place, not a fall back to
        // row numbers.
        d.need("t", Kind::InertiaStep.name(), &["t"])?;
    }
    let (t, is_time) = d.time_or_index();
    if is_time {
        Ok((t, true))
    } else if let Some(dt) = opts.dt {
        Ok((t.iter().map(|i| i * dt).collect(), false))
    } else {
        Err(d.missing(
            "inertia-step (time, or --dt for evenly spaced rows)",
            &["t"],
        ))
    }
}

/// The window's first row: where the moment comes on, else one row past
/// the onset of motion (so that no row at rest enters); an error when
/// fewer than [`MIN_ROWS`] rows remain.
fn window_start(
    d: &BenchData,
    (t, y): (&[f64], &[f64]),
    run: Option<(usize, usize)>,
    use_rate: bool,
) -> Result<(usize, usize)> {
    let (lo, hi) = run.unwrap_or((0, y.len()));
    if hi - lo < MIN_ROWS {
        return Err(Error::in_file(
            &d.source,
            format!(
                "inertia-step: the moment acts on {} rows, at least {MIN_ROWS} needed",
                hi - lo
            ),
        ));
    }
    let s = if run.is_some() {
        lo
    } else {
        (onset(&t[lo..hi], &y[lo..hi], if use_rate { 1 } else { 2 }) + lo + 1).min(hi)
    };
    if hi - s < MIN_ROWS {
        return Err(Error::in_file(
            &d.source,
            format!(
                "inertia-step: only {} rows after the motion starts, at least {MIN_ROWS} needed",
                hi - s
            ),
        ));
    }
    Ok((s, hi))
}

/// The window's end (exclusive): first where the data break away from the
/// law (a stop, [`first_break`]), then the longest window before it in
/// which the next two powers of τ are not significant (F test at 1 %); the
/// shortest window, with a note, when none passes.
fn window_end(
    (t, y): (&[f64], &[f64]),
    s: usize,
    hi: usize,
    deg: usize,
    notes: &mut Vec<String>,
) -> usize {
    let hi = first_break(t, y, s, hi, deg);
    let mut cands: Vec<usize> = Vec::new();
    let room = hi - s - MIN_ROWS;
    let steps = room.min(120);
    for k in 0..=steps {
        cands.push(s + MIN_ROWS + (room * k).checked_div(steps).unwrap_or(0));
    }
    cands.dedup();
    for &e in cands.iter().rev() {
        let (Ok(base), Ok(ext)) = (poly(t, y, s, e, deg), poly(t, y, s, e, deg + 2)) else {
            continue;
        };
        let d2 = ext.dof() as f64;
        if d2 < 1.0 {
            continue;
        }
        // Exact data (to rounding): nothing to test.
        let scale = y[s..e].iter().fold(0.0_f64, |a, v| a.max(v.abs()));
        if (base.rss / (e - s) as f64).sqrt() <= 1e-10 * scale {
            return e;
        }
        let fstat = ((base.rss - ext.rss) / 2.0) / (ext.rss / d2).max(f64::MIN_POSITIVE);
        if f_sf(fstat, 2.0, d2) > 0.01 {
            return e;
        }
    }
    notes.push(format!(
        "no window of constant acceleration passes the test: the shortest ({MIN_ROWS} rows) is used"
    ));
    s + MIN_ROWS
}

/// α, its standard error and its 95 % interval from the fit's scaled
/// coefficient over a window `span` long: angle: c2/span² = α/2; rate:
/// c1/span = α.
fn acceleration(f: &super::lsq::LinFit, span: f64, use_rate: bool) -> (f64, f64, (f64, f64)) {
    if use_rate {
        let k = 1.0 / span;
        let (a, b) = f.ci95(1);
        (f.beta[1] * k, f.se[1] * k, (a * k, b * k))
    } else {
        let k = 2.0 / (span * span);
        let (a, b) = f.ci95(2);
        (f.beta[2] * k, f.se[2] * k, (a * k, b * k))
    }
}

/// I = M/α with its standard error by the delta method, |M|·se(α)/α², and
/// the interval mapped through M/α; an error when the series does not
/// accelerate, or accelerates against the moment.
fn inertia_of(
    d: &BenchData,
    column: &str,
    moment: f64,
    (alpha, alpha_se, (alo, ahi)): (f64, f64, (f64, f64)),
) -> Result<Estimate> {
    let inertia = moment / alpha;
    if !inertia.is_finite() {
        return Err(Error::in_file(
            &d.source,
            format!(
                "inertia-step: '{column}' does not accelerate (α = {alpha}): no inertia to find"
            ),
        ));
    }
    if !super::positive(inertia) {
        return Err(Error::in_file(
            &d.source,
            format!(
                "inertia-step: the {column} accelerates at {} rad/s² against the moment {moment} N·m: check the sign of the moment or the axis",
                sig(alpha)
            ),
        ));
    }
    let i_se = moment.abs() * alpha_se / (alpha * alpha);
    let ci = if alo * ahi > 0.0 {
        let (a, b) = (moment / alo, moment / ahi);
        (a.min(b), a.max(b))
    } else {
        (moment / ahi.max(alo), f64::INFINITY)
    };
    Ok(Estimate {
        name: "I".into(),
        value: inertia,
        stderr: i_se,
        ci95: ci,
        unit: "kg·m²".into(),
    })
}

/// `inertia-step`: I = M/α from the angle's parabola or the rate's line.
pub fn inertia_step(d: &BenchData, opts: &FitOptions) -> Result<FitReport> {
    let kind = Kind::InertiaStep;
    let axis = axis_of(d, opts)?;
    let (series, use_rate) = series_of(d, axis)?;
    let y = d
        .need(&series.name, kind.name(), &[series.name.as_str()])?
        .to_vec();
    let (t, is_time) = times(d, opts)?;
    let n = y.len();
    if n < MIN_ROWS {
        return Err(Error::in_file(
            &d.source,
            format!("inertia-step: too few rows: {n}, at least {MIN_ROWS} needed"),
        ));
    }
    let mut notes = Vec::new();
    let run = moment_run(d, axis, n, &mut notes)?;
    let (moment, moment_from) = moment_of(d, opts, &run)?;
    let deg = if use_rate { 1 } else { 2 };
    let (s, hi) = window_start(d, (&t, &y), run.rows, use_rate)?;
    let e = window_end((&t, &y), s, hi, deg, &mut notes);
    let f = poly(&t, &y, s, e, deg)
        .map_err(|er| Error::in_file(&d.source, format!("inertia-step: {er}")))?;
    let span = (t[e - 1] - t[s]).abs().max(f64::MIN_POSITIVE);
    let accel = acceleration(&f, span, use_rate);
    let estimate = inertia_of(d, &series.column, moment, accel)?;
    let (alpha, alpha_se, _) = accel;
    let window = Window {
        t: (t[s], t[e - 1]),
        lines: (d.line(s), d.line(e - 1)),
        rows: e - s,
    };
    let mut extra = Map::new();
    extra.insert(
        "method".into(),
        Value::String(if use_rate {
            "rate line".into()
        } else {
            "angle parabola".into()
        }),
    );
    extra.insert("column".into(), Value::String(series.column.clone()));
    extra.insert("moment".into(), num(moment));
    extra.insert("moment_from".into(), Value::String(moment_from.clone()));
    extra.insert("alpha".into(), num(alpha));
    extra.insert("alpha_stderr".into(), num(alpha_se));
    extra.insert("window".into(), window.to_json());
    let text_extra = vec![format!(
        "{} of '{}' from t = {} to {} {} (lines {}–{}, {} rows): α = {} ± {} rad/s², M = {moment} N·m from {moment_from}{}",
        if use_rate { "line" } else { "parabola" },
        series.column,
        sig(window.t.0),
        sig(window.t.1),
        if is_time { "s" } else { "s (from --dt)" },
        window.lines.0,
        window.lines.1,
        window.rows,
        sig(alpha),
        sig(alpha_se),
        axis.map_or(String::new(), |a| format!(", axis {}", a.name()))
    )];
    let (aic, bic) = f.aic_bic();
    Ok(FitReport {
        kind,
        source: d.source.clone(),
        format: d.format.name().into(),
        model: kind.model().into(),
        params: vec![estimate],
        rmse: f.rmse(),
        r2: f.r2(),
        n: f.n,
        dof: f.dof(),
        aic,
        bic,
        residuals: f.residuals.clone(),
        fitted: f.fitted.clone(),
        rows: (s..e).collect(),
        y_name: series.column.clone(),
        y_unit: if use_rate {
            "rad/s".into()
        } else {
            "rad".into()
        },
        notes,
        axis,
        covariance: None,
        extra,
        text_extra,
        design: None,
    })
}

/// The window of constant acceleration: its first and last times, file
/// lines and rows.
struct Window {
    t: (f64, f64),
    lines: (usize, usize),
    rows: usize,
}

impl Window {
    /// The JSON's `window`.
    fn to_json(&self) -> Value {
        let mut win = Map::new();
        win.insert("t_start".into(), num(self.t.0));
        win.insert("t_end".into(), num(self.t.1));
        win.insert("first_line".into(), Value::from(self.lines.0));
        win.insert("last_line".into(), Value::from(self.lines.1));
        win.insert("rows".into(), Value::from(self.rows));
        Value::Object(win)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn paper_inertia_from_its_moment_with_rest_and_stop() {
        // Ixx = 0.015 kg·m² under M = 0.125 N·m (test-benches paper):
        // at rest until 0.2 s, parabola, then a stop at 0.6 rad.
        let alpha: f64 = 0.125 / 0.015;
        let mut text = String::from("# rig: hinge-x\n# moment: 0.125\nt,roll\n");
        for i in 0..200 {
            let t = i as f64 * 0.005;
            let tau = (t - 0.2).max(0.0);
            let th = (0.5 * alpha * tau * tau).min(0.6);
            text.push_str(&format!("{t},{th}\n"));
        }
        let d = BenchData::parse(&text, "h.csv").unwrap();
        let r = inertia_step(&d, &FitOptions::default()).unwrap();
        assert!((r.value("I") - 0.015).abs() < 1e-9, "{}", r.value("I"));
        assert_eq!(r.axis, Some(Axis::X));
        // Window inside the parabola: from 0.2 s to before the stop.
        let t_stop = 0.2 + (2.0 * 0.6 / alpha).sqrt();
        let w = &r.extra["window"];
        assert!(w["t_start"].as_f64().unwrap() >= 0.2 - 1e-9);
        assert!(w["t_end"].as_f64().unwrap() <= t_stop + 1e-9, "{w}");
        assert!(w["rows"].as_u64().unwrap() > 40, "{w}");
    }

    #[test]
    fn rate_line_and_moment_column() {
        // q rises at α = 0.055/0.031 while my = 0.055 is applied.
        let alpha = 0.055 / 0.031;
        let mut text = String::from("t,q,my\n");
        for i in 0..100 {
            let t = i as f64 * 0.01;
            let on = (0.1..0.7).contains(&t);
            let q = if t < 0.1 {
                0.0
            } else if on {
                alpha * (t - 0.1)
            } else {
                alpha * 0.6
            };
            text.push_str(&format!("{t},{q},{}\n", if on { 0.055 } else { 0.0 }));
        }
        let d = BenchData::parse(&text, "q.csv").unwrap();
        let r = inertia_step(&d, &FitOptions::default()).unwrap();
        assert!((r.value("I") - 0.031).abs() < 1e-9, "{}", r.value("I"));
        assert_eq!(r.extra["method"], "rate line");
        assert_eq!(r.axis, Some(Axis::Y));
    }

    #[test]
    fn an_empty_moment_cell_is_an_error_naming_its_line_and_column() {
        let mut text = String::from("t,q,my\n");
        for i in 0..100 {
            let t = i as f64 * 0.01;
            let on = (0.1..0.7).contains(&t);
            let m = if i == 40 {
                String::new()
            } else if on {
                "0.055".into()
            } else {
                "0".into()
            };
            text.push_str(&format!("{t},{},{m}\n", t * 0.5));
        }
        let d = BenchData::parse(&text, "q.csv").unwrap();
        let e = inertia_step(&d, &FitOptions::default())
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "q.csv:42:3: column 'my': empty cell (inertia-step needs every row of it)"
        );
    }

    #[test]
    fn errors_say_what_is_missing() {
        let rows: String = (0..10).map(|i| format!("{i},{}\n", i * i)).collect();
        let d = BenchData::parse(&format!("t,roll\n{rows}"), "a.csv").unwrap();
        let e = inertia_step(&d, &FitOptions::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("needs the constant moment"), "{e}");
        let d = BenchData::parse(&format!("t,thrust\n{rows}"), "b.csv").unwrap();
        let e = inertia_step(&d, &FitOptions::default())
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("an angle or a rate") && e.contains("columns found: t, thrust"),
            "{e}"
        );
        let mut text = String::from("t,roll\n");
        for i in 0..20 {
            let t = i as f64 * 0.01;
            text.push_str(&format!("{t},{}\n", -t * t));
        }
        let d = BenchData::parse(&text, "c.csv").unwrap();
        let o = FitOptions {
            moment: Some(0.1),
            ..Default::default()
        };
        let e = inertia_step(&d, &o).unwrap_err().to_string();
        assert!(e.contains("against the moment"), "{e}");
    }
}
