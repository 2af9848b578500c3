//! The equation error where a fold's parameters were not fitted: each
//! fold's own samples, in blocks long enough to be nearly independent of
//! one another, so that a candidate can be judged by how much it lowers the
//! equation error on held-out data (`job/fitting.rs`) as well as the
//! held-out predictions.
//!
//! Two samples whose accelerations were estimated from common data share
//! that data's noise: an estimator's kernel spans 0.1–0.3 s
//! ([`Derivation::span`](crate::diagnosis::estimate::derivation::Derivation::span)).
//! Blocks twice as long as the widest kernel share data only at their
//! edges, so their summed squared residuals can be compared block by block
//! as independent samples (the likelihood ratio of
//! [`lr_scores`](crate::diagnosis::stats::lr_scores)), where the samples
//! themselves could not. A block never crosses a window, so it lies in one
//! fold. Unlike a prediction window, a block's error does not grow with its
//! length: an effect that a short log shows in few prediction windows shows
//! in many blocks.

use super::Engine;
use crate::Params;

/// Each fold's held-out samples and the block of each.
#[derive(Clone, Debug, Default)]
pub struct HeldOut {
    /// Per fold, its samples (of the equation error's sample set of every
    /// window) and the block each lies in.
    pub samples: Vec<Vec<usize>>,
    pub blocks: Vec<Vec<usize>>,
    /// How many blocks in all, and how long each is at most (s).
    pub n_blocks: usize,
    pub length: f64,
}

impl HeldOut {
    /// Deal `all` (sample rows, ascending) into the folds of the windows
    /// that hold them, and cut each window's samples into blocks of at most
    /// `length` seconds.
    pub fn of(
        t: &[f64],
        windows: &[(usize, usize)],
        fold: &[usize],
        folds: usize,
        all: &[usize],
        length: f64,
    ) -> HeldOut {
        let mut h = HeldOut {
            samples: vec![Vec::new(); folds],
            blocks: vec![Vec::new(); folds],
            n_blocks: 0,
            length,
        };
        let mut w = 0;
        // The window and the start time of the block being filled.
        let mut open: Option<(usize, f64)> = None;
        for &k in all {
            while w < windows.len() && windows[w].1 <= k {
                w += 1;
            }
            if windows.get(w).is_none_or(|&(a, _)| a > k) {
                continue;
            }
            let new_block = open.is_none_or(|(ow, t0)| ow != w || t[k] - t0 >= length);
            if new_block {
                open = Some((w, t[k]));
                h.n_blocks += 1;
            }
            let f = fold[w];
            h.samples[f].push(k);
            h.blocks[f].push(h.n_blocks - 1);
        }
        h
    }
}

impl Engine {
    /// How long a held-out block is: twice the widest kernel of the
    /// estimated accelerations (0.1 s where none was estimated).
    pub fn eq_block_length(&self) -> f64 {
        let span = [self.series.acc_by, self.series.alpha_by]
            .iter()
            .flatten()
            .map(|d| d.span())
            .fold(0.05, f64::max);
        2.0 * span
    }

    /// Per held-out block, the sum of the squared normalised equation-error
    /// residuals of `p` over fold `f`'s held-out samples (the blocks of
    /// other folds are left 0).
    pub fn eq_block_errors(&self, p: &Params, f: usize) -> Vec<f64> {
        let mut out = vec![0.0; self.held_out.n_blocks];
        let m = self.eq_channels.len().max(1);
        let r = self.eq_residuals_of_set(p, self.folds + 1 + f);
        for (sample, &b) in r.chunks(m).zip(&self.held_out.blocks[f]) {
            out[b] += sample.iter().map(|v| v * v).sum::<f64>();
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn the_true_model_lowers_the_held_out_equation_error_where_a_delay_is_hidden_and_not_otherwise()
    {
        use crate::diagnosis::log::Log;
        use crate::diagnosis::stats::lr_scores;
        use crate::diagnosis::synth::{controlled_flight_log, Noise, SynthOptions};
        use crate::effects::InputDelay;
        let base = Params::preset("luukkonen-450").unwrap();
        let mut plant = base.clone();
        plant.effects.input_delay = Some(InputDelay { delay: 0.02 });
        let o = SynthOptions::new(200.0, 12.0, Noise::TYPICAL, 3);
        let scores = |truth: &Params| {
            let text = controlled_flight_log(truth, &base, &o).unwrap();
            let eng = Engine::new(Log::read(&text, "d.csv", None).unwrap(), &base, None, 3);
            let sum = |p: &Params| {
                let mut e = vec![0.0; eng.held_out.n_blocks];
                for f in 0..eng.folds {
                    for (s, v) in e.iter_mut().zip(eng.eq_block_errors(p, f)) {
                        *s += v;
                    }
                }
                e
            };
            assert!(
                eng.held_out.n_blocks > 20,
                "{} blocks",
                eng.held_out.n_blocks
            );
            lr_scores(&sum(&base), &sum(&plant)).1
        };
        // The delayed plant's own model explains its log, block after block.
        assert!(scores(&plant) > 8.0);
        // Where nothing is hidden, the same delay only makes it worse.
        assert!(scores(&base) < 0.0);
    }

    #[test]
    fn held_out_blocks_stay_in_one_window_and_are_never_longer_than_asked() {
        // Times exact in binary: 0.125 s apart.
        let t: Vec<f64> = (0..100).map(|i| 0.125 * i as f64).collect();
        let windows = [(0, 30), (30, 60), (60, 100)];
        let fold = [0, 1, 0];
        let all: Vec<usize> = (0..100).step_by(2).collect();
        let h = HeldOut::of(&t, &windows, &fold, 2, &all, 1.0);
        // Fold 0 holds windows 0 and 2, fold 1 window 1.
        assert!(h.samples[0].iter().all(|&k| !(30..60).contains(&k)));
        assert!(h.samples[1].iter().all(|&k| (30..60).contains(&k)));
        assert_eq!(h.samples[0].len() + h.samples[1].len(), all.len());
        for f in 0..2 {
            for (i, &b) in h.blocks[f].iter().enumerate() {
                let first = h.blocks[f].iter().position(|&c| c == b).unwrap();
                let (k0, k) = (h.samples[f][first], h.samples[f][i]);
                let win = |k: usize| windows.iter().position(|&(a, e)| a <= k && k < e);
                assert_eq!(win(k0), win(k), "block {b} crosses a window");
                assert!(t[k] - t[k0] < 1.0, "block {b} is too long");
            }
        }
        // Samples 0.25 s apart; windows of 3.75, 3.75 and 5 s (their samples
        // over 3.5, 3.5 and 4.75 s) in blocks of 1 s: 4 + 4 + 5.
        assert_eq!(h.n_blocks, 13);
    }
}
