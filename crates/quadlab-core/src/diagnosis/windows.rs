//! How a log is cut into prediction windows (FORMATS §3.3: "a reader
//! uses all the data around a gap, never stopping at the first one").
//!
//! Real logs have two kinds of hole:
//! - **Row gaps**: rows missing altogether (a radio link that drops packets
//!   loses the commands with the measurements): an interval between rows
//!   longer than [`ROW_GAP`] times the median interval. The commands inside
//!   it are unknown, so a window never spans one: it ends at the row before,
//!   and the next window starts after it.
//! - **Measurement gaps**: rows whose cells of a channel are empty or stale
//!   repeats ([`Log::fresh`]). The inputs are known there, so a window may
//!   cross one; its prediction is compared with a channel only at the rows
//!   where that channel was measured. But a window does not *start* inside
//!   one: its initial state would be the smoothing's extrapolation, not a
//!   measurement. A row is inside a channel's gap when the new measurements
//!   around it are more than [`MEAS_GAP`] times that channel's median
//!   interval apart.
//!
//! A window that holds too little data — fewer than 3 rows, or no compared
//! channel with 2 new measurements after its first row — is skipped, and
//! the cutting goes on after it: it never stops at the first.

use super::log::Log;

/// A row interval longer than this many median intervals is a row gap.
pub const ROW_GAP: f64 = 3.0;

/// New measurements of a channel further apart than this many of its median
/// intervals leave a measurement gap between them.
pub const MEAS_GAP: f64 = 3.0;

/// The median of `v` (0 when empty).
fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    let mid = v.len() / 2;
    let (_, m, _) = v.select_nth_unstable_by(mid, f64::total_cmp);
    *m
}

/// Whether each row may start a window: outside every measurement gap of
/// the `channels` compared (see the module notes).
pub fn start_rows(log: &Log, channels: &[usize]) -> Vec<bool> {
    let t = &log.t;
    let n = t.len();
    let mut ok = vec![true; n];
    for &c in channels {
        let Some(f) = log.fresh[c].as_ref() else {
            continue;
        };
        if f.iter().all(|&b| b) {
            continue;
        }
        let idx: Vec<usize> = (0..n).filter(|&i| f[i]).collect();
        let typical = median(idx.windows(2).map(|w| t[w[1]] - t[w[0]]).collect());
        let limit = MEAS_GAP * typical;
        // Before the first and after the last measurement: extrapolation.
        let (first, last) = (
            idx.first().copied().unwrap_or(n),
            idx.last().copied().unwrap_or(0),
        );
        for (i, o) in ok.iter_mut().enumerate() {
            if i < first || i > last {
                *o = false;
            }
        }
        for w in idx.windows(2) {
            let (a, b) = (w[0], w[1]);
            if t[b] - t[a] > limit {
                for o in &mut ok[a + 1..b] {
                    *o = false;
                }
            }
        }
    }
    ok
}

/// Cut the log into windows of horizon `h` (s) as (first row, last row),
/// starting `edge` seconds after the first row and ending `edge` before the
/// last (where the smoothing is one-sided); `channels` are the channels
/// compared.
pub fn cut(log: &Log, channels: &[usize], h: f64, edge: f64) -> Vec<(usize, usize)> {
    let t = &log.t;
    let n = t.len();
    let mut windows = Vec::new();
    if n < 3 {
        return windows;
    }
    let row_gap = ROW_GAP * log.median_dt();
    let starts = start_rows(log, channels);
    let new_after = |c: usize, k: usize, e: usize| match log.fresh[c].as_ref() {
        Some(f) => f[k + 1..=e].iter().filter(|&&b| b).count(),
        None => e - k,
    };
    let mut k = t.iter().position(|&x| x >= t[0] + edge).unwrap_or(0);
    while k + 2 < n {
        if !starts[k] {
            k += 1;
            continue;
        }
        let end_t = t[k] + h;
        let mut e = k;
        while e + 1 < n && t[e + 1] <= end_t + 1e-12 && t[e + 1] - t[e] <= row_gap {
            e += 1;
        }
        if e == k && t[k + 1] - t[k] > row_gap {
            // A row gap right after k: start again after it.
            k += 1;
            continue;
        }
        let e = e.max(k + 1);
        if t[e] > t[n - 1] - edge {
            break;
        }
        let enough = e - k >= 2 && channels.iter().any(|&c| new_after(c, k, e) >= 2);
        if enough {
            windows.push((k, e));
            k = e;
        } else {
            k += 1;
        }
    }
    windows
}

/// The seconds of the log that windows cover, for messages.
pub fn covered(log: &Log, windows: &[(usize, usize)]) -> f64 {
    windows.iter().map(|&(a, b)| log.t[b] - log.t[a]).sum()
}

/// Why a log gives few windows, for the message of a log too short or too
/// gappy to diagnose: its row gaps and measurement gaps, if any.
pub fn shortage(log: &Log, channels: &[usize], windows: &[(usize, usize)]) -> String {
    let t = &log.t;
    let n = t.len();
    let row_gap = ROW_GAP * log.median_dt();
    let gaps: Vec<f64> = t
        .windows(2)
        .map(|w| w[1] - w[0])
        .filter(|&d| d > row_gap)
        .collect();
    let starts = start_rows(log, channels);
    let blocked = starts.iter().filter(|&&s| !s).count();
    let mut parts = Vec::new();
    if !gaps.is_empty() {
        parts.push(format!(
            "{} row gaps (no row for more than {:.3} s, up to {:.3} s)",
            gaps.len(),
            row_gap,
            gaps.iter().cloned().fold(0.0, f64::max)
        ));
    }
    if blocked > 0 {
        parts.push(format!(
            "{blocked} of {n} rows inside measurement gaps (empty cells or stale repeats)"
        ));
    }
    if parts.is_empty() {
        return String::new();
    }
    format!(
        "; the windows cover {:.2} s: {}",
        covered(log, windows),
        parts.join(", ")
    )
}

/// The `short` windows that lie inside one of `windows`, each with that
/// window's fold: a piece never mixes the data of two folds.
pub fn pieces(
    windows: &[(usize, usize)],
    fold: &[usize],
    short: &[(usize, usize)],
) -> (Vec<(usize, usize)>, Vec<usize>) {
    let (mut out, mut folds) = (Vec::new(), Vec::new());
    let mut w = 0;
    for &(a, b) in short {
        while w < windows.len() && windows[w].1 < b {
            w += 1;
        }
        if w < windows.len() && windows[w].0 <= a {
            out.push((a, b));
            folds.push(fold[w]);
        }
    }
    (out, folds)
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    /// A 100 Hz log of `secs` s with the rows of (`gap_from`, `gap_to`)
    /// missing and x stale over (`stale_from`, `stale_to`).
    fn log(secs: f64, gap: (f64, f64), stale: (f64, f64)) -> Log {
        let mut s = String::from("t,w1,w2,w3,w4,x,y\n");
        let mut held = None;
        for i in 0..=(secs * 100.0).round() as usize {
            let t = i as f64 * 0.01;
            if t > gap.0 && t < gap.1 {
                continue;
            }
            let mut xy = ((1.3 * t).sin(), (0.7 * t).cos());
            if t > stale.0 && t < stale.1 {
                xy = *held.get_or_insert(xy);
            } else {
                held = None;
            }
            s.push_str(&format!("{t},1,1,1,1,{},{}\n", xy.0, xy.1));
        }
        Log::read(&s, "g.csv", None).unwrap()
    }

    #[test]
    fn a_piece_lies_inside_one_window_and_takes_its_fold() {
        let windows = [(0, 10), (10, 20), (20, 30)];
        let fold = [0, 1, 2];
        let short = [
            (0, 4),
            (4, 8),
            (8, 12),
            (12, 16),
            (16, 20),
            (20, 24),
            (27, 31),
        ];
        let (p, f) = pieces(&windows, &fold, &short);
        // (8, 12) straddles two windows, (27, 31) leaves the last: dropped.
        assert_eq!(p, vec![(0, 4), (4, 8), (12, 16), (16, 20), (20, 24)]);
        assert_eq!(f, vec![0, 0, 1, 1, 2]);
    }

    #[test]
    fn a_row_gap_longer_than_the_horizon_does_not_stop_the_windows() {
        let l = log(6.0, (2.0, 2.3), (9.0, 9.0));
        let w = cut(&l, &[0, 1], 0.05, 0.04);
        assert!(
            w.iter().any(|&(a, _)| l.t[a] > 5.0),
            "windows after the gap"
        );
        for &(a, b) in &w {
            assert!(b - a >= 2);
            assert!(
                !(l.t[a] <= 2.0 && l.t[b] >= 2.3),
                "no window spans the gap: {}..{}",
                l.t[a],
                l.t[b]
            );
        }
        // About 6 s less the gap, in 0.05 s windows.
        assert!(w.len() > 100, "{}", w.len());
        assert!(shortage(&l, &[0, 1], &w).contains("1 row gaps"));
    }

    #[test]
    fn no_window_starts_inside_a_measurement_gap_but_windows_cross_it() {
        let l = log(6.0, (9.0, 9.0), (3.0, 3.4));
        let starts = start_rows(&l, &[0, 1]);
        let w = cut(&l, &[0, 1], 0.2, 0.04);
        for &(a, _) in &w {
            assert!(starts[a]);
            assert!(!(l.t[a] > 3.0 && l.t[a] < 3.4), "start {}", l.t[a]);
        }
        assert!(w.iter().any(|&(a, b)| l.t[a] < 3.0 && l.t[b] > 3.0));
        assert!(w.iter().any(|&(a, _)| l.t[a] > 3.4));
    }
}
