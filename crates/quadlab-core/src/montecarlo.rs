//! Monte Carlo from a fit's uncertainty (issue 8): how uncertain is the
//! prediction of a model whose parameters were fitted?
//!
//! 1. [`Uncertainty`]: a fit's estimates and their covariance, read from the
//!    `--json` document of `quadlab fit` ([`Uncertainty::from_fit_json`],
//!    keys `params`, `stderr`, `covariance`, `param_order`) or from a
//!    [`FitReport`] directly.
//! 2. [`Uncertainty::sample`]: N parameter sets from the multivariate normal
//!    N(θ̂, Σ): θ = θ̂ + L·z with L·Lᵀ = Σ (nalgebra's Cholesky; a
//!    semi-definite Σ, e.g. zero, through its eigen-decomposition) and z
//!    standard normal (rand_distr's `StandardNormal` on [`Draws`], ChaCha12
//!    seeded by `--seed`: the same seed gives the same draws on every
//!    platform and, the generator being fixed by its algorithm rather than
//!    by rand's choice of `StdRng`, in every version; a test pins the first
//!    draws).
//! 3. [`Uncertainty::apply`]: each set mapped onto the vehicle's parameters:
//!    `thrust-speed` k → `k`; `torque-speed` b → `b`; `torque-thrust` R_H →
//!    `R_H` and `b = R_H·k` (τ = R_H·f = R_H·k·ω²); `inertia-step` I → the
//!    fitted axis of `inertia`; `motor-step` T → `motor_lag.tau_m`.
//! 4. [`fly_bands`]: every set flown (the plant) with the controller designed
//!    on the estimates (its model is the vehicle with θ̂), the percentile
//!    bands ([`bands`]: 5, 50 and 95 %) of any channel on a common time grid,
//!    and the nominal flight (θ̂ itself) on the same grid. Natively the runs
//!    are spread over the machine's cores (`std::thread::scope`); on wasm
//!    they run one after the other. The draws do not depend on the number of
//!    threads.
//!
//! Percentiles are those of the sorted runs with linear interpolation
//! between order statistics (numpy's default): the p-quantile of n values is
//! x₍ₖ₎ + f·(x₍ₖ₊₁₎ − x₍ₖ₎) with k + f = p·(n − 1).

use crate::control::{ControllerConfig, Flight, FlyOptions, Scenario};
use crate::error::{Error, Result};
use crate::identification::FitReport;
use crate::integrator::batch::{Batch, LANES};
use crate::integrator::TRAJ_COLS;
use crate::io::json::{parse_text, Obj};
use crate::num::{fmin, MinMax};
use crate::Params;
use nalgebra::DMatrix;
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use serde_json::Value;
use std::fmt::Write;

/// The generator of the draws: ChaCha with 12 rounds (rand_chacha), whose
/// stream is fixed by its algorithm and seed. rand's `StdRng` is documented
/// as free to change between rand versions, which would change what a
/// `--seed` flies; this one cannot. (rand 0.8's `StdRng` is this very
/// generator, so the draws of earlier seeds are unchanged.)
pub type Draws = rand_chacha::ChaCha12Rng;

/// The generator of the draws for `seed` (`fly --monte-carlo --seed S`).
pub fn draws(seed: u64) -> Draws {
    Draws::seed_from_u64(seed)
}

/// The channels a flight's bands can hold: the trajectory columns of
/// FORMATS §3.2 (without `t`) and the rotor commands `w1..w4`.
pub const CHANNELS: [&str; 16] = [
    "x", "y", "z", "vx", "vy", "vz", "roll", "pitch", "yaw", "p", "q", "r", "w1", "w2", "w3", "w4",
];

/// The fit kinds whose estimates map onto the flight model.
pub const KINDS: [&str; 5] = [
    "thrust-speed",
    "torque-speed",
    "torque-thrust",
    "inertia-step",
    "motor-step",
];

/// A fit's estimates and their uncertainty.
#[derive(Clone, Debug, PartialEq)]
pub struct Uncertainty {
    /// The fit kind (`thrust-speed`, …): it decides what the estimates
    /// replace in the vehicle's parameters.
    pub kind: String,
    /// Estimate names, in the order of `mean` and `cov`.
    pub names: Vec<String>,
    pub mean: Vec<f64>,
    /// Covariance of the estimates (symmetric, positive semi-definite).
    pub cov: Vec<Vec<f64>>,
    /// `inertia-step`: the body axis (0, 1, 2) the fit names.
    pub axis: Option<usize>,
    /// Whether `cov` is the fit's own matrix (false: built from the
    /// standard errors alone, the estimates taken as independent).
    pub full_covariance: bool,
}

impl Uncertainty {
    /// From the `--json` document of `quadlab fit` (FIT.json).
    pub fn from_fit_json(text: &str, source: &str) -> Result<Uncertainty> {
        let v = parse_text(text, source)?;
        Uncertainty::from_fit_value(&v, source)
    }

    /// From a fit report.
    pub fn from_report(r: &FitReport) -> Result<Uncertainty> {
        Uncertainty::from_fit_value(&r.to_json(), &r.source)
    }

    /// From the fit document as a JSON value.
    pub fn from_fit_value(v: &Value, source: &str) -> Result<Uncertainty> {
        let o = Obj::new(v, source, "")?;
        let kind = o
            .opt_str("kind")?
            .ok_or_else(|| o.err("kind", "missing required key"))?
            .to_string();
        let params = Obj::new(
            o.map
                .get("params")
                .ok_or_else(|| o.err("params", "missing required key"))?,
            source,
            "params",
        )?;
        let names: Vec<String> = match o.map.get("param_order") {
            Some(Value::Array(a)) => a
                .iter()
                .enumerate()
                .map(|(i, n)| {
                    n.as_str().map(str::to_string).ok_or_else(|| {
                        o.err(&format!("param_order[{i}]"), "expected a parameter name")
                    })
                })
                .collect::<Result<_>>()?,
            Some(_) => return Err(o.err("param_order", "expected an array of names")),
            None => params.map.keys().cloned().collect(),
        };
        if names.is_empty() {
            return Err(o.err("params", "no estimate to sample"));
        }
        let mean = names
            .iter()
            .map(|n| params.f64(n))
            .collect::<Result<Vec<f64>>>()?;
        let n = names.len();
        let (cov, full) = match o.map.get("covariance") {
            Some(c) => {
                let rows = c.as_array().filter(|r| r.len() == n).ok_or_else(|| {
                    o.err("covariance", format!("expected {n} rows of {n} numbers"))
                })?;
                let mut m = vec![vec![0.0; n]; n];
                for (i, row) in rows.iter().enumerate() {
                    let row = row.as_array().filter(|r| r.len() == n).ok_or_else(|| {
                        o.err(&format!("covariance[{i}]"), format!("expected {n} numbers"))
                    })?;
                    for (j, x) in row.iter().enumerate() {
                        m[i][j] = x.as_f64().filter(|x| x.is_finite()).ok_or_else(|| {
                            o.err(
                                &format!("covariance[{i}][{j}]"),
                                format!("expected a finite number, found {x}"),
                            )
                        })?;
                    }
                }
                (m, true)
            }
            None => {
                let se = Obj::new(
                    o.map.get("stderr").ok_or_else(|| {
                        o.err("stderr", "missing required key (and no 'covariance')")
                    })?,
                    source,
                    "stderr",
                )?;
                let mut m = vec![vec![0.0; n]; n];
                for (i, name) in names.iter().enumerate() {
                    let s = se.f64_where(name, "finite and >= 0", |x| x >= 0.0)?;
                    m[i][i] = s * s;
                }
                (m, false)
            }
        };
        let axis = match o.map.get("axis").and_then(Value::as_str) {
            Some("x") => Some(0),
            Some("y") => Some(1),
            Some("z") => Some(2),
            _ => match o.map.get("component").and_then(Value::as_str) {
                Some("Ixx") => Some(0),
                Some("Iyy") => Some(1),
                Some("Izz") => Some(2),
                _ => None,
            },
        };
        if kind == "motor-step" && o.map.get("T_unit").and_then(Value::as_str) == Some("samples") {
            return Err(o.err(
                "T_unit",
                "the motor's time constant is in samples: fit with a time column (or --dt) for seconds",
            ));
        }
        let u = Uncertainty {
            kind,
            names,
            mean,
            cov,
            axis,
            full_covariance: full,
        };
        u.check().map_err(|e| Error::in_file(source, e))?;
        Ok(u)
    }

    /// Estimates with a covariance given directly (e.g. for a what-if).
    pub fn new(
        kind: &str,
        names: &[&str],
        mean: &[f64],
        cov: Vec<Vec<f64>>,
    ) -> Result<Uncertainty> {
        let u = Uncertainty {
            kind: kind.to_string(),
            names: names.iter().map(|s| s.to_string()).collect(),
            mean: mean.to_vec(),
            cov,
            axis: None,
            full_covariance: true,
        };
        u.check().map_err(Error::msg)?;
        Ok(u)
    }

    fn check(&self) -> std::result::Result<(), String> {
        let n = self.names.len();
        if self.mean.len() != n || self.cov.len() != n || self.cov.iter().any(|r| r.len() != n) {
            return Err(format!("covariance: expected {n} × {n} for {n} estimates"));
        }
        if !KINDS.contains(&self.kind.as_str()) {
            return Err(format!(
                "fit kind '{}' does not map onto the flight model's parameters (Monte Carlo takes: {})",
                self.kind,
                KINDS.join(", ")
            ));
        }
        for i in 0..n {
            if !(self.cov[i][i] >= 0.0) {
                return Err(format!(
                    "covariance: the variance of '{}' is {} (must be >= 0)",
                    self.names[i], self.cov[i][i]
                ));
            }
            for j in 0..i {
                let (a, b) = (self.cov[i][j], self.cov[j][i]);
                let s = (self.cov[i][i] * self.cov[j][j]).sqrt();
                if (a - b).abs() > 1e-9 * s.fmax(f64::MIN_POSITIVE) {
                    return Err(format!(
                        "covariance: not symmetric at [{i}][{j}] ({a} vs {b})"
                    ));
                }
                if a.abs() > s * (1.0 + 1e-9) {
                    return Err(format!(
                        "covariance: |cov[{i}][{j}]| = {} exceeds sqrt(var·var) = {s}",
                        a.abs()
                    ));
                }
            }
        }
        Ok(())
    }

    /// Standard errors, sqrt of the covariance's diagonal.
    pub fn stderr(&self) -> Vec<f64> {
        (0..self.names.len())
            .map(|i| self.cov[i][i].sqrt())
            .collect()
    }

    /// The same estimates with every standard error multiplied by `f` (the
    /// covariance by f²): what a fit of less (f > 1) or more (f < 1) data
    /// would give.
    pub fn scaled(&self, f: f64) -> Uncertainty {
        let mut u = self.clone();
        for row in &mut u.cov {
            for c in row.iter_mut() {
                *c *= f * f;
            }
        }
        u
    }

    /// A factor L with L·Lᵀ = Σ: Cholesky when Σ is positive definite, else
    /// from the eigen-decomposition with negative rounding clipped to zero.
    pub fn factor(&self) -> DMatrix<f64> {
        let n = self.names.len();
        let s = DMatrix::from_fn(n, n, |i, j| self.cov[i][j]);
        if let Some(c) = s.clone().cholesky() {
            return c.l();
        }
        let e = s.symmetric_eigen();
        let mut l = e.eigenvectors.clone();
        for j in 0..n {
            let r = e.eigenvalues[j].fmax(0.0).sqrt();
            for i in 0..n {
                l[(i, j)] *= r;
            }
        }
        l
    }

    /// `n` draws from N(mean, cov) with the generator seeded by `seed`.
    pub fn sample(&self, n: usize, seed: u64) -> Vec<Vec<f64>> {
        let l = self.factor();
        let k = self.names.len();
        let mut rng = draws(seed);
        let mut z = vec![0.0; k];
        (0..n)
            .map(|_| {
                for zi in z.iter_mut() {
                    *zi = StandardNormal.sample(&mut rng);
                }
                (0..k)
                    .map(|i| self.mean[i] + (0..k).map(|j| l[(i, j)] * z[j]).sum::<f64>())
                    .collect()
            })
            .collect()
    }

    /// The vehicle `base` with the estimates `x` (in `names` order) in place
    /// of its own parameters (see the module notes); an error if `x` leaves
    /// the parameter's domain (e.g. k <= 0).
    pub fn apply(&self, base: &Params, x: &[f64]) -> Result<Params> {
        let get = |name: &str| -> Result<f64> {
            self.names
                .iter()
                .position(|n| n == name)
                .and_then(|i| x.get(i).copied())
                .ok_or_else(|| {
                    Error::msg(format!(
                        "{} fit: no estimate '{name}' (estimates: {})",
                        self.kind,
                        self.names.join(", ")
                    ))
                })
        };
        let positive = |name: &str, v: f64| -> Result<f64> {
            if v.is_finite() && v > 0.0 {
                Ok(v)
            } else {
                Err(Error::msg(format!(
                    "{} fit: {name} = {v} is not > 0",
                    self.kind
                )))
            }
        };
        let mut p = base.clone();
        match self.kind.as_str() {
            "thrust-speed" => p.k = positive("k", get("k")?)?,
            "torque-speed" => p.b = positive("b", get("b")?)?,
            "torque-thrust" => {
                let r_h = positive("R_H", get("R_H")?)?;
                p.r_h = Some(r_h);
                p.b = r_h * p.k;
            }
            "inertia-step" => {
                let axis = self.axis.ok_or_else(|| {
                    Error::msg("inertia-step fit: the fit names no axis (fit with --axis x|y|z)")
                })?;
                p.inertia[axis] = positive("I", get("I")?)?;
            }
            "motor-step" => {
                let tau_m = positive("T", get("T")?)?;
                p.effects.motor_lag = Some(crate::effects::MotorLag { tau_m });
            }
            k => {
                return Err(Error::msg(format!(
                    "fit kind '{k}' does not map onto the flight model (Monte Carlo takes: {})",
                    KINDS.join(", ")
                )))
            }
        }
        Ok(p)
    }

    /// A readable line: `k = 1.18e-5 ± 2.1e-9 (thrust-speed)`.
    pub fn describe(&self) -> String {
        let se = self.stderr();
        let parts: Vec<String> = self
            .names
            .iter()
            .zip(&self.mean)
            .zip(&se)
            .map(|((n, m), s)| format!("{n} = {m:.6e} ± {s:.2e}"))
            .collect();
        format!("{} ({})", parts.join(", "), self.kind)
    }
}

/// Percentile bands of some channels over time.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Bands {
    /// Times (s).
    pub t: Vec<f64>,
    /// Channel names, in the order of the outer index below.
    pub channels: Vec<String>,
    /// 5 %, 50 % and 95 % percentiles, `[channel][time]`.
    pub p05: Vec<Vec<f64>>,
    pub p50: Vec<Vec<f64>>,
    pub p95: Vec<Vec<f64>>,
    /// Runs the bands are over.
    pub runs: usize,
}

impl Bands {
    /// The index of a channel by name.
    pub fn channel(&self, name: &str) -> Option<usize> {
        self.channels.iter().position(|c| c == name)
    }

    /// The CSV: `t`, then for each channel c: `c_p05,c_p50,c_p95`.
    pub fn csv(&self) -> String {
        let mut s = String::with_capacity(self.t.len() * (1 + 3 * self.channels.len()) * 20);
        s.push('t');
        for c in &self.channels {
            s.push_str(&format!(",{c}_p05,{c}_p50,{c}_p95"));
        }
        s.push('\n');
        for i in 0..self.t.len() {
            let _ = write!(s, "{}", self.t[i]);
            for c in 0..self.channels.len() {
                for v in [self.p05[c][i], self.p50[c][i], self.p95[c][i]] {
                    // Shortest exact form, no negative zero (as trajectories).
                    let _ = write!(s, ",{}", v + 0.0);
                }
            }
            s.push('\n');
        }
        s
    }
}

/// The p-quantile (0..=1) of `v` (reordered in place), with linear
/// interpolation between order statistics.
fn quantile_in_place(v: &mut [f64], p: f64) -> f64 {
    let n = v.len();
    if n == 0 {
        return f64::NAN;
    }
    let h = p * (n - 1) as f64;
    let k = (h.floor() as usize).min(n - 1);
    let f = h - k as f64;
    let (_, &mut lo, upper) = v.select_nth_unstable_by(k, f64::total_cmp);
    if f == 0.0 || upper.is_empty() {
        return lo;
    }
    let hi = upper.iter().copied().fold(f64::INFINITY, fmin);
    lo + f * (hi - lo)
}

/// Percentile bands of `runs` runs of `channels` at the times `t`:
/// `values` holds the runs one after the other, each `[time][channel]`
/// (`values.len() == runs · t.len() · channels.len()`).
pub fn bands(t: &[f64], channels: &[String], values: &[f64], runs: usize) -> Bands {
    let nt = t.len();
    let nc = channels.len();
    let mut b = Bands {
        t: t.to_vec(),
        channels: channels.to_vec(),
        p05: vec![vec![0.0; nt]; nc],
        p50: vec![vec![0.0; nt]; nc],
        p95: vec![vec![0.0; nt]; nc],
        runs,
    };
    if runs == 0 || nt == 0 || nc == 0 || values.len() < runs * nt * nc {
        return b;
    }
    // Every (time, channel) gathers its runs and takes three quantiles; the
    // time points are split between threads natively.
    let work = |i0: usize, i1: usize| -> Vec<[f64; 3]> {
        let mut col = vec![0.0; runs];
        let mut out = Vec::with_capacity((i1 - i0) * nc);
        for i in i0..i1 {
            for c in 0..nc {
                for (r, x) in col.iter_mut().enumerate() {
                    *x = values[(r * nt + i) * nc + c];
                }
                // The 95 % point first; the others lie in the part below it.
                let q95 = quantile_in_place(&mut col, 0.95);
                let q50 = quantile_in_place(&mut col, 0.50);
                let q05 = quantile_in_place(&mut col, 0.05);
                out.push([q05, q50, q95]);
            }
        }
        out
    };
    let threads = threads_for(nt * nc * runs / 200_000).min(nt);
    let parts: Vec<(usize, Vec<[f64; 3]>)> = run_parts(nt, threads, |i0, i1| (i0, work(i0, i1)));
    for (i0, qs) in parts {
        for (k, q) in qs.into_iter().enumerate() {
            let (i, c) = (i0 + k / nc, k % nc);
            b.p05[c][i] = q[0];
            b.p50[c][i] = q[1];
            b.p95[c][i] = q[2];
        }
    }
    b
}

/// Threads for `work_units` (at least one per unit, at most the cores; one
/// on wasm).
fn threads_for(work_units: usize) -> usize {
    #[cfg(not(target_arch = "wasm32"))]
    {
        std::thread::available_parallelism()
            .map_or(1, |n| n.get())
            .min(work_units.max(1))
    }
    #[cfg(target_arch = "wasm32")]
    {
        let _ = work_units;
        1
    }
}

/// Split 0..n into `threads` contiguous parts and run `f(start, end)` on
/// each (natively on scoped threads), results in order.
fn run_parts<T: Send>(n: usize, threads: usize, f: impl Fn(usize, usize) -> T + Sync) -> Vec<T> {
    let threads = threads.clamp(1, n.max(1));
    let bounds: Vec<(usize, usize)> = (0..threads)
        .map(|k| (k * n / threads, (k + 1) * n / threads))
        .collect();
    run_scoped(bounds, |(a, b)| f(a, b))
}

/// `job` on every item, each on its own scoped thread natively (one after
/// the other on wasm, or for a single item), results in order.
fn run_scoped<I: Send, T: Send>(items: Vec<I>, job: impl Fn(I) -> T + Sync) -> Vec<T> {
    #[cfg(not(target_arch = "wasm32"))]
    if items.len() > 1 {
        return std::thread::scope(|s| {
            let handles: Vec<_> = items
                .into_iter()
                .map(|item| {
                    let job = &job;
                    s.spawn(move || job(item))
                })
                .collect();
            handles
                .into_iter()
                .map(|h| h.join().expect("a Monte Carlo thread panicked"))
                .collect()
        });
    }
    items.into_iter().map(job).collect()
}

/// How to run a Monte Carlo.
#[derive(Clone, Debug, PartialEq)]
pub struct McOptions {
    /// Parameter sets drawn and flown.
    pub runs: usize,
    /// Seed of the draws.
    pub seed: u64,
    /// Channels of the bands (names of [`CHANNELS`]).
    pub channels: Vec<String>,
    /// Most time points of the bands: every n-th controller update is kept,
    /// n the smallest that keeps at most this many (default 1001).
    pub max_points: usize,
    /// Threads (0: one per core natively; always one on wasm).
    pub threads: usize,
    /// Keep every run's values ([`FlightBands::values`]; e.g. for a cloud of
    /// ghost vehicles); off by default.
    pub keep_runs: bool,
}

impl Default for McOptions {
    fn default() -> Self {
        McOptions {
            runs: 1000,
            seed: 1,
            channels: TRAJ_COLS[1..].iter().map(|s| s.to_string()).collect(),
            max_points: 1001,
            threads: 0,
            keep_runs: false,
        }
    }
}

/// What [`fly_bands`] returns.
#[derive(Clone, Debug, PartialEq)]
pub struct FlightBands {
    pub bands: Bands,
    /// The flight of the estimates themselves on the bands' grid,
    /// `[channel][time]`.
    pub nominal: Vec<Vec<f64>>,
    /// The parameter sets flown (in the [`Uncertainty::names`] order).
    pub samples: Vec<Vec<f64>>,
    /// Draws outside a parameter's domain (e.g. k <= 0), drawn again.
    pub redrawn: usize,
    /// Runs that stopped before the nominal's end (diverged, or finished
    /// their waypoints earlier); they hold their last state.
    pub stopped_early: usize,
    /// With [`McOptions::keep_runs`]: every run, `[run][time][channel]`.
    pub values: Vec<f64>,
    /// Controller updates between two points of the grid.
    pub every: usize,
}

impl FlightBands {
    /// The value of run `run` at grid point `i` of channel `c` (with
    /// [`McOptions::keep_runs`]).
    pub fn value(&self, run: usize, i: usize, c: usize) -> Option<f64> {
        let nt = self.bands.t.len();
        let nc = self.bands.channels.len();
        self.values.get((run * nt + i) * nc + c).copied()
    }
}

/// The value of channel `c` (an index into [`CHANNELS`]) of a flight now.
fn channel_value(f: &Flight, row: &[f64; 12], c: usize) -> f64 {
    if c < 12 {
        row[c]
    } else {
        f.commands()[c - 12]
    }
}

/// What every run of a Monte Carlo shares: the controller (designed on
/// `controller_model` with `gains`), the scenario, the options and the grid
/// (every `every`-th update, `points` of them, the channels `idx` of
/// [`CHANNELS`]). [`fly_bands`] flies its runs through it, and so does the
/// page, a few runs per frame.
pub struct RunSpec<'a> {
    pub controller_model: &'a Params,
    pub gains: &'a ControllerConfig,
    pub scenario: &'a Scenario,
    pub opts: &'a FlyOptions,
    pub idx: &'a [usize],
    pub every: usize,
    pub points: usize,
}

impl RunSpec<'_> {
    /// Numbers per run: `points` rows of the channels.
    pub fn stride(&self) -> usize {
        self.points * self.idx.len()
    }

    /// Fly `plants`, [`LANES`] at a time in lockstep ([`RunSpec::fly_batch`])
    /// and the rest one by one, into `out` ([`RunSpec::stride`] numbers per
    /// plant, in order); returns how many stopped before the last point.
    pub fn fly_runs(&self, plants: &[Params], out: &mut [f64]) -> Result<usize> {
        let stride = self.stride();
        self.check_out(out.len(), plants.len())?;
        if stride == 0 {
            return Ok(0);
        }
        let mut early = 0;
        let mut outs = out.chunks_mut(stride);
        let mut groups = plants.chunks_exact(LANES);
        for group in groups.by_ref() {
            let o: [&mut [f64]; LANES] =
                std::array::from_fn(|_| outs.next().expect("a block of rows per run"));
            let complete = self.fly_batch(std::array::from_fn(|l| &group[l]), o)?;
            early += complete.iter().filter(|&&c| !c).count();
        }
        for (p, o) in groups.remainder().iter().zip(outs) {
            if !self.fly(p, o)? {
                early += 1;
            }
        }
        Ok(early)
    }

    /// Fly one plant on the grid: `out` gets `points` rows of the channels;
    /// returns whether it flew to the last point.
    pub fn fly(&self, plant: &Params, out: &mut [f64]) -> Result<bool> {
        self.check_out(out.len(), 1)?;
        let mut f = Flight::new(
            plant,
            self.controller_model,
            self.gains,
            self.scenario,
            self.opts,
        )?;
        let nc = self.idx.len();
        let mut k = 0usize;
        let mut i = 0usize;
        while i < self.points {
            let row = f.state();
            let going = f.tick();
            if k.is_multiple_of(self.every) {
                for (j, &c) in self.idx.iter().enumerate() {
                    out[i * nc + j] = channel_value(&f, &row, c);
                }
                i += 1;
            }
            k += 1;
            if !going {
                break;
            }
        }
        Ok(self.hold(i, out))
    }

    /// An error unless `len` numbers are the rows of `runs` runs.
    fn check_out(&self, len: usize, runs: usize) -> Result<()> {
        if len == runs * self.stride() {
            Ok(())
        } else {
            Err(Error::msg(format!(
                "Monte Carlo: {len} numbers for the rows of {runs} runs (want {} each)",
                self.stride()
            )))
        }
    }

    /// Hold the last of the `i` rows flown over the rest of the grid;
    /// returns whether the run flew to the last point.
    fn hold(&self, i: usize, out: &mut [f64]) -> bool {
        let nc = self.idx.len();
        if i > 0 {
            for i2 in i..self.points {
                out.copy_within((i - 1) * nc..i * nc, i2 * nc);
            }
        }
        i == self.points
    }

    /// [`RunSpec::fly`] of [`LANES`] plants at once, their plants stepped
    /// in lockstep ([`Flight::tick_batch`]): the same rows, bit for bit.
    /// Plants with different effects fly one by one.
    pub fn fly_batch(
        &self,
        plants: [&Params; LANES],
        mut outs: [&mut [f64]; LANES],
    ) -> Result<[bool; LANES]> {
        for o in &outs {
            self.check_out(o.len(), 1)?;
        }
        let mut flights = Vec::with_capacity(LANES);
        for p in plants {
            flights.push(Flight::new(
                p,
                self.controller_model,
                self.gains,
                self.scenario,
                self.opts,
            )?);
        }
        let Some(batch) = Batch::new(std::array::from_fn(|l| flights[l].model())) else {
            let mut complete = [false; LANES];
            for ((c, p), out) in complete.iter_mut().zip(plants).zip(outs) {
                *c = self.fly(p, out)?;
            }
            return Ok(complete);
        };
        let mut flights: [&mut Flight; LANES] = {
            let mut it = flights.iter_mut();
            std::array::from_fn(|_| it.next().expect("LANES flights"))
        };
        let nc = self.idx.len();
        let mut k = 0usize;
        let mut i = [0usize; LANES];
        let mut active = [true; LANES];
        while active.iter().any(|&a| a) {
            let rows: [[f64; 12]; LANES] = std::array::from_fn(|l| flights[l].state());
            let going = Flight::tick_batch(&mut flights, &batch);
            for l in 0..LANES {
                if !active[l] {
                    continue;
                }
                if k.is_multiple_of(self.every) {
                    for (j, &c) in self.idx.iter().enumerate() {
                        outs[l][i[l] * nc + j] = channel_value(flights[l], &rows[l], c);
                    }
                    i[l] += 1;
                }
                active[l] = going[l] && i[l] < self.points;
            }
            k += 1;
        }
        Ok(std::array::from_fn(|l| self.hold(i[l], outs[l])))
    }
}

/// Fly `scenario` with `mc.runs` parameter sets drawn from `unc`, mapped
/// onto `vehicle`, each as the plant under the controller designed on the
/// estimates (the vehicle with `unc.mean`), and the percentile bands of
/// `mc.channels`. The runs fly in open space (the scenario's room is left
/// out: contacts would stop runs at different times); `fly`'s duration,
/// integration step and wind hold for every run.
pub fn fly_bands(
    vehicle: &Params,
    unc: &Uncertainty,
    gains: &ControllerConfig,
    scenario: &Scenario,
    fly: &FlyOptions,
    mc: &McOptions,
) -> Result<FlightBands> {
    let idx: Vec<usize> = mc
        .channels
        .iter()
        .map(|c| {
            CHANNELS.iter().position(|k| k == c).ok_or_else(|| {
                Error::msg(format!(
                    "Monte Carlo: unknown channel '{c}' (channels: {})",
                    CHANNELS.join(", ")
                ))
            })
        })
        .collect::<Result<_>>()?;
    if idx.is_empty() {
        return Err(Error::msg("Monte Carlo: no channel"));
    }
    let nominal_params = unc.apply(vehicle, &unc.mean)?;
    let mut sc = scenario.clone();
    sc.room = None;
    let fly = FlyOptions {
        continue_on_collision: Some(true),
        ..fly.clone()
    };
    // The nominal flight fixes the grid.
    let updates = {
        let mut f = Flight::new(&nominal_params, &nominal_params, gains, &sc, &fly)?;
        let mut n = 1usize;
        while f.tick() {
            n += 1;
        }
        n
    };
    let every = updates.div_ceil(mc.max_points.max(1)).max(1);
    let points = updates.div_ceil(every);
    let dt = gains.dt();
    let t: Vec<f64> = (0..points).map(|i| (i * every) as f64 * dt).collect();
    let nc = idx.len();
    let spec = RunSpec {
        controller_model: &nominal_params,
        gains,
        scenario: &sc,
        opts: &fly,
        idx: &idx,
        every,
        points,
    };
    let mut nominal_flat = vec![0.0; points * nc];
    spec.fly(&nominal_params, &mut nominal_flat)?;
    // Draw (sequentially: the same sets whatever the threads), redrawing
    // sets outside the parameters' domain.
    let mut samples = Vec::with_capacity(mc.runs);
    let mut plants = Vec::with_capacity(mc.runs);
    let mut redrawn = 0usize;
    let mut seed = mc.seed;
    while samples.len() < mc.runs {
        let want = mc.runs - samples.len();
        for x in unc.sample(want, seed) {
            match unc.apply(vehicle, &x) {
                Ok(p) => {
                    plants.push(p);
                    samples.push(x);
                }
                Err(_) => redrawn += 1,
            }
        }
        if redrawn > 10 * mc.runs.max(1) {
            return Err(Error::msg(format!(
                "Monte Carlo: most draws of {} leave the parameter's domain",
                unc.describe()
            )));
        }
        seed = seed.wrapping_add(0x9e37_79b9_7f4a_7c15);
    }
    let runs = mc.runs;
    let stride = points * nc;
    let mut values = vec![0.0; runs * stride];
    let threads = if mc.threads == 0 {
        threads_for(runs)
    } else {
        mc.threads.min(runs.max(1))
    };
    // Each thread flies a contiguous block of runs into its block of values.
    let results: Vec<Result<usize>> = {
        let bounds: Vec<(usize, usize)> = (0..threads.max(1))
            .map(|k| (k * runs / threads.max(1), (k + 1) * runs / threads.max(1)))
            .collect();
        let mut chunks: Vec<&mut [f64]> = Vec::with_capacity(bounds.len());
        let mut rest: &mut [f64] = &mut values;
        for &(a, b) in &bounds {
            let (head, tail) = rest.split_at_mut((b - a) * stride);
            chunks.push(head);
            rest = tail;
        }
        let job = |(a, b): (usize, usize), chunk: &mut [f64]| -> Result<usize> {
            spec.fly_runs(&plants[a..b], chunk)
        };
        run_chunks(bounds, chunks, job)
    };
    let mut stopped_early = 0;
    for r in results {
        stopped_early += r?;
    }
    let channels: Vec<String> = idx.iter().map(|&c| CHANNELS[c].to_string()).collect();
    let bands = bands(&t, &channels, &values, runs);
    let nominal = (0..nc)
        .map(|c| (0..points).map(|i| nominal_flat[i * nc + c]).collect())
        .collect();
    Ok(FlightBands {
        bands,
        nominal,
        samples,
        redrawn,
        stopped_early,
        values: if mc.keep_runs { values } else { Vec::new() },
        every,
    })
}

/// Run `job` on each (bounds, chunk) pair, natively on scoped threads.
fn run_chunks<T: Send>(
    bounds: Vec<(usize, usize)>,
    chunks: Vec<&mut [f64]>,
    job: impl Fn((usize, usize), &mut [f64]) -> T + Sync,
) -> Vec<T> {
    run_scoped(bounds.into_iter().zip(chunks).collect(), |(b, c)| job(b, c))
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    fn k_fit(se: f64) -> Uncertainty {
        let p = Params::preset("luukkonen-450").unwrap();
        Uncertainty::new("thrust-speed", &["k"], &[p.k], vec![vec![se * se]]).unwrap()
    }

    #[test]
    fn the_generator_of_the_draws_gives_the_same_first_numbers_in_every_version() {
        // Measured once: a rand or rand_chacha upgrade that changes the
        // stream of a seed (and so what `--seed` flies) fails here.
        use rand::RngCore;
        let mut g = draws(1);
        let first: Vec<u64> = (0..4).map(|_| g.next_u64()).collect();
        assert_eq!(first, PINNED_U64, "{first:?}");
    }

    #[test]
    fn the_first_standard_normal_draws_of_a_seed_are_pinned() {
        // The whole path of a draw, generator and normal law (rand_distr's
        // ziggurat): the numbers a seed's first run is drawn from.
        let u = Uncertainty::new("thrust-speed", &["k"], &[0.0], vec![vec![1.0]]).unwrap();
        // (To 1e-12: the law's exp may differ in the last bit by platform.)
        let z: Vec<f64> = u.sample(4, 1).into_iter().map(|r| r[0]).collect();
        for (a, b) in z.iter().zip(PINNED_NORMAL) {
            assert!((a - b).abs() <= 1e-12 * b.abs(), "{z:?}");
        }
    }

    /// `draws(1).next_u64()`, four times.
    const PINNED_U64: [u64; 4] = [
        17971643333364160609,
        12751046405260142922,
        7894741264938617306,
        3238990930839348691,
    ];
    /// The first four standard normal draws of seed 1.
    const PINNED_NORMAL: [f64; 4] = [
        1.6636271298814513,
        0.740667540660361,
        -0.12714211781873225,
        -0.613180441250226,
    ];

    #[test]
    fn draws_have_the_fits_mean_and_covariance() {
        let cov = vec![vec![4.0, -1.2], vec![-1.2, 1.0]];
        let u = Uncertainty::new("thrust-speed", &["k", "k1"], &[10.0, -3.0], cov.clone()).unwrap();
        let n = 20_000;
        let x = u.sample(n, 7);
        let m: Vec<f64> = (0..2)
            .map(|j| x.iter().map(|r| r[j]).sum::<f64>() / n as f64)
            .collect();
        assert!(
            (m[0] - 10.0).abs() < 0.05 && (m[1] + 3.0).abs() < 0.03,
            "{m:?}"
        );
        for a in 0..2 {
            for b in 0..2 {
                let c =
                    x.iter().map(|r| (r[a] - m[a]) * (r[b] - m[b])).sum::<f64>() / (n - 1) as f64;
                assert!(
                    (c - cov[a][b]).abs() < 0.05 * 2.0,
                    "cov[{a}][{b}] = {c}, want {}",
                    cov[a][b]
                );
            }
        }
        // Same seed, same draws.
        assert_eq!(u.sample(5, 7), x[..5].to_vec());
    }

    #[test]
    fn zero_and_singular_covariances_sample_without_failing() {
        let u = Uncertainty::new("thrust-speed", &["k"], &[2.0], vec![vec![0.0]]).unwrap();
        assert!(u.sample(10, 1).iter().all(|x| x[0] == 2.0));
        // Perfectly correlated: rank one.
        let u = Uncertainty::new(
            "thrust-speed",
            &["a", "b"],
            &[0.0, 0.0],
            vec![vec![1.0, 1.0], vec![1.0, 1.0]],
        )
        .unwrap();
        for x in u.sample(100, 3) {
            assert!((x[0] - x[1]).abs() < 1e-12);
        }
    }

    #[test]
    fn quantiles_interpolate_like_numpy() {
        let mut v: Vec<f64> = (0..11).map(|i| (10 - i) as f64).collect();
        assert_eq!(quantile_in_place(&mut v, 0.5), 5.0);
        assert!((quantile_in_place(&mut v, 0.05) - 0.5).abs() < 1e-12);
        assert!((quantile_in_place(&mut v, 0.95) - 9.5).abs() < 1e-12);
        let mut one = vec![3.0];
        assert_eq!(quantile_in_place(&mut one, 0.95), 3.0);
    }

    #[test]
    fn fit_json_maps_onto_the_vehicle() {
        let text = r#"{"kind":"torque-thrust","params":{"R_H":0.01},"stderr":{"R_H":0.001},"rmse":0.1,"n":10}"#;
        let u = Uncertainty::from_fit_json(text, "fit.json").unwrap();
        assert!(!u.full_covariance);
        assert!((u.cov[0][0] - 1e-6).abs() < 1e-18);
        let p = Params::preset("luukkonen-450").unwrap();
        let q = u.apply(&p, &[0.02]).unwrap();
        assert_eq!(q.r_h, Some(0.02));
        assert!((q.b - 0.02 * p.k).abs() < 1e-20);
        let e = Uncertainty::from_fit_json(
            r#"{"kind":"thrust-pwm","params":{"kHa":1,"kHb":0},"stderr":{"kHa":0,"kHb":0}}"#,
            "f.json",
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("thrust-pwm") && e.contains("thrust-speed"),
            "{e}"
        );
        let e = Uncertainty::from_fit_json(
            r#"{"kind":"thrust-speed","params":{"k":1},"covariance":[[1,2]]}"#,
            "f.json",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("'covariance[0]'"), "{e}");
        assert!(u.apply(&p, &[-0.01]).is_err());
    }

    fn hover_bands(se: f64, runs: usize) -> FlightBands {
        let p = Params::preset("luukkonen-450").unwrap();
        let sc = Scenario::builtin("step-z").unwrap();
        let fly = FlyOptions {
            duration: Some(2.0),
            ..Default::default()
        };
        let mc = McOptions {
            runs,
            channels: vec!["z".into(), "vz".into(), "w1".into()],
            ..Default::default()
        };
        fly_bands(
            &p,
            &k_fit(se),
            &ControllerConfig::for_vehicle(&p),
            &sc,
            &fly,
            &mc,
        )
        .unwrap()
    }

    #[test]
    fn bands_contain_the_nominal_and_collapse_without_uncertainty() {
        let k = Params::preset("luukkonen-450").unwrap().k;
        let r = hover_bands(0.03 * k, 200);
        let b = &r.bands;
        assert_eq!(b.channels, ["z", "vz", "w1"]);
        assert_eq!(b.t.len(), r.nominal[0].len());
        // The nominal lies inside the bands, but for where the first-order
        // response to the parameter crosses zero: there the second order
        // (one-signed) puts every run on one side of it, by little.
        for c in 0..3 {
            let wmax = (0..b.t.len())
                .map(|i| b.p95[c][i] - b.p05[c][i])
                .fold(0.0, f64::max);
            let mut inside = 0;
            for i in 0..b.t.len() {
                let (lo, mid, hi, nom) = (b.p05[c][i], b.p50[c][i], b.p95[c][i], r.nominal[c][i]);
                assert!(lo <= mid && mid <= hi, "{c} {i}");
                if lo <= nom && nom <= hi {
                    inside += 1;
                }
                let margin = 0.02 * wmax;
                assert!(
                    lo - margin <= nom && nom <= hi + margin,
                    "nominal far outside the band: {} at {}: {lo} {nom} {hi}",
                    b.channels[c],
                    b.t[i]
                );
            }
            eprintln!(
                "{}: nominal inside at {inside} of {} times",
                b.channels[c],
                b.t.len()
            );
            assert!(
                inside as f64 >= 0.9 * b.t.len() as f64,
                "{}: {inside} of {}",
                b.channels[c],
                b.t.len()
            );
        }
        // The thrust uncertainty shows after the step (t = 1 s) in z.
        let z = b.channel("z").unwrap();
        let width = |b: &Bands| {
            (0..b.t.len())
                .map(|i| b.p95[z][i] - b.p05[z][i])
                .fold(0.0, f64::max)
        };
        assert!(width(b) > 1e-4, "{}", width(b));
        let zero = hover_bands(0.0, 20);
        for c in 0..3 {
            assert_eq!(zero.bands.p05[c], zero.nominal[c]);
            assert_eq!(zero.bands.p95[c], zero.nominal[c]);
        }
        // Wider with a larger standard error.
        let wide = hover_bands(0.09 * k, 200);
        assert!(
            width(&wide.bands) > 2.0 * width(b),
            "{} vs {}",
            width(&wide.bands),
            width(b)
        );
        let csv = b.csv();
        assert!(csv.starts_with("t,z_p05,z_p50,z_p95,vz_p05,vz_p50,vz_p95,w1_p05,w1_p50,w1_p95\n"));
        assert_eq!(csv.lines().count(), b.t.len() + 1);
    }

    #[test]
    fn runs_flown_in_lockstep_are_the_runs_flown_alone() {
        let p = Params::preset("luukkonen-450").unwrap();
        let sc = Scenario::builtin("step-z").unwrap();
        let opts = FlyOptions {
            duration: Some(1.5),
            continue_on_collision: Some(true),
            ..Default::default()
        };
        let g = ControllerConfig::for_vehicle(&p);
        let idx: Vec<usize> = (0..CHANNELS.len()).collect();
        let spec = RunSpec {
            controller_model: &p,
            gains: &g,
            scenario: &sc,
            opts: &opts,
            idx: &idx,
            every: 3,
            // The updates of 1.5 s, every third.
            points: ((1.5 / g.dt()).round() as usize + 1).div_ceil(3),
        };
        let plants: Vec<Params> = (0..LANES)
            .map(|i| {
                let mut q = p.clone();
                q.k *= 1.0 + 0.05 * i as f64;
                q.mass *= 1.0 - 0.03 * i as f64;
                // Run 2 weighs 1 mg under the thrust of a 450-class
                // vehicle: it leaves the sane bounds early, and its lane
                // stops while the others go on.
                if i == 2 {
                    q.mass = 1e-6;
                }
                q
            })
            .collect();
        let stride = spec.points * idx.len();
        let mut alone = vec![f64::NAN; LANES * stride];
        let mut complete_alone = [false; LANES];
        for (i, out) in alone.chunks_mut(stride).enumerate() {
            complete_alone[i] = spec.fly(&plants[i], out).unwrap();
        }
        let mut together = vec![f64::NAN; LANES * stride];
        let complete = {
            let mut it = together.chunks_mut(stride);
            let outs = std::array::from_fn(|_| it.next().unwrap());
            spec.fly_batch(std::array::from_fn(|i| &plants[i]), outs)
                .unwrap()
        };
        assert_eq!(complete, complete_alone);
        assert_eq!(complete, [true, true, false, true], "run 2 stops early");
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&together), bits(&alone));
        // Through fly_runs (a group, then one alone), and short rows refused.
        let mut runs = vec![f64::NAN; (LANES + 1) * stride];
        let five: Vec<Params> = plants.iter().chain(&plants[..1]).cloned().collect();
        assert_eq!(spec.fly_runs(&five, &mut runs).unwrap(), 1);
        assert_eq!(bits(&runs[..LANES * stride]), bits(&alone));
        assert_eq!(bits(&runs[LANES * stride..]), bits(&alone[..stride]));
        let e = spec
            .fly_runs(&five, &mut runs[1..])
            .unwrap_err()
            .to_string();
        assert!(e.contains("rows of 5 runs"), "{e}");
    }

    #[test]
    fn threads_do_not_change_the_answer() {
        let p = Params::preset("luukkonen-450").unwrap();
        let sc = Scenario::builtin("hover").unwrap();
        let fly = FlyOptions {
            duration: Some(0.5),
            ..Default::default()
        };
        let mut mc = McOptions {
            runs: 9,
            threads: 1,
            ..Default::default()
        };
        let u = k_fit(0.02 * p.k);
        let g = ControllerConfig::for_vehicle(&p);
        let a = fly_bands(&p, &u, &g, &sc, &fly, &mc).unwrap();
        mc.threads = 3;
        let b = fly_bands(&p, &u, &g, &sc, &fly, &mc).unwrap();
        assert_eq!(a, b);
    }
}
