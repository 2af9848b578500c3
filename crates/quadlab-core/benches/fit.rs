//! Benchmarks of the bench fits (issue 6): a 1 M-row thrust fit (k·ω² and
//! the pwm line, through nalgebra's QR) and parsing a 1 M-row bench CSV.
//! Run with `cargo bench -p quadlab-core --bench fit`.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use quadlab_core::identification::{fit, FitOptions, Kind};
use quadlab_core::io::bench::BenchData;
use quadlab_core::workloads;

const ROWS: usize = workloads::FIT_ROWS;

/// A synthetic thrust-stand log: t, pwm (µs), w (rad/s), thrust (N), shared
/// with the wasm runner and `scripts/bench.sh` (`workloads::bench_csv`).
fn csv(rows: usize) -> String {
    workloads::bench_csv(rows)
}

fn benches(c: &mut Criterion) {
    let text = csv(ROWS);
    let data = BenchData::parse(&text, "bench.csv").expect("synthetic file parses");
    let opts = FitOptions::default();
    let mut g = c.benchmark_group("fit_1M_rows");
    g.sample_size(10);
    g.bench_function("parse_csv", |b| {
        b.iter(|| {
            BenchData::parse(black_box(&text), "bench.csv")
                .unwrap()
                .rows()
        })
    });
    g.bench_function("thrust_speed", |b| {
        b.iter(|| fit(black_box(&data), Kind::ThrustSpeed, &opts).unwrap().n)
    });
    g.bench_function("thrust_pwm", |b| {
        b.iter(|| fit(black_box(&data), Kind::ThrustPwm, &opts).unwrap().n)
    });
    g.finish();
}

criterion_group!(fit_benches, benches);
criterion_main!(fit_benches);
