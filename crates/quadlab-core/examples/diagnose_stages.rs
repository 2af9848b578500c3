//! Where a diagnosis spends its time, stage by stage, on the 50 s, 500 Hz
//! workload log (issue 13's speed goal): `cargo run --release -p
//! quadlab-core --example diagnose_stages`.
use quadlab_core::diagnosis::{log::Log, Job, Options};
use std::time::Instant;

fn main() {
    let text = quadlab_core::workloads::diagnosis_log_of(500.0, 50.0, 2);
    let t0 = Instant::now();
    let log = Log::read(&text, "bench.csv", None).expect("log parses");
    let base = quadlab_core::workloads::diagnosis_nominal();
    println!("read: {:.3} s", t0.elapsed().as_secs_f64());
    let t1 = Instant::now();
    let mut job = Job::new(log, &base, Options::default()).expect("job");
    println!(
        "prepare (estimate, horizon): {:.3} s",
        t1.elapsed().as_secs_f64()
    );
    let mut last = Instant::now();
    let mut what = job.progress().1;
    loop {
        let done = job.step();
        let (_, now) = job.progress();
        let stage = what.split(':').next().unwrap_or("").to_string();
        println!("  {:<40} {:.3} s", what, last.elapsed().as_secs_f64());
        let _ = stage;
        last = Instant::now();
        what = now;
        if done {
            break;
        }
    }
    let r = job.report().expect("report");
    println!(
        "verdict {} gain {:.3}; total {:.3} s",
        r.verdict,
        r.gain,
        t0.elapsed().as_secs_f64()
    );
}
