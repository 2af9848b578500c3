//! Where an unexplained error sits (FORMATS §5, `unexplained`): the
//! channels, the times, and the frequency that dominates the residual.
//!
//! A load swinging on a string under the vehicle, a loose arm, a gusty
//! room: a cause outside the catalogue shows as an error well beyond the
//! noise that no candidate explains. The diagnosis then names no cause;
//! it says where the error is, so that a person can look.

use super::engine::{Engine, Errors};
use super::log::CHANNELS;
use crate::model::Params;

/// The error the model leaves: per channel (normalised RMS), the worst
/// times, and the dominant frequency of the acceleration residual.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Residual {
    /// (channel, normalised RMS error), largest first.
    pub channels: Vec<(&'static str, f64)>,
    /// Start and end (s, the log's clock) of the worst windows.
    pub times: Vec<(f64, f64)>,
    /// The frequency (Hz) of the strongest sinusoid in the equation-error
    /// residual of the worst-fitting acceleration, its amplitude (m/s² or
    /// rad/s²) and the share of that residual's variance it carries.
    pub frequency: Option<(String, f64, f64, f64)>,
}

const ACC: [&str; 6] = ["ax", "ay", "az", "alpha_x", "alpha_y", "alpha_z"];

/// The residual of `p` on `eng`'s log, whose prediction errors over every
/// window are `e` ([`Engine::errors`] of `Part::All`).
pub fn locate(eng: &Engine, p: &Params, e: &Errors) -> Residual {
    let mut channels: Vec<(&'static str, f64)> = eng
        .channels
        .iter()
        .map(|&c| (CHANNELS[c], (e.nsse[c] / e.n[c].max(1) as f64).sqrt()))
        .collect();
    channels.sort_by(|a, b| b.1.total_cmp(&a.1));
    let mut w = e.per_window.clone();
    w.sort_by(|a, b| b.1.total_cmp(&a.1));
    let times = w
        .iter()
        .take(3)
        .map(|&(k, _)| {
            let (a, b) = eng.windows[k];
            (eng.log.t[a], eng.log.t[b])
        })
        .collect();
    Residual {
        channels,
        times,
        frequency: dominant_frequency(eng, p),
    }
}

/// The strongest sinusoid, between 0.1 Hz and a quarter of the sampling
/// rate, in the equation-error residual of the acceleration channel with
/// the largest residual: a least-squares fit of a·cos + b·sin at each
/// frequency of a grid (a periodogram that takes uneven sampling).
fn dominant_frequency(eng: &Engine, p: &Params) -> Option<(String, f64, f64, f64)> {
    let m = eng.eq_channels.len();
    if m == 0 {
        return None;
    }
    let raw = eng.eq_raw(p, None);
    let samples = &eng.eq_samples[eng.folds];
    let t: Vec<f64> = samples.iter().map(|&k| eng.log.t[k]).collect();
    let (k, _) = (0..m)
        .map(|k| {
            let v: f64 = raw.iter().skip(k).step_by(m).map(|x| x * x).sum();
            (k, v)
        })
        .max_by(|a, b| a.1.total_cmp(&b.1))?;
    let mut r: Vec<f64> = raw.iter().skip(k).step_by(m).copied().collect();
    let n = r.len().min(t.len());
    if n < 16 {
        return None;
    }
    let mean = r[..n].iter().sum::<f64>() / n as f64;
    for x in r.iter_mut() {
        *x -= mean;
    }
    let total: f64 = r[..n].iter().map(|x| x * x).sum();
    if total <= 0.0 {
        return None;
    }
    let span = t[n - 1] - t[0];
    let f_max = 0.25 / eng.log.median_dt().max(1e-6);
    let f_min = (0.1f64).max(2.0 / span.max(1e-6));
    let steps = 400;
    let freqs: Vec<f64> = (0..=steps)
        .map(|i| f_min * (f_max / f_min).powf(i as f64 / steps as f64))
        .collect();
    // The frequencies are independent: spread over the cores, the first
    // best in the grid's order kept.
    let fits = crate::par::map(&freqs, |&f| sinusoid_fit(&t[..n], &r[..n], f));
    let mut best: Option<(f64, f64, f64)> = None;
    for (f, fit) in freqs.iter().zip(fits) {
        let Some((explained, amp)) = fit else {
            continue;
        };
        if best.is_none_or(|(_, e, _)| explained > e) {
            best = Some((*f, explained, amp));
        }
    }
    let c = eng.eq_channels[k];
    best.map(|(f, e, amp)| (ACC[c].to_string(), f, amp, e / total))
}

/// The least-squares fit of a·cos(2πf·t') + b·sin(2πf·t') (t' from the
/// first sample) to the residual `r` at times `t`: the variance it
/// explains and its amplitude √(a² + b²); None where the two columns do not
/// tell a and b apart.
fn sinusoid_fit(t: &[f64], r: &[f64], f: f64) -> Option<(f64, f64)> {
    let w = std::f64::consts::TAU * f;
    let (mut cc, mut ss, mut cs, mut rc, mut rs) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for (tj, rj) in t.iter().zip(r) {
        let (s, c) = (w * (tj - t[0])).sin_cos();
        cc += c * c;
        ss += s * s;
        cs += c * s;
        rc += rj * c;
        rs += rj * s;
    }
    let det = cc * ss - cs * cs;
    if det <= 0.0 {
        return None;
    }
    let a = (rc * ss - rs * cs) / det;
    let b = (rs * cc - rc * cs) / det;
    Some((a * rc + b * rs, a.hypot(b)))
}
