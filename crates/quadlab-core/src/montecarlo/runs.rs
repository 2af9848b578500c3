//! The runs of a Monte Carlo: every plant flown under the controller
//! designed on the estimates, on the nominal flight's grid, [`LANES`] at a
//! time in lockstep ([`Flight::tick_batch`]), bit for bit the runs flown
//! alone.

use crate::control::{ControllerConfig, Flight, FlyOptions, Scenario};
use crate::error::{Error, Result};
use crate::integrator::batch::{Batch, LANES};
use crate::Params;

/// The value of channel `c` (an index into [`CHANNELS`](super::CHANNELS)) of a flight now.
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
/// [`CHANNELS`](super::CHANNELS)). A [`Plan`](super::Plan) flies its runs through it.
pub struct RunSpec {
    pub controller_model: Params,
    pub gains: ControllerConfig,
    pub scenario: Scenario,
    pub opts: FlyOptions,
    pub idx: Vec<usize>,
    pub every: usize,
    pub points: usize,
}

impl RunSpec {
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
            &self.controller_model,
            &self.gains,
            &self.scenario,
            &self.opts,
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
                &self.controller_model,
                &self.gains,
                &self.scenario,
                &self.opts,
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::montecarlo::CHANNELS;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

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
            controller_model: p.clone(),
            gains: g.clone(),
            scenario: sc,
            opts,
            idx: idx.clone(),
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
}
