//! Writes the input files of the memory and CLI measurements of
//! `scripts/bench.sh` into a directory (never committed; made at bench time):
//!
//! - `log_60s_1khz.csv`: a 60 s, 1 kHz free-flight log of the diagnosis
//!   workload's vehicle (`workloads::DIAGNOSIS_PRESET`) with a hidden
//!   `motor_lag` (tau_m = 40 ms), typical motion-capture noise, flown by
//!   quadlab's controller;
//! - `bench_1m.csv`: the 1 M-row thrust-stand file of the fit workload
//!   (`t,pwm,w,thrust`, f = 1.18e-5·ω² + noise);
//! - `log_50s_500hz.csv` and `nominal.json`: the diagnosis workload's log
//!   (50 s at 500 Hz, the same as `diagnose_50s`) and its baseline, for
//!   timing the diagnosis in the page (`scripts/bench.sh` with a page built).
//!
//! `cargo run --release -p quadlab-core --example bench_files -- DIR`

fn main() {
    #[cfg(not(target_arch = "wasm32"))]
    {
        use quadlab_core::workloads;
        let dir = std::env::args().nth(1).unwrap_or_else(|| ".".into());
        let dir = std::path::Path::new(&dir);
        let log = workloads::diagnosis_log_of(1000.0, 60.0, 1);
        let write = |name: &str, text: &str| {
            let p = dir.join(name);
            std::fs::write(&p, text).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            println!("{} ({} bytes)", p.display(), text.len());
        };
        write("log_60s_1khz.csv", &log);
        drop(log);
        write("bench_1m.csv", &workloads::bench_csv(workloads::FIT_ROWS));
        write(
            "log_50s_500hz.csv",
            &workloads::diagnosis_log_of(500.0, 50.0, 2),
        );
        write(
            "nominal.json",
            &workloads::diagnosis_nominal().to_json_pretty(),
        );
    }
}
