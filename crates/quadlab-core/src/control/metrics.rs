//! Step-response metrics of any sampled channel (a trajectory column, a
//! simulated second-order system, a measured log).
//!
//! For a step of the reference from `from` to `to` at `t_step`, with the
//! response y(t) sampled at increasing times and A = to − from:
//! - rise time: the time y needs to go from 10 % to 90 % of the step
//!   (from + 0.1·A to from + 0.9·A), first crossings, linearly interpolated
//!   between samples;
//! - overshoot: max(0, (y_peak − to)/A) with the peak taken in the direction
//!   of the step, as a fraction (0.05 = 5 %);
//! - settling time (2 %): from `t_step` to the moment after which
//!   |y − to| ≤ 0.02·|A| holds up to the end of the window (interpolated);
//!   `None` when y is outside the band at the end of the window;
//! - steady-state error: to − ȳ, ȳ the mean of y over the last 10 % of the
//!   window (at least the last sample).
//!
//! For the second-order system ω²/(s² + 2ζω·s + ω²) with 0 < ζ < 1 the
//! overshoot is exp(−ζπ/√(1 − ζ²)) and the peak comes at π/(ω·√(1 − ζ²)),
//! which the tests check.

use crate::error::{Error, Result};
use crate::integrator::Trajectory;

/// Which part of a response to measure.
#[derive(Clone, Debug, PartialEq)]
pub struct StepSpec {
    /// Channel name (a trajectory column: `x`, `z`, `yaw`, ...).
    pub channel: String,
    /// When the reference steps (s).
    pub t_step: f64,
    /// Reference before the step.
    pub from: f64,
    /// Reference after the step.
    pub to: f64,
    /// End of the window (s): the next change of the reference or the end
    /// of the run.
    pub t_end: f64,
}

/// The metrics of one step response.
#[derive(Clone, Debug, PartialEq)]
pub struct StepMetrics {
    /// 10–90 % rise time (s); `None` if y never reached 90 % of the step.
    pub rise_time: Option<f64>,
    /// Overshoot as a fraction of the step (≥ 0).
    pub overshoot: f64,
    /// Extreme value of y in the direction of the step.
    pub peak: f64,
    /// When the peak came, counted from the step (s).
    pub peak_time: f64,
    /// 2 % settling time counted from the step (s); `None` if not settled.
    pub settling_time: Option<f64>,
    /// to − mean of y over the last 10 % of the window.
    pub steady_state_error: f64,
}

/// Linear interpolation of the time at which y crosses `level` between
/// samples i−1 and i.
fn cross(t: &[f64], y: &[f64], i: usize, level: f64) -> f64 {
    let (t0, t1, y0, y1) = (t[i - 1], t[i], y[i - 1], y[i]);
    if y1 == y0 {
        t1
    } else {
        t0 + (level - y0) / (y1 - y0) * (t1 - t0)
    }
}

/// Step metrics of samples (t, y) for the step `spec` (uses the samples with
/// t_step ≤ t ≤ t_end).
pub fn step_metrics(t: &[f64], y: &[f64], spec: &StepSpec) -> Result<StepMetrics> {
    if t.len() != y.len() {
        return Err(Error::msg("step metrics: t and y differ in length"));
    }
    let amp = spec.to - spec.from;
    if !(amp.is_finite() && amp != 0.0) {
        return Err(Error::msg(format!(
            "step metrics of '{}': the step from {} to {} has no height",
            spec.channel, spec.from, spec.to
        )));
    }
    let idx: Vec<usize> = (0..t.len())
        .filter(|&i| t[i] >= spec.t_step - 1e-12 && t[i] <= spec.t_end + 1e-12)
        .collect();
    if idx.len() < 2 {
        return Err(Error::msg(format!(
            "step metrics of '{}': fewer than 2 samples between t = {} and {} s",
            spec.channel, spec.t_step, spec.t_end
        )));
    }
    if idx.iter().any(|&i| !y[i].is_finite() || !t[i].is_finite()) {
        return Err(Error::msg(format!(
            "step metrics of '{}': non-finite sample",
            spec.channel
        )));
    }
    let tw: Vec<f64> = idx.iter().map(|&i| t[i]).collect();
    // Normalised response: 0 before the step, 1 at the target.
    let yn: Vec<f64> = idx.iter().map(|&i| (y[i] - spec.from) / amp).collect();
    let first_cross = |level: f64| -> Option<f64> {
        if yn[0] >= level {
            return Some(tw[0]);
        }
        (1..yn.len())
            .find(|&i| yn[i] >= level)
            .map(|i| cross(&tw, &yn, i, level))
    };
    let rise_time = match (first_cross(0.1), first_cross(0.9)) {
        (Some(a), Some(b)) => Some(b - a),
        _ => None,
    };
    let (mut ipk, mut pk) = (0, yn[0]);
    for (i, &v) in yn.iter().enumerate() {
        if v > pk {
            pk = v;
            ipk = i;
        }
    }
    let overshoot = (pk - 1.0).max(0.0);
    let band = 0.02;
    let n = yn.len();
    let settling_time = if (yn[n - 1] - 1.0).abs() > band {
        None
    } else {
        match (0..n).rev().find(|&i| (yn[i] - 1.0).abs() > band) {
            None => Some(0.0_f64.max(tw[0] - spec.t_step)),
            Some(i) => {
                // Between samples i (outside) and i+1 (inside): where it enters.
                let level = if yn[i] > 1.0 { 1.0 + band } else { 1.0 - band };
                Some(cross(&tw, &yn, i + 1, level) - spec.t_step)
            }
        }
    };
    let span = tw[n - 1] - tw[0];
    let t_tail = tw[n - 1] - 0.1 * span;
    let tail: Vec<f64> = (0..n).filter(|&i| tw[i] >= t_tail).map(|i| yn[i]).collect();
    let mean_tail = tail.iter().sum::<f64>() / tail.len() as f64;
    Ok(StepMetrics {
        rise_time,
        overshoot,
        peak: spec.from + pk * amp,
        peak_time: tw[ipk] - spec.t_step,
        settling_time,
        steady_state_error: (1.0 - mean_tail) * amp,
    })
}

/// Step metrics of a trajectory channel (any column of FORMATS §3.2).
pub fn trajectory_step_metrics(tr: &Trajectory, spec: &StepSpec) -> Result<StepMetrics> {
    let y = tr.column(&spec.channel).ok_or_else(|| {
        Error::msg(format!(
            "step metrics: no channel '{}' (expected one of: {})",
            spec.channel,
            crate::integrator::TRAJ_COLS[1..].join(", ")
        ))
    })?;
    step_metrics(&tr.t, &y, spec)
}

impl std::fmt::Display for StepMetrics {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let opt = |x: Option<f64>| x.map_or("n/a".to_string(), |v| format!("{v:.3} s"));
        write!(
            f,
            "rise (10-90 %) {}, overshoot {:.2} %, settling (2 %) {}, steady-state error {:.2e}",
            opt(self.rise_time),
            100.0 * self.overshoot,
            opt(self.settling_time),
            self.steady_state_error
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    /// Unit step response of ω²/(s² + 2ζω s + ω²), 0 < ζ < 1 (analytic).
    fn second_order(zeta: f64, w: f64, t: f64) -> f64 {
        let wd = w * (1.0 - zeta * zeta).sqrt();
        let phi = zeta.acos();
        1.0 - (-zeta * w * t).exp() / (1.0 - zeta * zeta).sqrt() * (wd * t + phi).sin()
    }

    /// Root of f in [a, b] by bisection (f(a), f(b) of opposite signs).
    fn bisect(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64) -> f64 {
        let fa = f(a);
        for _ in 0..200 {
            let m = 0.5 * (a + b);
            if (f(m) > 0.0) == (fa > 0.0) {
                a = m;
            } else {
                b = m;
            }
        }
        0.5 * (a + b)
    }

    #[test]
    fn second_order_system_matches_the_analytic_values() {
        for &(zeta, w) in &[(0.3, 4.0), (0.5, 2.0), (0.7, 10.0)] {
            let dt = 1e-4;
            let t_step = 1.0;
            let t_end = 1.0 + 12.0 / (zeta * w);
            let n = ((t_end) / dt) as usize;
            let t: Vec<f64> = (0..=n).map(|i| i as f64 * dt).collect();
            let (from, to) = (2.0, -1.0); // a step down: signs must not matter
            let y: Vec<f64> = t
                .iter()
                .map(|&ti| {
                    if ti < t_step {
                        from
                    } else {
                        from + (to - from) * second_order(zeta, w, ti - t_step)
                    }
                })
                .collect();
            let spec = StepSpec {
                channel: "y".into(),
                t_step,
                from,
                to,
                t_end,
            };
            let m = step_metrics(&t, &y, &spec).unwrap();
            let wd = w * (1.0 - zeta * zeta).sqrt();
            let os = (-zeta * std::f64::consts::PI / (1.0 - zeta * zeta).sqrt()).exp();
            assert!(
                (m.overshoot - os).abs() < 1e-6,
                "overshoot {} vs {os}",
                m.overshoot
            );
            assert!(
                (m.peak_time - std::f64::consts::PI / wd).abs() < 2e-4,
                "peak time {}",
                m.peak_time
            );
            assert!((m.peak - (to + (to - from) * os)).abs() < 1e-5);
            // 10 % and 90 % crossings: first roots before the peak.
            let tp = std::f64::consts::PI / wd;
            let t10 = bisect(|s| second_order(zeta, w, s) - 0.1, 0.0, tp);
            let t90 = bisect(|s| second_order(zeta, w, s) - 0.9, 0.0, tp);
            let rise = m.rise_time.unwrap();
            assert!(
                (rise - (t90 - t10)).abs() < 1e-6,
                "rise {rise} vs {}",
                t90 - t10
            );
            // Settling: the last time |y − 1| = 0.02, found on the analytic
            // response by scanning backwards from the end for a band exit.
            let h = 1e-3;
            let mut s = t_end - t_step;
            while (second_order(zeta, w, s) - 1.0).abs() <= 0.02 {
                s -= h;
            }
            let level = if second_order(zeta, w, s) > 1.0 {
                1.02
            } else {
                0.98
            };
            let ts = bisect(|x| second_order(zeta, w, x) - level, s, s + h);
            let st = m.settling_time.unwrap();
            assert!((st - ts).abs() < 1e-6, "settling {st} vs {ts}");
            // Envelope estimate 4/(ζω) is within a factor of the exact value.
            assert!(st > 0.5 * 4.0 / (zeta * w) && st < 1.5 * 4.0 / (zeta * w));
            assert!(m.steady_state_error.abs() < 1e-3 * (to - from).abs());
        }
    }

    #[test]
    fn first_order_with_offset_no_overshoot_and_steady_error() {
        // y = 0.95·(1 − e^{−t/τ}): never overshoots, settles to 0.95 (outside the
        // 2 % band of 1), steady-state error 0.05.
        let tau = 0.5;
        let t: Vec<f64> = (0..=10000).map(|i| i as f64 * 1e-3).collect();
        let y: Vec<f64> = t.iter().map(|&s| 0.95 * (1.0 - (-s / tau).exp())).collect();
        let spec = StepSpec {
            channel: "z".into(),
            t_step: 0.0,
            from: 0.0,
            to: 1.0,
            t_end: 10.0,
        };
        let m = step_metrics(&t, &y, &spec).unwrap();
        assert_eq!(m.overshoot, 0.0);
        assert!(m.settling_time.is_none());
        assert!((m.steady_state_error - 0.05).abs() < 1e-6);
        let (t10, t90) = (
            -tau * (1.0 - 0.1 / 0.95_f64).ln(),
            -tau * (1.0 - 0.9 / 0.95_f64).ln(),
        );
        assert!((m.rise_time.unwrap() - (t90 - t10)).abs() < 1e-5);
        // Against a target of 0.95 it rises in τ·ln 9 and settles in τ·ln 50.
        let spec = StepSpec { to: 0.95, ..spec };
        let m = step_metrics(&t, &y, &spec).unwrap();
        assert!((m.rise_time.unwrap() - tau * 9f64.ln()).abs() < 1e-5);
        assert!((m.settling_time.unwrap() - tau * 50f64.ln()).abs() < 1e-5);
    }

    #[test]
    fn bad_inputs_are_errors_not_panics() {
        let spec = StepSpec {
            channel: "z".into(),
            t_step: 0.0,
            from: 1.0,
            to: 1.0,
            t_end: 1.0,
        };
        assert!(step_metrics(&[0.0, 1.0], &[0.0, 1.0], &spec).is_err());
        let spec = StepSpec { to: 2.0, ..spec };
        assert!(step_metrics(&[0.0], &[0.0], &spec).is_err());
        assert!(step_metrics(&[0.0, 1.0], &[0.0, f64::NAN], &spec).is_err());
        assert!(step_metrics(&[0.0, 1.0], &[0.0], &spec).is_err());
        let tr = Trajectory::default();
        let e = trajectory_step_metrics(
            &tr,
            &StepSpec {
                channel: "w".into(),
                ..spec
            },
        )
        .unwrap_err();
        assert!(e.to_string().contains("no channel 'w'"));
    }
}
