//! The Monte Carlo's work over the cores: [`crate::par`], and its runs
//! written straight into their chunk of the output.

use crate::par::run_scoped;
pub(super) use crate::par::{run_parts, threads_for};

/// Run `job` on each (bounds, chunk) pair, natively on scoped threads.
pub(super) fn run_chunks<T: Send>(
    bounds: Vec<(usize, usize)>,
    chunks: Vec<&mut [f64]>,
    job: impl Fn((usize, usize), &mut [f64]) -> T + Sync,
) -> Vec<T> {
    run_scoped(bounds.into_iter().zip(chunks).collect(), |(b, c)| job(b, c))
}
