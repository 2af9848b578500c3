//! Monte Carlo on the page (issue 8): the current scenario flown N times
//! with parameters drawn from a bench fit's covariance, a few runs per frame
//! so the page stays live, then the 5/50/95 % bands of every channel and the
//! runs' positions for the 3D view's ghost cloud.
//!
//! The numerics are quadlab-core's [`montecarlo::Plan`], the one that
//! `quadlab fly --monte-carlo` flies ([`montecarlo::fly_bands`]): the
//! nominal flight, the draws and re-draws, the runs (four in lockstep) and
//! the bands. The page only flies it a group of runs per frame
//! ([`McJob::step_for`]); with the same seed its bands are the CLI's (a test
//! below checks it).

use quadlab_core::control::{ControllerConfig, FlyOptions, Scenario};
use quadlab_core::integrator::batch::LANES;
use quadlab_core::montecarlo::{Bands, McOptions, Plan, Uncertainty, CHANNELS};
use quadlab_core::Params;

/// Most runs the page flies.
pub const MAX_RUNS: usize = 200;
/// Most points of the bands' time grid.
pub const MAX_POINTS: usize = 400;
/// Longest flight (s): a longer scenario (the manual one) is cut.
pub const MAX_DURATION: f64 = 60.0;

/// A Monte Carlo being flown.
pub struct McJob {
    /// The fit, as `k = … ± … (thrust-speed)`.
    pub what: String,
    plan: Plan,
    /// Runs flown so far.
    pub done: usize,
}

/// The bands of a finished Monte Carlo.
#[derive(Clone, Debug, PartialEq)]
pub struct McResult {
    pub what: String,
    /// Every channel of [`CHANNELS`].
    pub bands: Bands,
    /// The flight of the estimates, `[channel][time]`.
    pub nominal: Vec<Vec<f64>>,
    /// Every run's position, `[run][time]`.
    pub positions: Vec<[f32; 3]>,
    /// Time between two grid points (s).
    pub step: f64,
    pub stopped_early: usize,
    pub redrawn: usize,
}

/// The page's message for a core error: it names the Monte Carlo once.
fn message(e: quadlab_core::Error) -> String {
    let s = e.to_string();
    if s.starts_with("Monte Carlo") {
        s
    } else {
        format!("Monte Carlo: {s}")
    }
}

/// The options of the page's Monte Carlo: `runs` (1 to [`MAX_RUNS`]) runs
/// of every channel, [`MAX_POINTS`] points, every run kept (the ghosts).
fn options(runs: usize, seed: u64) -> McOptions {
    McOptions {
        runs: runs.clamp(1, MAX_RUNS),
        seed,
        channels: CHANNELS.iter().map(|c| c.to_string()).collect(),
        max_points: MAX_POINTS,
        threads: 1,
        keep_runs: true,
    }
}

/// The flight options: the scenario's duration, at most [`MAX_DURATION`].
fn fly_options(scenario: &Scenario) -> FlyOptions {
    FlyOptions {
        duration: Some(scenario.duration.min(MAX_DURATION)),
        ..Default::default()
    }
}

impl McJob {
    /// Plan `runs` runs drawn from `unc` (seed `seed`) mapped onto
    /// `vehicle`, and fly the nominal (the grid); the runs fly in
    /// [`McJob::step_for`].
    pub fn new(
        vehicle: &Params,
        unc: &Uncertainty,
        gains: &ControllerConfig,
        scenario: &Scenario,
        runs: usize,
        seed: u64,
    ) -> Result<McJob, String> {
        let plan = Plan::new(
            vehicle,
            unc,
            gains,
            scenario,
            &fly_options(scenario),
            &options(runs, seed),
        )
        .map_err(message)?;
        Ok(McJob {
            what: unc.describe(),
            plan,
            done: 0,
        })
    }

    /// Runs in all.
    pub fn runs(&self) -> usize {
        self.plan.runs()
    }

    /// Fly runs for about `budget_ms` (at least one group of [`LANES`],
    /// flown in lockstep as the core does); true once all have.
    pub fn step_for(&mut self, budget_ms: f64, now: &dyn Fn() -> f64) -> Result<bool, String> {
        let t0 = now();
        while !self.plan.fly_next(LANES).map_err(message)? {
            self.done = self.plan.done();
            if now() - t0 >= budget_ms {
                return Ok(false);
            }
        }
        self.done = self.plan.done();
        Ok(true)
    }

    /// The bands, once finished.
    pub fn result(&self) -> Option<McResult> {
        let r = self.plan.result(true)?;
        let positions = r
            .values
            .chunks_exact(CHANNELS.len())
            .map(|v| [v[0] as f32, v[1] as f32, v[2] as f32])
            .collect();
        Some(McResult {
            what: self.what.clone(),
            bands: r.bands,
            nominal: r.nominal,
            positions,
            step: self.plan.step(),
            stopped_early: r.stopped_early,
            redrawn: r.redrawn,
        })
    }
}

impl McResult {
    /// Where every run is at time `t` (s from the scenario's start; the
    /// nearest grid point, held before the start and after the end).
    pub fn ghosts_at(&self, t: f64) -> Vec<[f32; 3]> {
        let n = self.bands.t.len();
        positions_at(&self.positions, self.bands.runs, n, self.index_at(t))
    }

    /// The grid point nearest `t` (clamped).
    pub fn index_at(&self, t: f64) -> usize {
        grid_index(t, self.step, self.bands.t.len())
    }

    /// The (time, p05, p50, p95) of channel `name`, finite points only
    /// (equal lengths, for a filled area).
    pub fn band(&self, name: &str) -> Option<BandSeries> {
        let c = self.bands.channel(name)?;
        Some(band_series(
            &self.bands.t,
            &self.bands.p05[c],
            &self.bands.p50[c],
            &self.bands.p95[c],
        ))
    }

    /// A JSON summary for `window.quadlab.status()` / `bands()`.
    #[cfg(any(test, target_arch = "wasm32"))]
    pub fn summary(&self, with_bands: bool) -> serde_json::Value {
        let mut v = serde_json::json!({
            "runs": self.bands.runs,
            "points": self.bands.t.len(),
            "channels": self.bands.channels,
            "what": self.what,
            "stopped_early": self.stopped_early,
            "redrawn": self.redrawn,
        });
        if with_bands {
            let m: serde_json::Map<String, serde_json::Value> = self
                .bands
                .channels
                .iter()
                .enumerate()
                .map(|(c, name)| {
                    (
                        name.clone(),
                        serde_json::json!({
                            "p05": self.bands.p05[c],
                            "p50": self.bands.p50[c],
                            "p95": self.bands.p95[c],
                            "nominal": self.nominal.get(c),
                        }),
                    )
                })
                .collect();
            v["t"] = serde_json::json!(self.bands.t);
            v["bands"] = serde_json::Value::Object(m);
        }
        v
    }
}

/// The positions of every run at grid point `i` from `[run][time]`
/// positions of `runs` runs on `n` points (empty if they do not fit).
pub fn positions_at(positions: &[[f32; 3]], runs: usize, n: usize, i: usize) -> Vec<[f32; 3]> {
    if n == 0 || i >= n || positions.len() != runs * n {
        return Vec::new();
    }
    (0..runs).map(|r| positions[r * n + i]).collect()
}

/// The grid point nearest `t` on a grid of `n` points `step` apart from 0
/// (clamped; 0 for a bad `t` or `step`).
pub fn grid_index(t: f64, step: f64, n: usize) -> usize {
    if n == 0 || !(step > 0.0) || !t.is_finite() {
        return 0;
    }
    let i = (t / step).round();
    if i <= 0.0 {
        0
    } else {
        (i as usize).min(n - 1)
    }
}

/// A band's finite points: times, 5 %, 50 %, 95 %, all of one length.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BandSeries {
    pub t: Vec<f64>,
    pub lo: Vec<f64>,
    pub mid: Vec<f64>,
    pub hi: Vec<f64>,
}

/// Keep the points where time and the three percentiles are all finite
/// (and lo <= hi), stopping at the shortest input.
pub fn band_series(t: &[f64], lo: &[f64], mid: &[f64], hi: &[f64]) -> BandSeries {
    let mut b = BandSeries::default();
    for (((&t, &l), &m), &h) in t.iter().zip(lo).zip(mid).zip(hi) {
        if t.is_finite() && l.is_finite() && m.is_finite() && h.is_finite() {
            b.t.push(t);
            b.lo.push(l.min(h));
            b.mid.push(m);
            b.hi.push(h.max(l));
        }
    }
    b
}

#[cfg(test)]
mod tests {
    use super::*;
    use quadlab_core::montecarlo;

    fn k_fit(p: &Params, rel: f64) -> Uncertainty {
        let se = rel * p.k;
        Uncertainty::new("thrust-speed", &["k"], &[p.k], vec![vec![se * se]]).unwrap()
    }

    #[test]
    fn slices_give_the_bands_of_fly_bands() {
        let p = Params::preset("luukkonen-450").unwrap();
        let sc = Scenario::builtin("step-z").unwrap();
        let g = ControllerConfig::for_vehicle(&p);
        let u = k_fit(&p, 0.03);
        // 11 runs: two groups flown in lockstep, then three one by one.
        let mut job = McJob::new(&p, &u, &g, &sc, 11, 5).unwrap();
        assert!(job.result().is_none());
        let mut calls = 0;
        // A zero budget: one group of LANES runs per call.
        while !job.step_for(0.0, &|| 0.0).unwrap() {
            calls += 1;
        }
        assert_eq!(calls + 1, 11usize.div_ceil(LANES));
        let r = job.result().unwrap();
        let mc = McOptions {
            runs: 11,
            seed: 5,
            channels: CHANNELS.iter().map(|c| c.to_string()).collect(),
            max_points: MAX_POINTS,
            threads: 1,
            keep_runs: true,
        };
        let fly = FlyOptions {
            duration: Some(sc.duration.min(MAX_DURATION)),
            ..Default::default()
        };
        let core = montecarlo::fly_bands(&p, &u, &g, &sc, &fly, &mc).unwrap();
        assert_eq!(r.bands, core.bands);
        assert_eq!(r.nominal, core.nominal);
        let n = r.bands.t.len();
        assert_eq!(r.positions.len(), 11 * n);
        let z = r.bands.channel("z").unwrap();
        // The z band opens after the step.
        let w = (0..n)
            .map(|i| r.bands.p95[z][i] - r.bands.p05[z][i])
            .fold(0.0, f64::max);
        assert!(w > 1e-4, "{w}");
        let at = positions_at(&r.positions, 11, n, n - 1);
        assert_eq!(at.len(), 11);
        assert!(at.iter().all(|q| (q[2] - 2.0).abs() < 0.2), "{at:?}");
        let s = r.summary(true);
        assert_eq!(s["runs"], 11);
        assert_eq!(s["bands"]["z"]["p50"].as_array().unwrap().len(), n);
    }

    #[test]
    fn bad_fits_and_inputs_are_errors_not_panics() {
        let p = Params::preset("luukkonen-450").unwrap();
        let sc = Scenario::builtin("hover").unwrap();
        let g = ControllerConfig::for_vehicle(&p);
        // A negative k: the estimates themselves leave the domain.
        let u = Uncertainty::new("thrust-speed", &["k"], &[-1e-6], vec![vec![1e-14]]).unwrap();
        let e = McJob::new(&p, &u, &g, &sc, 10, 1).err().unwrap();
        assert!(e.contains("not > 0"), "{e}");
        // An estimate the fit kind does not name.
        let u = Uncertainty::new("inertia-step", &["I"], &[0.01], vec![vec![1e-8]]).unwrap();
        let e = McJob::new(&p, &u, &g, &sc, 10, 1).err().unwrap();
        assert!(e.contains("axis"), "{e}");
        // Zero runs fly one; more than MAX_RUNS fly MAX_RUNS.
        let u = k_fit(&p, 0.01);
        let job = McJob::new(&p, &u, &g, &sc, 0, 1).unwrap();
        assert_eq!(job.runs(), 1);
        assert_eq!(grid_index(f64::NAN, 0.1, 10), 0);
        assert_eq!(grid_index(-3.0, 0.1, 10), 0);
        assert_eq!(grid_index(0.26, 0.1, 10), 3);
        assert_eq!(grid_index(1e9, 0.1, 10), 9);
        assert_eq!(grid_index(1.0, 0.0, 10), 0);
        assert_eq!(grid_index(1.0, 0.1, 0), 0);
        assert!(positions_at(&[[0.0; 3]; 5], 2, 3, 0).is_empty());
        assert!(positions_at(&[[0.0; 3]; 6], 2, 3, 3).is_empty());
        assert_eq!(positions_at(&[[1.0; 3]; 6], 2, 3, 2).len(), 2);
    }

    #[test]
    fn band_series_keeps_finite_points_of_equal_length() {
        let b = band_series(
            &[0.0, 1.0, 2.0, 3.0],
            &[0.0, f64::NAN, 1.0, 5.0],
            &[0.5, 1.0, 1.5],
            &[1.0, 2.0, 0.5, 6.0],
        );
        assert_eq!(b.t, [0.0, 2.0]);
        assert_eq!(b.lo, [0.0, 0.5]);
        assert_eq!(b.hi, [1.0, 1.0]);
        assert_eq!(b.mid.len(), 2);
    }
}
