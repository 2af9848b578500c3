//! Percentile bands of many runs: the 5, 50 and 95 % points of every
//! channel at every time, with linear interpolation between order
//! statistics (numpy's default): the p-quantile of n values is
//! x₍ₖ₎ + f·(x₍ₖ₊₁₎ − x₍ₖ₎) with k + f = p·(n − 1).

use super::threads::{run_parts, threads_for};
use crate::num::fmin;
use std::fmt::Write;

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

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn quantiles_interpolate_like_numpy() {
        let mut v: Vec<f64> = (0..11).map(|i| (10 - i) as f64).collect();
        assert_eq!(quantile_in_place(&mut v, 0.5), 5.0);
        assert!((quantile_in_place(&mut v, 0.05) - 0.5).abs() < 1e-12);
        assert!((quantile_in_place(&mut v, 0.95) - 9.5).abs() < 1e-12);
        let mut one = vec![3.0];
        assert_eq!(quantile_in_place(&mut one, 0.95), 3.0);
    }
}
