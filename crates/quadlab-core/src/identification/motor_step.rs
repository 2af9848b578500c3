//! `motor-step`: the motor's first-order response to steps of its command,
//! ω(s)/u(s) = K/(T·s + 1) (survey eq. 21, where K = k_r·k_e/(B·R + k_r·k_e)
//! and T = J_r·R/(B·R + k_r·k_e)).
//!
//! The command `pwm` is held from each row's time to the next (zero-order
//! hold, FORMATS §3), and the speed obeys T·ω̇ = a(u) − ω with the
//! steady-state map a(u) = c + K·u. Between rows the solution is exact:
//!   ω_i = a(u_{i−1}) + (ω_{i−1} − a(u_{i−1}))·exp(−(t_i − t_{i−1})/T),
//! so the whole record is simulated from its first row, taken to be at
//! steady state (ω_0 = a(u_0): a step test starts from rest or a settled
//! operating point), and K, T, c are fitted to the measured ω by
//! Levenberg–Marquardt ([`super::nonlinear`]) with the Jacobian from the
//! sensitivity recursion; it is started from the best T of a logarithmic
//! grid, K and c solved linearly for each (the response is linear in them
//! for a fixed T). The covariance is σ̂²·(JᵀJ)⁻¹ at the minimum.
//!
//! The survey notes that K and T change with the operating point (its
//! Fig. 4), so each step — a row where the command changes by more than 1 %
//! of its range, held for at least five rows — is also fitted alone,
//! ω = a_j + (s_j − a_j)·exp(−(t − t_j)/T_j) with its own start s_j, final
//! value a_j and T_j; its gain is K_j = (a_j − a_{j−1})/(u_j − u_{j−1}),
//! a_{j−1} the previous step's final value when that step was fitted, else
//! s_j (settled before the step). These are listed under `steps`.
//!
//! T is a time constant in seconds (FORMATS §5: SI units), so the fit needs
//! the rows' times: a `t` column, or `FitOptions::dt` (`--dt`) for a file
//! without one whose rows are evenly spaced (Crazyflie logs). Without
//! either it is an error naming what is missing (it once gave T "in
//! samples", a number in no unit the contract knows).

use super::lsq::lsq;
use super::nonlinear::{levenberg_marquardt, NlFit};
use super::stats::t95;
use super::{sig, Estimate, FitOptions, FitReport, Kind};
use crate::error::{Error, Result};
use crate::io::bench::BenchData;
use crate::json::num;
use nalgebra::DMatrix;
use serde_json::{Map, Value};

const MIN_SEG: usize = 5;

/// Simulate ω for parameters [K, T, c] over rows [from, to).
fn simulate(t: &[f64], u: &[f64], k: f64, tc: f64, c: f64, out: &mut Vec<f64>) {
    out.clear();
    let mut w = c + k * u[0];
    out.push(w);
    for i in 1..t.len() {
        let a = c + k * u[i - 1];
        w = a + (w - a) * (-(t[i] - t[i - 1]) / tc).exp();
        out.push(w);
    }
}

/// Fit K, T, c to the whole record.
fn fit_record(t: &[f64], u: &[f64], w: &[f64]) -> Result<NlFit> {
    let n = t.len();
    let dt_min = t
        .windows(2)
        .map(|p| p[1] - p[0])
        .fold(f64::INFINITY, f64::min)
        .max(1e-12);
    let span = (t[n - 1] - t[0]).max(dt_min);
    let mut best = (f64::INFINITY, dt_min, 0.0, 0.0);
    let mut bk = Vec::new();
    let mut bc = Vec::new();
    for g in 0..60 {
        let tc = dt_min * 0.2 * (span / (0.2 * dt_min)).powf(g as f64 / 59.0);
        simulate(t, u, 1.0, tc, 0.0, &mut bk);
        simulate(t, u, 0.0, tc, 1.0, &mut bc);
        if let Ok(f) = lsq(&[bk.clone(), bc.clone()], &["K", "c"], w) {
            if f.rss < best.0 {
                best = (f.rss, tc, f.beta[0], f.beta[1]);
            }
        }
    }
    let x0 = [best.2, best.1, best.3];
    levenberg_marquardt(
        n,
        &x0,
        &["K", "T", "c"],
        |x, r| {
            if !super::positive(x[1]) {
                return false;
            }
            let mut m = Vec::with_capacity(n);
            simulate(t, u, x[0], x[1], x[2], &mut m);
            for i in 0..n {
                r[i] = w[i] - m[i];
            }
            true
        },
        |x, jm: &mut DMatrix<f64>| {
            let (k, tc, c) = (x[0], x[1], x[2]);
            // Sensitivities of ω_i to K, T, c (r = w − ω, so J = −∂ω).
            let mut om = c + k * u[0];
            let mut s = [u[0], 0.0, 1.0];
            for q in 0..3 {
                jm[(0, q)] = -s[q];
            }
            for i in 1..n {
                let dt = t[i] - t[i - 1];
                let e = (-dt / tc).exp();
                let a = c + k * u[i - 1];
                let de_dt = e * dt / (tc * tc);
                let da = [u[i - 1], 0.0, 1.0];
                let mut ns = [0.0; 3];
                for q in 0..3 {
                    ns[q] = da[q] * (1.0 - e) + e * s[q];
                }
                ns[1] += (om - a) * de_dt;
                om = a + (om - a) * e;
                s = ns;
                for q in 0..3 {
                    jm[(i, q)] = -s[q];
                }
            }
        },
    )
}

/// One step alone: [a, s, T] of ω = a + (s − a)·exp(−τ/T).
fn fit_step(t: &[f64], w: &[f64]) -> Result<NlFit> {
    let n = t.len();
    let t0 = t[0];
    let dt_min = t
        .windows(2)
        .map(|p| p[1] - p[0])
        .fold(f64::INFINITY, f64::min)
        .max(1e-12);
    let span = (t[n - 1] - t0).max(dt_min);
    let mut best = (f64::INFINITY, dt_min, w[n - 1], w[0]);
    for g in 0..60 {
        let tc = dt_min * 0.2 * (4.0 * span / (0.2 * dt_min)).powf(g as f64 / 59.0);
        let e: Vec<f64> = t.iter().map(|ti| (-(ti - t0) / tc).exp()).collect();
        let one_minus: Vec<f64> = e.iter().map(|v| 1.0 - v).collect();
        if let Ok(f) = lsq(&[one_minus, e], &["a", "s"], w) {
            if f.rss < best.0 {
                best = (f.rss, tc, f.beta[0], f.beta[1]);
            }
        }
    }
    levenberg_marquardt(
        n,
        &[best.2, best.3, best.1],
        &["a", "s", "T"],
        |x, r| {
            if !super::positive(x[2]) {
                return false;
            }
            for i in 0..n {
                let e = (-(t[i] - t0) / x[2]).exp();
                r[i] = w[i] - (x[0] + (x[1] - x[0]) * e);
            }
            true
        },
        |x, jm: &mut DMatrix<f64>| {
            for i in 0..n {
                let tau = t[i] - t0;
                let e = (-tau / x[2]).exp();
                jm[(i, 0)] = -(1.0 - e);
                jm[(i, 1)] = -e;
                jm[(i, 2)] = -(x[1] - x[0]) * e * tau / (x[2] * x[2]);
            }
        },
    )
}

/// The steps of the command: rows where pwm changes by more than 1 % of
/// its range, each with the rows it is held (to the next step), those held
/// for at least [`MIN_SEG`] rows; an error when there is none.
fn held_steps(d: &BenchData, u: &[f64]) -> Result<Vec<(usize, usize)>> {
    let n = u.len();
    let (umin, umax) = u
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let thr = 0.01 * (umax - umin);
    let steps: Vec<usize> = (1..n)
        .filter(|&i| thr > 0.0 && (u[i] - u[i - 1]).abs() > thr)
        .collect();
    if steps.is_empty() {
        return Err(Error::in_file(
            &d.source,
            "motor-step: the command 'pwm' never steps (no change of more than 1 % of its range)",
        ));
    }
    let held: Vec<(usize, usize)> = steps
        .iter()
        .enumerate()
        .map(|(k, &s)| (s, steps.get(k + 1).copied().unwrap_or(n)))
        .filter(|(s, e)| e - s >= MIN_SEG)
        .collect();
    if held.is_empty() {
        return Err(Error::in_file(
            &d.source,
            format!(
                "motor-step: too few rows after each step: {} steps, none held for {MIN_SEG} rows or more \
                 (a step response needs several samples while the command is held)",
                steps.len()
            ),
        ));
    }
    Ok(held)
}

/// Each held step fitted alone ([`fit_step`]): its JSON (line, time, from,
/// to, K, T with its interval, final ω, RMSE, or the error) and its line of
/// the table pushed onto `text`; K from the step's rise, or from the
/// previous step's final speed when it ends where this one starts.
fn each_step(
    d: &BenchData,
    (t, u, w): (&[f64], &[f64], &[f64]),
    held: &[(usize, usize)],
    (u_unit, k_unit, t_unit): (&str, &str, &str),
    text_extra: &mut Vec<String>,
) -> Vec<Value> {
    let mut steps_json = Vec::new();
    let mut prev: Option<(usize, f64, f64)> = None; // (end row, a, var a)
    for &(s, e) in held {
        let mut m = Map::new();
        m.insert("line".into(), Value::from(d.line(s)));
        m.insert("t".into(), num(t[s]));
        m.insert("from".into(), num(u[s - 1]));
        m.insert("to".into(), num(u[s]));
        m.insert("rows".into(), Value::from(e - s));
        let du = u[s] - u[s - 1];
        match fit_step(&t[s..e], &w[s..e]) {
            Ok(f) => {
                let tq1 = t95(f.dof());
                let (a, sa) = (f.x[0], f.x[1]);
                let (kj, var) = match prev {
                    Some((pe, pa, pv)) if pe == s => {
                        ((a - pa) / du, (f.cov[(0, 0)] + pv) / (du * du))
                    }
                    _ => (
                        (a - sa) / du,
                        (f.cov[(0, 0)] + f.cov[(1, 1)] - 2.0 * f.cov[(0, 1)]) / (du * du),
                    ),
                };
                let kse = var.max(0.0).sqrt();
                m.insert("K".into(), num(kj));
                m.insert("K_stderr".into(), num(kse));
                m.insert("T".into(), num(f.x[2]));
                m.insert("T_stderr".into(), num(f.se[2]));
                m.insert(
                    "T_ci95".into(),
                    crate::json::nums(&[f.x[2] - tq1 * f.se[2], f.x[2] + tq1 * f.se[2]]),
                );
                m.insert("w_final".into(), num(a));
                m.insert("rmse".into(), num((f.rss / f.n as f64).sqrt()));
                text_extra.push(format!(
                    "  line {}: {} → {} {u_unit}: K = {} ± {} {k_unit}, T = {} ± {} {t_unit}, final ω {} rad/s",
                    d.line(s),
                    sig(u[s - 1]),
                    sig(u[s]),
                    sig(kj),
                    sig(kse),
                    sig(f.x[2]),
                    sig(f.se[2]),
                    sig(a)
                ));
                prev = Some((e, a, f.cov[(0, 0)]));
            }
            Err(er) => {
                m.insert("error".into(), Value::String(er.to_string()));
                text_extra.push(format!("  line {}: {er}", d.line(s)));
                prev = None;
            }
        }
        steps_json.push(Value::Object(m));
    }
    steps_json
}

/// `motor-step`: K and T of K/(T·s + 1) from steps of `pwm` to `w`.
pub fn motor_step(d: &BenchData, opts: &FitOptions) -> Result<FitReport> {
    let kind = Kind::MotorStep;
    let needs = ["pwm", "w"];
    let u = d.need("pwm", kind.name(), &needs)?;
    let w = d.need("w", kind.name(), &needs)?;
    // The model's T is a time (s): the fit needs the rows' times, from a
    // `t` column (every cell filled) or from --dt for evenly spaced rows.
    let (t, t_unit) = match (d.has("t"), opts.dt) {
        (true, _) => (d.need("t", kind.name(), &["t"])?.to_vec(), "s"),
        (false, Some(dt)) if dt > 0.0 => ((0..d.rows()).map(|i| i as f64 * dt).collect(), "s"),
        _ => {
            return Err(d.missing(
                "motor-step (the time of each row: a column t, or --dt for evenly spaced rows)",
                &["pwm", "w", "t"],
            ))
        }
    };
    let n = u.len();
    let held = held_steps(d, u)?;
    let joint =
        fit_record(&t, u, w).map_err(|e| Error::in_file(&d.source, format!("motor-step: {e}")))?;
    let tq = t95(joint.dof());
    let u_unit = d.pwm_unit.unit();
    let k_unit = format!("(rad/s)/{u_unit}");
    let est = |j: usize, name: &str, unit: &str| Estimate {
        name: name.into(),
        value: joint.x[j],
        stderr: joint.se[j],
        ci95: (joint.x[j] - tq * joint.se[j], joint.x[j] + tq * joint.se[j]),
        unit: unit.into(),
    };
    let params = vec![est(0, "K", &k_unit), est(1, "T", t_unit)];
    let notes = d.notes.clone();
    let mut text_extra = vec![
        format!(
            "steady state ω = c + K·pwm with c = {} ± {} rad/s; the record is simulated from its first row",
            sig(joint.x[2]),
            sig(joint.se[2])
        ),
        format!("{} step(s) held for {MIN_SEG} rows or more, each fitted alone:", held.len()),
    ];
    let steps_json = each_step(
        d,
        (&t, u, w),
        &held,
        (u_unit, &k_unit, t_unit),
        &mut text_extra,
    );
    let mut extra = Map::new();
    extra.insert("steps".into(), Value::Array(steps_json));
    extra.insert("T_unit".into(), Value::String(t_unit.into()));
    extra.insert("c".into(), num(joint.x[2]));
    extra.insert("c_stderr".into(), num(joint.se[2]));
    let mean = w.iter().sum::<f64>() / n as f64;
    let tss: f64 = w.iter().map(|v| (v - mean) * (v - mean)).sum();
    let fitted: Vec<f64> = w.iter().zip(&joint.residuals).map(|(y, r)| y - r).collect();
    let (aic, bic) = super::lsq::aic_bic(joint.rss, joint.n, joint.p);
    Ok(FitReport {
        kind,
        source: d.source.clone(),
        format: d.format.name().into(),
        model: kind.model().into(),
        params,
        rmse: (joint.rss / joint.n as f64).sqrt(),
        r2: if tss > 0.0 {
            1.0 - joint.rss / tss
        } else {
            f64::NAN
        },
        n: joint.n,
        dof: joint.dof(),
        aic,
        bic,
        residuals: joint.residuals.clone(),
        fitted,
        rows: (0..n).collect(),
        y_name: "rotor speed".into(),
        y_unit: "rad/s".into(),
        notes,
        axis: None,
        // Of K and T (the params, in that order).
        covariance: Some(super::covariance_rows(&joint.cov, 2)),
        extra,
        text_extra,
        design: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn exact_steps_give_k_and_t() {
        // K = 0.9 (rad/s)/µs, T = 0.05 s, ω_ss = 0.9·(pwm − 1100);
        // steps 1100 → 1300 → 1500 µs, the second before the first settles.
        let (k, tc) = (0.9, 0.05);
        let mut text = String::from("t,pwm,w\n");
        let mut w = 0.0;
        let mut prev: Option<(f64, f64)> = None;
        for i in 0..300 {
            let t = i as f64 * 0.002;
            if let Some((tp, up)) = prev {
                let a = k * (up - 1100.0);
                w = a + (w - a) * (-(t - tp) / tc).exp();
            }
            let u = if t < 0.2 {
                1100.0
            } else if t < 0.25 {
                1300.0
            } else {
                1500.0
            };
            text.push_str(&format!("{t},{u},{w}\n"));
            prev = Some((t, u));
        }
        let d = BenchData::parse(&text, "s.csv").unwrap();
        let r = motor_step(&d, &FitOptions::default()).unwrap();
        assert!((r.value("K") - k).abs() < 1e-6, "{}", r.value("K"));
        assert!((r.value("T") - tc).abs() < 1e-6, "{}", r.value("T"));
        let steps = r.extra["steps"].as_array().unwrap();
        assert_eq!(steps.len(), 2);
        // Each step alone: the same T; the second step's K uses the first's
        // final value, not the unsettled speed it starts from.
        for s in steps {
            assert!((s["T"].as_f64().unwrap() - tc).abs() < 1e-6, "{s}");
            assert!((s["K"].as_f64().unwrap() - k).abs() < 1e-5, "{s}");
        }
        let e = motor_step(
            &BenchData::parse("t,pwm,w\n0,1,2\n1,1,3\n", "f").unwrap(),
            &FitOptions::default(),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("never steps"), "{e}");
    }

    #[test]
    fn a_step_response_without_times_is_an_error_unless_dt_gives_them() {
        let mut text = String::from("pwm,w\n");
        for i in 0..60 {
            let (u, w) = if i < 20 { (1100, 0.0) } else { (1300, 180.0) };
            text.push_str(&format!("{u},{w}\n"));
        }
        let d = BenchData::parse(&text, "s.csv").unwrap();
        let e = motor_step(&d, &FitOptions::default())
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("s.csv: motor-step"), "{e}");
        assert!(e.contains("missing: t (s)") && e.contains("--dt"), "{e}");
        assert!(e.lines().count() <= 3, "{e}");
        let opts = FitOptions {
            dt: Some(0.01),
            ..FitOptions::default()
        };
        assert!(motor_step(&d, &opts).is_ok());
        let e = BenchData::parse("t,pwm,w\n0,1100,0\n,1300,5\n", "e.csv")
            .and_then(|d| motor_step(&d, &FitOptions::default()))
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("e.csv:3:1: column 't': empty cell"), "{e}");
    }
}
