//! The diagnosis of a 30 s, 250 Hz free-flight log (issue 4's speed goal:
//! under 1 s natively). The log is made once, outside the timing, by
//! quadlab's simulator and controller with a hidden motor lag.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use quadlab_core::diagnosis::{self, log::Log, synth};
use quadlab_core::effects::MotorLag;
use quadlab_core::Params;

fn diagnose(c: &mut Criterion) {
    let nominal = Params::preset("luukkonen-450-nodrag").expect("preset");
    let mut plant = nominal.clone();
    plant.effects.motor_lag = Some(MotorLag { tau_m: 0.04 });
    let opts = synth::SynthOptions::new(250.0, 30.0, synth::Noise::TYPICAL, 1);
    let text = synth::controlled_flight_log(&plant, &nominal, &opts).expect("log");
    let log = Log::read(&text, "bench.csv", None).expect("log reads");
    let mut g = c.benchmark_group("diagnose");
    g.sample_size(10);
    g.bench_function("30 s at 250 Hz, free flight", |b| {
        b.iter(|| {
            let r = diagnosis::diagnose(black_box(&log), &nominal, Default::default())
                .expect("diagnose");
            black_box(r.gain)
        })
    });
    g.finish();
}

criterion_group!(benches, diagnose);
criterion_main!(benches);
