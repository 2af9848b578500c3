//! Bounded buffers, so that an hour of flight does not grow the page.
//!
//! - [`Ring`]: the last `cap` items (the trail, the recent plot window).
//! - [`Decimated`]: the whole run at a resolution that halves whenever the
//!   buffer fills (every other point is dropped and the stride doubles), so a
//!   run of any length is kept in at most `cap` points.

use std::collections::VecDeque;

/// The last `cap` items pushed.
#[derive(Clone, Debug)]
pub struct Ring<T> {
    buf: VecDeque<T>,
    cap: usize,
}

impl<T> Ring<T> {
    /// An empty ring holding at most `cap` (≥ 1) items.
    pub fn new(cap: usize) -> Self {
        let cap = cap.max(1);
        Ring {
            buf: VecDeque::with_capacity(cap),
            cap,
        }
    }

    /// Add an item, dropping the oldest when full.
    pub fn push(&mut self, x: T) {
        if self.buf.len() == self.cap {
            self.buf.pop_front();
        }
        self.buf.push_back(x);
    }

    /// Number of items held.
    #[cfg(test)]
    pub fn len(&self) -> usize {
        self.buf.len()
    }

    /// Whether empty.
    #[cfg(test)]
    pub fn is_empty(&self) -> bool {
        self.buf.is_empty()
    }

    /// The capacity.
    #[cfg(test)]
    pub fn capacity(&self) -> usize {
        self.cap
    }

    /// Oldest first.
    pub fn iter(&self) -> impl DoubleEndedIterator<Item = &T> + ExactSizeIterator + Clone {
        self.buf.iter()
    }
}

/// A whole run kept in at most `cap` points by decimation.
#[derive(Clone, Debug)]
pub struct Decimated<T> {
    buf: Vec<T>,
    cap: usize,
    /// Keep one sample in `stride`.
    stride: usize,
    /// Samples seen since the last kept one.
    skipped: usize,
}

impl<T: Clone> Decimated<T> {
    /// An empty buffer of at most `cap` (≥ 4) points.
    pub fn new(cap: usize) -> Self {
        let cap = cap.max(4);
        Decimated {
            buf: Vec::with_capacity(cap),
            cap,
            stride: 1,
            skipped: 0,
        }
    }

    /// Offer a sample; it is kept if it falls on the current stride.
    pub fn push(&mut self, x: T) {
        if self.skipped + 1 < self.stride {
            self.skipped += 1;
            return;
        }
        self.skipped = 0;
        if self.buf.len() == self.cap {
            // Keep every other point: the first, the third, ...
            let mut i = 0;
            self.buf.retain(|_| {
                i += 1;
                i % 2 == 1
            });
            self.stride *= 2;
        }
        self.buf.push(x);
    }

    /// The points kept, oldest first.
    pub fn as_slice(&self) -> &[T] {
        &self.buf
    }

    /// One sample kept in this many.
    pub fn stride(&self) -> usize {
        self.stride
    }

    /// Number of points kept.
    #[cfg(test)]
    pub fn len(&self) -> usize {
        self.buf.len()
    }

    /// Whether empty.
    pub fn is_empty(&self) -> bool {
        self.buf.is_empty()
    }
}

/// Keep at most about `max` points of a series for drawing: the points are
/// split into buckets of equal count and each bucket keeps its lowest and
/// highest point (in time order), so peaks survive.
pub fn min_max_decimate(pts: &[[f64; 2]], max: usize) -> Vec<[f64; 2]> {
    let max = max.max(4);
    if pts.len() <= max {
        return pts.to_vec();
    }
    let buckets = max / 2;
    let size = pts.len().div_ceil(buckets);
    let mut out = Vec::with_capacity(2 * buckets + 2);
    for b in pts.chunks(size) {
        let (mut lo, mut hi) = (0, 0);
        for (i, p) in b.iter().enumerate() {
            if p[1] < b[lo][1] {
                lo = i;
            }
            if p[1] > b[hi][1] {
                hi = i;
            }
        }
        let (a, c) = if lo <= hi { (lo, hi) } else { (hi, lo) };
        out.push(b[a]);
        if c != a {
            out.push(b[c]);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn min_max_decimation_keeps_peaks_and_order() {
        let pts: Vec<[f64; 2]> = (0..10_000)
            .map(|i| {
                [
                    i as f64,
                    if i == 4321 {
                        100.0
                    } else if i == 777 {
                        -50.0
                    } else {
                        (i as f64 * 0.01).sin()
                    },
                ]
            })
            .collect();
        let d = min_max_decimate(&pts, 800);
        assert!(d.len() <= 802, "{}", d.len());
        assert!(d.iter().any(|p| p[1] == 100.0) && d.iter().any(|p| p[1] == -50.0));
        assert!(d.windows(2).all(|w| w[0][0] < w[1][0]));
        assert_eq!(min_max_decimate(&pts[..10], 800).len(), 10);
    }

    #[test]
    fn ring_keeps_the_last_items() {
        let mut r = Ring::new(3);
        for i in 0..10 {
            r.push(i);
        }
        assert_eq!(r.iter().copied().collect::<Vec<_>>(), vec![7, 8, 9]);
        assert_eq!(r.len(), 3);
        assert!(!r.is_empty());
        assert!(Ring::<u8>::new(3).is_empty());
    }

    #[test]
    fn decimated_stays_bounded_and_spans_the_run() {
        let mut d = Decimated::new(100);
        // An hour at 1 kHz.
        for i in 0..3_600_000u64 {
            d.push(i);
            assert!(d.len() <= 100);
        }
        let s = d.as_slice();
        assert_eq!(s[0], 0, "the start is kept");
        let last = *s.last().unwrap();
        assert!(
            last >= 3_600_000 - 2 * d.stride() as u64,
            "{last}, stride {}",
            d.stride()
        );
        // Evenly spaced by the stride.
        for w in s.windows(2) {
            assert_eq!(w[1] - w[0], d.stride() as u64);
        }
    }

    #[test]
    fn decimated_capacity_does_not_grow() {
        let mut d = Decimated::new(64);
        for i in 0..100_000 {
            d.push(i);
        }
        assert!(d.buf.capacity() <= 64 * 2);
    }
}
