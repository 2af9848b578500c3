//! The diagnosis of a 30 s, 250 Hz free-flight log (issue 4's speed goal:
//! under 1 s natively; issue 8's table) and of a 50 s, 500 Hz one (issue
//! 13's: 25 000 rows under 1 s). The log is made once, outside the
//! timing, by quadlab's simulator and controller with a hidden motor lag
//! (`quadlab_core::workloads::diagnosis_log`); the timing holds reading the
//! CSV and the whole `diagnose` (estimation, candidates, cross-validated
//! fits, report), the same work the wasm runner times in Node.
//! Run with `cargo bench -p quadlab-core --bench diagnose`.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use quadlab_core::workloads;

fn diagnose(c: &mut Criterion) {
    let text = workloads::diagnosis_log();
    let mut g = c.benchmark_group("diagnose");
    g.sample_size(10);
    g.bench_function("diagnose_30s_250hz", |b| {
        b.iter(|| black_box(workloads::diagnose_log(black_box(&text))))
    });
    // Issue 13's goal: a 50 s, 500 Hz log (25 000 rows) in under 1 s.
    let long = workloads::diagnosis_log_of(500.0, 50.0, 2);
    g.bench_function("diagnose_50s_500hz", |b| {
        b.iter(|| black_box(workloads::diagnose_log(black_box(&long))))
    });
    g.finish();
}

criterion_group!(benches, diagnose);
criterion_main!(benches);
