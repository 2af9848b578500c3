//! The two ways a model is compared with a log.
//!
//! - **Equation error** (fast, for first estimates and for explaining): at
//!   each sample the model's accelerations (v̇, ν̇) at the smoothed measured
//!   state are compared with the accelerations estimated from the data.
//! - **Short-horizon prediction error** (the contract's held-out metric): the
//!   log is cut into windows of a fixed horizon; each window starts from the
//!   smoothed measured state and is simulated open loop with the logged
//!   inputs (zero-order hold, RK4); the prediction is compared with the raw
//!   measurement at every sample. Re-initialising per window keeps an
//!   unstable free-flying vehicle from drifting away. Errors are divided by
//!   each channel's noise level, so the channels add up like a likelihood.
//!   Windows are dealt round-robin into K folds for cross-validation: a fit
//!   on the other folds is scored on each fold, so every window is held out
//!   once and no window is scored by parameters fitted to it.

use super::estimate::{lagged_rotors, Series};
use super::horizon::{self, HorizonChoice};
use super::log::{is_angle, Log, CHANNELS};
use crate::effects::input_delay::Cursor;
use crate::integrator::rk4;
use crate::integrator::state_to_row;
use crate::model::dynamics::{ix, AttitudeForm, Command, State, NX};
use crate::model::frames::quat_from_euler;
use crate::num::MinMax;
use crate::{Model, Params};
use std::sync::Arc;

mod eq_batches;
mod eq_held_out;
mod eq_inputs;
mod lockstep;
mod series_cache;
pub mod speed_noise;

pub use eq_held_out::HeldOut;
use series_cache::SeriesCache;

/// The bytes of one row of a rotor-speed series (four f64).
const SERIES_ROW_BYTES: usize = std::mem::size_of::<[f64; 4]>();

/// Which windows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Part {
    /// Every fold but this one (what a fold's parameters are fitted to).
    Train(usize),
    /// This fold only (where they are scored).
    Test(usize),
    /// Every window.
    All,
}

/// Errors of a model on a set of windows.
#[derive(Clone, Debug, Default)]
pub struct Errors {
    /// Normalised squared error summed per window: (window, error).
    pub per_window: Vec<(usize, f64)>,
    /// Raw squared error (channel units) and count, per channel.
    pub sse: [f64; 12],
    pub n: [usize; 12],
    /// Normalised squared error per channel.
    pub nsse: [f64; 12],
}

impl Errors {
    /// Add the errors of window `w`, predicted as `rows` (sample, row), on
    /// the samples where each of `views` is measured.
    fn add_window(&mut self, views: &[ChannelView<'_>], w: usize, rows: &[(usize, [f64; 12])]) {
        let mut sw = 0.0;
        for (k, row) in rows {
            for v in views {
                if !v.measured_at(*k) {
                    continue;
                }
                let d = v.residual(*k, row);
                let nd = d / v.scale;
                self.sse[v.c] += d * d;
                self.nsse[v.c] += nd * nd;
                self.n[v.c] += 1;
                sw += nd * nd;
            }
        }
        self.per_window.push((w, sw));
    }

    /// Add the errors of other windows.
    pub fn merge(&mut self, o: &Errors) {
        self.per_window.extend_from_slice(&o.per_window);
        for c in 0..12 {
            self.sse[c] += o.sse[c];
            self.nsse[c] += o.nsse[c];
            self.n[c] += o.n[c];
        }
    }

    /// Per-window errors in window order.
    pub fn by_window(&self) -> Vec<f64> {
        let mut v = self.per_window.clone();
        v.sort_by_key(|(w, _)| *w);
        v.into_iter().map(|(_, e)| e).collect()
    }

    /// The normalised RMS error (the diagnosis' error number).
    pub fn total(&self) -> f64 {
        let s: f64 = self.nsse.iter().sum();
        let n: usize = self.n.iter().sum();
        if n == 0 {
            0.0
        } else {
            (s / n as f64).sqrt()
        }
    }
    /// RMS error of one channel, in its unit.
    pub fn rmse(&self, c: usize) -> f64 {
        if self.n[c] == 0 {
            0.0
        } else {
            (self.sse[c] / self.n[c] as f64).sqrt()
        }
    }
}

/// Everything precomputed about a log (which it shares, so that a staged
/// diagnosis can own both).
pub struct Engine {
    pub log: Arc<Log>,
    pub series: Series,
    /// Channels compared: measured ones that the rig moves.
    pub channels: Vec<usize>,
    /// Normalisation per channel (noise σ, floored).
    pub scale: [f64; 12],
    /// Windows as (first sample, last sample).
    pub windows: Vec<(usize, usize)>,
    /// The fold of each window.
    pub fold: Vec<usize>,
    /// The windows parameters are fitted on by prediction error (pieces of
    /// `windows`, at most `fit_horizon` long: see [`Engine::fit_horizon_for`]),
    /// and the fold of each (that of the window it lies in).
    pub fit_windows: Vec<(usize, usize)>,
    pub fit_fold: Vec<usize>,
    pub fit_horizon: f64,
    /// Gravity, m/s² (the baseline's).
    g: f64,
    pub folds: usize,
    pub horizon: f64,
    /// How the horizon was chosen.
    pub choice: HorizonChoice,
    /// Samples used for the equation error: per fold, its training
    /// windows'; then every window's; then, per fold, its own windows'
    /// (those of every window that lie in the fold, [`HeldOut`]).
    pub eq_samples: Vec<Vec<usize>>,
    /// Each fold's held-out samples in blocks.
    pub held_out: HeldOut,
    /// The same samples four at a time, as the model's lanes take them.
    eq_batches: Vec<Vec<eq_batches::EqBatch>>,
    /// Equation-error channels: 0..3 linear acceleration, 3..6 angular.
    pub eq_channels: Vec<usize>,
    pub eq_scale: [f64; 6],
    /// Largest RK4 step inside a sample interval.
    pub dt_max: f64,
    /// The smoothed measured state at every sample (rotor speeds left 0).
    states: Vec<State>,
    /// The rotor-speed series last used, by (lag, delay): most fits leave
    /// both alone, and the lag filter over the whole log would otherwise be
    /// redone at every evaluation.
    rotor_cache: SeriesCache<RotorKey, Vec<[f64; 4]>>,
    /// The inputs of every row as the equation error sees them: filtered
    /// as the linear (0) and angular (1) accelerations were estimated
    /// (`eq_inputs.rs`).
    eq_commands: [Vec<Command>; 2],
    /// By (lag, delay), the rotor speeds that each of `eq_commands` drives
    /// through the lag (see `Engine::eq_rotors`).
    eq_rotor_cache: SeriesCache<RotorKey, [Vec<[f64; 4]>; 2]>,
    /// The noise σ of each measured rotor speed (`speed_noise.rs`); None
    /// where the log measures none.
    speed_sigma: Option<[f64; 4]>,
}

/// A rotor-speed series filtered as the linear and the angular
/// accelerations were estimated.
type EqRotors = Arc<[Vec<[f64; 4]>; 2]>;

/// Rotor speeds over the log, shared between evaluations.
pub type Rotors = Arc<Vec<[f64; 4]>>;
/// What a rotor-speed series depends on: the lag's time constant and the
/// delay (their bits: the same parameters give the same series).
type RotorKey = (Option<u64>, u64);

/// Remove the least-squares constant (and, with `ramp`, the ramp in `t`)
/// from `r`.
fn project_out(r: &mut [f64], t: &[f64], ramp: bool) {
    let n = r.len().min(t.len());
    if n == 0 {
        return;
    }
    let nf = n as f64;
    let mr = r[..n].iter().sum::<f64>() / nf;
    if !ramp || n < 3 {
        for v in r[..n].iter_mut() {
            *v -= mr;
        }
        return;
    }
    let mt = t[..n].iter().sum::<f64>() / nf;
    let (mut stt, mut str_) = (0.0, 0.0);
    for i in 0..n {
        let dt = t[i] - mt;
        stt += dt * dt;
        str_ += dt * (r[i] - mr);
    }
    let slope = if stt > 0.0 { str_ / stt } else { 0.0 };
    for i in 0..n {
        r[i] -= mr + slope * (t[i] - mt);
    }
}

/// One compared channel: its measurements, which rows hold new ones, and
/// its noise scale (the loops over predicted samples read these directly).
struct ChannelView<'a> {
    c: usize,
    meas: Option<&'a [f64]>,
    fresh: Option<&'a [bool]>,
    scale: f64,
}

impl ChannelView<'_> {
    /// Whether row `k` holds a new measurement (not an empty cell or a
    /// stale repeat): predictions are compared there only.
    #[inline]
    fn measured_at(&self, k: usize) -> bool {
        self.fresh.is_none_or(|f| f[k])
    }

    /// Prediction minus measurement at row `k` (angles wrapped to (−π, π]).
    #[inline]
    fn residual(&self, k: usize, row: &[f64; 12]) -> f64 {
        let meas = self.meas.map_or(0.0, |v| v[k]);
        let d = row[self.c] - meas;
        let d = if is_angle(self.c) { wrap(d) } else { d };
        // A prediction that left physics counts as a very large error.
        if d.is_finite() {
            d
        } else {
            1e6
        }
    }
}

/// Whether a window of fold `fold` belongs to `part`.
fn in_part(fold: usize, part: Part) -> bool {
    match part {
        Part::Train(f) => fold != f,
        Part::Test(f) => fold == f,
        Part::All => true,
    }
}

/// The pieces of the interval from sample j to j + 1 over which one command
/// acts (`input_delay`'s schedule): without a delay the interval itself,
/// under row j's command (the log's times increase strictly, so that is
/// what the schedule would give, without its search).
#[inline]
fn pieces_of(
    t: &[f64],
    cursor: &mut Cursor,
    delay: f64,
    j: usize,
    mut piece: impl FnMut(f64, f64, usize),
) {
    if delay == 0.0 {
        piece(t[j], t[j + 1], j);
    } else {
        cursor.pieces(t, delay, t[j], t[j + 1], piece);
    }
}

/// The `input_delay` of a model (0 without it).
fn delay_of(p: &Params) -> f64 {
    p.effects.input_delay.as_ref().map_or(0.0, |d| d.delay)
}

fn wrap(d: f64) -> f64 {
    // Inside (−π, π) the rounding below gives ±0 and d comes back unchanged
    // (−0 as +0, hence the + 0.0): skip the call to `round` in the common
    // case, with the same result bit for bit.
    if d.abs() < std::f64::consts::PI {
        return d + 0.0;
    }
    let tau = std::f64::consts::TAU;
    d - (d / tau).round() * tau
}

impl Engine {
    /// Prepare a log for comparisons against models derived from `base`.
    pub fn new(
        log: impl Into<Arc<Log>>,
        base: &Params,
        horizon: Option<f64>,
        folds: usize,
    ) -> Engine {
        let log: Arc<Log> = log.into();
        let series = Series::estimate(&log);
        let rig = log.rig;
        let channels: Vec<usize> = log
            .measured()
            .into_iter()
            .filter(|&c| {
                if c < 6 {
                    rig.translates()
                } else {
                    rig.allows(CHANNELS[c])
                }
            })
            .collect();
        let mut scale = [1.0; 12];
        for &c in &channels {
            let y = log.meas[c].as_deref().unwrap_or(&[]);
            let mean = y.iter().sum::<f64>() / y.len().max(1) as f64;
            let sd =
                (y.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / y.len().max(1) as f64).sqrt();
            scale[c] = series.sigma[c].fmax(1e-3 * sd).fmax(1e-9);
        }
        let n = log.t.len();
        let known = &series.known;
        let mut eq_channels = Vec::new();
        if rig.translates() && (0..6).any(|c| log.meas[c].is_some()) {
            eq_channels.extend([0, 1, 2]);
        }
        let free = rig.free_rates();
        for ax in 0..3 {
            if free[ax]
                && (known[9 + ax] && (log.meas[9 + ax].is_some() || log.meas[6 + ax].is_some()))
            {
                eq_channels.push(3 + ax);
            }
        }
        let mut eng = Engine {
            log,
            series,
            channels,
            scale,
            windows: Vec::new(),
            fold: Vec::new(),
            fit_windows: Vec::new(),
            fit_fold: Vec::new(),
            fit_horizon: 0.0,
            g: base.g,
            folds: folds.max(2),
            horizon: 0.0,
            choice: HorizonChoice::default(),
            eq_samples: Vec::new(),
            held_out: HeldOut::default(),
            eq_batches: Vec::new(),
            eq_channels,
            eq_scale: [1.0; 6],
            dt_max: 0.005,
            states: Vec::new(),
            rotor_cache: SeriesCache::for_series_of(n * SERIES_ROW_BYTES),
            eq_commands: [Vec::new(), Vec::new()],
            eq_rotor_cache: SeriesCache::for_series_of(2 * n * SERIES_ROW_BYTES),
            speed_sigma: None,
        };
        eng.speed_sigma = speed_noise::speed_sigma(&eng.log);
        eng.states = (0..n).map(|k| eng.smoothed_state(k)).collect();
        let cmds: Vec<Command> = (0..n).map(|j| eng.command(j)).collect();
        // The two filters are independent: one a core.
        let by = [eng.series.acc_by, eng.series.alpha_by];
        let mut filtered =
            crate::par::map(&by, |&b| eq_inputs::filter_commands(&eng.log.t, &cmds, b));
        let angular = filtered.pop().unwrap_or_default();
        eng.eq_commands = [filtered.pop().unwrap_or_default(), angular];
        eng.choice = horizon::choose(&eng, base, horizon);
        eng.set_windows(eng.choice.chosen);
        eng.choice.fit = eng.fit_horizon;
        eng.choice.fit_why = eng.fit_why();
        // Equation-error normalisation: the robust spread of the baseline's
        // residual per channel.
        let r = eng.eq_raw(base, None);
        let m = eng.eq_channels.len();
        for (k, &c) in eng.eq_channels.clone().iter().enumerate() {
            let mut v: Vec<f64> = r
                .iter()
                .skip(k)
                .step_by(m.max(1))
                .map(|x| x.abs())
                .collect();
            if v.is_empty() {
                continue;
            }
            let mid = v.len() / 2;
            let (_, med, _) = v.select_nth_unstable_by(mid, f64::total_cmp);
            eng.eq_scale[c] = (*med * 1.4826).fmax(1e-9);
        }
        eng
    }

    /// Cut the log into windows of `h` seconds, deal them into the folds,
    /// and pick the equation-error samples of each fold.
    pub fn set_windows(&mut self, h: f64) {
        let (h, windows) = self.cut(h);
        let log = &*self.log;
        let starts = super::windows::start_rows(log, &self.channels);
        let nw = windows.len();
        let folds = self.folds;
        let fold: Vec<usize> = (0..nw).map(|i| i % folds).collect();
        let subsample = |mut v: Vec<usize>| {
            if v.len() > 4000 {
                let step = v.len().div_ceil(4000);
                v = v.into_iter().step_by(step).collect();
            }
            v
        };
        let mut eq_samples: Vec<Vec<usize>> = (0..folds)
            .map(|f| {
                subsample(
                    windows
                        .iter()
                        .enumerate()
                        .filter(|(w, _)| fold[*w] != f)
                        .flat_map(|(_, &(a, b))| a..b)
                        .filter(|&k| starts[k])
                        .collect(),
                )
            })
            .collect();
        eq_samples.push(subsample(
            windows
                .iter()
                .flat_map(|&(a, b)| a..b)
                .filter(|&k| starts[k])
                .collect(),
        ));
        let mut hf = self.fit_horizon_for(h);
        // Pieces as long as the windows are the windows; and every fold's
        // training part needs pieces, else the whole windows.
        let mut fit = (windows.clone(), fold.clone());
        if hf < h - 1e-12 {
            let pieces = super::windows::pieces(&windows, &fold, &self.cut(hf).1);
            if (0..folds).any(|f| pieces.1.iter().all(|&g| g == f)) {
                hf = h;
            } else {
                fit = pieces;
            }
        } else {
            hf = h;
        }
        let held_out = HeldOut::of(
            &log.t,
            &windows,
            &fold,
            folds,
            &eq_samples[folds],
            self.eq_block_length(),
        );
        eq_samples.extend(held_out.samples.iter().cloned());
        let (fit_windows, fit_fold) = fit;
        self.windows = windows;
        self.fold = fold;
        self.fit_windows = fit_windows;
        self.fit_fold = fit_fold;
        self.fit_horizon = hf.fmin(h);
        self.eq_batches = eq_samples.iter().map(|s| self.eq_batches_of(s)).collect();
        self.eq_samples = eq_samples;
        self.held_out = held_out;
        self.horizon = h;
    }

    /// How long the windows that fit parameters by prediction error may be.
    ///
    /// An error δθ in a window's initial attitude tilts the thrust and moves
    /// the predicted position by ½·g·δθ·t², a drift that is random from window
    /// to window; a damping effect (drag) shrinks it, and a fit on windows
    /// long enough for that drift to exceed the position noise σ_p takes
    /// drag for the cure of the drift (it fits a drag too strong, the
    /// stronger the longer the windows). So the fitting windows end where
    /// ½·g·δθ·t² = σ_p: t = √(2·σ_p/(g·δθ)), at least the shortest horizon
    /// tried; the scoring windows keep `h`. δθ is the error of the initial
    /// attitude, a local quadratic's value over the n samples of the state's
    /// smoothing: 1.5·σ_θ/√n (the quadratic's variance at its centre, about
    /// 9/4·σ²/n), with σ_θ and σ_p the log's noise in angle and position
    /// (the smallest of the measured axes).
    pub fn fit_horizon_for(&self, h: f64) -> f64 {
        let Some((sp, initial)) = self.drift_terms() else {
            return h;
        };
        (2.0 * sp / (self.g * initial))
            .sqrt()
            .fmax(super::horizon::GRID[0])
            .fmin(h)
    }

    /// (σ_p, δθ) of [`Engine::fit_horizon_for`]: the position noise and the
    /// error of a window's initial attitude; None without positions and
    /// angles.
    fn drift_terms(&self) -> Option<(f64, f64)> {
        let measured = |r: std::ops::Range<usize>| {
            r.filter(|c| self.channels.contains(c))
                .map(|c| self.scale[c])
                .fold(f64::INFINITY, f64::min)
        };
        let (sp, sa) = (measured(0..3), measured(6..9));
        if !(sp.is_finite() && sa.is_finite() && sa > 0.0) {
            return None;
        }
        let dt = self.log.median_dt().fmax(1e-6);
        let n = 2.0 * super::estimate::state_half(dt) / dt + 1.0;
        Some((sp, 1.5 * sa / n.sqrt()))
    }

    /// Why the parameters are fitted over windows of `fit_horizon`, for the
    /// report.
    pub fn fit_why(&self) -> String {
        match self.drift_terms() {
            Some((sp, initial)) if self.fit_horizon < self.horizon - 1e-12 => format!(
                "the parameters are fitted over pieces of {:.2} s of the windows: beyond that, the drift an error of the initial attitude starts (½·g·δθ·t², δθ = {:.1e} rad) outgrows the position noise ({:.1e} m), and a fit over longer windows takes a drag for its cure; the held-out windows keep {:.2} s",
                self.fit_horizon, initial, sp, self.horizon
            ),
            _ => "the parameters are fitted over the prediction windows themselves".into(),
        }
    }

    /// The windows of `h` seconds (at most a tenth of the log, the horizon
    /// they are cut for, returned first). Windows start after the smoothing
    /// edge and hold at least 3 samples; gaps are stepped over, never a stop
    /// (see windows.rs).
    pub fn cut(&self, h: f64) -> (f64, Vec<(usize, usize)>) {
        let log = &*self.log;
        let t = &log.t;
        let duration = t[t.len() - 1] - t[0];
        let h = h.fmin(duration / 10.0);
        let edge = (4.0 * log.median_dt()).fmax(0.02);
        (h, super::windows::cut(log, &self.channels, h, edge))
    }

    /// The normalised squared error, summed over `windows`, of holding
    /// the state each window starts from: positions and angles moving on at
    /// their initial rates, velocities and rates constant. What a model
    /// must beat for its predictions to carry information.
    pub fn hold_error(&self, windows: &[(usize, usize)]) -> (f64, usize) {
        let (mut sse, mut n) = (0.0, 0);
        for &(a, b) in windows {
            let s = &self.series;
            let t0 = self.log.t[a];
            for k in a + 1..=b {
                let dt = self.log.t[k] - t0;
                let mut row = [0.0; 12];
                for ax in 0..3 {
                    row[ax] = s.p[a][ax] + s.v[a][ax] * dt;
                    row[3 + ax] = s.v[a][ax];
                    row[6 + ax] = s.eta[a][ax] + s.nu[a][ax] * dt;
                    row[9 + ax] = s.nu[a][ax];
                }
                for &c in &self.channels {
                    if self.measured_at(c, k) {
                        let d = self.normalised_residual(c, k, &row);
                        sse += d * d;
                        n += 1;
                    }
                }
            }
        }
        (sse, n)
    }

    /// Rotor speeds over the log for a model (lagged when it has `motor_lag`).
    ///
    /// Without `motor_lag` the rotor speeds are no states: the derivative
    /// takes the acting command (delayed by `input_delay`, through the
    /// schedule) and ignores the state's rotor entries, so the delay does not
    /// enter here and a fit of a delay does not recompute them at each step.
    pub fn rotors(&self, p: &Params) -> Rotors {
        let (tau, delay) = self.lag_of(p);
        self.rotor_cache
            .get_or_make(self.rotor_key(p), || match &self.log.wm {
                Some(wm) => wm.clone(),
                None => lagged_rotors(&self.log.t, &self.log.w, tau, delay),
            })
    }

    /// The lag's time constant and the delay that shape the rotor speeds
    /// of `p` (neither where the log measures the speeds: they are in them).
    fn lag_of(&self, p: &Params) -> (Option<f64>, f64) {
        if self.log.wm.is_some() {
            return (None, 0.0);
        }
        let tau = p.effects.motor_lag.as_ref().map(|m| m.tau_m);
        let delay = if tau.is_some() { delay_of(p) } else { 0.0 };
        (tau, delay)
    }

    /// What the rotor-speed series of `p` depends on.
    fn rotor_key(&self, p: &Params) -> RotorKey {
        let (tau, delay) = self.lag_of(p);
        (tau.map(f64::to_bits), delay.to_bits())
    }

    /// The rotor speeds of `p` as the equation error sees them: the lag
    /// driven by the filtered commands (`eq_commands`). The lag is linear
    /// in the speeds and the filter nearly so (it filters ω·|ω|), so the
    /// two commute to second order in how much the speeds move within the
    /// filter's width, and the filter runs once, not at each time constant
    /// a fit tries.
    fn eq_rotors(&self, p: &Params) -> EqRotors {
        let (tau, delay) = self.lag_of(p);
        self.eq_rotor_cache.get_or_make(self.rotor_key(p), || {
            [0, 1].map(|g| {
                let w: Vec<[f64; 4]> = self.eq_commands[g].iter().map(|c| c.w).collect();
                lagged_rotors(&self.log.t, &w, tau, delay)
            })
        })
    }

    /// The model state at sample `k` from the smoothed measurements, with
    /// the rotor speeds of `rotors`.
    #[inline]
    pub fn state_at(&self, k: usize, rotors: &[[f64; 4]]) -> State {
        let mut x = self.states[k];
        x[ix::ROTOR..ix::ROTOR + 4].copy_from_slice(&rotors[k]);
        x
    }

    fn smoothed_state(&self, k: usize) -> State {
        let s = &self.series;
        let mut x = [0.0; NX];
        let p = if self.log.rig.translates() {
            s.p[k]
        } else {
            s.p[0] * 0.0
        };
        x[ix::P..ix::P + 3].copy_from_slice(&p.to_array());
        x[ix::V..ix::V + 3].copy_from_slice(&s.v[k].to_array());
        let q = quat_from_euler(s.eta[k].x, s.eta[k].y, s.eta[k].z);
        x[ix::ATT..ix::ATT + 4].copy_from_slice(&[q.w, q.x, q.y, q.z]);
        x[ix::NU..ix::NU + 3].copy_from_slice(&s.nu[k].to_array());
        x
    }

    /// The inputs of row `j`: the measured rotor speeds where the log has
    /// them (`wm1..wm4`, better inputs than commands: they are what the
    /// rotors did), else the commands.
    fn command(&self, j: usize) -> Command {
        Command {
            w: self.log.rotor_speeds()[j],
            m: self.log.m[j],
        }
    }

    /// The model of `p` as the log's inputs drive it: with measured rotor
    /// speeds, the motors' lag and delay are already in them, so the
    /// model's `motor_lag` and `input_delay` are left out.
    pub fn model_of(&self, p: &Params) -> Model {
        if self.log.wm.is_none() {
            return Model::new(p, self.log.rig);
        }
        let mut q = p.clone();
        q.effects.motor_lag = None;
        q.effects.input_delay = None;
        Model::new(&q, self.log.rig)
    }

    /// Whether window `w` belongs to `part`.
    pub fn in_part(&self, w: usize, part: Part) -> bool {
        in_part(self.fold[w], part)
    }

    /// Normalised equation-error residuals on the training samples of
    /// `fold` (every window's for None).
    pub fn eq_residuals(&self, p: &Params, fold: Option<usize>) -> Vec<f64> {
        self.eq_residuals_of_set(p, fold.unwrap_or(self.folds))
    }

    /// Normalised equation-error residuals on sample set `set` of
    /// [`Engine::eq_samples`].
    fn eq_residuals_of_set(&self, p: &Params, set: usize) -> Vec<f64> {
        let mut r = self.eq_raw_of_set(p, set);
        let scale: Vec<f64> = self.eq_channels.iter().map(|&c| self.eq_scale[c]).collect();
        for sample in r.chunks_mut(scale.len().max(1)) {
            for (v, s) in sample.iter_mut().zip(&scale) {
                *v /= s;
            }
        }
        r
    }

    /// Simulate window `w` and call `visit(sample, row)` at each sample after
    /// its first.
    pub fn simulate_window(
        &self,
        model: &Model,
        rotors: &[[f64; 4]],
        w: usize,
        visit: impl FnMut(usize, &[f64; 12]),
    ) {
        self.simulate_span(model, rotors, self.windows[w], visit);
    }

    /// Simulate from sample `a` to sample `b` and call `visit(sample, row)`
    /// at each sample after `a`.
    pub fn simulate_span(
        &self,
        model: &Model,
        rotors: &[[f64; 4]],
        (a, b): (usize, usize),
        mut visit: impl FnMut(usize, &[f64; 12]),
    ) {
        let t = &self.log.t;
        let t0 = t[0];
        let mut s = self.state_at(a, rotors);
        // RK4 is stable for a lag only with steps below ~2.8·tau: stay well inside.
        let dt_max = model
            .params
            .effects
            .motor_lag
            .as_ref()
            .map_or(self.dt_max, |l| self.dt_max.fmin(0.5 * l.tau_m));
        let mut prev = state_to_row(&s, AttitudeForm::Quaternion, self.log.rig, None);
        // Start the unwrapping at the measured angles.
        for ax in 0..3 {
            prev[6 + ax] = self.series.eta[a][ax];
        }
        // model_of left the delay out where the rotor speeds are measured.
        let delay = delay_of(&model.params);
        let mut cursor = Cursor::at(a);
        for j in a..b {
            // Each piece of the interval over which one command acts (one
            // piece without `input_delay`), in RK4 steps of at most dt_max.
            pieces_of(t, &mut cursor, delay, j, |pa, pb, jj| {
                let u = self.command(jj);
                let dur = pb - pa;
                let n = (dur / dt_max - 1e-9).ceil().fmax(1.0) as usize;
                let h = dur / n as f64;
                for i in 0..n {
                    rk4::step_kinks::<false>(model, pa - t0 + i as f64 * h, &mut s, &u, h);
                }
            });
            if s.iter().any(|v| !v.is_finite()) {
                // A diverged prediction: count it as a large error.
                let bad = [1e6; 12];
                for k in j + 1..=b {
                    visit(k, &bad);
                }
                return;
            }
            let row = state_to_row(&s, AttitudeForm::Quaternion, self.log.rig, Some(&prev));
            visit(j + 1, &row);
            prev = row;
        }
    }

    /// Whether channel `c` was measured at row `k` (a new measurement, not
    /// an empty cell or a stale repeat): predictions are compared there only.
    #[inline]
    pub fn measured_at(&self, c: usize, k: usize) -> bool {
        self.view(c).measured_at(k)
    }

    fn residual(&self, c: usize, k: usize, row: &[f64; 12]) -> f64 {
        self.view(c).residual(k, row)
    }

    /// Channel `c` as the comparisons read it.
    fn view(&self, c: usize) -> ChannelView<'_> {
        ChannelView {
            c,
            meas: self.log.meas[c].as_deref(),
            fresh: self.log.fresh[c].as_deref(),
            scale: self.scale[c],
        }
    }

    /// The compared channels' views, in `channels` order.
    fn views(&self) -> Vec<ChannelView<'_>> {
        self.channels.iter().map(|&c| self.view(c)).collect()
    }

    /// How many windows hold about `samples` samples (at least 6): the budget
    /// of a fit by prediction error, so that a 1 kHz log costs no more to fit
    /// than a 250 Hz one.
    pub fn windows_for(&self, samples: usize) -> usize {
        let total: usize = self.fit_windows.iter().map(|(a, b)| b - a).sum();
        let per = total / self.fit_windows.len().max(1);
        (samples / per.max(1)).max(6)
    }

    /// The fitting windows of `part` that [`Engine::window_residuals`]
    /// uses: at most `max_windows` of them, evenly spread.
    pub fn fit_windows_of(&self, part: Part, max_windows: usize) -> impl Iterator<Item = usize> {
        let ws: Vec<usize> = (0..self.fit_windows.len())
            .filter(|&w| in_part(self.fit_fold[w], part))
            .collect();
        let stride = ws.len().div_ceil(max_windows.max(1)).max(1);
        ws.into_iter().step_by(stride)
    }

    /// A residual divided by its channel's noise.
    pub fn normalised_residual(&self, c: usize, k: usize, row: &[f64; 12]) -> f64 {
        self.residual(c, k, row) / self.scale[c]
    }

    /// Normalised prediction residuals over the windows of `part` (at most
    /// `max_windows` of them, evenly spread), for fitting parameters.
    ///
    /// The part of each window's error that an error of its initial state
    /// would make — a constant and a ramp in positions and angles, a
    /// constant in velocities and rates — is projected out. Otherwise a
    /// damping effect (drag, friction) would be fitted too strong, because
    /// damping also shrinks the drift that noise in the initial state starts.
    pub fn window_residuals(&self, p: &Params, part: Part, max_windows: usize) -> Vec<f64> {
        self.window_residuals_driven(p, part, max_windows, None)
    }

    /// [`Engine::window_residuals`] driven, where given, by the rotor
    /// speeds of `inputs` (which are then also the rotors' states).
    pub fn window_residuals_driven(
        &self,
        p: &Params,
        part: Part,
        max_windows: usize,
        inputs: Option<&Rotors>,
    ) -> Vec<f64> {
        let model = self.model_of(p);
        let rotors = inputs.cloned().unwrap_or_else(|| self.rotors(p));
        let inputs = inputs.map(|w| w.as_slice());
        let mut out = Vec::new();
        let views = self.views();
        let nc = views.len();
        let mut buf: Vec<Vec<f64>> = vec![Vec::new(); nc];
        let mut times: Vec<Vec<f64>> = vec![Vec::new(); nc];
        let spans: Vec<(usize, usize)> = self
            .fit_windows_of(part, max_windows)
            .map(|w| self.fit_windows[w])
            .collect();
        self.simulate_spans_driven(&model, &rotors, inputs, &spans, |s, rows| {
            for (b, ts) in buf.iter_mut().zip(times.iter_mut()) {
                b.clear();
                ts.clear();
            }
            let t0 = self.log.t[spans[s].0];
            for (k, row) in rows {
                for (i, v) in views.iter().enumerate() {
                    if v.measured_at(*k) {
                        times[i].push(self.log.t[*k] - t0);
                        buf[i].push(v.residual(*k, row) / v.scale);
                    }
                }
            }
            for (i, &c) in self.channels.iter().enumerate() {
                let ramp = c < 3 || (6..9).contains(&c);
                project_out(&mut buf[i], &times[i], ramp);
                out.extend_from_slice(&buf[i]);
            }
        });
        out
    }

    /// Prediction errors over the windows of `part`.
    pub fn errors(&self, p: &Params, part: Part) -> Errors {
        let spans = self.windows.iter().enumerate();
        self.errors_over(p, spans.filter(|&(w, _)| self.in_part(w, part)))
    }

    /// Prediction errors over `spans`: (window number, (first, last sample)).
    pub fn errors_over<'s>(
        &self,
        p: &Params,
        spans: impl Iterator<Item = (usize, &'s (usize, usize))>,
    ) -> Errors {
        self.errors_driven(p, (&self.rotors(p), None), spans)
    }

    /// Prediction errors over `spans` with the rotor states of `rotors`
    /// and, where given, the rotor speeds of `inputs` as the commands.
    fn errors_driven<'s>(
        &self,
        p: &Params,
        (rotors, inputs): (&Rotors, Option<&[[f64; 4]]>),
        spans: impl Iterator<Item = (usize, &'s (usize, usize))>,
    ) -> Errors {
        let model = self.model_of(p);
        let views = self.views();
        let mut e = Errors::default();
        let (ws, spans): (Vec<usize>, Vec<(usize, usize)>) = spans.map(|(w, &s)| (w, s)).unzip();
        self.simulate_spans_driven(&model, rotors, inputs, &spans, |i, rows| {
            e.add_window(&views, ws[i], rows);
        });
        e
    }

    /// Per-sample prediction residuals (channel units) of every window, for
    /// plots: (t, channel residuals in `channels` order), and from the same
    /// simulation the errors [`Engine::errors`] gives over every window.
    pub fn residual_series(&self, p: &Params) -> (Vec<(f64, Vec<f64>)>, Errors) {
        let model = self.model_of(p);
        let rotors = self.rotors(p);
        let views = self.views();
        let mut out = Vec::new();
        let mut e = Errors::default();
        self.simulate_spans(&model, &rotors, &self.windows, |w, rows| {
            for (k, row) in rows {
                let r = views.iter().map(|v| v.residual(*k, row)).collect();
                out.push((self.log.t[*k], r));
            }
            e.add_window(&views, w, rows);
        });
        (out, e)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn the_fitting_pieces_end_where_the_tilt_drift_reaches_the_position_noise() {
        use crate::diagnosis::synth::{controlled_flight_log, Noise, SynthOptions};
        let p = Params::preset("luukkonen-450").unwrap();
        let noise = Noise {
            pos: 0.002,
            vel: 0.0,
            ang: 0.004,
            rate: 0.0,
        };
        let mut o = SynthOptions::new(200.0, 12.0, noise, 5);
        o.channels = vec!["x", "y", "z", "roll", "pitch", "yaw"];
        let text = controlled_flight_log(&p, &p, &o).unwrap();
        let log = Log::read(&text, "f.csv", None).unwrap();
        let eng = Engine::new(log, &p, Some(1.0), 3);
        // ½·g·δθ·t² = σ_p at the end of a piece, δθ = 1.5·σ_θ/√n over the
        // n samples of the state's smoothing.
        let (sp, dtheta) = eng.drift_terms().unwrap();
        let t = eng.fit_horizon;
        assert!(t < eng.horizon, "{t} against {}", eng.horizon);
        assert!((0.5 * p.g * dtheta * t * t / sp - 1.0).abs() < 1e-9);
        // The noise estimates are the log's own: near the noise put in.
        assert!((sp / noise.pos - 1.0).abs() < 0.3, "σ_p {sp}");
        assert!(eng.fit_windows.iter().all(|&(a, b)| {
            eng.log.t[b] - eng.log.t[a] <= t + 1e-9
                && eng.windows.iter().any(|&(wa, wb)| wa <= a && b <= wb)
        }));
    }
}
