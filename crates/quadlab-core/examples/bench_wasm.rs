//! The benchmark workloads of `quadlab_core::workloads`, timed by one runner
//! that builds natively and for wasm32-unknown-unknown, so that
//! `scripts/bench.sh` can put native and wasm (in Node) side by side.
//!
//! - wasm: `cargo build --release --target wasm32-unknown-unknown -p
//!   quadlab-core --example bench_wasm`, then `wasm-bindgen --target nodejs`
//!   and `node -e 'console.log(require("./bench_wasm.js").run(""))'`;
//! - natively: `cargo run --release -p quadlab-core --example bench_wasm
//!   [names]` (a quick check without criterion).
//!
//! Output: one JSON object `{"runner": .., "results": [{"name", "unit",
//! "seconds", "reps", "check"}]}`; `seconds` is the median time of one
//! repetition of the workload (for `rk4_step` and `rk4_batch_step`, of one
//! vehicle's step), `check` a value that depends on the whole computation
//! (and stops the optimiser from dropping it). An argument (comma-separated names) picks workloads.

use quadlab_core::workloads;

#[cfg(target_arch = "wasm32")]
mod clock {
    use wasm_bindgen::prelude::*;
    #[wasm_bindgen]
    extern "C" {
        #[wasm_bindgen(js_namespace = performance, js_name = now)]
        fn performance_now() -> f64;
    }
    /// Seconds since an arbitrary origin.
    pub fn now() -> f64 {
        performance_now() * 1e-3
    }
    pub const RUNNER: &str = "wasm32 (Node)";
}

#[cfg(not(target_arch = "wasm32"))]
mod clock {
    use std::sync::OnceLock;
    use std::time::Instant;
    static T0: OnceLock<Instant> = OnceLock::new();
    /// Seconds since the first call.
    pub fn now() -> f64 {
        T0.get_or_init(Instant::now).elapsed().as_secs_f64()
    }
    pub const RUNNER: &str = "native";
}

/// Median of `reps` timings of `f` (after one warm-up run), at least
/// `min_reps` and until `budget` seconds have passed.
fn time<T>(min_reps: usize, budget: f64, mut f: impl FnMut() -> T) -> (f64, usize, T) {
    let mut out = f();
    let start = clock::now();
    let mut times = Vec::new();
    while times.len() < min_reps || (clock::now() - start < budget && times.len() < 1000) {
        let t = clock::now();
        out = std::hint::black_box(f());
        times.push(clock::now() - t);
    }
    times.sort_by(f64::total_cmp);
    (times[times.len() / 2], times.len(), out)
}

struct Row {
    name: &'static str,
    unit: &'static str,
    seconds: f64,
    reps: usize,
    check: String,
}

/// A row: `f` timed (median of at least `min_reps`, for `budget` seconds),
/// divided by `per` (the repetitions of the unit inside one call); `f`
/// returns the check value, formatted.
fn measure(
    name: &'static str,
    unit: &'static str,
    per: usize,
    (min_reps, budget): (usize, f64),
    f: impl FnMut() -> String,
) -> Row {
    let (s, reps, check) = time(min_reps, budget, f);
    Row {
        name,
        unit,
        seconds: s / per as f64,
        reps,
        check,
    }
}

/// Run the workloads named in `which` (all when empty); the JSON document.
pub fn run_json(which: &str) -> String {
    let want = |n: &str| which.is_empty() || which.split(',').any(|w| w.trim() == n);
    let mut rows = Vec::new();
    if want("rk4_step") {
        const N: usize = workloads::RK4_STEPS;
        rows.push(measure("rk4_step", "step", N, (20, 2.0), || {
            workloads::rk4_steps(N).to_string()
        }));
    }
    if want("rk4_batch_step") {
        const N: usize = workloads::RK4_STEPS;
        rows.push(measure("rk4_batch_step", "step", N, (20, 2.0), || {
            workloads::rk4_batch_steps(N).to_string()
        }));
    }
    // Natively only: in wasm the batch has one code.
    if want("rk4_batch_step_sse2") && cfg!(not(target_arch = "wasm32")) {
        const N: usize = workloads::RK4_STEPS;
        rows.push(measure("rk4_batch_step_sse2", "step", N, (20, 2.0), || {
            workloads::rk4_batch_steps_on(N, true).to_string()
        }));
    }
    if want("simulate_10s") {
        rows.push(measure("simulate_10s", "run", 1, (5, 2.0), || {
            workloads::simulate_10s().to_string()
        }));
    }
    if want("fly_10s") {
        rows.push(measure("fly_10s", "run", 1, (5, 2.0), || {
            workloads::fly_10s().to_string()
        }));
    }
    if want("fit_parse_1m") || want("fit_1m") {
        let text = workloads::bench_csv(workloads::FIT_ROWS);
        if want("fit_parse_1m") {
            rows.push(measure("fit_parse_1m", "run", 1, (3, 3.0), || {
                workloads::parse_bench(&text).rows().to_string()
            }));
        }
        if want("fit_1m") {
            let data = workloads::parse_bench(&text);
            drop(text);
            rows.push(measure("fit_1m", "run", 1, (3, 3.0), || {
                workloads::fit_thrust_speed(&data).to_string()
            }));
        }
    }
    if want("diagnose_30s") {
        let text = workloads::diagnosis_log();
        rows.push(measure("diagnose_30s", "run", 1, (3, 4.0), || {
            let (verdict, gain) = workloads::diagnose_log(&text);
            format!("{verdict} {gain:.4}")
        }));
    }
    // Issue 13's goal: a 50 s, 500 Hz log (25 000 rows), ≤ 1 s natively
    // and ≤ 2 s in the page.
    if want("diagnose_50s") {
        let text = workloads::diagnosis_log_of(500.0, 50.0, 2);
        rows.push(measure("diagnose_50s", "run", 1, (3, 6.0), || {
            let (verdict, gain) = workloads::diagnose_log(&text);
            format!("{verdict} {gain:.4}")
        }));
    }
    if want("montecarlo_1000") {
        rows.push(measure("montecarlo_1000", "run", 1, (3, 3.0), || {
            format!("{:.6e}", workloads::montecarlo_1000())
        }));
    }
    #[cfg(not(target_arch = "wasm32"))]
    if want("montecarlo_1000_1t") {
        rows.push(measure("montecarlo_1000_1t", "run", 1, (3, 3.0), || {
            format!("{:.6e}", workloads::montecarlo_1000_on(1))
        }));
    }
    let items: Vec<String> = rows
        .iter()
        .map(|r| {
            format!(
                "{{\"name\":\"{}\",\"unit\":\"{}\",\"seconds\":{:e},\"reps\":{},\"check\":\"{}\"}}",
                r.name, r.unit, r.seconds, r.reps, r.check
            )
        })
        .collect();
    format!(
        "{{\"runner\":\"{}\",\"results\":[{}]}}",
        clock::RUNNER,
        items.join(",")
    )
}

#[cfg(target_arch = "wasm32")]
#[wasm_bindgen::prelude::wasm_bindgen]
pub fn run(which: &str) -> String {
    run_json(which)
}

fn main() {
    #[cfg(not(target_arch = "wasm32"))]
    {
        let which = std::env::args().nth(1).unwrap_or_default();
        println!("{}", run_json(&which));
    }
}
