//! The rotor-speed series an engine keeps between evaluations, by what they
//! depend on (the lag's time constant and the delay).
//!
//! A fit asks for the same few series over and over (each fold's model
//! has its own time constant once `motor_lag` is chosen), and a series is a
//! pass of the lag filter over the whole log, so they are kept. How many
//! are kept follows from their size: at most [`MAX_SERIES`], and no more
//! than [`BUDGET_BYTES`] of them, but never fewer than [`MIN_SERIES`]. The
//! least recently used goes first, so the series the folds keep asking for
//! stay while a fit of the lag itself tries one time constant after
//! another. What is kept never changes a result: a series is made the same
//! way whether it is kept or made again.

use std::sync::{Arc, Mutex, PoisonError};

/// At most this many series: with `motor_lag` chosen, a round's candidates
/// ask for the three folds' series at once (two at a time on two cores).
pub const MAX_SERIES: usize = 12;
/// At least this many, whatever their size: the three folds' and one more.
pub const MIN_SERIES: usize = 4;
/// What the series of one cache may take, where [`MIN_SERIES`] allows.
pub const BUDGET_BYTES: usize = 24 << 20;

/// How many series of `bytes` each a cache keeps.
pub fn capacity(bytes: usize) -> usize {
    (BUDGET_BYTES / bytes.max(1)).clamp(MIN_SERIES, MAX_SERIES)
}

/// Series by key, the least recently used first.
pub struct SeriesCache<K, V> {
    kept: Mutex<Vec<(K, Arc<V>)>>,
    capacity: usize,
}

impl<K: PartialEq, V> SeriesCache<K, V> {
    /// A cache for series of `bytes` each.
    pub fn for_series_of(bytes: usize) -> Self {
        SeriesCache {
            kept: Mutex::new(Vec::new()),
            capacity: capacity(bytes),
        }
    }

    /// The series of `key`, kept or made by `make` (and then kept).
    pub fn get_or_make(&self, key: K, make: impl FnOnce() -> V) -> Arc<V> {
        let mut kept = self.kept.lock().unwrap_or_else(PoisonError::into_inner);
        if let Some(i) = kept.iter().position(|(k, _)| *k == key) {
            let hit = kept.remove(i);
            let v = hit.1.clone();
            kept.push(hit);
            return v;
        }
        let v = Arc::new(make());
        if kept.len() >= self.capacity {
            kept.remove(0);
        }
        kept.push((key, v.clone()));
        v
    }

    /// How many series are kept now.
    #[cfg(test)]
    pub fn len(&self) -> usize {
        self.kept
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn small_series_are_kept_up_to_the_most_and_large_ones_down_to_the_least() {
        assert_eq!(capacity(1), MAX_SERIES);
        assert_eq!(capacity(BUDGET_BYTES / MAX_SERIES), MAX_SERIES);
        assert_eq!(capacity(BUDGET_BYTES / 6), 6);
        assert_eq!(capacity(BUDGET_BYTES), MIN_SERIES);
        assert_eq!(capacity(usize::MAX), MIN_SERIES);
        assert_eq!(capacity(0), MAX_SERIES);
    }

    #[test]
    fn a_series_asked_for_again_is_not_made_again_and_outlives_newer_ones() {
        let cache: SeriesCache<u32, Vec<u32>> = SeriesCache::for_series_of(BUDGET_BYTES);
        let made = std::cell::Cell::new(0);
        let get = |k: u32| {
            cache.get_or_make(k, || {
                made.set(made.get() + 1);
                vec![k]
            })
        };
        assert_eq!(*get(7), vec![7]);
        for k in 0..10 {
            // The folds' series (7) is asked for between the others.
            get(100 + k);
            assert_eq!(*get(7), vec![7]);
        }
        assert_eq!(made.get(), 11, "7 made once, each of the others once");
        assert_eq!(cache.len(), MIN_SERIES);
        // The oldest of the others went first: 100 is made again.
        get(100);
        assert_eq!(made.get(), 12);
        get(109);
        assert_eq!(made.get(), 12);
    }
}
