//! Simulation speed: one RK4 step of the full model (every free-flight effect
//! on), and a 10 s, 1 kHz simulation. `scripts/bench.sh` runs the same
//! workloads in wasm under Node and prints both side by side.

use criterion::{black_box, criterion_group, criterion_main, Criterion, Throughput};
use quadlab_core::workloads;

fn rk4(c: &mut Criterion) {
    let mut g = c.benchmark_group("rk4");
    g.throughput(Throughput::Elements(10_000));
    g.bench_function("full-model step x10k", |b| {
        b.iter(|| black_box(workloads::rk4_steps(10_000)))
    });
    g.finish();
    c.bench_function("simulate 10 s at 1 kHz", |b| {
        b.iter(|| black_box(workloads::simulate_10s()))
    });
}

criterion_group!(benches, rk4);
criterion_main!(benches);
