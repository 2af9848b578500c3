//! How long the prediction windows are: as long as the model's open-loop
//! predictions carry information, and no longer.
//!
//! A free-flying quadrotor is open-loop unstable: an error of a degree in
//! the initial attitude (or an attitude the log does not measure at all)
//! turns, through gravity, into an error of ½·g·θ·t² in position, and a
//! window of a second is then mostly the prediction tumbling. What is left
//! of the model in such a window is noise that no cause can explain, and the
//! verdict comes to depend on the horizon. So the horizon is chosen from
//! the data and the model: among the horizons of [`GRID`] (up to the one
//! asked for), the longest at which the baseline predicts the log better
//! than holding the initial state does ([`super::engine::Engine::hold_error`]:
//! positions and angles moving on at their initial rates). Beyond it the
//! model knows less about the next samples than a straight line does.

use super::engine::Engine;
use crate::model::Params;

/// The horizons tried (s).
pub const GRID: [f64; 7] = [0.05, 0.1, 0.2, 0.3, 0.5, 0.75, 1.0];

/// One horizon tried: its length, the baseline's and the held state's
/// normalised RMS error.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Tried {
    pub horizon: f64,
    pub model: f64,
    pub hold: f64,
}

/// The horizon chosen and why.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct HorizonChoice {
    pub chosen: f64,
    /// What the user asked for (`--horizon`), an upper bound.
    pub asked: Option<f64>,
    pub tried: Vec<Tried>,
    /// A sentence for the report.
    pub why: String,
    /// How long the windows that fit parameters are (at most `chosen`), and
    /// why (see [`super::engine::Engine::fit_horizon_for`]).
    pub fit: f64,
    pub fit_why: String,
}

/// Choose the horizon for `eng`'s log and the baseline `base` (the asked
/// horizon, if any, is the longest allowed).
pub fn choose(eng: &Engine, base: &Params, asked: Option<f64>) -> HorizonChoice {
    let cap = asked.unwrap_or(1.0);
    let mut grid: Vec<f64> = GRID.iter().copied().filter(|&h| h <= cap + 1e-12).collect();
    if grid.last().is_none_or(|&h| h < cap - 1e-12) {
        grid.push(cap);
    }
    // Each horizon's windows; one too few for the folds, or the same as
    // the last one kept (a log shorter than ten horizons), is not tried.
    let mut kept: Vec<(f64, Vec<(usize, usize)>)> = Vec::new();
    for &h in &grid {
        let (h, windows) = eng.cut(h);
        let repeated = kept.last().is_some_and(|(k, _)| *k == h);
        if windows.len() >= 2 * eng.folds && !repeated {
            kept.push((h, windows));
        }
    }
    // Each is a simulation of the whole log: one horizon a core.
    let tried: Vec<Tried> = crate::par::map(&kept, |(h, windows)| {
        let model = eng.errors_over(base, windows.iter().enumerate()).total();
        let (sse, n) = eng.hold_error(windows);
        Tried {
            horizon: *h,
            model,
            hold: if n > 0 { (sse / n as f64).sqrt() } else { 0.0 },
        }
    });
    let informative = tried.iter().rev().find(|t| t.model < t.hold);
    let (chosen, why) = match (informative, tried.first()) {
        (Some(t), _) => (
            t.horizon,
            format!(
                "the longest horizon at which the model predicts the log better than holding the initial state ({:.2} against {:.2} noise units){}",
                t.model,
                t.hold,
                match tried.iter().find(|u| u.horizon > t.horizon) {
                    Some(u) => format!("; at {:.2} s it would not ({:.2} against {:.2})", u.horizon, u.model, u.hold),
                    None => String::new(),
                }
            ),
        ),
        (None, Some(t)) => (
            t.horizon,
            format!(
                "the shortest horizon tried: at none does the model predict better than holding the initial state ({:.2} against {:.2} noise units at {:.2} s)",
                t.model, t.hold, t.horizon
            ),
        ),
        (None, None) => (cap, "the log is too short for another".into()),
    };
    HorizonChoice {
        chosen,
        asked,
        tried,
        why,
        fit: chosen,
        fit_why: String::new(),
    }
}
