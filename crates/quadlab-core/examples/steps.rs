//! Times the RK4 step of the full model (every free-flight effect on), one
//! vehicle at a time and four in lockstep:
//! `cargo run --release -p quadlab-core --example steps [N]`.
fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(10_000_000);
    type Workload = fn(usize) -> f64;
    let runs: [(&str, Workload); 2] = [
        ("one vehicle", quadlab_core::workloads::rk4_steps),
        ("batch of 4 ", quadlab_core::workloads::rk4_batch_steps),
    ];
    for (name, f) in runs {
        let t = std::time::Instant::now();
        let z = f(n);
        let s = t.elapsed().as_secs_f64();
        println!(
            "{name}: {n} steps in {s:.3} s: {:.1} M steps/s ({:.1} ns/step), z = {z}",
            n as f64 / s / 1e6,
            s / n as f64 * 1e9
        );
    }
}
