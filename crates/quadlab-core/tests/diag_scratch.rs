use quadlab_core::diagnosis::{self, log::Log, synth::*};
use quadlab_core::effects::*;
use quadlab_core::{Params, Rig};

#[test]
fn scratch_bench() {
    let base = Params::preset("testbench-1200").unwrap();
    let cases: Vec<(&str, Rig, Box<dyn Fn(&mut Params)>)> = vec![
        ("none", Rig::HingeX, Box::new(|_p: &mut Params| {})),
        ("pendulum_offset", Rig::HingeX, Box::new(|p: &mut Params| p.effects.pendulum_offset = Some(PendulumOffset { d: 0.02 }))),
        ("bearing_friction", Rig::HingeY, Box::new(|p: &mut Params| p.effects.bearing_friction = Some(BearingFriction { c: 0.01 }))),
        ("motor_lag", Rig::HingeX, Box::new(|p: &mut Params| p.effects.motor_lag = Some(MotorLag { tau_m: 0.04 }))),
        ("battery_sag", Rig::Gimbal, Box::new(|p: &mut Params| p.effects.battery_sag = Some(BatterySag { sigma: 0.01 }))),
        ("motor_imbalance", Rig::Gimbal, Box::new(|p: &mut Params| p.effects.motor_imbalance = Some(MotorImbalance { motor: 2, delta: 0.08 }))),
        ("rotational_drag", Rig::Gimbal, Box::new(|p: &mut Params| p.effects.rotational_drag = Some(RotationalDrag { k_eta: [0.002, 0.002, 0.003] }))),
        ("gyroscopic", Rig::Gimbal, Box::new(|p: &mut Params| p.effects.gyroscopic = Some(Gyroscopic { j_r: 1e-4 }))),
    ];
    for (name, rig, f) in cases {
        let mut plant = base.clone();
        f(&mut plant);
        let o = SynthOptions::new(250.0, 30.0, Noise::TYPICAL, 1);
        let text = bench_log(&plant, &base, rig, &o);
        let log = Log::read(&text, "synth.csv", None).unwrap();
        let t0 = std::time::Instant::now();
        let rep = diagnosis::diagnose(&log, &base, Default::default()).unwrap();
        println!("=== {name} on {:?}: verdict {} gain {:.3} ({:.2} s)", rig, rep.verdict, rep.gain, t0.elapsed().as_secs_f64());
        for e in rep.effects.iter().take(4) {
            println!("    {:<28} gain {:>7.3} score {:>8.1} {:?}", e.label, e.gain, e.score, e.params);
        }
        println!("    {}", rep.explanation);
    }
}

#[test]
fn scratch_gimbal_sag() {
    let base = Params::preset("testbench-1200").unwrap();
    let mut plant = base.clone();
    plant.effects.battery_sag = Some(BatterySag { sigma: 0.01 });
    let o = SynthOptions::new(250.0, 30.0, Noise::TYPICAL, 1);
    let text = bench_log(&plant, &base, Rig::Gimbal, &o);
    let log = Log::read(&text, "synth.csv", None).unwrap();
    for c in 6..12 {
        let v = log.meas[c].as_ref().unwrap();
        let lo = v.iter().cloned().fold(f64::INFINITY, f64::min);
        let hi = v.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        println!("chan {c}: {lo} .. {hi}");
    }
    let w: Vec<f64> = log.w.iter().map(|w| w[0]).collect();
    println!("w1 range {} .. {}", w.iter().cloned().fold(f64::INFINITY, f64::min), w.iter().cloned().fold(f64::NEG_INFINITY, f64::max));
    for line in text.lines().skip(2).step_by(500).take(20) { println!("{}", &line[..line.len().min(200)]); }
}
