//! Work spread over the machine's cores natively (`std::thread::scope`),
//! one part after the other on wasm; results always in order, so the
//! answer does not depend on the number of threads.

/// Threads for `work_units` (at least one per unit, at most the cores; one
/// on wasm).
pub(super) fn threads_for(work_units: usize) -> usize {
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

/// Split 0..n into `threads` contiguous parts and run `f(start, end)` on
/// each (natively on scoped threads), results in order.
pub(super) fn run_parts<T: Send>(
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
/// the other on wasm, or for a single item), results in order.
pub(super) fn run_scoped<I: Send, T: Send>(items: Vec<I>, job: impl Fn(I) -> T + Sync) -> Vec<T> {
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
                .map(|h| h.join().expect("a Monte Carlo thread panicked"))
                .collect()
        });
    }
    items.into_iter().map(job).collect()
}

/// Run `job` on each (bounds, chunk) pair, natively on scoped threads.
pub(super) fn run_chunks<T: Send>(
    bounds: Vec<(usize, usize)>,
    chunks: Vec<&mut [f64]>,
    job: impl Fn((usize, usize), &mut [f64]) -> T + Sync,
) -> Vec<T> {
    run_scoped(bounds.into_iter().zip(chunks).collect(), |(b, c)| job(b, c))
}
