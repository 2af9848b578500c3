//! Benchmarks of the bench fits (issue 6): a 1 M-row thrust fit (k·ω² and
//! the pwm line, through nalgebra's QR) and parsing a 1 M-row bench CSV.
//! Run with `cargo bench -p quadlab-core --bench fit`.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use quadlab_core::identification::{fit, FitOptions, Kind};
use quadlab_core::io::bench::BenchData;
use rand::rngs::StdRng;
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};

const ROWS: usize = 1_000_000;

/// A synthetic thrust-stand log: t, pwm (µs), w (rad/s), thrust (N).
fn csv(rows: usize) -> String {
    let mut rng = StdRng::seed_from_u64(1);
    let noise = Normal::new(0.0, 0.02).unwrap();
    let mut s = String::with_capacity(rows * 48);
    s.push_str("t,pwm,w,thrust\n");
    for i in 0..rows {
        let t = i as f64 * 1e-3;
        let pwm = 1150.0 + (i % 850) as f64;
        let w = 0.9 * (pwm - 1000.0);
        let f = 1.18e-5 * w * w + noise.sample(&mut rng);
        s.push_str(&format!("{t:.3},{pwm},{w:.3},{f:.5}\n"));
    }
    s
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
