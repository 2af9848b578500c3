//! Independent pieces of work spread over the machine's cores.
//!
//! Natively the items are dealt to scoped threads, one item at a time as
//! each thread comes free (the pieces of a diagnosis differ in cost by ten
//! times); on wasm32 (one thread) they run in order. The results come back
//! in the items' order either way, so a caller's result does not depend on
//! how many cores did it.

/// How many threads are worth starting for `work_units` pieces: at most the
/// machine's cores, one on wasm32.
pub fn threads_for(work_units: usize) -> usize {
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

/// `f` of every item, in the items' order.
pub fn map<T: Sync, R: Send>(items: &[T], f: impl Fn(&T) -> R + Sync) -> Vec<R> {
    let threads = threads_for(items.len());
    if threads <= 1 {
        return items.iter().map(f).collect();
    }
    spread(items, threads, &f)
}

/// As [`map`], but the items are handed to the threads heaviest first (by
/// `weight`), so that a long item does not start last and leave the other
/// cores idle (longest-processing-time-first scheduling). The results come
/// back in the order of `items`, the same as [`map`]'s.
pub fn map_heaviest_first<T: Sync, R: Send>(
    items: &[T],
    weight: impl Fn(&T) -> usize,
    f: impl Fn(&T) -> R + Sync,
) -> Vec<R> {
    let mut order: Vec<usize> = (0..items.len()).collect();
    order.sort_by_key(|&i| std::cmp::Reverse(weight(&items[i])));
    let mut done = map(&order, |&i| (i, f(&items[i])));
    done.sort_by_key(|(i, _)| *i);
    done.into_iter().map(|(_, r)| r).collect()
}

/// Split 0..n into `threads` contiguous parts and run `f(start, end)` on
/// each (natively on scoped threads), results in order.
pub fn run_parts<T: Send>(
    n: usize,
    threads: usize,
    f: impl Fn(usize, usize) -> T + Sync,
) -> Vec<T> {
    let threads = threads.clamp(1, n.max(1));
    let bounds: Vec<(usize, usize)> = (0..threads)
        .map(|k| (k * n / threads, (k + 1) * n / threads))
        .collect();
    run_scoped(bounds, |(a, b)| f(a, b))
}

/// `job` on every item, each on its own scoped thread natively (one after
/// the other on wasm, or for a single item), results in order: for items
/// that own or borrow mutably what their thread works on.
pub fn run_scoped<I: Send, T: Send>(items: Vec<I>, job: impl Fn(I) -> T + Sync) -> Vec<T> {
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
                .map(|h| h.join().unwrap_or_else(|e| std::panic::resume_unwind(e)))
                .collect()
        });
    }
    items.into_iter().map(job).collect()
}

#[cfg(not(target_arch = "wasm32"))]
fn spread<T: Sync, R: Send>(items: &[T], threads: usize, f: &(impl Fn(&T) -> R + Sync)) -> Vec<R> {
    use std::sync::atomic::{AtomicUsize, Ordering};
    let next = AtomicUsize::new(0);
    let mut done: Vec<(usize, R)> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..threads)
            .map(|_| {
                s.spawn(|| {
                    let mut mine = Vec::new();
                    loop {
                        let i = next.fetch_add(1, Ordering::Relaxed);
                        let Some(item) = items.get(i) else {
                            return mine;
                        };
                        mine.push((i, f(item)));
                    }
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().unwrap_or_else(|e| std::panic::resume_unwind(e)))
            .collect()
    });
    done.sort_by_key(|(i, _)| *i);
    done.into_iter().map(|(_, r)| r).collect()
}

#[cfg(target_arch = "wasm32")]
fn spread<T: Sync, R: Send>(items: &[T], _: usize, f: &(impl Fn(&T) -> R + Sync)) -> Vec<R> {
    items.iter().map(f).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn results_come_back_in_the_order_of_the_items_whatever_each_costs() {
        let items: Vec<u64> = (0..37).collect();
        let got = map(&items, |&i| {
            // Uneven work: later items are cheap, early ones dear.
            (0..(40 - i) * 1000).fold(i, |a, x| a.wrapping_mul(31).wrapping_add(x))
        });
        let want: Vec<u64> = items
            .iter()
            .map(|&i| (0..(40 - i) * 1000).fold(i, |a, x| a.wrapping_mul(31).wrapping_add(x)))
            .collect();
        assert_eq!(got, want);
    }

    #[test]
    fn heaviest_first_gives_the_results_in_the_order_of_the_items() {
        let items: Vec<u64> = (0..23).collect();
        let got = map_heaviest_first(&items, |&i| (i % 5) as usize, |&i| i * i + 1);
        let want: Vec<u64> = items.iter().map(|&i| i * i + 1).collect();
        assert_eq!(got, want);
    }

    #[test]
    fn no_items_give_no_results() {
        assert!(map(&[] as &[u8], |_| 1).is_empty());
    }
}
