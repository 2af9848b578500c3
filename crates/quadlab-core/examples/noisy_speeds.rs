//! The table of the closing note on measured rotor speeds with noise
//! (`diagnosis/job/input_noise.rs`): luukkonen-450 flown by quadlab's
//! controller for 30 s at 500 Hz, every channel with motion capture's
//! noise and the speeds `wm1..wm4` measured to 1 %, one cause hidden at a
//! time (or none), two seeds, at the horizon the diagnosis chooses and at
//! 0.05 s. Each row: the causes named, their values, and whether the
//! named ones are exactly the hidden one.
//!
//! `cargo run --release -p quadlab-core --example noisy_speeds`

fn main() {
    #[cfg(not(target_arch = "wasm32"))]
    table();
}

#[cfg(not(target_arch = "wasm32"))]
fn table() {
    use quadlab_core::diagnosis::log::Log;
    use quadlab_core::diagnosis::synth::{controlled_flight_log, Noise, SynthOptions};
    use quadlab_core::diagnosis::{self, fmt_params, Options};
    use quadlab_core::effects::{Gyroscopic, MotorImbalance};
    use quadlab_core::Params;

    let l = Params::preset("luukkonen-450").expect("the preset exists");
    let with = |f: &dyn Fn(&mut Params)| {
        let mut p = l.clone();
        f(&mut p);
        p
    };
    let cases: Vec<(&str, Params, &str)> = vec![
        ("healthy", l.clone(), "none"),
        ("arm x0.9", with(&|p| p.arm *= 0.9), "arm"),
        (
            "inertia x1.15",
            with(&|p| p.inertia = p.inertia.map(|v| v * 1.15)),
            "inertia",
        ),
        ("k x0.9", with(&|p| p.k *= 0.9), "k"),
        ("mass x1.1", with(&|p| p.mass *= 1.1), "mass"),
        (
            "gyroscopic J_r 6e-5",
            with(&|p| p.effects.gyroscopic = Some(Gyroscopic { j_r: 6e-5 })),
            "gyroscopic",
        ),
        (
            "rotor 3 -0.1",
            with(&|p| p.effects.motor_imbalance = Some(MotorImbalance::one(3, -0.1))),
            "motor_imbalance",
        ),
    ];
    let mut right = 0;
    let mut n = 0;
    for seed in [1, 2] {
        let mut o = SynthOptions::new(500.0, 30.0, Noise::MOCAP, seed);
        o.measured_speeds = Some(0.01);
        for (name, plant, hidden) in &cases {
            let text = controlled_flight_log(plant, &l, &o).expect("the flight flies");
            let log = Log::read(&text, "wm.csv", None).expect("the log reads");
            for horizon in [None, Some(0.05)] {
                let opts = Options {
                    horizon,
                    ..Options::default()
                };
                let r = diagnosis::diagnose(&log, &l, opts).expect("the log diagnoses");
                let named: Vec<String> = r
                    .effects
                    .iter()
                    .filter(|e| r.extended_effects.contains(&e.name))
                    .map(|e| format!("{} {}", e.name, fmt_params(&e.params)))
                    .collect();
                let exact = match *hidden {
                    "none" => r.extended_effects.is_empty(),
                    h => r.extended_effects == [h],
                };
                right += usize::from(exact);
                n += 1;
                println!(
                    "seed {seed} {name:<20} h={:<5} {} | {}",
                    horizon.map_or("auto".to_string(), |h| h.to_string()),
                    if exact { "right" } else { "WRONG" },
                    if named.is_empty() {
                        "none".to_string()
                    } else {
                        named.join("; ")
                    }
                );
            }
        }
    }
    println!("{right}/{n} exactly the hidden cause");
}
