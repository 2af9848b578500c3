//! Diagnosis: what a model gets wrong in a measured log, the cause named
//! among the effects of FORMATS §4 (or `none`), the model extended with the
//! fitted effect, and the gain measured on held-out data (`quadlab diagnose`).
//!
//! The method, stage by stage ([`Job`] runs one stage per call, so the page
//! can show progress without freezing):
//! 1. Estimate the state at every sample (smoothing, derived velocities and
//!    rates, rotor speeds through any lag) and the noise of each channel.
//! 2. Cut the log into windows of a fixed horizon, dealt into K folds.
//!    Baseline: the short-horizon prediction error of the user's model on
//!    every window (see [`engine`]).
//! 3. Every candidate effect is fitted by equation error (fast, linear for
//!    most effects; several starts for the non-linear ones) on the windows of
//!    all folds but one, and scored on that one: each window is scored by
//!    parameters fitted without it (cross-validation).
//! 4. The best few are refined by prediction error (Levenberg–Marquardt on
//!    the training windows of each fold) and scored again.
//! 5. A candidate names the cause only if it beats the noise: a held-out
//!    gain above `min_gain` and a likelihood-ratio score above
//!    `significance` even without the one window it improves most, with a
//!    value inside its plausible range and, where the log measures no roll
//!    or pitch, a rotor's change beyond the spread of a healthy vehicle's
//!    rotors ([`candidates::ROTOR_SPREAD`]). Then the
//!    other candidates are tried on top of it, for logs with more than one
//!    effect. The extended model's parameters are finally fitted to every
//!    window.
//!
//! Where each part is: [`log`] reads a log, [`estimate`] the states and the
//! noise, [`windows`] cuts the prediction windows, [`engine`] computes both
//! errors, [`horizon`] chooses the horizon, [`candidates`] and [`causes`]
//! list what can be tried (fitted by the crate's one Levenberg–Marquardt
//! solver, [`crate::identification::nonlinear`]); `job.rs` holds [`Job`], the stages (with
//! `job/fitting.rs`, how a candidate is fitted and scored, and
//! `job/summary.rs`, the report put together), `stats.rs` the held-out
//! scores, `report.rs` the [`Report`] with its JSON and text, [`residual`]
//! where an unexplained error sits, [`synth`] synthetic logs with hidden
//! effects.

pub mod candidates;
pub mod causes;
pub mod engine;
pub mod estimate;
pub mod horizon;
mod job;
pub mod log;
mod report;
pub mod residual;
mod stats;
pub mod synth;
pub mod windows;

pub use job::{fits_from_wire, fits_to_wire, Fitted, Job, Options, Share, Stage};
pub use report::{fmt_params, CandidateResult, ChannelError, Report, ResidualSeries, WorstWindow};

use crate::error::Result;
use crate::model::Params;
use log::Log;

/// Diagnose `log` against `params` (the job works on a copy of the log).
pub fn diagnose(log: &Log, params: &Params, opts: Options) -> Result<Report> {
    Ok(Job::new(log.clone(), params, opts)?.run())
}
