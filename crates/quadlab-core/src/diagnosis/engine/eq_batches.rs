//! The equation error four samples at a time: the model's linear and
//! angular accelerations at four samples in the lanes of one batch
//! evaluation each ([`Batch::acceleration_lanes`], without the rest of the
//! derivative), each lane, bit for bit, what
//! [`Model::derivative`](crate::Model::derivative) gives at that sample
//! alone (tested).
//!
//! What does not change from one evaluation to the next — the samples'
//! smoothed states, their times, the filtered inputs of their own rows — is
//! laid out by lanes once per sample set ([`EqBatch`]); an evaluation fills
//! in only the rotor speeds of its model (lagged and delayed by its
//! parameters) and, with a delay, the inputs of the rows acting then.

use super::{delay_of, Engine};
use crate::effects::input_delay::Cursor;
use crate::integrator::batch::{Batch, LANES};
use crate::lanes::{Lanes, V3};
use crate::model::dynamics::{ix, Command, NX};
use crate::Params;

const ZERO: Lanes<LANES> = Lanes([0.0; LANES]);

/// Up to [`LANES`] equation-error samples laid out by lanes (an unused lane
/// repeats the last sample; its results are not used).
pub(super) struct EqBatch {
    /// The samples, and how many lanes hold one.
    k: [usize; LANES],
    n: usize,
    /// Their smoothed states (rotor speeds 0) and times since the log's start.
    x: [Lanes<LANES>; NX],
    t: Lanes<LANES>,
    /// The inputs of their own rows, as each acceleration group (linear 0,
    /// angular 1) sees them: what acts without a delay.
    w: [[Lanes<LANES>; 4]; 2],
    m: [[Lanes<LANES>; 3]; 2],
}

/// Rotor speeds and external moments of rows `j`, by lanes.
fn inputs_at(cmds: &[Command], j: [usize; LANES]) -> ([Lanes<LANES>; 4], [Lanes<LANES>; 3]) {
    let (mut w, mut m) = ([ZERO; 4], [ZERO; 3]);
    for (l, &jl) in j.iter().enumerate() {
        for (i, wi) in w.iter_mut().enumerate() {
            wi.0[l] = cmds[jl].w[i];
        }
        for (i, mi) in m.iter_mut().enumerate() {
            mi.0[l] = cmds[jl].m[i];
        }
    }
    (w, m)
}

impl Engine {
    /// `samples` four at a time, laid out by lanes.
    pub(super) fn eq_batches_of(&self, samples: &[usize]) -> Vec<EqBatch> {
        let t = &self.log.t;
        samples
            .chunks(LANES)
            .map(|chunk| {
                let k: [usize; LANES] = std::array::from_fn(|l| chunk[l.min(chunk.len() - 1)]);
                let mut x = [ZERO; NX];
                for (l, &kl) in k.iter().enumerate() {
                    for (i, xi) in x.iter_mut().enumerate() {
                        xi.0[l] = self.states[kl][i];
                    }
                }
                let own = [0, 1].map(|g| inputs_at(&self.eq_commands[g], k));
                EqBatch {
                    k,
                    n: chunk.len(),
                    x,
                    t: Lanes(k.map(|kl| t[kl] - t[0])),
                    w: own.map(|(w, _)| w),
                    m: own.map(|(_, m)| m),
                }
            })
            .collect()
    }

    /// Raw equation-error residuals (measured − model) on the training
    /// samples of `fold` (every window for None), flattened sample by sample
    /// over `eq_channels`, not yet normalised.
    pub fn eq_raw(&self, p: &Params, fold: Option<usize>) -> Vec<f64> {
        self.eq_raw_of_set(p, fold.unwrap_or(self.folds))
    }

    /// Raw equation-error residuals on sample set `set` of
    /// [`Engine::eq_samples`].
    pub(super) fn eq_raw_of_set(&self, p: &Params, set: usize) -> Vec<f64> {
        let model = self.model_of(p);
        let rotors = self.eq_rotors(p);
        let t = &self.log.t;
        let delay = if self.log.wm.is_some() {
            0.0
        } else {
            delay_of(p)
        };
        // Which inputs the channels need: the filtered ones of the linear
        // accelerations (group 0), of the angular ones (1).
        let groups = [0, 1].map(|g| self.eq_channels.iter().any(|&c| usize::from(c >= 3) == g));
        let batch = Batch::<LANES>::of(&model);
        let mut out = Vec::with_capacity(self.eq_samples[set].len() * self.eq_channels.len());
        let mut cursor = Cursor::default();
        let mut d = [V3::new(ZERO, ZERO, ZERO); 2];
        for b in &self.eq_batches[set] {
            // The rows whose commands act at the samples.
            let acting = (delay > 0.0).then(|| b.k.map(|k| cursor.acting(t, delay, t[k])));
            // Each group writes every lane's rotor speeds: one copy serves both.
            let mut x = b.x;
            for g in (0..2).filter(|&g| groups[g]) {
                for (l, &k) in b.k.iter().enumerate() {
                    for r in 0..4 {
                        x[ix::ROTOR + r].0[l] = rotors[g][k][r];
                    }
                }
                let (w, m) = match acting {
                    Some(j) => inputs_at(&self.eq_commands[g], j),
                    None => (b.w[g], b.m[g]),
                };
                d[g] = if g == 0 {
                    batch.acceleration_lanes::<false>(b.t, &x, &w, &m)
                } else {
                    batch.acceleration_lanes::<true>(b.t, &x, &w, &m)
                };
            }
            let d = d.map(|v| [v.x, v.y, v.z]);
            for (l, &k) in b.k.iter().take(b.n).enumerate() {
                for &c in &self.eq_channels {
                    let (meas, pred) = if c < 3 {
                        (self.series.acc[k][c], d[0][c].0[l])
                    } else {
                        (self.series.alpha[k][c - 3], d[1][c - 3].0[l])
                    };
                    out.push(meas - pred);
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagnosis::log::Log;
    use crate::diagnosis::synth::{controlled_flight_log, Noise, SynthOptions};
    use crate::effects::{InputDelay, RotorDrag};
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn the_equation_error_in_lanes_is_each_samples_model_derivative_bit_for_bit() {
        let p = Params::preset("luukkonen-450").unwrap();
        let o = SynthOptions::new(200.0, 6.0, Noise::TYPICAL, 4);
        let text = controlled_flight_log(&p, &p, &o).unwrap();
        // Windows of 51 samples: the sample sets are not whole batches.
        let eng = Engine::new(Log::read(&text, "f.csv", None).unwrap(), &p, Some(0.255), 3);
        // Without a lag the delayed commands are the rotor speeds.
        let mut q = p.clone();
        q.effects.input_delay = Some(InputDelay { delay: 0.0123 });
        q.effects.rotor_drag = Some(RotorDrag {
            k_d: 3e-5,
            k_z: 0.0,
        });
        let (model, rotors) = (eng.model_of(&q), eng.eq_rotors(&q));
        let t = &eng.log.t;
        // A sample set whose last batch is left part empty.
        let f = (0..=eng.folds)
            .find(|&f| !eng.eq_samples[f].len().is_multiple_of(LANES))
            .expect("a sample set of a length not a multiple of the lanes");
        let samples = &eng.eq_samples[f];
        let fold = (f < eng.folds).then_some(f);
        assert_eq!(eng.eq_channels, [0, 1, 2, 3, 4, 5]);
        let mut cursor = Cursor::default();
        let mut expected = Vec::new();
        for &k in samples {
            let j = cursor.acting(t, 0.0123, t[k]);
            for (g, range) in [(0, ix::V), (1, ix::NU)] {
                let s = eng.state_at(k, &rotors[g]);
                let d = model.derivative::<false>(t[k] - t[0], &s, &eng.eq_commands[g][j]);
                let meas = [eng.series.acc[k], eng.series.alpha[k]][g];
                expected.extend((0..3).map(|c| (meas[c] - d[range + c]).to_bits()));
            }
        }
        let got: Vec<u64> = eng.eq_raw(&q, fold).iter().map(|v| v.to_bits()).collect();
        assert_eq!(got, expected);
    }
}
