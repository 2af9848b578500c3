//! A Monte Carlo flown: the nominal flight, the draws and re-draws, the
//! runs and their bands.

use super::threads::{run_chunks, threads_for};
use super::{bands, Bands, RunSpec, Uncertainty, CHANNELS};
use crate::control::{ControllerConfig, Flight, FlyOptions, Scenario};
use crate::error::{Error, Result};
use crate::integrator::TRAJ_COLS;
use crate::Params;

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

/// A Monte Carlo planned, then flown: the grid fixed by the nominal flight
/// (the vehicle with the estimates, which is also the controller's model),
/// the parameter sets drawn (sequentially, so the same whatever flies them;
/// a set outside the parameters' domain is drawn again), the runs' values
/// as they are flown, and their bands. [`fly_bands`] flies every run at
/// once (natively on threads, [`Plan::fly_rest`]); the page flies a few per
/// frame ([`Plan::fly_next`]). Both give the same bits.
pub struct Plan {
    spec: RunSpec,
    /// The nominal flight on the grid, `[time][channel]`.
    nominal: Vec<f64>,
    samples: Vec<Vec<f64>>,
    plants: Vec<Params>,
    redrawn: usize,
    /// Every run's values, `[run][time][channel]`.
    values: Vec<f64>,
    done: usize,
    stopped_early: usize,
}

impl Plan {
    /// Plan `mc.runs` runs of `scenario` with parameter sets drawn from
    /// `unc` (seed `mc.seed`) mapped onto `vehicle`, and fly the nominal.
    /// The runs fly in open space (the scenario's room is left out:
    /// contacts would stop runs at different times); `fly`'s duration,
    /// integration step and wind hold for every run.
    pub fn new(
        vehicle: &Params,
        unc: &Uncertainty,
        gains: &ControllerConfig,
        scenario: &Scenario,
        fly: &FlyOptions,
        mc: &McOptions,
    ) -> Result<Plan> {
        let idx = channel_indices(&mc.channels)?;
        let nominal_params = unc.apply(vehicle, &unc.mean)?;
        let mut sc = scenario.clone();
        sc.room = None;
        let opts = FlyOptions {
            continue_on_collision: Some(true),
            ..fly.clone()
        };
        let updates = updates_of(&nominal_params, gains, &sc, &opts)?;
        let every = updates.div_ceil(mc.max_points.max(1)).max(1);
        let points = updates.div_ceil(every);
        let spec = RunSpec {
            controller_model: nominal_params,
            gains: gains.clone(),
            scenario: sc,
            opts,
            idx,
            every,
            points,
        };
        let mut nominal = vec![0.0; spec.stride()];
        spec.fly(&spec.controller_model, &mut nominal)?;
        let (samples, plants, redrawn) = draw(vehicle, unc, mc.runs, mc.seed)?;
        let values = vec![0.0; mc.runs * spec.stride()];
        Ok(Plan {
            spec,
            nominal,
            samples,
            plants,
            redrawn,
            values,
            done: 0,
            stopped_early: 0,
        })
    }

    /// Runs in all.
    pub fn runs(&self) -> usize {
        self.plants.len()
    }

    /// Runs flown so far.
    pub fn done(&self) -> usize {
        self.done
    }

    /// Whether every run has flown.
    pub fn finished(&self) -> bool {
        self.done >= self.plants.len()
    }

    /// Draws outside a parameter's domain, drawn again.
    pub fn redrawn(&self) -> usize {
        self.redrawn
    }

    /// Time between two points of the grid (s).
    pub fn step(&self) -> f64 {
        self.spec.every as f64 * self.spec.gains.dt()
    }

    /// Fly the next `n` runs (at least one; [`RunSpec::fly_runs`]: groups
    /// of [`LANES`](crate::integrator::batch::LANES) in lockstep); true once
    /// every run has flown.
    pub fn fly_next(&mut self, n: usize) -> Result<bool> {
        let (r0, r1) = (self.done, (self.done + n.max(1)).min(self.runs()));
        let stride = self.spec.stride();
        let out = &mut self.values[r0 * stride..r1 * stride];
        self.stopped_early += self.spec.fly_runs(&self.plants[r0..r1], out)?;
        self.done = r1;
        Ok(self.finished())
    }

    /// Fly every run not flown yet, spread over `threads` (0: one per core
    /// natively; always one on wasm), each a contiguous block of runs into
    /// its block of values.
    pub fn fly_rest(&mut self, threads: usize) -> Result<()> {
        let (r0, runs) = (self.done, self.runs() - self.done);
        let stride = self.spec.stride();
        let threads = if threads == 0 {
            threads_for(runs)
        } else {
            threads.min(runs.max(1))
        }
        .max(1);
        let bounds: Vec<(usize, usize)> = (0..threads)
            .map(|k| (r0 + k * runs / threads, r0 + (k + 1) * runs / threads))
            .collect();
        let mut chunks: Vec<&mut [f64]> = Vec::with_capacity(bounds.len());
        let mut rest: &mut [f64] = &mut self.values[r0 * stride..];
        for &(a, b) in &bounds {
            let (head, tail) = rest.split_at_mut((b - a) * stride);
            chunks.push(head);
            rest = tail;
        }
        let (spec, plants) = (&self.spec, &self.plants);
        let job = |(a, b): (usize, usize), chunk: &mut [f64]| -> Result<usize> {
            spec.fly_runs(&plants[a..b], chunk)
        };
        for r in run_chunks(bounds, chunks, job) {
            self.stopped_early += r?;
        }
        self.done = self.runs();
        Ok(())
    }

    /// The bands and the nominal, once every run has flown (every run's
    /// values too with `keep_runs`).
    pub fn result(&self, keep_runs: bool) -> Option<FlightBands> {
        if !self.finished() {
            return None;
        }
        let (points, nc) = (self.spec.points, self.spec.idx.len());
        let t: Vec<f64> = (0..points)
            .map(|i| (i * self.spec.every) as f64 * self.spec.gains.dt())
            .collect();
        let channels: Vec<String> = self
            .spec
            .idx
            .iter()
            .map(|&c| CHANNELS[c].to_string())
            .collect();
        let bands = bands(&t, &channels, &self.values, self.runs());
        let nominal = (0..nc)
            .map(|c| (0..points).map(|i| self.nominal[i * nc + c]).collect())
            .collect();
        Some(FlightBands {
            bands,
            nominal,
            samples: self.samples.clone(),
            redrawn: self.redrawn,
            stopped_early: self.stopped_early,
            values: if keep_runs {
                self.values.clone()
            } else {
                Vec::new()
            },
            every: self.spec.every,
        })
    }
}

/// The indices into [`CHANNELS`] of `names`; an error for an unknown name
/// or none.
fn channel_indices(names: &[String]) -> Result<Vec<usize>> {
    let idx: Vec<usize> = names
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
    Ok(idx)
}

/// The controller updates of the nominal flight (which fix the grid).
fn updates_of(
    nominal: &Params,
    gains: &ControllerConfig,
    sc: &Scenario,
    opts: &FlyOptions,
) -> Result<usize> {
    let mut f = Flight::new(nominal, nominal, gains, sc, opts)?;
    let mut n = 1usize;
    while f.tick() {
        n += 1;
    }
    Ok(n)
}

/// `runs` parameter sets drawn from `unc` and the vehicles they make,
/// sequentially (the same sets whatever flies them); a set outside the
/// parameters' domain is drawn again from the next seed, and the number of
/// such sets is the third value.
fn draw(
    vehicle: &Params,
    unc: &Uncertainty,
    runs: usize,
    seed: u64,
) -> Result<(Vec<Vec<f64>>, Vec<Params>, usize)> {
    let mut samples = Vec::with_capacity(runs);
    let mut plants = Vec::with_capacity(runs);
    let mut redrawn = 0usize;
    let mut seed = seed;
    while samples.len() < runs {
        let want = runs - samples.len();
        for x in unc.sample(want, seed) {
            match unc.apply(vehicle, &x) {
                Ok(p) => {
                    plants.push(p);
                    samples.push(x);
                }
                Err(_) => redrawn += 1,
            }
        }
        if redrawn > 10 * runs.max(1) {
            return Err(Error::msg(format!(
                "Monte Carlo: most draws of {} leave the parameter's domain",
                unc.describe()
            )));
        }
        seed = seed.wrapping_add(0x9e37_79b9_7f4a_7c15);
    }
    Ok((samples, plants, redrawn))
}

/// Fly `scenario` with `mc.runs` parameter sets drawn from `unc`, mapped
/// onto `vehicle`, each as the plant under the controller designed on the
/// estimates (the vehicle with `unc.mean`), and the percentile bands of
/// `mc.channels` ([`Plan`], every run at once on `mc.threads`).
pub fn fly_bands(
    vehicle: &Params,
    unc: &Uncertainty,
    gains: &ControllerConfig,
    scenario: &Scenario,
    fly: &FlyOptions,
    mc: &McOptions,
) -> Result<FlightBands> {
    let mut plan = Plan::new(vehicle, unc, gains, scenario, fly, mc)?;
    plan.fly_rest(mc.threads)?;
    plan.result(mc.keep_runs)
        .ok_or_else(|| Error::msg("Monte Carlo: runs left unflown"))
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

    /// The 450 and `step-z` for `duration` seconds.
    fn step_z(duration: f64) -> (Params, Scenario, FlyOptions) {
        let fly = FlyOptions {
            duration: Some(duration),
            ..Default::default()
        };
        (
            Params::preset("luukkonen-450").unwrap(),
            Scenario::builtin("step-z").unwrap(),
            fly,
        )
    }

    fn hover_bands(se: f64, runs: usize) -> FlightBands {
        let (p, sc, fly) = step_z(2.0);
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

    #[test]
    fn a_plan_flown_in_slices_gives_the_bits_of_a_plan_flown_at_once() {
        let (p, sc, fly) = step_z(1.0);
        let mc = McOptions {
            runs: 7,
            keep_runs: true,
            ..Default::default()
        };
        let (u, g) = (k_fit(0.03 * p.k), ControllerConfig::for_vehicle(&p));
        let mut sliced = Plan::new(&p, &u, &g, &sc, &fly, &mc).unwrap();
        assert!(sliced.result(true).is_none(), "no bands before the runs");
        let mut slices = 0;
        while !sliced.fly_next(3).unwrap() {
            slices += 1;
        }
        assert_eq!((slices, sliced.done()), (2, 7));
        let at_once = fly_bands(&p, &u, &g, &sc, &fly, &mc).unwrap();
        assert_eq!(sliced.result(true).unwrap(), at_once);
    }
}
