//! Simulation speed: one RK4 step of the full model (every free-flight effect
//! on), alone and four vehicles in lockstep, a 10 s, 1 kHz open-loop simulation, a 10 s closed-loop flight at
//! 1 kHz, and the Monte Carlo of 1000 closed-loop flights of 5 s.
//! `scripts/bench.sh` runs the same workloads (`quadlab_core::workloads`)
//! in wasm under Node and prints both side by side.
//! Run with `cargo bench -p quadlab-core --bench sim`.

use criterion::{black_box, criterion_group, criterion_main, Criterion, Throughput};
use quadlab_core::workloads;

fn sim(c: &mut Criterion) {
    let mut g = c.benchmark_group("sim");
    g.throughput(Throughput::Elements(workloads::RK4_STEPS as u64));
    g.bench_function("rk4_steps", |b| {
        b.iter(|| black_box(workloads::rk4_steps(black_box(workloads::RK4_STEPS))))
    });
    // The same steps taken by four vehicles in lockstep (the Monte Carlo's).
    g.bench_function("rk4_batch_steps", |b| {
        b.iter(|| black_box(workloads::rk4_batch_steps(black_box(workloads::RK4_STEPS))))
    });
    // And by the baseline x86-64 code (SSE2, as wide as wasm's simd128).
    g.bench_function("rk4_batch_steps_sse2", |b| {
        b.iter(|| {
            black_box(workloads::rk4_batch_steps_on(
                black_box(workloads::RK4_STEPS),
                true,
            ))
        })
    });
    g.throughput(Throughput::Elements(1));
    g.bench_function("simulate_10s", |b| {
        b.iter(|| black_box(workloads::simulate_10s()))
    });
    g.bench_function("fly_10s", |b| b.iter(|| black_box(workloads::fly_10s())));
    g.finish();
    // 1000 closed-loop flights of 5 s at 1 kHz and their bands (natively
    // on every core).
    let mut g = c.benchmark_group("montecarlo");
    g.sample_size(10);
    g.bench_function("montecarlo_1000", |b| {
        b.iter(|| black_box(workloads::montecarlo_1000()))
    });
    // One thread: what the wasm runner (single-threaded) is compared with.
    g.bench_function("montecarlo_1000_1t", |b| {
        b.iter(|| black_box(workloads::montecarlo_1000_on(1)))
    });
    g.finish();
}

criterion_group!(benches, sim);
criterion_main!(benches);
